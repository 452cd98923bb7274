"""The exact translating lamella in a Hele-Shaw cell (docs/lamella.md derives it).

Frame and units. Two parallel plates ``y = 0`` and ``y = h`` (``h`` the gap, the length
unit); the lamella spans the gap across a channel of period ``W`` along ``x`` and moves
along ``+z``; the gas behind it (``z`` smaller) is at a pressure ``Δp`` above the gas
ahead. Pressures are written ``P = h Δp / γ`` (``γ`` the tension of one interface),
speeds in ``v0`` (the SPB friction law's speed at ``Psi = 0``), times in ``h / v0``. By
symmetry only the quarter cell is stored: ``0 <= x <= W/2`` (mirrors ``x = 0`` and
``x = W/2``), ``0 <= y <= h/2`` (the plate ``y = 0``, the mid-gap mirror ``y = h/2``).

Physics, each line checked in docs/lamella.md:

* The film has two interfaces: tension ``2γ``. Invariant along ``x``, its only
  curvature is in the ``(y, z)`` plane, so Laplace's law ``Δp = 2γ / r`` makes its
  cross-section a circular arc of radius ``r = 2γ/Δp = 2h/P``, bulging downstream.
* The arc through the two contact lines ``(y, z) = (0, z_s)`` and ``(h, z_s)`` has its
  centre on mid-gap, ``sqrt(r^2 - h^2/4)`` behind them; its tangent at the plate makes the
  angle ``Psi`` with the plate with ``cos Psi = (h/2)/r = h Δp / (4γ) = P/4 =: c``.
* The SPB balances the film's in-plate pull ``2γ cos Psi`` against friction, so it moves
  at ``v = law.speed(c)`` (``v0 c^(1/n)`` for ``F = A Ca^n``). Every point of the arc
  moves with it: the arc translates rigidly.
* A flux ``Q`` (speed ``V = Q/(hW)``) moves the steady lamella at ``V``, so
  ``law.speed(c) = V``: ``P = 4 c = 4 (V/v0)^n`` for one power law.
* Its length over the gap: ``2 r theta`` with ``sin theta = c`` (``theta`` the arc's
  half-angle, ``theta = pi/2 - Psi``), i.e. ``area_norm = arcsin(c)/c`` times the flat
  lamella's.
* No arc spans the gap when ``r < h/2``: ``P >= 4`` blows the lamella through (at
  ``P = 4`` the arc is the semicircle tangent to both plates, ``Psi = 0``); a flux with
  ``V >= v0`` would need ``P >= 4``.

Evolver's units (the template ``templates/hele_shaw.fe.j2``): the film's tension is 1 and
stands for ``2γ``, lengths are in ``h``. Its energy ``area - p_E volume`` is the physical
one divided by ``2γ``, so its pressure (Lagrange multiplier) is ``p_E = Δp / (2γ)`` per
length: ``P = h Δp / γ = 2 h p_E``; the arc's radius is ``1/p_E``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from analysis.kernel.friction import FrictionLaw, PowerLaw

#: ``P = h Δp/γ`` at which the arc is the semicircle tangent to the plates (``Psi = 0``);
#: at and above it there is no lamella (blow-through).
BLOW_THROUGH = 4.0


def contact_cosine(pressure: float) -> float:
    """``c = cos Psi = h Δp / (4γ)`` of the lamella under ``pressure = h Δp/γ``."""
    return pressure / BLOW_THROUGH


def arc_radius(pressure: float, gap: float = 1.0) -> float:
    """``r = 2γ/Δp = 2h/P`` (in the unit of ``gap``); infinite for a flat lamella."""
    return math.inf if pressure == 0 else 2.0 * gap / pressure


def check_pressure(pressure: float) -> None:
    """ValueError unless an arc spans the gap under ``pressure`` (``0 <= P < 4``)."""
    if not (0.0 <= pressure < BLOW_THROUGH and math.isfinite(pressure)):
        raise ValueError(f"pressure h Δp/γ = {pressure!r} has no lamella: it needs 0 <= P < 4 "
                         "(at 4 the arc is the semicircle tangent to the plates, Psi = 0; "
                         "above, no arc fits in the gap and the lamella blows through)")


def speed(pressure: float, law: FrictionLaw) -> float:
    """Speed (``v0``) of the lamella under ``pressure = h Δp/γ``: ``law.speed(P/4)``."""
    check_pressure(pressure)
    return float(law.speed(np.array([contact_cosine(pressure)]))[0])


def flux_cosine(flux_speed: float, law: FrictionLaw) -> float:
    """``c`` at which the SPB keeps up with a flux of speed ``V = Q/(hW)`` (``v0``):
    ``law.speed(c) = V``; ``V^n`` for one power law, else the root on ``(0, 1)``."""
    if not 0.0 <= flux_speed < 1.0:
        raise ValueError(f"flux speed V = {flux_speed!r} (v0) has no lamella: it needs "
                         "0 <= V < 1 (V = 1 needs P = 4, where the lamella blows through)")
    if flux_speed == 0.0:
        return 0.0
    if isinstance(law, PowerLaw):
        return flux_speed ** float(law.exponent)
    return brentq(lambda c: float(law.speed(np.array([c]))[0]) - flux_speed, 0.0, 1.0,
                  xtol=1e-15, rtol=1e-14)


def flux_pressure(flux_speed: float, law: FrictionLaw) -> float:
    """``h Δp/γ`` of the lamella driven by a flux of speed ``V`` (``v0``): ``4 c(V)``,
    ``4 V^n`` for one power law."""
    return BLOW_THROUGH * flux_cosine(flux_speed, law)


def area_norm(cos_psi: float | np.ndarray) -> float | np.ndarray:
    """The arc's area over the flat lamella's, ``arcsin(c)/c`` (1 at ``c = 0``)."""
    c = np.asarray(cos_psi, float)
    safe = np.where(c == 0, 1.0, c)
    out = np.where(np.abs(c) < 1e-4, 1.0 + c * c / 6.0, np.arcsin(safe) / safe)
    return float(out) if out.ndim == 0 else out


def evolver_pressure(pressure: float, gap: float = 1.0) -> float:
    """Evolver's body pressure ``p_E = Δp/(2γ)`` (per ``gap`` unit) for ``P = h Δp/γ``."""
    return pressure / (2.0 * gap)


