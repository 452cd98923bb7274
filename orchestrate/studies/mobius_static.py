"""The one-sided (Möbius) film on the standard band's boundary, solved by the Möbius system
(``geometry.kind = "mobius"``): the limit ``w -> 0`` of its tube, its continuation in
the band's half-width ``b`` (the frame parameter) with the SPB free and held, and the
lowest eigenvalue near the film's neck on meshes graded towards it.

Usage: ``python -m orchestrate.studies.mobius_static [--out runs/mobius_static]
[--b 0.5] [--w 0.08 0.04 0.02 0.01] [--edge 0.05] [--widths 0.5 0.6 ... 0.73]
[--continuation-w 0 0.05] [--neck-widths ...] [--neck-meshes 0.05:0 0.05:0.6 ...]``
(``make mobius``). Each film is a scene of the Möbius system relaxed by its static solve
(:func:`orchestrate.systems.mobius.solve_mobius`). A continuation starts each film from
the one before, moved with the ruled band's change, and relaxes it by plain Newton
sweeps, which follow the branch past a loss of stability (the lowest eigenvalue then
negative); it stops at the first film that does not converge.

Writes ``summary.json``: ``limit_w_to_zero`` (the film on the wire and on tubes of
decreasing radius at one ``b``), ``continuation`` (one row per branch and ``b``),
``neck`` (one row per mesh and ``b``: the wire's film on meshes graded towards its neck,
with the lowest eigenvalue and where its mode peaks), ``folds`` (per mesh: where the
branch, followed in small steps, ends, and the fit of its lowest eigenvalue's zero,
:func:`fold`), ``fold_extrapolation`` (the threshold extrapolated in the edge,
:func:`fold_extrapolation`) and ``fold_branches`` (their films).
"""

from __future__ import annotations

import argparse
import logging
import math
import tempfile
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.driver import EvolverError
from orchestrate.files import write_json
from orchestrate.paths import RUNS
from orchestrate.scene import Scene, scene_from_dict
from orchestrate.systems.mobius import FilmStart, datafile, solve_mobius, start_mesh

log = logging.getLogger(__name__)


def mobius_scene(b: float, w: float, edge: float, spb: str = "free", crossed: bool = False,
                 grading: tuple[float, float] = (0.0, 0.0), counts: tuple[int, int] = (0, 0),
                 name: str = "mobius_probe", folder: Path = Path(".")) -> Scene:
    """The scene of the film on the band of half-width ``b`` with a tube of radius ``w``
    (0: the wire) at ``edge`` (or ``counts``: columns, rows); relaxation to 1e-10."""
    data = {"name": name, "geometry": {"kind": "mobius"}, "mesh": {"edge": edge},
            "mobius": {"half_width": b, "tube_radius": w, "spb": spb, "crossed": crossed,
                       "grading_around": grading[0], "grading_across": grading[1],
                       "columns": counts[0], "rows": counts[1]},
            "relax": {"tolerance": 1e-10, "max_iterations": 40}}
    return scene_from_dict(data, folder / f"{name}.toml")


def solve(scene: Scene, start: FilmStart | None = None) -> dict:
    """The scene's film relaxed once (from ``start`` if given)."""
    with tempfile.TemporaryDirectory(prefix="mobius-") as tmp:
        fe = Path(tmp) / "film.fe"
        fe.write_text(datafile(scene, start))
        return solve_mobius(scene, fe, None, start=start)


def row(r: dict, **extra) -> dict:
    """A report without the film's arrays, for summary.json, with the lowest eigenvalue
    with the SPB free and held as numbers of their own (for the tables)."""
    first = {f"lowest_{k}": (r.get(f"eigenvalues_{k}") or [None])[0] for k in ("free", "held")}
    return {**extra, **first,
            **{k: v for k, v in r.items() if k not in ("points", "spb_angles")}}


def continuation(bs: list[float], w: float, edge: float, spb: str = "free",
                 crossed: bool = False, grading: tuple[float, float] = (0.0, 0.0),
                 start: dict | None = None, counts: tuple[int, int] | None = None) -> list[dict]:
    """Follow the film along the half-widths ``bs`` (increasing) on one mesh, the first
    ``b``'s at ``edge`` (or ``counts``; module docstring); ``start``: the film at
    ``bs[0]`` (a row of an earlier continuation on this mesh), not solved again. The rows
    keep the films (``points``); give ``counts`` with ``start``."""
    rows: list[dict] = []
    prev_scene, prev = None, None
    counts = counts or mobius_scene(bs[0], w, edge).mobius.counts(edge)
    if start is not None:
        prev_scene, prev = mobius_scene(bs[0], w, edge, spb, crossed, grading, counts), start
        rows.append(start)
        bs = bs[1:]
    for b in bs:
        scene = mobius_scene(b, w, edge, spb, crossed, grading, counts)
        start = None
        if prev is not None:
            shift = start_mesh(scene).mesh.points - start_mesh(prev_scene).mesh.points
            start = FilmStart(prev["points"] + shift, prev.get("spb_angles"))
        try:
            r = solve(scene, start)
        except (EvolverError, ValueError) as exc:
            log.info("b = %g: the solve failed: %s", b, str(exc).splitlines()[0])
            break
        rows.append(r)
        log.info("w %.3f b %.4f V %5d area %.6f lowest %.4f (held %.4f) crossing %.4f %s", w,
                 b, r["vertices"], r["area"], r["lowest_eigenvalue"],
                 (r["eigenvalues_held"] or [math.nan])[0], r["axis_crossing"] or math.nan,
                 "" if r["converged"] else f"NOT CONVERGED ({r['status']})")
        if not r["converged"]:
            break
        prev_scene, prev = scene, r
    return rows


