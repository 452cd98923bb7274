"""Static lamellae in the Hele-Shaw cell solved by Evolver, against the exact arc
(:mod:`orchestrate.physics.lamella`), and their convergence in the edge length.

Usage (the tables of docs/lamella.md, "Static validation"; a few CPU seconds)::

    python -m orchestrate.studies.lamella_static --out runs/lamella_static \
        [--edges 0.144 0.0722 0.0361]

writes ``static.md`` (the four tables, printed too) into ``--out``.

Each solve holds the SPB on the plate at ``z = start`` and relaxes the lamella with
Newton sweeps until ``cos Psi`` stops changing:

* ``held_pressure``: the gas at a fixed ``P = h Δp/γ``; the film must be the arc of
  radius ``2h/P`` (shape, area ``arcsin(c)/c``, ``cos Psi = P/4`` at the SPB);
* ``held_volume``: the gas volume prescribed (the flux drive's constraint); Evolver's
  pressure, ``P = 2 h p_E``, must be the pressure of the arc holding that volume.

Lengths in ``h`` (the gap, 1 here), cell width ``W = 2``.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

from orchestrate.evolver.hele_shaw_cell import CellFilm
from orchestrate.evolver.hele_shaw_render import render_hele_shaw
from orchestrate.physics import contact as area_contact
from orchestrate.physics.hele_shaw_mesh import flat_lamella, on_arc
from orchestrate.physics.spb import spb_chains
from orchestrate.physics.lamella import QuarterArc, pressure_from_evolver

WIDTH, START = 2.0, 1.0
#: Edges of self-similar lattices (4, 8 and 16 rows of triangles over h/2, 7, 14 and 28
#: edges over W/2): the observed order is then not blurred by a change of aspect.
EDGES = tuple(1.0 / (rows * math.sqrt(3.0)) for rows in (4, 8, 16))


def _solve(workdir: Path, edge: float, gap: float = 1.0, start: QuarterArc | None = None,
           width: float = WIDTH, spb_z: float = START, **drive) -> tuple:
    """Relax the lamella with its SPB held, from the flat lamella or (``start``) with its
    vertices on that arc. Newton from the flat film to a prescribed volume finds an
    indefinite Hessian beyond a small bulge (the first sweep's volume projection lifts the
    free vertices and not the held SPB): the volume solves start on the arc."""
    mesh = flat_lamella(width, spb_z, edge, gap)
    if start is not None:
        mesh = on_arc(mesh, start)
    fe = Path(workdir) / f"lamella_{edge:g}.fe"
    fe.write_text(render_hele_shaw(mesh, name=fe.stem, source="orchestrate.studies."
                                   "lamella_static", width=width, gap=gap,
                                   spb_note="held fixed at z = start",
                                   start=f"the lamella with its SPB at z = {spb_z}", **drive))
    with CellFilm(fe, mesh.labels, drive=True) as film:
        film.surface.fix_plate(True)
        relaxed, p_e, sweeps = film.relax()
        contact = film.contact(relaxed, p_e)
        volume = film.gas()[0]
        area = film.surface.area()
    return relaxed, p_e, contact, volume, area, sweeps


def held_pressure(workdir: Path, pressure: float, edge: float, gap: float = 1.0,
                  width: float = WIDTH, spb_z: float = START) -> dict:
    """The lamella under ``pressure`` with its SPB held at ``spb_z``: errors against the
    arc (``shape`` in the unit of ``gap``, ``area`` relative to the flat lamella's)."""
    mesh, p_e, contact, _, area, sweeps = _solve(workdir, edge, gap, width=width,
                                                 spb_z=spb_z, pressure=pressure)
    arc = QuarterArc(pressure / 4.0, spb_z, gap, width)
    err = contact.cos_psi - arc.cos_psi
    # what orchestrate.physics.contact reads from the area gradient alone
    area_only = area_contact.contact_angles(mesh, spb_chains(mesh))[0].cos_psi
    return {"edge": edge, "vertices": len(mesh.points), "sweeps": sweeps,
            "shape": float(np.abs(arc.distance(mesh.points)).max()),
            "area": area / arc.flat_area - arc.area / arc.flat_area,
            "cos_psi_mean": contact.mean - arc.cos_psi,
            "cos_psi_inner": float(np.abs(err[1:-1]).max()),
            "cos_psi_max": float(np.abs(err).max()),
            "area_gradient_mean": float(contact.length @ area_only / contact.length.sum())
                                  - arc.cos_psi,
            "p_evolver": p_e}


def held_volume(workdir: Path, cos_psi: float, edge: float, gap: float = 1.0) -> dict:
    """The lamella holding the gas of the arc of ``cos_psi``, its SPB held: Evolver's
    pressure against that arc's ``4c``."""
    arc = QuarterArc(cos_psi, START, gap, WIDTH)
    mesh, p_e, contact, volume, _, sweeps = _solve(workdir, edge, gap, start=arc,
                                                   volume=arc.volume)
    return {"edge": edge, "vertices": len(mesh.points), "sweeps": sweeps,
            "volume": volume - arc.volume,
            "pressure": pressure_from_evolver(p_e, gap) - arc.pressure,
            "cos_psi_mean": contact.mean - arc.cos_psi}


def observed_orders(edges: list[float], errors: list[float]) -> list[float]:
    """``log(e_k/e_{k+1}) / log(h_k/h_{k+1})`` between successive edges."""
    return [math.log(abs(errors[k] / errors[k + 1])) / math.log(edges[k] / edges[k + 1])
            if errors[k] and errors[k + 1] else math.nan for k in range(len(edges) - 1)]


def _table(rows: list[dict], keys: list[str]) -> str:
    edges = [r["edge"] for r in rows]
    head = "| edge | vertices | " + " | ".join(keys) + " |"
    lines = [head, "|" + "---|" * (2 + len(keys))]
    for r in rows:
        lines.append(f"| {r['edge']:.4f} | {r['vertices']} | " +
                     " | ".join(f"{r[k]:.3e}" for k in keys) + " |")
    orders = {k: observed_orders(edges, [r[k] for r in rows]) for k in keys}
    lines.append("| order | | " + " | ".join(", ".join(f"{o:.2f}" for o in orders[k])
                                            for k in keys) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edges", type=float, nargs="+", default=list(EDGES))
    ap.add_argument("--out", type=Path, default=Path("runs/lamella_static"))
    args = ap.parse_args(argv)
    parts = []
    with tempfile.TemporaryDirectory(prefix="lamella-") as tmp:
        for pressure in (1.0, 3.0):
            rows = [held_pressure(Path(tmp), pressure, e) for e in args.edges]
            parts.append(f"SPB held, pressure P = {pressure:g} (c = {pressure / 4:g}): errors\n\n"
                         + _table(rows, ["shape", "area", "cos_psi_mean", "cos_psi_inner",
                                         "cos_psi_max", "area_gradient_mean"]))
        for c in (0.25, 0.75):
            rows = [held_volume(Path(tmp), c, e) for e in args.edges]
            parts.append(f"SPB held, volume of the arc c = {c:g} (P = {4 * c:g}): errors\n\n"
                         + _table(rows, ["pressure", "cos_psi_mean"]) +
                         f"\n\n(the prescribed volume is met to "
                         f"{max(abs(r['volume']) for r in rows):.0e})")
    text = "\n\n".join(parts) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "static.md").write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
