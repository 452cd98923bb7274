"""The per-step export sized by the SPB: the positions of the tracked vertices alone.

Between two whole exports a step needs of the film only what lies near its SPB: the
SPB vertices, the vertices of the facets that touch them (the contact angles), and the
free vertices within reach of the carry-along (:func:`orchestrate.physics.remesh.
carry_along`). Which vertices those are is decided in Python from a whole export
(:class:`orchestrate.run.neighbourhood.Neighbourhood`) and sent once, as Evolver's
integer array ``near_ids`` (statements queued with the next batch); every sweep then
ends with ``export_near`` (``evolver/film.cmd``), which writes ``x y z p1`` of those
vertices alone, in that order, as native binary doubles. :func:`read_tracked` puts them
into the last mesh Python holds, whose other rows stay as the last whole export left
them. Lengths in ``R``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from orchestrate.evolver.export import ExportError
from orchestrate.physics.mesh import Mesh


@dataclass(frozen=True)
class Tracked:
    """The vertices the per-step export writes: mesh indices (ascending) and their
    Evolver ids, valid for the topology of the whole export they were chosen on."""

    index: np.ndarray
    ids: np.ndarray

    def statements(self) -> list[str]:
        """Evolver statements that make ``near_ids`` this list (``near_count`` long)."""
        n = len(self.ids)
        return ([f"define near_ids integer[{max(n, 1)}]", f"near_count := {n}"]
                + [f"near_ids[{k}] := {i}" for k, i in enumerate(self.ids.tolist(), 1)])


def read_tracked(path: Path, like: Mesh, tracked: Tracked) -> Mesh:
    """``like`` with the tracked vertices' positions (and ring parameters) of an
    ``export_near`` file; every other array shared with ``like``."""
    data = np.fromfile(path, dtype=np.float64)
    n = len(tracked.index)
    if data.size != 1 + 4 * n or int(data[0]) != n:
        raise ExportError(f"{path}: expected {n} tracked vertices and {1 + 4 * n} numbers; "
                          f"got {data.size} numbers")
    values = data[1:].reshape(n, 4)
    points = like.points.copy()
    points[tracked.index] = values[:, :3]
    param = like.param.copy()
    on_ring = like.ring[tracked.index] > 0
    param[tracked.index[on_ring]] = values[on_ring, 3]
    return dataclasses.replace(like, points=points, param=param)
