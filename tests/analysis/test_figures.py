"""The figures draw what the run recorded: their plotted data, axes, labels and colours are
read back from the matplotlib Figure and compared with the run's own CSV files
(drawn.py); tests/analysis/test_figures_no_pinch.py: runs without a pinch, static solves."""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from drawn import BLUE, csv, pinch_line, saved, sheet_axes, texts, xy

from analysis.__main__ import main
from analysis.figures import fig6, fig7, fig8, movie, sheet, style, table1
from analysis.figures.render3d import SPB
from analysis.overlay import load_experiment
from analysis.kernel.catenoid import A_C

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture()
def three_runs(tmp_path, sample_run) -> list[Path]:
    """The sample run relabelled n = 1, 1/2, 2/3 (same data: tests legend and order)."""
    out = []
    for n in ("1", "1/2", "2/3"):
        d = tmp_path / f"run_{n.replace('/', '')}"
        shutil.copytree(sample_run, d)
        s = json.loads((d / "summary.json").read_text())
        (d / "summary.json").write_text(json.dumps({**s, "n": n}))
        out.append(d)
    return out


def test_fig6_draws_the_snapshots_nearest_the_times_with_the_runs_spb(sample_run, tmp_path):
    """One panel per requested time, titled with it; the snapshot drawn is the one of
    snapshots.csv nearest in time, its time under the panel; the SPB drawn (four mirror
    images) is the run's recorded contour of that step (spb.csv)."""
    times = (-51.0, -6.0, 10.0)
    fig = fig6.figure([sample_run], times_ms=times, ms_per_unit=76.9)
    assert len(fig.axes) == 3
    snaps, spb = csv(sample_run, "snapshots.csv"), csv(sample_run, "spb.csv")
    for ax, want in zip(fig.axes, times):
        assert ax.get_title() == f"$t - t_p$ = {style.signed(want)} ms"
        row = snaps.loc[(snaps["tau"] - want / 76.9).abs().idxmin()]
        assert texts(ax) == [f"(snapshot at {style.signed(row['tau'] * 76.9, '.1f')} ms)"]
        lines = [ln for ln in ax.get_lines() if ln.get_color() == SPB]
        assert len(lines) == 4
        x, y, z = (np.asarray(c) for c in lines[0].get_data_3d())
        rec = spb[spb["step"] == row["step"]].sort_values("z", ascending=False)
        np.testing.assert_allclose(np.abs(x), rec["zeta"], atol=1e-9)
        np.testing.assert_allclose(np.abs(z), rec["z"], atol=1e-9)
        assert np.allclose(y, 0.004)                         # on the plate face t/2
    saved(fig6.fig6([sample_run], tmp_path / "fig6.png", times_ms=(-6.0, 10.0)))


def test_fig6_looks_along_the_plate_normal_and_draws_the_spb(sample_run):
    """Default view: the experiment's camera (elevation 0, azimuth 90: from +y towards
    the plate, orthographic); the SPB's four mirror images drawn on top of the film."""
    import inspect

    from matplotlib.figure import Figure

    from analysis import geometry
    from analysis.figures import render3d
    from analysis.load import load_run

    assert inspect.signature(fig6.fig6).parameters["view"].default == render3d.PLATE_NORMAL
    run = load_run(sample_run)
    snap = run.snapshot(int(run.snapshots["step"].iloc[0]))
    ax = Figure().add_subplot(projection="3d")
    render3d.draw(ax, snap, view=render3d.PLATE_NORMAL)
    assert (ax.elev, ax.azim) == (0.0, 90.0)
    assert ax._focal_length == np.inf                   # mplot3d's mark of "ortho"
    spb = [ln for ln in ax.get_lines() if ln.get_color() == render3d.SPB]
    assert len(spb) == 4
    lines = geometry.spb(snap)
    half = snap.parameters["thick"] / 2
    for line in lines:
        assert np.allclose(line[:, 1], half)                       # on the plate face
        assert abs(line[0, 2]) == pytest.approx(snap.parameters["zring"])  # from the ring
    assert np.all(np.diff(lines[0][:, 2]) < 0)          # ordered from the ring to the neck


