"""The exact free film between two tori (orchestrate.physics.tube) against independent
numerics: the area of the catenoids ``r = a cosh(z/a)`` through a point of each tube's
cross-section circle, made stationary as that point moves on the circle (the first
variation with the contact sliding on the tube), without the tangent-through-the-centre
condition."""

import math

import numpy as np
import pytest
from scipy.linalg import eigh_tridiagonal
from scipy.optimize import brentq, fsolve, minimize_scalar

from orchestrate.physics.catenoid import A_CRITICAL, D_CRITICAL, X_CRITICAL
from orchestrate.physics.tube import (NoTubeFilmError, family, fold, fold_tube_radius,
                                      lowest_eigenvalue,
                                      tube_catenoid)


def neck_through(r: float, z: float, branch: str) -> float:
    """The neck radius of the catenoid ``a cosh(z/a)`` (centred on z = 0) through the
    point ``(r, z)``: the wide one (``z/a < x_c``) or the narrow one; nan if none."""
    def f(x):
        return math.cosh(x) / x - r / z
    if f(X_CRITICAL) > 0:
        return math.nan
    x = (brentq(f, 1e-9, X_CRITICAL, xtol=1e-16) if branch == "wide"
         else brentq(f, X_CRITICAL, 60.0, xtol=1e-16))
    return z / x


def contact(theta: float, d: float, w: float) -> tuple[float, float]:
    """The point at angle ``theta`` on the top tube's cross-section circle (0: its
    innermost point, towards the axis; pi/2: its lowest)."""
    return 1.0 - w * math.cos(theta), d - w * math.sin(theta)


def area(theta: float, d: float, w: float, branch: str) -> float:
    """Area over 2 pi R^2 of the catenoid cut at the contact ``theta`` on both tubes."""
    r, z = contact(theta, d, w)
    a = neck_through(r, z, branch)
    x = z / a
    return a * a * (x + math.sinh(x) * math.cosh(x))


def area_slope(theta: float, d: float, w: float, branch: str, h: float = 1e-6) -> float:
    """dA/dtheta: the first variation of the area with the contact moving on the tube."""
    return (area(theta + h, d, w, branch) - area(theta - h, d, w, branch)) / (2 * h)


def outside_tube(theta: float, d: float, w: float, branch: str) -> bool:
    """The film (|z| <= z_c) stays outside the wire: it meets the tube at its contact."""
    r, z = contact(theta, d, w)
    a = neck_through(r, z, branch)
    zs = [z * k / 2000 for k in range(2001)]
    return min(math.hypot(a * math.cosh(q / a) - 1.0, q - d) for q in zs) > w - 1e-12


def equilibria(d: float, w: float) -> list[tuple[float, str]]:
    """Every contact angle where the area is stationary for motions of the contact along
    the tube, on either branch of the catenoids through it, with the film outside the
    wire: ``(neck radius, branch)``."""
    found = []
    thetas = [-1.5 + 3.0 * k / 600 for k in range(601)]
    for branch in ("wide", "narrow"):
        def f(t):
            return area_slope(t, d, w, branch)
        values = [f(t) for t in thetas]
        for t0, t1, f0, f1 in zip(thetas, thetas[1:], values, values[1:]):
            if f0 * f1 < 0:  # False where either is nan (no catenoid through the point)
                t = brentq(f, t0, t1, xtol=1e-14)
                if outside_tube(t, d, w, branch):
                    found.append((neck_through(*contact(t, d, w), branch), branch))
    return sorted(found)


CASES = [(0.5, 0.05), (0.65, 0.02), (0.6, 0.1), (0.3, 0.2), (0.72, 0.4)]


@pytest.mark.parametrize("d, w", CASES)
def test_both_branches_are_the_equilibria_of_the_free_contact(d, w):
    """The area is stationary under motions of the contact along the tube at exactly two
    films: the stable one (wider neck) and the unstable one. Tolerance 1e-9 in a (seen:
    2e-10): roots of a central difference (step 1e-6) of areas accurate to ~1e-15, so
    ~1e-9 in the slope, over a slope derivative of order 0.01-1, and the neck's change
    with the contact angle of order w."""
    (unstable, _), (stable, _) = equilibria(d, w)
    assert tube_catenoid(d, w, "stable").neck_radius == pytest.approx(stable, abs=1e-9)
    assert tube_catenoid(d, w, "unstable").neck_radius == pytest.approx(unstable, abs=1e-9)
    assert len(equilibria(d, w)) == 2


