"""The film between two rings of wire of finite thickness (tori), relaxed in Evolver with
its SPBs free on the wires, against the exact free film (orchestrate.physics.tube):
neck radius, area, contact angle, the lowest Hessian eigenvalue (which must carry the
wires' curvature as a boundary term) and the critical separation."""

import math

import numpy as np
import pytest

from orchestrate.physics.tube import fold, lowest_eigenvalue, tube_catenoid
from orchestrate.studies.tube_catenoid import convergence, critical
from orchestrate.studies.tube_static import TubeSolve, solve


@pytest.mark.parametrize("d, w", [(0.6, 0.1), (0.5, 0.05), (0.65, 0.02), (0.65, 0.3), (0.45, 0.4)])
def test_free_film_matches_the_exact_neck(d, w):
    """Edge 0.05 R, one eighth. The errors are O(h^2) (next test) with constants up to
    0.32 h^2 (d = 0.65, w = 0.02, nearest the fold): tolerance 0.5 h^2 = 1.25e-3 for neck
    and area. The free SPB: cos Psi at the relaxation's tolerance (1e-9), below 1e-8."""
    r = solve(TubeSolve(d, w, edge=0.05))
    exact = tube_catenoid(d, w)
    assert r["status"] == "ok"
    assert abs(r["neck_radius"] - exact.neck_radius) < 1.25e-3
    assert abs(r["area_norm"] - exact.area_norm) < 1.25e-3
    assert r["cos_psi_max"] < 1e-8
    assert r["spb_off_tube"] < 1e-9 and r["inside_wire"] < 1e-12
    assert r["lowest_eigenvalue"] > 0


def test_errors_converge_at_second_order_in_the_edge():
    """Three meshes, each doubling the rows and columns of the one before: the neck, area
    and eigenvalue errors fall by 4 (measured orders 1.98-2.00); the eigenvalue converges
    to the second variation's with the wires' curvature term 1/w, not to the one without
    it (which is negative here: that film would be unstable)."""
    c = convergence(0.6, 0.1, 0.1, 3)
    for key in ("neck_error", "area_error", "eigenvalue_error"):
        assert all(1.85 < p < 2.15 for p in c["orders"][key]), (key, c["orders"][key])
    finest = c["levels"][-1]
    shape = tube_catenoid(0.6, 0.1)
    assert finest["eigenvalue"] == pytest.approx(lowest_eigenvalue(shape), abs=1e-3)
    assert lowest_eigenvalue(shape, wall_curvature=False) < 0


def test_whole_film_between_both_tubes_agrees_with_the_eighth():
    """Mirrors x and y only: both tubes (tube_top and tube_bottom) hold an SPB. Same mesh
    per eighth, so the same discrete film: neck, area and eigenvalue to the relaxation's
    tolerance (1e-9) times the conditioning (1e-7)."""
    eighth = solve(TubeSolve(0.6, 0.1, frozenset("xyz"), 0.1))
    both = solve(TubeSolve(0.6, 0.1, frozenset("xy"), 0.1))
    assert both["status"] == "ok" and both["cos_psi_max"] < 1e-8
    for key in ("neck_radius", "area_norm", "lowest_eigenvalue"):
        assert both[key] == pytest.approx(eighth[key], abs=1e-7), key


def test_beyond_the_fold_no_film_is_stable():
    w = 0.1
    r = solve(TubeSolve(fold(w).half_separation + 0.005, w, edge=0.05))
    assert not r["converged"] or r["lowest_eigenvalue"] < 0


def test_critical_separation_from_the_hessian_is_the_fold():
    """d_c by bisection (to 1e-5) on "converged with a positive lowest eigenvalue", at
    edge 0.05, against the fold of the exact family: measured errors -1.0e-4 (w = 0.2)
    and -3.4e-4 (w = 0.05), which fall as h^2 (docs/tube-walls.md); tolerance 5e-4.
    The wires' curvature term moves the threshold: without it the eigenvalue is
    negative at every separation of the stable branch (previous test)."""
    for w in (0.05, 0.2):
        c = critical(w, 0.1, tol=1e-5, level=1)
        assert abs(c["d_critical"] - fold(w).half_separation) < 5e-4, c
        assert c["d_critical"] > 0.6627434 + (2e-3 if w == 0.2 else 0)  # past the rings' d_c
        assert 0 < c["eigenvalue_at_stable_end"] < 0.2
        assert math.isfinite(c["exact_eigenvalue_at_stable_end"])
        assert np.isfinite(c["bracket"]).all()
