"""Static one-sided (Möbius) film on the standard band's boundary: on a wire of zero
thickness, or with its SPB on a tube around the wire, free to slide on it or held.

Usage: ``python -m orchestrate.studies.mobius_static [--out runs/mobius_static] [--b 0.5]
[--w 0.08 0.04 0.02 0.01] [--edge 0.05] [--widths 0.5 0.6 ... 0.73] [--continuation-w 0 0.05]``
(about a CPU minute at the defaults): the limit w -> 0 at one half-width, then the films
followed in the half-width (:func:`continuation`) on the wire and on tubes.

Evolver holds the film with every SPB vertex fixed (on the datafile's two-parameter
boundary ``tube``, or on the wire) and relaxes its interior: Newton sweeps with the
normal *line* of each vertex (``hessian_normal_one``: the film has no consistent normal
vector). A free SPB is then moved by Newton's method in Python: the reduced area
Hessian of :mod:`orchestrate.physics.area_hessian` (interior along normal lines, each
SPB vertex along its in-wall normal ``N`` with the tube's curvature term) gives the
step of the SPB vertices, which go back onto the tube by its nearest-point projection
and into Evolver as boundary parameters, and the interior is relaxed again; until
``max |cos Psi| < cos_tolerance``. (A vertex on Evolver's two-parameter boundary also
slides *along* the SPB, a motion of the mesh alone that the discrete area does not
resist: free on that boundary, the SPB's Newton steps run away.)

Reported: the whole film's area (R^2), ``max |cos Psi|`` on the tube, the SPB's angle
``v`` around the tube (pi: the side facing the band), and the lowest eigenvalues of
the reduced Hessian with the SPB free and held (linear metric, 1/R^2), with Evolver's
own lowest eigenvalue for the held film (``ritz``, normal lines) as a cross-check.
"""

from __future__ import annotations

import argparse
import logging
import math
import re
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis import runformat as fmt
from orchestrate.evolver.driver import Evolver, EvolverError, pack_statements
from orchestrate.evolver.mobius_render import render_mobius
from orchestrate.evolver.surface import Surface
from orchestrate.files import write_json
from orchestrate.paths import RUNS
from orchestrate.physics.area_hessian import WallVertices, reduced_hessian
from orchestrate.physics.curve_tube import CurveTube, mobius_tube
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.mobius_mesh import counts_for_edge, mobius_mesh
from orchestrate.physics.spb_loop import loop_contact_angles, spb_loop

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MobiusSolve:
    """The film on the band of half-width ``half_width`` with a tube of radius
    ``tube_radius`` (0: the wire itself), meshed at ``edge`` (or ``counts`` = (around,
    across)); ``spb``: ``"free"`` on the tube or ``"held"`` where the start puts it."""

    half_width: float
    tube_radius: float
    edge: float = 0.1
    counts: tuple[int, int] | None = None
    spb: str = "free"
    tolerance: float = 1e-10
    cos_tolerance: float = 1e-8
    max_sweeps: int = 30
    max_newton: int = 30
    timeout: float = 300.0
    #: start from this film instead of the ruled band (a continuation): positions of
    #: every vertex in the ruled band's order, and the SPB's tube angles v
    start_points: np.ndarray | None = None
    start_angles: np.ndarray | None = None
    crossed: bool = False  # cells cut in four: the mesh has the curve's half-turn symmetry


def solve(job: MobiusSolve, workdir: Path | None = None, log_path: Path | None = None) -> dict:
    t0 = time.monotonic()
    b, w = job.half_width, job.tube_radius
    tube = mobius_tube(b, w) if w > 0 else None
    n_u, n_s = job.counts or counts_for_edge(b, w, job.edge)
    mm = mobius_mesh(b, w, n_u, n_s, job.crossed)
    mm.mesh.fixed[mm.on_spb] = True
    if job.start_points is not None:
        mm.mesh.points[:] = job.start_points
        if tube is not None and job.start_angles is not None:
            mm.params[mm.on_spb, 1] = job.start_angles
            spb = mm.on_spb
            mm.mesh.points[spb] = tube.surface_point(mm.params[spb, 0], mm.params[spb, 1])
    with tempfile.TemporaryDirectory(prefix="mobius-") as tmp:
        fe = Path(workdir or tmp) / "mobius_tube.fe"
        fe.write_text(render_mobius(mm, b, w, spb_held=True))
        ev = Evolver(fe, log_path=log_path, timeout=job.timeout)
        try:
            surface = Surface(ev, ())
            ev.run("hessian_normal_one on")
            report = _solve_in(job, surface, tube)
            report["evolver_cpu_s"] = ev.cpu_seconds()
            surface.close()
        finally:
            ev.close()
    report.update(half_width=b, tube_radius=w, spb=job.spb, counts=[n_u, n_s],
                  seconds=time.monotonic() - t0)
    return report


