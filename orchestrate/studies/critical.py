"""The critical half-separation of the catenoid, from the lowest Hessian eigenvalue.

Usage: ``python -m orchestrate.studies.critical [--out runs/critical] [--edges 0.1 0.05 0.025]``
(``make critical``; about 4 CPU s). For each mesh level the film (one eighth of the
catenoid, mirrors x, y, z) is relaxed at a trial ``d/R`` on the stable branch and the
lowest eigenvalue of the area Hessian is computed; ``d`` is *stable* when relaxation
converges and the eigenvalue is positive. Bisection on that sign brackets the fold
``d_c`` to ``--tol`` (default 1e-4 in d/R). Beyond the exact fold the start is the
critical catenoid stretched in ``z``: when no discrete stable film exists there the
neck runs away, and the relaxation either does not converge or ends with the neck
pinched at the axis (status "neck pinched", no eigenvalue: the Hessian of a pinched
film is singular); both count as unstable (``status_above`` in the table says which).

Writes ``summary.json``: ``d_critical`` (finest mesh), ``d_critical_extrapolated``
(Richardson, assuming O(h^2)), ``exact`` (0.6627434193) and ``table`` (per mesh level:
edge, vertices, d_c, error, eigenvalues at the bracket, seconds).
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

from analysis.kernel import runformat as fmt
from orchestrate.physics.catenoid import D_CRITICAL
from orchestrate.paths import RUNS
from orchestrate.systems import initial_datafile
from orchestrate.files import write_json
from orchestrate.scene import scene_from_dict
from orchestrate.systems.catenoid import relax_static

log = logging.getLogger(__name__)


#: The film probed by default: one eighth of the catenoid.
EIGHTH_CATENOID = {"symmetry": {"mirrors": ["x", "y", "z"]}}


def _probe_table(base: dict, stretch: float) -> dict:
    """A copy of the scene table ``base`` as a static probe: no friction or stop, stretched
    by ``stretch``, relaxed by Newton with line search to 1e-9."""
    data = {k: (dict(v) if isinstance(v, dict) else v)
            for k, v in base.items() if k not in ("friction", "stop")}
    data.update(stretch={"factor": stretch})
    data["relax"] = {"method": "hessian_seek", "tolerance": 1e-9, "max_iterations": 40}
    return data


def _stability(data: dict, name: str, workdir: Path) -> dict:
    """Render and relax the probe table ``data``; ``stable`` when the relaxation converged
    and the lowest Hessian eigenvalue is positive."""
    scene = scene_from_dict({**data, "name": name}, workdir / f"{name}.toml")
    fe = workdir / f"{name}.fe"
    fe.write_text(initial_datafile(scene))
    report = relax_static(scene, fe, None)
    report["stable"] = bool(report["status"] == "ok" and report["lowest_eigenvalue"] > 0)
    return report


def probe(d: float, edge: float | None, workdir: Path, base: dict | None = None) -> dict:
    """Relax the film of ``base`` (a scene table, default the eighth catenoid; its SPB,
    if any, free) at half-separation ``d`` (in R) and report its stability."""
    start = min(d, D_CRITICAL * (1 - 1e-9))
    data = _probe_table(base or EIGHTH_CATENOID, d / start - 1.0)
    data["geometry"] = {**data.get("geometry", {}), "half_separation": start}
    data["mesh"] = {**data.get("mesh", {}), **({"edge": edge} if edge else {})}
    return _stability(data, "critical_probe", workdir)


def critical_separation(edge: float | None, lo: float = 0.60, hi: float = 0.70,
                        tol: float = 1e-4, workdir: Path | None = None,
                        base: dict | None = None) -> dict:
    """Bisect ``[lo, hi]`` (stable at ``lo``, unstable at ``hi``) to ``tol`` in d/R, for
    the film of ``base`` (default the eighth catenoid) at mesh ``edge`` (None: base's)."""
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        wd = Path(workdir or tmp)
        low, high = probe(lo, edge, wd, base), probe(hi, edge, wd, base)
        if not low["stable"] or high["stable"]:
            raise RuntimeError(f"edge {edge}: [{lo}, {hi}] does not bracket the fold "
                               f"(stable at lo: {low['stable']}, at hi: {high['stable']})")
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            r = probe(mid, edge, wd, base)
            log.info("edge %g: d = %.6f %s (%s, lowest eigenvalue %s)", edge, mid,
                     "stable" if r["stable"] else "unstable", r["status"],
                     r.get("lowest_eigenvalue"))
            if r["stable"]:
                lo, low = mid, r
            else:
                hi, high = mid, r
    d_c = 0.5 * (lo + hi)
    return {"edge": low["edge"], "vertices": low["vertices"], "d_critical": d_c,
            "bracket": [lo, hi], "error": d_c - D_CRITICAL,
            "eigenvalue_below": low["lowest_eigenvalue"],
            "eigenvalue_above": high.get("lowest_eigenvalue"), "status_above": high["status"],
            "seconds": time.monotonic() - t0}


def probe_stretch(factor: float, workdir: Path, base: dict) -> dict:
    """Relax the film of the scene table ``base`` as a run starts it (meshed at its
    ``half_separation``, stretched by ``factor``), with its SPB free, and report its
    stability: the same discrete film the friction loop starts from."""
    return _stability(_probe_table(base, factor), "critical_stretch_probe", workdir)


def critical_stretch(base: dict, lo: float = 0.0, hi: float = 0.05, tol: float = 1e-5,
                     workdir: Path | None = None) -> dict:
    """Bisect the stretch factor in ``[lo, hi]`` (stable at ``lo``, unstable at ``hi``)
    to ``tol`` for the film of the scene table ``base``; ``d_critical`` is the
    half-separation at the fold, ``d0 (1 + factor)``, of this discrete film."""
    t0 = time.monotonic()
    d0 = float(base.get("geometry", {}).get("half_separation", 0.65))
    with tempfile.TemporaryDirectory() as tmp:
        wd = Path(workdir or tmp)
        if not probe_stretch(lo, wd, base)["stable"] or probe_stretch(hi, wd, base)["stable"]:
            raise RuntimeError(f"stretch [{lo}, {hi}] does not bracket the fold")
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            r = probe_stretch(mid, wd, base)
            log.info("stretch %.6f: d = %.6f %s", mid, d0 * (1 + mid),
                     "stable" if r["stable"] else "unstable")
            lo, hi = (mid, hi) if r["stable"] else (lo, mid)
    f_c = 0.5 * (lo + hi)
    return {"stretch_critical": f_c, "d_critical": d0 * (1 + f_c), "bracket": [lo, hi],
            "seconds": time.monotonic() - t0}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.critical", description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "critical")
    p.add_argument("--edges", type=float, nargs="+", default=[0.1, 0.05, 0.025])
    p.add_argument("--tol", type=float, default=1e-4)
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    table = [critical_separation(h, tol=args.tol) for h in sorted(args.edges, reverse=True)]
    for row in table:
        log.info("edge %.4f  vertices %5d  d_c %.5f  error %+.2e  (%.1f s)", row["edge"],
                 row["vertices"], row["d_critical"], row["error"], row["seconds"])
    fine, coarse = table[-1], table[-2] if len(table) > 1 else None
    extrapolated = None
    if coarse is not None:
        ratio = (coarse["edge"] / fine["edge"]) ** 2
        extrapolated = (ratio * fine["d_critical"] - coarse["d_critical"]) / (ratio - 1)
    fmt.make_output_dir(args.out)
    write_json(args.out / fmt.SUMMARY, {
        "d_critical": fine["d_critical"], "d_critical_extrapolated": extrapolated,
        "exact": D_CRITICAL, "tolerance": args.tol, "table": table,
        "method": "bisection on the sign of the lowest area-Hessian eigenvalue (hessian_normal, "
                  "linear metric), eighth of the catenoid, stable-branch start",
    })
    print(f"d_critical = {fine['d_critical']:.5f} (exact {D_CRITICAL:.7f}); "
          f"wrote {args.out / fmt.SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
