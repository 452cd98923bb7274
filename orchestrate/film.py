"""Read the film's current mesh out of a running Evolver.

The datafile's ``export_film`` procedure (``templates/_procedures.fe.j2``) prints::

    @V <n>
    <id> <x> <y> <z> <fixed> <ring> <on_c1> <on_c2> ...     (n lines)
    @F <m>
    <v1> <v2> <v3>                                        (m lines)
    @B <k>
    <tail> <head> <ring> <on_c1> <on_c2> ...               (k border edges)
    @END

:func:`parse_export` turns that text into a :class:`orchestrate.mesh.Mesh` whose
``ids`` are Evolver's vertex ids; ring parameters are recovered from positions
(``p1 = atan2(y, x)``). Lengths in ``R``.
"""

from __future__ import annotations

import numpy as np

from orchestrate.mesh import Mesh, edge_index, unique_edges


class ExportError(ValueError):
    """The export text is not what ``export_film`` prints."""


def _block(text: str, tag: str, end: str) -> tuple[int, str]:
    start = text.find(tag)
    if start < 0:
        raise ExportError(f"expected a line starting with {tag!r} in Evolver's export")
    line_end = text.index("\n", start)
    try:
        count = int(text[start + len(tag):line_end])
    except ValueError:
        raise ExportError(f"expected '{tag}<count>', got {text[start:line_end]!r}") from None
    stop = text.find(end, line_end)
    if stop < 0:
        raise ExportError(f"expected {end!r} after the {tag.strip()} block")
    return count, text[line_end + 1:stop]


def parse_export(text: str, labels: tuple[str, ...]) -> Mesh:
    """Parse ``export_film`` output for a film declaring constraints ``labels``."""
    nv, vtext = _block(text, "@V ", "@F ")
    nf, ftext = _block(text, "@F ", "@B ")
    nb, btext = _block(text, "@B ", "@END")
    ncol = 6 + len(labels)
    vals = np.array(vtext.split(), dtype=float)
    if vals.size != nv * ncol:
        raise ExportError(f"expected {nv} vertex lines of {ncol} numbers, got {vals.size} numbers")
    vals = vals.reshape(nv, ncol)
    ids = vals[:, 0].astype(int)
    fvals = np.array(ftext.split(), dtype=int)
    if fvals.size != nf * 3:
        raise ExportError(f"expected {nf} facet lines of 3 vertex ids, got {fvals.size} ids")
    index = np.full(ids.max() + 1 if nv else 1, -1, dtype=int)
    index[ids] = np.arange(nv)
    faces = index[fvals.reshape(nf, 3)]
    if (faces < 0).any():
        raise ExportError("a facet names a vertex that was not exported")
    points = vals[:, 1:4].copy()
    ring = vals[:, 5].astype(int)
    param = np.where(ring > 0, np.arctan2(points[:, 1], points[:, 0]), np.nan)
    mesh = Mesh(points=points, faces=faces, labels=labels,
                on=vals[:, 6:].astype(bool), ring=ring, param=param,
                fixed=vals[:, 4].astype(bool), ids=ids,
                edges=unique_edges(faces))
    # Edge tags come from Evolver itself: border edges with their ring/constraints.
    bcol = 3 + len(labels)
    bvals = np.array(btext.split(), dtype=int)
    if bvals.size != nb * bcol:
        raise ExportError(f"expected {nb} border-edge lines of {bcol} numbers, got {bvals.size}")
    bvals = bvals.reshape(nb, bcol)
    k = edge_index(mesh, index[bvals[:, :2]])
    if (k < 0).any():
        tail, head = bvals[np.flatnonzero(k < 0)[0], :2]
        raise ExportError(f"border edge {tail}-{head} is not an edge of any facet")
    mesh.edge_on = np.zeros((len(mesh.edges), len(labels)), bool)
    mesh.edge_ring = np.zeros(len(mesh.edges), int)
    mesh.edge_ring[k] = bvals[:, 2]
    mesh.edge_on[k] = bvals[:, 3:].astype(bool)
    return mesh
