"""The one-sided film's mesh (orchestrate.physics.mobius_mesh), the closed SPB loop and
its contact angle (orchestrate.physics.spb_loop), and the reduced area Hessian
(orchestrate.physics.area_hessian), without Evolver."""

import math

import numpy as np
import pytest

from orchestrate.physics.area_hessian import normal_lines, triangle_hessians
from orchestrate.physics.contact import contact_angles
from orchestrate.physics.curve_tube import CurveTube
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.mobius_mesh import mobius_mesh
from orchestrate.physics.space_curve import MobiusBoundary
from orchestrate.physics.spb import spb_chains
from orchestrate.physics.spb_loop import loop_contact_angles, spb_loop
from orchestrate.physics.tube import tube_catenoid
from orchestrate.physics.tube_mesh import tube_catenoid_mesh, tube_walls


def orientable(mesh: Mesh) -> bool:
    """Whether the facets can be oriented consistently (propagated across shared edges)."""
    f = mesh.faces
    sign = np.zeros(len(f), int)
    edges: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for k, (a, b, c) in enumerate(f.tolist()):
        for x, y in ((a, b), (b, c), (c, a)):
            edges.setdefault((min(x, y), max(x, y)), []).append((k, 1 if x < y else -1))
    sign[0] = 1
    stack = [0]
    while stack:
        k = stack.pop()
        a, b, c = f[k]
        for x, y in ((a, b), (b, c), (c, a)):
            for other, s in edges[(min(x, y), max(x, y))]:
                if other == k:
                    continue
                mine = sign[k] * (1 if x < y else -1)
                want = -mine * s  # the neighbour must run the edge the other way
                if sign[other] == 0:
                    sign[other] = want
                    stack.append(other)
                elif sign[other] != want:
                    return False
    return True


@pytest.mark.parametrize("w", [0.0, 0.1])
def test_mobius_mesh_is_a_mobius_band_with_its_spb_on_the_tube(w):
    mm = mobius_mesh(0.5, w, 40, 5)
    m = mm.mesh
    assert len(m.points) - len(m.edges) + len(m.faces) == 0  # Euler characteristic
    assert not orientable(m)
    loop = spb_loop(m, mm.on_spb)
    assert len(loop) == mm.on_spb.sum() == 80  # one loop, both edges of the strip
    curve = MobiusBoundary(0.5)
    p = m.points[mm.on_spb]
    if w:
        tube = CurveTube(curve, w)
        assert np.abs(tube.gap(p)).max() < 1e-14
        par = mm.params[mm.on_spb]
        assert np.allclose(tube.surface_point(par[:, 0], par[:, 1]), p, atol=1e-14)
    else:
        assert np.allclose(curve.position(mm.params[mm.on_spb, 0]), p, atol=1e-14)
    # going once around the loop runs the curve parameter once over [0, 4 pi)
    u = np.unwrap(mm.params[loop, 0] * 0.5) * 2
    assert abs(abs(u[-1] - u[0]) - 4 * math.pi * (1 - 1 / 80)) < 1e-9
    assert orientable(tube_catenoid_mesh(tube_catenoid(0.6, 0.1), frozenset("xyz"), 0.1))


def test_mobius_mesh_refuses_a_tube_as_wide_as_the_band():
    with pytest.raises(ValueError, match="must be in"):
        mobius_mesh(0.3, 0.3, 20, 4)
    with pytest.raises(ValueError, match="at least"):
        mobius_mesh(0.3, 0.1, 2, 4)


def test_spb_loop_refuses_two_loops():
    mesh = tube_catenoid_mesh(tube_catenoid(0.6, 0.1), frozenset(), 0.1)
    both = mesh.on_constraint("tube_top") | mesh.on_constraint("tube_bottom")
    with pytest.raises(ValueError, match="more than one loop"):
        spb_loop(mesh, both)


