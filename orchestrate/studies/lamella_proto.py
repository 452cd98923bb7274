"""A quasi-static translating lamella in the Hele-Shaw cell, stepped without the main
loop: a prototype of the lamella system's step, to de-risk its dynamics.

Usage (prints the table of docs/lamella.md, "Translation"; about a CPU minute)::

    python -m orchestrate.studies.lamella_proto [--edges 0.144 0.0722 0.0361]

Each step (explicit Euler in time ``h/v0``, lengths in ``h``):

1. relax the lamella with its SPB held (Newton until ``cos Psi`` settles);
2. read ``cos Psi`` at every SPB vertex from the gradient of ``A - p_E V``
   (:mod:`orchestrate.physics.pressure_contact`), ``p_E`` the gas's pressure;
3. move each SPB vertex by ``law.speed(cos Psi) dt`` along its in-plane normal
   (``+z``), and every free vertex by the move of the SPB vertex nearest to it in ``x``
   (a rigid carry: every wall and mirror is parallel to ``z``, so a move along ``z``
   keeps every vertex on its constraints, and the mesh translates whole -- a carry that
   decays away from the SPB would let the relaxation, which moves vertices along the
   film's normal only, slide them towards the plate step after step);
4. with a flux drive, add ``Q/4 dt`` to the quarter's prescribed gas volume.

``pressure`` drive: the speed must be ``law.speed(P/4)`` at once; ``flux``: the
pressure must settle at ``4 c`` with ``law.speed(c) = V`` (``4 V^n``), along the stepped
exact lamella (:func:`orchestrate.physics.lamella.flux_steps`).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

from orchestrate.evolver.hele_shaw_cell import CellFilm
from orchestrate.evolver.hele_shaw_render import render_hele_shaw
from analysis.kernel.friction import FrictionLaw, PowerLaw
from orchestrate.physics.hele_shaw_mesh import flat_lamella
from orchestrate.physics.lamella import (QuarterArc, area_norm, flux_pressure,
                                         flux_volume_rate, pressure_from_evolver, speed)
from orchestrate.physics.mesh import Mesh
from orchestrate.studies.lamella_static import EDGES, observed_orders

WIDTH, START = 2.0, 1.0


@dataclass
class Track:
    """The time series of one run (one row per relaxed state): ``t`` (``h/v0``),
    ``spb_z`` (the SPB's mean ``z``, weighted by the vertices' shares of its length,
    ``h``), ``pressure`` (``h Δp/γ``), ``cos_psi`` (min, mean, max along the SPB),
    ``area_norm`` (area over the flat lamella's) and ``spb_spread`` (range of the SPB
    vertices' ``z``, ``h``: how far the SPB is from straight)."""

    t: list[float] = field(default_factory=list)
    spb_z: list[float] = field(default_factory=list)
    pressure: list[float] = field(default_factory=list)
    cos_psi: list[tuple[float, float, float]] = field(default_factory=list)
    area_norm: list[float] = field(default_factory=list)
    spb_spread: list[float] = field(default_factory=list)
    sweeps: int = 0

    def speed(self) -> np.ndarray:
        """The SPB's mean speed over each step (``v0``)."""
        return np.diff(self.spb_z) / np.diff(self.t)


def carry_rigidly(mesh: Mesh, spb: np.ndarray, move: np.ndarray) -> np.ndarray:
    """The ``z`` move of every vertex of ``mesh``: SPB vertex ``spb[k]`` moves by
    ``move[k]``, every other by the move of the SPB vertex nearest to it in ``x``."""
    x = mesh.points[:, 0]
    order = np.argsort(mesh.points[spb, 0])
    xs = mesh.points[spb[order], 0]
    k = np.clip(np.searchsorted(xs, x), 1, len(xs) - 1)
    nearest = np.where(np.abs(x - xs[k - 1]) <= np.abs(x - xs[k]), k - 1, k)
    out = move[order][nearest]
    out[spb] = move
    return out


def translate(workdir: Path, drive: str, value: float, law: FrictionLaw, edge: float,
              dt: float, steps: int, width: float = WIDTH) -> Track:
    """Step the lamella ``steps`` times under a ``"pressure"`` (``value = P``) or
    ``"flux"`` (``value = V``, ``v0``) drive from the flat lamella at ``z = START``."""
    mesh = flat_lamella(width, START, edge)
    flat = QuarterArc(0.0, START, 1.0, width)
    body = {"pressure": value} if drive == "pressure" else {"volume": flat.volume}
    fe = Path(workdir) / f"lamella_{drive}_{edge:.4g}.fe"
    fe.write_text(render_hele_shaw(mesh, name=fe.stem, source="orchestrate.studies."
                                   "lamella_proto", width=width,
                                   spb_note="held while the film relaxes, moved by the "
                                            "friction law between relaxations",
                                   start=f"the flat lamella at z = {START}", **body))
    rate = flux_volume_rate(value, width) if drive == "flux" else 0.0
    track = Track()
    with CellFilm(fe, mesh.labels, drive=True) as film:
        film.surface.fix_plate(True)
        volume = flat.volume
        for k in range(steps + 1):
            mesh, p_e, sweeps = film.relax()
            track.sweeps += sweeps
            contact = film.contact(mesh, p_e)
            z = mesh.points[contact.vertices, 2]
            track.t.append(k * dt)
            track.spb_z.append(float(contact.length @ z / contact.length.sum()))
            track.pressure.append(pressure_from_evolver(p_e))
            track.cos_psi.append((float(contact.cos_psi.min()), contact.mean,
                                  float(contact.cos_psi.max())))
            track.area_norm.append(film.surface.area() / flat.flat_area)
            track.spb_spread.append(float(np.ptp(z)))
            if k == steps:
                break
            move = law.speed(contact.cos_psi) * dt
            dz = carry_rigidly(mesh, contact.vertices, move)
            target = mesh.points.copy()
            target[:, 2] += dz
            film.surface.set_positions(mesh.ids, target, axes="xz", defer=True)
            if drive == "flux":
                volume += rate * dt
                film.set_volume(volume)
    return track


#: Time step in units of ``edge / (dv/dc)`` at the expected ``c``: explicit Euler on the
#: SPB is stable below about 0.75-1 of it (measured at the draft edge, n = 2/3: 0.75 ran,
#: 1.0 let a zigzag of the SPB grow, 1.5 broke the relaxation within ten steps).
COURANT = 0.4


def stable_dt(law: FrictionLaw, cos_psi: float, edge: float) -> float:
    """``COURANT * edge / (dv/dc)``: moving one SPB vertex by ``dz`` alone tilts the film
    beside it by about ``dz / edge``, changing its ``cos Psi`` by as much, so the SPB's
    zigzag mode relaxes at a rate ``~ (dv/dc) / edge``: the stiff mode of the step."""
    return COURANT * edge / float(law.slope(np.array([cos_psi]))[0])


def pressure_run(workdir: Path, n: Fraction, edge: float, pressure: float = 1.0,
                 travel: float = 1.0) -> tuple[Track, float]:
    """The pressure drive until the lamella has moved ``travel`` h; returns the track and
    the exact speed ``law.speed(P/4)``."""
    law = PowerLaw(n)
    v = speed(pressure, law)
    dt = stable_dt(law, pressure / 4.0, edge)
    return translate(workdir, "pressure", pressure, law, edge, dt,
                     int(math.ceil(travel / (v * dt)))), v


def flux_run(workdir: Path, n: Fraction, edge: float, flux: float = 0.2,
             duration: float = 4.0) -> tuple[Track, float]:
    """The flux drive for ``duration`` (``h/v0``); returns the track and ``4 V^n``."""
    law = PowerLaw(n)
    p = flux_pressure(flux, law)
    dt = stable_dt(law, p / 4.0, edge)
    return translate(workdir, "flux", flux, law, edge, dt, int(math.ceil(duration / dt))), p


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edges", type=float, nargs="+", default=list(EDGES))
    args = ap.parse_args(argv)
    edges = args.edges
    with tempfile.TemporaryDirectory(prefix="lamella-") as tmp:
        print("| drive | n | exact | " + " | ".join(f"edge {e:.4f}" for e in edges) +
              " | order |")
        print("|---|---|---|" + "---|" * (len(edges) + 1))
        for n in (Fraction(1, 2), Fraction(2, 3), Fraction(1)):
            runs = [pressure_run(Path(tmp), n, e) for e in edges]
            exact = runs[0][1]
            got = [float(np.mean(tr.speed()[-5:])) for tr, _ in runs]
            _row("pressure 1: speed", n, exact, got, edges)
            runs = [flux_run(Path(tmp), n, e) for e in edges]
            exact = runs[0][1]
            got = [tr.pressure[-1] for tr, _ in runs]
            _row("flux 0.2: pressure", n, exact, got, edges)
            got = [tr.area_norm[-1] for tr, _ in runs]
            _row("flux 0.2: area_norm", n, float(area_norm(exact / 4)), got, edges)


def _row(what: str, n: Fraction, exact: float, got: list[float], edges: list[float]) -> None:
    rel = [g / exact - 1 for g in got]
    orders = observed_orders(edges, rel) if len(edges) > 1 else []
    print(f"| {what} | {n} | {exact:.6f} | " +
          " | ".join(f"{g:.6f} ({r:+.1e})" for g, r in zip(got, rel)) + " | " +
          ", ".join(f"{o:.2f}" for o in orders) + " |")


if __name__ == "__main__":
    main()
