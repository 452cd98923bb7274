"""The gas a declared drive puts behind the film: the datafile's body, at a fixed pressure
or with a volume pushed in at a fixed rate (a flux), and what the film's step needs of
it.

Only a scene that declares a drive has one (its system's ``gas_body``): without it
there is no body, no volume and no pressure work. With it, the film is no minimal
surface: it minimises ``E = A - p V`` (Evolver's energy, tension 1), so

* the force the film exerts on an SPB vertex, from which ``cos Psi`` is read, is
  ``-grad (A - p V)`` (:mod:`orchestrate.physics.pressure_contact`): the area gradient
  alone carries the curvature force of the vertex's half fan, a first-order bias;
* the energy balance of a step is ``dA = -dt sum v cos(Psi) l + p dV``: the area may
  grow (a flux bulges the lamella) while the energy falls, and the health checks judge
  the energy (:meth:`GasBody.work`);
* a flux's volume is a function of time, ``V(t) = volume0 + flux t``, set before each
  relaxation at the time the film is moved to (the integrators say which).

Units: the datafile's (lengths in the scene's unit, Evolver's pressure ``p_E`` per
length), times in ``L/v0``; ``pressure_scale`` turns ``p_E`` into the scene's pressure
(``h Δp / γ = 2 h p_E`` in a Hele-Shaw cell, :mod:`orchestrate.physics.lamella`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class GasBody:
    """The gas body of a drive (module docstring).

    ``sign``: +1 if the body lists the film's facets as oriented (their normals out of
    the gas), -1 if reversed; ``flux``: the volume pushed into the stored part per unit
    time (0: a fixed pressure); ``volume0``: the volume at ``t = 0`` (a flux's);
    ``pressure_scale``: the scene's pressure per Evolver's ``p_E``.
    """

    sign: float = -1.0
    flux: float = 0.0
    volume0: float = math.nan
    pressure_scale: float = 1.0

    def volume_at(self, tau: float) -> float:
        """The prescribed volume at time ``tau`` (a flux drive)."""
        return self.volume0 + self.flux * tau

    @staticmethod
    def work(before: tuple[float, float], after: tuple[float, float]) -> float:
        """``int p dV`` between two relaxed films' ``(volume, p_E)``, by the trapezoidal
        rule: the pressure's share of the area change (Evolver's units)."""
        return 0.5 * (before[1] + after[1]) * (after[0] - before[0])
