"""Fig 8: normalised area, neck radius and neck speed against time, one curve per n.

In the paper's conventions: n = 1 black, 2/3 blue, 1/2 red; time in ms by default
(``ms_per_unit`` = R/v0 = 76.9 ms, the experiments with eta = 9.6 mPa s) over
``XLIM_MS``; every curve's time measured from its own instant of largest contraction
rate ``-d zeta_n/dt`` (``align="max_rate"``, as in the paper's caption; ``"pinch"``:
from the pinch ``t_p``, ``t - t_p``). Panels share that one time axis:

(a) ``A / (pi R^2)`` of the whole hemicatenoid (solid, ``area_norm``) and of the
    surface of revolution of the SPB contour (dashed, both halves in ``z``, the
    recorded ``area_axisym_norm``). Dotted: the critical catenoid's
    area ``A_c`` and two half discs (1).
(b) ``r_n = zeta_n / a_c``.
(c) neck speed ``d zeta_n/dt`` in ``v0`` by the local-polynomial derivative
    (:func:`analysis.metrics.neck_speed`); dotted: ``-v0``.

The experiment (:mod:`analysis.overlay`), if given, is drawn in all three panels
(area if its file has one) on the same time scale: its times in ms as measured, from
its own instant of largest rate; its speed in the ``v0`` of that scale
(``R / ms_per_unit``). A warning is logged when its own ``R/v0`` (from its largest
speed) differs from ``ms_per_unit`` by more than ``SCALE_TOLERANCE``.

    python -m analysis fig8 --runs runs/n12 runs/n23 runs/n1 --out figs/fig8.png \
        [--experiment runs/data/example_experiment.csv --radius-mm 40 --viscosity 9.6]
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis import metrics
from analysis.figures import drawable, style
from analysis.load import Run
from analysis.overlay import Experiment
from analysis.kernel.catenoid import AREA_C
from analysis.units import MS_PER_UNIT_EXPERIMENT

log = logging.getLogger(__name__)

#: At most about this many experimental markers are drawn (every k-th sample).
MAX_MARKERS = 150
#: Default time window, ms.
XLIM_MS = (-300.0, 50.0)
#: Relative difference between the experiment's own R/v0 and the time scale used
#: beyond which a warning is logged (its v0 estimate alone scatters by ~8 %,
#: tests/analysis/test_overlay.py).
SCALE_TOLERANCE = 0.10


def axisym_area(run: Run) -> pd.DataFrame:
    """``tau, area_axisym``: the surface of revolution of the SPB contour over ``pi R^2``,
    both halves in ``z``, as the run recorded it (``area_axisym_norm``) at every step."""
    ts = run.timeseries
    return pd.DataFrame({"tau": ts["tau"], "area_axisym": ts["area_axisym_norm"]})


def _inside(x: np.ndarray, xlim: tuple[float, float] | None) -> np.ndarray:
    """Mask of the abscissae inside ``xlim`` (so that the y-limits follow the window)."""
    if xlim is None:
        return np.isfinite(x)
    pad = 0.02 * (xlim[1] - xlim[0])
    return (x >= xlim[0] - pad) & (x <= xlim[1] + pad)


def sort_by_n(runs: list[Run]) -> list[Run]:
    return sorted(runs, key=lambda r: r.n)


def time_origin(run: Run, align: str, half_width: float) -> float:
    """The run's time origin in ``tau`` (R/v0): 0 (the pinch) or its largest rate."""
    if align == "pinch":
        return 0.0
    if align == "max_rate":
        return metrics.max_rate(run.timeseries, half_width)[0]
    raise ValueError(f"align must be 'max_rate' or 'pinch', got {align!r}")


def experiment_time_ms(exp: Experiment, align: str) -> tuple[np.ndarray, float]:
    """The experiment's sample times (ms) from its origin, and that origin (ms)."""
    origin = exp.t_max_rate_ms if align == "max_rate" else exp.t_pinch_ms
    return exp.t_ms - origin, origin


def fig8(run_dirs: Sequence[Path | str], out: Path | str, **options) -> list[Path]:
    """Draw the three panels for the runs (one per n, :func:`figure`); write PNG and
    PDF at ``out``."""
    return style.save(figure(run_dirs, **options), out)