def test_fig6_picks_nearest_snapshots(sample_run):
    from analysis.load import load_run

    picked = fig6.pick(load_run(sample_run), fig6.TIMES_MS, 76.9)
    assert [p[0] for p in picked] == list(fig6.TIMES_MS)
    assert all(abs(want - got) < 5.0 for want, _, got in picked)


def test_fig7_sections_end_where_the_runs_spb_meets_z_0(sample_run, tmp_path):
    """One curve per snapshot before the pinch (three in the sample), from -zeta_n to
    +zeta_n with zeta_n the recorded SPB's foot on z = 0 (spb.csv); scaled, each spans
    -1..1 and starts on the plate face; the plate drawn as its thickness (scene.toml)."""
    fig = fig7.figure([sample_run], ms_per_unit=76.9)
    ax, ax_s, cax = fig.axes
    spb = csv(sample_run, "spb.csv")
    before = csv(sample_run, "snapshots.csv").query("tau < 0")
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert len(curves) == len(before) == 3
    for ln, step in zip(curves, before.sort_values("tau")["step"]):
        x, y = xy(ln)
        foot = spb[spb["step"] == step].sort_values("z").iloc[0]
        assert foot["z"] == pytest.approx(0.0, abs=1e-12)
        assert x.max() == pytest.approx(foot["zeta"], abs=1e-9)
        assert x.min() == pytest.approx(-foot["zeta"], abs=1e-9)
        assert y[0] == pytest.approx(0.004, abs=1e-9)
    scaled = [xy(ln) for ln in ax_s.get_lines() if len(ln.get_xdata()) > 2]
    assert all(x.max() == pytest.approx(1.0) and y[0] == pytest.approx(0.0, abs=1e-9)
               for x, y in scaled)
    band = ax.patches[0]                                  # axhspan(-t/2, t/2), t = 0.008
    assert (band.get_y(), band.get_y() + band.get_height()) == pytest.approx((-0.004, 0.004))
    colours = [ln.get_color() for ln in curves]                 # early blue, late red
    assert colours[0][2] > colours[0][0] and colours[-1][0] > colours[-1][2]
    assert cax.get_ylabel() == "$t_p - t$ (ms)"
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x/R$", "$y/R$")
    saved(fig7.fig7([sample_run], tmp_path / "fig7", ms_per_unit=76.9))


def test_fig7_spaces_sections_in_log_time():
    """From the start to the last snapshot before the pinch, both kept, evenly in
    log(t_p - t): the early, nearly circular arch and the late flat one both appear."""
    from types import SimpleNamespace

    tau = -np.geomspace(6.3, 0.004, 400)
    run = SimpleNamespace(snapshots=pd.DataFrame({"step": np.arange(400), "tau": tau}),
                          path=Path("fake"))
    chosen = fig7.select(run, since=None, count=6)
    before = -np.array([t for _, t in chosen])
    assert len(chosen) == 6 and before[0] == -tau[0] and before[-1] == -tau[-1]
    ratios = before[:-1] / before[1:]
    np.testing.assert_allclose(ratios, ratios.mean(), rtol=0.02)  # the grid's resolution
    linear = -np.array([t for _, t in fig7.select(run, since=None, count=6,
                                                    spacing="linear")])
    assert np.sum(linear < 0.1) <= 1 < np.sum(before < 0.1)     # linear misses the end


