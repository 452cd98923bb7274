"""Benchmark: the project's step against the same step written by hand in Evolver, and
what the pipe between them costs.

Usage: ``python -m orchestrate.studies.bench_peer [--out runs/bench] [--rounds 3]
[--steps 300]`` (``make bench-peer``; about 2 CPU minutes). Writes ``peer.json``,
``peer.csv`` (one row per round) and ``peer.md``.

The peer (``orchestrate/studies/peer_euler.cmd``, a benchmark, not part of the product)
is the published scheme in Evolver's own command language: explicit Euler for the SPB
at dt = 1e-3 with the same ``cos Psi`` from the area gradient, the same moves and
carry-along, the same Newton relaxation to the same convergence test (1e-7, every
step), no remeshing. Each round runs the paper scene (``hemicatenoid_n23_s5_paper``,
no remeshing, as the peer) for ``100 + steps`` steps in this process, dumps the film at
step 100 and measures the CPU of both processes (getrusage, /proc) over the steps after
it; then the peer takes ``steps`` steps from that dump in its own Evolver (its CPU by
Evolver's ``clock``). Rounds interleave the two, and the medians are reported. Both
end on the same film: the neck and the area after the last step are compared.

The pipe: ``null_batch``, the CPU of both processes per empty batch (a marker printed
and read back, the fixed cost of every round trip), and ``move_statement``, Evolver's
CPU per ``mvxz`` statement read from the moves file: together what an in-process Evolver
(the library called directly, as pySurfaceEvolver does) could save per step at most,
with the batches and moves a step sends. Lengths in ``R``, times in CPU seconds.
"""

from __future__ import annotations

import argparse
import logging
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.session import Session
from orchestrate.files import write_atomic, write_json
from orchestrate.paths import RUNS, evolver_binary
from orchestrate.run.engine import Engine, Hooks
from orchestrate.run.rundir import RunDir
from orchestrate.scene import load_scene, scene_variant
from orchestrate.studies.bench_cost import _python_cpu
from orchestrate.systems import system_for

log = logging.getLogger(__name__)
BASE = RUNS / "hemicatenoid_n23_s5_paper.toml"
PEER = Path(__file__).with_name("peer_euler.cmd")
START = 100


class _Marks(Hooks):
    """Dumps the film at step ``START`` and notes the CPU of both processes there and
    at the end; the neck and the area of the last step."""

    def __init__(self, dump: Path):
        self.dump, self.mark, self.end, self.last = dump, None, None, {}

    @staticmethod
    def _cpu(engine: Engine) -> dict:
        return {"evolver": engine.state.evolver_cpu_s + engine.session.evolver.cpu_seconds(),
                "python": _python_cpu(),
                "sweeps": engine.state.sweeps + engine.session.surface.sweeps,
                "batches": engine.state.batches + engine.session.evolver.batches}

    def stepped(self, engine: Engine, row: dict) -> None:
        if row["step"] == START:
            engine.session.surface.dump(self.dump)
            self.mark = self._cpu(engine)
        self.last = {"neck": row["neck_radius"], "area_norm": row["area_norm"],
                     "vertices": row["vertices"], "carried": row["carried"]}

    def closing(self, engine: Engine) -> None:
        if self.mark is not None and self.end is None:
            self.end = self._cpu(engine)


def project_round(steps: int, work: Path) -> tuple[dict, Path]:
    """The project's cost per step over ``steps`` steps after step ``START``."""
    path = scene_variant(BASE, {"stop": {"max_steps": START + steps}}, "peer_project",
                         work / "peer_project.toml")
    scene = load_scene(path)
    marks = _Marks(work / "start.dmp")
    with RunDir(work / "project", force=True) as rd:
        Engine(system_for(scene), rd, hooks=(marks,)).run()
    a, b = marks.mark, marks.end
    ev, py = (b["evolver"] - a["evolver"]) / steps, (b["python"] - a["python"]) / steps
    return {"project_per_step_s": ev + py, "project_evolver_per_step_s": ev,
            "project_python_per_step_s": py,
            "project_sweeps_per_step": (b["sweeps"] - a["sweeps"]) / steps,
            "project_batches_per_step": (b["batches"] - a["batches"]) / steps,
            "project_neck": marks.last["neck"], "project_area_norm": marks.last["area_norm"],
            "vertices": marks.last["vertices"], "carried": marks.last["carried"]}, marks.dump


def peer_round(dump: Path, steps: int, work: Path, scale: float) -> dict:
    """The peer's cost per step from ``dump``; ``scale``: stored area to ``area_norm``."""
    run = work / "peer"
    shutil.rmtree(run, ignore_errors=True)
    run.mkdir()
    shutil.copy(dump, run / "start.dmp")
    shutil.copy(PEER, run / PEER.name)
    (run / "main.cmd").write_text(
        f'read "{PEER.name}";\ncarry_on := 1; record_on := 0;\npeer_setup;\n'
        f"peer_t0 := clock;\neuler_run({steps});\npeer_t1 := clock;\n"
        f'printf "@PEER %.9f %d\\n", peer_t1 - peer_t0, total_sweeps;\n'
        "neck := 1e30;\n"
        "for ( kk := 1 ; kk <= nspb ; kk += 1 ) neck := minimum(neck, abs(vertex[spbv[kk]].x));\n"
        'printf "@END %.17g %.17g\\n", neck, total_area;\nquit\n')
    out = subprocess.run([str(evolver_binary()), "-f", "main.cmd", "start.dmp"], cwd=run,
                         stdin=subprocess.DEVNULL, capture_output=True, text=True,
                         timeout=1800).stdout
    cpu, sweeps = re.search(r"@PEER ([-\d.eE+]+) (\d+)", out).groups()
    neck, area = re.search(r"@END ([-\d.eE+]+) ([-\d.eE+]+)", out).groups()
    return {"peer_per_step_s": float(cpu) / steps, "peer_sweeps_per_step": int(sweeps) / steps,
            "peer_neck": float(neck), "peer_area_norm": float(area) * scale}


