"""A film between two coaxial rings (``geometry.kind = "catenoid"``), relaxed once.

The static system: a scene without ``[friction]``. With a ``[plate]`` the SPB slides
freely on the plate face (the film then meets it at ``Psi = pi/2``), or with
``geometry.start = "exact_catenoid"`` is held where the plate face cuts the exact
catenoid. The film is relaxed (``relax.method`` sweeps) until one sweep changes no
vertex by more than ``relax.tolerance`` mean edge lengths and no ``cos Psi`` by more
than ``relax.tolerance``; the stretch, if declared, is applied first.

With ``[rings] tube_radius = w > 0`` the rings are wires of finite thickness (tori): the
film, stored above the mirror ``z = 0``, meets the top tube along an SPB that slides
freely on it (constraint ``tube_top``, :class:`orchestrate.physics.torus.Torus`), and
``geometry.half_separation`` is the half-distance of the tube centres; the start is the
exact free film of :mod:`orchestrate.physics.tube` on its own mesh
(:func:`orchestrate.physics.tube_mesh.tube_catenoid_mesh`).

``summary.json``: ``area_norm`` (whole-film area over ``2 pi R^2`` for a catenoid, over
``pi R^2`` for a hemicatenoid), ``neck_radius`` (R), ``vertices``, ``facets``,
``wall_s``, ``lowest_eigenvalue`` (of the area Hessian for normal motions, with
Evolver's linear metric, so it approximates the Jacobi operator's eigenvalue in
``1/R^2``; negative = unstable; on tubes it carries the wire's curvature, the boundary
term ``1/w`` of the second variation, since Evolver's Hessian includes a level-set
constraint's curvature), and the exact film's values for comparison (on tubes also
``tube_radius``, ``exact_lowest_eigenvalue`` and ``exact_d_critical``, the fold).

:class:`CatenoidFilm` is what this and the hemicatenoid's collapse
(:mod:`orchestrate.systems.hemicatenoid`) share: the initial film, a structured
triangulation of the exact catenoid at the scene's half-separation
(:func:`orchestrate.physics.mesh.catenoid_mesh`) on the scene's domain (mirrors,
plate), and its datafile. Lengths in ``R``.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.render import render_scene
from orchestrate.evolver.surface import Surface
from orchestrate.physics import measure
from orchestrate.physics.catenoid import D_CRITICAL, catenoid
from orchestrate.physics.mesh import Mesh, catenoid_mesh
from orchestrate.physics.tube import fold, lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import tube_catenoid_mesh
from orchestrate.evolver.session import Session
from orchestrate.run.film import Film
from orchestrate.run.rundir import RunDir, update_meta
from orchestrate.run.start import (adopt_datafile, blame_hand_edited, read_geometry,
                                   write_film_datafile)
from orchestrate.run.system import System
from orchestrate.scene import Scene
from orchestrate.systems import register

log = logging.getLogger(__name__)


class CatenoidFilm(System):
    """The film between two coaxial rings, starting on the exact catenoid."""

    kind = "catenoid"
    #: ``tuber``: the rings' wire radius, on tubes
    datafile_parameters = {**System.datafile_parameters, "tuber": "rings.tube_radius"}

    def initial_mesh(self) -> Mesh:
        """The structured mesh on the exact catenoid at the scene's half-separation (on
        tubes, the exact free film's; ``mesh.z_grading`` applies to rings alone)."""
        sc = self.scene
        if tube_radius(sc):
            shape = tube_catenoid(sc.geometry.half_separation, tube_radius(sc),
                                  sc.geometry.branch)
            return tube_catenoid_mesh(shape, frozenset(sc.symmetry.mirrors), sc.mesh.edge)
        shape = catenoid(sc.geometry.half_separation, sc.geometry.branch)
        return catenoid_mesh(shape, sc.domain, sc.mesh.edge, sc.mesh.z_grading)

    def initial_datafile(self) -> str:
        g, w = self.scene.geometry, tube_radius(self.scene)
        film = f"free film between tubes of radius {w}" if w else "catenoid"
        return render_scene(self.scene, self.initial_mesh(), zring=g.half_separation,
                            start=f"the exact {g.branch} {film} at d/R = "
                                  f"{g.half_separation}, edge {self.scene.mesh.edge} R")

    def adopted(self, surface: Surface) -> None:
        if self.scene.plate is not None:
            ring_onto_plate(surface, self.scene.plate_half_thickness)


@register
class StaticCatenoid(CatenoidFilm):
    """The film relaxed once, with its stability (module docstring)."""

    dynamic = False

    def solve(self, rd: RunDir) -> dict:
        """``python -m orchestrate run`` for a static scene: writes ``summary.json``."""
        film = rd.file(fmt.FILM)
        text = write_film_datafile(self, film)
        with blame_hand_edited(self.scene, film):
            report = relax_static(self.scene, film, rd.file(fmt.EVOLVER_LOG), text=text)
        update_meta(rd, datafile=report.get("datafile", {}))
        report["scene"] = self.scene.name
        report["ending"] = "ok" if report["status"] == "ok" else "failed"
        rd.write_json(fmt.SUMMARY, {"format_version": fmt.FORMAT_VERSION, **report})
        return report


