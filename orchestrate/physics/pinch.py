"""The topological transition at the pinch, and the ribbon cuts after it (docs/model.md, "The protocol").

Just before the pinch the neck cross-section (the film's border on the mirror plane
``z = 0``, from the SPB foot ``(zeta_n, t/2, 0)`` over the flattened arch to
``(0, y_top, 0)``) has shrunk towards the corner ``(0, t/2, 0)``. The cut contracts
that border into the single vertex ``P = (0, t/2, 0)``: the film separates at the
neck, and what remains (attached to the ring) is bounded by the ring arc, the SPB and
its border on the mirror plane ``x = 0``; the SPB now ends at ``P`` on the line
``x = 0, y = t/2``, where it meets its mirror image, and slides along ``z``.

After the pinch the SPB near its end still runs close to its mirror image: the film
between them is a flat ribbon lying on the plate. Wherever the SPB comes within the
pinch radius of ``x = 0`` the ribbon below that point separates too
(:func:`zip_ribbon`), by the same rule that triggered the pinch.

Both are one operation, :func:`cut_border_arc`: a border arc ``A`` from an SPB vertex
``Q`` to a border vertex ``W`` on ``x = 0`` is cut off along the shortest path ``C``
from ``Q`` to ``W`` (through the film or along ``A``), the piece between ``A`` and
``C`` (the satellite) is dropped, and ``C`` contracts into the new SPB end. A
length-shortest path has no chords, so the contraction keeps the film a disc.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from orchestrate.physics.mesh import Mesh, border_edges, unique_edges


class PinchError(RuntimeError):
    """The cut would not leave a valid film (disc topology, simple border)."""


def _border_loop(mesh: Mesh) -> dict[int, int]:
    """Successor of each border vertex along the (oriented) border."""
    return {a: b for a, b in border_edges(mesh.faces).tolist()}


def cut_at_neck(mesh: Mesh, plate_half_thickness: float) -> Mesh:
    """The film after the pinch (quarter domain: mirrors x and z, plate): its border on
    ``z = 0`` contracts into ``P = (0, t/2, 0)``; ``mirror_z`` leaves the datafile."""
    for need in ("plate", "mirror_x", "mirror_z"):
        if need not in mesh.labels:
            raise PinchError(f"the pinch cut needs constraint {need!r}; film has {mesh.labels}")
    on_z = mesh.on_constraint("mirror_z")
    ends = np.flatnonzero(on_z & mesh.on_constraint("plate"))
    corner = np.flatnonzero(on_z & mesh.on_constraint("mirror_x"))
    if len(ends) != 1 or len(corner) != 1:
        raise PinchError(f"expected one SPB end and one x = 0 corner on z = 0, found "
                         f"{len(ends)} and {len(corner)}")
    labels = tuple(c for c in mesh.labels if c != "mirror_z")
    return cut_border_arc(mesh, int(ends[0]), int(corner[0]),
                          (0.0, plate_half_thickness, 0.0), labels)


def zip_ribbon(mesh: Mesh, spb: np.ndarray, reach: int, plate_half_thickness: float,
               width: float) -> Mesh:
    """A cut after the pinch: the SPB (``spb``, from the ring to its end on x = 0) has
    come within ``width`` of its mirror image at chain position ``reach``.

    ``Q = spb[reach]``; ``W`` is the first vertex of the film's border on ``x = 0``,
    walking up from the SPB end, that is above ``Q`` or more than ``width`` above the
    plate. The new SPB end sits at ``(0, t/2, z_Q)``.
    """
    q = int(spb[reach])
    z_q = float(mesh.points[q, 2])
    succ = _border_loop(mesh)
    on_x = mesh.on_constraint("mirror_x")
    w = succ[int(spb[-1])]
    for _ in range(len(succ)):
        p = mesh.points[w]
        if not on_x[w] or mesh.ring[w] or p[2] > z_q or p[1] - plate_half_thickness >= width:
            break
        w = succ[w]
    return cut_border_arc(mesh, q, w, (0.0, plate_half_thickness, z_q), mesh.labels)


def satellite(mesh: Mesh, q: int, w: int) -> tuple[list[int], np.ndarray]:
    """The cut of the border arc from ``q`` forward to ``w``: the shortest path from
    ``q`` to ``w`` through the film or along the arc (never along the rest of the
    border), and the mask of the facets between the arc and the path (the satellite
    the cut drops)."""
    succ = _border_loop(mesh)
    arc = [q]
    while arc[-1] != w:
        arc.append(succ[arc[-1]])
        if len(arc) > len(succ):
            raise PinchError("the cut's ends are not on one border loop")
    if (mesh.ring[arc] > 0).any():
        raise PinchError("the arc to cut off reaches a ring: wrong orientation or ends")
    arc_set = set(arc)
    border_vertices = set(succ)

    # Shortest path from q to w, through the film or along the arc, never along the
    # rest of the border.
    p = mesh.points
    e = mesh.edges
    allowed = np.array([(v not in border_vertices) or (v in arc_set) for v in range(len(p))])
    ok = allowed[e[:, 0]] & allowed[e[:, 1]]
    length = np.linalg.norm(p[e[ok, 1]] - p[e[ok, 0]], axis=1)
    n = len(p)
    graph = coo_matrix((np.r_[length, length], (np.r_[e[ok, 0], e[ok, 1]],
                                                np.r_[e[ok, 1], e[ok, 0]])), shape=(n, n)).tocsr()
    dist, pred = dijkstra(graph, indices=q, return_predecessors=True)
    if not np.isfinite(dist[w]):
        raise PinchError("no path through the film between the ends of the cut")
    path = [w]
    while path[-1] != q:
        path.append(int(pred[path[-1]]))
    path = path[::-1]
    path_edges = {tuple(sorted(x)) for x in zip(path[:-1], path[1:])}

    # The satellite: facets reachable from the arc's edges without crossing the path.
    faces = mesh.faces
    face_of_edge: dict[tuple[int, int], list[int]] = {}
    for f, (a, b, c) in enumerate(faces.tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            face_of_edge.setdefault((min(u, v), max(u, v)), []).append(f)
    doomed = np.zeros(len(faces), bool)
    stack = [face_of_edge[k][0] for k in (tuple(sorted(x)) for x in zip(arc[:-1], arc[1:]))
             if k not in path_edges]
    while stack:
        f = stack.pop()
        if doomed[f]:
            continue
        doomed[f] = True
        a, b, c = faces[f]
        for u, v in ((a, b), (b, c), (c, a)):
            key = (min(u, v), max(u, v))
            if key in path_edges:
                continue
            stack.extend(g for g in face_of_edge[key] if not doomed[g])
    if doomed.all():
        raise PinchError("the cut would remove the whole film")
    return path, doomed


def cut_border_arc(mesh: Mesh, q: int, w: int, position: tuple[float, float, float],
                   labels: tuple[str, ...], end_on: tuple[str, ...] = ("plate", "mirror_x"),
                   end_fixed: bool = True) -> Mesh:
    """Cut off the border arc that runs from ``q`` forward (in the border's orientation)
    to ``w``; contract the cut into one vertex at ``position`` on the constraints
    ``end_on`` (default: the plate and ``x = 0``, the new SPB end, fixed unless
    ``end_fixed`` is off); keep only constraints ``labels``."""
    path, doomed = satellite(mesh, q, w)
    p, e, faces = mesh.points, mesh.edges, mesh.faces

    # Contract the path into q.
    target = np.arange(len(p))
    target[path] = q
    kept = target[faces[~doomed]]
    good = (kept[:, 0] != kept[:, 1]) & (kept[:, 1] != kept[:, 2]) & (kept[:, 0] != kept[:, 2])
    kept = kept[good]
    used = np.zeros(len(p), bool)
    used[kept.ravel()] = True
    new_index = np.cumsum(used) - 1
    new_faces = new_index[kept]

    cols = [mesh.labels.index(c) for c in labels]
    points = p[used].copy()
    on = mesh.on[used][:, cols].copy()
    fixed = mesh.fixed[used].copy()
    end = int(new_index[q])
    points[end] = position
    on[end] = [c in end_on for c in labels]
    fixed[end] = end_fixed

    # Edge tags carry over through the contraction.
    old_tags: dict[tuple[int, int], tuple[np.ndarray, int]] = {}
    old_on = mesh.edge_on[:, cols]
    for k, (a, b) in enumerate(e.tolist()):
        ta, tb = target[a], target[b]
        if ta == tb or not (used[ta] and used[tb]):
            continue
        key = (min(new_index[ta], new_index[tb]), max(new_index[ta], new_index[tb]))
        prev = old_tags.get(key)
        tags = (old_on[k], mesh.edge_ring[k])
        old_tags[key] = tags if prev is None else (prev[0] | tags[0], max(prev[1], tags[1]))
    out = Mesh(points=points, faces=new_faces, labels=labels, on=on, ring=mesh.ring[used].copy(),
               param=mesh.param[used].copy(), fixed=fixed, edges=unique_edges(new_faces))
    border = {tuple(sorted(x)) for x in border_edges(new_faces).tolist()}
    out.edge_on = np.zeros((len(out.edges), len(labels)), bool)
    out.edge_ring = np.zeros(len(out.edges), int)
    for k, (a, b) in enumerate(out.edges.tolist()):
        key = (min(a, b), max(a, b))
        if key in border and key in old_tags:
            out.edge_on[k], out.edge_ring[k] = old_tags[key]
    check_disc(out)
    return out


def check_disc(mesh: Mesh) -> None:
    """Raise :class:`PinchError` unless ``mesh`` is a disc whose border is one loop."""
    directed = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]],
                               mesh.faces[:, [2, 0]]])
    _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    if (counts > 2).any():
        raise PinchError("the cut left an edge shared by more than two facets")
    succ: dict[int, int] = {}
    for a, b in border_edges(mesh.faces).tolist():
        if a in succ:
            raise PinchError("the cut left a border that touches itself")
        succ[a] = b
    start = next(iter(succ))
    v, n = succ[start], 1
    while v != start and n <= len(succ):
        v = succ.get(v, start)
        n += 1
    if n != len(succ):
        raise PinchError(f"the film's border is not one loop ({n} of {len(succ)} edges)")
    euler = len(mesh.points) - len(mesh.edges) + len(mesh.faces)
    if euler != 1:
        raise PinchError(f"the cut film is not a disc (Euler characteristic {euler})")
