"""The film during a run: the Evolver process holding it, and what Python knows of it.

:class:`Film` is what the loop and the integrators ask of the film: relax it with the
SPB held fixed (to a minimal surface), read its mesh back, measure ``cos Psi`` along the
SPB (:mod:`orchestrate.physics.contact`), the SPB velocities of the friction law, the
dissipation rate, its health; move the SPB (carrying the nearby free vertices along) and
keep the mesh fit (:mod:`orchestrate.physics.remesh`); keep a snapshot of itself in
Evolver and go back to it (:meth:`Film.snapshot`, :meth:`Film.restore`). What the film
asks of the wall it lies on is :class:`orchestrate.physics.wall.Wall`'s, and of the
system it belongs to (which SPB vertices move) the system's ``moving``; the counters it
carries between steps are the run state's (``LoopState.steps_since_check``); its walls'
chains :mod:`.topology`'s, its drive's gas :mod:`.gas`'s. Lengths in ``R`` (the scene's
length unit), speeds in ``v0``, times in ``R/v0``; areas in ``R^2`` for the stored part.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from orchestrate.physics import plate_contact
from orchestrate.physics.contact import ContactAngles, angles_from_force, area_gradient
from orchestrate.physics.health import Health, check
from orchestrate.physics.measure import area_scale
from orchestrate.physics.mesh import Mesh, clamp_to_mirrors, facet_angles
from orchestrate.physics.pressure_contact import volume_gradient
from orchestrate.physics.remesh import (RemeshCounts, carry_along, local_edge_length,
                                needs_remesh, place_new_spb_vertices)
from orchestrate.physics.spb import SpbChain
from orchestrate.run.gas import GasBody
from orchestrate.run.state import LoopState
from orchestrate.run.topology import Topology
from orchestrate.scene import Scene
from orchestrate.evolver.session import Session
from orchestrate.evolver.surface import Surface

log = logging.getLogger(__name__)


@dataclass
class RelaxStats:
    iterations: int = 0
    residual: float = math.nan
    indefinite: int = 0  # sweeps where the Hessian was not positive definite


@dataclass(frozen=True)
class Snapshot:
    """A film a step started from: its positions are kept in Evolver (``save_film``),
    its mesh as Python read it, its gas's ``(volume, p_E)``. Valid while the topology is
    unchanged."""

    mesh: Mesh
    area_norm: float
    gas: tuple[float, float] = (0.0, 0.0)


def all_movable(chain: SpbChain, mesh: Mesh) -> np.ndarray:
    """Every SPB vertex off the rings moves: the default of a system's ``moving``."""
    return chain.movable(mesh)


