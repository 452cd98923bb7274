"""`make critical` at its defaults (edges 0.1, 0.05, 0.025 R; about 4 CPU s): the fold of
the catenoid, d_c = 0.6627434193 R, found by bisection at each mesh, converging on it;
and the probe beyond the fold, whose neck pinches, is unstable without asking Evolver
for the eigenvalue of a singular Hessian."""

from __future__ import annotations

import json

import pytest

from orchestrate.physics.catenoid import D_CRITICAL
from orchestrate.studies import critical


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("critical")
    assert critical.main(["--out", str(out)]) == 0
    return json.loads((out / "summary.json").read_text())


def test_make_critical_at_its_defaults_converges_on_the_exact_fold(study):
    rows = study["table"]
    assert [r["edge"] for r in rows] == [0.1, 0.05, 0.025]
    errors = [r["error"] for r in rows]
    # the discrete fold comes before the exact one, closer on each finer mesh (measured
    # -1.17e-3, -3.90e-4, -9.7e-5: orders 1.6, 2.0); each d_c is the middle of a bracket
    # of width <= tol = 1e-4, so it is known to 5e-5, less than the measured errors
    assert all(e < 0 for e in errors), errors
    assert abs(errors[0]) > abs(errors[1]) > abs(errors[2]), errors
    assert abs(errors[2]) < 3e-4                      # the physics test's bound, same mesh
    # Richardson at order 2 from the two finest: each d_c to 5e-5 gives the extrapolation
    # to (4 * 5e-5 + 5e-5) / 3 = 8e-5, plus the O(h^3) rest; measured 7e-7
    assert abs(study["d_critical_extrapolated"] - D_CRITICAL) < 1.5e-4, study
    for r in rows:   # a stable film below the bracket, none above it
        assert r["eigenvalue_below"] > 0
        assert r["status_above"] != "ok"


def test_beyond_the_fold_the_neck_pinches_and_counts_as_unstable(tmp_path):
    """At d = 0.70 R on the coarse mesh the neck runs to the axis and the sweeps stall
    there (no vertex moves: it looked converged); the film's Hessian is singular, where
    Evolver's eigensolver failed ("50 Jacobi iterations should never happen", NaN) and
    took `make critical` down with it."""
    r = critical.probe(0.70, 0.1, tmp_path)
    assert r["status"].startswith("neck pinched"), r["status"]
    assert r["neck_radius"] < 0.02 and r["lowest_eigenvalue"] is None
    assert r["stable"] is False
