"""The accuracy/cost study: how the quantities of interest converge, and at what cost.

Usage: ``python -m analysis.accuracy --sweeps runs/accuracy_euler_dt runs/accuracy_heun_dt
... --out runs/accuracy`` (``make accuracy`` runs the sweeps of
``runs/studies/accuracy/`` first). Reads sweep directories (``sweep.json`` and one run
directory per case) and writes ``accuracy.csv``, ``frontier.png`` and ``report.md``.

Quantities of interest (QoI), all in R/v0 or degrees:

* ``t_pinch``: pinch time;
* ``theta_star``: the Martini-glass angle (:mod:`analysis.martini`, default window);
* ``area_m02``: ``area_norm`` at ``t - t_p = -0.2 R/v0`` (linear interpolation);
* ``max_neck_speed``: the largest ``|d zeta_n/dt|`` before the pinch (v0).

For the knobs with an expected order and at least three cases (the mesh, the dt sweeps)
the report also gives each QoI extrapolated to zero with an error bar, and whether its
series is monotone (:func:`extrapolate`): that, not one mesh's value, is what ``t_p`` is.

Per knob (one sweep, the other knobs at their defaults) the reference is Richardson's
extrapolation from the two finest cases with the knob's expected order (``dt``: 1 for
Euler, 2 for Heun; mesh edge: 2), or, for knobs without one (adaptive tolerance,
relaxation tolerance), the finest case. With ``--reference SWEEP`` that sweep's
extrapolation is instead the reference of every sweep run on the default mesh (all but
the mesh sweep), so that the knobs' errors are comparable on one frontier: the study uses
Heun's dt sweep, the best-converged solution at the default mesh. Errors are
``|QoI - reference|``; observed orders come from successive differences,
``log(|d1/d2|)/log(r)``, and so do not depend on the reference.
"""

from __future__ import annotations

import argparse
import logging
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.kernel import runformat as fmt
from analysis import martini
from analysis.load import load_run, sweep_cases

log = logging.getLogger(__name__)

QOIS = ("t_pinch", "theta_star", "area_m02", "max_neck_speed")
QOI_LABEL = {"t_pinch": r"$t_p$ ($R/v_0$)", "theta_star": r"$\theta^*$ (deg)",
             "area_m02": r"$A/\pi R^2$ at $t-t_p=-0.2$", "max_neck_speed": r"max $|\dot\zeta_n|$ ($v_0$)"}


@dataclass(frozen=True)
class Knob:
    """What a sweep varies: the column, its expected order (None: use the finest case)."""

    column: str
    order: float | None
    label: str


#: Known sweeps by the key they vary and the integrator they use.
def knob_of(varied: dict, settings: dict) -> Knob:
    keys = set(varied)
    integrator = settings.get("time.integrator", "")
    if "time.dt" in keys:
        return Knob("time.dt", 1.0 if integrator == "euler" else 2.0, f"dt ({integrator})")
    if "mesh.edge" in keys:
        return Knob("mesh.edge", 2.0, "mesh edge")
    if "time.error_tolerance" in keys:
        return Knob("time.error_tolerance", None, f"{integrator or 'adaptive'} tolerance")
    if "relax.tolerance" in keys:
        return Knob("relax.tolerance", None, "relaxation tolerance")
    key = sorted(keys)[0]
    return Knob(key, None, key)


def qois(run_dir: Path) -> dict:
    """The quantities of interest and costs of one run directory."""
    run = load_run(run_dir)
    s = run.summary
    out = {"t_pinch": s.get("t_pinch") or math.nan, "cpu_s": s.get("cpu_s", math.nan),
           "wall_s": s.get("wall_s", math.nan), "steps": s.get("steps", 0),
           "status": s.get("status", "")}
    ts = run.timeseries
    pre = ts[ts.phase == "collapse"]
    out["max_neck_speed"] = float(np.nanmax(np.abs(pre.neck_speed))) if len(pre) else math.nan
    if run.pinched and len(pre) > 1:
        out["area_m02"] = float(np.interp(-0.2, pre.tau.to_numpy(), pre.area_norm.to_numpy()))
    else:
        out["area_m02"] = math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", martini.MartiniWarning)
        try:
            res = martini.martini_angle(run.spb)
            out["theta_star"] = res.theta_star_deg
        except ValueError as exc:
            log.warning("%s: no Martini angle: %s", run_dir, exc)
            out["theta_star"] = math.nan
    return out


