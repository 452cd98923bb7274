"""Study: how far a remesh moves the measured contact angle, against the mesh's own error.

Usage: ``python -m orchestrate.studies.psi_remesh [--out runs/psi_remesh] [--scene ...]
[--every 100]`` (``make psi-remesh``; about a CPU minute). Runs the scene (the default
one) to its pinch and writes ``psi_remesh.json`` and ``psi_remesh.md``:

* the jump of ``cos_psi_max`` at every remesh step before the pinch that refined the
  mesh: the change over the remesh step less the trend, the change over the step
  before (``timeseries.csv`` alone);
* the mesh's own error of ``cos Psi``: every ``--every`` steps the film is saved, loaded
  in its own Evolver, every edge refined once (the SPB polygon keeps its vertices, the
  new ones on its chords) and relaxed with the SPB held, to the relaxation's
  tolerance; the error is the largest change of ``cos Psi`` at the old SPB vertices,
  and at the vertex of ``cos_psi_max``.

A remesh should move the angle by less than the mesh's own error. Lengths in ``R``.
"""

from __future__ import annotations

import argparse
import logging
import math
import tempfile
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.evolver.session import Session
from orchestrate.files import write_atomic, write_json
from orchestrate.paths import RUNS
from orchestrate.run.engine import Engine, Hooks
from orchestrate.run.film import Film
from orchestrate.run.rundir import RunDir
from orchestrate.scene import load_scene, scene_variant
from orchestrate.studies.bench_cost import _read_csv
from orchestrate.systems import system_for

log = logging.getLogger(__name__)
BASE = RUNS / "hemicatenoid_n23_s5.toml"


class _Films(Hooks):
    """Saves the film as a datafile every ``every`` steps before the pinch."""

    def __init__(self, every: int, where: Path):
        self.every, self.where, self.saved = every, where, []

    def stepped(self, engine: Engine, row: dict) -> None:
        if row["step"] % self.every == 0 and row["phase"] == "collapse":
            f = engine.film
            path = self.where / f"step_{row['step']}.fe"
            path.write_text(engine.system.render(f.mesh, f"step {row['step']}", f.surface))
            self.saved.append((row["step"], path))


def jumps(ts) -> list[dict]:
    """``cos_psi_max``'s jump at each remesh step before the pinch that refined."""
    c, out = ts["cos_psi_max"].to_numpy(), []
    for i in range(2, len(ts)):
        r = ts.iloc[i]
        if r["phase"] != "collapse" or r["refined"] <= 0 or r["remedies"] > 0:
            continue
        out.append({"step": int(r["step"]), "refined": int(r["refined"]),
                    "jump": float((c[i] - c[i - 1]) - (c[i - 1] - c[i - 2])),
                    "cos_psi_max": float(c[i])})
    return out


def mesh_error(path: Path, scene) -> dict:
    """cos Psi of the film in ``path`` against the same film refined once."""
    session = Session(path, scene.domain.labels, None, wall=scene.wall,
                      factorisation=scene.relax.factorisation)
    try:
        session.surface.fix_plate(True)
        film = Film(scene, session)
        film.relax(force_check=True, min_sweeps=2, counts_as_step=False)
        before = film.contacts[0]
        p0, c0 = film.near.points[before.chain.vertices], before.cos_psi
        session.surface.ev.run("refine edge where 1")
        session.surface.fix_plate(True)  # the new SPB vertices on the chords, held too
        film.refresh()
        film.relax(force_check=True, min_sweeps=3, counts_as_step=False)
        after = film.contacts[0]
        p1 = film.near.points[after.chain.vertices]
        same = np.linalg.norm(p1[:, None, :] - p0[None, :, :], axis=2).argmin(axis=0)
        diff = c0 - after.cos_psi[same]
        top = int(np.argmax(c0))
        return {"cos_psi_max": float(c0[top]), "error_at_max": float(diff[top]),
                "error_largest": float(np.max(np.abs(diff))),
                "spb_vertices": len(c0)}
    finally:
        session.close()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.psi_remesh",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "psi_remesh")
    p.add_argument("--scene", type=Path, default=BASE)
    p.add_argument("--every", type=int, default=100)
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        path = scene_variant(args.scene, {"stop": {"after_pinch": 0.0}}, "psi_remesh",
                             work / "scene.toml")
        scene = load_scene(path)
        films = _Films(args.every, work)
        with RunDir(work / "run", force=True) as rd:
            Engine(system_for(scene), rd, hooks=(films,)).run()
        ts = _read_csv(work / "run" / fmt.TIMESERIES)
        found = jumps(ts)
        errors = [{"step": s, **mesh_error(f, scene)} for s, f in films.saved]
    worst = max(found, key=lambda j: abs(j["jump"])) if found else None
    smallest = min((e["error_largest"] for e in errors), default=math.nan)
    result = {"scene": scene.name, "jumps": found, "mesh_errors": errors,
              "largest_jump": worst, "smallest_mesh_error": smallest,
              "within": worst is None or abs(worst["jump"]) <= smallest}
    fmt.make_output_dir(args.out)
    write_json(args.out / "psi_remesh.json", result)
    write_atomic(args.out / "psi_remesh.md", markdown(result))
    print((args.out / "psi_remesh.md").read_text())
    return 0


def markdown(r: dict) -> str:
    lines = ["| step | cos_psi_max | mesh's own error: at the max | largest on the SPB |",
             "|---|---|---|---|"]
    lines += [f"| {e['step']} | {e['cos_psi_max']:.4f} | {e['error_at_max']:+.4f} | "
              f"{e['error_largest']:.4f} |" for e in r["mesh_errors"]]
    w = r["largest_jump"]
    big = sorted(r["jumps"], key=lambda j: -abs(j["jump"]))[:5]
    lines += ["", f"Remesh steps before the pinch that refined: {len(r['jumps'])}; the "
              "largest jumps of cos_psi_max (less the trend): " + ", ".join(
                  f"{j['jump']:+.4f} at step {j['step']} ({j['refined']} vertices added)"
                  for j in big) + "."]
    if w is not None:
        lines.append(f"Largest {abs(w['jump']):.4f} against the smallest mesh error "
                     f"{r['smallest_mesh_error']:.4f}: "
                     f"{'within it' if r['within'] else 'beyond it'}.")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
