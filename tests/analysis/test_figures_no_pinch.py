"""The figures of a run that did not pinch (stopped by ``stop.t_max``, or below the fold)
and of a static solve: drawn on the time from the start and saying "no pinch", or
refused in one line that says what the directory holds. The runs are made from the
sample run (no Evolver); tests/evolver/test_committed_scenes.py draws a real one."""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from drawn import csv, pinch_line, sheet_axes, texts, xy

from analysis.__main__ import main
from analysis.figures import drawable, fig6, fig7, fig8, movie, sheet, table1

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture()
def unpinched_run(tmp_path, sample_run) -> Path:
    """The sample run cut 0.05 R/v0 before its pinch, as a run stopped by ``stop.t_max``
    (or below the fold, never pinching) records it: no t_p, ``t_minus_tp`` empty, three
    of its six snapshots."""
    d = tmp_path / "unpinched"
    shutil.copytree(sample_run, d)
    s = json.loads((d / "summary.json").read_text())
    cut = s["t_pinch"] - 0.05 * s["time_unit"]
    for name in ("timeseries.csv", "spb.csv", "snapshots.csv"):
        df = pd.read_csv(d / name)
        df = df[df["t"] < cut].assign(t_minus_tp=np.nan)
        if name == "timeseries.csv":
            df = df.assign(phase="collapse")
            last = df.iloc[-1]
        df.to_csv(d / name, index=False)
    kept = set(pd.read_csv(d / "snapshots.csv")["file"])
    for f in (d / "snapshots").iterdir():
        if f"snapshots/{f.name}" not in kept:
            f.unlink()
    (d / "summary.json").write_text(json.dumps({
        **s, "pinched": False, "t_pinch": None, "steps": int(last["step"]),
        "t_end": float(last["t"]), "cuts_after_pinch": 0,
        "status": f"stopped at t_max = {last['t']:.3g} R/v0 (no pinch)"}))
    return d


@pytest.fixture()
def static_run(tmp_path) -> Path:
    """A static solve's directory as ``orchestrate run`` writes it (summary of
    runs/catenoid_static.toml, from its golden reference)."""
    d = tmp_path / "static"
    d.mkdir()
    ref = json.loads((ROOT / "tests" / "golden" / "catenoid_static.json").read_text())
    (d / "summary.json").write_text(json.dumps({**ref["summary"], "format_version": 3,
                                                "relax_method": "hessian",
                                                "scene": "catenoid_static"}))
    return d


def test_fig6_of_a_run_that_did_not_pinch(unpinched_run, caplog):
    """Times from the start, evenly over the run's snapshots, each panel saying so."""
    with caplog.at_level(logging.WARNING):
        fig = fig6.figure([unpinched_run], times_ms=(-51.0, -16.0, -6.0))
    snaps = csv(unpinched_run, "snapshots.csv")
    assert [ax.get_title() for ax in fig.axes] == \
        [f"$t$ = {t * 76.9:.0f} ms" for t in snaps["tau"]]     # its three, first to last
    assert all(texts(ax) == ["(no pinch)"] for ax in fig.axes)
    assert "no pinch" in caplog.text


def test_fig7_of_a_run_that_did_not_pinch(unpinched_run):
    fig = fig7.figure([unpinched_run], ms_per_unit=76.9)
    ax, _, cax = fig.axes
    assert sum(len(ln.get_xdata()) > 2 for ln in ax.get_lines()) == 3   # every snapshot
    assert cax.get_ylabel() == "$t$ (ms), no pinch"
    lo, hi = cax.get_ylim()
    t = csv(unpinched_run, "snapshots.csv")["tau"] * 76.9
    assert (lo, hi) == pytest.approx((t.min(), t.max()))


def test_fig8_of_a_run_that_did_not_pinch(unpinched_run, caplog):
    with caplog.at_level(logging.WARNING):
        fig = fig8.figure([unpinched_run], xlim=None)
    assert fig.axes[1].get_lines()[0].get_label() == "$n$ = 2/3 (no pinch)"
    assert "no pinch" in caplog.text


def test_sheet_of_a_run_that_did_not_pinch(unpinched_run, tmp_path):
    """What used to crash (format None): drawn on the time from the start, no pinch line,
    "no pinch" in the title and where theta* would be."""
    fig = sheet.figure(unpinched_run)
    ax = sheet_axes(fig)
    ts = csv(unpinched_run)
    x, y = xy(ax["a"].get_lines()[0])
    np.testing.assert_array_equal(x, ts["t"].to_numpy())
    np.testing.assert_array_equal(y, ts["area_norm"].to_numpy())
    assert ax["a"].get_xlabel() == r"$t\,v_0/R$ (no pinch)"
    assert not any(pinch_line(ln) for ln in ax["a"].get_lines())
    assert "no pinch" in fig._suptitle.get_text()
    assert texts(ax["d"]) == ["no pinch: no Martini angle", "(d)"]
    assert not ax["d"].containers                                  # no theta* marked
    assert main(["sheet", "--runs", str(unpinched_run), "--out",
                 str(tmp_path / "s.png")]) == 0


def test_figures_refuse_a_static_solve_in_one_line(static_run, tmp_path, capsys):
    """A static solve has no time series: each collapse figure says so, with its result."""
    for name in ("sheet", "fig6", "fig7", "fig8", "table1", "movie"):
        assert main([name, "--runs", str(static_run), "--out", str(tmp_path / name)]) == 2  # bad input: not a run this figure draws
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "a static solve" in err, err
        assert "area 1.18373 (exact 1.18408)" in err and "lowest eigenvalue 1.31" in err
    with pytest.raises(drawable.NotDrawable, match="fixed frame.*fig5"):
        (static_run / "summary.json").write_text(json.dumps({"kind": "frame"}))
        drawable.collapse_run(static_run, "fig8")
    assert not list(tmp_path.glob("*.png"))


def test_movie_of_a_run_that_did_not_pinch(unpinched_run, tmp_path):
    """Every snapshot (times from the start), titled without a t_p."""
    from PIL import Image

    written = movie.movie([unpinched_run], tmp_path / "m.gif", dpi=40)
    assert Image.open(written[0]).n_frames == len(pd.read_csv(unpinched_run / "snapshots.csv"))


def test_table1_of_a_run_that_did_not_pinch(unpinched_run, sample_run, tmp_path):
    """A row saying "no pinch" (empty angle, clear false), beside a run that pinched."""
    s = json.loads((unpinched_run / "summary.json").read_text())
    (unpinched_run / "summary.json").write_text(json.dumps({**s, "n": "1/2"}))  # a row each
    csv_, md = table1.table1([unpinched_run, sample_run], tmp_path / "t.csv",
                             windows=("whole", "half"))
    df = pd.read_csv(csv_, dtype={"clear": str})
    assert df["clear"].tolist() == ["false", "true"]
    assert df["theta_star_deg"].isna().tolist() == [True, False]
    text = md.read_text()
    assert "| 1/2 | no pinch | - |" in text and "| 1/2 | no pinch | no pinch |" in text
