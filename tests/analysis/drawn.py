"""What a figure drew, read back from its matplotlib objects, and the run's own records
(read here with pandas, not through the figure code) to compare it with."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

BLUE = "#1f4fd1"  # n = 2/3 in the paper's colours (the style sheet's second colour)


def csv(run: Path, name: str = "timeseries.csv") -> pd.DataFrame:
    """A run's CSV with ``tau``: t - t_p in R/v0, or t for a run that did not pinch."""
    df = pd.read_csv(run / name)
    s = json.loads((run / "summary.json").read_text())
    df["tau"] = (df["t_minus_tp"] if s["pinched"] else df["t"]) / float(s["time_unit"])
    return df


def saved(paths: list[Path]) -> None:
    """The files a figure wrote: a PNG and a PDF, by their signatures."""
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"


def xy(line) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts]


def sheet_axes(fig) -> dict:
    return dict(zip("abcdefhijkg", fig.axes))


def pinch_line(line) -> bool:
    """An axvline at t - t_p = 0."""
    return np.array_equal(np.asarray(line.get_xdata(), float), [0.0, 0.0])
