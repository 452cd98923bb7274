"""Contact angle ``Psi`` of the film on its wall (the plate, a rod), at every SPB vertex.

Method (second order in the edge length, docs/model.md, "What driving Evolver taught (and the code relies on)"): the force the film
exerts on SPB vertex ``i`` is minus the gradient of the discrete area with respect
to its position, summed over its whole facet fan::

    F_i = -grad_i A = sum over facets f at i of  (1/2) n_f x e_f

with ``n_f`` the facet's unit normal and ``e_f`` the facet's edge opposite ``i``
(oriented so that the term points into the facet). For a smooth film ``F_i`` is the
film's inward conormal ``u`` times the vertex's share of SPB length, and
``u = cos(Psi) N + sin(Psi) e_y``, ``N`` the in-plane normal of :mod:`orchestrate.physics.spb`.
Hence::

    cos Psi_i = (F_i . N_i) / sqrt((F_i . N_i)^2 + (F_i . e_y)^2)

On another wall (:mod:`orchestrate.physics.wall`) ``e_y`` is the wall's normal ``n_w``
at the vertex and ``N = n_w x T`` the SPB's normal within the wall.

The component of ``F_i`` along the SPB tangent (a discretisation artefact of
unequal spacing) is dropped, and dividing by the magnitude of the normal part,
rather than by an estimated dual length, cancels the length error. At a mirror end
the fan is half of the symmetric fan; its spurious component along the mirror
normal is orthogonal to both ``N`` and ``e_y`` and drops out. ``Psi = pi/2``: film
perpendicular to the plate; ``cos Psi > 0``: the film leans along ``N`` and pulls
the SPB that way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchestrate.physics.mesh import Mesh, MirrorPlane, cross
from orchestrate.physics.spb import PLATE, SpbChain, dual_lengths, tangents
from orchestrate.physics.wall import Wall


def area_gradient(points: np.ndarray, faces: np.ndarray,
                  only: np.ndarray | None = None) -> np.ndarray:
    """Gradient of the total facet area with respect to each vertex: (N, 3).

    ``only``: optional vertex mask; facets touching none of these are skipped
    (their contribution to the masked vertices is zero anyway).
    """
    if only is not None:
        faces = faces[only[faces].any(axis=1)]
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    normal = cross(b - a, c - a)
    unit = normal / np.linalg.norm(normal, axis=1)[:, None]
    # the three corners' terms, summed per vertex in this order (as np.add.at would)
    index = faces.T.ravel()
    terms = 0.5 * np.concatenate([cross(unit, c - b), cross(unit, a - c), cross(unit, b - a)])
    n = len(points)
    return np.stack([np.bincount(index, terms[:, k], n) for k in range(3)], axis=1)


@dataclass
class ContactAngles:
    """Per-vertex contact data along one SPB chain (arrays in chain order).

    ``cos_psi``: cosine of the contact angle; ``normal``: in-plane unit normal
    ``N``; ``tangent``; ``length``: dual length (share of SPB length, in ``R``);
    ``force``: ``F_i = -grad_i A`` (in ``R``, per unit tension).
    """

    chain: SpbChain
    cos_psi: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    length: np.ndarray
    force: np.ndarray


def spb_fans(mesh: Mesh, chains: list[SpbChain]) -> np.ndarray:
    """The facets that touch an SPB vertex, in mesh order: what :func:`contact_angles`
    reads (a function of the topology alone, so a caller may keep it between steps)."""
    mask = np.zeros(len(mesh.points), bool)
    for ch in chains:
        mask[ch.vertices] = True
    return mesh.faces[mask[mesh.faces].any(axis=1)]


def contact_angles(mesh: Mesh, chains: list[SpbChain], wall: Wall | None = None,
                   fans: np.ndarray | None = None,
                   mirrors: dict[str, MirrorPlane] | None = None) -> list[ContactAngles]:
    """``cos Psi`` and in-wall normals at every vertex of every SPB chain (on the plate
    unless ``wall`` says otherwise; ``fans``: :func:`spb_fans` of this mesh's topology,
    if the caller has it), from the area gradient (a minimal surface)."""
    if not chains:
        return []
    force = -area_gradient(mesh.points, spb_fans(mesh, chains) if fans is None else fans)
    return angles_from_force(mesh, chains, force, wall, mirrors)


def angles_from_force(mesh: Mesh, chains: list[SpbChain], force: np.ndarray,
                      wall: Wall | None = None,
                      mirrors: dict[str, MirrorPlane] | None = None) -> list[ContactAngles]:
    """``cos Psi`` at every vertex of the ``chains`` on ``wall`` (the plate unless said
    otherwise) from ``force`` (N, 3), the force the film exerts on each vertex: minus
    the gradient of its energy (the area, or ``A - p V`` for a film under a pressure,
    :mod:`orchestrate.physics.pressure_contact`). ``mirrors``: the film's mirror planes,
    on which a chain may end (default those through the origin)."""
    wall = PLATE if wall is None else wall
    out = []
    for ch in chains:
        f = force[ch.vertices]
        p = mesh.points[ch.vertices]
        t = tangents(mesh.points, ch, wall, mirrors)
        n = wall.in_wall_normals(t, p)
        fy = wall.normal_part(f, p)
        fn = np.einsum("ij,ij->i", f, n)
        cos_psi = fn / np.hypot(fn, fy)
        out.append(ContactAngles(ch, cos_psi, n, t, dual_lengths(mesh.points, ch), f))
    return out