def test_fig8_draws_the_recorded_area_and_neck(sample_run, tmp_path):
    """Panel (a) the area_norm and area_axisym_norm columns, (b) neck_radius / a_c, on
    the run's own time in ms (76.9 ms per R/v0) from its origin, inside the window."""
    fig = fig8.figure([sample_run], xlim=None)
    ax_a, ax_r, _ = fig.axes
    ts = csv(sample_run)
    film, axisym = [ln for ln in ax_a.get_lines() if len(ln.get_xdata()) > 2]
    for ln, col in ((film, "area_norm"), (axisym, "area_axisym_norm")):
        x, y = xy(ln)
        np.testing.assert_allclose(y, ts[col], rtol=0, atol=0)
        np.testing.assert_allclose(np.diff(x), np.diff(ts["tau"]) * 76.9, rtol=1e-12)
    assert (film.get_linestyle(), axisym.get_linestyle()) == ("-", "--")
    assert film.get_color() == BLUE and film.get_label() == "$n$ = 2/3"
    x, y = xy(ax_r.get_lines()[0])
    np.testing.assert_allclose(y, ts["neck_radius"] / A_C, rtol=1e-15)
    assert ax_r.get_ylabel() == r"$r_n = \zeta_n/a_c$"
    exp = load_experiment(ROOT / "runs" / "data" / "example_experiment.csv", 40.0, 9.6)
    saved(fig8.fig8([sample_run], tmp_path / "fig8.png", experiment=exp))


@pytest.fixture()
def experiment_with_area(tmp_path):
    """The example experiment with an ``area_norm`` column (a made-up ramp, also on
    rows after the pinch, where the radius is empty)."""
    src = ROOT / "runs" / "data" / "example_experiment.csv"
    df = pd.read_csv(src, comment="#")
    df["area_norm"] = np.linspace(1.2, 1.1, len(df))
    after = pd.DataFrame({"t_ms": df["t_ms"].iloc[-1] + np.arange(1.0, 11.0),
                          "neck_radius_mm": np.nan, "area_norm": np.linspace(1.09, 1.0, 10)})
    p = tmp_path / "with_area.csv"
    pd.concat([df, after]).to_csv(p, index=False)
    return load_experiment(p, 40.0, 9.6)


def test_fig8_in_the_papers_conventions(three_runs, experiment_with_area):
    """Colours (n = 1 black, 2/3 blue, 1/2 red), ms over -300..+50, the critical area
    marked, the experiment in all three panels."""
    from analysis.kernel.catenoid import AREA_C

    fig = fig8.figure(three_runs, experiment=experiment_with_area)
    ax_a, ax_r, ax_v = fig.axes
    colours = {ln.get_label(): ln.get_color() for ln in ax_r.get_lines()}
    assert colours["$n$ = 1"] == "#000000" and colours["$n$ = 2/3"] == "#1f4fd1"
    assert colours["$n$ = 1/2"] == "#d62728"
    assert ax_v.get_xlim() == (-300.0, 50.0) and "ms" in ax_v.get_xlabel()
    assert any(np.allclose(ln.get_ydata(), AREA_C) for ln in ax_a.get_lines())
    for ax in (ax_a, ax_r, ax_v):
        assert sum(ln.get_marker() == "o" for ln in ax.get_lines()) == 1, ax
    area = next(ln for ln in ax_a.get_lines() if ln.get_marker() == "o")
    assert np.asarray(area.get_xdata()).max() > 0             # the area after the pinch too


def test_fig8_time_matched_at_the_largest_rate(three_runs, experiment_with_area):
    """Every curve's largest contraction rate at t = 0: the simulations' and the
    experiment's (on one time scale: its times as measured, in ms)."""
    exp = experiment_with_area
    ax_v = fig8.figure(three_runs, experiment=exp, xlim=None).axes[2]
    for ln in ax_v.get_lines():
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        if len(x) < 10:
            continue                                           # reference lines
        assert x[np.nanargmin(y)] == pytest.approx(0.0, abs=1e-9), ln.get_label()
    marks = next(ln for ln in ax_v.get_lines() if ln.get_marker() == "o")
    np.testing.assert_allclose(np.diff(marks.get_xdata()), np.diff(exp.t_ms))  # ms as measured
    pinch = fig8.figure(three_runs, align="pinch", xlim=None).axes[2]
    x = np.asarray(pinch.get_lines()[0].get_xdata())
    assert x.max() > 0 and "t_p" in pinch.get_xlabel()