def figure(run_dirs: Sequence[Path | str], ms_per_unit: float = MS_PER_UNIT_EXPERIMENT,
           unit: str = "ms", experiment: Experiment | None = None,
           xlim: tuple[float, float] | None | str = "default", align: str = "max_rate",
           half_width: float = metrics.NECK_SPEED_HALF_WIDTH) -> Figure:
    """The figure: axes (a) area, (b) r_n, (c) neck speed, in that order.

    ``ms_per_unit``: R/v0 in ms, the one time scale of simulations and experiment;
    ``unit``: ``"ms"`` or ``"R/v0"`` on the axis; ``xlim`` in that unit (default
    ``XLIM_MS`` converted; None: everything); ``align``: ``"max_rate"`` or ``"pinch"``;
    ``half_width`` (R/v0): the neck-speed window.
    """
    runs = sort_by_n([drawable.collapse_run(p, "fig8") for p in run_dirs])
    if not runs:
        raise ValueError("fig8 needs at least one run directory")
    for run in runs:
        if not run.pinched:
            log.warning("%s: %s: drawn from %s", run.name, drawable.no_pinch(run),
                        "its largest contraction rate" if align == "max_rate"
                        else "its start (no t_p to align on)")
    if unit not in ("ms", "R/v0"):
        raise ValueError(f"unit must be 'ms' or 'R/v0', got {unit!r}")
    if not ms_per_unit > 0:
        raise ValueError(f"ms_per_unit must be positive, got {ms_per_unit}")
    labels = [r.n_label for r in runs]
    if len(set(labels)) < len(labels):
        log.warning("several runs share an exponent n: %s", ", ".join(labels))
    scale = ms_per_unit if unit == "ms" else 1.0
    if isinstance(xlim, str):
        xlim = tuple(x / ms_per_unit * scale for x in XLIM_MS)
    since = "$t - t_m$" if align == "max_rate" else "$t - t_p$"
    tlabel = f"{since} ({'ms' if unit == 'ms' else '$R/v_0$'})"
    fig = style.figure(style.SINGLE, 5.6)
    with style.style():
        ax_a, ax_r, ax_v = fig.subplots(3, 1, sharex=True)
        for k, run in enumerate(runs):
            c = style.n_colour(run.n, k)
            lab = style.n_text(run.n_label) + ("" if run.pinched else " (no pinch)")
            ts = run.timeseries
            t0 = time_origin(run, align, half_width)
            x = (ts["tau"].to_numpy() - t0) * scale
            m = _inside(x, xlim)
            speed = metrics.neck_speed(ts, half_width)
            ax_a.plot(x[m], ts["area_norm"].to_numpy()[m], color=c, label=lab)
            area = axisym_area(run)
            xa = (area["tau"].to_numpy() - t0) * scale
            ma = _inside(xa, xlim)
            ax_a.plot(xa[ma], area["area_axisym"].to_numpy()[ma], color=c, ls="--", lw=1.0)
            ax_r.plot(x[m], metrics.neck_radius_rn(ts["neck_radius"].to_numpy())[m], color=c,
                      label=lab)
            ax_v.plot(x[m], speed[m], color=c, label=lab)
        if experiment is not None:
            _experiment(experiment, (ax_a, ax_r, ax_v), ms_per_unit, unit, xlim, align)
        ax_a.axhline(1.0, color="0.5", ls=":", lw=0.8)
        ax_a.axhline(AREA_C, color="0.5", ls=":", lw=0.8)
        ax_a.annotate(f"critical catenoid, $A_c$ = {AREA_C:.4f}", (0.02, AREA_C),
                      xycoords=("axes fraction", "data"), xytext=(0, -2),
                      textcoords="offset points", fontsize=6.5, color="0.35", va="top")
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
        note = ("$t_m$: each curve's largest contraction rate" if align == "max_rate"
                else "$t_p$: the pinch") + f"; $R/v_0$ = {ms_per_unit:g} ms"
        fig.text(0.19, 0.0, note, fontsize=6.5, color="0.35", ha="left", va="bottom")
        fig.subplots_adjust(left=0.19, right=0.97, bottom=0.1, top=0.99, hspace=0.08)
        fig.align_ylabels([ax_a, ax_r, ax_v])
    return fig


def _experiment(exp: Experiment, axes, ms_per_unit: float, unit: str,
                xlim: tuple[float, float] | None, align: str) -> None:
    """The experiment in the three panels, on the time scale ``ms_per_unit``."""
    ax_a, ax_r, ax_v = axes
    if abs(exp.ms_per_unit / ms_per_unit - 1) > SCALE_TOLERANCE:
        log.warning("%s: its own R/v0 (from its largest contraction speed, %.3g m/s) is "
                    "%.3g ms, %.0f%% from the time scale used, %.3g ms: the simulations "
                    "and the experiment are not on the same v0", exp.label, exp.v0_m_per_s,
                    exp.ms_per_unit, 100 * (exp.ms_per_unit / ms_per_unit - 1), ms_per_unit)
    to_axis = 1.0 if unit == "ms" else 1.0 / ms_per_unit
    t_ms, origin = experiment_time_ms(exp, align)
    xe = t_ms * to_axis
    me = _inside(xe, xlim)
    every = max(1, int(me.sum()) // MAX_MARKERS)
    kw = dict(ls="none", marker="o", ms=2.5, mfc="none", mec="0.45", mew=0.6, zorder=5,
              markevery=every)
    v_scale = exp.radius_mm / ms_per_unit              # v0 in mm/ms on this time scale
    ax_r.plot(xe[me], exp.r_n[me], label=exp.label, **kw)
    ax_v.plot(xe[me], exp.speed_mm_per_ms[me] / v_scale, **kw)
    if exp.area_norm is not None:
        xa = (exp.area_t_ms - origin) * to_axis
        ma = _inside(xa, xlim)
        ax_a.plot(xa[ma], exp.area_norm[ma], **{**kw, "markevery": max(1, int(ma.sum())
                                                                       // MAX_MARKERS)})
