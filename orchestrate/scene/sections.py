"""Scenes: what to simulate, as data; the sections of a scene file and their keys.

A scene file ``runs/<name>.toml`` declares the film's geometry, the plate (if any),
the symmetry used, the stretch, the friction law (if any), the mesh, the time
stepping, the relaxation, when to stop and what to write. Only declared effects are
simulated: without a wall (``[plate]``, ``[rod]``, tubes) there is no SPB and no
contact-angle work; without ``[friction]`` the run is a static solve.

Each key carries what it expects and a check of its range (``_f``); reading and
validating a file is :mod:`orchestrate.scene.load`. Units: lengths in ``R`` (the ring radius)
except ``geometry.ring_radius`` itself (the user's length unit; metres when the friction
law has gamma and eta); speeds in ``v0``, the speed where friction balances the film's
pull at ``Psi = 0``; times (``time.dt``, ``stop.*``) in ``R/v0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from analysis.kernel.catenoid import A_C
from orchestrate.physics.catenoid import D_CRITICAL
from analysis.kernel.friction import (MAX_EXPONENT, MIN_EXPONENT, FrictionLaw, PowerLaw,
                                          TableLaw, law_from_terms, v0_from_physics)
from orchestrate.physics.mesh import MIRRORS, Domain, MirrorPlane
from orchestrate.physics.wall import Cylinder, Plane, Wall
from orchestrate.scene.cell import Cell, Drive, Pillar
from orchestrate.scene.fields import SceneError, _f, _nonneg, _positive, _within
from orchestrate.scene.mobius import Mobius
from orchestrate.scene.numerics import HealthChecks, MeshSpec, Relax, TimeStepping
from orchestrate.scene.rings import Rings
from orchestrate.scene.separation import Separation

__all__ = ["SceneError", "SECTIONS", "TOP_KEYS", "Scene", "Separation", "MeshSpec",
           "TimeStepping", "Relax", "HealthChecks"]


#: Speed scale v0 and ring radius R: any unit, but times are written in R/v0, which
#: must stay an ordinary float (v0 = 1e-320 gave t = inf).
V0_RANGE = (1e-9, 1e9)


@dataclass(frozen=True)
class Geometry:
    """The rings and the starting film."""

    kind: str = _f("catenoid", '"catenoid" (two coaxial rings), "ring_rod" (a ring and a rod '
                               'along its axis, [rod]), "frame" (two half rings and a '
                               'contour on the plate, [frame]), "hele_shaw" (a lamella '
                               'between two plates, [cell]) or "mobius" (a one-sided film '
                               'on the boundary of a band, [mobius])',
                   lambda s: s in GEOMETRY_KINDS)
    ring_radius: float = _f(1.0, "a number in [1e-9, 1e9] (R, in your length unit; in "
                                 "metres when friction gives gamma, eta, prefactor)",
                            _within(1e-9, 1e9))
    half_separation: float = _f(0.65, f"a number in [0.05, d_c] (d/R of the initial "
                                      "catenoid; below 0.05 R the film is a band too narrow "
                                      "to mesh, above d_c there is no catenoid: d_c = "
                                      f"{D_CRITICAL:.6f} for rings of wire of zero thickness, "
                                      "the fold d_c(w) for [rings] tube_radius = w)",
                                lambda d: 0.05 <= d < 1)
    branch: str = _f("stable", '"stable" or "unstable"', lambda s: s in ("stable", "unstable"))
    start: str = _f("relaxed", '"relaxed" (the film in equilibrium with the plate, its SPB '
                               'sliding freely: Psi = pi/2) or "exact_catenoid" (the exact '
                               'catenoid cut by the plate face, its SPB held there: '
                               'cos Psi = t/(2r), not an equilibrium)',
                    lambda s: s in ("relaxed", "exact_catenoid"))
    ring_height: float = _f(0.6825, "a positive number (h/R: the ring's plane z = h, "
                                    "ring_rod only)", _positive)


#: The geometries a scene may declare (``geometry.kind``).
GEOMETRY_KINDS = ("catenoid", "ring_rod", "frame", "hele_shaw", "mobius")


@dataclass(frozen=True)
class Rod:
    """A rod ``(x - offset)^2 + y^2 <= radius^2`` along the ring's axis (``ring_rod``);
    the film meets it along an SPB that starts at height ``spb_height``."""

    #: default: the critical catenoid's neck radius a_c, to the 4 digits the scenes give
    radius: float = _f(round(A_C, 4), "a number in (0, 1) (rho/R)", lambda r: 0 < r < 1)
    offset: float = _f(0.0, "a number >= 0 (R): the rod's axis is at x = offset, y = 0",
                       _nonneg)
    spb_height: float = _f(0.1, "a number (s0/R): the SPB's height on the rod at the start "
                                "(below geometry.ring_height)", math.isfinite)

    def wall(self, half_separation: float) -> Wall:
        """The rod's surface, which carries the SPB."""
        return Cylinder(self.radius, self.offset)


