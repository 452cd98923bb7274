"""Every committed scene's quick twin runs end to end, its run directory is read by the
analysis (the run-directory contract), and the quick figures drawn from these fresh runs
show what the runs recorded (their curves read back from the figures against the runs'
CSV files): what CI promises (README, "Two commands")."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import load_run
from analysis.figures import fig5, fig6, fig7, fig8, rod, sheet, style, table1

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
        fig = sheet.figure(run.path, xlim=(-1, 0.5))
        ts = pd.read_csv(run.path / "timeseries.csv")
        x, y = (np.asarray(v, float) for v in fig.axes[0].get_lines()[0].get_data())
        np.testing.assert_array_equal(y, ts["area_norm"])          # panel (a): the area
        np.testing.assert_allclose(x, ts["t_minus_tp"] / run.summary["time_unit"])
        assert f"$t_p$ = {run.summary['t_pinch']:.4g}" in fig._suptitle.get_text()
        written = sheet.sheet([run.path], tmp_path / "sheet.png", xlim=(-1, 0.5))
        assert [p.read_bytes()[:4] for p in written] == [b"\x89PNG", b"%PDF"]


def test_quick_figures_from_fresh_runs(quick_run, tmp_path):
    """`make figures-quick`, from runs made now: Fig 6, 7, 8 and Table 1 show these runs."""
    runs = [quick_run(n) for n in FIG8_QUICK]
    snaps = pd.read_csv(runs[1] / "snapshots.csv")
    f6 = fig6.figure([runs[1]])
    assert [ax.get_title() for ax in f6.axes] == \
        [f"$t - t_p$ = {style.signed(t)} ms" for t in (-51, -16, -6, 0, 10, 35)]
    assert len(f6.axes) == 6 and len(snaps) >= 6
    f7 = fig7.figure([runs[1]], ms_per_unit=76.9)
    sections = [ln for ln in f7.axes[0].get_lines() if len(ln.get_xdata()) > 2]
    assert 6 <= len(sections) <= 12           # at most 12, spread in log time, some merge
    start = pd.read_csv(runs[1] / "timeseries.csv").iloc[0]     # the first: the start's
    assert np.max(sections[0].get_xdata()) == pytest.approx(start["neck_radius"], abs=1e-9)
    f8 = fig8.figure(runs, ms_per_unit=76.9)
    colours = {ln.get_label(): ln.get_color() for ln in f8.axes[1].get_lines()
               if ln.get_label().startswith("$n$")}
    assert colours == {"$n$ = 1/2": "#d62728", "$n$ = 2/3": "#1f4fd1", "$n$ = 1": "#000000"}
    csv_, _ = table1.table1(runs, tmp_path / "table1.csv")
    assert pd.read_csv(csv_, dtype={"n": str})["n"].tolist() == ["1/2", "2/3", "1"]
    written = fig6.fig6([runs[1]], tmp_path / "fig6.png") + \
        fig8.fig8(runs, tmp_path / "fig8.png", ms_per_unit=76.9)
    assert [p.read_bytes()[:4] for p in written] == [b"\x89PNG", b"%PDF"] * 2


def test_fig5_draws_each_frames_contact_angle(quick_run):
    """Fig 5 from the three quick frames: Psi along each contour is contour.csv's."""
    names = ["frame_n23_51ms_quick", "frame_n23_16ms_quick", "frame_n23_6ms_quick"]
    dirs = [quick_run(n) for n in names]
    fig = fig5.figure(dirs)
    psi_ax = fig.axes[0]
    solid = [ln for ln in psi_ax.get_lines() if ln.get_linestyle() == "-"
             and len(ln.get_xdata()) > 2]
    assert len(solid) == 3
    for ln, d in zip(solid, dirs):
        c = pd.read_csv(d / "contour.csv").query("on_ring == 0")
        s = json.loads((d / "summary.json").read_text())
        np.testing.assert_array_equal(ln.get_xdata(), c["z"])
        np.testing.assert_allclose(ln.get_ydata(), np.degrees(np.arccos(c["cos_psi"])),
                                   rtol=1e-12)
        assert ln.get_label() == f"t - t_p = {s['run_t_minus_tp'] * 76.9:.0f} ms"
    titles = [ax.get_title() for ax in fig.axes[1:]]
    for t, d in zip(titles, dirs):
        s = json.loads((d / "summary.json").read_text())
        assert f"area {s['area_norm']:.4f}" in t and f"{s['lowest_eigenvalue']:.3g}" in t


def test_rod_figure_draws_each_climb_and_its_exact_reference(quick_run):
    names = ["rod_n12_quick", "rod_n23_quick", "rod_n1_quick"]
    dirs = [quick_run(n) for n in names]
    ax_s = rod.figure(dirs).axes[0]
    climbs = [ln for ln in ax_s.get_lines() if ln.get_label().startswith("n = ")]
    exact = [ln for ln in ax_s.get_lines() if ln.get_linestyle() == "--"]
    assert [ln.get_label() for ln in climbs] == ["n = 1/2", "n = 2/3", "n = 1"]
    for ln, ref_ln, d in zip(climbs, exact, dirs):
        ts, ref = pd.read_csv(d / "timeseries.csv"), pd.read_csv(d / "reference.csv")
        np.testing.assert_array_equal(ln.get_xdata(), ts["t"])
        np.testing.assert_array_equal(ln.get_ydata(), ts["s_mean"])
        np.testing.assert_array_equal(ref_ln.get_ydata(), ref["s"])
    assert ax_s.get_ylabel() == "SPB height s / R"


def test_every_collapse_figure_of_a_run_below_the_fold(run_scene, quick_run, tmp_path, capsys):
    """The first experiment a newcomer tries: a stretch of 1 % (d = 0.6565 R, below the
    fold 0.6627 R) never pinches. Every figure command draws it (its sheet used to crash
    formatting the missing t_p) and says "no pinch"; a static solve is refused in one
    line that gives its result."""
    from analysis.__main__ import main
    from orchestrate.scene import scene_variant

    scene = scene_variant(ROOT / "runs" / "hemicatenoid_n23_s5_quick.toml",
                          {"stretch": {"factor": 0.01}, "stop": {"t_max": 2.0}},
                          "below_the_fold", tmp_path / "below_the_fold.toml")
    run = run_scene(scene, tmp_path / "run")
    s = json.loads((run / "summary.json").read_text())
    assert not s["pinched"] and s["status"].startswith("stopped at t_max"), s["status"]
    for name in ("sheet", "fig6", "fig7", "fig8", "table1", "movie"):
        out = tmp_path / "figs" / name
        extra = ["--max-frames", "4"] if name == "movie" else []
        assert main([name, "--runs", str(run), "--out", str(out), *extra]) == 0, name
    assert "| 2/3 | no pinch |" in (tmp_path / "figs" / "table1.md").read_text()
    capsys.readouterr()
    assert main(["sheet", "--runs", str(quick_run("catenoid_static")), "--out",
                 str(tmp_path / "static")]) == 2  # bad input: not a run it draws
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a static solve" in err and "lowest eigenvalue" in err