def fold(w: float, edge: float, spb: str = "free", coarse: tuple[float, ...] = (0.5, 0.6, 0.65, 0.68),
         step: float = 0.0025, b_max: float = 0.76, tol: float = 2.5e-4,
         keep_last: bool = False) -> dict:
    """Where the film's branch ends on one mesh (the first ``b``'s at ``edge``): continued
    through ``coarse``, then by ``step`` until a film does not converge or ``b_max``;
    the end bracketed to ``tol`` by bisection from the last film that converged. Near a
    fold the lowest eigenvalue vanishes as ``sqrt(b_f - b)``: ``b_fold_fit`` is the zero
    of a line through ``lambda^2`` at the last three films, ``b_fold_fit_in_bracket``
    whether it falls where the branch ends (a fold) or not (a branch that ends for
    another reason, or a minimum of the eigenvalue above zero). ``keep_last``: the last
    film that converged (with its ``points``) as ``last_film``, the mesh as ``counts``."""
    bs = list(coarse) + [round(coarse[-1] + step * k, 10)
                         for k in range(1, int(round((b_max - coarse[-1]) / step)) + 1)]
    counts = mobius_scene(bs[0], w, edge).mobius.counts(edge)
    rows = continuation(bs, w, edge, spb, counts=counts)
    good = [r for r in rows if r["converged"]]
    out = {"tube_radius": w, "edge": edge, "spb": spb, "vertices": good[-1]["vertices"],
           "counts": list(counts), "branch": [row(r) for r in rows]}
    if len(good) == len(bs):
        out.update(b_last=good[-1]["half_width"], b_failed=None, b_fold_fit=None,
                   b_fold_fit_in_bracket=False, **_minimum(good))
        if keep_last:
            out["last_film"] = good[-1]
        return out
    lo, hi = good[-1]["half_width"], rows[len(good)]["half_width"]
    last = good[-1]
    while hi - lo > tol:  # from the last film that converged
        mid = 0.5 * (lo + hi)
        r = continuation([lo, mid], w, edge, spb, start=last, counts=counts)
        if len(r) == 2 and r[1]["converged"]:
            lo, last = mid, r[1]
            good.append(r[1])
        else:
            hi = mid
    tail = sorted(good, key=lambda r: r["half_width"])[-3:]
    b = np.array([r["half_width"] for r in tail])
    lam2 = np.array([r["lowest_eigenvalue"] for r in tail]) ** 2
    slope, icpt = np.polyfit(b, lam2, 1)
    b_fit = float(-icpt / slope) if slope < 0 else None
    out.update(b_last=lo, b_failed=hi, lowest_eigenvalue_last=last["lowest_eigenvalue"],
               held_eigenvalue_last=last["eigenvalues_held"][0],
               b_fold_fit=b_fit,
               b_fold_fit_in_bracket=bool(b_fit is not None and lo - tol <= b_fit <= hi + tol),
               **_minimum(good))
    out["branch"] = [row(r) for r in sorted(good, key=lambda r: r["half_width"])]
    if keep_last:
        out["last_film"] = last
    return out


def fold_extrapolation(folds: list[dict]) -> list[dict]:
    """Per tube radius, the fold ``b_f(h) = b_f + C h^2`` through the fits of the meshes
    that fold (least squares, ``h`` the edge), and the same with the order ``p`` free
    when four or more meshes fold: the continuum's threshold and how far the assumed
    order moves it."""
    from scipy.optimize import curve_fit

    out = []
    for w in sorted({f["tube_radius"] for f in folds}):
        fits = [(f["edge"], f["b_fold_fit"]) for f in folds
                if f["tube_radius"] == w and f["b_fold_fit_in_bracket"]]
        if len(fits) < 2:
            out.append({"tube_radius": w, "meshes": len(fits), "b_fold": None})
            continue
        h, b = np.array(fits).T
        (b0, c), _ = curve_fit(lambda x, b0, c: b0 + c * x ** 2, h, b)
        row = {"tube_radius": w, "meshes": len(fits), "edges": h.tolist(), "b_fold": float(b0),
               "c_h2": float(c), "b_finest": float(b[np.argmin(h)])}
        if len(fits) >= 4:
            (b1, c1, p1), _ = curve_fit(lambda x, b0, c, p: b0 + c * x ** p, h, b,
                                        p0=[b0, c, 2.0], maxfev=20000)
            row.update(b_fold_free_order=float(b1), order=float(p1))
        out.append(row)
    return out


