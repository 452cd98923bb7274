"""The one-sided (Möbius) film on the standard band's boundary, relaxed in Evolver, with
its SPB on a tube (free or held) or on the wire itself; and the Python reduced area
Hessian (orchestrate.physics.area_hessian) that gives its eigenvalues, checked on the
film between two tori against the exact second variation."""

import math

import numpy as np
import pytest

from orchestrate.physics.area_hessian import WallVertices, reduced_hessian
from orchestrate.physics.contact import contact_angles
from orchestrate.physics.space_curve import MobiusBoundary
from orchestrate.physics.spb import spb_chains
from orchestrate.physics.tube import lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import tube_walls
from orchestrate.studies.mobius_static import MobiusSolve, continuation, solve
from orchestrate.studies.tube_static import TubeSolve
from orchestrate.studies.tube_static import solve as tube_solve


def test_python_hessian_carries_the_tube_curvature_term():
    """On the film between two tori relaxed in Evolver: the reduced Hessian's lowest
    eigenvalue with the SPB free converges at second order to the exact second
    variation's (with its Robin term 1/w; measured errors 2.3e-2, 5.7e-3); held, the
    SPB is a Dirichlet boundary and the film is stiffer."""
    d, w = 0.6, 0.1
    exact = lowest_eigenvalue(tube_catenoid(d, w))
    errors = []
    for counts in ((8, 10), (16, 20)):
        r = tube_solve(TubeSolve(d, w, counts=counts, keep_mesh=True, eigenvalue=False))
        m = r["mesh"]
        (wall,) = tube_walls(d, w, frozenset("xyz"))
        (c,) = contact_angles(m, spb_chains(m, wall.label), wall)
        free = reduced_hessian(m, [WallVertices(wall, c.chain.vertices, c.normal)],
                               np.zeros(len(m.points), bool))
        held = reduced_hessian(m, [], m.on_constraint(wall.label))
        errors.append(free.lowest(1)[0] - exact)
        assert held.lowest(1)[0] > free.lowest(1)[0] + 1.0
    assert abs(errors[1]) < 1e-2
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_held_film_python_and_evolver_eigenvalues_agree_as_the_mesh_refines():
    """The wire's film (its boundary fixed): the reduced Hessian (area-weighted normal
    lines) and Evolver's (hessian_normal_one, linear metric) differ by their normals'
    weighting, O(h^2): 1.2% at edge 0.1, 0.3% at 0.05."""
    gaps = []
    for edge in (0.1, 0.05):
        r = solve(MobiusSolve(0.5, 0.0, edge, spb="held"))
        assert r["converged"] and r["eigenvalues_held"][0] > 0
        gaps.append(abs(r["eigenvalues_held"][0] / r["evolver_eigenvalue_held"] - 1))
    assert gaps[0] < 0.02 and gaps[1] < gaps[0] / 3


def test_free_spb_on_a_thin_tube_tends_to_the_wire_film():
    """b = 0.5, edge 0.1 (the same mesh at every w). Free on the tube the film meets it
    at right angles (Newton on the SPB to |cos Psi| < 1e-8); as w -> 0 its lowest
    eigenvalue tends to the wire film's (within the mesh's 1e-3) and its area falls
    short of the wire film's by w times the curve's length L (the boundary moved in by
    w along the film's conormal), plus O(w^2) (measured: -2.5 w^2)."""
    curve = MobiusBoundary(0.5)
    t = np.linspace(0, 4 * math.pi, 20001)
    length = float(np.trapezoid(np.linalg.norm(curve.velocity(t), axis=1), t))
    wire = solve(MobiusSolve(0.5, 0.0, 0.1, spb="held"))
    for w in (0.04, 0.02):
        free = solve(MobiusSolve(0.5, w, 0.1, spb="free"))
        held = solve(MobiusSolve(0.5, w, 0.1, spb="held"))
        assert free["converged"] and free["cos_psi_max"] < 1e-8
        assert free["spb_gap_max"] < 1e-12
        assert free["counts"] == wire["counts"]
        assert abs((wire["area"] - free["area"]) / w - length) < 4 * w
        assert free["eigenvalues_free"][0] == pytest.approx(wire["eigenvalues_held"][0], rel=1e-3)
        # held where the start put it (a band narrower by w): stiffer than free
        assert held["eigenvalues_held"][0] > free["eigenvalues_free"][0]
        assert held["area"] > free["area"]  # the free SPB has found the smaller area


def test_continuation_follows_the_film_as_the_band_widens():
    """Each film starts from the one before: converged at every step, area growing with
    b, the lowest eigenvalue falling from b = 0.5 to 0.7 (measured 7.49, 4.13, 1.72)."""
    rows = continuation([0.5, 0.6, 0.7], 0.0, 0.1, "held")
    assert [r["converged"] for r in rows] == [True, True, True]
    areas = [r["area"] for r in rows]
    lams = [r["eigenvalues_held"][0] for r in rows]
    assert areas == sorted(areas) and lams == sorted(lams, reverse=True)
    assert lams[-1] > 0