def test_fig8_warns_when_the_experiments_time_scale_differs(three_runs, caplog):
    exp = load_experiment(ROOT / "runs" / "data" / "example_experiment.csv", 40.0, 9.6)
    with caplog.at_level(logging.WARNING):
        fig8.figure(three_runs, experiment=exp)                   # its own R/v0: 85 ms
    assert "its own R/v0" in caplog.text and "76.9 ms" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        fig8.figure(three_runs, experiment=exp, ms_per_unit=exp.ms_per_unit)
    assert "its own R/v0" not in caplog.text


def test_thumbnail(tmp_path):
    from PIL import Image

    from analysis.figures import thumbnail

    w, h = 1500, 700
    big = tmp_path / "big.png"
    Image.new("RGB", (w, h), (200, 30, 30)).save(big)
    small = thumbnail.thumbnail(big, tmp_path / "g" / "f7.png", width=500)
    assert Image.open(small).size == (500, round(h * 500 / w))
    same = thumbnail.thumbnail(small, tmp_path / "g" / "again.png", width=800)
    assert Image.open(same).size == Image.open(small).size
    with pytest.raises(ValueError, match="cannot read the image"):
        thumbnail.thumbnail(tmp_path / "g", tmp_path / "x.png")


def test_table1_columns_and_order(three_runs, tmp_path):
    csv, md = table1.table1(three_runs, tmp_path / "table1.csv")
    df = pd.read_csv(csv, dtype={"n": str, "clear": str})
    assert list(df.columns) == ["n", "theta_star_deg", "theta_star_err_deg", "t_minus_tp",
                                "clear", "window"]
    assert df["n"].tolist() == ["1/2", "2/3", "1"]
    assert np.all(np.isfinite(df["theta_star_deg"])) and np.all(df["theta_star_err_deg"] >= 0)
    assert df["clear"].tolist() == ["true"] * 3 and set(df["window"]) == {"whole"}
    # header + three rows, twice (the table and theta* per window)
    assert md.read_text().count("\n| ") == 8


def test_sheet_draws_every_recorded_curve(sample_run, tmp_path):
    """Each panel against t - t_p, its curves the timeseries.csv columns, in the run's
    colour; the title from summary.json; theta* marked."""
    fig = sheet.figure(sample_run)
    ax = sheet_axes(fig)
    ts, s = csv(sample_run), json.loads((sample_run / "summary.json").read_text())
    checks = {"a": [("area_norm", BLUE), ("area_axisym_norm", BLUE)],
              "f": [("cos_psi_max", "#b8293d"), ("cos_psi_min", "#1b6ac9")],
              "i": [("vertices", "k"), ("facets", "0.55")],
              "d": [("theta_ring_deg", BLUE)]}
    for key, cols in checks.items():
        curves = [ln for ln in ax[key].get_lines() if len(ln.get_xdata()) == len(ts)]
        for ln, (col, colour) in zip(curves, cols):
            x, y = xy(ln)
            np.testing.assert_array_equal(x, ts["tau"].to_numpy())
            np.testing.assert_array_equal(y, ts[col].to_numpy(float))
            assert ln.get_color() == colour, (key, col)
    x, y = xy(ax["b"].get_lines()[0])
    np.testing.assert_allclose(y, ts["neck_radius"] / A_C, rtol=1e-15)
    for key, a in ax.items():
        if key != "g":
            assert a.get_xlabel() == r"$(t - t_p)\,v_0/R$"
            assert any(pinch_line(ln) for ln in a.get_lines())
    assert ax["a"].get_ylabel() == r"$A/(\pi R^2)$"
    title = fig._suptitle.get_text()
    assert f"$t_p$ = {s['t_pinch']:.4g}" in title and f"{s['steps']} steps" in title
    assert f"status {s['status']}" in title
    assert any("theta^*" in ln.get_label() for ln in ax["d"].containers)  # marked
    saved(sheet.sheet([sample_run], tmp_path / "sheet.png", xlim=(-1, 0.5)))


