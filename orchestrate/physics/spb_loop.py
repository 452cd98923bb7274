"""A closed surface Plateau border (one loop, no ends): its order, tangents and the film's
contact angle on its wall, for films whose SPB never meets a mirror plane (the one-sided
film on its tube).

The loop is ordered by its vertices' neighbours along the film's border edges; no facet
orientation is used (a one-sided film induces none on its border). The contact angle
follows :mod:`orchestrate.physics.contact`: ``F_i = -grad_i A`` over the vertex's whole
facet fan, ``N = n_w x T`` with ``T`` the loop's unit tangent in its order (the bisector
of the two edge directions, made tangential to the wall) and ``n_w`` the wall's outward
normal, ``cos Psi = F.N / |(F.N, F.n_w)|``. Reversing the loop flips ``N`` and the sign
of ``cos Psi`` together, so the pull ``sign(cos Psi) N`` is the same either way; on a
one-sided film the sign of ``cos Psi`` is a convention of the loop's direction.
Lengths in ``R``.
"""

from __future__ import annotations

import numpy as np

from orchestrate.physics.contact import ContactAngles, area_gradient
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import SpbChain
from orchestrate.physics.wall import Wall


def spb_loop(mesh: Mesh, on_spb: np.ndarray) -> np.ndarray:
    """The SPB's vertices in order around its one closed loop (the film's border edges
    whose two ends are on it), from the lowest index towards its smaller neighbour.
    Raises ValueError unless they form exactly one simple loop."""
    border = mesh.border_edges()
    keep = on_spb[border[:, 0]] & on_spb[border[:, 1]]
    nbrs: dict[int, list[int]] = {}
    for a, c in border[keep].tolist():
        nbrs.setdefault(a, []).append(c)
        nbrs.setdefault(c, []).append(a)
    if not nbrs or any(len(v) != 2 for v in nbrs.values()):
        raise ValueError("the SPB's border edges do not form simple loops")
    start = min(nbrs)
    loop = [start]
    nxt = min(nbrs[start])
    while nxt != start:
        loop.append(nxt)
        a, c = nbrs[nxt]
        nxt = c if a == loop[-2] else a
    if len(loop) != len(nbrs):
        raise ValueError(f"the SPB's {len(nbrs)} vertices lie on more than one loop")
    return np.array(loop, int)


def loop_tangents(points: np.ndarray, loop: np.ndarray, wall: Wall) -> np.ndarray:
    """Unit tangents at the loop's vertices, in its order, in the wall's tangent plane."""
    p = points[loop]
    e = np.roll(p, -1, axis=0) - p
    e /= np.linalg.norm(e, axis=1)[:, None]
    t = wall.finish_tangents(e + np.roll(e, 1, axis=0), p)
    return t / np.linalg.norm(t, axis=1)[:, None]


def loop_contact_angles(mesh: Mesh, loop: np.ndarray, wall: Wall) -> ContactAngles:
    """``cos Psi``, in-wall normals ``N``, tangents, dual lengths and forces along the loop."""
    force = -area_gradient(mesh.points, mesh.faces)[loop]
    p = mesh.points[loop]
    t = loop_tangents(mesh.points, loop, wall)
    n = wall.in_wall_normals(t, p)
    fn, fw = np.einsum("ij,ij->i", force, n), wall.normal_part(force, p)
    lengths = 0.5 * (np.linalg.norm(np.roll(p, -1, 0) - p, axis=1)
                     + np.linalg.norm(p - np.roll(p, 1, 0), axis=1))
    return ContactAngles(SpbChain(loop), fn / np.hypot(fn, fw), n, t, lengths, force)