def relax_static(scene: Scene, datafile: Path, log_path: Path | None,
                 eigenvalue: bool = True, text: str | None = None) -> dict:
    """Load ``datafile``, stretch, relax to the scene's tolerance; return the report.
    ``text``: the datafile's text, whose geometry PARAMETERs the solve then takes as the
    truth (:func:`orchestrate.run.start.adopt_datafile`; recorded as ``datafile``)."""
    t0 = time.monotonic()
    system = StaticCatenoid(scene)
    session = Session(datafile, scene.domain.labels, log_path, timeout=scene.relax.timeout,
                      factorisation=scene.relax.factorisation, wall=scene.wall)
    record = None
    try:
        surface = session.surface
        if text is not None:
            keys = system.datafile_parameters
            scene, record = adopt_datafile(scene, read_geometry(surface, keys), text,
                                           f"{datafile} (rendered from the scene)", keys)
            system.scene = scene
            system.adopted(surface)
        if scene.plate is not None:
            # "relaxed": the SPB slides freely; "exact_catenoid": held where the plate
            # face cuts the exact catenoid (then cos Psi = t/(2r), not an equilibrium)
            surface.fix_plate(scene.geometry.start == "exact_catenoid")
        if scene.stretch.factor:
            surface.stretch(scene.stretch.factor)
            # the rings (and a tube wall with them) are where the stretch put them
            scene = dataclasses.replace(scene, geometry=dataclasses.replace(
                scene.geometry, half_separation=surface.scalar("zring")))
        film = Film(scene, session)
        stats = film.relax(force_check=True, min_sweeps=2)
        mesh = film.mesh
        scale = measure.area_scale(scene.symmetry.mirrors, scene.plate is not None)
        neck = (measure.neck_radius(mesh, film.chains) if scene.plate is not None
                else measure.ring_neck_radius(mesh))
        cmin, cmax = measure.cos_psi_range(film.contacts, mesh)
        report = {
            "status": _status(scene, stats.residual, stats.iterations, neck),
            "area_norm": mesh.area() * scale,
            "neck_radius": neck,
            "vertices": len(mesh.points), "facets": len(mesh.faces),
            "relax_iterations": stats.iterations, "relax_residual": stats.residual,
            "relax_method": scene.relax.method,
            "half_separation": surface.scalar("zring"),
            "cos_psi_min": cmin, "cos_psi_max": cmax,
            "edge": scene.mesh.edge,
            "thickness": scene.plate.thickness if scene.plate is not None else None,
        }
        if record is not None:
            report["datafile"] = record
        if eigenvalue:
            # the Hessian says whether an equilibrium is stable; a film that did not
            # converge is none, and a pinched neck (facets of no area at the axis) makes
            # the Hessian singular, where Evolver's eigensolver fails ("50 Jacobi
            # iterations", NaN): no eigenvalue then, the status says why
            report["lowest_eigenvalue"] = (surface.lowest_eigenvalue()
                                           if report["status"] == "ok" else None)
        report["evolver_cpu_s"] = session.evolver.cpu_seconds()
    finally:
        session.close()
    d, w = report["half_separation"], tube_radius(scene)
    if w:
        report.update(exact_tube_film(d, w, scene.geometry.branch))
    elif 0 < d <= D_CRITICAL:
        exact = catenoid(d, scene.geometry.branch)
        report["exact_area_norm"] = exact.area_norm
        report["exact_neck_radius"] = exact.neck_radius
    report["wall_s"] = time.monotonic() - t0
    return report


def _status(scene: Scene, residual: float, sweeps: int, neck: float) -> str:
    """``"ok"``, or why the relaxed film is no equilibrium: not converged, or its neck
    pinched (below ``stop.pinch_radius``: beyond the fold no catenoid exists and the
    neck runs to the axis, where the sweeps stall and a stalled sweep moves nothing)."""
    if neck < scene.stop.pinch_radius:
        return (f"neck pinched: radius {neck:.3g} R < stop.pinch_radius "
                f"{scene.stop.pinch_radius:g} R after {sweeps} sweeps (no catenoid here)")
    if not residual <= scene.relax.tolerance:
        return (f"not converged: residual {residual:.3g} > {scene.relax.tolerance:g} "
                f"after {sweeps} sweeps")
    return "ok"


def tube_radius(scene: Scene) -> float:
    """The rings' wire radius ``w`` (R): 0 for a wire of zero thickness."""
    return scene.rings.tube_radius if scene.rings is not None else 0.0


def exact_tube_film(d: float, w: float, branch: str) -> dict:
    """The summary's exact values for the film between tubes of radius ``w`` at tube
    centres ``z = +-d`` (R): the fold ``exact_d_critical`` always, and where the free
    film exists its area, neck and lowest eigenvalue (the second variation with the
    wire's curvature term, :func:`orchestrate.physics.tube.lowest_eigenvalue`)."""
    out = {"tube_radius": w, "exact_d_critical": fold(w).half_separation}
    if w < d <= out["exact_d_critical"]:
        exact = tube_catenoid(d, w, branch)
        out.update(exact_area_norm=exact.area_norm, exact_neck_radius=exact.neck_radius,
                   exact_lowest_eigenvalue=lowest_eigenvalue(exact))
    return out


def ring_onto_plate(surface: Surface, half_thickness: float) -> int:
    """Move the ring vertices that lie below the plate face ``y = half_thickness`` onto it
    (to the ring angle where the ring meets the face): a datafile whose ``thick`` was
    edited still has its ring's ends where the old face was. Returns how many moved."""
    mesh = surface.export()
    low = np.flatnonzero((mesh.ring > 0) & (mesh.points[:, 1] < half_thickness - 1e-12))
    if len(low):
        phi = math.asin(min(1.0, half_thickness))  # the ring radius is 1
        params = np.where(mesh.points[low, 0] >= 0, phi, math.pi - phi)
        surface.set_ring_parameters(mesh.ids[low], params)
        log.warning("moved %d ring vertices up to the plate face y = %g R (the datafile's "
                    "thick/2)", len(low), half_thickness)
    return len(low)