def pipe_costs(datafile: Path, work: Path, repeat: int = 2000) -> dict:
    """CPU of an empty batch (both processes) and Evolver's CPU per move statement."""
    from orchestrate.scene import load_scene as _load

    scene = _load(BASE)
    session = Session(datafile, scene.domain.labels, None, wall=scene.wall)
    try:
        ev = session.evolver
        c0, p0 = ev.cpu_seconds(), _python_cpu()
        for _ in range(repeat):
            ev.run("")
        null_ev, null_py = (ev.cpu_seconds() - c0) / repeat, (_python_cpu() - p0) / repeat
        surface = session.surface
        mesh = surface.export()
        free = np.flatnonzero(~mesh.fixed & (mesh.ring == 0))[:300]
        times, py = [], []
        for _ in range(20):
            c0, p0 = ev.cpu_seconds(), _python_cpu()
            surface.set_positions(mesh.ids[free], mesh.points[free], axes="xz", defer=True)
            surface._run("")  # the moves file alone
            times.append(ev.cpu_seconds() - c0)
            py.append(_python_cpu() - p0)
        per_move = (float(np.median(times)) - null_ev) / len(free)
        per_move_py = (float(np.median(py)) - null_py) / len(free)
    finally:
        session.close()
    return {"null_batch_evolver_s": null_ev, "null_batch_python_s": null_py,
            "move_statement_evolver_s": per_move, "move_statement_python_s": per_move_py}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.bench_peer",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "bench")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--steps", type=int, default=300)
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    scale = load_scene(BASE)
    from orchestrate.physics.measure import area_scale

    scale = area_scale(scale.symmetry.mirrors, scale.wall is not None)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for k in range(args.rounds):
            row, dump = project_round(args.steps, work)
            row.update(peer_round(dump, args.steps, work, scale))
            row["round"] = k + 1
            rows.append(row)
            log.info("round %d: project %.2f ms a step (Evolver %.2f + Python %.2f), "
                     "peer %.2f ms", k + 1, 1e3 * row["project_per_step_s"],
                     1e3 * row["project_evolver_per_step_s"],
                     1e3 * row["project_python_per_step_s"], 1e3 * row["peer_per_step_s"])
        # a rendered datafile: a dump writes export_film's binary_printf as printf
        pipe = pipe_costs(work / "project" / fmt.CHECKPOINT_FILM, work)
    med = {k: float(np.median([r[k] for r in rows])) for k in rows[0] if k != "round"}
    med["ratio_project_over_peer"] = med["project_per_step_s"] / med["peer_per_step_s"]
    med["neck_difference"] = abs(rows[-1]["project_neck"] - rows[-1]["peer_neck"])
    med["area_difference"] = abs(rows[-1]["project_area_norm"] - rows[-1]["peer_area_norm"])
    pipe["pipe_per_step_s"] = (med["project_batches_per_step"]
                               * (pipe["null_batch_evolver_s"] + pipe["null_batch_python_s"])
                               + med["carried"] * (pipe["move_statement_evolver_s"]
                                                   + pipe["move_statement_python_s"]))
    args.out.mkdir(parents=True, exist_ok=True)
    cols = list(rows[0])
    write_atomic(args.out / "peer.csv", ",".join(cols) + "\n" + "".join(
        ",".join(repr(r[c]) for c in cols) + "\n" for r in rows))
    write_json(args.out / "peer.json", {"rounds": rows, "median": med, "pipe": pipe,
                                        "steps": args.steps, "note": "CPU seconds"})
    write_atomic(args.out / "peer.md", markdown(med, pipe, args.steps, len(rows)))
    print((args.out / "peer.md").read_text())
    return 0


def markdown(med: dict, pipe: dict, steps: int, rounds: int) -> str:
    ms = 1e3
    return "\n".join([
        f"| per step ({steps} steps from step {START}, median of {rounds} rounds) | CPU | "
        "sweeps |", "|---|---|---|",
        f"| project (Evolver + Python) | {ms * med['project_per_step_s']:.2f} ms "
        f"({ms * med['project_evolver_per_step_s']:.2f} + "
        f"{ms * med['project_python_per_step_s']:.2f}) | {med['project_sweeps_per_step']:.2f} |",
        f"| hand-written Evolver script | {ms * med['peer_per_step_s']:.2f} ms | "
        f"{med['peer_sweeps_per_step']:.2f} |",
        f"| project / script | {med['ratio_project_over_peer']:.2f} | |", "",
        f"After the last step: neck {med['neck_difference']:.1e} R apart, area_norm "
        f"{med['area_difference']:.1e} apart ({med['vertices']:.0f} vertices).", "",
        f"The pipe: an empty batch {1e6 * pipe['null_batch_evolver_s']:.1f} us Evolver + "
        f"{1e6 * pipe['null_batch_python_s']:.1f} us Python; a move statement "
        f"{1e6 * pipe['move_statement_evolver_s']:.2f} us Evolver + "
        f"{1e6 * pipe['move_statement_python_s']:.2f} us Python; with "
        f"{med['project_batches_per_step']:.1f} batches and {med['carried']:.0f} carried "
        f"vertices a step: {ms * pipe['pipe_per_step_s']:.2f} ms a step at most for an "
        "in-process Evolver to save.", ""])


if __name__ == "__main__":
    raise SystemExit(main())
