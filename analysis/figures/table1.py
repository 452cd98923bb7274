"""Table 1: the Martini-glass angle ``theta*`` and its error bar for each run (one per n).

Written as CSV (columns exactly ``COLUMNS``, rows sorted by n; ``theta_star_deg``,
``theta_star_err_deg`` and ``t_minus_tp`` empty and ``clear`` false when the run has
no local minimum, or did not pinch: "no pinch" in the Markdown) and as Markdown: the same with the frame chosen, its std, the depth
of the minimum, the band, and any note; then theta* for every window studied
(:data:`analysis.martini.WINDOWS`), so that the choice of the default can be checked.
Everything from :func:`analysis.martini.martini_angle`.

    python -m analysis table1 --runs runs/n12 runs/n23 runs/n1 runs/n43 \
        --out figs/table1.csv [--window whole --band 0.1 --windows whole half s0.3]
"""

from __future__ import annotations

import logging
import math
import warnings
from pathlib import Path
from typing import Sequence

import pandas as pd

from analysis import martini
from analysis.figures import drawable
from analysis.load import Run
from analysis.kernel.runformat import make_output_dir

log = logging.getLogger(__name__)

COLUMNS = ["n", "theta_star_deg", "theta_star_err_deg", "t_minus_tp", "clear", "window"]
NO_MINIMUM = "no local minimum"
NO_PINCH = "no pinch"


def _angle(run: Run, window: str, band: float, quiet: bool) -> martini.MartiniResult:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", martini.MartiniWarning)
        res = martini.martini_angle(run.spb, window=window, band=band)
    if not quiet:
        for w in caught:
            log.warning("%s: %s", run.name, w.message)
    return res


def _load(run_dirs: Sequence[Path | str]) -> list[Run]:
    runs = sorted((drawable.collapse_run(p, "table1") for p in run_dirs), key=lambda r: r.n)
    if not runs:
        raise ValueError("table1 needs at least one run directory")
    return runs


def martini_table(run_dirs: Sequence[Path | str], window: str = martini.WINDOW,
                  band: float = martini.BAND) -> pd.DataFrame:
    """One row per run, sorted by n: ``COLUMNS`` plus ``run, step, std_min_R, depth,
    band_spread_deg, theta_step_deg, band_frames, frames, notes``."""
    rows = []
    for run in _load(run_dirs):
        if not run.pinched:  # theta* is read near t_p: a row saying there is none
            log.warning("%s: %s: no Martini angle", run.name, drawable.no_pinch(run))
            rows.append({"n": run.n_label, "theta_star_deg": math.nan,
                         "theta_star_err_deg": math.nan, "t_minus_tp": math.nan,
                         "clear": False, "window": martini.parse_window(window).name,
                         "run": run.name, "step": None, "std_min_R": math.nan,
                         "depth": math.nan, "band_spread_deg": math.nan,
                         "theta_step_deg": math.nan, "band_frames": 0, "frames": 0,
                         "notes": drawable.no_pinch(run)})
            continue
        res = _angle(run, window, band, quiet=False)
        rows.append({"n": run.n_label, "theta_star_deg": res.theta_star_deg,
                     "theta_star_err_deg": res.err_deg, "t_minus_tp": res.tau,
                     "clear": res.clear, "window": res.window, "run": run.name,
                     "step": res.step, "std_min_R": res.std_min, "depth": res.depth,
                     "band_spread_deg": res.band_spread_deg,
                     "theta_step_deg": res.theta_step_deg,
                     "band_frames": int(res.frames["in_band"].sum()),
                     "frames": len(res.frames), "notes": "; ".join(res.notes)})
    return pd.DataFrame(rows)


def window_table(run_dirs: Sequence[Path | str], windows: Sequence[str] = martini.WINDOWS,
                 band: float = martini.BAND) -> pd.DataFrame:
    """One row per (run, window): ``n, window, theta_star_deg, theta_star_err_deg,
    t_minus_tp, clear, depth, fitted``, runs sorted by n, windows in the given order;
    ``fitted`` is false (and the rest NaN) when no contour has enough points in the
    window (a short window on a coarse mesh)."""
    rows = []
    for run in _load(run_dirs):
        for w in windows:
            if not run.pinched:
                rows.append({"n": run.n_label, "window": martini.parse_window(w).name,
                             "theta_star_deg": math.nan, "theta_star_err_deg": math.nan,
                             "t_minus_tp": math.nan, "clear": False, "depth": math.nan,
                             "fitted": False, "pinched": False})
                continue
            try:
                res = _angle(run, w, band, quiet=True)
            except ValueError as err:
                log.warning("%s: window %s: %s", run.name, w, err)
                rows.append({"n": run.n_label, "window": martini.parse_window(w).name,
                             "theta_star_deg": math.nan, "theta_star_err_deg": math.nan,
                             "t_minus_tp": math.nan, "clear": False, "depth": math.nan,
                             "fitted": False, "pinched": True})
                continue
            rows.append({"n": run.n_label, "window": res.window,
                         "theta_star_deg": res.theta_star_deg,
                         "theta_star_err_deg": res.err_deg, "t_minus_tp": res.tau,
                         "clear": res.clear, "depth": res.depth, "fitted": True,
                         "pinched": True})
    return pd.DataFrame(rows)


