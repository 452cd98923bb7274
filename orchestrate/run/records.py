"""What a dynamic run records: a row of ``timeseries.csv`` per step, SPB contours in
``spb.csv``, film snapshots (Evolver dumps) indexed in ``snapshots.csv``, and the summary.

File names, columns and their units are :mod:`analysis.kernel.runformat`, the contract with the
analysis; which columns, what goes in them and when contours and snapshots are due is
the system's (:class:`orchestrate.run.system.System`); the bookkeeping of a step
(relaxation, mesh maintenance, health, costs) is the same for every system and is
added here. Recorded times are ``t = tau R/v0`` in the scene's time unit; lengths in
``R``; speeds in ``v0``; areas of the whole film normalised (``area_norm``).
"""

from __future__ import annotations

import logging
import math

from analysis.kernel import runformat as fmt
from orchestrate.physics.health import Health
from orchestrate.physics.remesh import RemeshCounts
from orchestrate.run.attempt import Attempt
from orchestrate.run.film import Film
from orchestrate.run.rundir import CsvLog, RunDir, now
from orchestrate.run.state import LoopState
from orchestrate.run.system import System
from orchestrate.scene import friction

log = logging.getLogger(__name__)


class Records:
    """The CSV files of a run, open for appending (``keep_until_step``: on resume, the
    rows after the checkpoint's step are dropped first)."""

    #: the files a checkpoint vouches for (:meth:`RunDir.digest`)
    FILES = (fmt.TIMESERIES, fmt.SPB, fmt.SNAPSHOTS)

    def __init__(self, rd: RunDir, system: System, keep_until_step: int | None = None):
        self.rd, self.system = rd, system
        self.unit = system.scene.time_unit
        keep = keep_until_step
        self.series = CsvLog(rd.file(fmt.TIMESERIES), fmt.names(system.timeseries_columns),
                             keep_until_step=keep)
        self.spb = CsvLog(rd.file(fmt.SPB), fmt.names(system.spb_columns),
                          keep_until_step=keep)
        self.snaps = CsvLog(rd.file(fmt.SNAPSHOTS), fmt.names(fmt.SNAPSHOT_COLUMNS),
                            flush_every=1, keep_until_step=keep)
        self._contours_at = -1  # the step whose contours were written last

    def flush(self) -> None:
        self.series.flush()
        self.spb.flush()
        self.snaps.flush()

    def close(self, state: LoopState, broke: bool = False) -> None:
        """Close the files; the system then fills in what only the end knows. ``broke``:
        an exception stopped the run; a failure of the system's finish is then logged,
        not raised, so that it does not hide the exception that stopped the run."""
        for log_ in (self.series, self.spb, self.snaps):
            log_.close()
        try:
            self.system.finish(self.rd, state)
        except Exception:
            if not broke:
                raise
            log.exception("finishing the run's files failed too")

    # -- rows -----------------------------------------------------------------------
    def row(self, film: Film, state: LoopState, attempt: Attempt | None,
            counts: RemeshCounts | None = None, health: Health | None = None,
            remedies: int = 0, stiffness_dt: float = math.nan) -> dict:
        """One row of ``timeseries.csv`` for the current (relaxed) film: the system's
        measurements, then the step's bookkeeping (``health`` None: the start, which
        no check judged)."""
        f, counts = film, counts or RemeshCounts()
        result = attempt.result if attempt is not None else None
        row = {"step": state.step, "t": state.tau * self.unit,
               "dt": (result.dt if result else 0.0) * self.unit}
        row.update(self.system.row(film, state, attempt))
        row.update({
            "vertices": len(f.near.points), "facets": len(f.near.faces),
            "relax_iterations": f.relax_stats.iterations,
            "relax_residual": f.relax_stats.residual,
            "refined": counts.refined, "deleted": counts.deleted, "swapped": counts.swapped,
            "carried": attempt.carried if attempt else f.carried,
            "clamped": attempt.clamped if attempt else f.clamped,
            "rejected": result.rejected if result else 0,
            "area_change": attempt.area_change if attempt else math.nan,
            "area_change_predicted": (attempt.predicted + attempt.work if attempt.work
                                      else attempt.predicted) if attempt else math.nan,
            "wall_s": state.wall_s})
        if health is None:
            row.update(health="ok", remedies=remedies)
        else:
            row.update(health.row(), remedies=remedies, stiffness_dt=stiffness_dt)
        return row

    def write(self, film: Film, state: LoopState, row: dict) -> None:
        """The row, and the contours and the snapshot the system says are due."""
        self.series.write(row)
        if self.system.contours_due(state, row):
            self.write_contours(film, state)
        if self.system.snapshot_due(state, row):
            self.snapshot(film, state)

    def write_contours(self, film: Film, state: LoopState) -> None:
        self._contours_at = state.step
        for r in self.system.contour_rows(film, state):
            self.spb.write(r)

    # -- snapshots ------------------------------------------------------------------
    def snapshot(self, film: Film, state: LoopState) -> None:
        """An Evolver dump of the film (``snapshots/step_<n>.dmp``), indexed; the step's
        contours are written too (if not already), so that every snapshot has its
        ``cos Psi`` recorded beside it."""
        s = state
        if self._contours_at != s.step:
            self.write_contours(film, state)
        path = self.rd.snapshot_path(s.step)
        film.surface.dump(path)
        self.snaps.write({"step": s.step, "t": s.tau * self.unit,
                          **self.system.snapshot_row(s),
                          "file": f"{fmt.SNAPSHOT_DIR}/{path.name}"})
        s.last_snapshot_tau = s.tau


def summary(system: System, state: LoopState, datafile: dict | None = None) -> dict:
    """The content of ``summary.json`` (keys: :data:`analysis.kernel.runformat.SUMMARY_KEYS`):
    the run's, then the system's; ``datafile``: what the run's datafile defined
    (:func:`orchestrate.run.start.adopt_datafile`)."""
    s, sc = state, system.scene
    unit = sc.time_unit
    datafile = datafile or {}
    return {
        "format_version": fmt.FORMAT_VERSION,
        "status": s.status, "ending": s.ending or None,
        "steps": s.step, "t_end": s.tau * unit, "wall_s": s.wall_s,
        **friction.summary(sc),
        "v0": sc.v0, "ring_radius": sc.geometry.ring_radius, "time_unit": unit,
        "area_norm_initial": s.area_initial,
        "integrator": sc.time.integrator, "dt": sc.time.dt * unit, "edge": sc.mesh.edge,
        "scene": sc.name,
        "evolver_cpu_s": s.evolver_cpu_s, "python_cpu_s": s.python_cpu_s,
        "cpu_s": s.evolver_cpu_s + s.python_cpu_s, "evolver_wait_s": s.evolver_wait_s,
        "outside_evolver_share": 1 - s.evolver_wait_s / s.wall_s if s.wall_s > 0 else None,
        "batches": s.batches, "sweeps": s.sweeps, "finished": now(),
        "area_norm": s.area_prev,
        "datafile_sha256": datafile.get("sha256"),
        "datafile_overridden": sorted(datafile.get("overridden", {})),
        "kind": sc.geometry.kind,
        **system.summary(s),
    }
