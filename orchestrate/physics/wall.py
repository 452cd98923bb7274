"""Walls: the solid surfaces a film meets along its surface Plateau borders (SPBs).

A wall is a constraint surface of the datafile (named by :attr:`label`) on which the
SPB vertices lie. Here:

* :class:`Plane` ``y = offset`` (the glass plate's face ``y = t/2``; label ``plate``),
  with the film on ``y > offset``;
* :class:`Cylinder` ``(x - offset)^2 + y^2 = radius^2`` (a rod parallel to the axis
  ``z``, displaced by ``offset`` along ``x``; label ``rod``), with the film outside;
* :class:`UprightCylinder` ``(x - x0)^2 + (z - z0)^2 = radius^2`` (a pillar standing on
  the plate, its axis along ``y``; label ``pillar``), with the film outside;
* the curved walls built on :class:`CurvedWall` elsewhere: the torus of a ring of wire
  of finite thickness (:mod:`orchestrate.physics.torus`) and the tube around a closed
  space curve (:mod:`orchestrate.physics.curve_tube`).

A film may meet several walls at once (a plate and a pillar on it): each SPB chain lies
on one of them, and Evolver holds each wall's SPB with the wall's own procedures
(``fix``, ``unfix``; ``hold`` and ``release`` for a one-sided wall).

What the SPB code needs of a wall, per point on it: the unit normal ``n_w`` pointing
into the film's side; the projection of a nearby point onto the wall; the signed
distance to it (positive on the film's side). The SPB curve's in-wall normal is
``N = n_w x T`` (``T`` its unit tangent, itself in the wall's tangent plane): on the
plane ``e_y x T`` as before, on the cylinder the normal of the SPB curve within the
cylinder's surface. An SPB moves along ``N``, and ``Psi`` is the angle between the
film and the wall. Lab frame, lengths in ``R``.

Everything the rest of the code asks of a wall is a method or an attribute here
(:class:`Wall` lists them), so that no caller asks which wall it holds: a new wall is
one class with these members, and the scene section that declares it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from orchestrate.physics.mesh import cross

PLATE_NORMAL = np.array([0.0, 1.0, 0.0])


class Wall(Protocol):
    """What a wall offers the SPB code, the health checks, mesh maintenance and Evolver."""

    label: str  # the datafile's constraint carrying the SPB
    axes: str  # the coordinates an SPB move sets ("xz" on the plate, "xyz" elsewhere)
    #: the film may not cross the wall's face by more than rounding (a one-sided
    #: constraint in the datafile): the plate; else a hair inside is contact, down to
    #: ``health.penetration_tol``
    one_sided: bool
    #: the ring axis lies in the wall: an SPB vertex must stay on its side of it
    holds_axis: bool
    #: the procedures of the SPB on this wall (``evolver/<file>``), read after film.cmd
    commands: str
    #: the procedures (of ``commands`` or the datafile) that hold the wall's SPB vertices
    #: fixed and free them
    fix: str
    unfix: str
    #: a one-sided wall's datafile procedures: put the free elements on the one-sided
    #: twin (at load and after a remesh), and lift the vertices touching the face a hair
    #: off it before a Newton sweep ("" for a wall that is not one-sided)
    hold: str
    release: str

    def normal(self, points: np.ndarray) -> np.ndarray: ...
    def flatten(self, points: np.ndarray) -> np.ndarray: ...
    def tangential(self, vectors: np.ndarray, points: np.ndarray) -> np.ndarray: ...
    def finish_tangents(self, t: np.ndarray, points: np.ndarray) -> np.ndarray: ...
    def in_wall_normals(self, t: np.ndarray, points: np.ndarray) -> np.ndarray: ...
    def normal_part(self, force: np.ndarray, points: np.ndarray) -> np.ndarray: ...
    def project(self, points: np.ndarray) -> np.ndarray: ...
    def gap(self, points: np.ndarray) -> np.ndarray: ...
    def move(self, points: np.ndarray, displacement: np.ndarray) -> np.ndarray: ...
    def unroll(self, points: np.ndarray) -> np.ndarray: ...
    def band_top(self, band: float) -> float | None: ...


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=1)[:, None]


@dataclass(frozen=True)
class Plane:
    """The plane ``y = offset`` (R), film on ``y > offset``: the plate's face."""

    offset: float
    label: str = "plate"
    #: coordinates an SPB move changes (``y`` stays: the plane is ``y = offset``)
    axes: str = "xz"
    one_sided: bool = True
    holds_axis: bool = True
    commands: str = "spb.cmd"
    fix: str = "fix_spb"
    unfix: str = "unfix_spb"
    hold: str = "hold_above_plate"
    release: str = "release_plate"

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Unit normal into the film's side at each point: ``e_y``, (k, 3)."""
        return np.broadcast_to(PLATE_NORMAL, np.shape(points)).copy()

    def flatten(self, points: np.ndarray) -> np.ndarray:
        """Points mapped to the plane through the origin parallel to the wall (``y = 0``):
        what the SPB tangents are differenced on."""
        p = np.array(points, float)
        p[:, 1] = 0.0
        return p

    def tangential(self, vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
        """``vectors`` at ``points`` with their component along the normal removed."""
        v = np.array(vectors, float)
        v[:, 1] = 0.0
        return v

    def project(self, points: np.ndarray) -> np.ndarray:
        p = np.array(points, float)
        p[:, 1] = self.offset
        return p

    def gap(self, points: np.ndarray) -> np.ndarray:
        """Signed distance from the wall, positive on the film's side (R)."""
        return np.asarray(points)[:, 1] - self.offset

    def finish_tangents(self, t: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Tangents differenced on :meth:`flatten`'s points already lie in the plane."""
        return t

    def in_wall_normals(self, t: np.ndarray, points: np.ndarray) -> np.ndarray:
        """``N = e_y x T``: unit normals of the SPB in the plane."""
        return _unit(cross(PLATE_NORMAL, t))

    def normal_part(self, force: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The component of ``force`` along the wall's normal ``e_y``."""
        return force @ PLATE_NORMAL

    def move(self, points: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """The tangential part of ``displacement``: it keeps ``points`` in the plane."""
        return self.tangential(displacement, points)

    def unroll(self, points: np.ndarray) -> np.ndarray:
        """SPB points as plane coordinates ``(x, z)`` (self-intersection checks)."""
        return np.asarray(points)[:, [0, 2]]

    def band_top(self, band: float) -> float | None:
        """``y`` below which mesh maintenance refines to ``mesh.spb_edge_max``: the band
        ``band`` above the face."""
        return self.offset + band


class CurvedWall:
    """What every curved wall (the rod, a torus, a tube around a curve) does the same way,
    given its own ``normal`` and ``project``: tangents differenced in 3D and made
    tangential, the SPB's in-wall normal ``N = n_w x T``, the force's part along ``n_w``,
    and a step taken in the tangent plane and put back on the wall (the curvature
    correction is second order in the step)."""

    def flatten(self, points: np.ndarray) -> np.ndarray:
        """The points themselves: tangents are differenced in 3D, then made tangential."""
        return np.array(points, float)

    def tangential(self, vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
        """``vectors`` at ``points`` with their component along the normal removed."""
        n = self.normal(points)
        v = np.array(vectors, float)
        return v - np.einsum("ij,ij->i", v, n)[:, None] * n

    def finish_tangents(self, t: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Tangents differenced in 3D, made tangential to the wall."""
        return self.tangential(t, points)

    def in_wall_normals(self, t: np.ndarray, points: np.ndarray) -> np.ndarray:
        """``N = n_w x T``: unit normals of the SPB within the wall's surface."""
        return _unit(np.cross(self.normal(points), t))

    def normal_part(self, force: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The component of ``force`` along the wall's normal at each point."""
        return np.einsum("ij,ij->i", force, self.normal(points))

    def move(self, points: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """The tangential step projected back onto the surface (the curvature correction
        is second order in the step)."""
        p = np.asarray(points, float)
        return self.project(p + self.tangential(displacement, p)) - p


@dataclass(frozen=True)
class Cylinder(CurvedWall):
    """The rod ``(x - offset)^2 + y^2 = radius^2`` (R), axis parallel to ``z``; the film
    is outside it."""

    radius: float
    offset: float = 0.0
    label: str = "rod"
    axes: str = "xyz"
    one_sided: bool = False
    holds_axis: bool = False
    commands: str = "rod.cmd"
    fix: str = "fix_spb"
    unfix: str = "unfix_spb"
    hold: str = ""
    release: str = ""

    def _radial(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(points, float)
        d = np.stack([p[:, 0] - self.offset, p[:, 1], np.zeros(len(p))], axis=1)
        r = np.linalg.norm(d, axis=1)
        return d, r

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Unit outward radial normal ``e_r`` at each point, (k, 3)."""
        d, r = self._radial(points)
        return d / r[:, None]

    def project(self, points: np.ndarray) -> np.ndarray:
        """The nearest points on the cylinder (same ``z``, same azimuth)."""
        d, r = self._radial(points)
        p = np.array(points, float)
        p[:, 0] = self.offset + d[:, 0] * self.radius / r
        p[:, 1] = d[:, 1] * self.radius / r
        return p

    def gap(self, points: np.ndarray) -> np.ndarray:
        return self._radial(points)[1] - self.radius

    def unroll(self, points: np.ndarray) -> np.ndarray:
        """SPB points unrolled from the cylinder: ``(arc, z)``."""
        p = np.asarray(points)
        return np.stack([self.radius * np.arctan2(p[:, 1], p[:, 0] - self.offset), p[:, 2]],
                        axis=1)

    def band_top(self, band: float) -> float | None:
        """None: no band of finer edges (the rod's SPB is resolved by ``edge_max``)."""
        return None


@dataclass(frozen=True)
class UprightCylinder(CurvedWall):
    """A pillar ``(x - x0)^2 + (z - z0)^2 = radius^2`` standing on the plate, its axis
    along ``y``; the film is outside it. Its SPB is a curve on the cylinder; ``unroll``
    maps it to ``(radius phi, y)`` with ``phi = atan2(x - x0, z0 - z)`` the angle from
    the upstream generator (``phi = 0`` at ``z = z0 - radius``, ``pi`` downstream)."""

    radius: float
    x0: float = 0.0
    z0: float = 0.0
    label: str = "pillar"
    axes: str = "xyz"
    one_sided: bool = True
    holds_axis: bool = False
    commands: str = "pillar.cmd"
    fix: str = "fix_pillar"
    unfix: str = "unfix_pillar"
    hold: str = "hold_outside_pillar"
    release: str = "release_pillar"

    def _radial(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(points, float)
        d = np.stack([p[:, 0] - self.x0, np.zeros(len(p)), p[:, 2] - self.z0], axis=1)
        return d, np.linalg.norm(d, axis=1)

    def normal(self, points: np.ndarray) -> np.ndarray:
        """Unit outward radial normal (in the ``xz`` plane) at each point, (k, 3)."""
        d, r = self._radial(points)
        return d / r[:, None]

    def project(self, points: np.ndarray) -> np.ndarray:
        """The nearest points on the cylinder (same ``y``, same azimuth)."""
        d, r = self._radial(points)
        p = np.array(points, float)
        p[:, 0] = self.x0 + d[:, 0] * self.radius / r
        p[:, 2] = self.z0 + d[:, 2] * self.radius / r
        return p

    def gap(self, points: np.ndarray) -> np.ndarray:
        return self._radial(points)[1] - self.radius

    def unroll(self, points: np.ndarray) -> np.ndarray:
        """SPB points unrolled from the cylinder: ``(radius phi, y)``."""
        p = np.asarray(points)
        phi = np.arctan2(p[:, 0] - self.x0, self.z0 - p[:, 2])
        return np.stack([self.radius * phi, p[:, 1]], axis=1)

    def band_top(self, band: float) -> float | None:
        """None: no band of finer edges (the pillar's SPB is resolved by ``edge_max``)."""
        return None