def _minimum(films: list[dict]) -> dict:
    """The smallest lowest eigenvalue along a branch, and where."""
    k = int(np.argmin([r["lowest_eigenvalue"] for r in films]))
    return {"lowest_eigenvalue_min": films[k]["lowest_eigenvalue"],
            "b_at_min": films[k]["half_width"]}


def _mesh(text: str) -> tuple[float, float, bool]:
    """``edge:grading[:crossed]``: a mesh of the neck study."""
    try:
        parts = text.split(":")
        return float(parts[0]), float(parts[1]), len(parts) > 2 and parts[2] == "crossed"
    except (ValueError, IndexError):
        raise argparse.ArgumentTypeError(f"expected edge:grading[:crossed], got {text!r}") from None


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.mobius_static",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "mobius_static")
    p.add_argument("--b", type=float, default=0.5, help="half-width of the w -> 0 table")
    p.add_argument("--w", type=float, nargs="+", default=[0.08, 0.04, 0.02, 0.01])
    p.add_argument("--edge", type=float, default=0.05)
    p.add_argument("--widths", type=float, nargs="+",
                   default=[0.5, 0.6, 0.65, 0.68, 0.7, 0.71, 0.715, 0.72, 0.725, 0.73],
                   help="half-widths of the continuation (increasing)")
    p.add_argument("--continuation-w", type=float, nargs="+", default=[0.0, 0.05])
    p.add_argument("--neck-widths", type=float, nargs="*",
                   default=[0.5, 0.6, 0.65, 0.68, 0.7, 0.71, 0.715, 0.72, 0.725, 0.73])
    p.add_argument("--neck-meshes", type=_mesh, nargs="*",
                   default=[(0.05, 0.0, False), (0.05, 0.6, False)],
                   help="edge:grading[:crossed] (grading both around and across)")
    p.add_argument("--fold-edges", type=float, nargs="*",
                   default=[0.05, 0.035, 0.025, 0.02, 0.0175, 0.015],
                   help="meshes on which the wire's branch is followed to its end")
    p.add_argument("--fold-tube", type=float, nargs="*", default=[0.05],
                   help="tube radii whose free-SPB branch is followed to its end")
    p.add_argument("--fold-tube-edges", type=float, nargs="*", default=[0.025, 0.02, 0.0175, 0.015])
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    wire = solve(mobius_scene(args.b, 0.0, args.edge))
    limit = [row(wire, area_deficit_over_w=None)]
    for w in args.w:
        r = solve(mobius_scene(args.b, w, args.edge))
        limit.append(row(r, area_deficit_over_w=(wire["area"] - r["area"]) / w))
        log.info("b %.3f w %.3f V %5d area %.6f (wire - area)/w %.4f |cos Psi| %.1e lowest "
                 "free %.4f held %.4f", args.b, w, r["vertices"], r["area"],
                 (wire["area"] - r["area"]) / w, r["cos_psi_max"], r["eigenvalues_free"][0],
                 r["eigenvalues_held"][0])
    branches = []
    for w in args.continuation_w:
        branches += [row(r, branch=f"w = {w:g}") for r in continuation(args.widths, w, args.edge)]
    neck = []
    for edge, g, crossed in args.neck_meshes:
        rows = continuation(args.neck_widths, 0.0, edge, crossed=crossed, grading=(g, g))
        neck += [row(r, mesh=f"edge {edge:g}, grading {g:g}" + (", crossed" if crossed else ""),
                     grading=g, crossed=crossed) for r in rows]
    folds = [fold(0.0, edge) for edge in args.fold_edges]
    folds += [fold(w, edge) for w in args.fold_tube for edge in args.fold_tube_edges]
    for f in folds:
        log.info("fold: w %g edge %g V %d: branch to b = %.5f (failed at %s), fit %s, lowest "
                 "min %.4f at b = %.4f", f["tube_radius"], f["edge"], f["vertices"], f["b_last"],
                 f["b_failed"], f["b_fold_fit"], f["lowest_eigenvalue_min"], f["b_at_min"])
    fmt.make_output_dir(args.out)
    write_json(args.out / fmt.SUMMARY, {
        "edge": args.edge, "limit_w_to_zero": limit, "continuation": branches, "neck": neck,
        "folds": [{k: v for k, v in f.items() if k != "branch"} for f in folds],
        "fold_extrapolation": fold_extrapolation(folds),
        "fold_branches": [dict(r, fold_edge=f["edge"]) for f in folds for r in f["branch"]]})
    print(f"wrote {args.out / fmt.SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
