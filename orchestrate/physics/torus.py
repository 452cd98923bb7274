"""A ring of wire of finite thickness as a wall: the torus around a circle.

The wire's centre circle has radius ``ring_radius`` around the axis ``z`` in the plane
``z = height``; the wire (solid) is the set of points within ``tube_radius`` of it. Its
surface, the torus ``(sqrt(x^2 + y^2) - R)^2 + (z - h)^2 = w^2``, is the constraint
``label`` of the datafile on which the film's SPB vertices lie. The film is outside
the wire.

The interface is :class:`orchestrate.physics.wall.Plane`'s and ``Cylinder``'s (what the
SPB code asks of a wall: ``label``, ``axes``, ``normal``, ``flatten``, ``tangential``,
``project``, ``gap``), plus :meth:`Torus.move` (an SPB step in the wall's tangent plane,
back onto the wall) and the curvature a Hessian's boundary term needs. Per point ``p``
the wire's core point is ``c(p) = (R x/rho, R y/rho, h)`` (``rho = sqrt(x^2 + y^2)``), the
nearest point of the centre circle; the outward unit normal is ``n = (p - c)/|p - c|``,
the nearest point of the torus ``c + w n``, the signed distance ``|p - c| - w``. Both are
undefined on the axis (``rho = 0``) and on the centre circle (``p = c``): such points
raise ``ValueError``. Lab frame, lengths in ``R``.

Contact angle and motion: :func:`orchestrate.physics.contact.contact_angles` takes any
wall with ``normal``/``flatten``/``tangential``: with ``n_w`` this normal, the SPB's
in-wall normal is ``N = n_w x T`` and ``cos Psi = F.N / |(F.N, F.n_w)|`` from the area
gradient ``F`` at each SPB vertex, as on the rod.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Torus:
    """The surface of a wire of radius ``tube_radius`` around the circle of radius
    ``ring_radius`` in the plane ``z = height`` (R); the film is outside the wire."""

    tube_radius: float
    height: float
    ring_radius: float = 1.0
    label: str = "tube_top"
    #: coordinates an SPB move changes: all three (the torus is curved every way)
    axes: str = "xyz"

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

    def flatten(self, points: np.ndarray) -> np.ndarray:
        """The points themselves: tangents are differenced in 3D, then made tangential."""
        return np.array(points, float)

    def tangential(self, vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
        """``vectors`` at ``points`` with their component along the normal removed."""
        n = self.normal(points)
        v = np.array(vectors, float)
        return v - np.einsum("ij,ij->i", v, n)[:, None] * n

    def project(self, points: np.ndarray) -> np.ndarray:
        """The nearest point of the torus to each point (along the normal)."""
        d, r = self._offset(points)
        return self.core(points) + d * (self.tube_radius / r)[:, None]

    def gap(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the torus, positive outside the wire (R)."""
        return self._offset(points)[1] - self.tube_radius

    def move(self, points: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """Displacements that take ``points`` (on the torus) by ``displacement``'s tangential
        part and back onto the torus along its normal (a curvature correction of second
        order in the step)."""
        p = np.asarray(points, float)
        return self.project(p + self.tangential(displacement, p)) - p

    def meridian_curvature(self) -> float:
        """Normal curvature of the torus along its cross-section circle: ``1/w`` (1/R),
        the boundary term's curvature for a film whose normal at the SPB lies in the
        meridian plane (an axisymmetric film)."""
        return 1.0 / self.tube_radius

    def level(self, points: np.ndarray) -> np.ndarray:
        """The datafile's constraint function ``(rho - R)^2 + (z - h)^2 - w^2`` (R^2): what
        Evolver holds at zero on the vertices of the SPB."""
        p = np.atleast_2d(np.asarray(points, float))
        rho = np.hypot(p[:, 0], p[:, 1])
        return (rho - self.ring_radius) ** 2 + (p[:, 2] - self.height) ** 2 - self.tube_radius ** 2
