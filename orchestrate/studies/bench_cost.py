"""Benchmark: what one time step costs, against the floor, from 300 to ~20 000 vertices.

Usage: ``python -m orchestrate.studies.bench_cost [--out runs/bench] [--edges ...]
[--steps 300] [--scenes | --no-scenes]`` (``make bench-cost``; about 15 minutes with
the scenes, ``--no-scenes`` about 6). Each level is the default scene (n = 2/3,
stretch 5%, the standard preset) at one initial edge length (``edge_max = 1.5 edge``,
``spb_edge_max = 0.75 edge``), run in its own process for ``--steps`` steps (fewer above
2000 vertices, so that every level costs about the same); the costs are those of the
steps alone, after the start (relaxation, stretch, first checkpoint). Per level:

* ``sweeps_per_step`` and ``relaxations_per_step``: Newton sweeps Evolver made per
  step, and those the integrator needs (one per evaluation of the SPB velocity: one per
  step for ``ab2``, two for Heun, plus two per rejected attempt);
* ``sweep_s``: Evolver CPU seconds of one sweep (``relax_hessian``) on the level's film;
* ``floor_per_step_s = relaxations_per_step * sweep_s``: no step can cost less;
* ``evolver_per_step_s`` (Evolver CPU, from /proc), ``python_per_step_s`` (this
  process's CPU, getrusage), ``pipe_per_step_s`` (wall seconds waited for Evolver beyond
  its CPU seconds: the pipe and, on a shared machine, the scheduler);
* ``outside_evolver_share``: wall time not spent waiting for Evolver, and its CPU
  estimate ``python / (python + evolver)`` (what the wall share is on a quiet machine,
  where the two processes take turns on one core each);
* ``evolver_rss_mb``, ``python_rss_mb``: peak resident memory.

The log-log slope of CPU per step (and of ``sweep_s``) against vertices over the levels
above 1000 vertices is the growth exponent. With ``--scenes`` the three timed scenes
run whole: the default scene, the n = 1/2 scene, the published scheme
(``hemicatenoid_n23_s5_paper``). Writes ``cost.csv`` (levels), ``cost.json`` (levels,
scenes, targets), ``cost.md`` (the targets, met or not) and ``cost.png``/``.pdf``.

Wall seconds are only meaningful on a quiet machine: on a shared one every number here
is CPU seconds, and the wall columns (``outside_evolver_share``, the scenes' ``wall_s``)
must be re-measured with this same command when nothing else runs.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.driver import die_with_parent
from orchestrate.files import write_atomic, write_json
from orchestrate.paths import ROOT, RUNS
from orchestrate.evolver.session import Session
from orchestrate.run.engine import Engine, Hooks
from orchestrate.run.rundir import RunDir
from orchestrate.scene import load_scene, scene_variant
from orchestrate.systems import system_for

log = logging.getLogger(__name__)
BASE = RUNS / "hemicatenoid_n23_s5.toml"
STYLE = ROOT / "analysis" / "figures" / "spb.mplstyle"
EDGES = (0.08, 0.056, 0.04, 0.028, 0.02, 0.014, 0.01, 0.0085)
#: the timed scenes and their targets (wall seconds on a quiet machine)
SCENES = {"hemicatenoid_n23_s5": 12.0, "hemicatenoid_n12_s5": 15.0,
          "hemicatenoid_n23_s5_paper": 60.0}
OUTSIDE_TARGET, FLOOR_TARGET = 0.05, 1.5


def _python_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _peak_rss_mb(pid: int) -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


class _Timed(Hooks):
    """Notes a run's costs once the start is over (after the first checkpoint, when
    the loop's own Evolver is open) and at its end, with one sweep timed on the film
    where the steps ended, and Evolver's peak memory at every close."""

    def __init__(self):
        self.mark: dict | None = None
        self.end: dict | None = None
        self.sweep_s = math.nan
        self.evolver_rss_mb = 0.0

    @staticmethod
    def _totals(engine: Engine) -> dict:
        ev = engine.session.evolver
        s = engine.state
        return {"evolver_cpu": s.evolver_cpu_s + ev.cpu_seconds(),
                "wait": s.evolver_wait_s + ev.wait_s, "python": _python_cpu(),
                "wall": time.monotonic(), "sweeps": s.sweeps + engine.session.surface.sweeps,
                "step": s.step}

    def started(self, engine: Engine) -> None:
        self.mark = self._totals(engine)

    def closing(self, engine: Engine) -> None:
        session = engine.session
        if session.evolver.pid:
            self.evolver_rss_mb = max(self.evolver_rss_mb, _peak_rss_mb(session.evolver.pid))
        if self.mark is not None and engine.state.status != "running":
            self.end = self._totals(engine)
            self.sweep_s = _one_sweep(session, engine.scene)


