"""Benchmark: the project's standard preset against a naive friction-law loop.

Usage: ``python -m orchestrate.studies.bench_naive [--out runs/bench] [--reference RUN_DIR]
[--scene FILE --dt DT]`` (``make bench-naive``; about 14 minutes). Both runs use the
default scene (n = 2/3, stretch 5%; ``--scene``: another) at the standard mesh, on this
machine, one after the other:

* ``standard``: the ``standard`` preset (adaptive Heun-Euler, Newton relaxation; with
  ``--scene``, that scene's own preset);
* ``naive``: explicit Euler at the published ``dt = 1e-3`` (``--dt``) relaxing by plain gradient
  steps only (``g``, 10 per sweep), checked every step to the same tolerance as the
  standard preset, at most ``--naive-sweeps`` (10) sweeps per step, no health checks
  (it never reaches the tolerance, and its first step already fails the dissipation
  balance: a plain loop has neither).

Errors in ``t_pinch`` and ``theta*`` are against ``--reference`` (default: the finest case
of ``runs/accuracy_heun_dt``, Heun at dt = 1e-3 on the same mesh, converged in time to
~1e-6 in ``t_pinch`` by the accuracy study), or such a run made here if there is none.
Writes ``naive_vs_standard.json``:
``cpu_s_standard``, ``cpu_s_naive``, ``ratio``, the errors, and whether the naive loop
reached the standard's error at all (if not, the ratio is a lower bound: it spent that
CPU time for a larger error).
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import sys
from pathlib import Path

from analysis.kernel import runformat as fmt
from orchestrate.evolver.driver import die_with_parent
from orchestrate.paths import ROOT, RUNS
from orchestrate.files import write_json
from orchestrate.scene import load_scene, scene_variant

log = logging.getLogger(__name__)
BASE = RUNS / "hemicatenoid_n23_s5.toml"


def _run(name: str, changes: dict, out: Path, base: Path = BASE) -> Path:
    path = scene_variant(base, changes, name, out / f"{name}.toml")
    run_dir = out / name
    done = run_dir / fmt.SUMMARY
    if done.exists() and json.loads(done.read_text())["status"] == "ok":
        log.info("%s: already done", name)
        return run_dir
    subprocess.run([sys.executable, "-m", "orchestrate", "run", str(path), "--out", str(run_dir),
                    "--quiet", "--force"], cwd=ROOT, check=False, preexec_fn=die_with_parent)
    return run_dir


def _qois(run_dir: Path) -> dict:
    from analysis.accuracy import qois

    return qois(run_dir)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.bench_naive",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "bench")
    p.add_argument("--reference", type=Path)
    p.add_argument("--naive-sweeps", type=int, default=10)
    p.add_argument("--scene", type=Path, default=BASE, help="the scene (default: the "
                   "default scene; make smoke: its quick twin)")
    p.add_argument("--dt", type=float, default=1e-3, help="the naive loop's Euler step "
                   "(default the published 1e-3)")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    work = args.out / "naive_vs_standard"
    fmt.make_output_dir(work)
    ref_dir = args.reference
    if ref_dir is None:
        finest = RUNS / "accuracy_heun_dt" / "dt=0.001"
        ref_dir = finest if (finest / fmt.SUMMARY).exists() else \
            _run("reference", {"time": {"integrator": "heun", "dt": 1e-3}}, work, args.scene)
    standard = _run("standard", {}, work, args.scene)
    tol = load_scene(args.scene).relax.tolerance
    naive = _run("naive", {"time": {"integrator": "euler", "dt": args.dt},
                           "relax": {"method": "g", "g_steps": 10, "check_every": 1,
                                     "tolerance": tol, "max_iterations": args.naive_sweeps},
                           "health": {"enabled": False}},
                 work, args.scene)
    ref, std, nav = _qois(ref_dir), _qois(standard), _qois(naive)
    err = {name: {q: abs(r[q] - ref[q]) for q in ("t_pinch", "theta_star")}
           for name, r in (("standard", std), ("naive", nav))}
    reached = all(err["naive"][q] <= err["standard"][q] for q in err["naive"])
    result = {
        "cpu_s_standard": std["cpu_s"], "cpu_s_naive": nav["cpu_s"],
        "ratio": nav["cpu_s"] / std["cpu_s"],
        "naive_reached_standard_error": reached,
        "ratio_is": "at equal error" if reached else
                    "a lower bound: the naive loop spent this for a larger error",
        "errors": err, "reference": str(ref_dir), "reference_values": {
            q: ref[q] for q in ("t_pinch", "theta_star")},
        "standard": {k: std[k] for k in ("t_pinch", "theta_star", "steps", "status")},
        "naive": {k: nav[k] for k in ("t_pinch", "theta_star", "steps", "status")},
        "scene": str(args.scene),
        "naive_settings": {"integrator": "euler", "dt": args.dt, "relax": "g x10 per sweep",
                           "tolerance": tol, "max_sweeps_per_step": args.naive_sweeps},
    }
    write_json(args.out / "naive_vs_standard.json", result)
    print(f"naive / standard CPU = {result['ratio']:.1f} ({result['ratio_is']}); "
          f"wrote {args.out / 'naive_vs_standard.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