@dataclass(frozen=True)
class Plate:
    """The glass plate ``|y| <= t/2`` that cuts the catenoid into hemicatenoids."""

    thickness: float = _f(0.008, "a number in [0, 0.5) (t/R)", lambda t: 0 <= t < 0.5)

    def wall(self, half_separation: float) -> Wall:
        """The plate's face ``y = t/2``, which carries the SPB."""
        return Plane(self.thickness / 2)


@dataclass(frozen=True)
class Frame:
    """A fixed frame (``geometry.kind = "frame"``): the two half rings and a contour on the
    plate taken from a run directory (``run``, at ``t_minus_tp``) or a CSV file
    (``contour``, columns ``z`` and ``zeta`` in plate coordinates, R); paths relative to
    the scene file."""

    run: str = _f("", "a run directory of a hemicatenoid run (relative to the scene file)")
    t_minus_tp: float = _f(-0.2, "a number < 0 (R/v0): the instant of the run's SPB that "
                                 "becomes the contour", lambda t: t < 0)
    contour: str = _f("", "a CSV file with columns z, zeta (R; relative to the scene file)")
    wire_radius: float = _f(0.01, "a positive number (R): the printed wire's radius in "
                                  "frame.stl", _positive)
    eigenvalue: bool = _f(True, "true or false: compute the Hessian's lowest eigenvalue")
    stages: int = _f(20, "an integer >= 1: stages in which the wire moves from the start's "
                         "catenoid to the contour", lambda k: k >= 1)


@dataclass(frozen=True)
class Symmetry:
    """Mirror planes used to store only part of the film."""

    mirrors: tuple[str, ...] = _f(tuple, 'a list drawn from "x", "y", "z" without repeats',
                                  lambda m: set(m) <= {"x", "y", "z"} and len(set(m)) == len(m))


@dataclass(frozen=True)
class Stretch:
    """After relaxing at ``half_separation``, scale ``z`` (and the rings) by ``1 + factor``."""

    factor: float = _f(0.0, "a number in [-0.2, 0.5] (z scaled by 1 + factor; beyond it "
                            "the stretched film is too far from a minimal surface for the "
                            "first Newton sweeps: -0.3 and 0.99 broke the film at step 1)",
                       lambda s: -0.2 <= s <= 0.5)


@dataclass(frozen=True)
class FrictionTerm:
    """One term ``A Ca^n`` of a friction law written as a sum (``[[friction.terms]]``)."""

    prefactor: float
    exponent: Fraction


@dataclass(frozen=True)
class Friction:
    """SPB friction law: one power ``f/gamma = A Ca^n``, i.e. ``v = v0 cos(Psi)^(1/n)``
    (give ``v0`` or gamma, eta, prefactor), or a sum of ``terms``, or a ``table``; see
    :mod:`orchestrate.scene.friction` for the forms and their units."""

    exponent: Fraction = _f(Fraction(2, 3), f'a rational in [{MIN_EXPONENT}, {MAX_EXPONENT}] '
                                            'such as "2/3", 0.5 or 1 (v = v0 cos(Psi)^(1/n): '
                                            "at n = 1/10 a film at cos Psi ~ 0.1 already "
                                            "creeps at 1e-10 v0; above 2 the law is nearly a "
                                            "constant speed)",
                            lambda n: MIN_EXPONENT <= n <= MAX_EXPONENT)
    v0: float = _f(1.0, f"a number in [{V0_RANGE[0]:g}, {V0_RANGE[1]:g}] (speed scale, "
                        "ring radii per time unit; from gamma, eta, prefactor when they "
                        "are given)", _within(*V0_RANGE))
    gamma: float = _f(0.0, "a number in [1e-3, 1] (surface tension, N/m: soap solutions "
                           "0.02-0.04, water 0.072)", _within(1e-3, 1.0, zero=True))
    eta: float = _f(0.0, "a number in [1e-5, 1e3] (bulk viscosity, Pa s: water 1e-3, "
                         "glycerol 1.4)", _within(1e-5, 1e3, zero=True))
    prefactor: float = _f(0.0, "a number in [1e-3, 1e3] (the friction law's A in "
                               "A gamma Ca^n)", _within(1e-3, 1e3, zero=True))
    #: read by orchestrate.scene.friction (not by the generic key reader)
    terms: tuple[FrictionTerm, ...] = _f(tuple, "[[friction.terms]] tables", internal=True)
    table: str = _f("", "a CSV file of Ca, f_over_gamma (absolute once resolved)",
                    internal=True)
    #: the table's rows (Ca, f/gamma), read from ``table``: never a key of a scene file
    table_points: tuple[tuple[float, float], ...] = field(default=(), metadata={"derived": True})

    @property
    def law(self) -> FrictionLaw:
        """The law in ``Ca`` (:mod:`analysis.kernel.friction`), speeds in ``v0``."""
        if self.table:
            return TableLaw(tuple(p[0] for p in self.table_points),
                            tuple(p[1] for p in self.table_points))
        if self.terms:
            return law_from_terms(tuple(t.prefactor for t in self.terms),
                                  tuple(t.exponent for t in self.terms))
        return PowerLaw(self.exponent, self.prefactor or None)

    @property
    def speed_scale(self) -> float:
        """``v0``, the speed where ``f = 2 gamma``: m/s from gamma and eta, else the
        scene's ``v0`` (user's length unit per time unit)."""
        if not self.gamma:
            return self.v0
        law = self.law
        if isinstance(law, PowerLaw):
            return v0_from_physics(self.gamma, self.eta, law.prefactor, law.exponent)
        return self.gamma / self.eta * law.ca_max