def load_sweep(sweep_dir: Path) -> tuple[Knob, pd.DataFrame]:
    """One row per case: the knob value, QoIs and costs."""
    meta, cases = sweep_cases(sweep_dir)
    varied = meta.get("vary", {}) or {k: None for k in next(iter(meta["cases"].values()))}
    knob = knob_of(varied, meta.get("set", {}))
    rows = []
    for case, values, d in cases:
        row = {"sweep": sweep_dir.name, "knob": knob.label, "case": case,
               "value": float(values[knob.column])}
        row.update(qois(d))
        rows.append(row)
    df = pd.DataFrame(rows).sort_values("value", ascending=False).reset_index(drop=True)
    return knob, df


def richardson(fine: float, coarse: float, ratio: float, order: float) -> float:
    """Extrapolate ``f(h) = f0 + C h^p`` from ``f(h)`` (fine) and ``f(ratio h)``."""
    return fine + (fine - coarse) / (ratio ** order - 1.0)


def references(knob: Knob, df: pd.DataFrame) -> dict[str, float]:
    """The knob's own reference per QoI: Richardson from the two finest cases with the
    knob's order, else the finest case (``df`` sorted coarse to fine)."""
    refs = {}
    for q in QOIS:
        vals = df[q].to_numpy(float)
        ok = np.isfinite(vals)
        if ok.sum() == 0:
            refs[q] = math.nan
        elif knob.order is not None and ok.sum() >= 2:
            fine, coarse = vals[ok][-1], vals[ok][-2]
            ratio = df.value[ok].iloc[-2] / df.value[ok].iloc[-1]
            refs[q] = richardson(fine, coarse, ratio, knob.order)
        else:
            refs[q] = float(vals[ok][-1])
    return refs


def reference_kind(knob: Knob) -> str:
    """How :func:`references` gets a knob's reference, for the report."""
    return f"Richardson, order {knob.order:g}" if knob.order else "finest case"


def with_errors(df: pd.DataFrame, refs: dict[str, float]) -> pd.DataFrame:
    """``df`` with ``err_<qoi> = |qoi - refs[qoi]|`` columns."""
    df = df.copy()
    for q in QOIS:
        df[f"err_{q}"] = np.abs(df[q].to_numpy(float) - refs[q])
    return df


@dataclass(frozen=True)
class Extrapolation:
    """A QoI extrapolated to zero from a series (``df`` coarse to fine): Richardson with
    the expected order from the two finest cases, ``error`` the change of that
    extrapolation from the next coarser pair (the spread an unknown higher-order term
    or a wrong order would cause); ``monotone``: the successive differences share a
    sign; ``differences``: those differences, coarse to fine."""

    value: float
    error: float
    monotone: bool
    differences: tuple[float, ...]

    def text(self, digits: int = 4) -> str:
        trend = "monotone" if self.monotone else "NOT monotone"
        return (f"{self.value:.{digits}f} +- {self.error:.1g} ({trend}; successive "
                "differences " + ", ".join(f"{d:+.2g}" for d in self.differences) + ")")


def extrapolate(df: pd.DataFrame, q: str, order: float) -> Extrapolation:
    """:class:`Extrapolation` of ``q`` over the sweep ``df`` (at least three cases)."""
    v = df[q].to_numpy(float)
    h = df.value.to_numpy(float)
    ok = np.isfinite(v)
    v, h = v[ok], h[ok]
    if len(v) < 3:
        return Extrapolation(math.nan, math.nan, False, ())
    fine = richardson(v[-1], v[-2], h[-2] / h[-1], order)
    coarser = richardson(v[-2], v[-3], h[-3] / h[-2], order)
    diffs = tuple(float(x) for x in np.diff(v))
    monotone = all(d > 0 for d in diffs) or all(d < 0 for d in diffs)
    return Extrapolation(float(fine), float(abs(fine - coarser)), monotone, diffs)


def factor_two_levels(df: pd.DataFrame) -> pd.DataFrame | None:
    """The cases of ``df`` whose knob value is the finest one's times a power of 2 (to
    2%), coarse to fine; None if fewer than three. A mesh series in steps of sqrt 2
    interleaves two families of meshes; each alone may converge more regularly."""
    h = df.value.to_numpy(float)
    k = np.log2(h / h.min())
    keep = np.abs(k - np.round(k)) < 0.03
    return df[keep].reset_index(drop=True) if keep.sum() >= 3 else None


def observed_orders(df: pd.DataFrame, q: str) -> list[float]:
    """``log(|f1 - f2| / |f2 - f3|) / log(h1/h2)`` along the sweep (coarse to fine)."""
    v, h = df[q].to_numpy(float), df.value.to_numpy(float)
    out = []
    for i in range(len(v) - 2):
        d1, d2 = abs(v[i] - v[i + 1]), abs(v[i + 1] - v[i + 2])
        if d1 > 0 and d2 > 0 and h[i] != h[i + 1]:
            out.append(math.log(d1 / d2) / math.log(h[i] / h[i + 1]))
        else:
            out.append(math.nan)
    return out


