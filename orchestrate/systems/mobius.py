"""The one-sided (Möbius) film on the boundary of a band (``geometry.kind = "mobius"``),
its SPB on a tube around that curve: a static solve, with the SPB free or held.

The frame, the wire and the solve are the scene's ``[mobius]`` section
(:mod:`orchestrate.scene.mobius`). The start is the ruled band
(:mod:`orchestrate.physics.mobius_mesh`), or a film given (a continuation). Evolver holds
every SPB vertex fixed (on the datafile's two-parameter boundary ``tube``, by the tube's
``fix_spb`` of ``evolver/curve_tube.cmd``, or on the wire) and relaxes the interior by
Newton sweeps along each vertex's normal *line* (``hessian_normal_one``: a one-sided film
has no consistent normal vector): line-searched sweeps (``hessian_seek``) from the ruled
band until a sweep moves no vertex by more than ``1e-4`` mean edges, then plain ones
until ``relax.tolerance`` (a continuation: plain ones only, which follow an unstable
film too). A free SPB is then moved by Newton's method in Python: the reduced area
Hessian of :mod:`orchestrate.physics.area_hessian` (interior along normal lines, each
SPB vertex along its in-wall normal ``N`` with the tube's curvature term) gives the step
of the SPB vertices (the Schur complement on them), which go back onto the tube by its
nearest-point projection and into Evolver as boundary parameters, and the interior is
relaxed again; until every ``|cos Psi|`` is below ``mobius.cos_tolerance``. (A vertex
free on Evolver's two-parameter boundary also slides *along* the SPB, a motion of the
mesh alone that the discrete area barely resists: free there, the Newton steps run
away.)

Outputs: ``summary.json`` (:data:`analysis.kernel.tube_format.MOBIUS_SUMMARY_KEYS`: the area, the
contact angle, the SPB's angles around the tube, the lowest eigenvalues of the reduced
Hessian with the SPB free and held, Evolver's own for the held film, the film's neck
and where the lowest mode peaks), ``spb_loop.csv`` (the SPB with ``cos Psi``) and the
relaxed film ``mobius_film.dmp``. Lengths in ``R``, areas in ``R^2``, eigenvalues in
``1/R^2``.
"""

from __future__ import annotations

import logging
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from analysis.kernel.tube_format import MOBIUS_SPB_COLUMNS
from orchestrate.evolver.driver import pack_statements
from orchestrate.evolver.mobius_render import render_mobius
from orchestrate.evolver.session import Session
from orchestrate.evolver.surface import Surface
from orchestrate.paths import command_file
from orchestrate.physics.area_hessian import WallVertices, reduced_hessian
from orchestrate.physics.curve_tube import CurveTube
from orchestrate.physics.measure import ray_crossings
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.mobius_mesh import MobiusMesh, mobius_mesh
from orchestrate.physics.spb_loop import loop_contact_angles, spb_loop
from orchestrate.run.rundir import CsvLog, RunDir, update_meta
from orchestrate.run.start import write_film_datafile
from orchestrate.run.system import System
from orchestrate.scene import Scene
from orchestrate.systems import register

log = logging.getLogger(__name__)

#: The largest sweep change (mean edges) at which line-searched sweeps give way to plain
#: Newton sweeps: ``hessian_seek`` takes a step of exactly zero once the area's change is
#: below rounding, which is not convergence.
SEEK_DONE = 1e-4


@dataclass(frozen=True)
class FilmStart:
    """A start other than the ruled band: every vertex's position in the ruled band's
    order (R), and the SPB's angles around the tube (None: ``v = pi``)."""

    points: np.ndarray
    angles: np.ndarray | None = None


def start_mesh(scene: Scene, start: FilmStart | None = None) -> MobiusMesh:
    """The ruled band of the scene's ``[mobius]`` at ``mesh.edge`` (or ``start``'s film on
    its mesh), its SPB fixed where the datafile puts it."""
    m = scene.mobius
    n_u, n_s = m.counts(scene.mesh.edge)
    mm = mobius_mesh(m.half_width, m.tube_radius, n_u, n_s, m.crossed, int(m.half_twists),
                     (m.grading_around, m.grading_across))
    mm.mesh.fixed[mm.on_spb] = m.tube_radius == 0  # the wire is the film's fixed boundary
    if start is not None:
        mm.mesh.points[:] = start.points
        tube = m.tube()
        if tube is not None and start.angles is not None:
            spb = mm.on_spb
            mm.params[spb, 1] = start.angles
            mm.mesh.points[spb] = tube.surface_point(mm.params[spb, 0], mm.params[spb, 1])
    return mm


def datafile(scene: Scene, start: FilmStart | None = None) -> str:
    """The datafile of the start (:func:`start_mesh`)."""
    m = scene.mobius
    what = "the film given" if start is not None else "the ruled band"
    return render_mobius(start_mesh(scene, start), m.half_width, m.tube_radius,
                         int(m.half_twists), name=scene.name, source=f"scene {scene.path}",
                         start=f"{what}, edge {scene.mesh.edge} R")