@dataclass(frozen=True)
class Stop:
    """When a run ends (times in R/v0, lengths in R)."""

    pinch_radius: float = _f(0.02, "a positive number (R): neck radius that triggers the pinch",
                             _positive)
    after_pinch: float = _f(0.5, "a number >= 0 (R/v0): run this long after the pinch", _nonneg)
    t_max: float = _f(100.0, "a positive number (R/v0): give up after this time", _positive)
    max_steps: int = _f(1_000_000, "a positive integer", lambda k: k > 0)
    settled_cos_psi: float = _f(1e-4, "a positive number: stop when every |cos Psi| is below "
                                      "it (film at rest)", _positive)


@dataclass(frozen=True)
class Output:
    """What a run writes, how often."""

    spb_every: int = _f(10, "a positive integer (steps between SPB contours in spb.csv)",
                        lambda k: k > 0)
    #: Each checkpoint restarts Evolver from the saved film (so that a resumed run goes
    #: through the states of an uninterrupted one); the restart keeps the integrator's
    #: memory, the ring parameters and Evolver's edge order, so t_p does not depend on
    #: the cadence (100 against 1000 on the quick scene: 1e-15 R/v0); after the pinch
    #: the cuts carry the restart's 1e-16 to a few steps' difference at the end.
    checkpoint_every: int = _f(1000, "a positive integer (steps between checkpoints; "
                                     "t_p does not depend on it, to 1e-14 R/v0)",
                               lambda k: k > 0)
    snapshot_spacing: float = _f(0.01, "a number >= 1e-4 (R/v0 between mesh snapshots near "
                                       "and after the pinch; ten times that before; below "
                                       "1e-4 every step would be dumped)",
                                 lambda x: 1e-4 <= x < math.inf)
    snapshot_window: float = _f(1.0, "a positive number (R/v0 before the pinch from which "
                                     "snapshots are dense)", _positive)
    contour_window: float = _f(0.5, "a number >= 0 (R/v0): SPB contours every step for "
                                    "|t - t_p| below it (0: every spb_every steps only)",
                               _nonneg)


