"""A ring of wire of finite thickness as a wall: the torus around a circle.

The wire's centre circle has radius ``ring_radius`` around the axis ``z`` in the plane
``z = height``; the wire (solid) is the set of points within ``tube_radius`` of it. Its
surface, the torus ``(sqrt(x^2 + y^2) - R)^2 + (z - h)^2 = w^2``, is the constraint
``label`` of the datafile on which the film's SPB vertices lie. The film is outside
the wire.

It is a wall of :mod:`orchestrate.physics.wall` (the :class:`~orchestrate.physics.wall.Wall`
protocol, the tangent-plane geometry of :class:`~orchestrate.physics.wall.CurvedWall`),
plus the curvature a Hessian's boundary term needs and the datafile's level function.
Per point ``p`` the wire's core point is ``c(p) = (R x/rho, R y/rho, h)`` (``rho =
sqrt(x^2 + y^2)``), the nearest point of the centre circle; the outward unit normal is
``n = (p - c)/|p - c|``, the nearest point of the torus ``c + w n``, the signed distance
``|p - c| - w``. Both are undefined on the axis (``rho = 0``) and on the centre circle
(``p = c``): such points raise ``ValueError``. Lab frame, lengths in ``R``.

Contact angle and motion (as on the rod): with ``n_w`` this normal, the SPB's in-wall
normal is ``N = n_w x T`` and ``cos Psi = F.N / |(F.N, F.n_w)|`` from the area gradient
``F`` at each SPB vertex (:mod:`orchestrate.physics.contact`); an SPB step is taken in
the tangent plane and put back on the torus along its normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchestrate.physics.wall import CurvedWall


@dataclass(frozen=True)
class Torus(CurvedWall):
    """The surface of a wire of radius ``tube_radius`` around the circle of radius
    ``ring_radius`` in the plane ``z = height`` (R); the film is outside the wire."""

    tube_radius: float
    height: float
    ring_radius: float = 1.0
    label: str = "tube_top"
    #: coordinates an SPB move changes: all three (the torus is curved every way)
    axes: str = "xyz"
    #: the film may not cross the wire, but no one-sided constraint holds it off: a
    #: vertex a hair inside is contact, down to ``health.penetration_tol``
    one_sided: bool = False
    holds_axis: bool = False  # the ring axis does not lie in the torus
    commands: str = "tube.cmd"
    fix: str = "fix_spb"  # the procedures of commands, named as spb.cmd's
    unfix: str = "unfix_spb"
    hold: str = ""  # not one-sided
    release: str = ""

    def __post_init__(self) -> None:
        if not (0 < self.tube_radius < self.ring_radius):
            raise ValueError(f"torus {self.label}: tube radius {self.tube_radius!r} must be in "
                             f"(0, ring radius {self.ring_radius!r}) (a ring torus)")

    def core(self, points: np.ndarray) -> np.ndarray:
        """The nearest point of the centre circle to each point, (k, 3)."""
        p = np.atleast_2d(np.asarray(points, float))
        rho = np.hypot(p[:, 0], p[:, 1])
        if (rho <= 1e-12 * self.ring_radius).any():
            raise ValueError(f"torus {self.label}: a point on the axis has no nearest point "
                             "on the centre circle")
        s = self.ring_radius / rho
        return np.stack([p[:, 0] * s, p[:, 1] * s, np.full(len(p), self.height)], axis=1)

    def _offset(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.atleast_2d(np.asarray(points, float))
        d = p - self.core(p)
        r = np.linalg.norm(d, axis=1)
        if (r <= 1e-12 * self.tube_radius).any():
            raise ValueError(f"torus {self.label}: a point on the centre circle has no "
                             "normal")
        return d, r

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Unit normal out of the wire (into the film's side) at each point, (k, 3)."""
        d, r = self._offset(points)
        return d / r[:, None]

    def project(self, points: np.ndarray) -> np.ndarray:
        """The nearest point of the torus to each point (along the normal)."""
        d, r = self._offset(points)
        return self.core(points) + d * (self.tube_radius / r)[:, None]

    def gap(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the torus, positive outside the wire (R)."""
        return self._offset(points)[1] - self.tube_radius

    def unroll(self, points: np.ndarray) -> np.ndarray:
        """SPB points in two torus coordinates ``(R phi, w theta)``: ``phi`` the angle
        around the axis, ``theta`` around the wire's cross-section from the direction
        facing the axis (the film's contacts lie near ``theta = 0``, far from the cut at
        ``+-pi`` on the wire's outer side); for the self-intersection check."""
        p = np.atleast_2d(np.asarray(points, float))
        rho = np.hypot(p[:, 0], p[:, 1])
        phi = np.arctan2(p[:, 1], p[:, 0])
        theta = np.arctan2(p[:, 2] - self.height, self.ring_radius - rho)
        return np.stack([self.ring_radius * phi, self.tube_radius * theta], axis=1)

    def band_top(self, band: float) -> float | None:
        """None: no band of finer edges near the wire (its SPB is resolved by
        ``mesh.edge_max``)."""
        return None

    def level(self, points: np.ndarray) -> np.ndarray:
        """The datafile's constraint function ``(rho - R)^2 + (z - h)^2 - w^2`` (R^2): what
        Evolver holds at zero on the vertices of the SPB."""
        p = np.atleast_2d(np.asarray(points, float))
        rho = np.hypot(p[:, 0], p[:, 1])
        return (rho - self.ring_radius) ** 2 + (p[:, 2] - self.height) ** 2 - self.tube_radius ** 2
