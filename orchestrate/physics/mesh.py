"""Triangle meshes of soap films, as Python sees them.

A :class:`Mesh` is what a datafile's ``vertices``/``edges``/``faces`` sections hold:
vertex positions (in ``R``), which level-set constraints and which ring each vertex
and edge lies on, which vertices are fixed, and oriented triangles. It is built on
the exact catenoid (:func:`catenoid_mesh`) for a new run, or read back from the
running Evolver (:mod:`orchestrate.evolver.export`) for a checkpoint or a surgery, and is
written into a datafile by :mod:`orchestrate.evolver.render`.

Constraint names (``plate``, ``rod``, ``mirror_x``, ``mirror_y``, ``mirror_z``) and ring
names (``ring_top``, ``ring_bottom``) are the ones the templates declare. A mirror plane
is a :class:`MirrorPlane` (its normal into the stored film and its offset): those of the
catenoid pass through the origin (:data:`MIRRORS`); a scene may declare others (the
Hele-Shaw cell's mid-gap ``y = h/2``), and the code that keeps vertices on their side
takes the scene's planes.
Orientation: facet normals point away from the axis (out of the catenoid).
"""

from __future__ import annotations

import dataclasses

import math
from dataclasses import dataclass, field

import numpy as np

from orchestrate.physics.catenoid import Catenoid

#: Level-set constraints a film datafile may declare, in declaration order.
CONSTRAINTS = ("plate", "rod", "tube_top", "mirror_x", "mirror_y", "mirror_z")
#: Parametric boundaries (the rings); index 0 means "on no ring".
RINGS = ("", "ring_top", "ring_bottom")