def _relax(job: MobiusSolve, surface: Surface,
           method: str = "hessian") -> tuple[Mesh, float, int]:
    """Relax the interior (SPB fixed): line-searched Newton sweeps, then plain ones (only
    plain ones with ``method="hessian"``: they follow an unstable film too)."""
    mesh = surface.export()
    sweeps, residual = 0, math.inf
    while sweeps < job.max_sweeps:
        _, new = surface.relax_and_export(method)
        sweeps += 1
        e = new.edges
        mean_edge = float(np.mean(np.linalg.norm(new.points[e[:, 1]] - new.points[e[:, 0]], axis=1)))
        change = float(np.max(np.linalg.norm(new.points - mesh.points, axis=1))) / mean_edge
        mesh = new
        if method == "hessian":
            residual = change
            if residual <= job.tolerance:
                break
        elif change <= 1e-4:  # a zero step of the line search is not convergence
            method = "hessian"
    return mesh, residual, sweeps


def _solve_in(job: MobiusSolve, surface: Surface, tube: CurveTube | None) -> dict:
    mesh, residual, sweeps = _relax(job, surface, "hessian" if job.start_points is not None
                                    else "hessian_seek")
    on_spb = mesh.ring > 0
    loop = spb_loop(mesh, on_spb)
    newton = 0
    cos_max = math.nan
    if tube is not None:
        while True:
            c = loop_contact_angles(mesh, loop, tube)
            cos_max = float(np.abs(c.cos_psi).max())
            if job.spb == "held" or cos_max < job.cos_tolerance or newton >= job.max_newton:
                break
            rh = reduced_hessian(mesh, [WallVertices(tube, loop, c.normal)],
                                 np.zeros(len(mesh.points), bool))
            step = rh.newton_step(only=np.isin(rh.owner, loop))
            where = {v: k for k, v in enumerate(rh.owner)}
            delta = np.array([step[where[v]] for v in loop])
            local = np.linalg.norm(mesh.points[np.roll(loop, -1)] - mesh.points[loop], axis=1)
            delta = np.clip(delta, -0.3 * local, 0.3 * local)
            target = tube.project(mesh.points[loop] + delta[:, None] * c.normal)
            params = tube.surface_parameters(target)
            stmts = [f"set vertex[{i}] p1 {t!r}; set vertex[{i}] p2 {v!r}"
                     for i, (t, v) in zip(mesh.ids[loop].tolist(), params.tolist())]
            surface.ev.run(pack_statements(stmts) + "\nrecalc", what="SPB Newton step")
            mesh, residual, s = _relax(job, surface)
            sweeps += s
            newton += 1
    report = {"area": mesh.area(), "points": mesh.points, "vertices": len(mesh.points), "facets": len(mesh.faces),
              "relax_residual": residual, "sweeps": sweeps, "spb_newton_steps": newton,
              "cos_psi_max": cos_max, "spb_vertices": len(loop),
              "converged": bool(residual <= job.tolerance and
                                (tube is None or job.spb == "held" or cos_max < job.cos_tolerance))}
    if tube is not None:
        v = tube.surface_parameters(mesh.points[loop])[:, 1]
        report["spb_angles"] = tube.surface_parameters(mesh.points[on_spb])[:, 1]
        report["spb_angle_min"], report["spb_angle_max"] = float(v.min()), float(v.max())
        report["spb_gap_max"] = float(np.abs(tube.gap(mesh.points[loop])).max())
        c = loop_contact_angles(mesh, loop, tube)
        free = reduced_hessian(mesh, [WallVertices(tube, loop, c.normal)],
                               np.zeros(len(mesh.points), bool))
        report["eigenvalues_free"] = free.lowest(3).tolist()
    held = reduced_hessian(mesh, [], on_spb)
    report["eigenvalues_held"] = held.lowest(3).tolist()
    out = surface.ev.run("lowest_eigenvalue")
    m = re.search(r"@EIG (\S+)", out)
    report["evolver_eigenvalue_held"] = float(m.group(1)) if m else math.nan
    return report


