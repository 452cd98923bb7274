"""Look and output of every figure: fonts, sizes, colours per exponent, saving.

The look is the matplotlib style sheet ``spb.mplstyle`` beside this module
(:data:`STYLE_FILE`), so that a notebook or another script draws alike with
``plt.style.use(STYLE_FILE)``. Figures are built on :class:`matplotlib.figure.Figure`
directly (no pyplot state, no interactive backend), rendered by Agg, and saved as
PNG and PDF side by side.
"""

from __future__ import annotations

import logging
from contextlib import contextmanager
from fractions import Fraction
from pathlib import Path
from typing import Iterator

import matplotlib
import matplotlib.style
from matplotlib.figure import Figure

from analysis.kernel.runformat import make_output_dir

log = logging.getLogger(__name__)

#: Widths (inches) of a single- and a double-column figure.
SINGLE, DOUBLE = 3.4, 7.0

#: The style sheet every figure uses; ``plt.style.use(STYLE_FILE)`` in a notebook.
STYLE_FILE = Path(__file__).resolve().with_name("spb.mplstyle")

#: Its settings (rcParams keys and values).
RC = matplotlib.rc_params_from_file(STYLE_FILE, use_default_template=False)

# The sheet's colour cycle: the paper's colours n = 1/2 red, 2/3 blue, 1 black (4/3, not in
# its Fig 8: green) first, then colours for other exponents.
_COLOURS = tuple(RC["axes.prop_cycle"].by_key()["color"])
_N_COLOURS = dict(zip((Fraction(1, 2), Fraction(2, 3), Fraction(1), Fraction(4, 3)), _COLOURS))
_CYCLE = _COLOURS[4:] or _COLOURS


@contextmanager
def style() -> Iterator[None]:
    """The house style sheet, for the duration of the block."""
    with matplotlib.style.context(STYLE_FILE):
        yield


def figure(width: float, height: float) -> Figure:
    """A new Agg figure of the given size (inches), with the house style applied."""
    with style():
        return Figure(figsize=(width, height), layout=None)


def outputs(out: Path | str, suffixes: tuple[str, ...] = (".png", ".pdf")) -> list[Path]:
    """The files written for ``out``: its stem with each of ``suffixes``."""
    out = Path(out)
    base = out.with_suffix("") if out.suffix.lower() in suffixes else out
    return [base.with_name(base.name + s) for s in suffixes]


def save(fig: Figure, out: Path | str) -> list[Path]:
    """Save ``fig`` as ``<out>.png`` and ``<out>.pdf`` (``out``'s suffix, if one of
    these, is replaced); parents are created. Returns the paths written."""
    paths = outputs(out)
    make_output_dir(paths[0].parent)
    with style():
        for p in paths:
            fig.savefig(p)
    log.info("wrote %s", ", ".join(map(str, paths)))
    return paths


def fit_y_to_x(ax, margin: float = 0.05) -> None:
    """Set the y-limits of ``ax`` to the data of its lines inside the current x-limits
    (linear axes only; reference lines drawn in axes coordinates are ignored; an axis
    with no such data is left alone)."""
    import numpy as np

    x0, x1 = sorted(ax.get_xlim())
    lo, hi = np.inf, -np.inf
    for line in ax.get_lines():
        if line.get_transform() != ax.transData:  # axhline / axvline
            continue
        x = np.asarray(line.get_xdata(), float)
        y = np.asarray(line.get_ydata(), float)
        if x.shape != y.shape or x.size < 2:
            continue
        m = (x >= x0) & (x <= x1) & np.isfinite(y)
        if m.any():
            lo, hi = min(lo, y[m].min()), max(hi, y[m].max())
    if np.isfinite(lo) and hi > lo:
        pad = margin * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)


def time_axis(ms_per_unit: float | None, pinched: bool = True) -> tuple[float, str]:
    """``(scale, label)`` for a ``t - t_p`` axis (``pinched``) or, for a run that did not
    pinch, a time-from-the-start axis: ``tau * scale`` is plotted.

    ``ms_per_unit`` (R/v0 in ms) gives milliseconds; ``None`` the unit ``R/v0``.
    """
    if ms_per_unit:
        return float(ms_per_unit), (r"$t - t_p$ (ms)" if pinched else
                                    r"$t$ (ms, no pinch)")
    return 1.0, r"$(t - t_p)\,v_0/R$" if pinched else r"$t\,v_0/R$ (no pinch)"


def time_unit_label(ms_per_unit: float | None) -> str:
    return "ms" if ms_per_unit else r"$R/v_0$"


def signed(x: float, fmt: str = "g") -> str:
    """``x`` with an explicit sign and a typographic minus (``0`` unsigned)."""
    if x == 0:
        return format(0.0, fmt)
    return format(x, "+" + fmt).replace("-", "\u2212")


def n_colour(n: Fraction, k: int = 0) -> str:
    """The colour of exponent ``n`` (fixed for 1/2, 2/3, 1, 4/3; else by index ``k``)."""
    return _N_COLOURS.get(n, _CYCLE[k % len(_CYCLE)])


def n_text(label: str) -> str:
    """Legend text of a friction law: ``$n$ = 2/3`` for an exponent label, the label
    itself for a sum or a table (:attr:`analysis.load.Run.n_label`)."""
    try:
        Fraction(str(label))
    except ValueError:
        return str(label)
    return f"$n$ = {label}"
