"""What a figure can draw of a run directory, and what it says when something is not there.

The collapse figures (sheet, Fig 6, 7, 8, Table 1, the movie) draw a dynamic run of the
hemicatenoid, pinched or not: a run that never pinched (a stretch below the fold) or
stopped before its pinch (``stop.t_max``, a failed check) is drawn on its time from
the start (``tau = t``, :mod:`analysis.load`), and every figure says "no pinch" where the
pinch would be. A static solve has no time series, a frame and a ring-and-rod run have
their own figures (``fig5``, ``rod``): for those :func:`collapse_run` raises
:class:`NotDrawable`, one line naming what the directory holds (for a static solve its
results) and the command that draws it.
"""

from __future__ import annotations

import json
from pathlib import Path

from analysis.kernel import runformat as fmt
from analysis.load import Run, load_run


class NotDrawable(ValueError):
    """A run directory of a kind the figure does not draw (one line: what it holds)."""


def _summary(path: Path) -> dict | None:
    try:
        data = json.loads((path / fmt.SUMMARY).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # load_run says what is wrong with it
    return data if isinstance(data, dict) else None


def _number(x, spec: str) -> str:
    return format(x, spec) if isinstance(x, (int, float)) and not isinstance(x, bool) else "-"


def run_kind(summary: dict) -> str:
    """``"collapse"``, ``"static"``, ``"frame"`` or ``"ring_rod"``."""
    kind = summary.get("kind", "catenoid")
    if kind in ("frame", "ring_rod"):
        return kind
    return "static" if "relax_method" in summary and "steps" not in summary else "collapse"


def collapse_run(path: Path | str, figure: str) -> Run:
    """The dynamic hemicatenoid run in ``path``, read (:func:`analysis.load.load_run`);
    :class:`NotDrawable` for another kind of run, naming the ``figure`` refused."""
    path = Path(path)
    summary = _summary(path)
    kind = run_kind(summary) if summary is not None else "collapse"
    if kind == "static":
        raise NotDrawable(
            f"{path}: a static solve, no time series for {figure}; its result "
            f"(summary.json): status {summary.get('status')}, area "
            f"{_number(summary.get('area_norm'), '.6g')} (exact "
            f"{_number(summary.get('exact_area_norm'), '.6g')}), neck radius "
            f"{_number(summary.get('neck_radius'), '.6g')} R, lowest eigenvalue "
            f"{_number(summary.get('lowest_eigenvalue'), '.4g')}")
    if kind == "frame":
        raise NotDrawable(f"{path}: a film on a fixed frame, not a collapse: "
                          "`python -m analysis fig5` draws it")
    if kind == "ring_rod":
        raise NotDrawable(f"{path}: a ring-and-rod run, not a collapse: "
                          "`python -m analysis rod` draws it")
    return load_run(path)


def no_pinch(run: Run) -> str:
    """``"no pinch (status ...)"`` for a run that did not pinch, else ``""``."""
    if run.pinched:
        return ""
    return f"no pinch (status: {run.summary.get('status', '?')})"
