"""The cost benchmark's bookkeeping (orchestrate/studies/bench_cost.py), on made-up levels:
the targets it reports and the growth exponent it fits."""

import math

import pytest

from orchestrate.studies.bench_cost import (_markdown, _slope, python_split, scene_floors,
                                            sweep_law, targets)


def level(vertices, python, evolver, floor, sweep=1e-3, sweeps=1.0, rss=50.0):
    return {"edge": 0.04, "vertices": vertices, "steps": 100, "integrator": "ab2",
            "sweeps_per_step": sweeps, "relaxations_per_step": 1.0, "sweep_s": sweep,
            "floor_per_step_s": floor, "evolver_per_step_s": evolver,
            "python_per_step_s": python, "pipe_per_step_s": 0.0, "wall_per_step_s": 0.0,
            "cpu_per_step_s": python + evolver, "evolver_over_floor": evolver / floor,
            "outside_evolver_share": math.nan,
            "outside_evolver_share_cpu": python / (python + evolver),
            "evolver_rss_mb": rss, "python_rss_mb": 100.0}


def test_the_growth_exponent_is_the_log_log_slope_above_1000_vertices():
    rows = [level(300, 1e-3, 1e-3, 1e-3)] + [level(v, 0.0, 1e-6 * v ** 1.3, 1.0)
                                           for v in (1000, 4000, 16000)]
    for r in rows[1:]:
        r["cpu_per_step_s"] = r["evolver_per_step_s"]
    assert _slope(rows, "cpu_per_step_s") == pytest.approx(1.3)


def test_targets_are_met_only_when_every_level_meets_them():
    good = [level(300, 1e-4, 1.0, 0.8), level(1000, 1e-4, 1.0, 0.8),
            level(4000, 2e-4, 2.0, 1.5)]
    scenes = [{"scene": "hemicatenoid_n23_s5", "target_wall_s": 12.0, "cpu_s": 11.0,
               "steps": 1000, "sweeps": 1100, "evolver_cpu_s": 8.0, "python_cpu_s": 3.0,
               "wall_s": 30.0, "cpu_over_floor": 1.4, "floor_sum_s": 7.9,
               "floor_median_s": 7.5, "median_vertices": 1100.0}]
    got = {g["target"].split(" (")[0]: g for g in targets(good, scenes)}
    assert all(g["met"] for g in got.values() if g["met"] is not None)
    assert "Python per step <= 0.3 ms at 1000 vertices" in " ".join(got)
    bad = good + [level(16000, 0.5, 4.0, 2.0)]  # Python 11%, Evolver 2x its floor
    got = targets(bad, [])
    assert got[0]["met"] is False and got[0]["value"] == pytest.approx(0.5 / 4.5)
    ratio = next(g for g in got if g["target"].startswith("Python per step at 16000"))
    assert ratio["met"] is False and ratio["value"] == pytest.approx(0.5 / 1e-4)
    floor = next(g for g in got if g["target"].startswith("Evolver per step"))
    assert floor["met"] is False and floor["value"] == pytest.approx(2.0)
    assert "16000 vertices" in got[-1]["note"]
    table = _markdown(bad, scenes, got, python_split(bad))
    assert table.count("\n| 16000 |") == 1 and "| no |" in table


def test_python_splits_into_a_fixed_part_and_one_per_vertex():
    rows = [level(v, 2e-3 + 1.5e-6 * v, 1.0, 1.0) for v in (300, 1000, 4000, 20000)]
    fixed, per_vertex = python_split(rows)
    assert fixed == pytest.approx(2e-3) and per_vertex == pytest.approx(1.5e-6)


def test_a_scene_floor_sums_one_sweep_at_each_steps_vertex_count():
    rows = [level(v, 0.0, 1.0, 1.0, sweep=2e-6 * v ** 1.1) for v in (300, 1000, 4000)]
    law = sweep_law(rows)
    assert law == pytest.approx((2e-6, 1.1))
    scene = {"cpu_s": 1.0, "step_vertices": [1000, 1000, 2000],
             "step_relaxations": [1, 3, 1]}
    floors = scene_floors(scene, law)
    one = 2e-6 * 1000 ** 1.1
    assert floors["floor_sum_s"] == pytest.approx(4 * one + 2e-6 * 2000 ** 1.1)
    assert floors["floor_median_s"] == pytest.approx(5 * one)
    assert floors["cpu_over_floor"] == pytest.approx(1.0 / floors["floor_sum_s"])
