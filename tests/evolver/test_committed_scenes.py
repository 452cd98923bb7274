"""Every committed scene's quick twin runs end to end, its run directory is read by the
analysis (the run-directory contract), and the quick figures are drawn from these fresh
runs: what CI promises (README, "Two commands")."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from analysis import load_run
from analysis.figures import fig6, fig7, fig8, sheet, table1

ROOT = Path(__file__).resolve().parents[2]
QUICK_SCENES = sorted(p.stem for p in (ROOT / "runs").glob("*_quick.toml"))
FIG8_QUICK = ["hemicatenoid_n1_s5_quick", "hemicatenoid_n23_s5_quick",
              "hemicatenoid_n12_s5_quick"]


def kind(name: str) -> str:
    with open(ROOT / "runs" / f"{name}.toml", "rb") as fh:
        data = tomllib.load(fh)
    return data.get("geometry", {}).get("kind", "catenoid") + \
        ("+plate" if "plate" in data else "")


@pytest.mark.parametrize("name", QUICK_SCENES)
def test_quick_twin_runs_and_is_read_by_the_analysis(quick_run, name, tmp_path):
    if kind(name).startswith("ring_rod"):  # its own columns (runformat.ROD_TIMESERIES_COLUMNS)
        from analysis.figures.rod import load_rod_run

        _, ts, _, _ = load_rod_run(quick_run(name))
        summary = json.loads((quick_run(name) / "summary.json").read_text())
        assert summary["status"].startswith(("ok", "stopped at t_max")), summary["status"]
        assert len(ts) > 1 and ts["step"].is_monotonic_increasing
        return
    if kind(name).startswith("hele_shaw"):  # its own columns (runformat.LAMELLA_*)
        from analysis.figures.lamella import load_lamella_run

        run = load_lamella_run(quick_run(name))
        assert run.summary["status"].startswith("ok"), run.summary["status"]
        assert len(run.timeseries) > 1 and run.timeseries["step"].is_monotonic_increasing
        return
    if kind(name).startswith("frame"):  # a static solve: summary and contour
        summary = json.loads((quick_run(name) / "summary.json").read_text())
        assert summary["status"] == "ok" and summary["kind"] == "frame", summary["status"]
        assert (quick_run(name) / "contour.csv").is_file()
        return
    run = load_run(quick_run(name))  # every file and column of analysis.kernel.runformat
    assert str(run.summary["status"]).startswith(("ok", "settled")), run.summary["status"]
    assert len(run.timeseries) > 1 and run.timeseries["step"].is_monotonic_increasing
    if kind(name) == "catenoid+plate":  # a hemicatenoid collapse: its summary sheet
        assert run.pinched
        out = sheet.sheet([run.path], tmp_path / "sheet.png", xlim=(-1, 0.5))
        assert all(Path(p).stat().st_size > 1000 for p in out)


def test_quick_figures_from_fresh_runs(quick_run, tmp_path):
    """`make figures-quick`, from runs made now: Fig 6, 7, 8 and Table 1."""
    runs = [quick_run(n) for n in FIG8_QUICK]
    written = []
    written += fig6.fig6([runs[1]], tmp_path / "fig6.png")
    written += fig7.fig7([runs[1]], tmp_path / "fig7.png", ms_per_unit=76.9)
    written += fig8.fig8(runs, tmp_path / "fig8.png", ms_per_unit=76.9)
    written += table1.table1(runs, tmp_path / "table1.csv")
    missing = [p for p in written if not (Path(p).is_file() and Path(p).stat().st_size > 0)]
    assert not missing, missing
