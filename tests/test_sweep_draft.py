"""A study's draft twin (orchestrate/sweep/draft.py, what `make smoke` runs): the same
plan on the quick twin of its base, each list cut to its first values, zip lists still
paired; a bad sweep is refused before anything is written."""

from __future__ import annotations

from pathlib import Path

import pytest

from orchestrate.sweep.draft import draft, main
from orchestrate.sweep.plan import SweepError, load_sweep, plan

ROOT = Path(__file__).resolve().parent.parent
STUDIES = sorted((ROOT / "runs" / "studies").glob("*/*.toml"))


@pytest.mark.parametrize("study", STUDIES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_every_study_has_a_draft_twin_on_quick_scenes(study, tmp_path):
    full = load_sweep(study)
    twin = load_sweep(draft(study, tmp_path / "draft.toml"))
    assert twin.name == f"{full.name}_draft" and twin.mode == full.mode
    quick = full.base if full.base.stem.endswith("_quick") else \
        full.base.with_name(full.base.stem + "_quick.toml")
    assert twin.base == quick.resolve() and twin.base.is_file()
    assert twin.set == full.set
    for key, values in full.vary.items():
        assert twin.vary[key] == values[:2]
    cases = plan(twin)
    assert 1 <= len(cases) <= 2 ** len(full.vary) and len(cases) <= len(plan(full))
    if full.mode == "zip":               # the i-th case of the twin is the i-th of the study
        assert [c.name for c in cases] == [c.name for c in plan(full)[:len(cases)]]


def test_a_bad_sweep_makes_no_draft(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "nowhere.toml"\n[vary]\n"time.dt" = [1e-3]\n')
    with pytest.raises(SweepError, match="base"):
        draft(bad, tmp_path / "d.toml")
    assert main([str(bad), str(tmp_path / "d.toml")]) == 2
    assert capsys.readouterr().err.startswith("error: ")
    assert not (tmp_path / "d.toml").exists()
