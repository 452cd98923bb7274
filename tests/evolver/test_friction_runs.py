"""Friction laws as scene data, end to end on the quick scenes: a
one-term law written as ``[[friction.terms]]`` is the power law bit for bit; the committed
two-term scene closes its neck at the law's extremal speed, records its units, and the
analysis (load, fit, figure) copes with a law that has no single exponent."""

import json
import math
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from analysis import fit
from analysis.kernel import runformat
from analysis.figures import fit8
from analysis.load import load_run
from orchestrate.scene import load_scene, scene_from_dict, scene_to_toml

ROOT = Path(__file__).resolve().parents[2]
POWER = ROOT / "runs" / "hemicatenoid_n23_s5_quick.toml"
SUM = ROOT / "runs" / "hemicatenoid_n13n23_s5_quick.toml"


@pytest.fixture(scope="module")
def runs(tmp_path_factory, quick_run, run_scene) -> dict[str, Path]:
    """The quick n = 2/3 run; the same scene with its law written as one term
    ``7.3 Ca^(2/3)`` (any A gives the same speeds in v0); the quick two-term run
    (~30 CPU s in all, the two committed ones shared with the session)."""
    tmp = tmp_path_factory.mktemp("friction")
    with open(POWER, "rb") as fh:
        data = tomllib.load(fh)
    del data["friction"]["exponent"]
    data["friction"]["terms"] = [{"prefactor": 7.3, "exponent": "2/3"}]
    one_term = tmp / "one_term.toml"
    one_term.write_text(scene_to_toml(scene_from_dict(data, one_term)))
    return {"power": quick_run(POWER.stem), "one_term": run_scene(one_term, tmp / "one_term"),
            "sum": quick_run(SUM.stem)}


def test_one_term_law_is_the_power_law_bit_for_bit(runs):
    for name in ("timeseries.csv", "spb.csv"):
        a = pd.read_csv(runs["power"] / name)
        b = pd.read_csv(runs["one_term"] / name)
        a, b = (x.drop(columns=[c for c in ("wall_s",) if c in x]) for x in (a, b))
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    s = json.loads((runs["one_term"] / "summary.json").read_text())
    assert s["n"] == "2/3" and s["friction_law"] == "power" and s["units"] == "scene"


def test_two_term_neck_closes_at_the_speed_where_f_is_2_gamma(runs):
    scene = load_scene(SUM)
    a1, a2 = (t.prefactor for t in scene.friction.terms)
    u = (-a1 + math.sqrt(a1 ** 2 + 8 * a2)) / (2 * a2)  # a1 u + a2 u^2 = 2, u = Ca^(1/3)
    v_max = scene.friction.gamma / scene.friction.eta * u ** 3  # m/s
    s = json.loads((runs["sum"] / "summary.json").read_text())
    assert s["v0"] == pytest.approx(v_max, rel=1e-12) and s["pinched"]
    ts = pd.read_csv(runs["sum"] / "timeseries.csv")
    last = ts[ts.phase == "collapse"].tail(3)
    # Psi -> 0 at the neck (cos_psi_max -> 1), so v -> the speed where f = 2 gamma. The
    # law's slope there is 1/n_eff = 1.7, so 1 - v ~ 1.7 (1 - cos Psi) < 1e-4 here; the
    # neck speed is a one-step difference of an accelerating neck: measured -0.999998.
    assert last.neck_speed.between(-1.0001, -0.998).all(), last.neck_speed.tolist()
    assert (last.neck_speed * s["v0"]).between(-1.0001 * v_max, -0.998 * v_max).all()
    assert ts.cos_psi_max[ts.phase == "collapse"].iloc[-1] > 0.9999
    # the film still only loses area, and by the dissipation the law predicts
    steps = ts[(ts.step > 0) & (ts.phase == "collapse")]
    assert (steps.area_change < 1e-9).all()
    rel = (steps.area_change - steps.area_change_predicted) / steps.area_change_predicted.abs()
    assert rel.abs().max() < 0.03, rel.abs().max()  # as for the power law (test_collapse)


def test_two_term_summary_records_the_law_and_si_units(runs):
    s = json.loads((runs["sum"] / "summary.json").read_text())
    assert set(s) <= set(runformat.SUMMARY_KEYS), set(s) - set(runformat.SUMMARY_KEYS)
    assert s["friction_law"] == "sum" and s["units"] == "SI"
    assert s["friction_terms"] == [{"prefactor": 0.94, "exponent": "1/3"},
                                   {"prefactor": 6.82, "exponent": "2/3"}]
    assert s["time_unit"] == pytest.approx(0.04 / s["v0"], rel=1e-12)  # s: R (m) / v0 (m/s)
    assert 1 / 3 < float(s["n"]) < 2 / 3  # effective exponent at f = 2 gamma
    ts = pd.read_csv(runs["sum"] / "timeseries.csv")
    # times in seconds, t = tau R/v0: the pinch within a step of the last collapse row,
    # and later in R/v0 than the n = 2/3 run's (6.4 R/v0): the Ca^(1/3) term brakes
    # the creep (effective exponent below 2/3)
    assert s["t_pinch"] == pytest.approx(ts.t[ts.phase == "collapse"].iloc[-1],
                                         abs=ts.dt.max())
    power = json.loads((runs["power"] / "summary.json").read_text())
    assert s["t_pinch"] / s["time_unit"] > power["t_pinch"] / power["time_unit"]
    r = load_run(runs["sum"])
    assert r.friction_law == "sum" and "Ca^1/3" in r.n_label
    assert r.n == pytest.approx(float(s["n"]), abs=1e-3)
    assert ((r.timeseries.tau * r.time_unit - r.timeseries.t_minus_tp).abs() < 1e-12).all()


def test_fit_copes_with_a_sum_law(runs, synthetic_experiment, tmp_path):
    """A synthetic experiment made from the two-term run (v0 = 0.45 m/s): the fit picks
    that run over the n = 2/3 run, recovers v0 within 1 %, gives its prefactors at the
    fitted v0 instead of A, and draws the figure."""
    meas = synthetic_experiment(runs["sum"], v0=0.45)
    loaded = [load_run(runs["power"]), load_run(runs["sum"])]
    result = fit.fit(meas, loaded)
    paths = fit8.fit8(meas, [fit.run_curves(r) for r in loaded], result, tmp_path / "fit.png")
    best = next(f for f in result.runs if f.run == result.best)
    assert best.friction_law == "sum" and best.A is None
    assert best.v0 == pytest.approx(0.45, rel=0.01)
    # the prefactors A_k kappa^(n_k) put f = 2 gamma at the fitted v0: sum_k A_k Ca^n_k = 2
    ca = 0.0096 * best.v0 / 0.035
    assert sum(a * ca ** n for a, n in zip(best.prefactors, (1 / 3, 2 / 3))) == \
        pytest.approx(2.0, rel=1e-9)
    assert result.best_n_interpolated is None  # one single-power run: nothing to blend
    assert paths and all(p.exists() for p in paths)
    power = next(f for f in result.runs if f.friction_law == "power")
    assert power.A is not None and power.residual > 3 * best.residual
