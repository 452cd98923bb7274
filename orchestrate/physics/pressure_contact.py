"""Contact angle ``Psi`` of a film under a pressure difference, at every SPB vertex.

:mod:`orchestrate.physics.contact` reads ``cos Psi`` from the force ``-grad_i A`` on an SPB
vertex, which on a minimal surface is the film's conormal times the vertex's share of SPB
length, to second order in the edge length. A film under a pressure difference is not
minimal: each interior vertex balances ``grad_i A = p grad_i V``, and at an SPB vertex
``-grad_i A`` carries, besides the pull of the film, the curvature force of its half fan,
``~ p`` times its area, a normal force of relative size ``O(edge / r)``: ``cos Psi`` read
from it is wrong at first order. The force the film exerts on the SPB (the reaction the
held vertex needs) is minus the gradient of the whole energy ``E = A - p V``::

    F_i = -grad_i A + p grad_i V

which vanishes at every free vertex of a relaxed film and gives ``cos Psi`` as before
(the formula of :mod:`orchestrate.physics.contact`). Units as in Evolver: tension 1,
``p`` Evolver's pressure (``1/length``), ``V`` the body's volume.

The volume is Evolver's (its default, not ``symmetric_content``): the integral of
``z dx dy`` over the body's facets, ``sign`` times the sum over the facets as oriented
(``sign = -1``: the Hele-Shaw lamella's facets point into its gas, see
:mod:`orchestrate.physics.hele_shaw_mesh`). Walls parallel to ``z`` add nothing to it.
Its gradient is taken as the rate of swept volume (:func:`volume_gradient`), which is
free of the origin of ``z`` at the film's border.
"""

from __future__ import annotations

import numpy as np

from orchestrate.physics.contact import ContactAngles, angles_from_force, area_gradient, spb_fans
from orchestrate.physics.mesh import Mesh, MirrorPlane, cross
from orchestrate.physics.spb import SpbChain
from orchestrate.physics.wall import Wall


def facet_volumes(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``∫ z dx dy`` over each oriented facet: its mean ``z`` times its signed area
    projected on the ``xy`` plane (positive for a normal along ``+z``)."""
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    projected = 0.5 * cross(b - a, c - a)[:, 2]
    return projected * (a[:, 2] + b[:, 2] + c[:, 2]) / 3.0


def volume_gradient(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Rate of the volume swept by each vertex, (N, 3): ``(1/3) sum_f A_f n_f`` over its
    fan (``A_f n_f = (b - a) x (c - a) / 2``, facets as oriented).

    Moving vertex ``a`` by ``d`` sweeps the tetrahedra ``(a, b, c, a + d)`` of its fan,
    ``d . (b - a) x (c - a) / 6`` each. At a vertex with a closed fan this is the gradient
    of ``sum_f ∫_f z dx dy``; at a border vertex that gradient has an extra term
    ``(z/2) e_z x (end - start)`` of its open fan, which depends on the origin of ``z``
    (the volume Evolver counts from ``z = 0``) and lies along the wall's normal for a
    vertex on a wall parallel to ``z``: the wall takes it up. The swept volume has no
    such term, and agrees with Evolver's gradient along such a wall.
    """
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    weighted = cross(b - a, c - a) / 6.0  # (1/3) A_f n_f
    index = faces.T.ravel()
    t = np.concatenate([weighted, weighted, weighted])
    n = len(points)
    return np.stack([np.bincount(index, t[:, k], n) for k in range(3)], axis=1)


def energy_forces(mesh: Mesh, pressure: float, sign: float = -1.0,
                  faces: np.ndarray | None = None) -> np.ndarray:
    """``F_i = -grad_i (A - p V)``, V the body's volume (``sign`` as above), (N, 3);
    ``faces``: restrict the sums to these facets (e.g. the SPB's fans)."""
    f = mesh.faces if faces is None else faces
    return -area_gradient(mesh.points, f) + pressure * sign * volume_gradient(mesh.points, f)


def contact_angles(mesh: Mesh, chains: list[SpbChain], pressure: float, sign: float = -1.0,
                   wall: Wall | None = None, fans: np.ndarray | None = None,
                   mirrors: dict[str, MirrorPlane] | None = None) -> list[ContactAngles]:
    """``cos Psi`` at every vertex of every SPB chain on ``wall`` (the plate unless said
    otherwise) from ``F_i = -grad_i (A - p V)``; ``pressure`` Evolver's ``p_E``; ``fans``:
    :func:`orchestrate.physics.contact.spb_fans` of this topology, if the caller has it;
    ``mirrors`` as in :func:`orchestrate.physics.contact.angles_from_force`."""
    if not chains:
        return []
    force = energy_forces(mesh, pressure, sign, spb_fans(mesh, chains) if fans is None else fans)
    return angles_from_force(mesh, chains, force, wall, mirrors)
