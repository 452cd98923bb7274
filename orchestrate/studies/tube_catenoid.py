"""The film between two rings of wire of finite thickness (tori), solved by the static
catenoid system (``[rings] tube_radius``), against the exact free film
(:mod:`orchestrate.physics.tube`): neck radius, area, contact angle and lowest Hessian
eigenvalue with their convergence in the edge length, and the critical separation from
the Hessian against the fold of the exact family.

Usage: ``python -m orchestrate.studies.tube_catenoid [--out runs/tube_catenoid]
[--edges 0.1 0.05 0.025] [--cases 0.6:0.1 0.5:0.05 0.65:0.02 0.65:0.3] [--critical 0.05 0.2]
[--critical-edges 0.1 0.05 0.025] [--tol 1e-6]`` (``make tube-catenoid``). One eighth of
the film (mirrors x, y, z); each mesh level doubles the previous one's rows and columns
exactly (the first from the first edge given), so the levels are refinements of one
mesh. Each film is a scene of the catenoid system relaxed by its static solve
(:func:`orchestrate.systems.catenoid.relax_static`, plain Newton sweeps to 1e-9) from a
datafile of that mesh. The critical separation is bisected on "the relaxation converges
and the lowest eigenvalue is positive"; beyond the exact fold the start is the fold's
film stretched in ``z`` (``stretch.factor``, which moves the tubes with it), where no
film exists and the relaxation does not converge.

Writes ``summary.json``: ``convergence`` (one row per case and level: vertices, neck
radius and its error, area error, max ``|cos Psi|``, eigenvalue and its error against
the exact second variation's, :func:`orchestrate.physics.tube.lowest_eigenvalue`),
``orders`` (the observed orders between levels, per case, as text), ``critical`` (per
tube radius and level: the bracket, ``d_critical``, the exact fold, its error, the
eigenvalue at the bracket's stable end) and ``critical_orders`` (per tube radius).
"""

from __future__ import annotations

import argparse
import logging
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.driver import EvolverError
from orchestrate.evolver.render import render_scene
from orchestrate.files import write_json
from orchestrate.paths import RUNS
from orchestrate.physics.spb import SpbError
from orchestrate.physics.tube import fold, lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import mesh_counts, tube_catenoid_mesh
from orchestrate.scene import scene_from_dict
from orchestrate.systems.catenoid import relax_static

log = logging.getLogger(__name__)

EIGHTH = frozenset("xyz")


def solve(d: float, w: float, counts: tuple[int, int], start: float | None = None,
          workdir: Path | None = None) -> dict:
    """The eighth film between tubes of radius ``w`` at tube centres ``z = +-d`` (R),
    meshed with ``counts`` (rows, columns) on the exact free film at ``start`` (default
    ``d``) and stretched onto ``d``, relaxed by the catenoid system's static solve."""
    start = d if start is None else start
    data = {"geometry": {"half_separation": start}, "rings": {"tube_radius": w},
            "symmetry": {"mirrors": sorted(EIGHTH)}, "stretch": {"factor": d / start - 1.0},
            "relax": {"method": "hessian", "tolerance": 1e-9, "max_iterations": 40}}
    shape = tube_catenoid(start, w)
    with tempfile.TemporaryDirectory(prefix="tube-") as tmp:
        wd = Path(workdir or tmp)
        scene = scene_from_dict({**data, "name": "tube_probe"}, wd / "tube_probe.toml")
        fe = wd / "tube_probe.fe"
        mesh = tube_catenoid_mesh(shape, EIGHTH, counts=counts)
        fe.write_text(render_scene(scene, mesh, zring=start,
                                   start=f"the exact free film at d/R = {start!r}, "
                                         f"{counts[0]} x {counts[1]} cells"))
        try:
            with np.errstate(invalid="ignore", divide="ignore"):  # a film running away
                report = relax_static(scene, fe, None)
        except (EvolverError, SpbError, ValueError) as exc:  # the film ran away
            log.info("d = %.7f w = %g: the relaxation failed: %s", d, w,
                     str(exc).splitlines()[0])
            return {"status": f"failed: {str(exc).splitlines()[0]}", "stable": False,
                    "vertices": len(mesh.points), "lowest_eigenvalue": math.nan}
    report["stable"] = bool(report["status"] == "ok" and report["lowest_eigenvalue"] > 0)
    return report


