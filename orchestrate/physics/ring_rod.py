"""A film between a ring and a rod: its exact axisymmetric shape, the climb of its SPB
as an ordinary differential equation, and the starting mesh.

Frame: the ring (radius ``R = 1``) lies in the plane ``z = h`` around the axis ``z``; the
rod is the cylinder ``(x - offset)^2 + y^2 = rho^2``. The film spans the ring and a
closed SPB on the rod; lengths in ``R``, speeds in ``v0``, times in ``R/v0``.

**Coaxial rod, SPB at height s** (``offset = 0``). The film is the catenoid
``r = c cosh((z - z0)/c)`` through ``(rho, s)`` and ``(R, h)`` whose radius grows from the rod
to the ring (its neck ``z0 <= s`` lies inside the rod: a neck between ``s`` and ``h`` would
take the film into the rod). With ``u = (s - z0)/c >= 0``, ``c = rho / cosh u`` and ``u``
solves ``F(u) = arccosh(R cosh(u)/rho) - u - (h - s) cosh(u)/rho = 0``. ``F`` decreases
strictly (``d arccosh(R cosh u / rho)/du < 1`` since ``R > rho``) and tends to ``-inf``, so
there is one root if ``F(0) >= 0``, i.e. ``rho cosh((h - s)/rho) <= R``, and none otherwise.

Contact angle: the film's conormal at the rod, pointing into the film, is
``(dr, dz)/dl = (tanh u, 1/cosh u)``; the SPB's in-wall normal is ``+e_z``, so
``cos Psi = 1/cosh u = c/rho > 0`` and the film pulls the SPB up, towards the ring.
``c = rho`` (``u = 0``): the film is tangent to the rod (``Psi = 0``), the SPB just
born; ``s -> h``: ``c -> 0``, the flat annulus between rod and ring, ``Psi = pi/2``.
Whole-film area over ``pi R^2``: ``c^2 [w + sinh w cosh w]`` from ``w = u`` to
``w = (h - z0)/c``; it satisfies ``dA/ds = -2 c`` (the first variation: moving the SPB
by ``ds`` along its in-wall normal changes the area by ``-cos Psi 2 pi rho ds``).

SPB law: ``ds/dt = v0 (c(s)/rho)^(1/n)``, solved by :func:`climb` with scipy.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from orchestrate.physics.mesh import Domain, Mesh, grid_faces


class NoFilmError(ValueError):
    """No film spans the ring and the SPB circle from the ring's side."""


def exists(rho: float, s: float, h: float, R: float = 1.0) -> bool:
    """Does the axisymmetric film meeting the rod (radius ``rho``) at height ``s`` from
    the ring's side exist? Iff ``rho cosh((h - s)/rho) <= R``."""
    return s < h and rho * math.cosh((h - s) / rho) <= R


def existence_limit(rho: float, h: float, R: float = 1.0) -> float:
    """The lowest SPB height at which the film exists: ``h - rho arccosh(R/rho)``."""
    return h - rho * math.acosh(R / rho)