@register
class MobiusFilm(System):
    """The one-sided film on a band's boundary, relaxed once (module docstring)."""

    kind = "mobius"
    dynamic = False
    datafile_parameters = {"bw": "mobius.half_width", "tuber": "mobius.tube_radius",
                           "ringr": ""}

    def initial_datafile(self) -> str:
        return datafile(self.scene)

    def solve(self, rd: RunDir) -> dict:
        """``python -m orchestrate run`` for a Möbius scene: writes ``summary.json``,
        ``spb_loop.csv`` and ``mobius_film.dmp``."""
        path = rd.file(fmt.FILM)
        write_film_datafile(self, path)
        report = solve_mobius(self.scene, path, rd.file(fmt.EVOLVER_LOG), rd)
        update_meta(rd, datafile={"source": str(self.scene.datafile or path)})
        report = {k: v for k, v in report.items() if k not in ("points", "spb_angles")}
        rd.write_json(fmt.SUMMARY, {"format_version": fmt.FORMAT_VERSION, "scene": self.scene.name,
                                    "kind": self.kind, **report})
        return report


def solve_mobius(scene: Scene, path: Path, log_path: Path | None,
                 rd: RunDir | None = None, start: FilmStart | None = None) -> dict:
    """Relax the film of the datafile ``path`` (written from ``scene``; ``start``: a
    continuation's, relaxed by plain Newton sweeps only) and report it; with ``rd`` also
    write its SPB and its dump there. The report holds ``points`` and ``spb_angles``
    (the relaxed film, a continuation's next start) beside the summary's keys."""
    t0 = time.monotonic()
    m = scene.mobius
    tube = m.tube()
    session = Session(path, (), log_path, wall=None, timeout=scene.relax.timeout,
                      factorisation=scene.relax.factorisation)
    try:
        surface = session.surface
        surface.ev.run("hessian_normal_one on", what="normal lines (a one-sided film)")
        if tube is not None:
            surface.ev.run(f'quietload on; read "{command_file(tube.commands)}"',
                           what=f"loading evolver/{tube.commands}")
            surface.ev.run("fix_spb", what="the SPB held while the film relaxes")
        report = _solve_in(scene, surface, tube, plain=start is not None)
        mesh, loop = report.pop("_loop")
        if rd is not None:
            _write(rd, surface, mesh, loop, tube)
        report["evolver_cpu_s"] = session.evolver.cpu_seconds()
    finally:
        session.close()
    ok = report["converged"]
    cos = report["cos_psi_max"]
    report.update(status="ok" if ok else f"not converged: residual {report['relax_residual']:.3g}"
                  + (f", max |cos Psi| {cos:.3g}" if cos is not None else ""),
                  ending="ok" if ok else "failed",
                  half_width=m.half_width, half_twists=m.half_twists, tube_radius=m.tube_radius,
                  spb=m.spb, edge=scene.mesh.edge, wall_s=time.monotonic() - t0)
    return report


def relax_interior(scene: Scene, surface: Surface, plain: bool) -> tuple[Mesh, float, int]:
    """Relax the interior with the SPB held (module docstring): returns the film, the
    last sweep's largest vertex move in mean edges and the sweeps."""
    r = scene.relax
    mesh = surface.export()
    sweeps, residual, method = 0, math.inf, "hessian" if plain else "hessian_seek"
    while sweeps < r.max_iterations:
        _, new = surface.relax_and_export(method)
        sweeps += 1
        e = new.edges
        mean_edge = float(np.mean(np.linalg.norm(new.points[e[:, 1]] - new.points[e[:, 0]],
                                                 axis=1)))
        change = float(np.max(np.linalg.norm(new.points - mesh.points, axis=1))) / mean_edge
        mesh = new
        if not np.isfinite(mesh.points).all():
            raise ValueError("the film has non-finite vertex coordinates")
        if method == "hessian":
            residual = change
            if residual <= r.tolerance:
                break
        elif change <= SEEK_DONE:
            method = "hessian"
    return mesh, residual, sweeps


