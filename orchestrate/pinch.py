"""The topological transition at the pinch (brief section 2).

Just before the pinch the neck cross-section (the film's border on the mirror plane
``z = 0``, from the SPB foot ``(zeta_n, t/2, 0)`` over the flattened arch to
``(0, y_top, 0)``) has shrunk towards the corner ``(0, t/2, 0)``. The cut merges
that whole border into the single vertex ``P = (0, t/2, 0)``: the film separates at
the neck, the remaining film (attached to the ring) is bounded by the ring arc, the
SPB and its border on the mirror plane ``x = 0``, and the SPB now ends at ``P`` on
the line ``x = 0, y = t/2``, where it meets its mirror image and slides along ``z``.
Facets that collapse (two corners merged) are dropped; what lay below the first row
of vertices above ``z = 0`` (the satellite) is gone with them. The constraint
``mirror_z`` is no longer used and leaves the datafile.
"""

from __future__ import annotations

import numpy as np

from orchestrate.mesh import Mesh, border_edges, unique_edges


class PinchError(RuntimeError):
    """The cut would not leave a valid film (disc topology, simple border)."""


def cut_at_neck(mesh: Mesh, plate_half_thickness: float) -> Mesh:
    """The film after the pinch, from ``mesh`` (quarter domain, mirrors ``x`` and ``z``):
    its whole border on ``z = 0`` merges into ``P = (0, t/2, 0)``.

    Raises :class:`PinchError` if the domain is not the quarter hemicatenoid or the
    result is not a disc with a simple border.
    """
    for need in ("plate", "mirror_x", "mirror_z"):
        if need not in mesh.labels:
            raise PinchError(f"the pinch cut needs constraint {need!r}; film has {mesh.labels}")
    neck = np.flatnonzero(mesh.on_constraint("mirror_z"))
    spb_end = neck[mesh.on_constraint("plate")[neck]]
    if len(spb_end) != 1:
        raise PinchError(f"expected one SPB vertex on z = 0, found {len(spb_end)}")
    labels = tuple(c for c in mesh.labels if c != "mirror_z")
    return merge_border_arc(mesh, neck, int(spb_end[0]), (0.0, plate_half_thickness, 0.0),
                            labels)


def zip_ribbon(mesh: Mesh, spb: np.ndarray, reach: int, plate_half_thickness: float,
               width: float) -> Mesh:
    """A later cut: the SPB has come within ``width`` (the pinch radius) of its mirror
    image at chain position ``reach`` (``spb`` runs from the ring to its end on x = 0).

    The flat ribbon of film between the SPB and its mirror image, below that point,
    separates: the SPB from its end up to that vertex, and every film vertex of the
    ribbon (``x < width``, ``z`` not above the cut, less than ``width`` above the
    plate), merge into one vertex at ``(0, t/2, z_cut)``, the new SPB end.
    """
    new_end = int(spb[reach])
    z_cut = float(mesh.points[new_end, 2])
    p = mesh.points
    ribbon = (p[:, 0] < width) & (p[:, 2] <= z_cut) & \
        (p[:, 1] - plate_half_thickness < width) & (mesh.ring == 0)
    arc = np.union1d(spb[reach:], np.flatnonzero(ribbon))
    return merge_border_arc(mesh, arc, new_end, (0.0, plate_half_thickness, z_cut), mesh.labels)


def merge_border_arc(mesh: Mesh, arc: np.ndarray, keep: int, position: tuple[float, float, float],
                     labels: tuple[str, ...]) -> Mesh:
    """Merge the vertices ``arc`` (a patch touching the border) into vertex ``keep``,
    placed at ``position`` on the plate and the mirror ``x = 0`` (an SPB end, fixed);
    keep only the constraints ``labels``. Facets with two corners merged vanish."""
    target = np.arange(len(mesh.points))
    target[arc] = keep
    faces = target[mesh.faces]
    good = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[good]

    # Drop vertices no facet uses any more, and renumber.
    used = np.zeros(len(mesh.points), bool)
    used[faces.ravel()] = True
    new_index = np.cumsum(used) - 1
    faces = new_index[faces]

    cols = [mesh.labels.index(c) for c in labels]
    points = mesh.points[used].copy()
    on = mesh.on[used][:, cols].copy()
    fixed = mesh.fixed[used].copy()
    p = int(new_index[keep])
    points[p] = position
    on[p] = [c in ("plate", "mirror_x") for c in labels]
    fixed[p] = True

    # Edge tags carry over from the old edges through the merge.
    old_tags = {}
    old_on = mesh.edge_on[:, cols]
    for k, (a, b) in enumerate(mesh.edges.tolist()):
        ta, tb = target[a], target[b]
        if ta == tb or not (used[ta] and used[tb]):
            continue
        key = (min(new_index[ta], new_index[tb]), max(new_index[ta], new_index[tb]))
        prev = old_tags.get(key)
        tags = (old_on[k], mesh.edge_ring[k])
        old_tags[key] = tags if prev is None else (prev[0] | tags[0], max(prev[1], tags[1]))
    out = Mesh(points=points, faces=faces, labels=labels, on=on, ring=mesh.ring[used].copy(),
               param=mesh.param[used].copy(), fixed=fixed, edges=unique_edges(faces))
    border = {tuple(sorted(e)) for e in border_edges(faces).tolist()}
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
    directed = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]])
    _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    if (counts > 2).any():
        raise PinchError("the cut left an edge shared by more than two facets")
    border = border_edges(mesh.faces)
    succ = {}
    for a, b in border.tolist():
        if a in succ:
            raise PinchError("the cut left a border that touches itself")
        succ[a] = b
    start = next(iter(succ))
    v, n = succ[start], 1
    while v != start:
        v = succ.get(v, start)
        n += 1
        if n > len(succ) + 1:
            break
    if n != len(succ):
        raise PinchError(f"the film's border is not one loop ({n} of {len(succ)} edges)")
    euler = len(mesh.points) - len(mesh.edges) + len(mesh.faces)
    if euler != 1:
        raise PinchError(f"the cut film is not a disc (Euler characteristic {euler})")
