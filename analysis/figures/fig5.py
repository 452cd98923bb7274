"""Fig 5: films on fixed frames made from the SPB at three instants before the pinch.

Usage: ``python -m analysis fig5 --runs runs/frame_n23_51ms runs/frame_n23_16ms
runs/frame_n23_6ms --out runs/figures/fig5.png`` (``make fig5``; a few seconds).

Top row: each frame's relaxed film (``frame_film.dmp``) on its plate, seen along the
plate normal as the experiment's camera saw it (as Fig 6), with the frame's wire (the contour, drawn thick) and its half rings.
Bottom: ``Psi`` along the contour against ``z`` (the film meets the wire at
``Psi < pi/2``, near 0 at the neck just before the pinch), solid; the run's own ``Psi``
at that instant, dashed, where the frame was made from a run. Lengths in ``R``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.kernel import runformat as fmt
from analysis.figures import render3d, style
from analysis.snapshot import read as read_snapshot

WIRE = "#b5651d"


def frame_label(summary: dict, ms_per_unit: float | None) -> str:
    t = summary.get("run_t_minus_tp")
    if t is None:
        return summary.get("scene", "")
    return f"t - t_p = {t * ms_per_unit:.0f} ms" if ms_per_unit else f"t - t_p = {t:.3f} R/v0"


def fig5(frame_dirs: Sequence[Path | str], out: Path | str, ms_per_unit: float | None = 76.9,
         view: render3d.View = render3d.PLATE_NORMAL) -> list[Path]:
    """Draw the frames' films and their contact angles (:func:`figure`); PNG and PDF at
    ``out``."""
    return style.save(figure(frame_dirs, ms_per_unit, view), out)


def _eigen(summary: dict) -> str:
    e = summary.get("lowest_eigenvalue")
    return f"{e:.3g}" if isinstance(e, (int, float)) else "none"


def figure(frame_dirs: Sequence[Path | str], ms_per_unit: float | None = 76.9,
           view: render3d.View = render3d.PLATE_NORMAL) -> Figure:
    """The figure: ``fig.axes`` is the Psi axes, then one 3D axes per frame."""
    dirs = [Path(d) for d in frame_dirs]
    if not dirs:
        raise ValueError("fig5 needs at least one frame run directory")
    k = len(dirs)
    fig = style.figure(style.DOUBLE, style.DOUBLE / k * 0.95 + 2.3)
    with style.style():
        grid = fig.add_gridspec(2, k, height_ratios=[style.DOUBLE / k * 0.95, 2.2])
        psi_ax = fig.add_subplot(grid[1, :])
        for j, d in enumerate(dirs):
            summary = json.loads((d / fmt.SUMMARY).read_text())
            if summary.get("kind") != "frame":
                raise ValueError(f"{d / fmt.SUMMARY}: not a frame run (kind = "
                                 f"{summary.get('kind')!r})")
            contour = pd.read_csv(d / fmt.CONTOUR)
            label = frame_label(summary, ms_per_unit)
            ax = fig.add_subplot(grid[0, j], projection="3d")
            render3d.draw(ax, read_snapshot(d / fmt.FRAME_FILM), view=view)
            for sx in (1, -1):
                for sz in (1, -1):
                    ax.plot(sx * contour["zeta"], np.full(len(contour), 0.004),
                            sz * contour["z"], color=WIRE, lw=2.0, zorder=4)
            ax.set_title(f"{label}\narea {summary['area_norm']:.4f} $\\pi R^2$, "
                         f"$\\lambda_1$ = {_eigen(summary)}", fontsize=7)
            colour = f"C{j}"
            moving = contour[contour["on_ring"] == 0]
            psi = np.degrees(np.arccos(np.clip(moving["cos_psi"], -1, 1)))
            psi_ax.plot(moving["z"], psi, color=colour, label=label)
            if moving["run_cos_psi"].notna().any():
                run_psi = np.degrees(np.arccos(np.clip(moving["run_cos_psi"], -1, 1)))
                psi_ax.plot(moving["z"], run_psi, color=colour, ls="--", lw=0.8)
        psi_ax.axhline(90, color="0.6", lw=0.6)
        psi_ax.set_xlabel("height on the contour z / R")
        psi_ax.set_ylabel(r"contact angle $\Psi$ (deg)")
        psi_ax.set_ylim(0, 95)
        psi_ax.legend(title="frame (dashed: the run at that instant)", fontsize=7,
                      title_fontsize=7, loc="lower right")
    return fig
