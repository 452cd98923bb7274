"""A tube of radius ``w`` around a smooth closed space curve, as a wall.

The wall is the set of points at distance ``w`` from the curve ``C(t)``
(:mod:`orchestrate.physics.space_curve`); the solid tube is inside, the film outside.
Per point ``p`` the core point is ``C(t*)``, ``t*`` the parameter of the nearest point of
the curve: a 1D minimisation of ``|p - C(t)|^2`` over ``t``, started from the nearest of
a fixed sampling of the curve and finished by Newton's method on
``g(t) = (C(t) - p) . C'(t) = 0`` (``g' = |C'|^2 + (C - p) . C''``). The outward normal is
``n = (p - C(t*)) / |p - C(t*)|``, the nearest point of the tube ``C(t*) + w n``, the
signed distance ``|p - C(t*)| - w``. The nearest point is unique within the curve's
thickness (below its smallest radius of curvature and half its strand distance), which
:meth:`CurveTube.checked` verifies for ``w``; points further out than that from the
curve may get a locally nearest core point. Same interface as
:class:`orchestrate.physics.torus.Torus`; lengths in ``R``.

For the datafile the tube is a parametric surface with two parameters,
``C(p1) + w (cos(p2) e1(p1) + sin(p2) e2(p1))``, which needs a smooth normal frame
``(e1, e2)`` along the curve in closed form: the standard Möbius band's
(:meth:`orchestrate.physics.space_curve.MobiusBoundary.frame`) here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from orchestrate.physics.space_curve import ClosedCurve, MobiusBoundary, check_tube_radius


@dataclass(frozen=True)
class CurveTube:
    """The surface at distance ``tube_radius`` from the closed curve ``curve`` (R)."""

    curve: ClosedCurve
    tube_radius: float
    label: str = "tube"
    axes: str = "xyz"
    samples: int = 2048
    _table: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = self.curve.samples(self.samples)
        object.__setattr__(self, "_table", (t, self.curve.position(t)))

    @classmethod
    def checked(cls, curve: ClosedCurve, tube_radius: float, **kw) -> "CurveTube":
        """The tube, after :func:`orchestrate.physics.space_curve.check_tube_radius` (the
        curve closed and not self-intersecting, the tube not overlapping itself)."""
        check_tube_radius(curve, tube_radius)
        return cls(curve, tube_radius, **kw)

    def nearest_parameter(self, points: np.ndarray, iterations: int = 30) -> np.ndarray:
        """``t*`` of the curve's nearest point to each point, in ``[0, period)``."""
        p = np.atleast_2d(np.asarray(points, float))
        t_grid, c_grid = self._table
        d2 = np.sum((p[:, None, :] - c_grid[None, :, :]) ** 2, axis=2)
        t = t_grid[np.argmin(d2, axis=1)].copy()
        step = self.curve.period / self.samples
        for _ in range(iterations):
            c, v, a = self.curve.position(t), self.curve.velocity(t), self.curve.acceleration(t)
            g = np.einsum("ij,ij->i", c - p, v)
            dg = np.einsum("ij,ij->i", v, v) + np.einsum("ij,ij->i", c - p, a)
            dt = np.where(dg > 0, -g / np.where(dg > 0, dg, 1.0), 0.0)
            dt = np.clip(dt, -step, step)  # stay in the sampled minimum's basin
            t = t + dt
            if np.abs(dt).max() < 1e-15 * self.curve.period:
                break
        return np.mod(t, self.curve.period)

    def _offset(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p = np.atleast_2d(np.asarray(points, float))
        core = self.curve.position(self.nearest_parameter(p))
        d = p - core
        r = np.linalg.norm(d, axis=1)
        if (r <= 1e-12 * self.tube_radius).any():
            raise ValueError(f"tube {self.label}: a point on the curve itself has no normal")
        return core, d, r

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Unit normal out of the tube (into the film's side), (k, 3)."""
        _, d, r = self._offset(points)
        return d / r[:, None]

    def flatten(self, points: np.ndarray) -> np.ndarray:
        return np.array(points, float)

    def tangential(self, vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
        n = self.normal(points)
        v = np.array(vectors, float)
        return v - np.einsum("ij,ij->i", v, n)[:, None] * n

    def project(self, points: np.ndarray) -> np.ndarray:
        core, d, r = self._offset(points)
        return core + d * (self.tube_radius / r)[:, None]

    def gap(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the tube's surface, positive outside (R)."""
        return self._offset(points)[2] - self.tube_radius

    def move(self, points: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        p = np.asarray(points, float)
        return self.project(p + self.tangential(displacement, p)) - p

    def surface_point(self, t: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``C(t) + w (cos v e1(t) + sin v e2(t))``: the datafile's two-parameter boundary
        (the curve must have a closed-form ``frame``)."""
        frame = getattr(self.curve, "frame", None)
        if frame is None:
            raise TypeError(f"{type(self.curve).__name__} has no closed-form normal frame")
        e1, e2 = frame(t)
        v = np.atleast_1d(np.asarray(v, float))[:, None]
        return self.curve.position(t) + self.tube_radius * (np.cos(v) * e1 + np.sin(v) * e2)

    def surface_parameters(self, points: np.ndarray) -> np.ndarray:
        """``(t, v)`` of points on (or near) the tube, the inverse of :meth:`surface_point`:
        (k, 2)."""
        t = self.nearest_parameter(points)
        e1, e2 = self.curve.frame(t)
        d = np.atleast_2d(points) - self.curve.position(t)
        v = np.arctan2(np.einsum("ij,ij->i", d, e2), np.einsum("ij,ij->i", d, e1))
        return np.stack([t, np.mod(v, 2 * math.pi)], axis=1)


def mobius_tube(b: float, w: float, label: str = "tube") -> CurveTube:
    """The tube of radius ``w`` around the standard Möbius band's boundary of half-width
    ``b``, checked to be embedded."""
    return CurveTube.checked(MobiusBoundary(b), w, label=label)
