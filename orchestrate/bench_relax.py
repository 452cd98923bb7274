"""Benchmark: ways to relax a film to a minimal surface, in CPU seconds vs vertex count.

Usage: ``python -m orchestrate.bench_relax [--out runs/bench] [--tol 1e-7]``
(``make bench-relax``; about five minutes). Two situations the orchestrator meets:

* ``stretch``: the catenoid relaxed at d = 0.62 R is stretched to d = 0.65 R (rings and
  vertices scaled in z) and must relax to the new catenoid;
* ``spb_step``: the quarter hemicatenoid (stretched 5%, SPB fixed) after one explicit
  friction step of its SPB (dt = 1e-3, n = 2/3) must relax again.

Methods: plain gradient descent ``g`` (in units of 10 iterations), conjugate gradient
``cg`` (same), ``hessian`` (Newton with normal motions), ``hessian_seek`` (Newton with a
line search), and ``g10+hessian`` (10 gradient steps, then Newton). Each method is
timed until the area is within ``--tol`` (relative) of the converged area, or a cap of
20 000 g iterations / 100 Newton steps; the largest ``cos Psi`` error against the
Newton-converged film is reported at that point (area is a poor convergence test:
brief section 6). CPU seconds are the Evolver process's time on CPU.
Writes ``relax.csv`` and ``relax.png``.
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from orchestrate.contact import contact_angles
from orchestrate.driver import Evolver
from orchestrate.paths import RUNS
from orchestrate.render import render_scene, scene_domain
from orchestrate.rundir import write_atomic
from orchestrate.scene import scene_from_dict
from orchestrate.spb import spb_chains
from orchestrate.surface import Surface

log = logging.getLogger(__name__)

METHODS = ("g", "cg", "hessian", "hessian_seek", "g10+hessian")


def _scene(kind: str, edge: float, path: Path):
    if kind == "stretch":
        data = {"geometry": {"half_separation": 0.62}, "symmetry": {"mirrors": ["x", "y", "z"]},
                "stretch": {"factor": 0.65 / 0.62 - 1}, "mesh": {"edge": edge}}
    else:
        data = {"geometry": {"half_separation": 0.65}, "plate": {"thickness": 0.008},
                "symmetry": {"mirrors": ["x", "z"]}, "stretch": {"factor": 0.05},
                "friction": {"exponent": "2/3"}, "mesh": {"edge": edge}}
    return scene_from_dict(data, path)


def _prepare(kind: str, edge: float, workdir: Path):
    """Start Evolver at the situation to relax from; return (evolver, surface, scene,
    reference area, reference cos Psi or None)."""
    scene = _scene(kind, edge, workdir / f"{kind}.toml")
    fe = workdir / f"{kind}_{edge}.fe"
    fe.write_text(render_scene(scene))
    labels = scene_domain(scene).labels

    def start():
        ev = Evolver(fe, timeout=600, allow_warnings=[r"WARNING 1825"])
        s = Surface(ev, labels)
        if kind == "stretch":
            for _ in range(4):
                s.relax_sweep("hessian")
            s.stretch(scene.stretch.factor)
        else:
            s.fix_plate(False)
            for _ in range(3):
                s.relax_sweep("hessian")
            s.stretch(scene.stretch.factor)
            s.fix_plate(True)
            for _ in range(3):
                s.relax_sweep("hessian")
            mesh = s.export()
            ch = spb_chains(mesh)
            (ca,) = contact_angles(mesh, ch)
            move = ch[0].movable(mesh)
            v = np.sign(ca.cos_psi) * np.abs(ca.cos_psi) ** 1.5
            idx = ch[0].vertices[move]
            target = mesh.points[idx] + 1e-3 * (v[move][:, None] * ca.normal[move])
            s.set_positions(mesh.ids[idx], target, axes="xz")
        return ev, s

    # reference: the same start relaxed with many Newton steps
    ev, s = start()
    for _ in range(8):
        s.relax_sweep("hessian")
    ref_area = s.area()
    ref_cos = _cos(s) if kind == "spb_step" else None
    ev.close()
    return start, ref_area, ref_cos


def _cos(s: Surface) -> np.ndarray:
    mesh = s.export()
    return np.concatenate([c.cos_psi for c in contact_angles(mesh, spb_chains(mesh))])


def time_method(start, method: str, ref_area: float, ref_cos, tol: float) -> dict:
    ev, s = start()
    cpu0, wall0 = ev.cpu_seconds(), time.monotonic()
    units, sweeps = 0, 0
    reached = False
    if method == "cg":
        ev.run("conj_grad on")
    while True:
        if method in ("g", "cg"):
            ev.run("quiet on; g 10; quiet off")
            sweeps += 10
            cap = sweeps >= 20000
        elif method == "g10+hessian" and units == 0:
            ev.run("quiet on; g 10; quiet off")
            sweeps += 10
            cap = False
        else:
            s.relax_sweep("hessian_seek" if method == "hessian_seek" else "hessian")
            sweeps += 1
            cap = units > 100
        units += 1
        err = abs(s.area() - ref_area) / ref_area
        if err < tol:
            reached = True
            break
        if cap:
            break
    cpu = ev.cpu_seconds() - cpu0
    wall = time.monotonic() - wall0
    cos_err = float(np.max(np.abs(_cos(s) - ref_cos))) if ref_cos is not None else 0.0
    vertices = int(s.scalar("vertex_count"))
    ev.close()
    return {"method": method, "iterations": sweeps, "reached": reached, "cpu_s": cpu,
            "wall_s": wall, "area_error": err, "cos_psi_error": cos_err, "vertices": vertices}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.bench_relax",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "bench")
    p.add_argument("--tol", type=float, default=1e-7)
    p.add_argument("--edges", type=float, nargs="+", default=[0.1, 0.07, 0.05, 0.035, 0.025])
    p.add_argument("--methods", nargs="+", default=list(METHODS))
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("stretch", "spb_step"):
            for edge in args.edges:
                start, ref_area, ref_cos = _prepare(kind, edge, Path(tmp))
                for method in args.methods:
                    r = time_method(start, method, ref_area, ref_cos, args.tol)
                    r.update(situation=kind, edge=edge)
                    log.info("%-8s edge %.3f %5d vertices  %-12s %6d its  %8.3f cpu s  %s",
                             kind, edge, r["vertices"], method, r["iterations"], r["cpu_s"],
                             "ok" if r["reached"] else f"not reached (err {r['area_error']:.1e})")
                    rows.append(r)
    args.out.mkdir(parents=True, exist_ok=True)
    cols = ["situation", "method", "edge", "vertices", "iterations", "reached", "cpu_s", "wall_s",
            "area_error", "cos_psi_error"]
    write_atomic(args.out / "relax.csv", ",".join(cols) + "\n" + "".join(
        ",".join(str(r[c]) for c in cols) + "\n" for r in rows))
    _plot(rows, args.out / "relax.png", args.tol)
    print(f"wrote {args.out / 'relax.csv'} and {args.out / 'relax.png'}")
    return 0


def _plot(rows: list[dict], path: Path, tol: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, kind in zip(axes, ("stretch", "spb_step")):
        for method in METHODS:
            pts = [r for r in rows if r["situation"] == kind and r["method"] == method]
            if not pts:
                continue
            x = [r["vertices"] for r in pts]
            y = [r["cpu_s"] for r in pts]
            line, = ax.loglog(x, y, "o-", label=method)
            for r in pts:
                if not r["reached"]:
                    ax.plot(r["vertices"], r["cpu_s"], "x", color=line.get_color(), ms=10)
        ax.set_xlabel("vertices")
        ax.set_title({"stretch": "catenoid stretched 0.62 -> 0.65 R",
                      "spb_step": "hemicatenoid after one SPB step"}[kind])
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel(f"Evolver CPU seconds to relative area error {tol:g}")
    axes[1].legend(title="x: cap reached first", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