@dataclass(frozen=True)
class MirrorPlane:
    """The mirror plane ``p . normal = offset``; ``normal`` is the unit normal pointing
    into the stored film's side (lengths in the scene's unit)."""

    normal: tuple[float, float, float]
    offset: float = 0.0

    def side(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of ``points`` (k, 3) from the plane, positive on the film's
        side."""
        d = np.asarray(points) @ np.array(self.normal)
        return d - self.offset if self.offset else d


#: The mirror planes through the origin, the film on their positive side (the catenoid's
#: quarter: ``x >= 0``, ``z >= 0``).
MIRRORS: dict[str, MirrorPlane] = {"mirror_x": MirrorPlane((1.0, 0.0, 0.0)),
                                   "mirror_y": MirrorPlane((0.0, 1.0, 0.0)),
                                   "mirror_z": MirrorPlane((0.0, 0.0, 1.0))}
#: Unit normal of each mirror plane through the origin.
MIRROR_NORMALS = {name: m.normal for name, m in MIRRORS.items()}


@dataclass
class Mesh:
    """Vertices, edges and oriented triangles; array indices are 0-based.

    ``on[i, k]``: vertex ``i`` lies on constraint ``labels[k]``; ``ring[i]``: index
    into :data:`RINGS`; ``param[i]``: ring angle (radians) of a ring vertex, else
    nan; ``ids[i]``: the vertex's id in Evolver (1-based).
    """

    points: np.ndarray  # (N, 3)
    faces: np.ndarray  # (F, 3), indices into points
    labels: tuple[str, ...]
    on: np.ndarray  # (N, K) bool
    ring: np.ndarray  # (N,) int
    param: np.ndarray  # (N,) float
    fixed: np.ndarray  # (N,) bool
    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    edge_on: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), bool))
    edge_ring: np.ndarray = field(default_factory=lambda: np.zeros(0, int))

    def __post_init__(self) -> None:
        if len(self.ids) != len(self.points):
            self.ids = np.arange(1, len(self.points) + 1)
        if len(self.edges) == 0 and len(self.faces):
            self.edges = unique_edges(self.faces)
            tag_edges(self)

    def on_constraint(self, name: str) -> np.ndarray:
        """Boolean mask of the vertices on constraint ``name`` (all False if absent)."""
        if name not in self.labels:
            return np.zeros(len(self.points), bool)
        return self.on[:, self.labels.index(name)]

    def face_edges(self) -> np.ndarray:
        """Each face as three signed 1-based edge ids (Evolver's ``faces`` format)."""
        index = {}
        for k, (a, b) in enumerate(self.edges):
            index[(a, b)] = k + 1
            index[(b, a)] = -(k + 1)
        out = np.empty_like(self.faces)
        for f, (a, b, c) in enumerate(self.faces):
            out[f] = (index[(a, b)], index[(b, c)], index[(c, a)])
        return out

    def with_edges(self, pairs: np.ndarray) -> "Mesh":
        """This mesh with its edges listed as ``pairs`` (the same edges, as (tail,
        head) vertex indices, in another order or direction), their tags following."""
        k = edge_index(self, pairs)
        if len(pairs) != len(self.edges) or (k < 0).any() or len(set(k.tolist())) != len(k):
            raise ValueError("with_edges: the pairs are not this mesh's edges")
        return dataclasses.replace(self, edges=np.array(pairs, int), edge_on=self.edge_on[k],
                                   edge_ring=self.edge_ring[k])

    def facet_areas(self) -> np.ndarray:
        p = self.points
        a, b, c = p[self.faces[:, 0]], p[self.faces[:, 1]], p[self.faces[:, 2]]
        return 0.5 * np.linalg.norm(cross(b - a, c - a), axis=1)

    def area(self) -> float:
        """Total area of the triangles (in ``R^2``)."""
        return float(self.facet_areas().sum())

    def border_edges(self) -> np.ndarray:
        """Edges with exactly one facet, oriented as that facet runs them: (B, 2)."""
        return border_edges(self.faces)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (k, 3) arrays: ``np.cross``'s arithmetic, operation
    for operation (so the same bits), without its overhead on small arrays."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def edge_keys(pairs: np.ndarray, n: int) -> np.ndarray:
    """One int64 per undirected vertex pair (``min * n + max``), for fast lookups."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return np.minimum(pairs[:, 0], pairs[:, 1]) * n + np.maximum(pairs[:, 0], pairs[:, 1])


def unique_edges(faces: np.ndarray) -> np.ndarray:
    """The undirected edges of a triangle list, each once, in first-seen order.

    Each edge keeps the direction in which the first facet that has it runs it.
    """
    directed = np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=1)
    directed = directed.reshape(-1, 2)
    n = int(faces.max()) + 1 if faces.size else 1
    _, first = np.unique(edge_keys(directed, n), return_index=True)
    return directed[np.sort(first)]


def border_edges(faces: np.ndarray) -> np.ndarray:
    """Directed edges that belong to one facet only, in that facet's running order."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    n = int(faces.max()) + 1 if faces.size else 1
    _, inverse, counts = np.unique(edge_keys(directed, n), return_inverse=True,
                                   return_counts=True)
    return directed[counts[inverse] == 1]


def edge_index(mesh: "Mesh", pairs: np.ndarray) -> np.ndarray:
    """Index into ``mesh.edges`` of each vertex pair (-1 where there is no such edge)."""
    n = len(mesh.points)
    keys = edge_keys(mesh.edges, n)
    order = np.argsort(keys)
    sorted_keys = keys[order]
    want = edge_keys(pairs, n)
    pos = np.clip(np.searchsorted(sorted_keys, want), 0, max(len(keys) - 1, 0))
    found = sorted_keys[pos] == want if len(keys) else np.zeros(len(want), bool)
    return np.where(found, order[pos], -1)


def facet_angles(mesh: "Mesh") -> np.ndarray:
    """The three angles of every facet, degrees, (F, 3)."""
    p = mesh.points
    a, b, c = p[mesh.faces[:, 0]], p[mesh.faces[:, 1]], p[mesh.faces[:, 2]]

    def angle(u, v):
        cos = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        return np.degrees(np.arccos(np.clip(cos, -1, 1)))

    return np.stack([angle(b - a, c - a), angle(a - b, c - b), angle(a - c, b - c)], axis=1)


def folded_facet_pairs(mesh: "Mesh", fold_deg: float) -> np.ndarray:
    """(k, 2) facet indices of the pairs that share an edge and whose normals differ by
    more than ``fold_deg`` degrees."""
    f = mesh.faces
    p = mesh.points
    n = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(len(f)), 3)
    keys = edge_keys(directed, len(p))
    order = np.argsort(keys, kind="stable")
    k, o = keys[order], owner[order]
    pair = np.flatnonzero(k[1:] == k[:-1])
    if pair.size == 0:
        return np.zeros((0, 2), int)
    cos = np.einsum("ij,ij->i", n[o[pair]], n[o[pair + 1]])
    bad = pair[cos < math.cos(math.radians(fold_deg))]
    return np.stack([o[bad], o[bad + 1]], axis=1)


def clamp_to_mirrors(mesh: "Mesh", index: np.ndarray, displacement: np.ndarray,
                     mirrors: dict[str, MirrorPlane] | None = None) -> int:
    """Shorten (in place) the displacements of vertices ``index`` that would take a vertex
    more than half way to a mirror plane it is not on (``mirrors``: the film's, default
    :data:`MIRRORS`), so that none crosses a mirror within two such moves; returns how
    many were shortened."""
    count = 0
    for name, plane in (MIRRORS if mirrors is None else mirrors).items():
        if name not in mesh.labels:
            continue
        m = np.array(plane.normal)
        off = ~mesh.on_constraint(name)[index]
        side = plane.side(mesh.points[index])
        toward = -(displacement @ m) * np.sign(side)
        over = off & (toward > 0.5 * np.abs(side))
        if over.any():
            displacement[over] *= (0.5 * np.abs(side[over]) / toward[over])[:, None]
            count += int(over.sum())
    return count


def tag_edges(mesh: Mesh) -> None:
    """Give each edge on the film's border the constraints and ring of its two ends.

    A border edge (one facet) whose endpoints both lie on a constraint lies on it
    too (mirror planes and the plate face are planes); same for a ring. Interior
    edges get no tags, even between two border vertices.
    """
    is_border = np.zeros(len(mesh.edges), bool)
    k = edge_index(mesh, border_edges(mesh.faces))
    is_border[k[k >= 0]] = True
    a, b = mesh.edges[:, 0], mesh.edges[:, 1]
    mesh.edge_on = mesh.on[a] & mesh.on[b] & is_border[:, None]
    same_ring = (mesh.ring[a] == mesh.ring[b]) & (mesh.ring[a] > 0) & is_border
    mesh.edge_ring = np.where(same_ring, mesh.ring[a], 0)


@dataclass(frozen=True)
class Domain:
    """Which part of the catenoid is meshed, by symmetry and plate.

    ``mirrors``: subset of ``{"x", "y", "z"}`` (mirror planes ``x = 0`` ...);
    ``plate_half_thickness``: ``t/2`` if a plate ``y = 0`` of thickness ``t`` cuts the
    film (hemicatenoid on ``y >= t/2``), else None.
    """

    mirrors: frozenset[str]
    plate_half_thickness: float | None = None
    rod: bool = False  # the film meets a rod (constraint ``rod``) instead of a plate
    tube: bool = False  # the film meets the top ring's wire, a torus (``tube_top``)

    @property
    def labels(self) -> tuple[str, ...]:
        """The constraints this domain needs, in :data:`CONSTRAINTS` order."""
        need = {f"mirror_{m}" for m in self.mirrors}
        if self.plate_half_thickness is not None:
            need.add("plate")
        if self.rod:
            need.add("rod")
        if self.tube:
            need.add("tube_top")
        return tuple(c for c in CONSTRAINTS if c in need)

    def arc(self, radius: float) -> tuple[float, float, str, str]:
        """The meshed arc of the circle of ``radius`` around the axis.

        Returns ``(phi_lo, phi_hi, lo_side, hi_side)``: angles from ``+x`` towards
        ``+y`` and the constraint each end lies on (``""`` for a closed circle).
        """
        if self.plate_half_thickness is not None:
            phi0 = math.asin(min(1.0, self.plate_half_thickness / radius))
            if "x" in self.mirrors:
                return phi0, math.pi / 2, "plate", "mirror_x"
            return phi0, math.pi - phi0, "plate", "plate"
        if "x" in self.mirrors and "y" in self.mirrors:
            return 0.0, math.pi / 2, "mirror_y", "mirror_x"
        if "y" in self.mirrors:
            return 0.0, math.pi, "mirror_y", "mirror_y"
        if "x" in self.mirrors:
            return -math.pi / 2, math.pi / 2, "mirror_x", "mirror_x"
        return 0.0, 2 * math.pi, "", ""


def _grid(shape: Catenoid, domain: Domain, edge: float,
          z_grading: float) -> tuple[np.ndarray, int, bool]:
    """Heights of the rows, intervals around each circle, whether circles are closed."""
    d = shape.half_separation
    n_half = max(2, math.ceil(d / edge))
    half = d * np.linspace(0.0, 1.0, n_half + 1) ** z_grading
    zs = half if "z" in domain.mirrors else np.concatenate([-half[::-1], half[1:]])
    phi_lo, phi_hi, _, _ = domain.arc(shape.neck_radius)
    nphi = max(2, math.ceil((phi_hi - phi_lo) * shape.neck_radius / edge))
    return zs, nphi, not domain.arc(1.0)[2]


def catenoid_mesh_size(shape: Catenoid, domain: Domain, edge: float,
                       z_grading: float = 1.0) -> int:
    """Vertices :func:`catenoid_mesh` would make, without making them."""
    if shape.half_separation / edge > 1e7:
        return 10 ** 14  # more than any machine holds; not worth counting
    zs, nphi, closed = _grid(shape, domain, edge, z_grading)
    return len(zs) * (nphi if closed else nphi + 1)


def catenoid_mesh(shape: Catenoid, domain: Domain, edge: float,
                  z_grading: float = 1.0) -> Mesh:
    """A structured triangle mesh on the exact catenoid, restricted to ``domain``.

    ``edge``: target edge length (in ``R``) along the neck circle and the axis;
    ``z_grading`` > 1 packs rows towards the neck (``z = 0``). Vertices lie on the
    exact surface ``r = a cosh(z/a)``; where the plate cuts it, each circle starts
    at ``y = t/2``. Ring vertices are fixed and carry their ring angle as ``param``.
    """
    mirror_z = "z" in domain.mirrors
    zs, nphi, closed = _grid(shape, domain, edge, z_grading)
    nz = len(zs) - 1
    ncol = nphi if closed else nphi + 1
    labels = domain.labels

    points, on, ring, param = [], [], [], []
    for j, z in enumerate(zs):
        ring_j = 1 if j == nz else (2 if j == 0 and not mirror_z else 0)
        r = shape.ring_radius if ring_j else shape.radius(z)
        lo, hi, lo_side, hi_side = domain.arc(r)
        for i in range(ncol):
            phi = lo + (hi - lo) * i / nphi
            cons = set()
            if i == 0 and lo_side:
                cons.add(lo_side)
            if i == nphi and hi_side:
                cons.add(hi_side)
            if mirror_z and j == 0:
                cons.add("mirror_z")
            points.append((r * math.cos(phi), r * math.sin(phi), z))
            # A ring vertex is placed by its parameter; its constraints (where a
            # plate or a mirror meets the ring) tag the border edges leaving it.
            on.append([c in cons for c in labels])
            ring.append(ring_j)
            param.append(phi if ring_j else math.nan)

    faces = grid_faces(nphi, nz, ncol, closed)
    ring_arr = np.array(ring, int)
    return Mesh(points=np.array(points, float), faces=np.array(faces, int), labels=labels,
                on=np.array(on, bool).reshape(len(points), len(labels)), ring=ring_arr,
                param=np.array(param, float), fixed=ring_arr > 0)


def grid_faces(nphi: int, rows: int, ncol: int, closed: bool) -> list[tuple[int, int, int]]:
    """Triangles of a grid of ``rows`` rows of ``nphi`` cells, vertex ``(i, j)`` at index
    ``j * ncol + i`` (``i`` modulo ``ncol`` when ``closed``: the grid wraps around), each
    cell cut along alternating diagonals: no preferred direction."""
    def vid(i: int, j: int) -> int:
        return j * ncol + (i % ncol if closed else i)

    faces = []
    for j in range(rows):
        for i in range(nphi):
            v00, v10, v01, v11 = vid(i, j), vid(i + 1, j), vid(i, j + 1), vid(i + 1, j + 1)
            if (i + j) % 2 == 0:
                faces += [(v00, v10, v11), (v00, v11, v01)]
            else:
                faces += [(v00, v10, v01), (v10, v11, v01)]
    return faces
