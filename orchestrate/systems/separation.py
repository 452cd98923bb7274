"""The hemicatenoid separating: the pinch, and the cuts after it, as the scene's
``[separation]`` asks (docs, "Separation after the pinch", for the variants and the
default's reason). Each is an :class:`orchestrate.run.attempt.Event` that brings the
film after the cut; the engine puts it in place of the old one.

* The pinch (published): when the neck radius falls below ``stop.pinch_radius`` the
  film's border on ``z = 0`` contracts into the SPB end ``(0, t/2, 0)``
  (:func:`orchestrate.physics.pinch.cut_at_neck`).
* Ribbon cuts, ``separation.zip_rule``: after the pinch, the SPB near its end runs close
  to its mirror image ``x = 0``, the film between them a flat ribbon on the plate.
  ``"width"`` cuts the ribbon where they come within ``separation.zip_width`` (default
  the pinch radius: the pinch's own rule); ``"mesh"`` where they come within one local
  SPB edge length (the zero-width limit, at the mesh's resolution); ``"none"`` never.
* Contact cuts, whatever the rule: film folded at the SPB end beyond what remeshing
  mends has closed the ribbon: it is cut at the first SPB vertex beyond the fold
  (:func:`orchestrate.physics.separation.contact_cut`; the system's answer to a second
  failed remesh remedy). Film merely touching the plate face there rests on it (the
  plate is a one-sided constraint, :mod:`orchestrate.physics.plate_contact`).
* Every cut drops the piece it cuts off (the satellite); the area removed is logged and
  summed in the system's state (``cut_area``).

Times in ``R/v0``, lengths in ``R``.
"""

from __future__ import annotations

import logging

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.pinch import cut_at_neck, zip_ribbon
from orchestrate.physics.separation import contact_cut, pinch_time, ribbon_reach
from orchestrate.physics.spb import SpbChain
from orchestrate.run.attempt import Event, EventKind
from orchestrate.run.film import Film
from orchestrate.run.state import LoopState
from orchestrate.scene import Scene

log = logging.getLogger(__name__)


class Separation:
    """The separation events of a hemicatenoid run of ``scene`` (the run's own)."""

    def __init__(self, scene: Scene):
        self.scene = scene

    def pinch(self, film: Film, state: LoopState, neck: float) -> Event:
        """Record ``t_p`` (linear interpolation to the cutoff); the film cut at the neck."""
        s, cs, st = state, state.system, self.scene.stop
        cs.tau_pinch = pinch_time(s.prev_tau, s.tau, cs.prev_neck, neck, st.pinch_radius)
        log.info("pinch at step %d, t_p = %.6f R/v0 (neck %.5f)", s.step, cs.tau_pinch, neck)
        cut = cut_at_neck(film.mesh, self.scene.plate_half_thickness)
        self._account(film, state, cut)
        cs.phase = "post_pinch"
        end = st.after_pinch == 0
        return Event(EventKind.PINCH, f"the neck pinched at step {s.step}", cut, fmt.PINCHED,
                     f"the film cut at the neck at step {s.step}, "
                     f"t_p = {cs.tau_pinch * self.scene.time_unit!r}",
                     ending="ok" if end else "", status="ok" if end else "")

    def ribbon_cut(self, film: Film, state: LoopState) -> Event | None:
        """After the pinch: a ribbon cut where the rule asks for one (at most one per
        step)."""
        mesh = film.mesh
        for ch in film.chains:
            if ch.mirror_end != "mirror_x":
                continue
            widths = self.zip_widths(mesh, ch)
            if widths is None:
                continue
            reach = ribbon_reach(mesh.points, mesh.ring, ch.vertices, widths)
            if reach is not None:
                z = float(mesh.points[ch.vertices[reach], 2])
                return self._cut(film, state, ch, reach,
                                 float(np.broadcast_to(widths, len(ch.vertices) - 1)[reach]),
                                 f"SPB within {self._rule_text()} of x = 0 at z = {z:.4f}")
        return None

    def zip_widths(self, mesh: Mesh, chain: SpbChain) -> float | np.ndarray | None:
        """The ribbon width at each SPB vertex but the end (R), by ``zip_rule``; None
        for ``"none"``."""
        rule = self.scene.separation.zip_rule
        if rule == "none":
            return None
        if rule == "width":
            return self.scene.zip_width
        p = mesh.points[chain.vertices]
        edge = np.linalg.norm(np.diff(p, axis=0), axis=1)  # edge k: vertices k, k+1
        return np.maximum(edge, np.r_[edge[1:], edge[-1]])  # the longer edge at each vertex

    def _rule_text(self) -> str:
        rule = self.scene.separation.zip_rule
        return f"{self.scene.zip_width:g}" if rule == "width" else "one SPB edge"

    def contact_cut(self, film: Film, state: LoopState, bad: np.ndarray,
                    what: str = "the film folded onto the plate") -> Event | None:
        """A cut at the first SPB vertex beyond the vertices ``bad`` (of a fold or a
        needle) next to the SPB end
        (:func:`orchestrate.physics.separation.contact_cut`). None (nothing done) when
        ``bad`` is not at the SPB end or no SPB vertex lies beyond it."""
        mesh = film.mesh
        width = self.scene.zip_width
        for ch in film.chains:
            if ch.mirror_end != "mirror_x":
                continue
            where = contact_cut(mesh.points, mesh.ring, ch.vertices, bad, width)
            if where is None:
                continue
            if where.reach is None:
                return None
            return self._cut(film, state, ch, where.reach, width, f"{what} at z = {where.z:.4f}")
        return None

    def _cut(self, film: Film, state: LoopState, chain: SpbChain, reach: int, width: float,
             why: str) -> Event:
        cut = zip_ribbon(film.mesh, chain.vertices, reach, self.scene.plate_half_thickness,
                         width=width)
        self._account(film, state, cut)
        state.system.cuts += 1
        log.info("cut %d at step %d: %s", state.system.cuts, state.step, why)
        return Event(EventKind.CUT, f"cut {state.system.cuts}: {why}", cut, fmt.ZIPPED,
                     f"the film after cut {state.system.cuts} at step {state.step}")

    def _account(self, film: Film, state: LoopState, cut: Mesh) -> None:
        """Add the area the cut removes (the satellite, and the contraction's change) to
        the state, normalised like ``area_norm``."""
        removed = (film.mesh.area() - cut.area()) * film.scale
        state.system.cut_area += removed
        log.info("the cut removes area %.3g (normalised)", removed)