def pressure_from_evolver(p_evolver: float, gap: float = 1.0) -> float:
    """``P = h Δp/γ = 2 h p_E`` from Evolver's body pressure (tension 1 standing for 2γ)."""
    return 2.0 * gap * p_evolver


def flux_volume_rate(flux_speed: float, width: float, gap: float = 1.0) -> float:
    """Gas volume per unit time entering the quarter cell: ``Q/4 = V h W / 4``."""
    return flux_speed * gap * width / 4.0


def half_segment(cos_psi: float, gap: float = 1.0) -> float:
    """Area between the half arc (plate to mid-gap) and the line ``z = z_s`` through its
    contact line: ``S = r^2 (theta - sin theta cos theta) / 2``, ``sin theta = c``,
    ``r = h/(2c)``; in ``gap^2``. Small ``c``: ``h^2 (c/12 + c^3/40)``."""
    c = float(cos_psi)
    if abs(c) < 1e-3:
        return gap * gap * (c / 12.0 + c ** 3 / 40.0)
    return gap * gap * (math.asin(c) - c * math.sqrt(1.0 - c * c)) / (8.0 * c * c)


def half_segment_slope(cos_psi: float, gap: float = 1.0) -> float:
    """``dS/dc = (h^2/4) (1/sqrt(1 - c^2) - (arcsin c - c sqrt(1 - c^2)) / c^3)``."""
    c = float(cos_psi)
    if abs(c) < 1e-3:
        return gap * gap * (1.0 / 12.0 + 3.0 * c * c / 40.0)
    f = math.asin(c) - c * math.sqrt(1.0 - c * c)
    return gap * gap / 4.0 * (1.0 / math.sqrt(1.0 - c * c) - f / c ** 3)


