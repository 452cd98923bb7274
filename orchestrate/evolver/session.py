"""One Evolver process holding a film: the driver and the film's surface in it, started
from a datafile and closed with its costs (CPU seconds, waits, batches, sweeps)."""

from __future__ import annotations

import math
from pathlib import Path

from orchestrate.evolver.driver import Evolver
from orchestrate.evolver.surface import EXPECTED_WARNINGS, Surface
from orchestrate.physics.wall import Wall


class Session:
    """One Evolver process holding the film, started from a datafile."""

    def __init__(self, datafile: Path, labels: tuple[str, ...], log_path: Path | None, *,
                 wall: Wall | tuple[Wall, ...] | None, timeout: float = 300.0,
                 factorisation: str = "min_degree", body: bool = False):
        """``timeout``: seconds Evolver may take for one batch (scene ``relax.timeout``);
        ``factorisation``: how Evolver factors the Hessian (scene ``relax.factorisation``);
        ``wall``: the wall the film's SPB lies on, or its walls (their procedures are
        read); ``body``: the datafile has the gas body of a drive."""
        self.evolver = Evolver(datafile, log_path=log_path, timeout=timeout,
                               allow_warnings=EXPECTED_WARNINGS)
        self.surface = Surface(self.evolver, labels, wall, body)
        self.surface.factorisation(factorisation)

    def close(self) -> tuple[float, float, int, int]:
        """Stop Evolver; returns (its CPU seconds, seconds waited for it, batches,
        relaxation sweeps)."""
        cpu = self.evolver.cpu_seconds()
        wait, batches = self.evolver.wait_s, self.evolver.batches
        sweeps = self.surface.sweeps
        self.surface.close()
        self.evolver.close()
        return (cpu if math.isfinite(cpu) else 0.0), wait, batches, sweeps
