"""Per-run summary sheet: every recorded curve of one run on one page.

Panels against ``t - t_p`` (R/v0, or ms with ``ms_per_unit``):
(a) area, film and axisymmetric; (b) ``r_n``; (c) neck speed, local-polynomial
(solid) and recorded backward difference (grey); (d) ``theta`` at the ring (recorded,
``theta_ring_deg``) and the line fits of the Martini analysis (:mod:`analysis.martini`, default window) with
``theta*`` marked; (e) the std of those line fits (R) with the band; (f) ``cos Psi`` min and max along the SPB;
(g) ``cos Psi`` along the SPB against arc length from the ring (colour map; values
below 0 in magenta); (h) area change per step over the predicted dissipation
``-dt sum v cos(Psi) l`` (1 when the discrete step obeys the dissipation law);
(i) vertex and facet counts; (j) relaxation iterations; (k) wall time per step.

    python -m analysis sheet --runs runs/hemicatenoid_n23_s5 --out figs/sheet_n23.png
"""

from __future__ import annotations

import logging
import warnings
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, NullFormatter

from analysis import contour, martini, metrics
from analysis.figures import drawable, style
from analysis.figures.fig8 import axisym_area
from analysis.load import Run

log = logging.getLogger(__name__)

#: Steps in the running mean/median of the per-step panels (j, k).
ROLL = 50


