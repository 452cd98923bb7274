"""Static solve of the film between two rings of wire of finite thickness (tori), its
SPBs sliding freely on the wires: relax in Evolver, report the neck, the area, the
contact angle on each wire and the lowest eigenvalue of the area Hessian.

A prototype of the tube system for the step engine (which will own the session and the
relaxation loop): it drives :class:`orchestrate.evolver.surface.Surface` directly. The
film is relaxed by Newton sweeps with a line search (``hessian_seek``: it never raises
the area, so that beyond the fold the film runs away instead of jumping to the unstable
branch) until a sweep changes it by less than :data:`SEEK_DONE`, then by plain Newton
sweeps (``hessian``, quadratic convergence) until one sweep moves no vertex by more than
``tolerance`` mean edge lengths and changes no ``cos Psi`` by more than ``tolerance``. Evolver's ``hessian`` on vertices
of a level-set constraint includes the constraint's curvature (the second-order
correction ``-grad g (grad g . grad g)^-1 (P^T D^2 g P)`` contracted with the energy
gradient: ``hessian.c``, the vertex ``conhess``; the manual's eigenvalue tutorial: "The
curvature of the feasible set can have an effect on H, but this is taken care of
automatically"): on the tori this is the boundary term ``1/w`` of the second variation.
Lengths in ``R``; the area of the whole film over ``2 pi R^2``.
"""

from __future__ import annotations

import logging
import math
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from orchestrate.evolver.driver import Evolver, EvolverError
from orchestrate.evolver.surface import Surface
from orchestrate.evolver.tube_render import render_tube_catenoid
from orchestrate.physics.contact import contact_angles
from orchestrate.physics.measure import ring_neck_radius
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import spb_chains
from orchestrate.physics.tube import fold, tube_catenoid
from orchestrate.physics.tube_mesh import (stretch_onto_tubes, tube_catenoid_mesh, tube_labels,
                                           tube_walls)

log = logging.getLogger(__name__)

#: The largest sweep change (mean edges, cos Psi) at which the line-searched sweeps give
#: way to plain Newton sweeps (see :func:`_relax_and_measure`).
SEEK_DONE = 1e-4

#: Parts of the whole film each mirror count stores (area of the whole = stored x this).
_COPIES = {0: 1, 1: 2, 2: 4, 3: 8}


@dataclass(frozen=True)
class TubeSolve:
    """What to solve: tubes of radius ``tube_radius`` with centres at ``z = +-half_separation``
    (R), the stored part within ``mirrors``, meshed at ``edge`` (or ``counts`` = (rows,
    columns)); ``start``: the half-separation of the exact film the mesh starts from
    (default: ``half_separation`` itself, or the fold's when beyond it)."""

    half_separation: float
    tube_radius: float
    mirrors: frozenset[str] = frozenset("xyz")
    edge: float = 0.05
    counts: tuple[int, int] | None = None
    branch: str = "stable"
    start: float | None = None
    method: str = "hessian_seek"
    tolerance: float = 1e-9
    max_sweeps: int = 40
    eigenvalue: bool = True
    timeout: float = 300.0
    keep_mesh: bool = False  # put the relaxed mesh into the report ("mesh")


def start_mesh(job: TubeSolve) -> tuple[Mesh, str]:
    """The starting mesh and a phrase saying what it is."""
    f = fold(job.tube_radius)
    d0 = job.start if job.start is not None else min(job.half_separation, f.half_separation)
    shape = tube_catenoid(d0, job.tube_radius, job.branch)
    mesh = tube_catenoid_mesh(shape, job.mirrors, job.edge, job.counts)
    if d0 == job.half_separation:
        return mesh, f"the exact free film ({job.branch} branch)"
    return (stretch_onto_tubes(mesh, job.half_separation, job.tube_radius, job.mirrors),
            f"the exact free film at d = {d0!r} ({job.branch} branch) scaled in z onto the tubes")


def solve(job: TubeSolve, workdir: Path | None = None, log_path: Path | None = None) -> dict:
    """Relax the film of ``job`` in Evolver and report it (keys in the module docstring
    of :mod:`orchestrate.studies.tube_catenoid`)."""
    t0 = time.monotonic()
    mesh, what = start_mesh(job)
    with tempfile.TemporaryDirectory(prefix="tube-") as tmp:
        wd = Path(workdir or tmp)
        fe = wd / "tube_catenoid.fe"
        fe.write_text(render_tube_catenoid(mesh, job.half_separation, job.tube_radius,
                                           job.mirrors, start=what))
        labels = tube_labels(job.mirrors)
        ev = Evolver(fe, log_path=log_path, timeout=job.timeout)
        try:
            surface = Surface(ev, labels)
            report = _relax_and_measure(job, surface)
            report["evolver_cpu_s"] = ev.cpu_seconds()
            surface.close()
        finally:
            ev.close()
    report.update(half_separation=job.half_separation, tube_radius=job.tube_radius,
                  mirrors="".join(sorted(job.mirrors)), edge=job.edge, start=what,
                  seconds=time.monotonic() - t0)
    f = fold(job.tube_radius)
    if job.tube_radius < job.half_separation <= f.half_separation:
        exact = tube_catenoid(job.half_separation, job.tube_radius, job.branch)
        report["exact_neck_radius"] = exact.neck_radius
        report["exact_area_norm"] = exact.area_norm
        report["neck_error"] = report["neck_radius"] - exact.neck_radius
    report["exact_d_critical"] = f.half_separation
    return report


