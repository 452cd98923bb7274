"""Movie of the collapse: the whole hemicatenoid frame by frame, with r_n(t) alongside.

One frame per snapshot with ``t - t_p >= since`` (R/v0; ``None``: all; a run that did
not pinch: its time from the start ``t >= since``, titled "no pinch"), at most
``max_frames`` (evenly subsampled). Written as an animated GIF (Pillow) and as an
H.264 MP4 beside it, encoded by the ffmpeg binary that the ``imageio-ffmpeg`` wheel
ships (no system ffmpeg needed; one on the PATH is the fallback); without either the
MP4 is skipped with a logged message. Takes about 0.4 s per frame.

    python -m analysis movie --runs runs/hemicatenoid_n23_s5 --out figs/collapse.gif \
        [--since -1 --fps 12 --max-frames 120 --ms-per-unit 76.9]
"""

from __future__ import annotations

import logging
import shutil
from contextlib import ExitStack
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib import animation

from analysis import metrics
from analysis.figures import drawable, render3d, style
from analysis.load import Run
from analysis.kernel.runformat import make_output_dir

log = logging.getLogger(__name__)


def ffmpeg_executable() -> str | None:
    """The ffmpeg binary shipped by ``imageio-ffmpeg``, else one on the PATH, else None."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as err:
        log.info("imageio-ffmpeg gives no ffmpeg (%s); trying the PATH", err)
    return shutil.which("ffmpeg")


def _ffmpeg_writer(exe: str, fps: int) -> animation.FFMpegWriter:
    """Matplotlib's ffmpeg writer on ``exe``: H.264, yuv420p (what players expect), the
    frame padded to even pixel sizes (which yuv420p needs)."""
    class Writer(animation.FFMpegWriter):
        @classmethod
        def bin_path(cls) -> str:
            return exe

    return Writer(fps=fps, codec="libx264",
                  extra_args=["-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])


def frames(run: Run, since: float | None = -1.0, max_frames: int = 120) -> list[tuple[int, float]]:
    """``(step, tau)`` of the snapshots shown, in time order."""
    snaps = run.snapshots.sort_values("tau")
    if since is not None:
        snaps = snaps[snaps["tau"] >= since]
    if snaps.empty:
        raise ValueError(f"{run.path / 'snapshots.csv'}: no snapshot with t - t_p >= {since}")
    if len(snaps) > max_frames:
        keep = np.unique(np.linspace(0, len(snaps) - 1, max_frames).round().astype(int))
        snaps = snaps.iloc[keep]
    return [(int(s), float(t)) for s, t in zip(snaps["step"], snaps["tau"])]


def movie(run_dirs: Sequence[Path | str], out: Path | str, since: float | None = -1.0,
          fps: int = 12, max_frames: int = 120, ms_per_unit: float | None = None,
          dpi: int = 110, view: render3d.View = render3d.OBLIQUE) -> list[Path]:
    """Write ``<out>.gif`` and ``<out>.mp4`` (if an ffmpeg is found) for the one run.

    Returns the paths written.
    """
    if len(run_dirs) != 1:
        raise ValueError(f"movie shows one run; got {len(run_dirs)} run directories")
    run = drawable.collapse_run(run_dirs[0], "the movie")
    shown = frames(run, since, max_frames)
    scale, tlabel = style.time_axis(ms_per_unit, run.pinched)
    unit = style.time_unit_label(ms_per_unit)
    out = Path(out)
    base = out.with_suffix("") if out.suffix.lower() in (".gif", ".mp4") else out
    gif, mp4 = base.with_name(base.name + ".gif"), base.with_name(base.name + ".mp4")
    make_output_dir(gif.parent)
    writers = [(animation.PillowWriter(fps=fps), gif)]
    exe = ffmpeg_executable()
    if exe:
        writers.append((_ffmpeg_writer(exe, fps), mp4))
    else:
        log.warning("no ffmpeg (imageio-ffmpeg not installed, none on the PATH): MP4 "
                    "skipped, writing the GIF only")

    ts = run.timeseries
    fig = style.figure(6.4, 3.5)
    with style.style():
        ax3 = fig.add_axes((0.0, 0.0, 0.58, 0.92), projection="3d")
        ax_r = fig.add_axes((0.68, 0.58, 0.3, 0.36))
        ax_a = fig.add_axes((0.68, 0.14, 0.3, 0.36), sharex=ax_r)
        x = ts["tau"].to_numpy() * scale
        ax_r.plot(x, metrics.neck_radius_rn(ts["neck_radius"].to_numpy()),
                  color=style.n_colour(run.n))
        ax_a.plot(x, ts["area_norm"], color=style.n_colour(run.n))
        ax_r.set_ylabel(r"$r_n$")
        ax_a.set_ylabel(r"$A/(\pi R^2)$")
        ax_a.set_xlabel(tlabel)
        ax_r.tick_params(labelbottom=False)
        lo = shown[0][1] * scale
        ax_a.set_xlim(lo, max(shown[-1][1] * scale, lo + 1e-9))
        style.fit_y_to_x(ax_r)
        style.fit_y_to_x(ax_a)
        cursors = [a.axvline(shown[0][1] * scale, color="k", lw=0.8) for a in (ax_r, ax_a)]
        title = fig.text(0.29, 0.95, "", ha="center", va="top", fontsize=10)
        fig.text(0.29, 0.02, f"{run.name}, {style.n_text(run.n_label)}", ha="center",
                 fontsize=7, color="0.35")
        with ExitStack() as stack:
            for w, path in writers:
                stack.enter_context(w.saving(fig, str(path), dpi))
            for k, (step, tau) in enumerate(shown):
                ax3.cla()
                render3d.draw(ax3, run.snapshot(step), view=view)
                title.set_text(f"$t - t_p$ = {style.signed(tau * scale, '.3g')} {unit}"
                               if run.pinched else
                               f"$t$ = {tau * scale:.3g} {unit} (no pinch)")
                for c in cursors:
                    c.set_xdata([tau * scale, tau * scale])
                for w, _ in writers:
                    w.grab_frame()
                log.debug("movie frame %d/%d (step %d)", k + 1, len(shown), step)
    written = [p for _, p in writers]
    log.info("wrote %s", ", ".join(map(str, written)))
    return written