@dataclass(frozen=True)
class Scene:
    """A validated scene. ``plate`` and ``friction`` are None when not declared."""

    name: str
    path: Path
    description: str = ""
    preset: str = "standard"
    template: str = ""
    datafile: Path | None = None
    geometry: Geometry = field(default_factory=Geometry)
    plate: Plate | None = None
    rod: Rod | None = None
    rings: Rings | None = None
    frame: Frame | None = None
    cell: Cell | None = None
    drive: Drive | None = None
    pillar: Pillar | None = None
    mobius: Mobius | None = None
    symmetry: Symmetry = field(default_factory=Symmetry)
    stretch: Stretch = field(default_factory=Stretch)
    friction: Friction | None = None
    mesh: MeshSpec = field(default_factory=MeshSpec)
    time: TimeStepping = field(default_factory=TimeStepping)
    relax: Relax = field(default_factory=Relax)
    stop: Stop = field(default_factory=Stop)
    health: HealthChecks = field(default_factory=HealthChecks)
    separation: Separation = field(default_factory=Separation)
    output: Output = field(default_factory=Output)

    @property
    def dynamic(self) -> bool:
        return self.friction is not None

    @property
    def walls(self) -> tuple[Wall, ...]:
        """The walls the film's SPBs lie on, one per declared section of
        :data:`WALL_SECTIONS` that declares one (the plate's face, the rod, the rings'
        tube; the cell's plate and its pillar), in that order."""
        return tuple(w for k in WALL_SECTIONS if getattr(self, k) is not None
                     for w in [getattr(self, k).wall(self.geometry.half_separation)] if w)

    @property
    def wall(self) -> Wall | None:
        """The first of :attr:`walls` (the one SPB wall of most scenes), or None."""
        walls = self.walls
        return walls[0] if walls else None

    @property
    def mirror_planes(self) -> dict[str, MirrorPlane]:
        """The film's mirror planes with their offsets: a declared section's of
        :data:`MIRROR_SECTIONS` (the cell's), else those through the origin."""
        for k in MIRROR_SECTIONS:
            if getattr(self, k) is not None:
                return getattr(self, k).mirrors()
        return MIRRORS

    @property
    def length_key(self) -> str:
        """The scene key of the length unit, in the user's unit: a declared section's of
        :data:`LENGTH_SECTIONS` (``cell.gap``), else ``geometry.ring_radius``."""
        for k, (key, _) in LENGTH_SECTIONS.items():
            if getattr(self, k) is not None:
                return f"{k}.{key}"
        return "geometry.ring_radius"

    @property
    def length_symbol(self) -> str:
        """The length unit's symbol in the outputs' words: ``R``, or ``h`` in a cell."""
        for k, (_, symbol) in LENGTH_SECTIONS.items():
            if getattr(self, k) is not None:
                return symbol
        return "R"

    @property
    def length_unit(self) -> float:
        """The length unit (``R``, or the cell's gap ``h``) in the user's unit."""
        section, key = self.length_key.split(".")
        return float(getattr(getattr(self, section), key))

    @property
    def plate_half_thickness(self) -> float | None:
        """``t/2``: the plate face is ``y = t/2`` (R); None without a plate."""
        return self.plate.thickness / 2 if self.plate is not None else None

    @property
    def domain(self) -> Domain:
        """The meshed part of the film: the mirrors and the plate of this scene."""
        return Domain(frozenset(self.symmetry.mirrors), self.plate_half_thickness,
                      rod=self.rod is not None, tube=self.rings is not None and self.rings.thick)

    @property
    def zip_width(self) -> float:
        """The ribbon width of ``zip_rule = "width"`` (R)."""
        return self.separation.zip_width or self.stop.pinch_radius

    @property
    def v0(self) -> float:
        """Speed scale in the user's length unit per time unit (m/s with gamma and eta):
        the speed where friction balances ``2 gamma`` (``Psi = 0``)."""
        return self.friction.speed_scale if self.friction is not None else 0.0

    @property
    def time_unit(self) -> float:
        """``L / v0`` with ``L`` the length unit (``R``; ``h`` in a cell): the time unit
        of every time in the outputs."""
        return self.length_unit / self.v0 if self.dynamic else 1.0


#: The sections that may declare a wall (each has a ``wall(half_separation)``, None
#: when it declares none, for rings at ``z = +-half_separation``), in the order of
#: :attr:`Scene.walls`: the plate, the rod or the rings' tube of a ring film; the cell's
#: plate and its pillar.
WALL_SECTIONS = ("plate", "rod", "rings", "cell", "pillar")
#: The sections that declare the film's mirror planes (each has a ``mirrors()``).
MIRROR_SECTIONS = ("cell",)
#: The sections that declare the length unit: its key there and its symbol.
LENGTH_SECTIONS = {"cell": ("gap", "h")}

SECTIONS = {"geometry": Geometry, "plate": Plate, "rod": Rod, "rings": Rings, "frame": Frame,
            "cell": Cell, "drive": Drive, "pillar": Pillar, "mobius": Mobius,
            "symmetry": Symmetry, "stretch": Stretch, "friction": Friction, "mesh": MeshSpec,
            "time": TimeStepping, "relax": Relax, "stop": Stop, "health": HealthChecks,
            "separation": Separation, "output": Output}
TOP_KEYS = {"name": str, "description": str, "template": str, "datafile": str, "preset": str}
