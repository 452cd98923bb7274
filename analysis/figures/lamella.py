"""The lamella in a Hele-Shaw cell: seen through the plate at a few instants, with its SPB
traces on the plate and the pillar, and its pressure against the straight lamella's.

Usage: ``python -m analysis lamella --runs runs/lamella_pillar_n23 runs/lamella_flux_n23
--out runs/figures/lamella.png [--movie]`` (``make lamella-figure``; a few seconds, the
movie ~0.2 s per frame).

Top row: the first run's film at ``instants`` snapshots spread over the run, seen along
the plate normal ``y`` (the channel ``z`` up, ``x`` across), mirrored across ``x = 0``
into one whole period ``-W/2 <= x <= W/2``: its facets (pale), the SPB on the plate
(blue) and on the pillar (red), the pillar's section, and the plate SPB's traces at
earlier instants (thin). Bottom left: ``h Δp / γ`` against ``t`` for every run, with the
straight (translating) lamella's value, ``4 V^n`` under a flux or the fixed pressure
(dashed), and the contact and detachment times. Bottom right: the plate SPB's mean
position and, with a pillar, the angle its SPB has wrapped. ``--movie`` writes the first
run as ``<out>_movie.gif`` (and ``.mp4`` with an ffmpeg) frame by frame. Lengths in
``h``, times in ``h/v0``.
"""

from __future__ import annotations

import json
import logging
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from matplotlib import animation

from analysis.kernel import runformat as fmt
from analysis.figures import style
from analysis.load import read_system_run
from analysis.snapshot import read as read_snapshot

log = logging.getLogger(__name__)


class LamellaRunError(ValueError):
    """A directory that is not a finished lamella run."""


@dataclass(frozen=True)
class LamellaRun:
    """A lamella run directory as the figures read it."""

    path: Path
    scene: dict
    summary: dict
    timeseries: pd.DataFrame
    spb: pd.DataFrame
    snapshots: pd.DataFrame

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def pillar(self) -> tuple[float, float] | None:
        """(radius, position of the axis) of the pillar, h; None without one."""
        p = self.scene.get("pillar")
        return (float(p["radius"]), float(p["position"])) if p else None

    @property
    def width(self) -> float:
        return float(self.scene["cell"]["width"])

    @property
    def straight_pressure(self) -> float | None:
        """``h Δp / γ`` of the straight translating lamella: the fixed pressure, or
        ``4 c`` with ``law.speed(c) = V`` under a flux (the run's summary)."""
        s = self.summary
        return s.get("exact_pressure") if s.get("drive") == "flux" else \
            (float(self.scene["drive"]["pressure"]) if s.get("drive") == "pressure" else None)


