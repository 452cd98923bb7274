"""The Hele-Shaw cell's lamella held by a running Evolver: load, the gas body's state,
relaxation to convergence, and the contact angle along the SPB on the plate.

A thin layer over :class:`orchestrate.evolver.surface.Surface` (which drives every film)
for what the cell adds: the gas body of a declared drive (``gas_state`` and
``set_gas_volume`` of ``templates/hele_shaw.fe.j2``) and ``cos Psi`` read from the
gradient of the energy ``A - p V`` (:mod:`orchestrate.physics.pressure_contact`). Lengths
in ``h``; pressures are Evolver's ``p_E`` unless named ``P`` (``h Δp/γ = 2 h p_E``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from orchestrate.evolver.driver import Evolver
from orchestrate.evolver.hele_shaw_render import PillarGeometry
from orchestrate.evolver.surface import Surface
from orchestrate.physics import pressure_contact
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import spb_chains, dual_lengths
from orchestrate.physics.wall import Plane, UprightCylinder


@dataclass(frozen=True)
class Contact:
    """``cos Psi`` along the SPB on the plate: per vertex (chain order), its mean
    weighted by the vertices' shares of SPB length, and those shares (``h``)."""

    cos_psi: np.ndarray
    mean: float
    length: np.ndarray
    vertices: np.ndarray  # mesh indices, chain order


class CellFilm:
    """A cell's film (datafile rendered by :mod:`orchestrate.evolver.hele_shaw_render`)
    loaded in Evolver; ``drive``: whether the datafile has the gas body."""

    def __init__(self, datafile: Path | str, labels: tuple[str, ...], drive: bool,
                 log_path: Path | str | None = None, timeout: float = 120.0,
                 pillar: PillarGeometry | None = None):
        """``pillar``: the datafile's pillar, if it has one (its wall and procedures)."""
        self.ev = Evolver(datafile, log_path=log_path, timeout=timeout)
        walls = (Plane(0.0),) + ((UprightCylinder(pillar.radius, 0.0, pillar.position),)
                                 if pillar is not None else ())
        try:
            self.surface = Surface(self.ev, labels, walls, body=drive)
        except BaseException:
            self.ev.close()
            raise
        self.drive = drive

    def close(self) -> None:
        self.surface.close()
        self.ev.close()

    def __enter__(self) -> "CellFilm":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the gas --------------------------------------------------------------------
    def gas(self) -> tuple[float, float]:
        """``(volume, p_E)`` of the gas body (``h^3``, ``1/h``); ``(0, 0)`` without one."""
        return self.surface.gas() if self.drive else (0.0, 0.0)

    # -- relaxation -----------------------------------------------------------------
    def contact(self, mesh: Mesh, p_evolver: float) -> Contact:
        """``cos Psi`` along the SPB of ``mesh`` under the gas pressure ``p_evolver``."""
        chains = spb_chains(mesh)
        if len(chains) != 1:
            raise ValueError(f"expected one SPB on the plate, found {len(chains)}")
        ca = pressure_contact.contact_angles(mesh, chains, p_evolver)[0]
        share = dual_lengths(mesh.points, chains[0])
        return Contact(ca.cos_psi, float(share @ ca.cos_psi / share.sum()), share,
                       chains[0].vertices)

    def relax(self, tolerance: float = 1e-10, max_sweeps: int = 12,
              method: str = "hessian") -> tuple[Mesh, float, int]:
        """Newton sweeps until ``cos Psi`` changes by less than ``tolerance`` at every
        SPB vertex between two sweeps; returns ``(mesh, p_E, sweeps)``. Raises
        RuntimeError if it has not settled after ``max_sweeps``."""
        before, change = None, np.inf
        for k in range(1, max_sweeps + 1):
            _, mesh = self.surface.relax_and_export(method)
            p = self.gas()[1]
            now = self.contact(mesh, p).cos_psi
            if before is not None:
                change = float(np.abs(now - before).max())
                if change < tolerance:
                    return mesh, p, k
            before = now
        raise RuntimeError(f"the lamella did not settle in {max_sweeps} {method} sweeps "
                           f"(last change of cos Psi {change:.3g})")
