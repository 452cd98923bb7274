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
curve may get a locally nearest core point. A wall of the
:class:`~orchestrate.physics.wall.Wall` protocol (the tangent-plane geometry of
:class:`~orchestrate.physics.wall.CurvedWall`), like the torus; lengths in ``R``.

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
from orchestrate.physics.wall import CurvedWall


@dataclass(frozen=True)
class CurveTube(CurvedWall):
    """The surface at distance ``tube_radius`` from the closed curve ``curve`` (R)."""

    curve: ClosedCurve
    tube_radius: float
    #: the datafile's two-parameter boundary (not a level-set constraint) carrying the SPB
    label: str = "tube"
    axes: str = "xyz"
    #: the film may not cross the tube; a hair inside is contact (``health.penetration_tol``)
    one_sided: bool = False
    holds_axis: bool = False
    commands: str = "curve_tube.cmd"
    fix: str = "fix_spb"  # the procedures of commands, named as spb.cmd's
    unfix: str = "unfix_spb"
    hold: str = ""  # not one-sided
    release: str = ""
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

    def project(self, points: np.ndarray) -> np.ndarray:
        core, d, r = self._offset(points)
        return core + d * (self.tube_radius / r)[:, None]

    def gap(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the tube's surface, positive outside (R)."""
        return self._offset(points)[2] - self.tube_radius

    def unroll(self, points: np.ndarray) -> np.ndarray:
        """SPB points in two tube coordinates: the arc length along the curve (sampled,
        trapezoidal) to the nearest core point, and ``w`` times the angle ``v`` around the
        tube (the frame of :meth:`surface_point`); for the self-intersection check."""
        tv = self.surface_parameters(points)
        grid = np.linspace(0.0, 1.0, 65)[None, :] * tv[:, :1]
        speed = np.linalg.norm(self.curve.velocity(grid.ravel()), axis=1).reshape(grid.shape)
        arc = np.trapezoid(speed, grid, axis=1)
        return np.stack([arc, self.tube_radius * tv[:, 1]], axis=1)

    def band_top(self, band: float) -> float | None:
        """None: no band of finer edges near the tube."""
        return None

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


def mobius_tube(b: float, w: float, label: str = "tube", half_twists: float = 1) -> CurveTube:
    """The tube of radius ``w`` around the boundary of the band of half-width ``b`` with
    ``half_twists`` half-twists (1: the standard Möbius band), checked to be embedded."""
    return CurveTube.checked(MobiusBoundary(b, half_twists), w, label=label)
