"""The golden comparison itself (golden_record.py), on a copy of the sample run (no
Evolver): it passes the run it was made from, and fails what it should fail, in each
mode."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import golden_record as golden
import pytest

SAMPLE = Path(__file__).resolve().parents[1] / "analysis" / "data" / "sample_run"


@pytest.fixture()
def run(tmp_path) -> Path:
    d = tmp_path / "run"
    shutil.copytree(SAMPLE, d, ignore=shutil.ignore_patterns("snapshots"))
    return d


@pytest.fixture()
def evolver(tmp_path) -> Path:
    """A stand-in for the Evolver binary: only its hash is read."""
    p = tmp_path / "evolver"
    p.write_bytes(b"a build")
    return p


def edit_summary(run: Path, **changes) -> None:
    s = json.loads((run / "summary.json").read_text())
    (run / "summary.json").write_text(json.dumps({**s, **changes}))


def edit_column(run: Path, column: str, change) -> None:
    path = run / "timeseries.csv"
    header, rows = golden.read_table(path)
    i = header.index(column)
    for r in rows:
        if r[i]:
            r[i] = repr(change(float(r[i])))
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([header, *rows])


def test_a_run_matches_its_own_reference_bit_for_bit(run, evolver):
    ref = golden.record(run, "sample", evolver)
    assert json.loads(golden.dumps(ref)) == ref          # the file round-trips exactly
    v = golden.compare(ref, run, evolver)
    assert v.same_build and not v.failures and not v.notes


def test_wall_clock_is_never_compared(run, evolver):
    ref = golden.record(run, "sample", evolver)
    edit_column(run, "wall_s", lambda x: x + 100.0)
    edit_summary(run, wall_s=1e6, cpu_s=1e6)
    v = golden.compare(ref, run, evolver)
    assert not v.failures and not v.notes


def test_same_build_fails_a_change_above_1e_9_and_says_one_below(run, evolver):
    ref = golden.record(run, "sample", evolver)
    t_p = ref["summary"]["t_pinch"]
    edit_summary(run, t_pinch=t_p * (1 + 1e-8))
    v = golden.compare(ref, run, evolver)
    assert any(f.startswith("summary t_pinch") for f in v.failures)
    edit_summary(run, t_pinch=t_p * (1 + 1e-12))
    edit_column(run, "area_norm", lambda a: a * (1 + 1e-11))
    v = golden.compare(ref, run, evolver)
    assert not v.failures
    assert any("not bit-identical" in n for n in v.notes), v.notes


def test_same_build_counts_exactly(run, evolver):
    ref = golden.record(run, "sample", evolver)
    edit_summary(run, steps=ref["summary"]["steps"] + 1)
    assert golden.compare(ref, run, evolver).failures


def test_another_build_uses_the_stated_tolerances(run, evolver, tmp_path):
    ref = golden.record(run, "sample", evolver)
    other = tmp_path / "other"
    other.write_bytes(b"another build")
    t_p, steps = ref["summary"]["t_pinch"], ref["summary"]["steps"]
    edit_summary(run, t_pinch=t_p + 0.5 * golden.T_TOL, steps=round(steps * 1.02))
    edit_column(run, "neck_radius", lambda r: r + 0.5 * golden.LENGTH_TOL)
    v = golden.compare(ref, run, other)
    assert not v.same_build and not v.failures, v.failures
    assert any("evolver_sha256" in n for n in v.notes)
    edit_summary(run, t_pinch=t_p + 2 * golden.T_TOL)
    assert [f for f in golden.compare(ref, run, other).failures if "t_pinch" in f]
    edit_summary(run, t_pinch=t_p, status="stopped at t_max")
    assert [f for f in golden.compare(ref, run, other).failures if "status" in f]
    edit_summary(run, status=ref["summary"]["status"])
    edit_column(run, "neck_radius", lambda r: r + 2 * golden.LENGTH_TOL)
    assert [f for f in golden.compare(ref, run, other).failures if "neck_radius" in f]


def test_the_build_includes_the_numeric_stack(evolver):
    b = golden.build(evolver)
    assert set(b) == {"evolver_sha256", "python", "numpy", "numpy_simd", "scipy", "libc",
                      "machine"}
    assert golden.build_differences(b, {**b, "numpy": "0"}) == \
        [f"numpy: {b['numpy']!r} then, '0' now"]