@dataclass(frozen=True)
class QuarterArc:
    """The arc lamella in the quarter cell: contact line on the plate at ``z = spb_z``,
    ``cos_psi = c`` there (``0 <= c < 1``), cell ``gap`` and period ``width``. Lengths in
    the unit of ``gap``; the volume is Evolver's ``∫∫ z dx dy`` over the quarter's
    cross-section (the gas from ``z = 0`` to the lamella)."""

    cos_psi: float
    spb_z: float
    gap: float = 1.0
    width: float = 2.0

    @property
    def radius(self) -> float:
        return math.inf if self.cos_psi == 0 else self.gap / (2.0 * self.cos_psi)

    @property
    def centre_z(self) -> float:
        """``z`` of the arc's centre (on mid-gap, behind the contact line)."""
        c = self.cos_psi
        return self.spb_z - self.radius * math.sqrt(1.0 - c * c)

    @property
    def pressure(self) -> float:
        """``h Δp/γ = 4c``."""
        return BLOW_THROUGH * self.cos_psi

    @property
    def sagitta(self) -> float:
        """How far the mid-gap front leads the contact line: ``r (1 - sqrt(1 - c^2))``."""
        c = self.cos_psi
        return self.gap * c / (2.0 * (1.0 + math.sqrt(1.0 - c * c)))

    @property
    def front_z(self) -> float:
        """``z`` of the front at mid-gap, the lamella's most downstream point."""
        return self.spb_z + self.sagitta

    def profile(self, y: np.ndarray) -> np.ndarray:
        """``z(y)`` of the arc for ``0 <= y <= h``."""
        u = np.asarray(y, float) - self.gap / 2.0
        if self.cos_psi == 0:
            return np.full(u.shape, self.spb_z)
        # z - z_s = sqrt(r^2 - u^2) - sqrt(r^2 - h^2/4), written without cancellation
        r, b = self.radius, self.gap / 2.0
        return self.spb_z + (b * b - u * u) / (np.sqrt(r * r - u * u) + math.sqrt(r * r - b * b))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (along the arc's normal, positive downstream) of ``points``
        (k, 3) from the arc: the shape error of a mesh of it."""
        p = np.asarray(points, float)
        if self.cos_psi == 0:
            return p[:, 2] - self.spb_z
        return np.hypot(p[:, 1] - self.gap / 2.0, p[:, 2] - self.centre_z) - self.radius

    @property
    def flat_area(self) -> float:
        """Area of the flat lamella in the quarter cell, ``(W/2)(h/2)``."""
        return self.width * self.gap / 4.0

    @property
    def area(self) -> float:
        """Area of the arc lamella in the quarter cell, ``(W/2)(h/2) arcsin(c)/c``."""
        return self.flat_area * area_norm(self.cos_psi)

    @property
    def volume(self) -> float:
        """``∫∫ z dx dy`` over the quarter: ``(W/2) ((h/2) z_s + S(c))``."""
        return self.width / 2.0 * (self.gap / 2.0 * self.spb_z + half_segment(self.cos_psi,
                                                                                self.gap))

    @classmethod
    def from_volume(cls, volume: float, spb_z: float, gap: float = 1.0,
                    width: float = 2.0) -> "QuarterArc":
        """The arc with its contact line at ``spb_z`` holding the gas ``volume`` (the
        flux drive's lamella with its SPB held). ValueError if no arc holds it."""
        flat = cls(0.0, spb_z, gap, width).volume
        most = width / 2.0 * (gap / 2.0 * spb_z + half_segment(1.0, gap))
        if not flat <= volume < most:
            raise ValueError(f"no arc with its contact line at z = {spb_z} holds the volume "
                             f"{volume}: it must be in [{flat}, {most})")
        if volume == flat:
            return cls(0.0, spb_z, gap, width)
        c = brentq(lambda c: cls(c, spb_z, gap, width).volume - volume, 0.0, 1.0,
                   xtol=1e-15, rtol=1e-15)
        return cls(c, spb_z, gap, width)


def flux_steps(flux_speed: float, law: FrictionLaw, dt: float, steps: int, start: float,
               gap: float = 1.0, width: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """The quasi-static lamella under a flux, stepped as the prototype steps it (explicit
    Euler): from the flat lamella at ``z = start``, each step moves the contact line by
    ``law.speed(c) dt`` and adds ``Q/4 dt`` to the quarter's gas; ``c`` is then the arc's
    that holds it. Returns ``(spb_z, pressure)`` at steps ``0 .. steps`` (``h``, ``P``)."""
    rate = flux_volume_rate(flux_speed, width, gap)
    z = np.empty(steps + 1)
    p = np.empty(steps + 1)
    arc = QuarterArc(0.0, start, gap, width)
    volume = arc.volume
    for k in range(steps + 1):
        z[k], p[k] = arc.spb_z, arc.pressure
        if k == steps:
            break
        move = float(law.speed(np.array([arc.cos_psi]))[0]) * dt
        volume += rate * dt
        arc = QuarterArc.from_volume(volume, arc.spb_z + move, gap, width)
    return z, p


def flux_relaxation_rate(flux_speed: float, law: FrictionLaw, gap: float = 1.0) -> float:
    """Rate (``v0/h``) at which ``c`` relaxes to its flux value: the quasi-static balance
    ``dz_s/dt + (2/h) S'(c) dc/dt = V`` linearised about ``c*``, ``(dv/dc)(c*) h / (2 S'(c*))``."""
    c = flux_cosine(flux_speed, law)
    slope = float(law.slope(np.array([c]))[0])
    return slope * gap / (2.0 * half_segment_slope(c, gap))