@dataclass(frozen=True)
class RodCatenoid:
    """The catenoid ``r = c cosh((z - z0)/c)`` between the rod at ``z = s`` and the ring."""

    rho: float
    s: float
    h: float
    R: float
    c: float
    z0: float

    @property
    def cos_psi(self) -> float:
        """``c / rho``: cosine of the angle between the film and the rod."""
        return self.c / self.rho

    def radius(self, z: np.ndarray | float) -> np.ndarray | float:
        return self.c * np.cosh((np.asarray(z) - self.z0) / self.c)

    @property
    def area_norm(self) -> float:
        """Area of the whole film over ``pi R^2``."""
        w1, w2 = (self.s - self.z0) / self.c, (self.h - self.z0) / self.c
        prim = lambda w: w + math.sinh(w) * math.cosh(w)  # noqa: E731
        return self.c ** 2 * (prim(w2) - prim(w1)) / self.R ** 2

    def meridian(self, fractions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(r, z)`` at the given fractions (0 at the rod, 1 at the ring) of the
        meridian's arc length ``c (sinh w2 - sinh w1)``."""
        w1, w2 = (self.s - self.z0) / self.c, (self.h - self.z0) / self.c
        sh = np.sinh(w1) + np.asarray(fractions) * (np.sinh(w2) - np.sinh(w1))
        w = np.arcsinh(sh)
        return self.c * np.cosh(w), self.z0 + self.c * w


def rod_catenoid(rho: float, s: float, h: float, R: float = 1.0) -> RodCatenoid:
    """The film through the SPB circle ``(rho, s)`` and the ring ``(R, h)`` (module
    docstring). Raises :class:`NoFilmError` when it does not exist."""
    if not (0 < rho < R):
        raise NoFilmError(f"the rod radius rho = {rho} must be in (0, R = {R})")
    if not exists(rho, s, h, R):
        raise NoFilmError(
            f"no film spans the ring (R = {R}, h = {h}) and the SPB at s = {s} on the rod "
            f"rho = {rho}: the film meeting the rod from the ring's side exists iff "
            f"rho cosh((h - s)/rho) <= R, i.e. s >= {existence_limit(rho, h, R):.6g} "
            f"(here {rho * math.cosh((h - s) / rho) if s < h else math.inf:.6g} > {R})")

    def F(u: float) -> float:
        return math.acosh(R * math.cosh(u) / rho) - u - (h - s) * math.cosh(u) / rho

    if F(0.0) == 0.0:
        u = 0.0
    else:
        hi = 1.0
        while F(hi) > 0:
            hi *= 2.0
        lo = 0.0
        for _ in range(200):  # bisection to the last bit: F is monotone
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if F(mid) > 0:
                lo = mid
            else:
                hi = mid
        u = 0.5 * (lo + hi)
    c = rho / math.cosh(u)
    return RodCatenoid(rho, s, h, R, c, s - c * u)


@dataclass(frozen=True)
class Climb:
    """The exact climb: times (R/v0), SPB heights, ``cos Psi`` and areas (over pi R^2)."""

    t: np.ndarray
    s: np.ndarray
    cos_psi: np.ndarray
    area_norm: np.ndarray

    def s_at(self, t: np.ndarray | float) -> np.ndarray:
        return np.interp(t, self.t, self.s)


def climb(rho: float, h: float, s0: float, exponent: float | None, t_max: float,
          R: float = 1.0, cos_psi_end: float = 0.0, rtol: float = 1e-12,
          samples: int = 2001, t_eval: np.ndarray | None = None,
          speed: Callable[[float], float] | None = None) -> Climb:
    """Solve ``ds/dt = (c(s)/rho)^(1/n)`` (speeds in v0) from ``s0`` to ``t_max`` or until
    ``cos Psi < cos_psi_end``; ``speed``: another law ``v(cos Psi)`` (in v0) instead of the
    power ``exponent``. ``rtol``: DOP853's tolerance, relative and absolute (the default
    gives ``s`` to about 1e-11: see the tests). Output at ``t_eval``, else at ``samples``
    equal times."""
    from scipy.integrate import solve_ivp

    rod_catenoid(rho, s0, h, R)  # raises if there is no film at the start
    if speed is None:
        p = 1.0 / float(exponent)
        speed = lambda c: c ** p  # noqa: E731

    def rate(_t, y):
        s = min(float(y[0]), h - 1e-300)
        return [speed(rod_catenoid(rho, s, h, R).cos_psi) if s < h else 0.0]

    events = None
    if cos_psi_end > 0:
        def settled(_t, y):
            return rod_catenoid(rho, min(float(y[0]), h * (1 - 1e-15)), h, R).cos_psi - cos_psi_end
        settled.terminal = True
        events = settled
    sol = solve_ivp(rate, (0.0, t_max), [s0], method="DOP853", rtol=rtol, atol=rtol,
                    dense_output=True, events=events)
    if not sol.success:
        raise RuntimeError(f"the climb ODE failed: {sol.message}")
    t_end = float(sol.t[-1])
    t = np.linspace(0.0, t_end, samples) if t_eval is None else \
        np.asarray(t_eval, float)[np.asarray(t_eval) <= t_end]
    s = sol.sol(t)[0]
    shapes = [rod_catenoid(rho, float(si), h, R) for si in s]
    return Climb(t, s, np.array([f.cos_psi for f in shapes]),
                 np.array([f.area_norm for f in shapes]))


def ring_rod_mesh(rho: float, h: float, s0: float, offset: float, domain: Domain,
                  edge: float, R: float = 1.0) -> Mesh:
    """A structured mesh of the film from the rod (SPB at ``z = s0``) to the ring.

    Rows run along the meridian of the coaxial catenoid through ``(rho, s0)`` and
    ``(R, h)``, at equal arc length, from the SPB (row 0, on constraint ``rod``) to the
    ring (last row, on ``ring_top``); columns in the angle ``phi`` over the domain's
    arc. With an ``offset`` rod, the row at radius ``r`` is centred at
    ``offset (R - r)/(R - rho)``: on the rod at row 0, on the ring at the last row
    (a start that relaxation then corrects). Facet normals point away from the axis
    and up, the orientation under which the SPB's in-wall normal ``n_w x T`` points
    towards the ring (:mod:`orchestrate.physics.spb`).
    """
    shape = rod_catenoid(rho, s0, h, R)
    w1, w2 = (s0 - shape.z0) / shape.c, (h - shape.z0) / shape.c
    length = shape.c * (math.sinh(w2) - math.sinh(w1))
    nrow = max(2, math.ceil(length / edge))
    radii, zs = shape.meridian(np.linspace(0.0, 1.0, nrow + 1))
    phi_lo, phi_hi, lo_side, hi_side = domain.arc(1.0)
    closed = not lo_side
    nphi = max(2, math.ceil((phi_hi - phi_lo) * rho / edge))
    ncol = nphi if closed else nphi + 1
    labels = domain.labels
    points, on, ring, param = [], [], [], []
    for j, (r, z) in enumerate(zip(radii, zs)):
        centre = offset * (R - r) / (R - rho)
        ring_j = 1 if j == nrow else 0
        if j == nrow:
            r, z, centre = R, h, 0.0
        for i in range(ncol):
            phi = phi_lo + (phi_hi - phi_lo) * i / nphi
            cons = set()
            if j == 0:
                cons.add("rod")
            if i == 0 and lo_side:
                cons.add(lo_side)
            if i == nphi and hi_side:
                cons.add(hi_side)
            points.append((centre + r * math.cos(phi), r * math.sin(phi), z))
            on.append([c in cons for c in labels])
            ring.append(ring_j)
            param.append(phi if ring_j else math.nan)

    faces = grid_faces(nphi, nrow, ncol, closed)
    ring_arr = np.array(ring, int)
    return Mesh(points=np.array(points, float), faces=np.array(faces, int), labels=labels,
                on=np.array(on, bool).reshape(len(points), len(labels)), ring=ring_arr,
                param=np.array(param, float), fixed=ring_arr > 0)
