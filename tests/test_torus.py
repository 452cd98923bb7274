"""The torus wall (orchestrate.physics.torus) against its parametrisation and brute force,
and the contact angle of the exact free film on it (orchestrate.physics.tube_mesh)."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from orchestrate.physics.contact import contact_angles
from orchestrate.physics.spb import spb_chains
from orchestrate.physics.torus import Torus
from orchestrate.physics.tube import tube_catenoid
from orchestrate.physics.tube_mesh import tube_catenoid_mesh, tube_labels, tube_walls
from orchestrate.physics.wall import Wall

W, H = 0.1, 0.6
TORUS = Torus(W, H)


def torus_point(phi, theta, torus=TORUS):
    """The torus by its angles: ``phi`` around the axis, ``theta`` around the tube
    (0 outwards, away from the axis)."""
    rho = torus.ring_radius + torus.tube_radius * np.cos(theta)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi),
                     torus.height + torus.tube_radius * np.sin(theta)], axis=-1)


@pytest.fixture
def cloud():
    """Points around the torus, inside and outside the wire (not on the axis or core)."""
    rng = np.random.default_rng(7)
    phi, theta = rng.uniform(0, 2 * np.pi, 200), rng.uniform(0, 2 * np.pi, 200)
    dist = rng.uniform(0.2 * W, 3 * W, 200)
    rho = 1.0 + dist * np.cos(theta)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), H + dist * np.sin(theta)], axis=1), dist


def test_projection_lands_on_the_torus_and_is_the_nearest_point(cloud):
    points, dist = cloud
    on = TORUS.project(points)
    assert np.abs(TORUS.level(on)).max() < 1e-14
    assert np.allclose(TORUS.project(on), on, atol=1e-15)
    # brute force: the nearest of a sampling of the torus, then a 2D minimisation from it
    phi, theta = np.meshgrid(np.linspace(0, 2 * np.pi, 181), np.linspace(0, 2 * np.pi, 181))
    phi, theta = phi.ravel(), theta.ravel()
    surface = torus_point(phi, theta)
    for p, q in zip(points[:20], on[:20]):
        k = np.argmin(np.linalg.norm(surface - p, axis=1))
        best = minimize(lambda v: float(np.sum((torus_point(v[0], v[1]) - p) ** 2)),
                        [phi[k], theta[k]], method="Nelder-Mead",
                        options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000})
        assert np.linalg.norm(q - p) <= math.sqrt(best.fun) + 1e-12
        assert np.linalg.norm(q - torus_point(*best.x)) < 1e-8


def test_gap_is_the_signed_distance(cloud):
    points, dist = cloud
    assert np.allclose(TORUS.gap(points), dist - W, atol=1e-14)


def test_normal_is_unit_outward_and_perpendicular_to_the_surface():
    phi, theta = np.meshgrid(np.linspace(0, 2 * np.pi, 13), np.linspace(0, 2 * np.pi, 11))
    phi, theta = phi.ravel(), theta.ravel()
    p = torus_point(phi, theta)
    n = TORUS.normal(p)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    h = 1e-6
    d_phi = (torus_point(phi + h, theta) - torus_point(phi - h, theta)) / (2 * h)
    d_theta = (torus_point(phi, theta + h) - torus_point(phi, theta - h)) / (2 * h)
    assert np.abs(np.einsum("ij,ij->i", n, d_phi)).max() < 1e-8
    assert np.abs(np.einsum("ij,ij->i", n, d_theta)).max() < 1e-8
    # outward: stepping along n leaves the wire at unit rate
    assert np.allclose(TORUS.gap(p + 1e-3 * n), 1e-3, atol=1e-12)


def test_tangential_motion_stays_on_the_torus_to_second_order():
    p = torus_point(np.array([0.3, 2.0]), np.array([2.5, -1.0]))
    step = np.array([[1e-3, -2e-3, 5e-4], [0.0, 1e-3, 1e-3]])
    d = TORUS.move(p, step)
    assert np.abs(TORUS.level(p + d)).max() < 1e-15
    tangential = TORUS.tangential(step, p)
    assert np.abs(np.einsum("ij,ij->i", tangential, TORUS.normal(p))).max() < 1e-18
    # the return along the normal is second order in the step (curvature up to 1/w = 10)
    assert np.linalg.norm(d - tangential, axis=1).max() < 10 * np.linalg.norm(step) ** 2


def test_torus_is_a_wall_of_the_protocol():
    """Every member the SPB code, health checks and Evolver ask of a wall, with the
    in-wall normal N = n_w x T perpendicular to both, and the unrolled SPB a circle's
    arc length around the axis."""
    for name in Wall.__annotations__:
        assert hasattr(TORUS, name), name
    for name in ("normal", "flatten", "tangential", "finish_tangents", "in_wall_normals",
                 "normal_part", "project", "gap", "move", "unroll", "band_top"):
        assert callable(getattr(TORUS, name)), name
    assert not TORUS.one_sided and not TORUS.holds_axis and TORUS.axes == "xyz"
    assert TORUS.band_top(0.1) is None and TORUS.commands == "tube.cmd"
    phi = np.array([0.1, 0.4, 0.9])
    p = torus_point(phi, np.full(3, 3.5))  # the side facing the axis and the neck
    t = TORUS.finish_tangents(np.tile([0.0, 1.0, 0.0], (3, 1)), p)
    n = TORUS.in_wall_normals(t / np.linalg.norm(t, axis=1)[:, None], p)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.abs(np.einsum("ij,ij->i", n, TORUS.normal(p))).max() < 1e-15
    assert np.allclose(TORUS.normal_part(TORUS.normal(p), p), 1.0)
    flat = TORUS.unroll(p)
    assert np.allclose(flat[:, 0], phi) and np.allclose(flat[:, 1], flat[0, 1])


def test_degenerate_points_and_tori_are_refused():
    with pytest.raises(ValueError, match="axis"):
        TORUS.normal(np.array([[0.0, 0.0, 0.3]]))
    with pytest.raises(ValueError, match="centre circle"):
        TORUS.normal(np.array([[1.0, 0.0, H]]))
    with pytest.raises(ValueError, match="ring torus"):
        Torus(1.0, 0.0)


# The SPB code orders chains with two ends (on mirrors): closed SPBs (no mirror x or y) are
# not chains to it, so the stored film keeps a mirror x or y.
@pytest.mark.parametrize("mirrors", [frozenset("xyz"), frozenset("yz"), frozenset("xy")])
def test_exact_free_film_meets_the_tube_at_right_angles(mirrors):
    """cos Psi from the discrete area gradient at the SPB of the exact free film's mesh:
    zero up to the mesh's error, O(h^2) (measured: 1.5e-3 at edge 0.08, 3.9e-4 at 0.04,
    9.9e-5 at 0.02)."""
    shape = tube_catenoid(0.6, 0.1)
    errors = []
    for edge in (0.08, 0.04):
        mesh = tube_catenoid_mesh(shape, mirrors, edge)
        assert mesh.labels == tube_labels(mirrors)
        worst = 0.0
        for wall in tube_walls(0.6, 0.1, mirrors):
            on = mesh.on_constraint(wall.label)
            assert on.any() and np.abs(wall.level(mesh.points[on])).max() < 1e-14
            assert wall.gap(mesh.points).min() > -1e-14  # no vertex inside the wire
            chains = spb_chains(mesh, wall.label)
            assert len(chains) == 1
            (c,) = contact_angles(mesh, chains, wall)
            worst = max(worst, float(np.abs(c.cos_psi).max()))
        errors.append(worst)
    assert errors[0] < 0.003
    assert 3.0 < errors[0] / errors[1] < 5.0


@pytest.mark.parametrize("tilt", [0.15, -0.3])
def test_film_meeting_a_tilted_tube_obliquely_has_the_tilt_as_contact_angle(tilt):
    """The exact film's mesh on a torus through the same SPB circle whose cross-section
    centre is turned by ``tilt`` (rad) off the film's tangent line: the film meets it at
    Psi = pi/2 - |tilt|, pulled along the wall the way the film's inward conormal -t
    leans. Tolerance 1e-3 in |cos Psi|: the mesh error of the perpendicular case at this
    edge (previous test: 3.9e-4) with a margin of 2.5 (measured 3.8e-4 and 3.7e-4)."""
    shape = tube_catenoid(0.6, 0.1)
    r_c, z_c = shape.contact
    beta = math.atan2(1 / math.cosh(shape.u), math.tanh(shape.u)) + tilt
    wall = Torus(0.1, z_c + 0.1 * math.sin(beta), ring_radius=r_c + 0.1 * math.cos(beta))
    mesh = tube_catenoid_mesh(shape, frozenset("xyz"), 0.04)
    on = mesh.on_constraint("tube_top")
    assert np.abs(wall.level(mesh.points[on])).max() < 1e-14
    (c,) = contact_angles(mesh, spb_chains(mesh, wall.label), wall)
    assert np.abs(np.abs(c.cos_psi) - math.sin(abs(tilt))).max() < 1e-3
    assert (np.sign(c.cos_psi) == np.sign(c.cos_psi[0])).all()
    # the film's pull -t (meridian plane, components along e_r and e_z) minus its part
    # along the wall's normal -(cos beta, sin beta): the pull along the wall
    t = np.array([math.tanh(shape.u), 1 / math.cosh(shape.u)])
    n = -np.array([math.cos(beta), math.sin(beta)])
    along = -t - (-t @ n) * n
    pull = np.sign(c.cos_psi)[:, None] * c.normal
    e_r = mesh.points[c.chain.vertices, :2] / r_c
    pull_rz = np.stack([np.einsum("ij,ij->i", pull[:, :2], e_r), pull[:, 2]], axis=1)
    assert (pull_rz @ along > 0.99 * np.linalg.norm(along)).all()
