"""Static solve of a film on a fixed frame (``geometry.kind = "frame"``; Fig 5).

The static system of ``geometry.kind = "frame"``: ``python -m orchestrate run`` calls
:meth:`Frame.solve` (:func:`run_frame`). The contour comes from a hemicatenoid run's ``spb.csv`` at the recorded contour
nearest ``frame.t_minus_tp`` (R/v0), or from a CSV file of ``z, zeta`` (plate
coordinates, R). The film starts on the surface of revolution of a catenoid between
the rings (:func:`orchestrate.physics.frame.start_contour`), whose wire is then moved to
the contour in ``frame.stages`` stages, relaxing after each with the wire held fixed,
as a run moves its SPB (a film lying nearly flat on the plate near the neck cannot be
reached from its surface of revolution in one relaxation); then it relaxes to the
scene's ``[relax]`` tolerance.

Outputs: ``summary.json`` (area over ``pi R^2`` of the whole film, ``cos Psi`` min and
max along the contour, the lowest eigenvalue of the area Hessian: negative = the film
on the frame is unstable; for a contour from a run, the run's own area and ``cos Psi``
at that instant), ``contour.csv`` (``cos Psi`` along the contour, and the run's at the
same ``z``), the relaxed film (``frame_film.dmp``) and the frame as a printable tube
(``frame.stl``, wire radius ``frame.wire_radius``).
"""

from __future__ import annotations

import csv
import json
import math
import resource
import time
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.render import render_scene
from orchestrate.files import write_atomic
from orchestrate.physics import measure
from orchestrate.physics.frame import Contour, ContourShape, frame_wire, start_contour, tube
from orchestrate.physics.mesh import catenoid_mesh
from orchestrate.evolver.session import Session
from orchestrate.run.film import Film
from orchestrate.run.rundir import CsvLog, RunDir
from orchestrate.run.stl import write_stl
from orchestrate.run.system import System
from orchestrate.scene import Scene, SceneError
from orchestrate.systems import register

FRAME_FILM, FRAME_STL = fmt.FRAME_FILM, fmt.FRAME_STL


def source_path(scene: Scene) -> Path:
    f = scene.frame
    p = Path(f.run or f.contour)
    return p if p.is_absolute() else scene.path.parent / p


def contour_from_run(run_dir: Path, t_minus_tp: float) -> tuple[Contour, dict]:
    """The SPB recorded nearest ``t_minus_tp`` (R/v0) in ``run_dir``'s ``spb.csv``, and
    what the run knew of its film then: ``step``, ``t_minus_tp``, ``area_norm``, and
    ``cos Psi`` along the SPB (``z``, ``cos_psi``)."""
    summary = json.loads((run_dir / fmt.SUMMARY).read_text())
    unit = float(summary["time_unit"])
    with open(run_dir / fmt.SPB, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["t_minus_tp"] and r["chain"] == "0"]
    if not rows:
        raise ValueError(f"{run_dir / fmt.SPB}: no SPB contour with t - t_p (did the run pinch?)")
    steps = sorted({int(r["step"]) for r in rows})
    tau = {int(r["step"]): float(r["t_minus_tp"]) / unit for r in rows}
    step = min(steps, key=lambda k: abs(tau[k] - t_minus_tp))
    if tau[step] >= 0:
        raise ValueError(f"{run_dir}: the contour nearest t - t_p = {t_minus_tp} R/v0 is after "
                         "the pinch; a frame needs one from before it")
    mine = [r for r in rows if int(r["step"]) == step]
    z = np.array([float(r["z"]) for r in mine])
    zeta = np.array([float(r["zeta"]) for r in mine])
    cos_psi = np.array([float(r["cos_psi"]) for r in mine])
    with open(run_dir / fmt.TIMESERIES, newline="") as fh:
        area = next(float(r["area_norm"]) for r in csv.DictReader(fh) if int(r["step"]) == step)
    order = np.argsort(z)
    info = {"run": str(run_dir), "run_step": step, "run_t_minus_tp": tau[step],
            "run_area_norm": area, "run_z": z[order], "run_cos_psi": cos_psi[order]}
    return Contour.from_points(z, zeta, f"{run_dir / fmt.SPB} at step {step}"), info


