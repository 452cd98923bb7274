"""How stiff the friction law makes the SPB: the decay rate of its fastest wiggle, which
caps an explicit step (``dt * lambda < 2``). Rates in ``1 / (R/v0)``.
"""

from __future__ import annotations

import numpy as np

from orchestrate.physics.contact import ContactAngles
from orchestrate.physics.spb import SpbChain


def spb_stiffness(contacts: list[ContactAngles], masks: list[np.ndarray], law) -> float:
    """Decay rate of the fastest SPB wiggle the mesh can hold (1 / (R/v0)).

    A wiggle of wavenumber k moves the contact angle by ``d cos Psi = -k dX``
    (the film near the SPB is a harmonic graph over the plate), so it decays at
    ``lambda = v'(c) k``; the mesh holds ``k <= pi / l`` with ``l`` the SPB spacing.
    Explicit steps are stable while ``dt * lambda < 2``. At a mirror end ``l`` is the
    whole dual length, twice the stored half: the chain goes on in its mirror image.
    Against the eigenvalues of the SPB speeds' Jacobian measured by finite
    differences (each column a displaced vertex and a relaxed film;
    ``tests/evolver/test_stiffness.py``) this overestimates by 1.2 on the draft mesh
    at the start and by 1.4-1.5 on the standard mesh at steps 200 and 600 of the
    default scene; with the stored half at the mirror end, the neck's end vertex
    doubled it (2.6-2.7).

    ``contacts``: the film's contact angles, chain by chain; ``masks``: per chain, its
    moving vertices; ``law``: the friction law (its ``slope``, ``dv/d cos Psi``).
    """
    rates = [law.slope(ca.cos_psi[m]) * np.pi / (ca.length[m] * whole[m])
             for ca, mask in zip(contacts, masks)
             for whole in [mirror_ends(ca.chain)]
             for m in [mask & (ca.length > 0)]]
    rates = np.concatenate(rates) if rates else np.zeros(0)
    return float(rates.max()) if rates.size else 0.0


def mirror_ends(chain: SpbChain) -> np.ndarray:
    """Per chain vertex: 2 at an end on a mirror (its stored dual length is half the
    whole one), else 1."""
    whole = np.ones(len(chain.vertices))
    if chain.mirror_start:
        whole[0] = 2.0
    if chain.mirror_end:
        whole[-1] = 2.0
    return whole