def _cell(theta: float, err: float, tau: float, fitted: bool = True,
          pinched: bool = True) -> str:
    if not pinched:
        return NO_PINCH
    if not fitted:
        return "too few points"
    if not math.isfinite(theta):
        return NO_MINIMUM
    return f"{theta:.2f} ± {err:.2f} at {tau:+.3f}"


def to_markdown(df: pd.DataFrame, window: str, band: float,
                per_window: pd.DataFrame | None = None) -> str:
    """The table as Markdown, with a caption stating the reading; ``per_window``
    (from :func:`window_table`) adds theta* for every window."""
    w = martini.parse_window(window)
    lines = [f"Table 1. Martini-glass angle theta* (deg) per friction exponent n: the "
             f"local minimum in time of the std of a straight-line fit to the SPB "
             f"contour ({w.label}), across a curvature inversion; error bar: max(spread of "
             f"theta over the frames within {band:.0%} of the minimum std, half the "
             "change of theta to a neighbouring frame).",
             "",
             "| n | theta* (deg) | error (deg) | t - t_p (R/v0) | min std (R) | depth "
             "| band frames | band spread / frame step (deg) | run | notes |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples():
        if not r.clear:
            lines.append(f"| {r.n} | {NO_MINIMUM if r.frames else NO_PINCH} | - | - | - | - | - | - | {r.run} | "
                         f"{r.notes or '-'} |")
            continue
        lines.append(f"| {r.n} | {r.theta_star_deg:.2f} | {r.theta_star_err_deg:.2f} | "
                     f"{r.t_minus_tp:+.3f} | {r.std_min_R:.2e} | {r.depth:.1f} | "
                     f"{r.band_frames}/{r.frames} | {r.band_spread_deg:.2f} / "
                     f"{r.theta_step_deg:.2f} | {r.run} | {r.notes or '-'} |")
    lines += ["", "depth: the lower of the std's peaks on either side of the minimum over "
              "the minimum (how pronounced it is); frames searched: t - t_p in "
              f"[{martini.SEARCH[0]:g}, {martini.SEARCH[1]:g}] R/v0."]
    if per_window is not None and not per_window.empty:
        names = list(dict.fromkeys(per_window["window"]))
        head = [martini.parse_window(n).label + (" (default)" if n == w.name else "")
                for n in names]
        lines += ["", "theta* (deg) ± error at t - t_p (R/v0), per contour window:", "",
                  "| n | " + " | ".join(head) + " |",
                  "|---|" + "---|" * len(names)]
        for n, rows in per_window.groupby("n", sort=False):
            by = {r.window: r for r in rows.itertuples()}
            lines.append(f"| {n} | " + " | ".join(
                _cell(by[k].theta_star_deg, by[k].theta_star_err_deg, by[k].t_minus_tp,
                      by[k].fitted, by[k].pinched)
                for k in names) + " |")
    return "\n".join(lines) + "\n"


def table1(run_dirs: Sequence[Path | str], out: Path | str, window: str = martini.WINDOW,
           band: float = martini.BAND,
           windows: Sequence[str] = martini.WINDOWS) -> list[Path]:
    """Write ``<out>.csv`` and ``<out>.md`` (``out``'s suffix replaced); return both paths."""
    out = Path(out)
    base = out.with_suffix("") if out.suffix.lower() in (".csv", ".md") else out
    csv, md = base.with_name(base.name + ".csv"), base.with_name(base.name + ".md")
    df = martini_table(run_dirs, window, band)
    per_window = window_table(run_dirs, windows, band) if windows else None
    make_output_dir(csv.parent)
    table = df[COLUMNS].assign(clear=df["clear"].map({True: "true", False: "false"}))
    table.to_csv(csv, index=False, float_format="%.4f")
    md.write_text(to_markdown(df, window, band, per_window), encoding="utf-8")
    log.info("wrote %s, %s", csv, md)
    return [csv, md]