def measure_level(edge: float, steps: int, workdir: Path) -> dict:
    """One level, in this process: ``steps`` steps of the default scene at ``edge``."""
    path = scene_variant(BASE, {"mesh": {"edge": edge, "edge_max": 1.5 * edge,
                                         "spb_edge_max": 0.75 * edge},
                                "stop": {"max_steps": steps}},
                         f"cost_edge{edge}", workdir / f"cost_{edge}.toml")
    scene = load_scene(path)
    run = _Timed()
    with RunDir(workdir / f"cost_{edge}", force=True) as rd:
        Engine(system_for(scene), rd, hooks=(run,)).run()
    a, b = run.mark, run.end
    n = b["step"] - a["step"]
    ts = _read_csv(rd.path / fmt.TIMESERIES)
    steps_ts = ts[ts["step"] > a["step"]]
    rejected = float(steps_ts["rejected"].sum())
    per_eval = 2 if scene.time.integrator in ("heun", "adaptive") else 1
    relaxations = (n * per_eval + 2 * rejected) / n
    sweep_s = run.sweep_s
    ev = (b["evolver_cpu"] - a["evolver_cpu"]) / n
    py = (b["python"] - a["python"]) / n
    wait = (b["wait"] - a["wait"]) / n
    wall = (b["wall"] - a["wall"]) / n
    return {"edge": edge, "vertices": float(steps_ts["vertices"].mean()), "steps": n,
            "integrator": scene.time.integrator,
            "sweeps_per_step": (b["sweeps"] - a["sweeps"]) / n,
            "relaxations_per_step": relaxations, "sweep_s": sweep_s,
            "floor_per_step_s": relaxations * sweep_s,
            "evolver_per_step_s": ev, "python_per_step_s": py,
            "pipe_per_step_s": max(0.0, wait - ev), "wall_per_step_s": wall,
            "cpu_per_step_s": ev + py, "evolver_over_floor": ev / (relaxations * sweep_s),
            "outside_evolver_share": 1.0 - wait / wall if wall > 0 else math.nan,
            "outside_evolver_share_cpu": py / (py + ev),
            "evolver_rss_mb": run.evolver_rss_mb,
            "python_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _one_sweep(session: Session, scene, repeat: int = 5) -> float:
    """Evolver CPU seconds of one Newton sweep on the film where the level's steps
    ended (its mesh as the steps left it), median of ``repeat`` after one to warm up."""
    times = []
    for k in range(repeat + 1):
        c0 = session.evolver.cpu_seconds()
        session.surface.relax_sweep(scene.relax.method)
        if k:
            times.append(session.evolver.cpu_seconds() - c0)
    return float(np.median(times))


def _read_csv(path: Path):
    import pandas as pd

    return pd.read_csv(path)


def run_scene(name: str, workdir: Path) -> dict:
    """A whole run of a committed scene, in its own process."""
    out = workdir / name
    subprocess.run([sys.executable, "-m", "orchestrate", "run", str(RUNS / f"{name}.toml"),
                    "--out", str(out), "--quiet", "--force"], check=True, cwd=ROOT,
                   preexec_fn=die_with_parent)
    s = json.loads((out / fmt.SUMMARY).read_text())
    return {"scene": name, "target_wall_s": SCENES[name], "steps": s["steps"],
            "sweeps": s.get("sweeps"), "wall_s": s["wall_s"], "cpu_s": s["cpu_s"],
            "evolver_cpu_s": s["evolver_cpu_s"], "python_cpu_s": s["python_cpu_s"],
            "t_pinch": s["t_pinch"], "status": s["status"],
            "outside_evolver_share": s["outside_evolver_share"]}


def _slope(rows: list[dict], key: str, above: float = 1000.0) -> float:
    use = [r for r in rows if r["vertices"] >= above] or rows
    if len(use) < 2:
        return math.nan
    return float(np.polyfit(np.log([r["vertices"] for r in use]),
                            np.log([r[key] for r in use]), 1)[0])


def targets(rows: list[dict], scenes: list[dict]) -> list[dict]:
    """The issue's targets, each with its measured value and whether it is met."""
    out = [{"target": "outside Evolver <= 5% of wall time at every level (CPU estimate)",
            "value": max(r["outside_evolver_share_cpu"] for r in rows),
            "met": all(r["outside_evolver_share_cpu"] <= OUTSIDE_TARGET for r in rows)},
           {"target": "Evolver per step <= 1.5 x floor at every level",
            "value": max(r["evolver_over_floor"] for r in rows),
            "met": all(r["evolver_over_floor"] <= FLOOR_TARGET for r in rows)}]
    for s in scenes:
        # CPU seconds: on a quiet machine the wall time of a run is its CPU time (the
        # two processes take turns), plus the pipe's latency
        out.append({"target": f"{s['scene']} in <= {s['target_wall_s']:g} s (CPU seconds)",
                    "value": s["cpu_s"], "met": s["cpu_s"] <= s["target_wall_s"]})
    top = max(rows, key=lambda r: r["vertices"])
    out.append({"target": "cost growth to ~20 000 vertices: CPU per step exponent",
                "value": _slope(rows, "cpu_per_step_s"), "met": None,
                "note": f"{top['vertices']:.0f} vertices: {1e3 * top['cpu_per_step_s']:.0f} ms "
                        f"CPU per step, Evolver {top['evolver_rss_mb']:.0f} MB; sweeps "
                        f"{100 * top['sweeps_per_step'] * top['sweep_s'] / top['evolver_per_step_s']:.0f}% "
                        "of Evolver's time"})
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.bench_cost",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "bench")
    p.add_argument("--edges", type=float, nargs="+", default=list(EDGES))
    p.add_argument("--steps", type=int, default=300, help="steps per level up to 2000 "
                   "vertices; above, scaled down so that a level costs about the same")
    p.add_argument("--scenes", action=argparse.BooleanOptionalAction, default=True,
                   help="also run the three timed scenes whole")
    p.add_argument("--level", type=float, help=argparse.SUPPRESS)  # one level, as JSON
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    if args.level is not None:
        with tempfile.TemporaryDirectory() as tmp:
            print(json.dumps(measure_level(args.level, args.steps, Path(tmp))))
        return 0
    rows, scenes = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for edge in args.edges:
            # ~1000 vertices at 0.04; steps shrink where a step costs more than ~3x
            steps = max(30, int(args.steps * min(1.0, (edge / 0.028) ** 2)))
            out = subprocess.run([sys.executable, "-m", "orchestrate.studies.bench_cost",
                                  "--level", repr(edge), "--steps", str(steps)], check=True,
                                 cwd=ROOT, capture_output=True, text=True,
                                 preexec_fn=die_with_parent).stdout
            r = json.loads(out.strip().splitlines()[-1])
            log.info("edge %.3f: %6.0f vertices  Evolver %.1f ms/step (floor %.1f)  "
                     "Python %.1f ms/step  outside Evolver %.0f%% (CPU)", edge, r["vertices"],
                     1e3 * r["evolver_per_step_s"], 1e3 * r["floor_per_step_s"],
                     1e3 * r["python_per_step_s"], 100 * r["outside_evolver_share_cpu"])
            rows.append(r)
        if args.scenes:
            for name in SCENES:
                scenes.append(run_scene(name, Path(tmp)))
                log.info("%s: %.1f CPU s (%.1f wall s here)", name, scenes[-1]["cpu_s"],
                         scenes[-1]["wall_s"])
    fmt.make_output_dir(args.out)
    cols = list(rows[0])
    write_atomic(args.out / "cost.csv", ",".join(cols) + "\n" + "".join(
        ",".join(repr(r[k]) for k in cols) + "\n" for r in rows))
    goals = targets(rows, scenes)
    write_json(args.out / "cost.json", {
        "cpu_per_step_exponent": _slope(rows, "cpu_per_step_s"),
        "sweep_exponent": _slope(rows, "sweep_s"), "levels": rows, "scenes": scenes,
        "targets": goals, "note": "CPU seconds; wall columns need a quiet machine"})
    write_atomic(args.out / "cost.md", _markdown(rows, scenes, goals))
    _plot(rows, args.out / "cost.png")
    print((args.out / "cost.md").read_text())
    return 0


def _markdown(rows: list[dict], scenes: list[dict], goals: list[dict]) -> str:
    lines = ["| vertices | sweeps/step | relaxations/step | one sweep | floor/step | "
             "Evolver/step | x floor | Python/step | pipe/step | outside Evolver (CPU; wall) "
             "| Evolver MB |", "|" + "---|" * 11]
    for r in rows:
        lines.append(f"| {r['vertices']:.0f} | {r['sweeps_per_step']:.2f} | "
                     f"{r['relaxations_per_step']:.2f} | {1e3 * r['sweep_s']:.2f} ms | "
                     f"{1e3 * r['floor_per_step_s']:.2f} ms | {1e3 * r['evolver_per_step_s']:.2f} ms | "
                     f"{r['evolver_over_floor']:.2f} | {1e3 * r['python_per_step_s']:.2f} ms | "
                     f"{1e3 * r['pipe_per_step_s']:.2f} ms | {100 * r['outside_evolver_share_cpu']:.0f}%; "
                     f"{100 * r['outside_evolver_share']:.0f}% | {r['evolver_rss_mb']:.0f} |")
    if scenes:
        lines += ["", "| scene | steps | sweeps | CPU s (Evolver + Python) | wall s here | target |",
                  "|---|---|---|---|---|---|"]
        for s in scenes:
            lines.append(f"| {s['scene']} | {s['steps']} | {s['sweeps']} | {s['cpu_s']:.1f} "
                         f"({s['evolver_cpu_s']:.1f} + {s['python_cpu_s']:.1f}) | "
                         f"{s['wall_s']:.1f} | {s['target_wall_s']:g} s |")
    lines += ["", "| target | measured | met |", "|---|---|---|"]
    for g in goals:
        met = {True: "yes", False: "no", None: "-"}[g["met"]]
        lines.append(f"| {g['target']} | {g['value']:.3g}{' (' + g['note'] + ')' if g.get('note') else ''} | {met} |")
    return "\n".join(lines) + "\n"


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.style.use(str(STYLE))
    v = [r["vertices"] for r in rows]
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(7.0, 2.5))
    for key, label, style in (("evolver_per_step_s", "Evolver", "o-"),
                              ("floor_per_step_s", "floor (relaxations x sweep)", "s--"),
                              ("python_per_step_s", "Python", "^-"),
                              ("pipe_per_step_s", "pipe (wait - Evolver CPU)", "v:")):
        a.loglog(v, [max(r[key], 1e-6) for r in rows], style, label=label, ms=3)
    a.set_xlabel("vertices")
    a.set_ylabel("CPU seconds per step")
    a.set_title(f"CPU per step ~ N^{_slope(rows, 'cpu_per_step_s'):.2f} above 1000 vertices")
    a.legend()
    b.semilogx(v, [100 * r["outside_evolver_share_cpu"] for r in rows], "o-", ms=3,
               label="outside Evolver (CPU)")
    b.semilogx(v, [100 * r["outside_evolver_share"] for r in rows], "o:", ms=3,
               label="outside Evolver (wall, this machine)")
    b.axhline(100 * OUTSIDE_TARGET, color="gray", lw=0.8, ls="--", label="target 5%")
    b.set_xlabel("vertices")
    b.set_ylabel("share of the step (%)")
    b.legend()
    c.semilogx(v, [r["evolver_over_floor"] for r in rows], "o-", ms=3, label="Evolver / floor")
    c.axhline(FLOOR_TARGET, color="gray", lw=0.8, ls="--", label="target 1.5")
    c2 = c.twinx()
    c2.semilogx(v, [r["evolver_rss_mb"] for r in rows], "s:", ms=3, color="C3",
                label="Evolver memory")
    c2.set_ylabel("peak memory (MB)")
    c.set_xlabel("vertices")
    c.set_ylabel("Evolver per step / floor")
    c.legend(loc="upper left")
    c2.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