def test_loop_contact_angle_agrees_with_the_chain_one():
    """The whole film between the tori has closed SPBs: the loop's cos Psi on the exact
    film's mesh is zero up to the mesh's error, O(h^2), and close to the chain code's on
    the eighth with the same rows and columns (the triangulations differ in the
    diagonals' pattern: 5%)."""
    shape = tube_catenoid(0.6, 0.1)
    wall = tube_walls(0.6, 0.1, frozenset())[0]
    worst = []
    for rows, cols in ((6, 10), (12, 20)):
        whole = tube_catenoid_mesh(shape, frozenset(), counts=(2 * rows, 4 * cols))
        loop = spb_loop(whole, whole.on_constraint("tube_top"))
        c = loop_contact_angles(whole, loop, wall)
        worst.append(float(np.abs(c.cos_psi).max()))
    eighth = tube_catenoid_mesh(shape, frozenset("xyz"), counts=(12, 20))
    (ce,) = contact_angles(eighth, spb_chains(eighth, "tube_top"), wall)
    assert worst[1] < 1e-3 and 3.5 < worst[0] / worst[1] < 4.5
    assert worst[1] == pytest.approx(np.abs(ce.cos_psi).max(), rel=0.05)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", c.normal, c.tangent)), 0, atol=1e-14)
    # the pull sign(cos Psi) N does not depend on the loop's direction
    back = loop_contact_angles(whole, loop[::-1], wall)
    assert np.allclose(back.cos_psi[::-1], -c.cos_psi) and np.allclose(back.normal[::-1], -c.normal)


def test_triangle_hessian_against_finite_differences():
    rng = np.random.default_rng(0)
    p = rng.standard_normal((3, 3))
    h_exact = triangle_hessians(p, np.array([[0, 1, 2]]))[0]

    def area(x):
        x = x.reshape(3, 3)
        return 0.5 * np.linalg.norm(np.cross(x[1] - x[0], x[2] - x[0]))

    x0, h = p.ravel(), 1e-4
    fd = np.zeros((9, 9))
    for i in range(9):
        for j in range(9):
            e, g = np.eye(9)[i] * h, np.eye(9)[j] * h
            fd[i, j] = (area(x0 + e + g) - area(x0 + e - g) - area(x0 - e + g)
                        + area(x0 - e - g)) / (4 * h * h)
    assert np.abs(h_exact - fd).max() < 1e-6  # the difference quotient's error, ~h^2
    assert np.abs(h_exact - h_exact.T).max() < 1e-15


def test_normal_lines_ignore_facet_orientation():
    mm = mobius_mesh(0.5, 0.0, 24, 4)
    lines = normal_lines(mm.mesh)
    flipped = Mesh(points=mm.mesh.points, faces=mm.mesh.faces[:, ::-1].copy(), labels=(),
                   on=mm.mesh.on, ring=mm.mesh.ring, param=mm.mesh.param, fixed=mm.mesh.fixed)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", lines, normal_lines(flipped))), 1.0)
    # and on the ruled band they are its normal lines (the band's normal along u at s = 0)
    assert np.allclose(np.linalg.norm(lines, axis=1), 1.0)


def test_crossed_mesh_has_the_curves_half_turn_symmetry():
    """(x, y, z) -> (x, -y, -z) maps the crossed mesh's vertices and facets onto
    themselves, and the alternating one's when n_u + n_s is even."""
    for crossed, n_u, n_s, symmetric in ((True, 21, 4, True), (False, 21, 4, False),
                                         (False, 21, 5, True)):
        m = mobius_mesh(0.5, 0.1, n_u, n_s, crossed).mesh
        image = m.points * np.array([1.0, -1.0, -1.0])
        index = {tuple(np.round(p, 12)): k for k, p in enumerate(m.points)}
        where = [index.get(tuple(np.round(q, 12))) for q in image]
        assert None not in where  # the vertices are symmetric either way
        faces = {frozenset(f) for f in m.faces.tolist()}
        mapped = {frozenset(where[v] for v in f) for f in m.faces.tolist()}
        assert (mapped == faces) == symmetric
    assert len(mobius_mesh(0.5, 0.1, 20, 4, True).mesh.faces) == 4 * 20 * 4