def continuation(bs: list[float], w: float, edge: float = 0.1, spb: str = "free",
                 counts: tuple[int, int] | None = None, crossed: bool = False) -> list[dict]:
    """Follow the film along the half-widths ``bs`` (increasing): each film starts from
    the one before, moved with the ruled band's change, and is relaxed by plain Newton
    sweeps, which follow the branch past a loss of stability (the lowest eigenvalue then
    negative). The mesh is that of the first ``b`` throughout. Stops at the first film
    that does not converge (past a fold, or Evolver failing)."""
    counts = counts or counts_for_edge(bs[0], w, edge)
    rows: list[dict] = []
    prev_b, prev = None, None
    for b in bs:
        start, angles = None, None
        if prev is not None:
            shift = (mobius_mesh(b, w, *counts, crossed).mesh.points
                     - mobius_mesh(prev_b, w, *counts, crossed).mesh.points)
            start, angles = prev["points"] + shift, prev.get("spb_angles")
        try:
            r = solve(MobiusSolve(b, w, edge, counts, spb=spb, start_points=start,
                                  start_angles=angles, crossed=crossed))
        except EvolverError as exc:
            log.info("b = %g: Evolver failed: %s", b, str(exc).splitlines()[0])
            break
        rows.append(r)
        if not r["converged"]:
            break
        prev_b, prev = b, r
    return rows


def _plain(r: dict) -> dict:
    return {k: v for k, v in r.items() if k not in ("points", "spb_angles")}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.mobius_static",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "mobius_static")
    p.add_argument("--b", type=float, default=0.5, help="half-width of the w -> 0 table")
    p.add_argument("--w", type=float, nargs="+", default=[0.08, 0.04, 0.02, 0.01])
    p.add_argument("--edge", type=float, default=0.05)
    p.add_argument("--widths", type=float, nargs="+",
                   default=[0.5, 0.6, 0.65, 0.68, 0.7, 0.705, 0.71, 0.715, 0.72, 0.725, 0.73],
                   help="half-widths of the continuation (increasing)")
    p.add_argument("--continuation-w", type=float, nargs="+", default=[0.0, 0.05])
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    wire = solve(MobiusSolve(args.b, 0.0, args.edge, spb="held"))
    limit = [_plain(wire)]
    log.info("b %.3f wire: area %.6f lowest %.4f (Evolver %.4f)", args.b, wire["area"],
             wire["eigenvalues_held"][0], wire["evolver_eigenvalue_held"])
    for w in args.w:
        for spb in ("free", "held"):
            r = solve(MobiusSolve(args.b, w, args.edge, spb=spb))
            limit.append(_plain(r))
            log.info("b %.3f w %.3f %-4s V %5d area %.6f (wire - area)/w %.4f |cos Psi| %.1e "
                     "lowest free %s held %.4f", args.b, w, spb, r["vertices"], r["area"],
                     (wire["area"] - r["area"]) / w, r["cos_psi_max"],
                     r.get("eigenvalues_free", [math.nan])[0], r["eigenvalues_held"][0])
    branches = {}
    for w in args.continuation_w:
        rows = continuation(args.widths, w, args.edge, "free" if w > 0 else "held")
        branches[str(w)] = [_plain(r) for r in rows]
        for r in rows:
            log.info("w %.3f b %.3f V %5d area %.6f lowest free %s held %.4f converged %s", w,
                     r["half_width"], r["vertices"], r["area"],
                     r.get("eigenvalues_free", [math.nan])[0], r["eigenvalues_held"][0],
                     r["converged"])
    fmt.make_output_dir(args.out)
    write_json(args.out / fmt.SUMMARY, {"edge": args.edge, "limit_w_to_zero": limit,
                                         "continuation": branches})
    print(f"wrote {args.out / fmt.SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
