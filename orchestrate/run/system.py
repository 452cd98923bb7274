"""What a system brings to the step engine: the interface of every ``geometry.kind``.

A system (the hemicatenoid's collapse, the ring and rod, a fixed frame, a static film...)
is one module of :mod:`orchestrate.systems`, a subclass of :class:`System` registered by
its ``geometry.kind``. The engine (:mod:`orchestrate.run.engine`) never asks which
system it runs: it asks the system for its datafile and start, which SPB vertices move,
whether mesh maintenance refines near the SPB, its records, and what happened after each
step (:class:`orchestrate.run.attempt.Event`: a pinch, a cut, a stop).

A static system (``dynamic = False``) implements :meth:`System.solve` instead: one
solve into the run directory. Lengths in the scene's length unit ``L`` (``R``, or a
cell's gap ``h``), times in ``L/v0``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.render import render_scene
from orchestrate.evolver.surface import Surface
from orchestrate.physics.measure import area_scale
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import SpbChain
from orchestrate.run.attempt import Attempt, Event, EventKind
from orchestrate.run.gas import GasBody
from orchestrate.run.state import LoopState, SystemState
from orchestrate.scene import Scene

if TYPE_CHECKING:
    from orchestrate.run.film import Film


class System:
    """A physical system (one per ``geometry.kind``); ``scene``: the scene it runs.

    The defaults here are those of a film with an SPB on one wall, every SPB vertex
    off the rings moving by the friction law, and nothing happening but its motion.
    """

    kind: ClassVar[str] = ""
    #: stepped by the engine (True) or solved once (:meth:`solve`)
    dynamic: ClassVar[bool] = True
    #: the system's own carried values (checkpointed with the run's state)
    State: ClassVar[type[SystemState]] = SystemState
    #: its ``timeseries.csv`` and ``spb.csv`` columns (the run-directory contract)
    timeseries_columns: ClassVar[tuple[fmt.Column, ...]] = fmt.TIMESERIES_COLUMNS
    spb_columns: ClassVar[tuple[fmt.Column, ...]] = fmt.SPB_COLUMNS
    #: the datafile PARAMETERs that define its geometry, and the scene keys they stand
    #: for (a hand-edited datafile's values replace the scene's; ``ringr``, the length
    #: unit, maps to no key: it must stay 1)
    datafile_parameters: ClassVar[dict[str, str]] = {"thick": "plate.thickness",
                                                     "zring": "geometry.half_separation",
                                                     "ringr": ""}

    def __init__(self, scene: Scene):
        self.scene = scene

    @property
    def time_word(self) -> str:
        """The time unit in words, for messages: ``R/v0``, or ``h/v0`` in a cell."""
        return f"{self.scene.length_symbol}/v0"

    # -- the start ------------------------------------------------------------------
    def initial_datafile(self) -> str:
        """The rendered datafile of the initial film (what ``render`` writes)."""
        raise NotImplementedError

    def render(self, mesh: Mesh, note: str, surface: Surface) -> str:
        """The datafile of ``mesh`` (a checkpoint, a film after a cut), ``note`` in its
        header; the film's ``zring`` read back from Evolver."""
        return render_scene(self.scene, mesh, zring=surface.scalar("zring"), start=note)

    def adopted(self, surface: Surface) -> None:
        """After the run's datafile is loaded and its geometry adopted: mend what the
        datafile's values need (default nothing)."""

    def spb_fixed_at_load(self) -> bool:
        """Whether the SPB is held fixed as the datafile is loaded (before the start)."""
        return True

    def prepare(self, film: "Film", state: LoopState) -> None:
        """Bring the loaded film to step 0 (default: relax it with the SPB held)."""
        film.relax(force_check=True, min_sweeps=2)

    def labels(self) -> tuple[str, ...]:
        """The constraints its film's datafile declares, in export order (default: the
        ring films' domain's)."""
        return self.scene.domain.labels

    def area_scale(self) -> float:
        """The factor turning the stored film's area into ``area_norm`` (default the ring
        films': the whole film over ``pi R^2``, ``2 pi R^2`` without a plate)."""
        return area_scale(self.scene.symmetry.mirrors, self.scene.wall is not None)

    def junction_law(self) -> str:
        """How a vertex on two of its walls moves along their shared curve
        (:data:`orchestrate.physics.spb.JUNCTION_LAWS`; default ``"force"``)."""
        return "force"

    def gas_body(self) -> GasBody | None:
        """The gas body of the scene's drive, or None (no drive: no body, no volume, no
        pressure work; the default)."""
        return None

    # -- the film during the run ----------------------------------------------------
    def moving(self, chain: SpbChain, mesh: Mesh) -> np.ndarray:
        """Mask over ``chain.vertices``: the SPB vertices the friction law moves."""
        return chain.movable(mesh)

    def remesh_near_spb(self, state: LoopState) -> bool:
        """Whether mesh maintenance refines near the SPB (``mesh.spb_edge_max``)."""
        return True

    def on_failure(self, film: "Film", state: LoopState, attempt: Attempt,
                   remedies: int) -> Event | None:
        """An event that mends a film a check failed on, instead of the policy's
        remedy (None: the remedy). ``remedies``: those used so far in this step."""
        return None

    def after_step(self, film: "Film", state: LoopState, row: dict) -> list[Event]:
        """What happened in the step just recorded (``row``): events, in order."""
        return []

    def recorded(self, state: LoopState, row: dict) -> None:
        """After the step's row is written (and its events applied): the system's
        bookkeeping for the next step (default none)."""

    def stop(self, state: LoopState, row: dict) -> Event | None:
        """The generic limits: ``stop.t_max``, ``stop.max_steps``."""
        st = self.scene.stop
        if state.tau >= st.t_max * (1 - 1e-12):
            return Event(EventKind.STOP, ending="stopped",
                         status=f"stopped at t_max = {st.t_max} {self.time_word}")
        if state.step >= st.max_steps:
            return Event(EventKind.STOP, ending="stopped",
                         status=f"stopped at max_steps = {st.max_steps}")
        return None

    # -- records --------------------------------------------------------------------
    def row(self, film: "Film", state: LoopState, attempt: Attempt | None) -> dict:
        """The system's measurements of the relaxed film for ``timeseries.csv`` (the
        engine adds the step's bookkeeping)."""
        raise NotImplementedError

    def contour_rows(self, film: "Film", state: LoopState) -> list[dict]:
        """The rows of ``spb.csv`` for the current film."""
        raise NotImplementedError

    def contours_due(self, state: LoopState, row: dict) -> bool:
        return state.step % self.scene.output.spb_every == 0

    def snapshot_due(self, state: LoopState, row: dict) -> bool:
        """Every ``10 * output.snapshot_spacing`` R/v0."""
        spacing = 10 * self.scene.output.snapshot_spacing
        return state.tau - state.last_snapshot_tau >= spacing * (1 - 1e-9)

    def snapshot_row(self, state: LoopState) -> dict:
        """The system's columns of a ``snapshots.csv`` row."""
        return {"phase": ""}

    def progress(self, state: LoopState, row: dict) -> tuple[float, float]:
        """The value the progress line shows (the neck radius, the SPB's height) and
        the simulated time left (R/v0; inf when unknown)."""
        return math.nan, self.scene.stop.t_max - state.tau

    def summary(self, state: LoopState) -> dict[str, Any]:
        """The system's keys of ``summary.json``."""
        return {}

    def finish(self, rd, state: LoopState) -> None:
        """After the run's files are closed (e.g. columns known only at the end)."""

    # -- static systems -------------------------------------------------------------
    def solve(self, rd) -> dict[str, Any]:
        """A static system's solve into the run directory ``rd``; returns its summary
        (also written to ``summary.json``)."""
        raise NotImplementedError
