"""Smooth closed space curves given parametrically, and how thick a tube around one can
be without overlapping itself.

A curve is ``C(t)``, ``t`` in ``[0, period)``, vectorised over ``t`` (arrays of shape
(k,) give (k, 3)); lengths in ``R``. :class:`MobiusBoundary` is the boundary of the
band of core radius 1, half-width ``b`` and ``k`` half-twists (``k = 1``: the standard
Möbius band)::

    C(u) = ((1 + b cos(k u/2)) cos u, (1 + b cos(k u/2)) sin u, b sin(k u/2)),  u in [0, 4 pi)

with exact derivatives and a closed-form normal frame: the band's ruling direction
``m(u) = cos(k u/2) e_r + sin(k u/2) e_z`` is perpendicular to ``C'(u)`` (``C' = -(b k/2)
sin(k u/2) e_r + (1 + b cos(k u/2)) e_phi + (b k/2) cos(k u/2) e_z``, whose dot product
with ``m`` vanishes) and ``C = core + b m``, so ``m`` points out of the band, away from its
core circle; ``e2 = T x m`` completes the frame. For odd ``k`` the curve closes after
``4 pi`` (one boundary, a one-sided band; ``k = 3``: a trefoil knot); for even ``k`` it
closes after ``2 pi`` and over ``4 pi`` traces itself twice; for other ``k`` it does not
close. :class:`ParametricCurve` takes any position function, with derivatives by central
differences.

Tube limits (the thickness of the curve, Gonzalez & Maddocks): a tube of radius ``w``
around ``C`` is embedded iff ``w`` is below both the smallest radius of curvature and
half the smallest doubly-critical self-distance (the distance between two strands:
pairs ``s != t`` with ``C(s) - C(t)`` perpendicular to both tangents). For the standard
band the strands ``C(u)`` and ``C(u + 2 pi)`` are ``2b`` apart at every ``u``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize


class CurveError(ValueError):
    """A curve that cannot carry a tube: not closed, self-intersecting, too curved."""


class ClosedCurve:
    """A smooth closed curve ``C(t)``, ``t`` in ``[0, period)`` (subclasses give
    ``position`` and may give exact ``velocity`` and ``acceleration``)."""

    period: float = 2 * math.pi

    def position(self, t: np.ndarray | float) -> np.ndarray:
        raise NotImplementedError

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        h = 1e-5 * self.period
        return (self.position(np.asarray(t) + h) - self.position(np.asarray(t) - h)) / (2 * h)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        h = 1e-4 * self.period
        t = np.asarray(t)
        return (self.position(t + h) - 2 * self.position(t) + self.position(t - h)) / h ** 2

    def curvature(self, t: np.ndarray | float) -> np.ndarray:
        """``|C' x C''| / |C'|^3`` (1/R)."""
        v, a = np.atleast_2d(self.velocity(t)), np.atleast_2d(self.acceleration(t))
        return np.linalg.norm(np.cross(v, a), axis=1) / np.linalg.norm(v, axis=1) ** 3

    def samples(self, n: int) -> np.ndarray:
        return np.arange(n) * (self.period / n)


@dataclass(frozen=True)
class ParametricCurve(ClosedCurve):
    """Any closed curve from a vectorised position function ``t -> (k, 3)``."""

    function: Callable[[np.ndarray], np.ndarray]
    period: float = 2 * math.pi

    def position(self, t: np.ndarray | float) -> np.ndarray:
        return np.atleast_2d(self.function(np.atleast_1d(np.asarray(t, float))))


@dataclass(frozen=True)
class MobiusBoundary(ClosedCurve):
    """The boundary of the band of core radius 1, half-width ``b`` (R) and
    ``half_twists`` half-twists (1: the standard Möbius band), over ``u`` in ``[0, 4 pi)``."""

    b: float
    half_twists: float = 1.0
    period: float = 4 * math.pi

    def _cyl(self, t):
        u = np.atleast_1d(np.asarray(t, float))
        k = self.half_twists
        return u, np.cos(k * u / 2), np.sin(k * u / 2), np.cos(u), np.sin(u)

    def position(self, t: np.ndarray | float) -> np.ndarray:
        u, c, s, cu, su = self._cyl(t)
        r = 1 + self.b * c
        return np.stack([r * cu, r * su, self.b * s], axis=1)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        u, c, s, cu, su = self._cyl(t)
        b, r, h = self.b, 1 + self.b * c, 0.5 * self.half_twists
        dr = -h * b * s
        return np.stack([dr * cu - r * su, dr * su + r * cu, h * b * c], axis=1)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        u, c, s, cu, su = self._cyl(t)
        b, r, h = self.b, 1 + self.b * c, 0.5 * self.half_twists
        dr, ddr = -h * b * s, -h * h * b * c
        return np.stack([ddr * cu - 2 * dr * su - r * cu, ddr * su + 2 * dr * cu - r * su,
                         -h * h * b * s], axis=1)

    def frame(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """The unit normals ``(m, e2)`` at ``C(t)``: ``m`` the band's ruling (out of the
        band), ``e2 = T x m = (r s e_r + (b k/2) e_phi - r c e_z) / |C'|`` (module
        docstring; ``c, s = cos, sin(k u/2)``, ``r = 1 + b c``), each (k, 3)."""
        u, c, s, cu, su = self._cyl(t)
        b, r, h = self.b, 1 + self.b * c, 0.5 * self.half_twists
        m = np.stack([c * cu, c * su, s], axis=1)
        length = np.sqrt(r ** 2 + (h * b) ** 2)
        e2 = np.stack([(r * s * cu - h * b * su) / length, (r * s * su + h * b * cu) / length,
                       -r * c / length], axis=1)
        return m, e2


def min_radius_of_curvature(curve: ClosedCurve, n: int = 4096) -> float:
    """The smallest radius of curvature over the curve (R), refined from ``n`` samples."""
    t = curve.samples(n)
    k = curve.curvature(t)
    i = int(np.argmax(k))
    h = curve.period / n
    best = minimize(lambda x: -float(curve.curvature(x[0])[0]), [t[i]], method="Nelder-Mead",
                    bounds=[(t[i] - h, t[i] + h)], options={"xatol": 1e-12, "fatol": 1e-15})
    return 1.0 / max(float(-best.fun), float(k[i]))


def _arc_lengths(curve: ClosedCurve, t: np.ndarray) -> np.ndarray:
    speed = np.linalg.norm(curve.velocity(t), axis=1)
    return np.concatenate([[0.0], np.cumsum(speed[:-1] * np.diff(t))])


def strand_distance(curve: ClosedCurve, n: int = 720, exclude: float | None = None) -> float:
    """The smallest doubly-critical self-distance (R) (:func:`closest_strands`)."""
    return closest_strands(curve, n, exclude)[2]


def closest_strands(curve: ClosedCurve, n: int = 720,
                    exclude: float | None = None) -> tuple[float, float, float]:
    """``(s, t, distance)`` of the closest doubly-critical pair: local minima of
    ``|C(s) - C(t)|`` over pairs further apart along the curve than ``exclude`` (default:
    half a turn of the tightest circle of curvature, ``pi rho_min``, within which the chord
    only grows), refined by a 2D minimisation within the sampled minimum's cell.
    ``(nan, nan, inf)`` when no such pair exists (a circle)."""
    t = curve.samples(n)
    p = curve.position(t)
    arc = _arc_lengths(curve, t)
    total = arc[-1] + float(np.linalg.norm(curve.velocity(t[-1]))) * (t[1] - t[0])
    if exclude is None:
        exclude = math.pi * min_radius_of_curvature(curve)
    sep = np.abs(arc[:, None] - arc[None, :])
    sep = np.minimum(sep, total - sep)
    dist = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
    far = sep >= exclude
    big = np.where(far, dist, np.inf)
    # local minima over the 8 neighbours on the periodic grid, away from the mask's rim
    is_min = far.copy()
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                shifted = np.roll(np.roll(big, di, 0), dj, 1)
                is_min &= (big <= shifted) & np.isfinite(shifted)  # not on the mask's rim
    candidates = np.argwhere(is_min)
    if len(candidates) == 0:
        return math.nan, math.nan, math.inf
    order = np.argsort(dist[candidates[:, 0], candidates[:, 1]])[:8]
    best = (math.nan, math.nan, math.inf)
    step = curve.period / n
    for i, j in candidates[order]:
        # refine within the grid cell around the sampled minimum (a local minimum of the
        # pair distance, so the refined pair cannot slide to the diagonal)
        res = minimize(lambda x: float(np.sum((curve.position(x[0]) - curve.position(x[1])) ** 2)),
                       [t[i], t[j]], method="Nelder-Mead",
                       bounds=[(t[i] - step, t[i] + step), (t[j] - step, t[j] + step)],
                       options={"xatol": 1e-12, "fatol": 1e-18, "maxiter": 2000})
        if math.sqrt(max(res.fun, 0.0)) < best[2]:
            best = (float(res.x[0]), float(res.x[1]), math.sqrt(max(res.fun, 0.0)))
    return best


def check_closed(curve: ClosedCurve, tol: float = 1e-9) -> None:
    """Raise :class:`CurveError` unless ``C`` and ``C'`` return to themselves after a period."""
    t = np.array([0.0, 0.3 * curve.period])
    gap = np.abs(curve.position(t + curve.period) - curve.position(t)).max()
    turn = np.abs(curve.velocity(t + curve.period) - curve.velocity(t)).max()
    if gap > tol or turn > 1e-6 * max(1.0, float(np.abs(curve.velocity(t)).max())):
        raise CurveError(f"the curve is not closed: C(t + {curve.period:g}) - C(t) = {gap:.3g}, "
                         f"C' differs by {turn:.3g}")


