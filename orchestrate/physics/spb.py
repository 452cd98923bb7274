"""Surface Plateau borders: the curves where the film meets a wall (the plate face, a rod).

An SPB is a chain of border edges on the wall's constraint (``plate`` for the plate,
see :mod:`orchestrate.physics.wall`), ordered in the direction
the film's facets run them (their induced orientation). With facet normals pointing
out of the catenoid and the plate normal ``e_y`` pointing into the film, the
in-plane normal ``N = e_y x T`` (``T`` the unit tangent in that order) points from
the SPB towards the side where the film leans when ``cos Psi > 0``: the direction in
which a film at ``Psi < pi/2`` pulls it. On any wall the same holds with ``e_y``
replaced by the wall's normal ``n_w`` at the vertex: ``N = n_w x T``. Frame: the plate
face is ``y = t/2``; all vectors are in the lab frame, lengths in ``R``.

At a chain end on a mirror plane the SPB continues into its mirror image, so its
tangent there is the mirror's normal and its in-plane normal lies in the mirror:
the end vertex slides on the mirror. Ends on a ring are fixed. A film may meet several
walls (a plate and a pillar standing on it): each chain lies on one (``SpbChain.wall``),
and a vertex where two chains of two walls meet (a *junction*, on both walls) moves along
the curve the walls share (:func:`junction_velocity`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchestrate.physics.mesh import MIRRORS, Mesh, MirrorPlane, edge_index
from orchestrate.physics.wall import Plane, Wall

#: The plate's face as a wall, for callers that know no other (tangents only use its normal).
PLATE = Plane(0.0)


class SpbError(RuntimeError):
    """The plate-edge graph is not a set of simple chains."""


@dataclass
class SpbChain:
    """One SPB: mesh vertex indices in order; ``mirror_start``/``mirror_end`` name the
    mirror constraint an end lies on (``""`` if none); ``wall``: the label of the wall
    it lies on."""

    vertices: np.ndarray
    mirror_start: str = ""
    mirror_end: str = ""
    wall: str = "plate"

    def movable(self, mesh: Mesh) -> np.ndarray:
        """Mask over ``vertices``: True where the SPB may move (not on a ring)."""
        return mesh.ring[self.vertices] == 0


def spb_chains(mesh: Mesh, label: str = "plate",
               mirrors: dict[str, MirrorPlane] | None = None) -> list[SpbChain]:
    """All SPB chains of ``mesh``, each a path of border edges on the wall ``label``;
    ``mirrors``: the film's mirror planes (default :data:`orchestrate.physics.mesh.MIRRORS`),
    on which a chain may end.

    Raises :class:`SpbError` if a plate vertex has two outgoing (or incoming) SPB
    edges or the edges close into a loop: an SPB that is not a simple curve.
    """
    if label not in mesh.labels:
        return []
    k = mesh.labels.index(label)
    border = mesh.border_edges()
    on_plate = mesh.edge_on[edge_index(mesh, border), k]
    nxt: dict[int, int] = {}
    prv: dict[int, int] = {}
    for a, b in border[on_plate].tolist():
        if a in nxt or b in prv:
            raise SpbError(f"SPB branches at vertex id {mesh.ids[a if a in nxt else b]}")
        nxt[a] = b
        prv[b] = a
    starts = [a for a in nxt if a not in prv]
    chains = []
    used: set[int] = set()
    for s in starts:
        path = [s]
        while path[-1] in nxt:
            path.append(nxt[path[-1]])
            if len(path) > len(mesh.points):
                raise SpbError("SPB edges form a loop")
        used.update(path)
        chains.append(SpbChain(np.array(path, int), _mirror_of(mesh, path[0], mirrors),
                               _mirror_of(mesh, path[-1], mirrors), label))
    if len(used) < len(set(nxt) | set(prv)):
        raise SpbError("SPB edges form a closed loop with no end")
    return chains


def _mirror_of(mesh: Mesh, v: int, mirrors: dict[str, MirrorPlane] | None) -> str:
    if mesh.ring[v]:
        return ""
    for name in MIRRORS if mirrors is None else mirrors:
        if name in mesh.labels and mesh.on[v, mesh.labels.index(name)]:
            return name
    return ""


def tangents(points: np.ndarray, chain: SpbChain, wall: Wall = PLATE,
             mirrors: dict[str, MirrorPlane] | None = None) -> np.ndarray:
    """Unit tangents along the chain, in its order, in the wall's tangent plane.

    Interior vertices: the bisector of the two adjacent edge directions (exact for
    a circle whatever the spacing). Ends: the mirror normal on a mirror (``mirrors``,
    default :data:`orchestrate.physics.mesh.MIRRORS`), else the end edge's direction. On
    a curved wall the bisector's normal component is removed.
    """
    planes = MIRRORS if mirrors is None else mirrors
    p = wall.flatten(points[chain.vertices])  # on the plate: projected onto its plane
    e = np.diff(p, axis=0)
    e /= np.linalg.norm(e, axis=1)[:, None]
    t = np.empty_like(p)
    t[1:-1] = e[:-1] + e[1:]
    t[0], t[-1] = e[0], e[-1]
    for idx, mirror in ((0, chain.mirror_start), (-1, chain.mirror_end)):
        if mirror:
            m = np.array(planes[mirror].normal)
            t[idx] = m * np.sign(t[idx] @ m or 1.0)
    t = wall.finish_tangents(t, points[chain.vertices])
    return t / np.linalg.norm(t, axis=1)[:, None]


def dual_lengths(points: np.ndarray, chain: SpbChain) -> np.ndarray:
    """Each vertex's share of SPB length: half of each adjacent edge (in ``R``).

    At a mirror end this is the stored half only; the mirror image holds the rest.
    """
    seg = np.linalg.norm(np.diff(points[chain.vertices], axis=0), axis=1)
    share = np.zeros(len(chain.vertices))
    share[:-1] += 0.5 * seg
    share[1:] += 0.5 * seg
    return share


def self_intersects(poly: np.ndarray) -> bool:
    """Does an open polyline in the plane, (k, 2), cross itself (non-adjacent segments)?"""
    if len(poly) < 4:
        return False
    a, d = poly[:-1], np.diff(poly, axis=0)
    i, j = np.triu_indices(len(a), k=2)
    den = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    r = a[j] - a[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (r[:, 0] * d[j, 1] - r[:, 1] * d[j, 0]) / den
        u = (r[:, 0] * d[i, 1] - r[:, 1] * d[i, 0]) / den
    return bool(np.any((np.abs(den) > 1e-300) & (s > 0) & (s < 1) & (u > 0) & (u < 1)))


#: The laws a junction (a vertex on two walls) may move by: ``"force"`` (as an SPB vertex
#: whose in-wall normal is the walls' shared curve) or ``"neighbours"`` (the mean of its
#: chain neighbours' velocities projected on that curve).
JUNCTION_LAWS = ("force", "neighbours")


def shared_tangent(wall_normals: np.ndarray) -> np.ndarray:
    """Unit tangent ``n_1 x n_2`` of the curve two walls share, at a point on both
    (``wall_normals`` (2, 3) there)."""
    t = np.cross(wall_normals[0], wall_normals[1])
    return t / np.linalg.norm(t)


def junction_velocity(neighbour_velocities: np.ndarray, wall_normals: np.ndarray) -> np.ndarray:
    """The ``"neighbours"`` law of a junction (a vertex on two walls, where an SPB on
    each meets): the mean of the velocities of its neighbours along the two chains,
    ``neighbour_velocities`` (k, 3), projected on the curve the two walls share
    (:func:`shared_tangent`), the one direction it can move in while it stays on both."""
    t = shared_tangent(wall_normals)
    return float(np.mean(neighbour_velocities, axis=0) @ t) * t


def junction_cos_psi(force: np.ndarray, wall_normals: np.ndarray) -> float:
    """The ``"force"`` law's contact angle of a junction: the share of the film's pull
    ``force`` (3,) on it along the walls' shared curve, ``cos Psi = F . t / |F|``, as an
    SPB vertex reads it along its in-wall normal; it moves at ``law.speed(cos Psi) t``.
    A film meeting both walls at right angles pulls it along neither way: it rests."""
    t = shared_tangent(wall_normals)
    return float(force @ t / np.linalg.norm(force))