def _relax_and_measure(job: TubeSolve, surface: Surface) -> dict:
    walls = tube_walls(job.half_separation, job.tube_radius, job.mirrors)
    mesh = surface.export()
    cos_before = _cos_psi(mesh, walls)
    residual, sweeps, indefinite = math.inf, 0, 0
    method = job.method
    while sweeps < job.max_sweeps:
        try:
            bad, new = surface.relax_and_export(method)
        except EvolverError as exc:  # the film ran away (beyond the fold): not converged
            log.info("relaxation failed after %d sweeps: %s", sweeps, str(exc).splitlines()[0])
            return {"status": f"failed after {sweeps} sweeps", "converged": False,
                    "neck_radius": math.nan, "area_norm": math.nan, "cos_psi_max": math.nan,
                    "lowest_eigenvalue": math.nan, "vertices": len(mesh.points),
                    "sweeps": sweeps, "residual": residual}
        sweeps += 1
        indefinite += bool(bad)
        cos_now = _cos_psi(new, walls)
        change = _change(mesh, new, cos_before, cos_now)
        mesh, cos_before = new, cos_now
        if method == "hessian":
            residual = change
            if residual <= job.tolerance:
                break
        elif change <= SEEK_DONE:
            # hessian_seek's line search stops moving (a step of exactly zero) once the
            # area's change is below rounding, with the film still ~1e-5 off near the
            # fold: a zero step is not convergence. Newton's full steps finish from here.
            method = "hessian"
    converged = residual <= job.tolerance and np.isfinite(mesh.points).all()
    report = {
        "status": "ok" if converged else f"not converged: residual {residual:.3g} after "
                                         f"{sweeps} sweeps",
        "converged": bool(converged),
        "neck_radius": ring_neck_radius(mesh),
        "area_norm": mesh.area() * _COPIES[len(job.mirrors)] / (2 * math.pi),
        "cos_psi_max": float(np.abs(cos_before).max()) if cos_before.size else math.nan,
        "vertices": len(mesh.points), "facets": len(mesh.faces),
        "sweeps": sweeps, "indefinite_sweeps": indefinite, "residual": residual,
        "spb_off_tube": max(float(np.abs(w.level(mesh.points[mesh.on_constraint(w.label)])).max())
                            for w in walls),
        "inside_wire": max(float(max(0.0, -w.gap(mesh.points).min())) for w in walls),
    }
    if job.keep_mesh:
        report["mesh"] = mesh
    if job.eigenvalue:
        try:
            report["lowest_eigenvalue"] = surface.lowest_eigenvalue() if converged else math.nan
        except EvolverError as exc:
            report["lowest_eigenvalue"] = math.nan
            report["eigenvalue_error"] = str(exc).splitlines()[0]
    return report


def _cos_psi(mesh: Mesh, walls) -> np.ndarray:
    """``cos Psi`` at every SPB vertex on every wall, chain after chain."""
    parts = []
    with np.errstate(invalid="ignore", divide="ignore"):  # a film that ran away: nan
        for wall in walls:
            for c in contact_angles(mesh, spb_chains(mesh, wall.label), wall):
                parts.append(c.cos_psi)
    return np.concatenate(parts) if parts else np.zeros(0)


def _change(before: Mesh, after: Mesh, cos_before: np.ndarray, cos_after: np.ndarray) -> float:
    """Largest vertex move over one sweep in mean edge lengths, or largest change of
    ``cos Psi``, whichever is larger (inf when the topology changed)."""
    if before.points.shape != after.points.shape or cos_before.shape != cos_after.shape:
        return math.inf
    e = after.edges
    mean_edge = float(np.mean(np.linalg.norm(after.points[e[:, 1]] - after.points[e[:, 0]],
                                             axis=1)))
    moved = float(np.max(np.linalg.norm(after.points - before.points, axis=1))) / mean_edge
    dcos = float(np.max(np.abs(cos_after - cos_before))) if cos_after.size else 0.0
    return max(moved, dcos) if math.isfinite(moved) else math.inf


