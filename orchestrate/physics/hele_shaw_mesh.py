"""The initial mesh of the lamella in the quarter Hele-Shaw cell.

Frame (:mod:`orchestrate.physics.lamella`): the plate ``y = 0``, the mid-gap mirror
``y = h/2``, the mirrors ``x = 0`` and ``x = W/2``; the lamella is the rectangle
``[0, W/2] x [0, h/2]`` at ``z = start`` (flat), or that rectangle bent into the exact
arc of a given ``cos Psi`` with its contact line at ``z = start`` (:func:`on_arc`).
Lengths in ``h``.

Constraint names (the template ``templates/hele_shaw.fe.j2`` declares them):

* ``plate``: the plate ``y = 0``, on which the SPB lies (a
  :class:`orchestrate.physics.wall.Plane` wall of offset 0, film on ``y > 0``);
* ``midgap``: the mirror ``y = h/2``;
* ``mirror_x``: the mirror ``x = 0`` (the pillar's axis lies on it);
* ``mirror_w``: the mirror ``x = W/2``;
* ``pillar``: the pillar's surface ``x^2 + (z - z_p)^2 = a^2`` (only when declared; no
  vertex is on it at the start, the lamella is upstream of the pillar).

``midgap`` and ``mirror_w`` are not through the origin: :func:`cell_mirrors` gives the
cell's planes with their offsets (:class:`orchestrate.physics.mesh.MirrorPlane`), which
the code that keeps vertices on their side takes from the scene.

Triangles: a lattice of near-equilateral triangles in rows parallel to the plate, every
other row offset by half an edge and cut by the mirrors ``x = 0``, ``x = W/2`` through
the middle of a lattice edge. The lattice is its own mirror image across all four
mirrors, and every vertex on the plate (the corners included) has the same fan, or the
exact half of it. Both matter for ``cos Psi`` read from the energy gradient of a film
under pressure (:mod:`orchestrate.physics.pressure_contact`): a fan that differs from its
neighbours' or is not half of a mirror-symmetric one shows a first-order error there
(measured: a criss-cross split of squares, whose plate vertices alternate between two and
four facets, gave ``cos Psi`` alternating by +-0.0074 at edge h/8 and c = 1/4, while the
sum over the SPB was right to second order). Facet normals point upstream (``-z``, into
the gas): the plate's border edges then run along ``-x`` and the SPB's in-plane normal
``N = e_y x T`` (:mod:`orchestrate.physics.spb`) is ``+z``, downstream, so a lamella
pushed downstream has ``cos Psi > 0``. The gas body lists the facets with a minus sign.
"""

from __future__ import annotations

import math

import numpy as np

from orchestrate.physics.lamella import QuarterArc
from orchestrate.physics.mesh import Mesh, MirrorPlane

#: The constraints of the cell's walls and mirrors, in the order the datafile exports
#: them; ``pillar`` is appended when the scene declares one.
CELL_LABELS = ("plate", "midgap", "mirror_x", "mirror_w")


def cell_mirrors(width: float, gap: float = 1.0) -> dict[str, MirrorPlane]:
    """The mirror planes of the quarter cell, normals into the stored film: ``x = 0``,
    mid-gap ``y = h/2`` and ``x = W/2`` (in the unit of ``gap``)."""
    return {"mirror_x": MirrorPlane((1.0, 0.0, 0.0)),
            "midgap": MirrorPlane((0.0, -1.0, 0.0), -gap / 2.0),
            "mirror_w": MirrorPlane((-1.0, 0.0, 0.0), -width / 2.0)}


def cell_labels(pillar: bool) -> tuple[str, ...]:
    """The level-set constraints of a cell's film, in export order."""
    return CELL_LABELS + (("pillar",) if pillar else ())


def grid_counts(width: float, gap: float, edge: float) -> tuple[int, int]:
    """Edges along ``x`` over ``W/2`` and rows of triangles over ``h/2``, for triangles
    near the equilateral of side ``edge`` (rows ``sqrt(3)/2`` edge apart)."""
    if not (edge > 0 and math.isfinite(edge)):
        raise ValueError(f"edge must be a positive length, got {edge!r}")
    return max(1, round(width / 2.0 / edge)), max(1, round(gap / 2.0 / (edge * ROW)))