def test_movie_gif_and_mp4(sample_run, tmp_path):
    """The MP4 needs no system ffmpeg: imageio-ffmpeg ships one. Both files hold the
    frames asked for."""
    import imageio_ffmpeg
    from PIL import Image

    written = movie.movie([sample_run], tmp_path / "m.gif", max_frames=3, dpi=60)
    assert written == [tmp_path / "m.gif", tmp_path / "m.mp4"]
    assert Image.open(written[0]).n_frames == 3
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(written[1]))
    assert frames == 3


def test_movie_mp4_skip_without_ffmpeg(sample_run, tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(movie, "ffmpeg_executable", lambda: None)
    with caplog.at_level(logging.WARNING):
        written = movie.movie([sample_run], tmp_path / "m.gif", max_frames=2, dpi=60)
    assert written == [tmp_path / "m.gif"] and written[0].stat().st_size > 5000
    assert "MP4 skipped" in caplog.text
    from PIL import Image

    assert Image.open(written[0]).n_frames == 2


def test_cli(sample_run, tmp_path, capsys):
    out = tmp_path / "cli" / "fig7.png"
    assert main(["fig7", "--runs", str(sample_run), "--out", str(out), "--count", "3"]) == 0
    saved([out, out.with_suffix(".pdf")])
    assert str(out) in capsys.readouterr().out
    assert main(["table1", "--runs", str(sample_run), "--out", str(tmp_path / "t")]) == 0
    assert (tmp_path / "t.csv").is_file() and (tmp_path / "t.md").is_file()
    assert main(["martini", "--runs", str(sample_run), "--windows", "whole", "s0.3"]) == 0
    out = capsys.readouterr().out
    assert "2/3\twhole\t" in out and "2/3\ts0.3\t" in out
    assert main(["table1", "--runs", str(sample_run), "--out", str(tmp_path / "t"),
                 "--window", "quarter"]) == 2  # bad input
    assert "unknown contour window 'quarter'" in capsys.readouterr().err


def test_cli_reports_errors_in_one_line(tmp_path, capsys):
    assert main(["fig8", "--runs", str(tmp_path / "missing"), "--out", str(tmp_path / "x")]) == 2  # bad input
    err = capsys.readouterr().err
    assert err.startswith("error: RunError:") and "missing" in err and err.count("\n") == 1


def test_one_style_sheet_for_every_figure(tmp_path):
    """The style sheet is a file matplotlib itself loads (as a notebook would), and the
    figures' style context applies exactly its settings."""
    import matplotlib
    import matplotlib.style

    from analysis.figures import style

    sheet_rc = matplotlib.rc_params_from_file(style.STYLE_FILE, use_default_template=False)
    assert "font.size" in sheet_rc and "axes.prop_cycle" in sheet_rc
    with matplotlib.style.context(style.STYLE_FILE):
        direct = {k: matplotlib.rcParams[k] for k in sheet_rc}
    with style.style():
        ours = {k: matplotlib.rcParams[k] for k in sheet_rc}
    assert ours == direct == dict(sheet_rc)
    from fractions import Fraction

    assert style.n_colour(Fraction(2, 3)) == sheet_rc["axes.prop_cycle"].by_key()["color"][1]


@pytest.mark.evolver
def test_fig8_and_table1_on_fresh_quick_runs(quick_runs, tmp_path):
    """Fresh draft runs of n = 1, 2/3, 1/2 (shared with test_martini_runs): every
    neck speed reaches -v0 (within 10 %: the last recorded rate before the cut at
    zeta_n = 0.02 R) at its own t = 0, and the figure writes."""
    dirs = [quick_runs(n) for n in ("1", "2/3", "1/2")]
    ax_v = fig8.figure(dirs).axes[2]
    curves = [ln for ln in ax_v.get_lines() if ln.get_label().startswith("$n$")]
    assert len(curves) == 3
    for ln in curves:
        x, y = np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)
        assert x[np.nanargmin(y)] == pytest.approx(0.0, abs=1e-9)
        assert np.nanmin(y) == pytest.approx(-1.0, abs=0.1), ln.get_label()
    saved(fig8.fig8(dirs, tmp_path / "fig8.png"))
