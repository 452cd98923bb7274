"""Fig 8: normalised area, neck radius and neck speed against ``t - t_p``, one curve per n.

Panels (shared time axis, ``R/v0`` or ms with ``ms_per_unit``):

(a) ``A / (pi R^2)`` of the whole hemicatenoid (solid, ``area_norm``) and of the
    surface of revolution of the SPB contour (dashed), recomputed from the contours of
    ``spb.csv`` with both halves in ``z`` in every phase
    (:func:`analysis.metrics.axisymmetric_area`); a disagreement with the recorded
    ``area_axisym_norm`` column is logged as a warning. Dotted: two half discs (1).
(b) ``r_n = zeta_n / a_c``; optional experimental overlay (:mod:`analysis.overlay`).
(c) neck speed ``d zeta_n/dt`` in ``v0`` by the local-polynomial derivative
    (:func:`analysis.metrics.neck_speed`); dotted: ``-v0``.

    python -m analysis fig8 --runs runs/n12 runs/n23 runs/n1 --out figs/fig8.png \
        [--experiment runs/data/example_experiment.csv --radius-mm 40 --viscosity 9.6]
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from analysis import metrics
from analysis.figures import style
from analysis.load import Run, load_run
from analysis.overlay import Experiment

log = logging.getLogger(__name__)

#: At most about this many experimental markers are drawn (every k-th sample).
MAX_MARKERS = 150


def axisym_area(run: Run, tolerance: float = 0.01) -> pd.DataFrame:
    """``tau, area_axisym`` from the run's contours, both halves in ``z`` in every phase.

    Logs a warning per phase where the recorded ``area_axisym_norm`` differs from it
    by more than ``tolerance`` (relative, median over the phase's contours).
    """
    area = metrics.axisymmetric_area_series(run.spb, mirrored=True)
    rec = area.merge(run.timeseries[["step", "phase", "area_axisym_norm"]], on="step")
    for phase, rows in rec.groupby("phase"):
        ratio = float(np.nanmedian(rows["area_axisym"] / rows["area_axisym_norm"]))
        if np.isfinite(ratio) and abs(ratio - 1) > tolerance:
            log.warning("%s: timeseries.csv area_axisym_norm in phase %s is %.3g times the "
                        "area of revolution of the spb.csv contours (both halves); "
                        "plotting the recomputed value", run.name, phase, 1 / ratio)
    return area


def _inside(x: np.ndarray, xlim: tuple[float, float] | None) -> np.ndarray:
    """Mask of the abscissae inside ``xlim`` (so that the y-limits follow the window)."""
    if xlim is None:
        return np.isfinite(x)
    pad = 0.02 * (xlim[1] - xlim[0])
    return (x >= xlim[0] - pad) & (x <= xlim[1] + pad)


def sort_by_n(runs: list[Run]) -> list[Run]:
    return sorted(runs, key=lambda r: r.n)


def fig8(run_dirs: Sequence[Path | str], out: Path | str, ms_per_unit: float | None = None,
         experiment: Experiment | None = None, xlim: tuple[float, float] | None = None,
         half_width: float = metrics.NECK_SPEED_HALF_WIDTH) -> list[Path]:
    """Draw the three panels for the runs (one per n); write PNG and PDF at ``out``.

    ``xlim`` is in the plotted unit (ms if ``ms_per_unit``, else R/v0); ``half_width``
    (R/v0) is the neck-speed window. The experiment, if given, is drawn on panel (b)
    against its own rescaled time ``tau = (t - t_p*) v0/R`` (v0 measured, see
    :mod:`analysis.overlay`), times ``ms_per_unit`` when the axis is in ms.
    """
    runs = sort_by_n([load_run(p) for p in run_dirs])
    if not runs:
        raise ValueError("fig8 needs at least one run directory")
    labels = [r.n_label for r in runs]
    if len(set(labels)) < len(labels):
        log.warning("several runs share an exponent n: %s", ", ".join(labels))
    scale, tlabel = style.time_axis(ms_per_unit)
    fig = style.figure(style.SINGLE, 5.4)
    with style.style():
        ax_a, ax_r, ax_v = fig.subplots(3, 1, sharex=True)
        for k, run in enumerate(runs):
            c = style.n_colour(run.n, k)
            lab = style.n_text(run.n_label)
            ts = run.timeseries
            x = ts["tau"].to_numpy() * scale
            m = _inside(x, xlim)
            speed = metrics.neck_speed(ts, half_width)
            ax_a.plot(x[m], ts["area_norm"].to_numpy()[m], color=c, label=lab)
            area = axisym_area(run)
            xa = area["tau"].to_numpy() * scale
            ma = _inside(xa, xlim)
            ax_a.plot(xa[ma], area["area_axisym"].to_numpy()[ma], color=c, ls="--", lw=1.0)
            ax_r.plot(x[m], metrics.neck_radius_rn(ts["neck_radius"].to_numpy())[m], color=c,
                      label=lab)
            ax_v.plot(x[m], speed[m], color=c, label=lab)
        if experiment is not None:
            xe = experiment.tau * scale
            me = _inside(xe, xlim)
            ax_r.plot(xe[me], experiment.r_n[me], "o", ms=2.5, mfc="none",
                      mec="k", mew=0.6, label=experiment.label, zorder=5,
                      markevery=max(1, int(me.sum()) // MAX_MARKERS))
        ax_a.axhline(1.0, color="0.5", ls=":", lw=0.8)
        ax_v.axhline(-1.0, color="0.5", ls=":", lw=0.8)
        for ax in (ax_a, ax_r, ax_v):
            ax.axvline(0.0, color="0.7", lw=0.6, zorder=0)
        ax_a.set_ylabel(r"$A/(\pi R^2)$")
        ax_r.set_ylabel(r"$r_n = \zeta_n/a_c$")
        ax_v.set_ylabel(r"$\mathrm{d}\zeta_n/\mathrm{d}t$ ($v_0$)")
        ax_v.set_xlabel(tlabel)
        ax_r.set_ylim(bottom=0)
        styles = [Line2D([], [], color="0.3", label="film"),
                  Line2D([], [], color="0.3", ls="--", lw=1.0, label="axisymmetric")]
        ax_a.legend(handles=styles, loc="lower left")
        ax_r.legend(loc="lower left")
        if xlim is not None:
            ax_v.set_xlim(*xlim)
        for ax, letter in zip((ax_a, ax_r, ax_v), "abc"):
            ax.text(0.985, 0.95, f"({letter})", transform=ax.transAxes, va="top",
                    ha="right", fontweight="bold",
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))
        fig.subplots_adjust(left=0.19, right=0.97, bottom=0.08, top=0.99, hspace=0.08)
        fig.align_ylabels([ax_a, ax_r, ax_v])
    return style.save(fig, out)
