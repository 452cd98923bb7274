"""The film between two rings of wire of finite thickness (tori) in Evolver against the
exact free film (:mod:`orchestrate.physics.tube`): neck radius, area, contact angle and
lowest Hessian eigenvalue with their convergence in the edge length, and the critical
separation from the Hessian against the fold of the exact family.

Usage: ``python -m orchestrate.studies.tube_catenoid [--out runs/tube_catenoid]
[--edges 0.1 0.05 0.025] [--cases 0.6:0.1 0.5:0.05 0.65:0.02] [--critical 0.05 0.2]
[--critical-edges 0.1 0.05 0.025] [--tol 1e-6]`` (about 30 CPU seconds at the defaults).
Each mesh level doubles the previous one's rows and columns exactly (the first from
the first edge given), one eighth of the film (mirrors x, y, z). The critical
separation is bisected on "the relaxation converges and the lowest eigenvalue is
positive", starting beyond the exact fold from the fold's film scaled in z onto the
tubes (:func:`orchestrate.physics.tube_mesh.stretch_onto_tubes`).

Writes ``summary.json``: ``convergence`` (per case and level: vertices, neck radius and
its error, area error, max |cos Psi|, eigenvalue and its error against the
Sturm-Liouville eigenvalue of :func:`orchestrate.physics.tube.lowest_eigenvalue`, and
the observed orders between levels) and ``critical`` (per tube radius and edge: the
bracket, ``d_critical``, the exact fold, the eigenvalue at the bracket's stable end) with
``critical_orders`` (the observed orders of its error per tube radius).
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from pathlib import Path

from analysis import runformat as fmt
from orchestrate.files import write_json
from orchestrate.paths import RUNS
from orchestrate.physics.tube import fold, lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import mesh_counts
from orchestrate.studies.tube_static import TubeSolve, solve

log = logging.getLogger(__name__)

EIGHTH = frozenset("xyz")


def convergence(d: float, w: float, edge: float, levels: int = 3) -> dict:
    """The eighth film at ``levels`` meshes, each with twice the rows and columns of the
    one before (the first from ``edge``), against the exact film."""
    exact = tube_catenoid(d, w)
    lam = lowest_eigenvalue(exact)
    rows, cols = mesh_counts(exact, EIGHTH, edge)
    table = []
    for k in range(levels):
        r = solve(TubeSolve(d, w, EIGHTH, edge / 2 ** k, (rows * 2 ** k, cols * 2 ** k)))
        table.append({"edge": edge / 2 ** k, "vertices": r["vertices"], "status": r["status"],
                      "neck_radius": r["neck_radius"], "neck_error": r["neck_error"],
                      "area_error": r["area_norm"] - exact.area_norm,
                      "cos_psi_max": r["cos_psi_max"],
                      "eigenvalue": r["lowest_eigenvalue"],
                      "eigenvalue_error": r["lowest_eigenvalue"] - lam,
                      "evolver_cpu_s": r["evolver_cpu_s"]})
    orders = {key: [_order(a[key], b[key]) for a, b in zip(table, table[1:])]
              for key in ("neck_error", "area_error", "eigenvalue_error")}
    return {"half_separation": d, "tube_radius": w, "exact_neck_radius": exact.neck_radius,
            "exact_area_norm": exact.area_norm, "exact_eigenvalue": lam, "levels": table,
            "orders": orders}


def _order(coarse: float, fine: float) -> float:
    """Observed order between two levels of halved edge: ``log2(|e_coarse| / |e_fine|)``."""
    if not (coarse and fine) or not (math.isfinite(coarse) and math.isfinite(fine)):
        return math.nan
    return math.log2(abs(coarse) / abs(fine))


def stable(d: float, w: float, edge: float, counts: tuple[int, int] | None = None) -> dict:
    """Relax the eighth film at half-separation ``d`` from the nearest exact film; stable
    when the relaxation converges and the lowest eigenvalue is positive."""
    r = solve(TubeSolve(d, w, EIGHTH, edge, counts))
    r["stable"] = bool(r["converged"] and r["lowest_eigenvalue"] > 0)
    return r


def critical(w: float, edge: float, tol: float = 1e-5, width: float = 0.02,
             level: int = 0) -> dict:
    """Bisect the half-separation in ``d_c(w) +- width`` to ``tol`` on :func:`stable`, on
    the mesh of the fold's film at ``edge`` with its rows and columns doubled ``level``
    times (so that levels of one study are exact refinements)."""
    t0 = time.monotonic()
    exact = fold(w)
    rows, cols = mesh_counts(tube_catenoid(exact.half_separation, w), EIGHTH, edge)
    counts = (rows * 2 ** level, cols * 2 ** level)
    edge = edge / 2 ** level
    lo, hi = exact.half_separation - width, exact.half_separation + width
    low, high = stable(lo, w, edge, counts), stable(hi, w, edge, counts)
    if not low["stable"] or high["stable"]:
        raise RuntimeError(f"w = {w}, edge {edge}: [{lo}, {hi}] does not bracket the fold "
                           f"(stable at lo: {low['stable']}, at hi: {high['stable']})")
    probes = 2
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        r = stable(mid, w, edge, counts)
        probes += 1
        log.info("w %g edge %g: d = %.6f %s (lowest eigenvalue %.4g)", w, edge, mid,
                 "stable" if r["stable"] else "unstable", r["lowest_eigenvalue"])
        if r["stable"]:
            lo, low = mid, r
        else:
            hi = mid
    d_c = 0.5 * (lo + hi)
    return {"tube_radius": w, "edge": edge, "vertices": low["vertices"], "bracket": [lo, hi],
            "d_critical": d_c, "exact_d_critical": exact.half_separation,
            "error": d_c - exact.half_separation, "eigenvalue_at_stable_end": low["lowest_eigenvalue"],
            "exact_eigenvalue_at_stable_end": lowest_eigenvalue(tube_catenoid(lo, w)),
            "probes": probes, "seconds": time.monotonic() - t0}


def _case(text: str) -> tuple[float, float]:
    try:
        d, w = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected d:w (two numbers), got {text!r}") from None
    return d, w


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.tube_catenoid",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "tube_catenoid")
    p.add_argument("--edges", type=float, nargs="+", default=[0.1, 0.05, 0.025],
                   help="the first edge and (by their count) the number of levels")
    p.add_argument("--cases", type=_case, nargs="+",
                   default=[(0.6, 0.1), (0.5, 0.05), (0.65, 0.02), (0.65, 0.3)])
    p.add_argument("--critical", type=float, nargs="*", default=[0.05, 0.2])
    p.add_argument("--critical-edges", type=float, nargs="+", default=[0.1, 0.05, 0.025],
                   help="the first edge and (by their count) the number of levels")
    p.add_argument("--tol", type=float, default=1e-6)
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    conv = [convergence(d, w, args.edges[0], len(args.edges)) for d, w in args.cases]
    for c in conv:
        for row in c["levels"]:
            log.info("d %.3f w %.3f edge %.4f  V %5d  neck err %+.3e  area err %+.3e  "
                     "|cos Psi| %.1e  eig %.5f (err %+.2e)", c["half_separation"],
                     c["tube_radius"], row["edge"], row["vertices"], row["neck_error"],
                     row["area_error"], row["cos_psi_max"], row["eigenvalue"],
                     row["eigenvalue_error"])
        log.info("  orders: %s", {k: [round(x, 2) for x in v] for k, v in c["orders"].items()})
    crit = [critical(w, args.critical_edges[0], args.tol, level=k) for w in args.critical
            for k in range(len(args.critical_edges))]
    crit_orders = {str(w): [_order(a["error"], b["error"]) for a, b in zip(rows, rows[1:])]
                   for w in args.critical
                   for rows in [[c for c in crit if c["tube_radius"] == w]]}
    for c in crit:
        log.info("w %.3f edge %.3f  V %5d  d_c %.5f  exact %.5f  error %+.1e", c["tube_radius"],
                 c["edge"], c["vertices"], c["d_critical"], c["exact_d_critical"], c["error"])
    fmt.make_output_dir(args.out)
    write_json(args.out / fmt.SUMMARY, {
        "convergence": conv, "critical": crit, "critical_orders": crit_orders,
        "tolerance": args.tol,
        "method": "one eighth of the film (mirrors x, y, z), SPB free on the tori "
                  "(level-set constraints), hessian_seek to 1e-9 (vertex moves in mean "
                  "edges, cos Psi); lowest eigenvalue of the area Hessian (hessian_normal, "
                  "linear metric, ritz)"})
    print(f"wrote {args.out / fmt.SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