def convergence(d: float, w: float, edge: float, levels: int = 3) -> dict:
    """The eighth film at ``levels`` meshes, each with twice the rows and columns of the
    one before (the first from ``edge``), against the exact film."""
    exact = tube_catenoid(d, w)
    lam = lowest_eigenvalue(exact)
    rows, cols = mesh_counts(exact, EIGHTH, edge)
    table = []
    for k in range(levels):
        r = solve(d, w, (rows * 2 ** k, cols * 2 ** k))
        table.append({"half_separation": d, "tube_radius": w, "edge": edge / 2 ** k,
                      "vertices": r["vertices"], "status": r["status"],
                      "neck_radius": r["neck_radius"],
                      "neck_error": r["neck_radius"] - exact.neck_radius,
                      "area_error": r["area_norm"] - exact.area_norm,
                      "cos_psi_max": max(abs(r["cos_psi_min"]), abs(r["cos_psi_max"])),
                      "eigenvalue": r["lowest_eigenvalue"], "exact_eigenvalue": lam,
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


def critical(w: float, edge: float, tol: float = 1e-6, width: float = 0.02,
             level: int = 0) -> dict:
    """Bisect the half-separation in ``d_c(w) +- width`` to ``tol`` on stability, on the
    mesh of the fold's film at ``edge`` with its rows and columns doubled ``level`` times
    (so that the levels of one study are exact refinements); beyond the fold the start
    is the fold's film stretched onto the tubes."""
    t0 = time.monotonic()
    exact = fold(w)
    rows, cols = mesh_counts(tube_catenoid(exact.half_separation, w), EIGHTH, edge)
    counts = (rows * 2 ** level, cols * 2 ** level)

    def probe(d: float) -> dict:
        return solve(d, w, counts, start=min(d, exact.half_separation * (1 - 1e-12)))

    lo, hi = exact.half_separation - width, exact.half_separation + width
    low, high = probe(lo), probe(hi)
    if not low["stable"] or high["stable"]:
        raise RuntimeError(f"w = {w}, level {level}: [{lo}, {hi}] does not bracket the fold "
                           f"(stable at lo: {low['stable']}, at hi: {high['stable']})")
    probes = 2
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        r = probe(mid)
        probes += 1
        log.info("w %g level %d: d = %.7f %s (lowest eigenvalue %.4g)", w, level, mid,
                 "stable" if r["stable"] else "unstable", r["lowest_eigenvalue"])
        if r["stable"]:
            lo, low = mid, r
        else:
            hi = mid
    d_c = 0.5 * (lo + hi)
    return {"tube_radius": w, "edge": edge / 2 ** level, "vertices": low["vertices"],
            "bracket": [lo, hi], "d_critical": d_c, "exact_d_critical": exact.half_separation,
            "error": d_c - exact.half_separation,
            "eigenvalue_at_stable_end": low["lowest_eigenvalue"],
            "exact_eigenvalue_at_stable_end": lowest_eigenvalue(tube_catenoid(lo, w)),
            "probes": probes, "seconds": time.monotonic() - t0}


def _orders_text(orders: list[float]) -> str:
    """Observed orders between successive levels, as the docs print them."""
    return ", ".join(f"{p:.2f}" for p in orders)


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
        log.info("w %.3f edge %.4f  V %5d  d_c %.6f  exact %.7f  error %+.2e", c["tube_radius"],
                 c["edge"], c["vertices"], c["d_critical"], c["exact_d_critical"], c["error"])
    fmt.make_output_dir(args.out)
    write_json(args.out / fmt.SUMMARY, {
        "convergence": [row for c in conv for row in c["levels"]],
        "orders": [{"half_separation": c["half_separation"], "tube_radius": c["tube_radius"],
                    "exact_neck_radius": c["exact_neck_radius"],
                    **{k: _orders_text(v) for k, v in c["orders"].items()}} for c in conv],
        "critical": crit,
        "critical_orders": [{"tube_radius": float(w), "orders": _orders_text(v)}
                            for w, v in crit_orders.items()],
        "tolerance": args.tol,
        "method": "one eighth of the film (mirrors x, y, z), SPB free on the torus "
                  "tube_top (a level-set constraint), the catenoid system's static solve "
                  "(plain Newton sweeps to 1e-9 in vertex moves over mean edges and in cos "
                  "Psi); lowest eigenvalue of the area Hessian (normal motions, linear "
                  "metric, ritz)"})
    print(f"wrote {args.out / fmt.SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