def contour_from_csv(path: Path) -> Contour:
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if not reader.fieldnames or not {"z", "zeta"} <= set(reader.fieldnames):
            raise ValueError(f"{path}: expected a header with the columns z, zeta")
        rows = list(reader)
    try:
        z = np.array([float(r["z"]) for r in rows])
        zeta = np.array([float(r["zeta"]) for r in rows])
    except ValueError as exc:
        raise ValueError(f"{path}: expected numbers in z, zeta ({exc})") from None
    return Contour.from_points(z, zeta, str(path))


def frame_scene_mesh(scene: Scene, contour: Contour):
    """A mesh on the surface of revolution of ``contour``, on the scene's domain."""
    shape = ContourShape(contour, scene.plate_half_thickness)
    return catenoid_mesh(shape, scene.domain, scene.mesh.edge, scene.mesh.z_grading)


def move_wire(film: Film, start: Contour, contour: Contour, fraction: float) -> None:
    """Move the wire (SPB) vertices to ``x = (1 - fraction) zeta_start(z) + fraction
    zeta(z)`` and relax."""
    idx, _ = film.movable()
    target = film.mesh.points[idx].copy()
    z = target[:, 2]
    target[:, 0] = (1 - fraction) * start.zeta_at(z) + fraction * contour.zeta_at(z)
    film.move_spb(target)


def snap_to_contour(film: Film, contour: Contour) -> None:
    """Put every wire (SPB) vertex off the rings at ``x = zeta(z)`` on the contour."""
    idx = np.concatenate([ca.chain.vertices[ca.chain.movable(film.mesh)]
                          for ca in film.contacts])
    p = film.mesh.points[idx].copy()
    p[:, 0] = contour.zeta_at(p[:, 2])
    film.surface.set_positions(film.mesh.ids[idx], p, axes="xz")
    film.refresh()


def check_domain(scene: Scene, contour: Contour) -> None:
    if "z" in scene.symmetry.mirrors and not contour.symmetric:
        raise ValueError(f"{scene.path}: symmetry.mirrors: the contour is not symmetric in "
                         'z = 0; drop the "z" mirror')


def read_contour(scene: Scene) -> tuple[Contour, dict]:
    """The scene's contour, and what its run knew (empty for a CSV contour)."""
    if scene.frame.run:
        run_dir = source_path(scene)
        if not (run_dir / fmt.SPB).is_file():
            raise SceneError(scene.path, "frame.run", "a run directory with spb.csv (run it "
                             "first: make runs/<its scene>/.complete)", str(run_dir))
        return contour_from_run(run_dir, scene.frame.t_minus_tp)
    return contour_from_csv(source_path(scene)), {}


@register
class Frame(System):
    """A film on a fixed frame, solved once (module docstring)."""

    kind = "frame"
    dynamic = False

    def initial_datafile(self) -> str:
        return frame_datafile(self.scene)

    def solve(self, rd: RunDir) -> dict:
        return run_frame(self.scene, rd)


def frame_datafile(scene: Scene, contour: Contour | None = None) -> str:
    """The datafile a frame's solve starts from (what ``render`` writes): the catenoid
    between the frame's rings, whose wire the solve then moves to the contour."""
    contour = contour or read_contour(scene)[0]
    d = contour.half_separation
    mesh = frame_scene_mesh(scene, start_contour(d, scene.plate_half_thickness))
    return render_scene(scene, mesh, zring=d,
                        start=f"the surface of revolution of a catenoid's contour, to be "
                              f"moved to the contour from {source_path(scene)} (a fixed "
                              "wire)")