def load_lamella_run(path: Path | str) -> LamellaRun:
    """Read a lamella run directory (``geometry.kind = "hele_shaw"``)."""
    path = Path(path)
    scene, t = read_system_run(path, "hele_shaw", {
        fmt.TIMESERIES: fmt.LAMELLA_TIMESERIES_COLUMNS, fmt.SPB: fmt.LAMELLA_SPB_COLUMNS,
        fmt.SNAPSHOTS: ()}, LamellaRunError)
    try:
        summary = json.loads((path / fmt.SUMMARY).read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise LamellaRunError(f"{exc.filename}: missing (is the run finished?)") from None
    ts, spb, snaps = t[fmt.TIMESERIES], t[fmt.SPB], t[fmt.SNAPSHOTS]
    return LamellaRun(path, scene, summary, ts, spb, snaps)


def sweep_table(sweep_dir: Path | str) -> str:
    """A lamella sweep's cases (``orchestrate sweep``; the pillar's radius against the
    flux, ``runs/studies/lamella/pillar_sweep.toml``) as a Markdown table: when the film
    touched the pillar, the largest pressure, how and when the passage ended (or what
    stopped the run, and how far the pillar's SPB had wrapped by then)."""
    from analysis.load import sweep_cases

    _, cases = sweep_cases(Path(sweep_dir))
    lines = ["| a/h | V/v0 | contact_t | pressure peak | straight | outcome | detach_t | "
             "passage | wrap reached (deg) | ending | steps | CPU s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def num(v, spec):
        return "-" if v is None or (isinstance(v, float) and v != v) else format(v, spec)

    for case, values, d in cases:
        run = load_lamella_run(d)
        s = run.summary
        passage = s["detach_t"] - s["contact_t"] if s.get("detach_t") is not None and \
            s.get("contact_t") is not None else None
        wrap = run.timeseries["wrap_deg"].max()
        ending = s.get("ending") or "-"
        if ending == "failed":
            ending = "failed: " + str(s.get("status", "")).split(":")[0].replace(
                "health check ", "").split(" failed")[0]
        lines.append(
            f"| {run.pillar[0]:g} | {float(run.scene['drive']['speed']):g} | "
            f"{num(s.get('contact_t'), '.4f')} | {num(s.get('pressure_peak'), '.4f')} | "
            f"{num(run.straight_pressure, '.4f')} | {s.get('outcome') or '-'} | "
            f"{num(s.get('detach_t'), '.4f')} | {num(passage, '.4f')} | {num(wrap, '.1f')} | "
            f"{ending} | {s.get('steps')} | {num(s.get('cpu_s'), '.1f')} |")
    return "\n".join(lines) + "\n"


def _mirrored(x: np.ndarray) -> list[np.ndarray]:
    """The quarter's ``x`` and its mirror image across ``x = 0``."""
    return [x, -x]


def draw_plate_view(ax, run: LamellaRun, step: int, traces: int = 6) -> None:
    """The film at ``step`` seen through the plate (module docstring), on ``ax``."""
    row = run.snapshots[run.snapshots["step"] == step].iloc[0]
    snap = read_snapshot(run.path / row["file"])
    p, f = snap.points, snap.faces
    half = run.width / 2
    for sx in (1.0, -1.0):
        seg = p[f][:, [0, 1, 2, 0]]
        ax.plot((sx * seg[..., 0]).T, seg[..., 2].T, color="0.75", lw=0.3, zorder=1)
    spb = run.spb[run.spb["step"] <= step]
    earlier = sorted(spb["step"].unique())
    for s in earlier[::max(1, len(earlier) // traces)][-traces:] if earlier else []:
        trace = spb[(spb["step"] == s) & (spb["wall"] == "plate")]
        for x in _mirrored(trace["x"].to_numpy()):
            ax.plot(x, trace["z"], color="tab:blue", lw=0.5, alpha=0.4, zorder=2)
    now = spb[spb["step"] == spb["step"].max()] if len(spb) else spb
    for wall, colour in (("plate", "tab:blue"), ("pillar", "tab:red")):
        for _, chain in now[now["wall"] == wall].groupby("chain"):
            for x in _mirrored(chain["x"].to_numpy()):
                ax.plot(x, chain["z"], color=colour, lw=1.4, zorder=3)
    if run.pillar is not None:
        a, zp = run.pillar
        phi = np.linspace(0, 2 * np.pi, 200)
        ax.fill(a * np.sin(phi), zp - a * np.cos(phi), color="0.55", zorder=4)
    for x in (-half, half):
        ax.axvline(x, color="0.4", lw=0.6, ls=":")
    ax.set_xlim(-half, half)
    ax.set_aspect("equal")
    ax.set_title(f"t = {row['t']:.2f} h/v0", fontsize=7)
    ax.set_xlabel("x / h")


def _instants(run: LamellaRun, count: int) -> list[int]:
    """Snapshot steps to show: spread over the run, and with a pillar the snapshots
    nearest to the contact and the detachment (the passage), the end last."""
    snaps = run.snapshots
    times = list(np.linspace(float(snaps["t"].iloc[0]), float(snaps["t"].iloc[-1]), count))
    events = [run.summary.get(k) for k in ("contact_t", "detach_t")]
    events = [t for t in events if t is not None]
    if events:
        t0, t1 = float(snaps["t"].iloc[0]), float(snaps["t"].iloc[-1])
        first = events[0]
        times = [t0 + 0.6 * (first - t0)] + list(np.linspace(first, t1, count - 1))
    picks = [int((snaps["t"] - t).abs().idxmin()) for t in times]
    return [int(snaps["step"].loc[i]) for i in dict.fromkeys(picks)]


def _zlim(run: LamellaRun, step: int, span: float) -> tuple[float, float]:
    """A window of height ``span`` along the channel around the film at ``step``."""
    ts = run.timeseries
    row = ts.iloc[int((ts["step"] - step).abs().idxmin())]
    mid = 0.5 * (float(row["spb_position"]) + float(row["front_z"]))
    return mid - 0.45 * span, mid + 0.55 * span


def lamella_figure(run_dirs: Sequence[Path | str], out: Path | str, instants: int = 4,
                   with_movie: bool = False, max_frames: int = 100) -> list[Path]:
    """Draw the figure of ``run_dirs`` (module docstring); PNG and PDF at ``out`` (and
    the first run's movie of at most ``max_frames`` with ``with_movie``). Returns the
    paths written."""
    runs = [load_lamella_run(d) for d in run_dirs]
    if not runs:
        raise ValueError("the lamella figure needs at least one run directory")
    first = runs[0]
    shown = _instants(first, instants)
    fig = style.figure(style.DOUBLE, 5.0)
    with style.style():
        cols = max(len(shown), 2)
        grid = fig.add_gridspec(2, cols, height_ratios=[1.6, 1.2], hspace=0.35, wspace=0.45)
        span = 1.3 * first.width / 2
        for k, step in enumerate(shown):
            ax = fig.add_subplot(grid[0, k])
            draw_plate_view(ax, first, step)
            ax.set_ylim(*_zlim(first, step, span))
            if k == 0:
                ax.set_ylabel("z / h (along the channel)")
        ax_p = fig.add_subplot(grid[1, : cols // 2])
        ax_s = fig.add_subplot(grid[1, cols // 2:])
        for k, run in reversed(list(enumerate(runs))):  # the first run drawn last, on top
            ts = run.timeseries
            colour = f"C{k}"
            ax_p.plot(ts["t"], ts["pressure"], color=colour, label=run.name,
                      lw=1.4 if k == 0 else 0.9)
            ax_s.plot(ts["t"], ts["spb_position"], color=colour, label=run.name,
                      lw=1.4 if k == 0 else 0.9)
            straight = run.straight_pressure
            if straight:
                ax_p.axhline(straight, color=colour, ls="--", lw=0.7)
            for key, ls in (("contact_t", ":"), ("detach_t", "-.")):
                if run.summary.get(key) is not None:
                    ax_p.axvline(run.summary[key], color=colour, ls=ls, lw=0.7)
            if run.pillar is not None and ts["wrap_deg"].notna().any():
                twin = ax_s.twinx()
                twin.plot(ts["t"], ts["wrap_deg"], color=colour, ls=":", lw=0.9)
                twin.set_ylabel("pillar SPB wrap (deg, dotted)")
        ax_p.set_xlabel("t v0 / h")
        ax_p.set_ylabel(r"$h\,\Delta p/\gamma$")
        ax_p.legend(fontsize=6, title="dashed: straight lamella; dotted: contact",
                    title_fontsize=6)
        ax_s.set_xlabel("t v0 / h")
        ax_s.set_ylabel("plate SPB mean z / h")
    written = style.save(fig, out)
    if with_movie:
        written += lamella_movie(first, Path(str(style.outputs(out)[0].with_suffix("")) +
                                             "_movie"), max_frames=max_frames)
    return written


def lamella_movie(run: LamellaRun, out: Path, fps: int = 10, max_frames: int = 100,
                  dpi: int = 100) -> list[Path]:
    """The run seen through the plate frame by frame, its pressure alongside: GIF (and
    MP4 when an ffmpeg is found, as :mod:`analysis.figures.movie`)."""
    from analysis.figures.movie import _ffmpeg_writer, ffmpeg_executable

    steps = run.snapshots["step"].to_numpy()
    keep = np.unique(np.linspace(0, len(steps) - 1, min(max_frames, len(steps)))
                     .round().astype(int))
    gif, mp4 = out.with_name(out.name + ".gif"), out.with_name(out.name + ".mp4")
    fmt.make_output_dir(gif.parent)
    writers = [(animation.PillowWriter(fps=fps), gif)]
    exe = ffmpeg_executable()
    if exe:
        writers.append((_ffmpeg_writer(exe, fps), mp4))
    ts = run.timeseries
    fig = style.figure(6.0, 4.0)
    span = 1.3 * run.width / 2
    with style.style(), ExitStack() as stack:
        ax = fig.add_axes((0.07, 0.1, 0.45, 0.85))
        ax_p = fig.add_axes((0.62, 0.55, 0.35, 0.38))
        ax_p.plot(ts["t"], ts["pressure"], color="C0")
        if run.straight_pressure:
            ax_p.axhline(run.straight_pressure, color="C0", ls="--", lw=0.7)
        ax_p.set_xlabel("t v0 / h")
        ax_p.set_ylabel(r"$h\,\Delta p/\gamma$")
        cursor = ax_p.axvline(0.0, color="k", lw=0.8)
        for w, path in writers:
            stack.enter_context(w.saving(fig, str(path), dpi))
        for k in keep:
            ax.cla()
            draw_plate_view(ax, run, int(steps[k]))
            ax.set_ylim(*_zlim(run, int(steps[k]), span))
            t = float(run.snapshots["t"].iloc[k])
            cursor.set_xdata([t, t])
            for w, _ in writers:
                w.grab_frame()
    written = [p for _, p in writers]
    log.info("wrote %s", ", ".join(map(str, written)))
    return written
