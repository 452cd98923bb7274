"""The fit of :mod:`analysis.fit` as files: ``fit.json``, ``fit.csv``, ``fit.md``.

``fit.json``: the :class:`analysis.fit.FitResult` with a ``units`` table (``runs``: one
entry per run with ``run`` (path), ``n``, ``v0`` (m/s), ``t_pinch`` (s), ``A``,
``residual``, ...; ``best``: the path of the best run). ``fit.csv``: one row per
run, the same keys. ``fit.md``: the table printed by ``python -m analysis fit``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from analysis.fit import FitResult
from analysis.kernel.runformat import make_output_dir


def _g(x: float | None, fmt: str = ".4g") -> str:
    return "-" if x is None or not math.isfinite(x) else format(x, fmt)


def _prefactor(f) -> str:
    """``A`` of a power-law run; a sum run's prefactors ``A_k`` (analysis.fit)."""
    if f.prefactors:
        return " + ".join(format(a, ".3g") for a in f.prefactors)
    return _g(f.A, ".3g")


def table(result: FitResult) -> str:
    """The fit as a Markdown table, one row per run, and the verdict below it."""
    head = ("| run | n | v0 (m/s) | t_p (s) | A | residual | published residual | "
            "published A | area residual | speed residual |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for f in result.runs:
        lines.append(f"| {Path(f.run).name} | {f.n} | {_g(f.v0)} | {_g(f.t_pinch, '.5g')} | "
                     f"{_prefactor(f)} | {_g(f.residual, '.3g')} | "
                     f"{_g(f.published_residual, '.3g')} | {_g(f.published_A, '.3g')} | "
                     f"{_g(f.area_residual, '.3g')} | {_g(f.speed_residual, '.3g')} |")
    lines.append("")
    lines.append(f"Published scaling: v0 = {_g(result.published_v0)} m/s (maximum contraction "
                 f"speed), t_p* = {_g(result.published_t_pinch, '.5g')} s.")
    best = f"Best run: {Path(result.best).name} (n = {result.best_n})"
    if result.best_n_interpolated is not None:
        best += (f"; interpolated n = {result.best_n_interpolated:.3f}, v0 = "
                 f"{_g(result.best_v0_interpolated)} m/s, A = {_g(result.best_A_interpolated, '.3g')}")
    lines.append(best + f" ({result.note}).")
    return "\n".join(lines) + "\n"


def write(result: FitResult, out: Path | str) -> list[Path]:
    """Write ``fit.json``, ``fit.csv`` (one row per run) and ``fit.md`` into ``out``."""
    out = Path(out)
    make_output_dir(out)
    paths = [out / "fit.json", out / "fit.csv", out / "fit.md"]
    tmp = [p.with_name(p.name + ".tmp") for p in paths]
    tmp[0].write_text(json.dumps(result.to_json(), indent=2) + "\n", encoding="utf-8")
    pd.DataFrame([asdict(f) for f in result.runs]).to_csv(tmp[1], index=False)
    tmp[2].write_text(table(result), encoding="utf-8")
    for t, p in zip(tmp, paths):
        t.replace(p)
    return paths


def fit_experiment(experiment: Path | str, run_dirs: list[Path | str], out: Path | str,
                   ring_radius: float | None = None, gamma: float | None = None,
                   eta: float | None = None,
                   half_width: float | None = None) -> tuple[FitResult, list[Path]]:
    """Read the experiment and the runs, fit, write the three files and the figure
    ``fit.png``/``fit.pdf`` into ``out``; ``ring_radius`` (m), ``gamma`` (N/m), ``eta``
    (Pa s) replace the file's metadata; ``half_width`` (s): the speed window. An ``out``
    that is or lies inside a run directory is refused (:class:`analysis.load.OutputError`)."""
    from analysis import experiment as exp
    from analysis import fit
    from analysis.figures import fit8
    from analysis.load import load_run, refuse_run_directory

    refuse_run_directory(out, "runs/fit")
    meas = exp.read(experiment, ring_radius, gamma, eta)
    runs = [load_run(p) for p in run_dirs]
    result = fit.fit(meas, runs, half_width)
    paths = write(result, out)
    curves = [fit.run_curves(r) for r in runs]
    paths += fit8.fit8(meas, curves, result, Path(out) / "fit.png", half_width)
    return result, paths