def run_frame(scene: Scene, rd: RunDir) -> dict:
    """Solve the film on the scene's frame; write the outputs; return the summary."""
    t0, cpu0 = time.monotonic(), _cpu()
    contour, info = read_contour(scene)
    check_domain(scene, contour)
    d = contour.half_separation
    start = start_contour(d, scene.plate_half_thickness)
    datafile = rd.file(fmt.FILM)
    write_atomic(datafile, frame_datafile(scene, contour))
    session = Session(datafile, scene.domain.labels, rd.file(fmt.EVOLVER_LOG),
                      timeout=scene.relax.timeout, wall=scene.wall)
    try:
        session.surface.fix_plate(True)  # the contour is a wire
        film = Film(scene, session)
        film.relax(force_check=True, min_sweeps=2)
        stages = scene.frame.stages
        for k in range(1, stages + 1):
            # the wire moves from the start's contour to the frame's, as the run moves
            # its SPB: in the plate, nearby vertices carried along; the mesh kept fit
            move_wire(film, start, contour, k / stages)
            film.remesh(near_spb=True)
        snap_to_contour(film, contour)
        stats = film.relax(force_check=True, min_sweeps=2)
        eig = math.nan
        if scene.frame.eigenvalue:
            session.surface.fix_rings()  # the film's stability, not its mesh's on the rings
            eig = session.surface.lowest_eigenvalue()
        session.surface.dump(rd.file(FRAME_FILM))
        cpu = session.evolver.cpu_seconds()
    finally:
        session.close()
    mesh = film.mesh
    spb = np.concatenate([ca.chain.vertices for ca in film.contacts])
    cos_psi = np.concatenate([ca.cos_psi for ca in film.contacts])
    movable = np.concatenate([ca.chain.movable(mesh) for ca in film.contacts])
    z = mesh.points[spb, 2]
    profile = CsvLog(rd.file(fmt.CONTOUR), fmt.names(fmt.CONTOUR_COLUMNS), flush_every=10 ** 9)
    run_cos = np.interp(z, info["run_z"], info["run_cos_psi"]) if info else np.full(len(z), math.nan)
    for k in np.argsort(z):
        profile.write({"z": float(z[k]), "zeta": float(abs(mesh.points[spb[k], 0])),
                       "cos_psi": float(cos_psi[k]), "run_cos_psi": float(run_cos[k]),
                       "on_ring": int(not movable[k])})
    profile.close()
    wire = frame_wire(contour, scene.plate_half_thickness)
    pts, tris = tube(wire, scene.frame.wire_radius)
    write_stl(rd.file(FRAME_STL), pts, tris, name=scene.name)
    cmin, cmax = measure.cos_psi_range(film.contacts, mesh)
    report = {
        "format_version": fmt.FORMAT_VERSION, "scene": scene.name, "kind": Frame.kind,
        "ending": "ok" if stats.residual <= scene.relax.tolerance else "failed",
        "status": "ok" if stats.residual <= scene.relax.tolerance else
        f"not converged: residual {stats.residual:.3g} > {scene.relax.tolerance:g} "
        f"after {stats.iterations} sweeps",
        "area_norm": film.area_norm(), "cos_psi_min": cmin, "cos_psi_max": cmax,
        "lowest_eigenvalue": eig, "half_separation": d, "contour_symmetric": contour.symmetric,
        "vertices": len(mesh.points), "facets": len(mesh.faces),
        "relax_iterations": stats.iterations, "relax_residual": stats.residual,
        "edge": scene.mesh.edge, "wire_radius": scene.frame.wire_radius,
        "stl_triangles": len(tris), "evolver_cpu_s": cpu if math.isfinite(cpu) else None,
        "python_cpu_s": _cpu() - cpu0, "wall_s": time.monotonic() - t0,
    }
    if info:
        report.update({k: v for k, v in info.items() if not k.startswith("run_z")
                       and k != "run_cos_psi"})
        ok = np.isfinite(run_cos) & movable
        report["cos_psi_max_difference"] = float(np.max(np.abs(cos_psi[ok] - run_cos[ok])))
    rd.write_json(fmt.SUMMARY, report)
    return report


def _cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime
