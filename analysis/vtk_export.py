"""Export a run's snapshots for ParaView: one ``.vtu`` per snapshot and a ``.pvd`` series.

    python -m analysis export runs/hemicatenoid_n23_s5 --vtk --out runs/vtk/hemicatenoid_n23_s5
        [--whole] [--both-sides]

Each snapshot (``snapshots.csv`` and its Evolver dumps) becomes
``DIR/step_XXXXXXX.vtu``, an unstructured grid of triangles (written by meshio,
zlib-compressed binary) with

point data ``plate_distance`` (``y - t/2``, R: height above the plate face),
``cos_psi`` (the contact angle on SPB vertices as the run recorded it in ``spb.csv``
at the snapshot's step, matched to the dump's vertices by position; NaN elsewhere,
which ParaView shows in its NaN colour) and ``spb`` (1 on SPB vertices).

Two collections list the files in time order: ``DIR/film.pvd`` with ``timestep =
tau``, ``t - t_p`` in R/v0 (for a run that did not pinch, the time from the start),
and ``DIR/film_t.pvd`` with ``timestep = t`` in the scene's time unit; every entry
carries ``step``, ``t`` and ``t_minus_tp`` as extra attributes too (ParaView reads
``timestep`` and ignores the rest; meshio's VTU writer does not write field data,
so the times live in the collections). Open ``film.pvd`` in ParaView to play the
collapse. Lengths in R, lab
frame; by default the stored quarter (``x >= 0, z >= 0``), ``whole``: mirrored into
the whole hemicatenoid, ``both_sides``: and the other one across the plate (vertices
on mirror planes are duplicated, not merged). About 20 ms per snapshot at 1k vertices.
"""

from __future__ import annotations

import logging
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from scipy.spatial import cKDTree

from analysis import geometry
from analysis.load import Run, RunError, load_run, refuse_run_directory
from analysis.kernel.runformat import make_output_dir
from analysis.snapshot import Snapshot

log = logging.getLogger(__name__)


def recorded_cos_psi(run: Run, step: int, snap: Snapshot, tol: float = 1e-8) -> np.ndarray:
    """``cos Psi`` on the SPB vertices of ``snap`` as the run recorded it at ``step``
    (``spb.csv``: ``zeta = |x|``, ``z``, ``cos_psi`` per SPB vertex), NaN elsewhere. A row
    is matched to the vertex on the plate face nearest in ``(|x|, z)``, within ``tol``
    (R: the dumps keep 15 digits)."""
    out = np.full(len(snap.points), np.nan)
    rows = run.spb[run.spb["step"] == step]
    if rows.empty:
        log.warning("%s: no contour recorded at step %d: cos_psi left NaN", run.path, step)
        return out
    half = 0.5 * snap.parameters.get("thick", 0.0)
    face = np.flatnonzero(np.abs(snap.points[:, 1] - half) < 1e-9)
    tree = cKDTree(np.column_stack([np.abs(snap.points[face, 0]), snap.points[face, 2]]))
    dist, k = tree.query(rows[["zeta", "z"]].to_numpy(float))
    if (dist > tol).any():
        raise RunError(f"{run.path}: step {step}: {int((dist > tol).sum())} SPB vertices of "
                       "spb.csv are not vertices of the snapshot")
    out[face[k]] = rows["cos_psi"].to_numpy(float)
    return out


def snapshot_mesh(snap: Snapshot, cos_psi: np.ndarray, whole: bool = False,
                  both_sides: bool = False) -> meshio.Mesh:
    """The snapshot as a meshio triangle mesh with the point data of the module doc;
    ``cos_psi``: per vertex (NaN off the SPB), see :func:`recorded_cos_psi`."""
    half = 0.5 * snap.parameters.get("thick", 0.0)
    data = {"plate_distance": snap.points[:, 1] - half, "cos_psi": cos_psi,
            "spb": np.isfinite(cos_psi).astype(np.uint8)}
    points, faces = snap.points, snap.faces
    if whole:
        planes = ("x", "z", "y") if both_sides else ("x", "z")
        points, faces = geometry.mirrored(snap.points, snap.faces, planes)
        copies = len(points) // len(snap.points)
        data = {k: np.tile(v, copies) for k, v in data.items()}
        if both_sides:  # the image across the plate lies below it: |y| - t/2
            data["plate_distance"] = np.abs(points[:, 1]) - half
    return meshio.Mesh(points, [("triangle", np.asarray(faces, np.int64))], point_data=data)


def write_pvd(path: Path, entries: list[tuple[float, str, dict[str, float]]]) -> None:
    """A ParaView collection: ``(timestep, file relative to path, extra attributes)``."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for step, file, extra in entries:
        attrs = " ".join(f"{k}={quoteattr(repr(float(v)))}" for k, v in extra.items())
        lines.append(f'    <DataSet timestep="{step!r}" group="" part="0" file={quoteattr(file)} '
                     f"{attrs}/>")
    lines += ["  </Collection>", "</VTKFile>", ""]
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines), encoding="utf-8")
    tmp.replace(path)


def export_run(run_dir: Path | str, out: Path | str, whole: bool = False,
               both_sides: bool = False) -> list[Path]:
    """Write every snapshot of the run as ``.vtu`` and ``film.pvd`` into ``out``.

    Returns the two ``.pvd`` paths followed by the ``.vtu`` paths. An ``out`` that is or
    lies inside a run or sweep directory is refused (:class:`analysis.load.OutputError`).
    """
    out = Path(out)
    refuse_run_directory(out, f"runs/vtk/{Path(run_dir).name}")
    run = load_run(run_dir)
    snaps = run.snapshots.sort_values("tau")
    if snaps.empty:
        raise RunError(f"{run.path / 'snapshots.csv'}: no snapshots listed")
    make_output_dir(out)
    entries, written = [], []
    for row in snaps.itertuples():
        step = int(row.step)
        snap = run.snapshot(step)
        mesh = snapshot_mesh(snap, recorded_cos_psi(run, step, snap), whole, both_sides)
        name = f"step_{step:07d}.vtu"
        tmp = out / (name + ".tmp.vtu")
        meshio.write(tmp, mesh, file_format="vtu")
        tmp.replace(out / name)
        written.append(out / name)
        entries.append((float(row.tau), float(row.t), name,
                        {"step": step, "t": row.t, "t_minus_tp": row.t_minus_tp}))
        log.debug("wrote %s", out / name)
    pvd, pvd_t = out / "film.pvd", out / "film_t.pvd"
    write_pvd(pvd, [(tau, f, x) for tau, _, f, x in entries])
    write_pvd(pvd_t, [(t, f, x) for _, t, f, x in entries])
    log.info("wrote %d snapshots, %s and %s", len(written), pvd, pvd_t)
    return [pvd, pvd_t, *written]
