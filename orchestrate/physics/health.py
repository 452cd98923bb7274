"""Health checks on the film after every step, and what to do when one fails.

Each check is cheap (numpy on the exported mesh) and its value is recorded in
``timeseries.csv``. A failed check triggers its remedy (the step is undone first, see
``orchestrate.run.engine``), at most ``health.max_remedies`` times in a row; then the run
stops and its ``status`` names the check, the step and the values.

=====================  ==================================================  ===========
check                  fails when                                          remedy
=====================  ==================================================  ===========
``non_finite``         a coordinate, an area or a cos Psi is NaN or inf     smaller step
``off_constraint``     a vertex is off its plane (mirror, plate) by more    smaller step
                       than ``constraint_tol``, across a mirror plane,
                       through the plate face (a one-sided constraint:
                       beyond rounding, ``PLATE_ROUNDING``) or more than
                       ``penetration_tol`` into a rod
``spb_crossing``       an SPB vertex crosses the axis (x <= 0 off the       smaller step
                       mirror) or the SPB intersects itself
``inverted``           two facets sharing an edge face opposite ways        remesh
                       (normals at more than ``fold_deg``)
``min_angle``          the smallest facet angle is below ``min_angle_deg``  remesh
``area_increase``      the area grew by more than ``area_tol`` in a step    smaller step
``dissipation``        ``|dA - dA_pred| > balance_tol |dA_pred|`` (when     smaller step
                       ``|dA_pred|`` exceeds ``balance_floor``: below it
                       the change is lost in the relaxation's error)
``relaxation``         the convergence check ended above tolerance          re-relax
``plate_contact``      a free vertex lies on the plate face away from the   none: stop
                       SPB (:mod:`orchestrate.physics.plate_contact`)
=====================  ==================================================  ===========

The facet checks (``inverted``, ``min_angle``) run every ``health.every`` steps, the
others every step. "Smaller step": the step is undone and redone as two half steps. "Remesh": undone,
mesh maintenance, redone. "Re-relax": more relaxation sweeps. Units: lengths in R,
areas normalised like ``area_norm``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from orchestrate.physics.mesh import MIRRORS, Mesh, MirrorPlane, facet_angles, folded_facet_pairs
from orchestrate.physics.spb import SpbChain, self_intersects
from orchestrate.physics.wall import Wall

#: How far below the plate face a free vertex may be found (R): the plate is a one-sided
#: constraint (:mod:`orchestrate.physics.plate_contact`), so only rounding.
PLATE_ROUNDING = 1e-9

REMEDY = {"non_finite": "smaller_step", "off_constraint": "smaller_step",
          "spb_crossing": "smaller_step", "inverted": "remesh", "min_angle": "remesh",
          "area_increase": "smaller_step", "dissipation": "smaller_step",
          "relaxation": "re_relax", "plate_contact": "none"}


@dataclass
class Health:
    """Values of every check for one film state, and which checks failed."""

    min_angle_deg: float = math.nan
    skinny: int = 0  # facets with an angle below skinny_deg
    inverted: int = 0
    max_offset: float = 0.0  # largest distance off a constraint plane (R)
    plate_gap: float = math.nan  # lowest free vertex above the plate face (R; < 0: below)
    spb_crossing: int = 0
    plate_contacts: int = 0  # free vertices on the plate face
    bad_vertices: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # of bad facets
    failed: list[str] = field(default_factory=list)
    detail: dict[str, str] = field(default_factory=dict)

    def fail(self, check: str, detail: str) -> None:
        self.failed.append(check)
        self.detail[check] = detail

    def describe(self) -> str:
        return "; ".join(f"{c}: {self.detail[c]}" for c in self.failed)

    def row(self) -> dict:
        return {"min_angle_deg": self.min_angle_deg, "skinny_facets": self.skinny,
                "inverted_facets": self.inverted, "max_offset": self.max_offset,
                "plate_gap": self.plate_gap, "plate_contacts": self.plate_contacts,
                "health": "+".join(dict.fromkeys(self.failed)) or "ok"}


def check(mesh: Mesh, chains: list[SpbChain], cos_psi: np.ndarray, settings,
          wall: Wall | tuple[Wall, ...] | None, full: bool = True,
          mirrors: dict[str, MirrorPlane] | None = None,
          only: np.ndarray | None = None) -> Health:
    """Geometric checks of one relaxed film (``settings``: the scene's ``[health]``);
    ``wall``: the wall its SPB lies on, or its walls (``plate_gap`` is the first's);
    ``mirrors``: its mirror planes (default those through the origin).

    The facet checks (angles, folds) cost most; with ``full=False`` they are skipped
    (the loop runs them every ``health.every`` steps and on every retried step).
    ``only``: the vertex checks on these vertices alone (mesh indices: the SPB's
    neighbourhood, where a step between two whole exports knows the film), and no
    facet checks.
    """
    h = Health()
    pts = mesh.points if only is None else mesh.points[only]
    if not (np.isfinite(pts).all() and np.isfinite(cos_psi).all()):
        h.fail("non_finite", "NaN or inf in the vertex coordinates or in cos Psi")
        return h
    if full and only is None:
        _facet_checks(mesh, settings, h)
    walls = () if wall is None else (wall,) if not isinstance(wall, tuple) else wall
    _constraint_checks(mesh, chains, settings, walls, h,
                       MIRRORS if mirrors is None else mirrors, only)
    return h


def _facet_checks(mesh: Mesh, settings, h: Health) -> None:
    angles = facet_angles(mesh)
    h.min_angle_deg = float(np.nanmin(angles)) if angles.size else math.nan
    h.skinny = int(np.sum(angles.min(axis=1) < settings.skinny_deg))
    if not math.isfinite(h.min_angle_deg) or h.min_angle_deg < settings.min_angle_deg:
        h.fail("min_angle", f"smallest facet angle {h.min_angle_deg:.3g} deg "
                            f"< {settings.min_angle_deg} deg")
    pairs = folded_facet_pairs(mesh, settings.fold_deg)
    h.inverted = len(pairs)
    bad = np.union1d(pairs.ravel(), np.flatnonzero(angles.min(axis=1) < settings.min_angle_deg))
    h.bad_vertices = np.unique(mesh.faces[bad.astype(int)].ravel()) if bad.size else h.bad_vertices
    if h.inverted:
        h.fail("inverted", f"{h.inverted} edges between facets folded by more than "
                           f"{settings.fold_deg} deg")


def _constraint_checks(mesh: Mesh, chains: list[SpbChain], settings,
                       walls: tuple[Wall, ...], h: Health,
                       mirrors: dict[str, MirrorPlane], only: np.ndarray | None = None) -> None:
    offsets = []
    points = mesh.points if only is None else mesh.points[only]
    ring = mesh.ring if only is None else mesh.ring[only]

    def on_it(name: str) -> np.ndarray:
        on = mesh.on_constraint(name)
        return on if only is None else on[only]

    for name, plane in mirrors.items():
        if name not in mesh.labels:
            continue
        side = plane.side(points)
        on = on_it(name)
        offsets.append(np.abs(side[on]).max(initial=0.0))
        if (side < -settings.constraint_tol).any():
            worst = float(side.min())
            h.fail("off_constraint", f"a vertex is across the mirror {name} ({worst:.3g} R)")
    for k, wall in enumerate(walls):
        if wall.label not in mesh.labels:
            continue
        y = wall.gap(points)  # on the plate: y - t/2
        offsets.append(np.abs(y[on_it(wall.label)]).max(initial=0.0))
        # The plate is a one-sided constraint of every free vertex (plate_contact): a
        # vertex may lie on the face (contact, recorded as plate_contacts) but not below
        # it by more than rounding. A rod is not (yet): a hair inside it is contact, down
        # to penetration_tol. A ring ends on the wall: its vertices are not free.
        free = ~on_it(wall.label) & (ring == 0)
        gap = float(y[free].min(initial=np.inf))
        if k == 0:
            h.plate_gap = gap
        limit = PLATE_ROUNDING if wall.one_sided else settings.penetration_tol
        if gap < -limit:
            h.fail("off_constraint", f"a vertex is {-gap:.3g} R through the "
                                     f"{wall.label} face")
    h.max_offset = float(max(offsets, default=0.0))
    if h.max_offset > settings.constraint_tol:
        h.fail("off_constraint", f"a vertex is {h.max_offset:.3g} R off its constraint plane")
    by_label = {w.label: w for w in walls}
    for ch in chains:
        wall = by_label.get(ch.wall, walls[0] if walls else None)
        p = mesh.points[ch.vertices]
        bad = 0
        if wall is None or wall.holds_axis:  # the SPB stays on its side of the axis
            if "mirror_x" in mesh.labels:
                off = ~mesh.on_constraint("mirror_x")[ch.vertices]
                bad = int(np.sum(p[off, 0] <= 0))
            else:
                bad = int(np.sum(np.sign(p[:, 0]) != np.sign(np.median(p[:, 0]))))
        unrolled = p[:, [0, 2]] if wall is None else wall.unroll(p)
        if bad or self_intersects(unrolled):
            h.spb_crossing += bad or 1
    if h.spb_crossing:
        h.fail("spb_crossing", f"{h.spb_crossing} SPB vertices across the axis or the SPB "
                               "crosses itself")


def check_step(h: Health, area_change: float, predicted: float, relax_residual: float,
               relax_tolerance: float, settings, work: float = 0.0) -> Health:
    """The checks on a step's outcome (area and dissipation balance, relaxation).
    ``work``: a gas body's pressure work over the step, ``int p dV``: the energy that
    must not rise is then ``A - p V``, and it falls by the dissipation ``predicted``."""
    energy = area_change - work if work else area_change
    if math.isfinite(energy) and energy > settings.area_tol:
        what = "energy A - pV" if work else "area"
        h.fail("area_increase", f"{what} grew by {energy:.3g} (tolerance {settings.area_tol:g})")
    if math.isfinite(predicted) and abs(predicted) > settings.balance_floor \
            and math.isfinite(energy):
        err = abs(energy - predicted) / abs(predicted)
        if err > settings.balance_tol:
            h.fail("dissipation", f"{'dA - p dV' if work else 'dA'} = {energy:.3g} vs "
                                  f"-dt sum v cos(Psi) l = {predicted:.3g} "
                                  f"({100 * err:.3g}% off)")
    if math.isfinite(relax_residual) and relax_residual > relax_tolerance:
        h.fail("relaxation", f"relaxation residual {relax_residual:.3g} > {relax_tolerance:g}")
    return h
