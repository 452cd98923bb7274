"""Fig 7: cross-sections of the film in the plane ``z = 0`` before the pinch.

Each curve is the film's section ``z = 0`` of one snapshot (the vertices on the
mirror plane ``mirror_z``, mirrored to ``x < 0``), lengths in ``R``, plate face at
``y = t/2`` (drawn as a grey band of the plate's thickness). Snapshots with
``since <= t - t_p < 0`` are taken (default: from the start), at most ``count`` of
them, evenly spaced in ``log(t_p - t)`` (``spacing="log"``; ``"linear"``: in time), the
first and the last before the pinch always included: so both the initial, nearly
circular arch and the late one flattened onto the plate are seen, the collapse being
slow for most of the run and fast at its end. Colour runs from blue (early) to red
(late) with a colourbar in ``t_p - t``, in ms like Fig 6 (``ms_per_unit``, default
R/v0 = 76.9 ms; None: R/v0), logarithmic with ``"log"``. Right panel: the same
sections scaled by their own neck radius ``zeta_n`` (the SPB foot's ``x``), height
measured from the plate face: ``(x, y - t/2) / zeta_n``; nearly a semicircle at the
start (height 0.92 in the default scene), a flat arch at the end (height ``~ Psi/2``
as ``Psi -> 0`` at the neck), so the flattening reads whatever the size. Several runs: one row each.

    python -m analysis fig7 --runs runs/hemicatenoid_n23_s5 --out figs/fig7.png \
        [--since -1 --count 12 --spacing log --ms-per-unit 76.9]
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import LinearSegmentedColormap, LogNorm, Normalize
from matplotlib.figure import Figure
from mpl_toolkits.axes_grid1 import make_axes_locatable

from analysis import geometry
from analysis.figures import drawable, style
from analysis.load import Run
from analysis.units import MS_PER_UNIT_EXPERIMENT

log = logging.getLogger(__name__)

#: Blue (early) to red (late), through purple: each curve stays legible on white.
CMAP = LinearSegmentedColormap.from_list("early_late", ["#1640d6", "#7b3fb0", "#d61a1a"])


def select(run: Run, since: float | None = None, count: int = 12,
           spacing: str = "log") -> list[tuple[int, float]]:
    """``(step, tau)`` of the snapshots drawn: ``since <= tau < 0`` (R/v0; ``None``: all
    before the pinch), at most ``count``, evenly spaced in ``log(-tau)`` or in ``tau``
    (``spacing``), the first and the last included. A run that did not pinch: all its
    snapshots (``tau`` the time from the start; ``since`` ignored), evenly in time."""
    if spacing not in ("log", "linear"):
        raise ValueError(f"spacing must be 'log' or 'linear', got {spacing!r}")
    snaps = run.snapshots
    pinched = getattr(run, "pinched", True)
    mask = snaps["tau"] < 0 if pinched else snaps["tau"].notna()
    if since is not None and pinched:
        mask &= snaps["tau"] >= since
    rows = snaps[mask].sort_values("tau")
    if rows.empty:
        raise ValueError(f"{run.path}: no snapshot with {since} <= t - t_p < 0" if pinched
                         else f"{run.path}: no snapshots listed")
    tau = rows["tau"].to_numpy()
    if len(rows) > count:
        u = np.log(-tau) if spacing == "log" and pinched else tau
        targets = np.linspace(u[0], u[-1], count)
        keep = sorted({int(np.abs(u - x).argmin()) for x in targets})
        rows = rows.iloc[keep]
    return [(int(s), float(t)) for s, t in zip(rows["step"], rows["tau"])]


def fig7(run_dirs: Sequence[Path | str], out: Path | str, since: float | None = None,
         count: int = 12, ms_per_unit: float | None = MS_PER_UNIT_EXPERIMENT,
         spacing: str = "log") -> list[Path]:
    """Draw the ``z = 0`` cross-sections of each run (:func:`figure`); write PNG and PDF
    at ``out``."""
    return style.save(figure(run_dirs, since, count, ms_per_unit, spacing), out)


def figure(run_dirs: Sequence[Path | str], since: float | None = None, count: int = 12,
           ms_per_unit: float | None = MS_PER_UNIT_EXPERIMENT,
           spacing: str = "log") -> Figure:
    """The sections: per run an axes in ``R`` and one scaled by the neck radius (then
    its colourbar), in that order in ``fig.axes``.

    ``since`` (R/v0), ``count`` and ``spacing`` choose the snapshots (:func:`select`);
    ``ms_per_unit`` (R/v0 in ms; None: R/v0) is the colourbar's unit. A run that did
    not pinch: sections over the whole run, coloured by the time from its start.
    """
    runs = [drawable.collapse_run(p, "fig7") for p in run_dirs]
    if not runs:
        raise ValueError("fig7 needs at least one run directory")
    scale = ms_per_unit if ms_per_unit else 1.0
    unit = "ms" if ms_per_unit else "$R/v_0$"
    fig = style.figure(style.DOUBLE, 2.1 * len(runs) + 0.2)
    with style.style():
        axes = fig.subplots(len(runs), 2, squeeze=False,
                            gridspec_kw={"width_ratios": [1.45, 1.0]})
        for (ax, ax_s), run in zip(axes, runs):
            chosen = select(run, since, count, spacing)
            # the colour's time: t_p - t > 0 (early: large), or t from the start
            before = [(-tau if run.pinched else tau) * scale for _, tau in chosen]
            lo, hi = min(before), max(before)
            log_norm = spacing == "log" and run.pinched and 0 < lo < hi
            norm = LogNorm(lo, hi) if log_norm else Normalize(lo, hi)
            thick, ymax = 0.0, 0.0
            for (step, tau), b in zip(chosen, before):
                snap = run.snapshot(step)
                thick = snap.parameters.get("thick", thick)
                xy = geometry.cross_section(snap)
                if len(xy) < 2:
                    log.warning("%s: step %d has no cross-section at z = 0", run.name, step)
                    continue
                ymax = max(ymax, xy[:, 1].max())
                colour = CMAP(1 - norm(b) if run.pinched else norm(b))  # early blue
                ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.0)
                neck = np.abs(xy[:, 0]).max()
                ax_s.plot(xy[:, 0] / neck, (xy[:, 1] - thick / 2) / neck, color=colour,
                          lw=1.0)
            if thick:
                ax.axhspan(-thick / 2, thick / 2, color="0.6", lw=0)
                ax.axhline(thick / 2, color="0.35", lw=0.6)
            ax_s.axhline(0.0, color="0.35", lw=0.6)
            ax.set_aspect("equal")
            ax.set_xlabel(r"$x/R$")
            ax.set_ylabel(r"$y/R$")
            ax.set_ylim(-0.03, ymax * 1.08 + 0.02)
            ax_s.set_aspect("equal")
            ax_s.set_xlim(-1.08, 1.08)
            ax_s.set_ylim(-0.05, 1.1)
            ax_s.set_xlabel(r"$x/\zeta_n$")
            ax_s.set_ylabel(r"$(y - t/2)/\zeta_n$")
            title = f"{style.n_text(run.n_label)}: " if len(runs) > 1 else ""
            ax.set_title(f"{title}sections at $z = 0$", fontsize=8)
            ax_s.set_title("scaled by the neck radius", fontsize=8)
            cax = make_axes_locatable(ax_s).append_axes("right", size="4%", pad=0.08)
            cb = fig.colorbar(ScalarMappable(norm=norm, cmap=CMAP.reversed() if run.pinched
                                             else CMAP), cax=cax)
            cb.set_label(f"$t_p - t$ ({unit})" if run.pinched else
                         f"$t$ ({unit}), no pinch")
        fig.subplots_adjust(wspace=0.25)
    return fig