def study(sweep_dirs: list[Path], out: Path, reference: Path | None = None) -> pd.DataFrame:
    """Write ``accuracy.csv``, ``report.md`` and ``frontier.png`` into ``out``.
    ``reference``: the sweep whose extrapolation is the reference of every sweep on the
    default mesh (module docstring); None: each sweep is its own reference."""
    fmt.make_output_dir(out)
    frames, lines = [], ["# Accuracy and cost", "",
                         "Generated by `python -m analysis.accuracy` from the sweeps "
                         + ", ".join(f"`{d.name}`" for d in sweep_dirs) + ".", ""]
    common = None
    if reference is not None:
        ref_knob, ref_df = load_sweep(reference)
        common = references(ref_knob, ref_df)
        how = reference_kind(ref_knob)
        lines += [f"Reference of every sweep on the default mesh: `{reference.name}` ({how}): "
                  + ", ".join(f"{q} = {common[q]:.6g}" for q in QOIS)
                  + ". The mesh sweep is its own reference.", ""]
    for d in sweep_dirs:
        knob, df = load_sweep(d)
        if common is not None and knob.column != "mesh.edge":
            refs, how = common, f"`{reference.name}`"
        else:
            refs = references(knob, df)
            how = reference_kind(knob)
        df = with_errors(df, refs)
        frames.append(df)
        lines += [f"## {knob.label} (`{d.name}`)", "",
                  "reference (" + how + "): " + ", ".join(f"{q} = {refs[q]:.6g}" for q in QOIS), ""]
        lines.append("| value | steps | CPU s | " + " | ".join(f"{q} (error)" for q in QOIS) + " |")
        lines.append("|---|---|---|" + "---|" * len(QOIS))
        for _, r in df.iterrows():
            cells = [f"{r[q]:.6g} ({r[f'err_{q}']:.2g})" for q in QOIS]
            lines.append(f"| {r.value:g} | {r.steps} | {r.cpu_s:.1f} | " + " | ".join(cells) + " |")
        lines.append("")
        orders = {q: observed_orders(df, q) for q in QOIS}
        lines.append("observed orders (coarse to fine): " + "; ".join(
            f"{q}: " + ", ".join(f"{o:.2f}" for o in orders[q]) for q in QOIS))
        lines.append("")
        if knob.order is not None and len(df) >= 3:
            lines.append(f"extrapolated (order {knob.order:g}, two finest; error: the change "
                         "from the next coarser pair):")
            lines.append("")
            for q in ("t_pinch", "area_m02", "theta_star"):
                lines.append(f"- {q}: {extrapolate(df, q, knob.order).text(5)}")
            halving = factor_two_levels(df)
            if halving is not None and len(halving) < len(df):
                lines += ["", "the same from the levels a factor 2 apart (" + ", ".join(
                    f"{v:g}" for v in halving.value) + "):", ""]
                for q in ("t_pinch", "area_m02", "theta_star"):
                    lines.append(f"- {q}: {extrapolate(halving, q, knob.order).text(5)}")
            lines.append("")
    table = pd.concat(frames, ignore_index=True)
    table.to_csv(out / "accuracy.csv", index=False)
    (out / "report.md").write_text("\n".join(lines) + "\n")
    frontier_plot(table, out / "frontier.png")
    return table


def frontier_plot(table: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, q in zip(axes.ravel(), QOIS):
        for knob, df in table.groupby("knob", sort=False):
            e = df[f"err_{q}"].to_numpy(float)
            ok = np.isfinite(e) & (e > 0)
            if ok.any():
                ax.loglog(df.cpu_s[ok], e[ok], "o-", label=knob)
        ax.xaxis.set_minor_formatter(NullFormatter())  # decades only: minor labels overlap
        ax.set_xlabel("CPU seconds (Evolver + Python)")
        ax.set_ylabel(f"error in {QOI_LABEL[q]}")
        if q == "max_neck_speed":  # Psi -> 0 at the neck: the speed saturates at v0
            ax.set_title("saturates at $v_0$ in every case (a check, not a knob)", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("What accuracy costs: n = 2/3, stretch 5% (each knob around the default)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.accuracy", description=__doc__.split("\n")[0])
    p.add_argument("--sweeps", type=Path, nargs="+", required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--reference", type=Path, default=None,
                   help="sweep whose extrapolation is the reference of every sweep on the "
                        "default mesh (the study: runs/accuracy_heun_dt)")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    study(args.sweeps, args.out, args.reference)
    print(f"wrote {args.out / 'accuracy.csv'}, {args.out / 'frontier.png'}, {args.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
