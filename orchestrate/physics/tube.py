"""The exact catenoid between two coaxial tori: rings of wire of finite thickness, the
film sliding freely on each tube.

Frame: the tubes' centre circles have radius ``R = 1`` around the axis ``z`` in the
planes ``z = +d`` and ``z = -d``; each tube (torus) has cross-section radius ``w``. The
film is the catenoid ``r(z) = a cosh(z/a)`` between the tubes, meeting each along a
circle (its surface Plateau border, SPB) at ``z = +-z_c``. Lengths in ``R``.

**Derivation.** In the meridian plane ``(r, z)`` the top tube's cross-section is the circle
of radius ``w`` around ``c = (1, d)``. Write the contact point as ``(a cosh u, a u)``,
``u = z_c / a > 0``. The meridian's unit tangent there, pointing away from the neck, is
``t = (sinh u, 1)/cosh u = (tanh u, sech u)``. A film that slides freely on a wall is
stationary only if it meets the wall at right angles (the first variation of the area,
with the contact moving on the wall, is the integral of the film's outward conormal
``t`` dotted into the wall's tangent motion: it vanishes for all such motions iff ``t``
is normal to the wall). The normal of a circle runs along its radius, so the line
through the contact along ``t`` passes through the centre ``c``: ``c = contact + s t``,
``|s| = w``. The solid tube lies beyond the contact on the side away from the film, so
``s = +w``: the contact is on the tube's side facing the neck (``r_c < 1``, ``z_c < d``;
``s = -w`` would put the wire on the film's side). Component by component::

    1 = a cosh u + w tanh u        (radial)
    d = a u      + w sech u        (axial)

The first gives ``a(u) = (1 - w tanh u) / cosh u``; with it the second gives the family of
equilibria in one parameter::

    d(u) = (u + w - w u tanh u) / cosh u,    a(u) = (1 - w tanh u) / cosh u.

``d(0) = w`` (the contact at the neck plane: the tubes touch) and ``d -> 0`` as
``u -> inf``; in between ``d`` has one maximum, the fold. ``d'(u) = 0`` reduces (with
``sech^2 = 1 - tanh^2``) to ``1 - u tanh u = w (2 tanh u + u (1 - 2 tanh^2 u))``, so the
fold's parameter ``u_c`` solves::

    w = (1 - u tanh u) / (2 tanh u + u (1 - 2 tanh^2 u)),

a strictly decreasing function from ``+inf`` (``u -> 0``) to 0 (``u = x_c``, ``x_c tanh x_c
= 1``): one fold for every ``w``, and at ``w = 0`` the rings' ``x_c = 1.1996786``,
``d_c = x_c sech x_c = 0.6627434``, ``a_c = sech x_c = 0.5524341``. The stable branch is
``u < u_c`` (the wider neck, ``d`` in ``(w, d_c)``), the unstable one ``u > u_c``; the
axisymmetric Jacobi field ``d/du`` of the family meets the boundary condition of the
free contact with ``delta d = 0`` exactly at the fold, where the lowest eigenvalue of the
area's second variation (with the tube's curvature term ``1/w`` on the boundary)
crosses zero. Area of the whole film over ``2 pi R^2``: ``a^2 (u + sinh u cosh u)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from orchestrate.physics.catenoid import X_CRITICAL


def family(u: float, w: float) -> tuple[float, float]:
    """``(d, a)`` of the free film whose contact parameter is ``u = z_c/a`` (module
    docstring), on tubes of radius ``w`` (R)."""
    th, ch = math.tanh(u), math.cosh(u)
    return (u + w - w * u * th) / ch, (1.0 - w * th) / ch


def fold_tube_radius(u: float) -> float:
    """The tube radius ``w`` whose family folds at contact parameter ``u`` (in (0, x_c])."""
    th = math.tanh(u)
    return (1.0 - u * th) / (2.0 * th + u * (1.0 - 2.0 * th * th))


@dataclass(frozen=True)
class Fold:
    """The fold of the family on tubes of radius ``w``: the critical half-separation of
    the tube centres ``d_c`` and the neck radius ``a_c`` there (R), at contact ``u_c``."""

    tube_radius: float
    u: float
    half_separation: float
    neck_radius: float


def fold(w: float) -> Fold:
    """The fold (critical separation) for tube radius ``w`` in ``[0, 1)`` (R)."""
    check_tube_radius(w)
    if w == 0.0:
        u = X_CRITICAL
    else:
        # fold_tube_radius falls strictly from +inf to 0 on (0, x_c]: one root
        lo = 1e-300
        u = brentq(lambda s: fold_tube_radius(s) - w, lo, X_CRITICAL, xtol=1e-15, rtol=1e-15,
                   maxiter=500)
    d, a = family(u, w)
    return Fold(w, u, d, a)


def check_tube_radius(w: float) -> None:
    if not (0.0 <= w < 1.0 and math.isfinite(w)):
        raise ValueError(f"tube radius w = {w!r}: expected 0 <= w < R = 1")


@dataclass(frozen=True)
class TubeCatenoid:
    """One free film between the tubes: ``r = a cosh(z/a)`` from ``z = -a u`` to ``a u``."""

    half_separation: float  # d: tube centres at z = +-d (R)
    tube_radius: float  # w (R)
    neck_radius: float  # a (R)
    u: float  # z_c / a at the contact

    @property
    def contact(self) -> tuple[float, float]:
        """``(r_c, z_c)`` of the top SPB circle (R)."""
        return self.neck_radius * math.cosh(self.u), self.neck_radius * self.u

    @property
    def area_norm(self) -> float:
        """Area of the whole film over ``2 pi R^2``."""
        u = self.u
        return self.neck_radius ** 2 * (u + math.sinh(u) * math.cosh(u))

    def radius(self, z: np.ndarray | float) -> np.ndarray | float:
        return self.neck_radius * np.cosh(np.asarray(z) / self.neck_radius)

    def centre_miss(self) -> float:
        """Distance (R) from the tube's centre ``(1, d)`` to the meridian's tangent line at
        the contact: 0 for a film meeting the tube at right angles (a check)."""
        r_c, z_c = self.contact
        t = np.array([math.tanh(self.u), 1.0 / math.cosh(self.u)])
        q = np.array([1.0 - r_c, self.half_separation - z_c])
        return abs(float(q[0] * t[1] - q[1] * t[0]))

    def clearance(self, samples: int = 2001) -> float:
        """Smallest distance from the film's meridian (``|z| <= z_c``) to the top tube's
        centre, minus ``w``: >= 0 when the film stays outside the wire (0 at the contact)."""
        z = np.linspace(-self.contact[1], self.contact[1], samples)
        r = self.radius(z)
        dist = np.hypot(r - 1.0, z - self.half_separation)
        return float(dist.min() - self.tube_radius)


class NoTubeFilmError(ValueError):
    """No free film spans the two tubes at this separation."""


def tube_catenoid(d: float, w: float, branch: str = "stable") -> TubeCatenoid:
    """The free film between tubes of radius ``w`` whose centre circles lie at
    ``z = +-d`` (R): the root of ``d(u) = d`` on the branch's side of the fold.

    Exists for ``w < d <= d_c(w)`` (:func:`fold`); raises :class:`NoTubeFilmError` else.
    At ``w = 0`` the plain catenoid between rings of radius 1."""
    if branch not in ("stable", "unstable"):
        raise ValueError(f"branch must be 'stable' or 'unstable', not {branch!r}")
    f = fold(w)
    if not (w < d <= f.half_separation):
        raise NoTubeFilmError(
            f"no free film between tubes of radius w = {w:g} with centres at z = +-{d:g}: "
            f"it exists for w < d <= d_c(w) = {f.half_separation:.10f}"
            + (" (the tubes touch or overlap)" if d <= w else ""))
    if d == f.half_separation:
        u = f.u
    elif branch == "stable":
        u = brentq(lambda s: family(s, w)[0] - d, 0.0, f.u, xtol=1e-15, rtol=1e-15,
                   maxiter=500)
    else:
        hi = 2.0 * f.u
        while family(hi, w)[0] > d:
            hi *= 2.0
        u = brentq(lambda s: family(s, w)[0] - d, f.u, hi, xtol=1e-15, rtol=1e-15,
                   maxiter=500)
    return TubeCatenoid(d, w, family(u, w)[1], u)


def lowest_eigenvalue(shape: TubeCatenoid, rtol: float = 1e-11,
                      wall_curvature: bool = True) -> float:
    """Lowest eigenvalue (1/R^2) of the area's second variation of the free film on the
    tubes, for the L^2 metric of the surface: the axisymmetric mode even in ``z``.

    Second variation of a minimal surface meeting a wall at right angles with its
    boundary free on it: ``Q(f) = int (|grad f|^2 - |A|^2 f^2) dA - oint h(nu, nu) f^2 dl``,
    ``nu`` the film's unit normal (tangent to the wall at the SPB) and ``h`` the wall's
    second fundamental form for the normal pointing out of the region the film is in
    (into the wire). An axisymmetric film's ``nu`` lies in the meridian plane, along
    the wire's cross-section circle, where ``h = -1/w``: the term is ``+(1/w) oint f^2``,
    and the eigenfunctions satisfy the Robin condition ``df/deta + f/w = 0`` (``eta`` the
    film's outward conormal), Dirichlet as ``w -> 0``. On ``r = a cosh s``, ``z = a s``
    (``dA = a^2 cosh^2 s ds dphi``, ``|A|^2 = 2/(a^2 cosh^4 s)``) the even axisymmetric
    mode solves ``-f'' - 2 sech^2(s) f = lambda a^2 cosh^2(s) f`` on ``[0, u]``,
    ``f'(0) = 0``, ``f'(u) + (a cosh(u)/w) f(u) = 0``. At ``lambda = 0`` the even Jacobi
    field ``1 - s tanh s`` meets the Robin condition exactly at the fold of
    :func:`fold_tube_radius` (a check of the boundary term against the family). Solved
    by shooting from ``s = 0``; the lowest eigenvalue's eigenfunction has no zero.
    ``wall_curvature=False`` drops the boundary term (a Neumann condition ``f'(u) = 0``):
    what a Hessian without the constraint's curvature would approximate.
    """
    from scipy.integrate import solve_ivp

    a, u, w = shape.neck_radius, shape.u, shape.tube_radius
    robin = a * math.cosh(u) / w if wall_curvature else 0.0

    def shoot(lam: float) -> tuple[float, int]:
        def rhs(s, y):
            return [y[1], -(2.0 / math.cosh(s) ** 2 + lam * a * a * math.cosh(s) ** 2) * y[0]]
        sol = solve_ivp(rhs, (0.0, u), [1.0, 0.0], method="DOP853", rtol=rtol, atol=rtol,
                        dense_output=True)
        f, df = sol.y[0, -1], sol.y[1, -1]
        grid = sol.sol(np.linspace(0.0, u, 400))[0]
        zeros = int(np.sum(np.sign(grid[1:]) != np.sign(grid[:-1])))
        return df + robin * f, zeros

    # below the lowest eigenvalue the solution has no zero and the residual keeps the
    # sign it has at lam -> -inf (f grows like cosh: positive); step up to the first change
    lam, step = -2.0 / (a * a), 0.5 / (a * a)
    b0, _ = shoot(lam)
    while b0 <= 0:
        lam -= 10 * step
        b0, _ = shoot(lam)
    while True:
        b1, zeros = shoot(lam + step)
        if b1 <= 0 or zeros:
            break
        lam += step
    return brentq(lambda x: shoot(x)[0], lam, lam + step, xtol=1e-13, rtol=1e-13)