def cos_psi_map(run: Run, points: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(tau, s, C)``: ``cos Psi`` of every contour resampled on ``points`` arc lengths
    ``s`` (R) from the ring foot; ``C[i, j]`` is NaN beyond the end of contour ``i``."""
    fr = list(contour.frames(run.spb))
    if not fr:
        raise ValueError(f"{run.path / 'spb.csv'}: no contours")
    smax = max(f.s[-1] for f in fr)
    s = np.linspace(0.0, smax, points)
    c = np.full((len(fr), points), np.nan)
    for i, f in enumerate(fr):
        fs = f.s
        inside = s <= fs[-1]
        c[i, inside] = np.interp(s[inside], fs, f.cos_psi)
    return np.array([f.tau for f in fr]), s, c


def _edges(x: np.ndarray) -> np.ndarray:
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0]) if len(x) > 1 else x[0] - 0.5], mid,
                           [x[-1] + (x[-1] - mid[-1]) if len(x) > 1 else x[-1] + 0.5]])


def sheet(run_dirs: Sequence[Path | str], out: Path | str, ms_per_unit: float | None = None,
          xlim: tuple[float, float] | None = None,
          window: str = martini.WINDOW) -> list[Path]:
    """Draw the summary sheet of the one run of ``run_dirs`` (:func:`figure`); write PNG
    and PDF at ``out``."""
    if len(run_dirs) != 1:
        raise ValueError(f"sheet draws one run; got {len(run_dirs)} run directories")
    return style.save(figure(run_dirs[0], ms_per_unit, xlim, window), out)


def _fmt(x, spec: str) -> str:
    """``x`` formatted, or ``?`` when the summary has no number there."""
    return format(x, spec) if isinstance(x, (int, float)) and not isinstance(x, bool) else "?"


def figure(run_dir: Path | str, ms_per_unit: float | None = None,
           xlim: tuple[float, float] | None = None, window: str = martini.WINDOW) -> Figure:
    """The sheet of the run in ``run_dir``: panels (a)..(k) as ``fig.axes`` in the order
    a b c d e f h i j k g (colourbar last). ``xlim`` in the plotted time unit;
    ``window`` for the Martini fits. A run that did not pinch is drawn against its time
    from the start, without Martini angle, and says so in its title."""
    run = drawable.collapse_run(run_dir, "the sheet")
    scale, tlabel = style.time_axis(ms_per_unit, run.pinched)
    ts = run.timeseries
    x = ts["tau"].to_numpy() * scale
    fig = style.figure(style.DOUBLE, 8.6)
    with style.style():
        gs = fig.add_gridspec(4, 3, hspace=0.42, wspace=0.38, left=0.08, right=0.98,
                              bottom=0.06, top=0.95)
        ax = {k: fig.add_subplot(gs[r, c]) for k, (r, c) in
              zip("abcdefhijk", [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (2, 2),
                                 (3, 0), (3, 1), (3, 2)])}
        ax["g"] = fig.add_subplot(gs[2, 0:2])
        c0 = style.n_colour(run.n)

        ax["a"].plot(x, ts["area_norm"], color=c0, label="film")
        area = axisym_area(run)
        ax["a"].plot(area["tau"] * scale, area["area_axisym"], color=c0, ls="--", lw=1.0,
                     label="axisymmetric")
        ax["a"].axhline(1.0, color="0.5", ls=":", lw=0.8)
        ax["a"].set_ylabel(r"$A/(\pi R^2)$")
        ax["a"].legend(loc="lower left")

        ax["b"].plot(x, metrics.neck_radius_rn(ts["neck_radius"].to_numpy()), color=c0)
        ax["b"].set_ylabel(r"$r_n = \zeta_n/a_c$")

        ax["c"].plot(x, ts["neck_speed"], color="0.65", lw=0.8, label="backward difference")
        ax["c"].plot(x, metrics.neck_speed(ts), color=c0, lw=1.0, label="local fit")
        ax["c"].axhline(-1.0, color="0.5", ls=":", lw=0.8)
        ax["c"].set_ylabel(r"$\mathrm{d}\zeta_n/\mathrm{d}t$ ($v_0$)")
        ax["c"].legend(loc="lower left")

        _martini_panels(run, ax["d"], ax["e"], scale, window, c0)

        ax["f"].plot(x, ts["cos_psi_max"], color="#b8293d", lw=1.0, label="max")
        ax["f"].plot(x, ts["cos_psi_min"], color="#1b6ac9", lw=1.0, label="min")
        ax["f"].axhline(0.0, color="0.5", ls=":", lw=0.8)
        ax["f"].set_ylabel(r"$\cos\Psi$ along the SPB")
        ax["f"].legend(loc="upper left")

        tau, s, cmap_data = cos_psi_map(run)
        cmap = colormaps["viridis"].with_extremes(under="#ff00ff", bad="white")
        mesh = ax["g"].pcolormesh(_edges(tau * scale), _edges(s), cmap_data.T, cmap=cmap,
                                  vmin=0.0, vmax=1.0, shading="flat", rasterized=True)
        cb = fig.colorbar(mesh, ax=ax["g"], extend="min", pad=0.01, aspect=15)
        cb.set_label(r"$\cos\Psi$")
        ax["g"].set_ylabel(r"arc length from ring $s/R$")

        ratio = ts["area_change"] / ts["area_change_predicted"]
        ax["h"].plot(x, ratio, color=c0, lw=0.8)
        ax["h"].axhline(1.0, color="0.5", ls=":", lw=0.8)
        lo, hi = np.nanpercentile(ratio, [0.5, 99.5]) if ratio.notna().any() else (0.9, 1.1)
        ax["h"].set_ylim(min(lo, 0.99) - 0.005, max(hi, 1.01) + 0.005)
        ax["h"].set_ylabel(r"$\Delta A / \Delta A_\mathrm{pred}$")

        ax["i"].plot(x, ts["vertices"], color="k", lw=1.0, label="vertices")
        ax["i"].plot(x, ts["facets"], color="0.55", lw=1.0, label="facets")
        ax["i"].set_ylabel("mesh size")
        ax["i"].legend(loc="center left")

        it = ts["relax_iterations"]
        ax["j"].plot(x, it, ".", color="0.6", ms=1.2, label="per step")
        ax["j"].plot(x, it.rolling(ROLL, center=True, min_periods=1).mean(), color=c0,
                     lw=1.0, label=f"mean of {ROLL} steps")
        ax["j"].set_ylabel("relax iterations")
        ax["j"].yaxis.set_major_locator(MaxNLocator(integer=True))
        ax["j"].legend(loc="upper left")

        if "wall_s" in ts:
            per_step = pd.Series(np.diff(ts["wall_s"].to_numpy(), prepend=np.nan) * 1e3)
            ax["k"].plot(x, per_step, color="0.75", lw=0.4)
            ax["k"].plot(x, per_step.rolling(ROLL, center=True, min_periods=1).median(),
                         color="k", lw=1.0, label=f"median of {ROLL} steps")
            ax["k"].set_ylim(0, np.nanpercentile(per_step, 99) * 1.2 + 1e-9)
            ax["k"].legend(loc="upper left")
        ax["k"].set_ylabel("wall time per step (ms)")

        for key, a in ax.items():
            if run.pinched:
                a.axvline(0.0, color="0.75", lw=0.6, zorder=0)
            if xlim is not None:
                a.set_xlim(*xlim)
                if key in "abcdfij":
                    style.fit_y_to_x(a)
            a.set_xlabel(tlabel)
            a.text(0.97, 0.94, f"({key})", transform=a.transAxes, ha="right", va="top",
                   fontweight="bold",
                   bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))
        s_ = run.summary
        if s_.get("integrator") == "adaptive":
            # the adaptive stepper's dt varies: show its range, not the initial step
            dts = ts["dt"][ts["dt"] > 0] if "dt" in ts else pd.Series(dtype=float)  # 0: cuts
            stepping = (f"adaptive dt {dts.min():.2g}-{dts.max():.2g}" if len(dts)
                        else "adaptive")
        else:
            stepping = f"{s_.get('integrator', '?')} dt {s_.get('dt', '?')}"
        pinch = f"$t_p$ = {_fmt(s_.get('t_pinch'), '.4g')}" if run.pinched else "no pinch"
        fig.suptitle(f"{run.name}: {style.n_text(run.n_label)}, stretch {s_.get('stretch', '?')}, "
                     f"edge {s_.get('edge', '?')}, {stepping}; {s_.get('steps', '?')} steps, "
                     f"{pinch}, CPU {_fmt(s_.get('cpu_s'), '.0f')} s "
                     f"(wall {_fmt(s_.get('wall_s'), '.0f')} s), "
                     f"status {s_.get('status', '?')}",
                     fontsize=8.5)
    return fig


def _martini_panels(run: Run, ax_t: Axes, ax_s: Axes, scale: float, window: str,
                    colour: str) -> None:
    """theta(t) (recorded, fitted at the ring, line fits of ``window``) and the fits' std,
    with theta* and its band when the std has a local minimum."""
    ts = run.timeseries
    ax_t.plot(ts["tau"] * scale, ts["theta_ring_deg"], color=colour, lw=1.2,
              label="at ring")
    ax_t.set_ylabel(r"$\theta$ (deg)")
    w = martini.parse_window(window)
    fits = martini.frame_fits(run.spb, w)
    res = None
    if not run.pinched:  # theta* is read near the pinch: there is none
        for a in (ax_t, ax_s):
            a.text(0.03, 0.95, "no pinch: no Martini angle", transform=a.transAxes,
                   fontsize=7, color="#e07b00", va="top")
    else:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", martini.MartiniWarning)
            try:
                res = martini.martini_angle(run.spb, window=w)
            except ValueError as err:
                log.warning("%s: no Martini fit: %s", run.name, err)
        for c in caught:
            log.warning("%s: %s", run.name, c.message)
    if not fits.empty:
        ax_t.plot(fits["tau"] * scale, fits["theta_deg"], color="k", lw=0.8, ls="--",
                  label=f"line fit, {w.label}")
        ax_s.semilogy(fits["tau"] * scale, fits["std"], color=colour, lw=1.0)
    if res is not None and res.clear:
        ax_t.errorbar([res.tau * scale], [res.theta_star_deg], yerr=[res.err_deg], fmt="o",
                      ms=3.5, color="#e07b00", capsize=2,
                      label=f"$\\theta^*$ = {res.theta_star_deg:.1f}$\\degree$")
        band = res.band_frames
        ax_s.semilogy(band["tau"] * scale, band["std"], "o", ms=3, color="#e07b00",
                      label=f"within {res.band:.0%} of the local min")
        ax_s.legend(loc="lower left")
    elif res is not None:
        ax_s.text(0.03, 0.05, "no local minimum", transform=ax_s.transAxes, fontsize=7,
                  color="#e07b00")
    ax_t.legend(loc="lower right", fontsize=6.5)
    ax_s.set_ylabel(r"line-fit std ($R$)")
    ax_s.yaxis.set_minor_formatter(NullFormatter())  # decade labels only: no overlap
