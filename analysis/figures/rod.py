"""The SPB climbing a rod: s(t) against the exact climb, and the film at a few instants.

Usage: ``python -m analysis rod --runs runs/rod_n12 runs/rod_n23 runs/rod_n1 --out
runs/figures/rod.png`` (``make rod-figure``; a few seconds).

Top: the first run's film at three instants (its snapshots nearest to 0, 1/2 and 9/10
of the climb), mirrored into the whole film, with the ring and the rod. Bottom left: the SPB's mean height ``s`` on the rod
against ``t`` (R/v0) for each run, with the exact axisymmetric climb
``ds/dt = v0 (c(s)/rho)^(1/n)`` (``reference.csv``, dashed) where the rod is coaxial;
the band between ``s_min`` and ``s_max`` shows the tilt of an off-axis rod. Bottom
right: ``|s - s_ODE|``.
Lengths in ``R``.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from analysis import geometry
from analysis.kernel import runformat as fmt
from analysis.figures import render3d, style
from analysis.load import read_system_run
from analysis.snapshot import read as read_snapshot


class RodRunError(ValueError):
    """A directory that is not a finished ring-and-rod run."""


def load_rod_run(path: Path | str) -> tuple[dict, pd.DataFrame, pd.DataFrame | None, pd.DataFrame]:
    """(scene, timeseries, reference or None, snapshots) of a ring-and-rod run."""
    path = Path(path)
    scene, t = read_system_run(path, "ring_rod", {
        fmt.TIMESERIES: fmt.ROD_TIMESERIES_COLUMNS, fmt.SNAPSHOTS: ()}, RodRunError)
    ts, snaps = t[fmt.TIMESERIES], t[fmt.SNAPSHOTS]
    ref = pd.read_csv(path / fmt.REFERENCE) if (path / fmt.REFERENCE).exists() else None
    return scene, ts, ref, snaps


def _draw_film(ax, snap, scene: dict, view: render3d.View) -> None:
    rod = scene["rod"]
    mirrors = tuple(scene.get("symmetry", {}).get("mirrors", []))
    pts, fcs = geometry.mirrored(snap.points, snap.faces, tuple(m for m in ("x", "y") if m in mirrors))
    cam = render3d._camera(view)
    light = cam + np.array([0.3, 0.0, 0.6])
    light /= np.linalg.norm(light)
    h = float(scene["geometry"]["ring_height"])
    phi = np.linspace(0, 2 * np.pi, 121)
    z = np.linspace(-0.1, h + 0.15, 2)
    # the rod: a pale cylinder
    P, Z = np.meshgrid(phi, z)
    X, Y = rod["offset"] + rod["radius"] * np.cos(P), rod["radius"] * np.sin(P)
    ax.plot_surface(X, Y, Z, color=(0.55, 0.55, 0.6), alpha=0.3, linewidth=0, zorder=0)
    order = np.argsort(pts[fcs].mean(axis=1) @ cam)
    f = fcs[order]
    ax.add_collection3d(Poly3DCollection(pts[f], facecolors=render3d._shade(pts, f, light, 0.9),
                                         edgecolor=(0.1, 0.2, 0.3, 0.15), linewidth=0.15,
                                         zorder=2))
    ax.plot(np.cos(phi), np.sin(phi), np.full_like(phi, h), color=render3d.RING, lw=1.4, zorder=3)
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_zlim(-0.1, h + 0.15)
    ax.set_box_aspect((2.1, 2.1, h + 0.25), zoom=1.5)
    ax.view_init(elev=28, azim=view.azim)
    ax.set_axis_off()


def rod_figure(run_dirs: Sequence[Path | str], out: Path | str, instants: int = 3,
               view: render3d.View = render3d.OBLIQUE) -> list[Path]:
    """Draw the climbs of ``run_dirs`` and the first run's film (:func:`figure`); PNG and
    PDF at ``out``."""
    return style.save(figure(run_dirs, instants, view), out)


def figure(run_dirs: Sequence[Path | str], instants: int = 3,
           view: render3d.View = render3d.OBLIQUE) -> Figure:
    """The figure: ``fig.axes`` is s(t), |s - s_ODE|, then the 3D axes of the film."""
    runs = [load_rod_run(d) for d in run_dirs]
    if not runs:
        raise ValueError("the rod figure needs at least one run directory")
    fig = style.figure(style.DOUBLE, 4.6)
    with style.style():
        grid = fig.add_gridspec(2, 6, height_ratios=[1.5, 2.0], wspace=1.2)
        ax_s = fig.add_subplot(grid[1, :4])
        ax_e = fig.add_subplot(grid[1, 4:])
        seen: dict[Fraction, int] = {}
        for k, (scene, ts, ref, _) in enumerate(runs):
            n = Fraction(str(scene["friction"]["exponent"]))
            colour = style.n_colour(n, k)
            offset = scene["rod"]["offset"]
            ls = ":" if seen.get(n, 0) else "-"  # a second run of the same n: dotted
            seen[n] = seen.get(n, 0) + 1
            label = f"n = {n}" + (f", rod offset {offset:g} R" if offset else "")
            ax_s.plot(ts["t"], ts["s_mean"], color=colour, ls=ls, label=label)
            if (ts["s_max"] - ts["s_min"]).max() > 1e-3:
                ax_s.fill_between(ts["t"], ts["s_min"], ts["s_max"], color=colour, alpha=0.2,
                                  lw=0)
            if ref is not None:
                ax_s.plot(ref["t"], ref["s"], color="k", ls="--", lw=0.7)
                err = np.abs(ts["s_mean"] - ref["s"])
                ax_e.semilogy(ts["t"][1:], err[1:].clip(1e-12), color=colour, ls=ls, label=label)
        h = float(runs[0][0]["geometry"]["ring_height"])
        ax_s.axhline(h, color="0.6", lw=0.6)
        for ax in (ax_s, ax_e):  # the climb takes ~1 R/v0, the tail up to ~300
            ax.set_xscale("log")
            ax.set_xlim(left=max(float(ts["t"].iloc[min(1, len(ts) - 1)]), 1e-3))
        ax_s.set_xlabel("t v0 / R")
        ax_s.set_ylabel("SPB height s / R")
        ax_s.legend(fontsize=6, title="dashed: exact climb; band: s_min..s_max",
                    title_fontsize=6, loc="upper left")
        ax_e.set_xlabel("t v0 / R")
        ax_e.set_ylabel(r"$|s - s_{ODE}|$ / R")
        scene, ts, _, snaps = runs[0]
        base = Path(run_dirs[0])
        # the instants where the SPB has climbed 0, 1/2 and 9/10 of the way to the ring
        s_snap = np.interp(snaps["t"], ts["t"], ts["s_mean"])
        s0 = float(ts["s_mean"].iloc[0])
        goals = s0 + (h - s0) * np.linspace(0.0, 0.9, instants) ** 1.0
        picks = np.unique([int(np.argmin(np.abs(s_snap - g))) for g in goals])
        for j, i in enumerate(picks):
            row = snaps.iloc[int(i)]
            ax = fig.add_subplot(grid[0, 2 * j:2 * j + 2], projection="3d")
            _draw_film(ax, read_snapshot(base / row["file"]), scene, view)
            s_here = float(np.interp(row["t"], ts["t"], ts["s_mean"]))
            ax.set_title(f"t = {row['t']:.2f} R/v0, s = {s_here:.3f} R", fontsize=7)
    return fig
