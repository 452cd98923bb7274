"""Benchmark: ways to relax a film to a minimal surface, in CPU seconds vs vertex count.

Usage: ``python -m orchestrate.studies.bench_relax [--out runs/bench] [--tol 1e-7]``
(``make bench-relax``; about five minutes). Two situations the orchestrator meets:

* ``stretch``: the catenoid relaxed at d = 0.62 R is stretched to d = 0.65 R (rings and
  vertices scaled in z) and must relax to the new catenoid;
* ``spb_step``: the quarter hemicatenoid (stretched 5%, SPB fixed) after one explicit
  friction step of its SPB (dt = 1e-3, n = 2/3) must relax again.

Methods: plain gradient descent ``g`` (in units of 10 iterations), conjugate gradient
``cg`` (same), ``hessian`` (Newton with normal motions), ``hessian_seek`` (Newton with a
line search), and ``g10+hessian`` (10 gradient steps, then Newton). Each method is
timed until the area is within ``--tol`` (relative) of the film that method converges
to, and, after the SPB step, until ``cos Psi`` is within ``--cos-tol`` of it (area is a
poor convergence test: docs/model.md, "What driving Evolver taught (and the code relies on)"); caps: 20 000 g iterations, 100 Newton steps.
The film a method converges to: Newton for normal motions for ``hessian`` and
``hessian_seek`` (after the first 10 g steps for ``g10+hessian``), full Newton (all
coordinates) for ``g`` and ``cg``. CPU seconds: the Evolver process's time on CPU during
the relaxation commands only.
Writes ``relax.csv`` and ``relax.png``.
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.kernel import runformat as fmt
from orchestrate.physics.contact import contact_angles
from orchestrate.evolver.driver import Evolver
from orchestrate.paths import ROOT, RUNS
from orchestrate.systems import initial_datafile
from orchestrate.files import write_atomic
from orchestrate.scene import scene_from_dict
from orchestrate.physics.spb import spb_chains
from orchestrate.evolver.surface import Surface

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
    """A function that starts Evolver at the situation to relax from."""
    scene = _scene(kind, edge, workdir / f"{kind}.toml")
    fe = workdir / f"{kind}_{edge}.fe"
    fe.write_text(initial_datafile(scene))
    labels = scene.domain.labels

    def start():
        ev = Evolver(fe, timeout=600, allow_warnings=[r"WARNING 1825"])
        s = Surface(ev, labels, scene.wall)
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

    return start


def _cos(s: Surface) -> np.ndarray:
    mesh = s.export()
    return np.concatenate([c.cos_psi for c in contact_angles(mesh, spb_chains(mesh))])


def _unit(ev: Evolver, s: Surface, method: str, done: int) -> int:
    """One unit of relaxation by ``method``; returns the iterations it made."""
    if method in ("g", "cg") or (method == "g10+hessian" and done == 0):
        ev.run("quiet on; g 10; quiet off")
        return 10
    s.relax_sweep("hessian_seek" if method == "hessian_seek" else "hessian")
    return 1


def reference(start, method: str, with_cos: bool) -> tuple[float, np.ndarray | None]:
    """The film ``method`` converges to: Newton steps for normal motions after its own
    first unit (g10+hessian), or full Newton steps (all coordinates) for g and cg, whose
    fixed point is the discrete minimum over tangential positions too."""
    ev, s = start()
    if method == "g10+hessian":
        _unit(ev, s, method, 0)
    if method in ("g", "cg"):
        ev.run("hessian_normal off")
    for _ in range(8):
        s.relax_sweep("hessian")
    ev.run("hessian_normal on")
    area = s.area()
    cos = _cos(s) if with_cos else None
    ev.close()
    return area, cos


def time_method(start, method: str, tol: float, cos_tol: float, with_cos: bool) -> dict:
    """CPU seconds (Evolver's, relaxation only) until the area is within ``tol`` of the
    method's own converged film, and (``with_cos``) until ``cos Psi`` is within
    ``cos_tol`` of it."""
    ref_area, ref_cos = reference(start, method, with_cos)
    ev, s = start()
    if method == "cg":
        ev.run("conj_grad on")
    cpu = wall = 0.0
    its = done = 0
    out = {"method": method, "area_reached": False, "cos_reached": not with_cos,
           "area_cpu_s": None, "area_iterations": None, "cos_cpu_s": None,
           "cos_iterations": None}
    cap = 20000 if method in ("g", "cg") else 100
    while its < cap and not (out["area_reached"] and out["cos_reached"]):
        c0, w0 = ev.cpu_seconds(), time.monotonic()
        its += _unit(ev, s, method, done)
        cpu += ev.cpu_seconds() - c0
        wall += time.monotonic() - w0
        done += 1
        err = abs(s.area() - ref_area) / ref_area
        if not out["area_reached"] and err < tol:
            out.update(area_reached=True, area_cpu_s=cpu, area_iterations=its, area_wall_s=wall)
            if with_cos:
                out["cos_error_at_area"] = float(np.max(np.abs(_cos(s) - ref_cos)))
        if with_cos and not out["cos_reached"]:
            if float(np.max(np.abs(_cos(s) - ref_cos))) < cos_tol:
                out.update(cos_reached=True, cos_cpu_s=cpu, cos_iterations=its)
    out["vertices"] = int(s.scalar("vertex_count"))
    out["iterations"] = its
    out["area_error"] = err
    ev.close()
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.studies.bench_relax",
                                description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=RUNS / "bench")
    p.add_argument("--tol", type=float, default=1e-7, help="relative area tolerance")
    p.add_argument("--cos-tol", type=float, default=1e-6, help="cos(Psi) tolerance (spb_step)")
    p.add_argument("--edges", type=float, nargs="+", default=[0.1, 0.07, 0.05, 0.035, 0.025])
    p.add_argument("--methods", nargs="+", default=list(METHODS))
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("stretch", "spb_step"):
            for edge in args.edges:
                start = _prepare(kind, edge, Path(tmp))
                for method in args.methods:
                    r = time_method(start, method, args.tol, args.cos_tol, kind == "spb_step")
                    r.update(situation=kind, edge=edge)
                    log.info("%-8s edge %.3f %5d vertices  %-12s area: %s  cos(Psi): %s",
                             kind, edge, r["vertices"], method,
                             _fmt(r["area_cpu_s"], r["area_iterations"]),
                             _fmt(r["cos_cpu_s"], r["cos_iterations"]) if kind == "spb_step"
                             else "-")
                    rows.append(r)
    fmt.make_output_dir(args.out)
    cols = ["situation", "method", "edge", "vertices", "area_reached", "area_iterations",
            "area_cpu_s", "cos_reached", "cos_iterations", "cos_cpu_s", "cos_error_at_area"]
    write_atomic(args.out / "relax.csv", ",".join(cols) + "\n" + "".join(
        ",".join("" if r.get(c) is None else str(r.get(c)) for c in cols) + "\n" for r in rows))
    _plot(rows, args.out / "relax.png", args.tol)
    print(f"wrote {args.out / 'relax.csv'} and {args.out / 'relax.png'}")
    return 0


def _fmt(cpu: float | None, its: int | None) -> str:
    return "not reached" if cpu is None else f"{its:6d} its {cpu:8.4f} cpu s"


def _plot(rows: list[dict], path: Path, tol: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.style.use(ROOT / "analysis/figures/spb.mplstyle")  # the project's look and sizes
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.0), sharey=True)  # double-column width
    colour = {m: f"C{k}" for k, m in enumerate(METHODS)}  # the same in both panels
    for ax, kind in zip(axes, ("stretch", "spb_step")):
        for method in METHODS:
            pts = [r for r in rows if r["situation"] == kind and r["method"] == method]
            if not pts:
                continue
            key = "area_cpu_s" if kind == "stretch" else "cos_cpu_s"
            ok = [r for r in pts if r[key] is not None]
            missed = len(pts) - len(ok)
            label = method + (f" (cap reached at {missed} of {len(pts)} meshes)" if missed else "")
            if ok:
                ax.loglog([r["vertices"] for r in ok], [max(r[key], 1e-5) for r in ok], "o-",
                          color=colour[method], label=label)
            else:  # an empty entry, so the legend says the method never got there
                ax.plot([], [], "o-", color=colour[method], label=f"{method} (never reached)")
        ax.set_xlabel("vertices")
        ax.set_title({"stretch": f"catenoid stretched 0.62 -> 0.65 R: area to {tol:g}",
                      "spb_step": "after one SPB step: cos(Psi) to 1e-6"}[kind])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("Evolver CPU seconds (relaxation only)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