class Film:
    """The film in Evolver plus what Python knows of it after the last relaxation.

    Implements :class:`orchestrate.run.integrators.SpbSystem`.
    """

    def __init__(self, scene: Scene, session: Session, state: LoopState | None = None,
                 moving: Callable[[SpbChain, Mesh], np.ndarray] = all_movable,
                 scale: float | None = None, gas: GasBody | None = None,
                 junction: str = "force"):
        """``state``: the run's state (its relaxation cadence, a fresh one for a static
        solve); ``moving(chain, mesh)``: the mask of the chain's vertices that the
        friction law moves (the system's); ``scale``: the system's stored-area to
        ``area_norm`` factor (default the ring films'); ``gas``: the gas body of a
        declared drive (the system's), None without one; ``junction``: the law of a
        vertex on two walls (:data:`orchestrate.physics.spb.JUNCTION_LAWS`)."""
        self.scene = scene
        self.session = session
        self.state = state if state is not None else LoopState()
        self.moving = moving
        #: stored film's area (R^2) -> whole film's area over pi R^2 (2 pi R^2 without plate)
        self.scale = area_scale(scene.symmetry.mirrors, scene.wall is not None) \
            if scale is None else scale
        self.walls = scene.walls
        self.wall = self.walls[0] if self.walls else None  # the first (the plate)
        self.mirrors = scene.mirror_planes
        self.gas_body = gas
        self.junction = junction
        self.gas: tuple[float, float] = (0.0, 0.0)  # (volume, p_E) of the relaxed film
        self.clock = 0.0  # the time (R/v0) at the start of the move: the step's
        self.law = scene.friction.law if scene.friction else None
        self.mesh: Mesh
        self.chains: list[SpbChain] = []
        self.contacts: list[ContactAngles] = []
        self.relax_stats = RelaxStats()
        self.topology: Topology | None = None
        self._area: tuple[Mesh | None, float] = (None, math.nan)  # (mesh, its area_norm)
        self._state: tuple[Mesh | None, tuple] = (None, ())  # (mesh, its spb_state)
        #: of the last SPB move (recorded with the step, not carried): free vertices
        #: carried along, SPB moves cut short so as not to cross a mirror plane
        self.carried = 0
        self.clamped = 0
        #: the relaxation after an SPB move: (sweeps at least, convergence check forced);
        #: an attempt's plan sets it (the remedy "re-relax": more sweeps, a check)
        self.relax_plan = (1, False)
        self.refresh()

    @property
    def surface(self) -> Surface:
        return self.session.surface

    def area_norm(self) -> float:
        """Area of the whole film, normalised (``area_norm`` of timeseries.csv)."""
        if self._area[0] is not self.mesh:
            self._area = (self.mesh, self.mesh.area() * self.scale)
        return self._area[1]

    # -- reading the film -----------------------------------------------------------
    def refresh(self, mesh: Mesh | None = None, gas: tuple[float, float] | None = None) -> None:
        """Export the mesh (or take ``mesh``, just exported) and recompute SPB chains
        and contact angles; with a gas body, read its volume and pressure (or take
        ``gas``, the film's own)."""
        self.mesh = mesh if mesh is not None else self.surface.export()
        if not np.isfinite(self.mesh.points).all():
            raise ValueError("the film has non-finite vertex coordinates")
        if self.gas_body is not None:
            self.gas = gas if gas is not None else self.surface.gas()
        if self.topology is None or self.topology.faces is not self.mesh.faces:
            self.topology = Topology.of(self.mesh, self.walls,
                                        lambda chain: self.moving(chain, self.mesh),
                                        self.mirrors)
        self.chains = self.topology.chains
        self.contacts = self._contact_angles()

    def _contact_angles(self) -> list[ContactAngles]:
        """``cos Psi`` along every chain, on its own wall, from the force the film exerts
        on its vertices: ``-grad A``, or ``-grad (A - p V)`` with a gas body."""
        top, points = self.topology, self.mesh.points
        if not self.chains:
            return []
        force = -area_gradient(points, top.fans)  # the ring films' contact.contact_angles
        if self.gas_body is not None:
            force = force + self.gas[1] * self.gas_body.sign * volume_gradient(points, top.fans)
        return [ca for k, members in top.groups for ca in angles_from_force(
            self.mesh, [self.chains[c] for c in members], force,
            self.walls[k] if self.walls else None, self.mirrors)]

    def movable(self) -> tuple[np.ndarray, np.ndarray]:
        """Mesh indices of the SPB vertices that move (the system's ``moving``), and
        their chain positions."""
        return self.topology.movable, self.topology.where

    def spb_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities (in v0) and shortest edges of the moving SPB vertices
        (computed once per relaxed film; the arrays are the caller's to keep)."""
        if self._state[0] is not self.mesh:
            self._state = (self.mesh, self._spb_state())
        x, v, edge = self._state[1]
        return x.copy(), v.copy(), edge.copy()

    def _spb_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx, flat = self.topology.movable, self.topology.flat
        cos = np.concatenate([ca.cos_psi for ca in self.contacts])[flat] \
            if len(idx) else np.zeros(0)
        normal = np.concatenate([ca.normal for ca in self.contacts])[flat] \
            if len(idx) else np.zeros((0, 3))
        speed = np.array([self.law.speed(c) for c in cos])
        vel = speed[:, None] * normal if len(idx) else np.zeros((0, 3))
        if self.topology.junctions:  # a vertex on two walls: along their shared curve
            vel, _ = self.topology.junction_velocities(
                self.walls, self.mesh.points, vel, np.concatenate(
                    [ca.force for ca in self.contacts])[flat], self.law.speed, self.junction)
        return self.mesh.points[idx].copy(), vel, local_edge_length(self.mesh, idx)

    def cos_psi_all(self) -> np.ndarray:
        """``cos Psi`` at every SPB vertex, chain after chain."""
        return np.concatenate([c.cos_psi for c in self.contacts]) if self.contacts \
            else np.zeros(0)

    def dissipation_rate(self) -> float:
        """``sum_i v_i cos(Psi_i) l_i`` over the moving SPB vertices (``R^2`` per ``R/v0``,
        per unit tension): the rate at which the friction law dissipates area now."""
        vel = self.spb_state()[1] if self.topology.junctions else None
        return self.topology.dissipation_rate(self.contacts, self.law, vel)

    def health(self, full: bool = True) -> Health:
        """The geometric health checks of the current film (scene ``[health]``)."""
        h = check(self.mesh, self.chains, self.cos_psi_all(), self.scene.health,
                  self.walls, full=full, mirrors=self.mirrors)
        touch = self.plate_contacts()
        h.plate_contacts = touch.count
        if len(touch.away):
            h.fail("plate_contact", plate_contact.describe(self.mesh, touch.away) +
                   ": a new contact line there is not modelled")
        return h

    def stiffness(self) -> float:
        """Decay rate of the fastest SPB wiggle the mesh can hold (1 / (R/v0)).

        A wiggle of wavenumber k moves the contact angle by ``d cos Psi = -k dX``
        (the film near the SPB is a harmonic graph over the plate), so it decays at
        ``lambda = v'(c) k``; the mesh holds ``k <= pi / l`` with ``l`` the SPB spacing.
        Explicit steps are stable while ``dt * lambda < 2``. At a mirror end ``l`` is the
        whole dual length, twice the stored half: the chain goes on in its mirror image.
        Against the eigenvalues of the SPB speeds' Jacobian measured by finite
        differences (each column a displaced vertex and a relaxed film;
        ``tests/evolver/test_stiffness.py``) this overestimates by 1.2 on the draft mesh
        at the start and by 1.4-1.5 on the standard mesh at steps 200 and 600 of the
        default scene; with the stored half at the mirror end, the neck's end vertex
        doubled it (2.6-2.7).
        """
        rates = [self.law.slope(ca.cos_psi[m]) * np.pi / (ca.length[m] * whole[m])
                 for ca, mask in zip(self.contacts, self.topology.masks)
                 for whole in [self._mirror_ends(ca.chain)]
                 for m in [mask & (ca.length > 0)]]
        rates = np.concatenate(rates) if rates else np.zeros(0)
        return float(rates.max()) if rates.size else 0.0

    @staticmethod
    def _mirror_ends(chain: SpbChain) -> np.ndarray:
        """Per chain vertex: 2 at an end on a mirror (its stored dual length is half
        the whole one), else 1."""
        whole = np.ones(len(chain.vertices))
        if chain.mirror_start:
            whole[0] = 2.0
        if chain.mirror_end:
            whole[-1] = 2.0
        return whole

    # -- moving it ------------------------------------------------------------------
    def move_spb(self, targets: np.ndarray, elapsed: float | None = None) -> None:
        """Move the moving SPB vertices to ``targets`` (within their walls), carry the
        nearby free vertices along, relax, refresh. ``elapsed``: the time from the step's
        start (``clock``) of the film moved to, which a flux's volume follows (None:
        the volume stays)."""
        idx, _ = self.movable()
        disp = targets - self.mesh.points[idx]
        disp = self.wall.move(self.mesh.points[idx], disp) if len(self.walls) < 2 else \
            self.topology.within_walls(self.walls, self.mesh.points, disp)
        self.clamped = clamp_to_mirrors(self.mesh, idx, disp, self.mirrors)
        all_spb = self.topology.spb
        all_disp = np.zeros((len(all_spb), 3))
        all_disp[self.topology.flat] = disp
        mesh_spec = self.scene.mesh
        carry = carry_along(self.mesh, all_spb, all_disp, mesh_spec.carry_length,
                            mesh_spec.carry == "rigid", self.mirrors)
        self.carried = len(carry.index)
        m = self.mesh
        axes = self.wall.axes if len(self.walls) < 2 else "xyz"
        self.surface.set_positions(m.ids[idx], m.points[idx] + disp, axes=axes, defer=True)
        if len(carry.index):
            # the carried displacements are multiples of the SPB's, within the wall's axes
            self.surface.set_positions(m.ids[carry.index],
                                       m.points[carry.index] + carry.displacement,
                                       axes=axes, defer=True)
        gas = self.gas_body
        if gas is not None and gas.flux and elapsed is not None:
            self.surface.set_gas_volume(gas.volume_at(self.clock + elapsed))
        sweeps, check = self.relax_plan
        # sends the moves, the sweep and the export as one batch
        self.relax(force_check=check, min_sweeps=sweeps)

    def snapshot(self) -> Snapshot:
        """Keep the film as it is now (in Evolver; sent with the next batch) to come
        back to with :meth:`restore`."""
        self.surface.save()
        return Snapshot(self.mesh, self.area_norm(), self.gas)

    def restore(self, snapshot: Snapshot) -> None:
        """Put every vertex back where it was at ``snapshot`` (same topology: within a
        step); Python's view of the film is then the snapshot's (a flux's volume too)."""
        mesh = snapshot.mesh
        if len(mesh.points) != len(self.mesh.points) or (mesh.ids != self.mesh.ids).any():
            raise RuntimeError("cannot undo the step: the mesh changed topology")
        if self.gas_body is not None and self.gas_body.flux:
            self.surface.set_gas_volume(snapshot.gas[0])
        self.surface.restore(mesh)
        self.refresh(mesh, snapshot.gas if self.gas_body is not None else None)

    def relax(self, force_check: bool = False, min_sweeps: int = 1,
              counts_as_step: bool = True, first: str | None = None) -> RelaxStats:
        """Relax with the SPB fixed; every ``relax.check_every`` steps (or if
        ``force_check``) repeat sweeps until the largest change of ``cos Psi`` and of
        any vertex position (in mean edge lengths) over one sweep is below
        ``relax.tolerance``. ``first``: the method of the first ``min_sweeps - 1``
        sweeps (``hessian_seek`` after a cut: its line search never raises the area,
        where a plain Newton step from far away can send the film flying)."""
        r, state = self.scene.relax, self.state
        state.steps_since_check += int(counts_as_step)
        check = force_check or state.steps_since_check >= r.check_every
        sweeps = indefinite = 0
        for _ in range(min_sweeps - 1):
            indefinite += self.surface.relax_sweep(first or r.method, r.g_steps)
            sweeps += 1
        bad, mesh = self.surface.relax_and_export(r.method, r.g_steps)
        indefinite += bad
        sweeps += 1
        self.refresh(mesh)
        residual = math.nan
        if check:
            state.steps_since_check = 0
            while True:
                before_pts = self.mesh.points.copy()
                before_cos = self.cos_psi_all()
                # vertices on the plate face held for the check (pin_contacts)
                bad, mesh = self.surface.relax_and_export(r.method, r.g_steps, pin=True)
                indefinite += bad
                sweeps += 1
                self.refresh(mesh)
                residual = self._change(before_pts, before_cos)
                if residual <= r.tolerance or sweeps >= r.max_iterations:
                    break
        self.relax_stats = RelaxStats(sweeps, residual, indefinite)
        return self.relax_stats

    def _place_new_spb_vertices(self, old_spb: set[int]) -> None:
        """SPB vertices added by refinement onto the smooth SPB, each chain on its wall."""
        for k, members in self.topology.groups:
            wall = self.walls[k]
            idx, where = place_new_spb_vertices(self.mesh, [self.chains[c] for c in members],
                                                old_spb)
            if len(idx):
                self.surface.set_positions(self.mesh.ids[idx], wall.project(where),
                                           axes=wall.axes)

    def plate_contacts(self) -> plate_contact.Contacts:
        """The free vertices in contact with a one-sided wall's face (the plate), by
        where they are (none without one)."""
        if self.wall is None or not self.wall.one_sided:
            return plate_contact.classify(self.mesh, [], np.zeros(0, int), 0.0, 0.0)
        half = self.wall.offset
        return plate_contact.classify(self.mesh, self.chains,
                                      plate_contact.on_face(self.mesh, half),
                                      self.scene.stop.pinch_radius, half)

    def _change(self, before_pts: np.ndarray, before_cos: np.ndarray) -> float:
        if before_pts.shape != self.mesh.points.shape:
            return math.inf
        edges = self.mesh.edges
        mean_edge = float(np.mean(np.linalg.norm(
            self.mesh.points[edges[:, 1]] - self.mesh.points[edges[:, 0]], axis=1)))
        moved = float(np.max(np.linalg.norm(self.mesh.points - before_pts, axis=1))) / mean_edge
        now = self.cos_psi_all()
        dcos = float(np.max(np.abs(now - before_cos))) if now.shape == before_cos.shape \
            and now.size else 0.0
        return max(moved, dcos)

    def remesh(self, near_spb: bool = True, stages: int = 1, scale: float = 1.0,
               spb_free: bool = False) -> RemeshCounts:
        """Mesh maintenance (see :mod:`orchestrate.physics.remesh`), then relax.

        ``near_spb``: refine near the plate to ``mesh.spb_edge_max``. The loop turns it
        off after the pinch, and deletes edges up to ``mesh.post_pinch_edge_min``: the
        film lying flat on the plate at the SPB end would otherwise gather small
        facets that the advancing end folds over.

        ``scale``: multiplies every edge bound (the start refines to the run's bounds
        divided by ``1 + stretch``, so that the stretched mesh already meets them);
        ``spb_free``: leave the SPB free to slide afterwards (the relaxed start), and
        relax with it free.

        Equiangulation and vertex averaging run only when edges were refined or deleted
        or a facet angle is below ``mesh.smooth_angle_deg``: smoothing a good mesh
        would move vertices for nothing, and a film at rest would never settle.

        ``stages`` > 1 deletes short edges in that many passes of growing length (the
        shortest first), for a mesh where many edges are short at once: the first
        remesh after the pinch, whose larger ``edge_min`` removes a quarter to a half of
        the vertices, once tangled Evolver's surface (``RemeshBroke``; the loop then
        restarts Evolver on the film before and remeshes in stages).
        """
        s, m = self.surface, self.scene.mesh
        on_wall = self.wall is not None  # the film has an SPB on its wall
        old_spb = {int(self.mesh.ids[i]) for ch in self.chains for i in ch.vertices}
        band = self.wall.band_top(m.spb_band) if on_wall else None
        near_y = band if band is not None else -1e30
        near_edge = scale * ((m.spb_edge_max or m.edge_max) if near_spb else m.edge_max)
        edge_min = scale * (m.edge_min if near_spb else max(m.edge_min, m.post_pinch_edge_min))
        edge_max = scale * m.edge_max
        refined = deleted = 0
        # Evolver's pass over every edge (its needle test is interpreted) costs more than
        # a sweep; when no edge is within reach of a bound it would change nothing
        if needs_remesh(self.mesh, edge_min, edge_max, m.needle, near_edge, near_y):
            if on_wall:
                s.fix_plate(False)  # so that short SPB edges merge too
            for k in range(1, stages):  # deletions only, from the shortest
                _, gone = s.remesh_edges(edge_min * k / stages, 1e30, 0.0, 1e30)
                deleted += gone
            added, gone = s.remesh_edges(edge_min, edge_max, m.needle, near_edge, near_y)
            refined, deleted = added, deleted + gone
            if on_wall:
                s.fix_plate(not spb_free)
                if refined:
                    self.refresh()
                    self._place_new_spb_vertices(old_spb)
        swapped = averaged = 0
        if refined or deleted or facet_angles(self.mesh).min() < m.smooth_angle_deg:
            swapped, averaged = s.smooth(average=True)
        if refined or deleted or swapped or averaged:
            sweeps = self.relax_stats.iterations
            self.relax(counts_as_step=False)
            self.relax_stats.iterations += sweeps
        return RemeshCounts(refined, deleted, swapped, averaged)