#: Row spacing of the equilateral lattice, in edges.
ROW = math.sqrt(3.0) / 2.0


def _row_x(nx: int, spacing: float, offset: bool) -> np.ndarray:
    """``x`` of one lattice row: ``0, e, .., W/2``, or (``offset``) ``0, e/2, 3e/2, ..,
    W/2 - e/2, W/2``: the mirrors cut the offset rows through a lattice edge's middle."""
    if not offset:
        return np.arange(nx + 1) * spacing
    return np.concatenate([[0.0], (np.arange(nx) + 0.5) * spacing, [nx * spacing]])


def _zip_rows(lower: np.ndarray, upper: np.ndarray, lo: int, up: int) -> list[tuple]:
    """Triangles (counter-clockwise in ``x, y``) of the strip between two rows, with
    vertex ids starting at ``lo`` and ``up``: advance along the row whose next point is
    nearer (on a tie, the row that lags)."""
    i = j = 0
    tri = []
    while i < len(lower) - 1 or j < len(upper) - 1:
        if j == len(upper) - 1:
            step_lower = True
        elif i == len(lower) - 1:
            step_lower = False
        elif lower[i + 1] != upper[j + 1]:
            step_lower = lower[i + 1] < upper[j + 1]
        else:
            step_lower = lower[i] <= upper[j]
        if step_lower:
            tri.append((lo + i, lo + i + 1, up + j))
            i += 1
        else:
            tri.append((lo + i, up + j + 1, up + j))
            j += 1
    return tri


def flat_lamella(width: float, start: float, edge: float, gap: float = 1.0,
                 pillar: bool = False) -> Mesh:
    """The flat lamella ``z = start`` spanning the quarter cell, triangles near the
    equilateral of side ``edge`` (see the module docstring)."""
    nx, ny = grid_counts(width, gap, edge)
    spacing = width / 2.0 / nx
    rows = [_row_x(nx, spacing, offset=j % 2 == 1) for j in range(ny + 1)]
    first = np.cumsum([0] + [len(r) for r in rows])
    points = np.concatenate([np.stack([r, np.full(len(r), j * gap / 2.0 / ny),
                                       np.full(len(r), float(start))], axis=1)
                             for j, r in enumerate(rows)])
    row = np.concatenate([np.full(len(r), j) for j, r in enumerate(rows)])
    faces = []
    for j in range(ny):
        # counter-clockwise in (x, y) is a +z normal: reversed, the normals point -z
        faces += [(u, w, v) for (u, v, w) in _zip_rows(rows[j], rows[j + 1], first[j],
                                                       first[j + 1])]
    labels = cell_labels(pillar)
    on = np.zeros((len(points), len(labels)), bool)
    on[:, labels.index("plate")] = row == 0
    on[:, labels.index("midgap")] = row == ny
    on[:, labels.index("mirror_x")] = points[:, 0] == 0.0
    on[:, labels.index("mirror_w")] = points[:, 0] == nx * spacing
    n = len(points)
    return Mesh(points=points, faces=np.array(faces, int), labels=labels, on=on,
                ring=np.zeros(n, int), param=np.full(n, np.nan), fixed=np.zeros(n, bool))


def on_arc(mesh: Mesh, arc: QuarterArc) -> Mesh:
    """``mesh`` (a :func:`flat_lamella`) with every vertex moved along ``z`` onto the
    exact ``arc`` (its ``x`` and ``y`` kept, so every vertex stays on its walls)."""
    points = mesh.points.copy()
    points[:, 2] = arc.profile(points[:, 1])
    return Mesh(points=points, faces=mesh.faces, labels=mesh.labels, on=mesh.on,
                ring=mesh.ring, param=mesh.param, fixed=mesh.fixed, ids=mesh.ids,
                edges=mesh.edges, edge_on=mesh.edge_on, edge_ring=mesh.edge_ring)
