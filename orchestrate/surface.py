"""The film held by a running Evolver: the physics-level operations on it.

Every Evolver command the orchestrator sends is written here (or in
``evolver/*.cmd``), so the loop reads as physics: relax, export, move the SPB,
stretch, remesh, dump. Lengths in ``R``; areas in ``R^2`` for the stored part of the
film (the quarter, say); Evolver's film tension is 1.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from orchestrate.driver import Evolver, EvolverError, pack_statements
from orchestrate.film import parse_export
from orchestrate.mesh import Mesh
from orchestrate.paths import command_file

#: Warnings Evolver prints during normal work that do not mean failure (none so far:
#: everything else raises). "Hessian not positive definite" is handled per sweep.
EXPECTED_WARNINGS: tuple[str, ...] = ()
INDEFINITE = r"WARNING 1825"  # Hessian not positive definite

RELAX_COMMANDS = {
    "hessian": "hessian",
    "hessian_seek": "hessian_seek",
    "g": "g {g_steps}",
    "cg": "g {g_steps}",
}


class Surface:
    """A film loaded in Evolver; ``labels`` are its declared constraints."""

    def __init__(self, evolver: Evolver, labels: tuple[str, ...]):
        self.ev = evolver
        self.labels = labels
        self.ev.run(f'quietload on; read "{command_file("film.cmd")}"', what="loading evolver/film.cmd")
        self._conj = False

    # -- state ----------------------------------------------------------------------
    def export(self) -> Mesh:
        """The current mesh (positions to 17 digits, Evolver's vertex ids)."""
        return parse_export(self.ev.run("export_film"), self.labels)

    def scalar(self, expr: str) -> float:
        """Evaluate one Evolver expression."""
        out = self.ev.run(f'printf "%.17g\\n", {expr}')
        try:
            return float(out.split()[-1])
        except (IndexError, ValueError):
            raise EvolverError(f"expected a number for {expr!r}", command=expr,
                               tail=out, datafile=self.ev.datafile) from None

    def area(self) -> float:
        """Total area of the stored film (``R^2``)."""
        return self.scalar("total_area")

    # -- relaxation -----------------------------------------------------------------
    def relax_sweep(self, method: str, g_steps: int = 20) -> bool:
        """One relaxation sweep with the fixed vertices held (see :data:`RELAX_COMMANDS`).

        Returns True if Evolver found the Hessian not positive definite (the film is
        unstable, or far from equilibrium, for normal motions); the sweep still ran.
        """
        want_conj = method == "cg"
        if want_conj != self._conj:
            self.ev.run("conj_grad on" if want_conj else "conj_grad off")
            self._conj = want_conj
        out = self.ev.run("quiet on; " + RELAX_COMMANDS[method].format(g_steps=g_steps) +
                          "; quiet off", allow=[INDEFINITE])
        return "WARNING 1825" in out

    def lowest_eigenvalue(self) -> float:
        """Lowest eigenvalue of the area Hessian for normal motions, with Evolver's
        linear metric (so it approximates the smooth Jacobi operator's, in 1/R^2)."""
        out = self.ev.run("linear_metric on; quiet on; ritz(-1, 2); quiet off; linear_metric off; "
                          'printf "@EIG %.17g\\n", last_eigenvalue')
        m = re.search(r"@EIG (\S+)", out)
        if not m:
            raise EvolverError("no eigenvalue from ritz", command="ritz(-1, 2)", tail=out,
                               datafile=self.ev.datafile)
        return float(m.group(1))

    def negative_eigenvalues(self) -> int:
        """Number of negative eigenvalues of the area Hessian (0 = stable)."""
        out = self.ev.run("eigenprobe 0")
        m = re.search(r"Eigencounts:\s*(\d+)\s*<", out)
        if not m:
            raise EvolverError("no eigencounts from eigenprobe", command="eigenprobe 0",
                               tail=out, datafile=self.ev.datafile)
        return int(m.group(1))

    # -- moves ----------------------------------------------------------------------
    def set_positions(self, ids: np.ndarray, points: np.ndarray, axes: str = "xyz") -> None:
        """Move vertices ``ids`` to ``points`` (coordinates named in ``axes`` only)."""
        cols = {"x": 0, "y": 1, "z": 2}
        stmts = [f"vertex[{int(i)}].{a}:={p[cols[a]]:.17g}"
                 for i, p in zip(ids, points) for a in axes]
        if stmts:
            self.ev.run(pack_statements(stmts))

    def fix_plate(self, fixed: bool = True) -> None:
        """Hold the SPB (vertices on the plate) fixed while the film relaxes, or free it."""
        self.ev.run(("fix" if fixed else "unfix") + " vertex where on_constraint plate")

    def stretch(self, factor: float) -> None:
        """Scale ``z`` of the film and the rings by ``1 + factor``."""
        self.ev.run(f"stretch_film({1.0 + factor:.17g})")

    def remesh_edges(self, edge_min: float, edge_max: float, needle: float) -> tuple[int, int]:
        """Refine edges longer than ``edge_max``, then delete those shorter than
        ``edge_min`` or than ``needle`` times the longest edge of their facets; returns
        (vertices added, vertices removed)."""
        out = self.ev.run(f"quiet on; remesh_edges({edge_min:.17g}, {edge_max:.17g}, "
                          f"{needle:.17g}); quiet off")
        m = re.search(r"@EDGES (-?\d+) (-?\d+)", out)
        if not m:
            raise EvolverError("remesh_edges printed no counts", tail=out,
                               datafile=self.ev.datafile)
        return int(m.group(1)), int(m.group(2))

    def smooth(self, average: bool = True) -> tuple[int, int]:
        """Equiangulate, then (``average``) vertex-average the free vertices once;
        returns (edges swapped, vertices averaged)."""
        out = self.ev.run(f"quiet on; smooth_film({int(average)}); quiet off")
        m = re.search(r"@SMOOTH (-?\d+) (-?\d+)", out)
        if not m:
            raise EvolverError("smooth_film printed no counts", tail=out,
                               datafile=self.ev.datafile)
        return int(m.group(1)), int(m.group(2))

    def dump(self, path: Path) -> None:
        """Write an Evolver dump of the current surface to ``path``."""
        self.ev.run(f'dump "{Path(path).resolve()}"')

    def command(self, text: str) -> str:
        """Send raw commands (escape hatch for tests and benchmarks)."""
        return self.ev.run(text)