@dataclass(frozen=True)
class Thickness:
    """How thick a tube around the curve may be (R): below both limits."""

    radius_of_curvature: float
    half_strand_distance: float

    @property
    def limit(self) -> float:
        return min(self.radius_of_curvature, self.half_strand_distance)


def thickness(curve: ClosedCurve) -> Thickness:
    check_closed(curve)
    return Thickness(min_radius_of_curvature(curve), 0.5 * strand_distance(curve))


def check_tube_radius(curve: ClosedCurve, w: float, what: str = "tube radius") -> Thickness:
    """Raise :class:`CurveError` unless a tube of radius ``w`` around ``curve`` is embedded
    (the curve closed, ``w`` below its smallest radius of curvature and half its strand
    distance; a self-intersecting curve has strand distance 0)."""
    th = thickness(curve)
    if not w > 0:
        raise CurveError(f"{what} w = {w!r}: expected a positive number")
    if w >= th.half_strand_distance:
        raise CurveError(f"{what} w = {w:g}: expected below half the distance between the "
                         f"curve's strands, {th.half_strand_distance:.6g} (the tube would "
                         "overlap itself" + (", the curve intersects itself)"
                                             if th.half_strand_distance < 1e-9 else ")"))
    if w >= th.radius_of_curvature:
        raise CurveError(f"{what} w = {w:g}: expected below the curve's smallest radius of "
                         f"curvature, {th.radius_of_curvature:.6g} (the tube would fold "
                         "over itself on the inside of the bend)")
    return th


def mobius_curvature_crossover() -> float:
    """The half-width ``b`` above which the standard band's boundary bends tighter than
    ``b`` (its smallest radius of curvature falls below the half strand distance ``b``)."""
    return brentq(lambda b: min_radius_of_curvature(MobiusBoundary(b)) - b, 0.3, 0.95,
                  xtol=1e-12)