def _solve_in(scene: Scene, surface: Surface, tube: CurveTube | None, plain: bool) -> dict:
    m = scene.mobius
    mesh, residual, sweeps = relax_interior(scene, surface, plain)
    on_spb = mesh.ring > 0
    loop = spb_loop(mesh, on_spb)
    newton, cos_max = 0, math.nan
    while tube is not None:
        c = loop_contact_angles(mesh, loop, tube)
        cos_max = float(np.abs(c.cos_psi).max())
        if m.spb == "held" or cos_max < m.cos_tolerance or newton >= m.max_newton:
            break
        rh = reduced_hessian(mesh, [WallVertices(tube, loop, c.normal)],
                             np.zeros(len(mesh.points), bool))
        step = rh.newton_step(only=np.isin(rh.owner, loop))
        where = {v: k for k, v in enumerate(rh.owner)}
        delta = np.array([step[where[v]] for v in loop])
        local = np.linalg.norm(mesh.points[np.roll(loop, -1)] - mesh.points[loop], axis=1)
        delta = np.clip(delta, -0.3 * local, 0.3 * local)  # at most 0.3 edges a step
        target = tube.project(mesh.points[loop] + delta[:, None] * c.normal)
        set_spb(surface, mesh.ids[loop], tube.surface_parameters(target), "SPB Newton step")
        mesh, residual, s = relax_interior(scene, surface, plain=True)
        sweeps += s
        newton += 1
    converged = residual <= scene.relax.tolerance and (
        tube is None or m.spb == "held" or cos_max < m.cos_tolerance)
    report = {"area": mesh.area(), "points": mesh.points, "vertices": len(mesh.points),
              "facets": len(mesh.faces), "relax_residual": residual, "sweeps": sweeps,
              "spb_newton_steps": newton, "cos_psi_max": cos_max if tube else None,
              "spb_vertices": len(loop), "converged": bool(converged),
              "axis_crossing": axis_crossing(mesh)}
    report["_loop"] = (mesh, loop)
    if not converged:  # a film that ran away (past a fold): its spectrum says nothing
        report.update(lowest_eigenvalue=math.nan, eigenvalues_held=[], mode_peak=None,
                      evolver_eigenvalue_held=math.nan)
        return report
    held = reduced_hessian(mesh, [], on_spb)
    values, modes = held.lowest_modes(m.eigenvalues)
    report["eigenvalues_held"] = values.tolist()
    lowest = (values[0], modes[:, 0], held)
    if tube is not None:
        v = tube.surface_parameters(mesh.points[loop])[:, 1]
        report["spb_angles"] = tube.surface_parameters(mesh.points[on_spb])[:, 1]
        report["spb_angle_min"], report["spb_angle_max"] = float(v.min()), float(v.max())
        report["spb_gap_max"] = float(np.abs(tube.gap(mesh.points[loop])).max())
        c = loop_contact_angles(mesh, loop, tube)
        free = reduced_hessian(mesh, [WallVertices(tube, loop, c.normal)],
                               np.zeros(len(mesh.points), bool))
        fvalues, fmodes = free.lowest_modes(m.eigenvalues)
        report["eigenvalues_free"] = fvalues.tolist()
        if m.spb == "free":
            lowest = (fvalues[0], fmodes[:, 0], free)
    value, mode, basis = lowest
    report["lowest_eigenvalue"] = float(value)
    report["mode_peak"] = mesh.points[basis.owner[int(np.argmax(np.abs(mode)))]].tolist()
    out = surface.ev.run("lowest_eigenvalue")
    found = re.search(r"@EIG (\S+)", out)
    report["evolver_eigenvalue_held"] = float(found.group(1)) if found else math.nan
    return report


def set_spb(surface: Surface, ids: np.ndarray, params: np.ndarray, what: str) -> None:
    """Put the SPB vertices ``ids`` at the tube parameters ``params`` (rows ``U, v``)."""
    stmts = [f"set vertex[{i}] p1 {t!r}; set vertex[{i}] p2 {v!r}"
             for i, (t, v) in zip(ids.tolist(), params.tolist())]
    surface.ev.run(pack_statements(stmts) + "\nrecalc", what=what)


def axis_crossing(mesh: Mesh) -> float | None:
    """Where the film crosses the negative ``x`` axis nearest the axis, as a distance
    from it (R): the middle of the band at ``u = pi``, where the standard band's film
    forms its neck as the band widens (None if it does not cross there)."""
    t = ray_crossings(mesh, np.zeros(3), np.array([-1.0, 0.0, 0.0]))
    return float(t[0]) if len(t) else None


def _write(rd: RunDir, surface: Surface, mesh: Mesh, loop: np.ndarray,
           tube: CurveTube | None) -> None:
    """The SPB (``spb_loop.csv``) and the relaxed film (``mobius_film.dmp``)."""
    surface.dump(rd.file(fmt.MOBIUS_FILM))
    out = CsvLog(rd.file(fmt.MOBIUS_SPB), fmt.names(MOBIUS_SPB_COLUMNS), flush_every=10 ** 9)
    p = mesh.points[loop]
    if tube is not None:
        tv = tube.surface_parameters(p)
        cos = loop_contact_angles(mesh, loop, tube).cos_psi
    else:
        tv, cos = np.full((len(loop), 2), math.nan), np.full(len(loop), math.nan)
    for (x, y, z), (u, v), cp in zip(p, tv, cos):
        out.write({"U": float(u), "v": float(v), "x": float(x), "y": float(y), "z": float(z),
                   "cos_psi": float(cp)})
    out.close()