@pytest.mark.parametrize("d, w", CASES)
def test_exact_film_meets_the_tube_at_right_angles_and_stays_outside(d, w):
    for branch in ("stable", "unstable"):
        s = tube_catenoid(d, w, branch)
        r_c, z_c = s.contact
        assert (r_c - 1) ** 2 + (z_c - d) ** 2 == pytest.approx(w * w, abs=1e-14)
        assert s.centre_miss() < 1e-14
        assert r_c < 1 and z_c < d  # the tube's side facing the neck
        assert s.clearance() > -1e-12


def lagrange_residuals(a: float, theta: float, d: float, w: float) -> tuple[float, float]:
    """``F``: the catenoid of neck ``a`` passes through the contact ``theta``; ``G``: the
    area ``A(a, theta) = a z + (a^2/2) sinh(2 z/a)`` is stationary on the curve ``F = 0``
    (the Lagrange condition ``det[grad A, grad F] = 0``, regular where the catenoids
    through a point fold over). Analytic partial derivatives of A and F only."""
    r, z = contact(theta, d, w)
    r_t, z_t = w * math.sin(theta), -w * math.cos(theta)
    x = z / a
    f = a * math.cosh(x) - r
    f_a, f_t = math.cosh(x) - x * math.sinh(x), math.sinh(x) * z_t - r_t
    a_a = z + a * math.sinh(2 * x) - z * math.cosh(2 * x)
    a_t = 2 * a * math.cosh(x) ** 2 * z_t
    return f, a_a * f_t - a_t * f_a


def equilibrium_separation(a: float, w: float, start: tuple[float, float]) -> float:
    """The half-separation at which a film of neck ``a`` is in equilibrium on the tubes:
    ``F = G = 0`` solved for ``(theta, d)``."""
    sol = fsolve(lambda v: lagrange_residuals(a, v[0], v[1], w), start, xtol=1e-13)
    assert max(map(abs, lagrange_residuals(a, sol[0], sol[1], w))) < 1e-14
    return float(sol[1])


@pytest.mark.parametrize("w", [0.02, 0.05, 0.2, 0.4])
def test_fold_is_the_widest_separation_with_an_equilibrium(w):
    """d_c(w) as the maximum over the neck radius of the separation at which the film is
    in equilibrium, from the area and the contact constraint alone. Tolerance 1e-12 in
    d (seen: 3e-16): residuals below 1e-14, and a maximum located to 1e-7 in a is
    flat to second order there (an error of order 1e-14)."""
    f = fold(w)
    start = (math.atan2(1 / math.cosh(f.u), math.tanh(f.u)), f.half_separation)
    best = minimize_scalar(lambda a: -equilibrium_separation(a, w, start),
                           bounds=(f.neck_radius - 0.01, f.neck_radius + 0.01),
                           method="bounded", options={"xatol": 1e-7})
    assert -best.fun == pytest.approx(f.half_separation, abs=1e-12)
    # the maximiser itself is located to minimize_scalar's xatol, 1e-7 (seen: 4e-9)
    assert best.x == pytest.approx(f.neck_radius, abs=1e-7)


def test_zero_thickness_limit_is_the_ring_catenoid():
    """w -> 0: the rings' fold 0.6627434, 0.5524341 (x_c tanh x_c = 1)."""
    f = fold(0.0)
    assert f.half_separation == pytest.approx(0.6627434, abs=5e-8)
    assert f.neck_radius == pytest.approx(0.5524341, abs=5e-8)
    assert f.u == pytest.approx(X_CRITICAL, rel=1e-15)
    for w in (1e-4, 1e-6, 1e-8):
        fw = fold(w)
        # d_c - d_c(0) is second order in w (the first order cancels: x_c tanh x_c = 1)
        assert abs(fw.half_separation - D_CRITICAL) < 2 * w * w
        assert abs(fw.neck_radius - A_CRITICAL) < 2 * w * w
    assert tube_catenoid(0.65, 1e-9).neck_radius == pytest.approx(0.641608, abs=1e-6)
    assert tube_catenoid(0.65, 1e-9, "unstable").neck_radius == pytest.approx(0.461689, abs=1e-6)


