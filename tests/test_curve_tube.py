"""Closed space curves and the tube around one (orchestrate.physics.space_curve,
orchestrate.physics.curve_tube): derivatives, frame, thickness limits, hostile curves,
nearest-point projection against brute force."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from orchestrate.physics.curve_tube import CurveTube, mobius_tube
from orchestrate.physics.space_curve import (CurveError, MobiusBoundary, ParametricCurve,
                                             check_tube_radius, closest_strands,
                                             min_radius_of_curvature, mobius_curvature_crossover,
                                             thickness)
from orchestrate.physics.torus import Torus


def test_mobius_boundary_derivatives_and_frame():
    """Exact derivatives against the finite differences of the base class; the frame is
    orthonormal, normal to the curve, and m points from the core circle to the curve."""
    c = MobiusBoundary(0.6)
    fd = ParametricCurve(lambda t: MobiusBoundary(0.6).position(t), 4 * math.pi)
    t = np.linspace(0.1, 4 * math.pi, 17)
    assert np.allclose(c.velocity(t), fd.velocity(t), atol=1e-8)
    assert np.allclose(c.acceleration(t), fd.acceleration(t), atol=1e-5)
    m, e2 = c.frame(t)
    v = c.velocity(t)
    for a, b in ((m, v), (e2, v), (m, e2)):
        assert np.abs(np.einsum("ij,ij->i", a, b)).max() < 1e-14
    assert np.allclose(np.linalg.norm(m, axis=1), 1) and np.allclose(np.linalg.norm(e2, axis=1), 1)
    core = np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    assert np.allclose(c.position(t) - core, 0.6 * m, atol=1e-15)
    # right-handed with the tangent: e2 = T x m, and the frame closes after 4 pi
    assert np.allclose(np.cross(v / np.linalg.norm(v, axis=1)[:, None], m), e2, atol=1e-14)
    assert np.allclose(c.frame(t + 4 * math.pi)[1], e2, atol=1e-12)


def test_circle_thickness_is_its_radius():
    circle = ParametricCurve(lambda t: np.stack([2 * np.cos(t), 2 * np.sin(t), 0 * t], 1))
    th = thickness(circle)
    assert th.radius_of_curvature == pytest.approx(2.0, rel=1e-6)  # finite differences
    assert th.half_strand_distance == math.inf


@pytest.mark.parametrize("b", [0.2, 0.5, 0.75, 0.9])
def test_mobius_strands_are_2b_apart_and_perpendicular(b):
    """The closest doubly-critical pair of the standard band's boundary is a pair
    (u, u + 2 pi), 2b apart, its chord perpendicular to both tangents."""
    c = MobiusBoundary(b)
    s, t, d = closest_strands(c)
    assert d == pytest.approx(2 * b, abs=1e-9)
    assert abs(abs(s - t) - 2 * math.pi) < 1e-4
    chord = c.position(s)[0] - c.position(t)[0]
    for x in (s, t):
        assert abs(chord @ c.velocity(x)[0]) < 1e-6


def test_mobius_radius_of_curvature_falls_below_b_past_065():
    """The smallest radius of curvature equals the half strand distance b at b = 0.6531,
    and is below b beyond (so there the curvature limits w)."""
    b_star = mobius_curvature_crossover()
    assert b_star == pytest.approx(0.6531, abs=1e-4)
    assert min_radius_of_curvature(MobiusBoundary(0.6)) > 0.6
    assert min_radius_of_curvature(MobiusBoundary(0.7)) < 0.7
    # b -> 0: the curve is the doubly covered unit circle, radius of curvature -> 1
    assert min_radius_of_curvature(MobiusBoundary(1e-4)) == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("b, w, words", [
    (0.3, 0.3, "between the curve's strands"),
    (0.8, 0.6, "radius of curvature"),
    (0.5, 0.0, "positive"),
])
def test_tubes_that_overlap_themselves_are_refused(b, w, words):
    with pytest.raises(CurveError, match=words):
        check_tube_radius(MobiusBoundary(b), w)


def test_open_and_self_intersecting_curves_are_refused():
    open_arc = ParametricCurve(lambda t: np.stack([np.cos(t / 2), np.sin(t / 2), 0 * t], 1))
    with pytest.raises(CurveError, match="not closed"):
        check_tube_radius(open_arc, 0.01)
    # a figure eight in a plane: crosses itself at the origin
    eight = ParametricCurve(lambda t: np.stack([np.sin(t), np.sin(t) * np.cos(t), 0 * t], 1))
    with pytest.raises(CurveError, match="intersects itself"):
        check_tube_radius(eight, 0.01)


def test_tube_around_a_circle_is_the_torus():
    """The general tube's nearest-point projection reduces to the torus's for a circle."""
    circle = ParametricCurve(lambda t: np.stack([np.cos(t), np.sin(t), 0.3 + 0 * t], 1))
    tube, torus = CurveTube(circle, 0.1), Torus(0.1, 0.3)
    rng = np.random.default_rng(3)
    phi, theta, dist = rng.uniform(0, 6.3, 50), rng.uniform(0, 6.3, 50), rng.uniform(0.03, 0.3, 50)
    rho = 1 + dist * np.cos(theta)
    p = np.stack([rho * np.cos(phi), rho * np.sin(phi), 0.3 + dist * np.sin(theta)], axis=1)
    # finite-difference derivatives of the circle: ~1e-8
    assert np.allclose(tube.project(p), torus.project(p), atol=1e-7)
    assert np.allclose(tube.normal(p), torus.normal(p), atol=1e-7)
    assert np.allclose(tube.gap(p), torus.gap(p), atol=1e-7)


def test_mobius_tube_projection_is_the_nearest_point():
    """Against brute force over a fine sampling of the tube surface; the parameters of a
    point on the surface are recovered; the normal is perpendicular to the surface."""
    tube = mobius_tube(0.5, 0.1)
    rng = np.random.default_rng(11)
    t0, v0 = rng.uniform(0, 4 * math.pi, 30), rng.uniform(0, 2 * math.pi, 30)
    on = tube.surface_point(t0, v0)
    assert np.abs(tube.gap(on)).max() < 1e-13
    tv = tube.surface_parameters(on)
    assert np.allclose(tube.surface_point(tv[:, 0], tv[:, 1]), on, atol=1e-12)
    # points off the surface along its normal project back to the same point
    n = tube.normal(on)
    off = on + rng.uniform(-0.05, 0.2, 30)[:, None] * n
    assert np.allclose(tube.project(off), on, atol=1e-12)
    h = 1e-6
    d_t = (tube.surface_point(t0 + h, v0) - tube.surface_point(t0 - h, v0)) / (2 * h)
    d_v = (tube.surface_point(t0, v0 + h) - tube.surface_point(t0, v0 - h)) / (2 * h)
    assert np.abs(np.einsum("ij,ij->i", n, d_t)).max() < 1e-8
    assert np.abs(np.einsum("ij,ij->i", n, d_v)).max() < 1e-8
    # brute force: the nearest point of a grid of the surface, then a 2D minimisation
    tt, vv = np.meshgrid(np.linspace(0, 4 * math.pi, 800), np.linspace(0, 2 * math.pi, 60))
    tt, vv = tt.ravel(), vv.ravel()
    grid = tube.surface_point(tt, vv)
    for p, q in zip(off[:10], tube.project(off[:10])):
        k = int(np.argmin(np.linalg.norm(grid - p, axis=1)))
        best = minimize(lambda x: float(np.sum((tube.surface_point(x[0], x[1])[0] - p) ** 2)),
                        [tt[k], vv[k]], method="Nelder-Mead",
                        options={"xatol": 1e-12, "fatol": 1e-18, "maxiter": 4000})
        assert np.linalg.norm(q - p) <= math.sqrt(best.fun) + 1e-12
        assert np.linalg.norm(q - tube.surface_point(*best.x)[0]) < 1e-7
    d = tube.move(on[:5], 1e-3 * rng.standard_normal((5, 3)))
    assert np.abs(tube.gap(on[:5] + d)).max() < 1e-13
