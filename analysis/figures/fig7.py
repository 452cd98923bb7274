"""Fig 7: cross-sections of the film in the plane ``z = 0`` before the pinch.

Each curve is the film's section ``z = 0`` of one snapshot (the vertices on the
mirror plane ``mirror_z``, mirrored to ``x < 0``), lengths in ``R``, plate face at
``y = t/2`` (drawn as a grey band of the plate's thickness). Snapshots with
``since <= t - t_p < 0`` are taken, at most ``count`` of them, evenly spaced in time
(the last one before the pinch always included); colour runs from blue (early) to
red (late), with a colourbar in ``t - t_p``. Several runs: one panel each.

    python -m analysis fig7 --runs runs/hemicatenoid_n23_s5 --out figs/fig7.png \
        --since -1 --count 12 --ms-per-unit 76.9
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import LinearSegmentedColormap, Normalize
from mpl_toolkits.axes_grid1 import make_axes_locatable

from analysis import geometry
from analysis.figures import style
from analysis.load import Run, load_run

log = logging.getLogger(__name__)

#: Blue (early) to red (late), through purple: each curve stays legible on white.
CMAP = LinearSegmentedColormap.from_list("early_late", ["#1640d6", "#7b3fb0", "#d61a1a"])


def select(run: Run, since: float | None = -1.0, count: int = 12) -> list[tuple[int, float]]:
    """``(step, tau)`` of the snapshots drawn: ``since <= tau < 0`` (R/v0; ``None``: all
    before the pinch), at most ``count``, evenly spaced in time, the last included."""
    snaps = run.snapshots
    mask = snaps["tau"] < 0
    if since is not None:
        mask &= snaps["tau"] >= since
    rows = snaps[mask].sort_values("tau")
    if rows.empty:
        raise ValueError(f"{run.path}: no snapshot with {since} <= t - t_p < 0")
    tau = rows["tau"].to_numpy()
    if len(rows) > count:
        targets = np.linspace(tau[0], tau[-1], count)
        keep = sorted({int(np.abs(tau - t).argmin()) for t in targets})
        rows = rows.iloc[keep]
    return [(int(s), float(t)) for s, t in zip(rows["step"], rows["tau"])]


def fig7(run_dirs: Sequence[Path | str], out: Path | str, since: float | None = -1.0,
         count: int = 12, ms_per_unit: float | None = None) -> list[Path]:
    """Draw the ``z = 0`` cross-sections of each run; write PNG and PDF at ``out``.

    ``since`` (R/v0) and ``count`` choose the snapshots (:func:`select`);
    ``ms_per_unit`` (R/v0 in ms) puts the colourbar in ms.
    """
    runs = [load_run(p) for p in run_dirs]
    if not runs:
        raise ValueError("fig7 needs at least one run directory")
    scale, tlabel = style.time_axis(ms_per_unit)
    width = style.SINGLE + 0.3 if len(runs) == 1 else style.DOUBLE
    fig = style.figure(width, 1.9 if len(runs) <= 2 else 2.4)
    with style.style():
        axes = fig.subplots(1, len(runs), squeeze=False)[0]
        for ax, run in zip(axes, runs):
            chosen = select(run, since, count)
            norm = Normalize(chosen[0][1] * scale, min(chosen[-1][1] * scale, 0.0))
            thick = None
            ymax = 0.0
            for step, tau in chosen:
                snap = run.snapshot(step)
                thick = snap.parameters.get("thick", thick)
                xy = geometry.cross_section(snap)
                if len(xy) < 2:
                    log.warning("%s: step %d has no cross-section at z = 0", run.name, step)
                    continue
                ymax = max(ymax, xy[:, 1].max())
                ax.plot(xy[:, 0], xy[:, 1], color=CMAP(norm(tau * scale)), lw=1.0)
            if thick:
                ax.axhspan(-thick / 2, thick / 2, color="0.6", lw=0)
                ax.axhline(thick / 2, color="0.35", lw=0.6)
            ax.set_aspect("equal")
            ax.set_xlabel(r"$x/R$")
            ax.set_ylabel(r"$y/R$")
            ax.set_ylim(-0.03, ymax * 1.08 + 0.02)
            if len(runs) > 1:
                ax.set_title(style.n_text(run.n_label))
            cax = make_axes_locatable(ax).append_axes("right", size="4%", pad=0.08)
            cb = fig.colorbar(ScalarMappable(norm=norm, cmap=CMAP), cax=cax)
            cb.set_label(tlabel)
    return style.save(fig, out)
