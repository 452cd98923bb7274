"""The film between two rings of wire of finite thickness (``[rings] tube_radius``),
solved by the catenoid system with its SPB free on the tube, against the exact free
film (orchestrate.physics.tube): neck radius, area, contact angle, the lowest Hessian
eigenvalue (which must carry the wire's curvature as a boundary term) and the critical
separation. The convergence studies are behind the ``physics`` marker
(``make tube-catenoid`` writes their numbers into docs/tube-walls.md)."""

import math

import pytest

from orchestrate.__main__ import main
from orchestrate.files import read_json
from orchestrate.physics.catenoid import D_CRITICAL
from orchestrate.physics.tube import fold, lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import mesh_counts
from orchestrate.studies.tube_catenoid import EIGHTH, convergence, critical, solve

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def test_committed_scene_runs_end_to_end(tmp_path):
    """``python -m orchestrate run runs/tube_catenoid_static.toml``: the summary reports
    the neck, the area and the lowest eigenvalue beside the exact film's. Edge 0.05 R:
    the errors are O(h^2) with constants up to 0.32 h^2 for neck and area (the thinnest
    tube, nearest the fold: docs/tube-walls.md), so 0.5 h^2 = 1.25e-3; the eigenvalue's
    constant reaches 2.9 h^2 (w = 0.02), so 3 h^2 = 7.5e-3 (measured here 8.7e-4). The
    free SPB meets the tube at right angles to rounding (a discrete equilibrium on the
    constraint)."""
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "runs" / "tube_catenoid_static.toml"), "--out", str(out),
                 "--quiet"]) == 0
    s = read_json(out / "summary.json")
    exact = tube_catenoid(0.6, 0.1)
    assert s["status"] == "ok" and s["tube_radius"] == 0.1
    assert s["exact_neck_radius"] == pytest.approx(exact.neck_radius, abs=1e-15)
    assert abs(s["neck_radius"] - exact.neck_radius) < 1.25e-3
    assert abs(s["area_norm"] - exact.area_norm) < 1.25e-3
    assert abs(s["lowest_eigenvalue"] - lowest_eigenvalue(exact)) < 7.5e-3
    assert max(abs(s["cos_psi_min"]), abs(s["cos_psi_max"])) < 1e-8
    assert s["exact_d_critical"] == pytest.approx(fold(0.1).half_separation, abs=1e-15)


@pytest.mark.parametrize("d, w", [(0.6, 0.1), (0.5, 0.05), (0.65, 0.02), (0.65, 0.3),
                                  (0.45, 0.4)])
def test_free_film_matches_the_exact_neck(d, w):
    """Edge 0.1 R, one eighth: neck and area within 0.5 h^2 = 5e-3 (constants up to 0.32
    h^2, measured); the lowest eigenvalue positive (the stable branch) and within 3% of
    the second variation's with the wire's curvature term (measured 0.1-0.6%, and 2.2%
    for the thinnest tube nearest the fold, where the eigenvalue is smallest; the short
    film between the thick tubes has the largest, 45.4, off by 0.26%)."""
    exact = tube_catenoid(d, w)
    r = solve(d, w, mesh_counts(exact, EIGHTH, 0.1))
    assert r["status"] == "ok"
    assert abs(r["neck_radius"] - exact.neck_radius) < 5e-3
    assert abs(r["area_norm"] - exact.area_norm) < 5e-3
    assert max(abs(r["cos_psi_min"]), abs(r["cos_psi_max"])) < 1e-8
    assert 0 < r["lowest_eigenvalue"]
    assert r["lowest_eigenvalue"] == pytest.approx(lowest_eigenvalue(exact), rel=0.03)


def test_a_stretch_moves_the_tubes_and_the_wall_with_them():
    """Stretched by 1% from d = 0.6, the film relaxes to the exact free film at d = 0.606
    and meets the moved tube at right angles to rounding: the wall the contact angle is
    measured on followed the tubes (a wall left at z = 0.6 would read cos Psi ~ 1e-2)."""
    exact = tube_catenoid(0.606, 0.1)
    r = solve(0.606, 0.1, mesh_counts(tube_catenoid(0.6, 0.1), EIGHTH, 0.1), start=0.6)
    assert r["status"] == "ok" and r["half_separation"] == pytest.approx(0.606, abs=1e-14)
    assert abs(r["neck_radius"] - exact.neck_radius) < 5e-3
    assert max(abs(r["cos_psi_min"]), abs(r["cos_psi_max"])) < 1e-8


def test_critical_separation_from_the_hessian_is_the_fold():
    """d_c by bisection (to 1e-6) on "converged with a positive lowest eigenvalue" at edge
    0.1 against the fold of the exact family: measured errors -1.24e-3 (w = 0.05) and
    -6.9e-4 (w = 0.2), falling as h^2 (the physics test below); tolerance 0.2 h^2 = 2e-3.
    For w = 0.2 the threshold lies beyond the rings' d_c = 0.6627434 by more than the
    error, as the fold says (0.6793135): the wire's curvature term is in the Hessian
    (without it the eigenvalue is negative on the whole stable branch,
    tests/test_tube.py)."""
    for w in (0.05, 0.2):
        c = critical(w, 0.1, tol=1e-6)
        assert abs(c["error"]) < 2e-3, c
        assert 0 < c["eigenvalue_at_stable_end"] < 0.2
    assert c["d_critical"] > D_CRITICAL + 0.01


@pytest.mark.physics
def test_errors_converge_at_second_order_in_the_edge():
    """Three meshes, each doubling the rows and columns of the one before, at the four
    cases of docs/tube-walls.md: the neck, area and eigenvalue errors fall by 4 (measured
    orders 1.9-2.0); the band allows for the finest level's eigenvalue of the thinnest
    tube; the finest eigenvalue within 2e-3 of the exact one."""
    for d, w in ((0.6, 0.1), (0.5, 0.05), (0.65, 0.02), (0.65, 0.3)):
        c = convergence(d, w, 0.1, 3)
        for key in ("neck_error", "area_error", "eigenvalue_error"):
            assert all(1.8 < p < 2.2 for p in c["orders"][key]), (d, w, key, c["orders"][key])
        assert abs(c["levels"][-1]["eigenvalue_error"]) < 2e-3


@pytest.mark.physics
def test_critical_separation_converges_to_the_fold_at_second_order():
    """Three exact refinements of the fold's mesh: the error of d_c from the Hessian falls
    as h^2 (measured orders in docs/tube-walls.md), to within 1.5e-4 at edge 0.025."""
    for w in (0.05, 0.2):
        errors = [critical(w, 0.1, tol=1e-7, level=k)["error"] for k in range(3)]
        orders = [math.log2(abs(a / b)) for a, b in zip(errors, errors[1:])]
        assert all(1.7 < p < 2.3 for p in orders), (w, errors, orders)
        assert abs(errors[-1]) < 1.5e-4
