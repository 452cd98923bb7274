"""The hemicatenoid's collapse (``geometry.kind = "catenoid"`` with ``[friction]``): the
published system.

A film between two rings, cut by the plate ``|y| <= t/2``, stretched past its stability
limit; its SPB slides on the plate face by the friction law. The start (:meth:`Collapse.
prepare`) follows the published protocol: the stable film at ``half_separation`` in
equilibrium with the plate, its SPB sliding freely (``Psi = pi/2``; ``geometry.start =
"relaxed"``), then ``z`` scaled by ``1 + stretch`` and the SPB fixed. It is relaxed on
the mesh the run will use: refined near the plate to the run's SPB resolution *before*
the free relaxation, so that the run's first mesh maintenance finds nothing to do there.
Relaxed on the coarse initial mesh and refined afterwards (as the run's first remesh
did), the film carried the coarse mesh's error in its SPB (neck -0.0007 R at edge
0.04 R) and the refinement raised its area by 3e-4 at once. ``geometry.start =
"exact_catenoid"`` is the other reading of the protocol: the exact catenoid cut by the
plate face, SPB held there from the start (``cos Psi = t/(2r)``: not an equilibrium).

Its events: the pinch when the neck radius falls below ``stop.pinch_radius``, and the
cuts after it (:mod:`orchestrate.systems.separation`); its end: ``stop.after_pinch``
after the pinch, the film at rest, or a limit. Its records: the neck, the areas, the
ring angle (:data:`analysis.kernel.runformat.TIMESERIES_COLUMNS`), the SPB contours
``x = zeta(z)``. Lengths in ``R``, times in ``R/v0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.physics import measure
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import SpbChain
from orchestrate.run.attempt import Attempt, Event, EventKind
from orchestrate.run.film import Film
from orchestrate.run.rundir import fill_since_pinch
from orchestrate.run.state import LoopState, SystemState
from orchestrate.systems import register
from orchestrate.systems.catenoid import CatenoidFilm
from orchestrate.systems.separation import Separation

#: Refinement passes of the start (each halves the edges it touches; two suffice from
#: any preset's initial edge, the third is a margin; a pass that changes nothing ends it).
START_REMESH_PASSES = 3


@dataclass
class CollapseState(SystemState):
    """What the collapse carries from step to step (times R/v0, lengths R, areas
    normalised)."""

    phase: str = "collapse"  # then "post_pinch"
    tau_pinch: float = math.nan
    prev_neck: float = math.nan  # neck radius at the step before
    neck_last: float = math.nan  # the last neck radius measured: at the pinch, or at the end
    cuts: int = 0  # ribbon cuts after the pinch
    cut_area: float = 0.0  # area the pinch and the cuts removed (satellites)


@register
class Collapse(CatenoidFilm):
    """The hemicatenoid's collapse (module docstring)."""

    dynamic = True
    State = CollapseState
    timeseries_columns = fmt.TIMESERIES_COLUMNS
    spb_columns = fmt.SPB_COLUMNS

    @property
    def separation(self) -> Separation:
        """The pinch and the cuts, on this system's (the run's) scene."""
        return Separation(self.scene)

    # -- the start ------------------------------------------------------------------
    def spb_fixed_at_load(self) -> bool:
        return False

    def prepare(self, film: Film, state: LoopState) -> None:
        """Relax at ``half_separation`` (SPB free for ``"relaxed"``, held on the exact
        catenoid for ``"exact_catenoid"``) on the mesh refined to the run's bounds over
        ``1 + stretch``, stretch, fix the SPB, relax."""
        relax_start(film, self.scene)

    # -- the film during the run ----------------------------------------------------
    def moving(self, chain: SpbChain, mesh: Mesh) -> np.ndarray:
        """Every SPB vertex off the rings, but the SPB end on x = 0 with
        ``separation.end_motion = "pinned"`` (it moves only with a cut)."""
        mask = chain.movable(mesh)
        if self.scene.separation.end_motion == "pinned" and chain.mirror_end == "mirror_x":
            mask[-1] = False
        return mask

    def remesh_near_spb(self, state: LoopState) -> bool:
        """Before the pinch, and after it with ``separation.remesh = "keep"``."""
        return state.system.phase == "collapse" or self.scene.separation.remesh == "keep"

    def on_failure(self, film: Film, state: LoopState, attempt: Attempt,
                   remedies: int) -> Event | None:
        """After the pinch, a film that remeshing did not mend (a second remesh remedy)
        and that is folded onto the plate at the SPB end is cut there."""
        if state.system.phase == "post_pinch" and attempt.verdict.remedy == "remesh" \
                and remedies > 1:
            return self.separation.contact_cut(film, state, attempt.health.bad_vertices)
        return None

    def after_step(self, film: Film, state: LoopState, row: dict) -> list[Event]:
        """The pinch; after it, a ribbon cut (at most one a step); the end."""
        s, cs = state, state.system
        neck = row["neck_radius"]
        if cs.phase == "collapse" and neck < self.scene.stop.pinch_radius:
            return [self.separation.pinch(film, s, neck)]
        events = []
        if cs.phase == "post_pinch":
            cut = self.separation.ribbon_cut(film, s)
            if cut is not None:
                events.append(cut)
        end = self.end(s, row)
        return events + ([end] if end is not None else [])

    def end(self, state: LoopState, row: dict) -> Event | None:
        """``stop.after_pinch`` past the pinch; the film at rest (every ``|cos Psi|``
        below ``stop.settled_cos_psi``); ``t_max``; ``max_steps``."""
        s, st, cs = state, self.scene.stop, state.system
        if cs.phase == "post_pinch" and s.tau - cs.tau_pinch >= st.after_pinch * (1 - 1e-9):
            return Event(EventKind.STOP, ending="ok", status="ok")
        if max(abs(row["cos_psi_min"]), abs(row["cos_psi_max"])) < st.settled_cos_psi:
            ending = "ok" if cs.phase == "post_pinch" else "settled"
            return Event(EventKind.SETTLED, ending=ending, status=ending)
        limit = self.stop(s, row)
        if limit is not None and cs.phase == "collapse" and "t_max" in limit.status:
            limit.status += " (no pinch)"
        return limit

    def recorded(self, state: LoopState, row: dict) -> None:
        cs = state.system
        cs.prev_neck = row["neck_radius"]
        if math.isfinite(row["neck_radius"]):
            cs.neck_last = row["neck_radius"]

    # -- records --------------------------------------------------------------------
    def since_pinch(self, state: LoopState) -> float:
        """``t - t_p`` in the scene's time unit (NaN before the pinch is known)."""
        tp = state.system.tau_pinch
        return (state.tau - tp) * self.scene.time_unit if math.isfinite(tp) else math.nan

    def row(self, film: Film, state: LoopState, attempt: Attempt | None) -> dict:
        f, s, cs, sc = film, state, state.system, self.scene
        mesh = f.mesh
        neck = measure.neck_radius(mesh, f.chains) if cs.phase == "collapse" else math.nan
        speed = (neck - cs.prev_neck) / (s.tau - s.prev_tau) \
            if math.isfinite(cs.prev_neck) and s.tau > s.prev_tau else math.nan
        cmin, cmax = measure.cos_psi_range(f.contacts, mesh)
        return {
            "t_minus_tp": self.since_pinch(s), "phase": cs.phase,
            "area_norm": f.area_norm(),
            # after the pinch the film below z = 0 is still the mirror image of this one
            "area_axisym_norm": measure.axisymmetric_area(mesh, f.chains,
                                                          "z" in sc.symmetry.mirrors),
            "neck_radius": neck, "neck_speed": speed,
            "theta_ring_deg": measure.ring_angle_deg(mesh, f.chains),
            "cos_psi_min": cmin, "cos_psi_max": cmax,
            "spb_length": measure.spb_length(mesh, f.chains),
        }

    def contour_rows(self, film: Film, state: LoopState) -> list[dict]:
        """The SPB contours ``x = zeta(z)`` with ``cos Psi`` at every vertex."""
        s, unit, since = state, self.scene.time_unit, self.since_pinch(state)
        rows = []
        for c, ca in enumerate(film.contacts):
            p = film.mesh.points[ca.chain.vertices]
            rows += [{"step": s.step, "t": s.tau * unit, "t_minus_tp": since, "chain": c,
                      "z": float(z), "zeta": float(abs(x)), "cos_psi": float(cp)}
                     for (x, _, z), cp in zip(p, ca.cos_psi)]
        return rows

    def contours_due(self, state: LoopState, row: dict) -> bool:
        """SPB contours every ``spb_every`` steps, and every step for ``|t - t_p|`` below
        ``contour_window`` (the Martini-glass frames). ``t_p`` is not known in advance,
        but the neck cannot close faster than ``v0`` (every SPB speed is at most ``v0``),
        so the pinch is at least ``(zeta_n - pinch_radius) / v0`` away: every step is
        recorded once that bound is below the window, which never starts late. After
        the pinch, every step until ``t_p + contour_window``. Recording only: the
        simulation is the same whatever the window."""
        s, cs, window = state, state.system, self.scene.output.contour_window
        neck = row["neck_radius"]
        if s.step % self.scene.output.spb_every == 0:
            return True
        if window <= 0:
            return False
        if cs.phase == "collapse":
            # times in R/v0, lengths in R: the SPB moves at most 1 R per R/v0
            return math.isfinite(neck) and neck - self.scene.stop.pinch_radius < window
        return s.tau - cs.tau_pinch <= window * (1 + 1e-9)

    def snapshot_due(self, state: LoopState, row: dict) -> bool:
        """Every ``snapshot_spacing`` (R/v0) near the pinch and after it, every
        ``10 * snapshot_spacing`` otherwise. "Near": less than ``snapshot_window``
        before the pinch by the current neck speed (an overestimate of the time left,
        since the neck accelerates)."""
        out, s = self.scene.output, state
        neck, speed = row["neck_radius"], row["neck_speed"]
        near = s.system.phase != "collapse" or (math.isfinite(speed) and speed < 0
                                                and neck / -speed < out.snapshot_window)
        spacing = out.snapshot_spacing * (1 if near else 10)
        return s.tau - s.last_snapshot_tau >= spacing * (1 - 1e-9)

    def snapshot_row(self, state: LoopState) -> dict:
        return {"t_minus_tp": self.since_pinch(state), "phase": state.system.phase}

    def progress(self, state: LoopState, row: dict) -> tuple[float, float]:
        """The neck radius, and the time left: to the pinch at the current neck speed
        and ``stop.after_pinch`` past it."""
        s, cs, st = state, state.system, self.scene.stop
        neck, speed = row["neck_radius"], row["neck_speed"]
        if cs.phase == "collapse":
            if not (math.isfinite(speed) and speed < 0):
                return neck, math.inf
            return neck, (neck - st.pinch_radius) / -speed + st.after_pinch
        return neck, cs.tau_pinch + st.after_pinch - s.tau

    def summary(self, state: LoopState) -> dict:
        cs, sc = state.system, self.scene
        unit = sc.time_unit
        return {"pinched": math.isfinite(cs.tau_pinch),
                "t_pinch": cs.tau_pinch * unit if math.isfinite(cs.tau_pinch) else None,
                "stretch": sc.stretch.factor, "cuts_after_pinch": cs.cuts,
                "cut_area_norm": cs.cut_area, "neck_radius": cs.neck_last,
                "thickness": sc.plate.thickness if sc.plate is not None else None,
                "half_separation": sc.geometry.half_separation}

    def finish(self, rd, state: LoopState) -> None:
        """Fill in ``t_minus_tp`` now that ``t_p`` is known."""
        tp = state.system.tau_pinch
        if math.isfinite(tp):
            for name in (fmt.TIMESERIES, fmt.SPB, fmt.SNAPSHOTS):
                fill_since_pinch(rd.file(name), tp * self.scene.time_unit)


def relax_start(film: Film, scene) -> None:
    """Bring the freshly loaded ``film`` to step 0 (:meth:`Collapse.prepare`)."""
    surface, on_plate = film.surface, scene.plate is not None
    free = on_plate and scene.geometry.start == "relaxed"
    if on_plate:
        surface.fix_plate(not free)
    film.relax(force_check=True, min_sweeps=2, counts_as_step=False)
    if on_plate and scene.mesh.remesh_every:  # (a run that never remeshes keeps its mesh)
        # the stretch lengthens edges by up to 1 + stretch: refine to the bounds over it,
        # so that the stretched film already meets the run's own
        bound = 1.0 / (1.0 + max(scene.stretch.factor, 0.0))
        for _ in range(START_REMESH_PASSES):
            counts = film.remesh(near_spb=True, scale=bound, spb_free=free)
            if not (counts.refined or counts.deleted):
                break
        film.relax(force_check=True, min_sweeps=2, counts_as_step=False)
    surface.stretch(scene.stretch.factor)
    if on_plate:
        surface.fix_plate(True)
    film.relax(force_check=True, min_sweeps=2, counts_as_step=False)