@pytest.mark.parametrize("w", [0.01, 0.1, 0.3, 0.7])
def test_fold_is_where_the_family_turns(w):
    f = fold(w)
    assert fold_tube_radius(f.u) == pytest.approx(w, rel=1e-13)
    h = 1e-5
    d0 = family(f.u, w)[0]
    assert family(f.u - h, w)[0] < d0 and family(f.u + h, w)[0] < d0
    assert f.half_separation > w
    at = tube_catenoid(f.half_separation, w)
    assert at.u == f.u and at.neck_radius == f.neck_radius


def test_no_film_where_the_tubes_touch_or_beyond_the_fold():
    with pytest.raises(NoTubeFilmError, match="touch"):
        tube_catenoid(0.1, 0.1)
    with pytest.raises(NoTubeFilmError, match="d_c"):
        tube_catenoid(fold(0.1).half_separation + 1e-9, 0.1)
    with pytest.raises(ValueError, match="0 <= w < R"):
        fold(1.0)
    with pytest.raises(ValueError, match="branch"):
        tube_catenoid(0.5, 0.1, "middle")


def finite_difference_eigenvalue(shape, n: int = 4000) -> float:
    """The lowest eigenvalue of ``-f'' - 2 sech^2 f = lam a^2 cosh^2 f`` on ``[0, u]`` with
    ``f'(0) = 0`` and ``f'(u) + (a cosh u / w) f(u) = 0``, by
    second-order finite differences (ghost points for the Neumann and Robin ends; the
    rows of the ends halved, so that the matrix stays symmetric; the generalised problem
    with its diagonal mass made a symmetric tridiagonal one)."""
    a, u, w = shape.neck_radius, shape.u, shape.tube_radius
    s = np.linspace(0.0, u, n + 1)
    h = s[1] - s[0]
    main = 2.0 / h ** 2 - 2.0 / np.cosh(s) ** 2
    off = -np.ones(n) / h ** 2
    mass = a * a * np.cosh(s) ** 2
    main[0] /= 2
    mass[0] /= 2
    main[-1] = main[-1] / 2 + a * math.cosh(u) / (w * h)
    mass[-1] /= 2
    scale = 1.0 / np.sqrt(mass)
    return float(eigh_tridiagonal(main * scale ** 2, off * scale[:-1] * scale[1:],
                                  eigvals_only=True, select="i", select_range=(0, 0))[0])


@pytest.mark.parametrize("d, w", CASES)
def test_lowest_eigenvalue_against_finite_differences(d, w):
    """The shooting solution against a finite-difference eigenproblem of the same
    Sturm-Liouville problem (4000 intervals: error ~ (u/4000)^2 ~ 1e-7 relative).
    Tolerance 1e-6 relative (measured: below 7e-8)."""
    for branch in ("stable", "unstable"):
        shape = tube_catenoid(d, w, branch)
        lam = lowest_eigenvalue(shape)
        assert lam == pytest.approx(finite_difference_eigenvalue(shape), rel=1e-6)
        assert (lam > 0) == (branch == "stable")


@pytest.mark.parametrize("w", [0.02, 0.1, 0.4])
def test_lowest_eigenvalue_vanishes_at_the_fold(w):
    """The second variation's Robin term 1/w (derived from the tube's curvature) and the
    fold (derived from the family of equilibria) agree: the eigenvalue crosses zero at
    d_c(w), changing sign between the branches. Tolerance 1e-9 (1/R^2): the shooting's
    root tolerance with ODE errors of 1e-11."""
    f = fold(w)
    assert abs(lowest_eigenvalue(tube_catenoid(f.half_separation, w))) < 1e-9
    d = f.half_separation - 1e-4
    assert lowest_eigenvalue(tube_catenoid(d, w, "stable")) > 0
    assert lowest_eigenvalue(tube_catenoid(d, w, "unstable")) < 0
