"""Fig 6: the collapse as an image sequence (3D renderings of the whole hemicatenoid).

For each requested time ``t - t_p`` (ms, converted with ``ms_per_unit`` = R/v0 in ms)
the snapshot nearest in time is drawn, mirrored from the stored quarter into the
whole hemicatenoid on its plate, with the rings and the SPB, seen by default along
the plate normal as the experiment's camera sees it (``render3d.PLATE_NORMAL``;
``render3d.OBLIQUE`` for depth); each panel is labelled with the
requested time and the snapshot's actual time (a run that did not pinch: as many
instants evenly over the run, by their time from the start). One run: a 2 x 3 grid
(for six times); several runs: one row per run (requested times as column titles, the
snapshots' actual times under each panel).

    python -m analysis fig6 --runs runs/hemicatenoid_n23_s5 --out figs/fig6.png
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.figure import Figure

from analysis.figures import drawable, render3d, style
from analysis.load import Run
from analysis.units import MS_PER_UNIT_EXPERIMENT

log = logging.getLogger(__name__)

#: Times of the published image sequence, t - t_p in ms.
TIMES_MS = (-51.0, -16.0, -6.0, 0.0, 10.0, 35.0)


def pick(run: Run, times_ms: Sequence[float], ms_per_unit: float) -> list[tuple[float, int, float]]:
    """``(requested ms, snapshot step, actual ms)`` for each requested time."""
    out = []
    for t in times_ms:
        row = run.nearest_snapshot(t / ms_per_unit)
        actual = float(row["tau"]) * ms_per_unit
        if abs(actual - t) > 0.1 * max(abs(t), 5.0):
            log.warning("%s: no snapshot near t - t_p = %g ms; nearest at %.1f ms",
                        run.name, t, actual)
        out.append((float(t), int(row["step"]), actual))
    return out


def instants(run: Run, times_ms: Sequence[float], ms_per_unit: float,
             wide: bool = False) -> list[tuple[str, int, str]]:
    """``(title, snapshot step, caption)`` of each panel of ``run``: the snapshots
    nearest the requested ``t - t_p`` (:func:`pick`); for a run that did not pinch as
    many instants evenly over its snapshots, titled by their time from the start."""
    if run.pinched:
        out = []
        for want, step, actual in pick(run, times_ms, ms_per_unit):
            caption = (f"{style.signed(actual, '.1f')} ms" if wide else
                       f"(snapshot at {style.signed(actual, '.1f')} ms)")
            out.append((f"$t - t_p$ = {style.signed(want)} ms", step, caption))
        return out
    log.warning("%s: %s: the film at %d instants over the run, times from its start",
                run.name, drawable.no_pinch(run), len(times_ms))
    if run.snapshots.empty:
        raise ValueError(f"{run.path / 'snapshots.csv'}: no snapshots listed")
    taus = np.linspace(run.snapshots["tau"].min(), run.snapshots["tau"].max(), len(times_ms))
    rows = [run.nearest_snapshot(t) for t in taus]
    return [(f"$t$ = {float(r['tau']) * ms_per_unit:.0f} ms", int(r["step"]), "(no pinch)")
            for r in rows]


def fig6(run_dirs: Sequence[Path | str], out: Path | str,
         times_ms: Sequence[float] = TIMES_MS,
         ms_per_unit: float = MS_PER_UNIT_EXPERIMENT, both_sides: bool = False,
         plate: bool = True, view: render3d.View = render3d.PLATE_NORMAL) -> list[Path]:
    """Draw the image sequence of each run at ``times_ms`` (:func:`figure`); write PNG
    and PDF at ``out``."""
    return style.save(figure(run_dirs, times_ms, ms_per_unit, both_sides, plate, view), out)


def figure(run_dirs: Sequence[Path | str], times_ms: Sequence[float] = TIMES_MS,
           ms_per_unit: float = MS_PER_UNIT_EXPERIMENT, both_sides: bool = False,
           plate: bool = True, view: render3d.View = render3d.PLATE_NORMAL) -> Figure:
    """The image sequence: one 3D axes per panel, row by row (``fig.axes``)."""
    runs = [drawable.collapse_run(p, "fig6") for p in run_dirs]
    if not runs:
        raise ValueError("fig6 needs at least one run directory")
    k = len(times_ms)
    if len(runs) == 1 and k > 3:
        nrow, ncol = math.ceil(k / 3), 3
    else:
        nrow, ncol = len(runs), k
    panel = style.DOUBLE / ncol
    fig = style.figure(style.DOUBLE, panel * 0.95 * nrow + 0.1)
    wide = ncol > 3
    with style.style():
        for r, run in enumerate(runs):
            for j, (title, step, caption) in enumerate(instants(run, times_ms, ms_per_unit,
                                                               wide)):
                idx = r * k + j
                ax = fig.add_subplot(nrow, ncol, idx + 1, projection="3d")
                render3d.draw(ax, run.snapshot(step), view=view, both_sides=both_sides,
                              plate=plate)
                if r == 0 or len(runs) == 1 or not run.pinched:
                    ax.set_title(title, pad=-2, fontsize=7.5 if wide else None)
                ax.text2D(0.5, 0.03, caption, transform=ax.transAxes, ha="center",
                          va="bottom", fontsize=6 if wide else 7, color="0.3")
                if j == 0 and len(runs) > 1:
                    ax.text2D(-0.02, 0.5, style.n_text(run.n_label), transform=ax.transAxes,
                              rotation=90, ha="right", va="center")
        fig.subplots_adjust(left=0.0, right=1.0, bottom=0.04, top=0.95, wspace=0.0,
                            hspace=0.12)
        names = ", ".join(f"{run.name} ({style.n_text(run.n_label)})" for run in runs)
        fig.text(0.0, 0.0, f"{names}; times converted with $R/v_0$ = {ms_per_unit:g} ms",
                 ha="left", va="bottom", fontsize=6.5, color="0.35")
    return fig
