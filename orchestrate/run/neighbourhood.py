"""Which vertices a step reads back from Evolver: the SPB's neighbourhood.

A step between two whole exports needs of the film (:class:`orchestrate.run.film.Film`)
the SPB vertices, the vertices of the facets that touch them (the contact angles,
:func:`orchestrate.physics.contact.contact_angles`), the vertices of the edges at the
moving SPB vertices (the step limit), and every free vertex the carry-along may move:
one within ``carry_length`` of an SPB vertex, so within ``carry_length`` of the wall
(``wall.gap``). The neighbourhood is those, plus every vertex whose gap is below
``carry_length + margin``, chosen on a whole export; the per-step export
(:mod:`orchestrate.evolver.tracked`) then reads them alone.

The whole film is exported again whenever a step needs it (mesh maintenance, the full
health checks, a checkpoint, a cut: at the standard preset every 5 steps) and kept
while its topology holds. A vertex outside the neighbourhood can come within the
carry-along's reach only by moving more than ``margin``; each whole export measures how
far the untracked vertices moved since the neighbourhood was chosen, and beyond half
the margin chooses it anew (:meth:`Neighbourhood.valid`). The plate contacts lie within
it for the same reason: a free vertex on the plate face has gap 0.

The risk of the cadence: the vertex checks of :func:`orchestrate.physics.health.check`
(off a mirror, across it, through the plate) see the vertices outside the neighbourhood
only on the steps with a whole export, so a fault there (Evolver's projections keep
them on their planes; a fold far from the SPB, which the facet checks of the same
steps see too) is found up to ``remesh_every - 1`` steps late, and the step undone is
then the last, not the one that made it. A convergence check measures its sweeps
over the whole film: from whole exports, or in Evolver (``evolver/check.cmd``) for a
run that checks every step. Lengths in ``R``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from orchestrate.evolver.tracked import Tracked
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.wall import Wall

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Neighbourhood:
    """The tracked vertices of one topology (mesh indices, ascending), their free ones
    (the carry-along's candidates), and the whole export they were chosen on."""

    tracked: Tracked
    free: np.ndarray  # not fixed, off the rings and the plate: the carry-along's
    off_plate: np.ndarray  # off the rings and the plate: where a plate contact may be
    chosen_on: Mesh

    @classmethod
    def of(cls, mesh: Mesh, wall: Wall | None, spb: np.ndarray, fans: np.ndarray,
           step_edges: np.ndarray, reach: float, margin: float) -> "Neighbourhood":
        """``spb``: every SPB vertex; ``fans``: the facets touching one; ``step_edges``:
        the edges at the moving SPB vertices; ``reach``: ``mesh.carry_length``."""
        n = len(mesh.points)
        keep = np.zeros(n, bool)
        if wall is None:
            keep[:] = True
        else:
            keep[spb] = True
            keep[fans.ravel()] = True
            keep[step_edges.ravel()] = True
            keep |= wall.gap(mesh.points) < reach + margin
        index = np.flatnonzero(keep)
        off = (mesh.ring[index] == 0) & ~mesh.on_constraint("plate")[index]
        return cls(Tracked(index, mesh.ids[index]), index[off & ~mesh.fixed[index]],
                   index[off], mesh)

    def valid(self, now: Mesh, margin: float) -> bool:
        """Whether it still holds on the whole export ``now``: the same topology, and no
        vertex left out moved more than half ``margin`` since it was chosen."""
        before = self.chosen_on
        if before.faces is not now.faces:
            return False
        out = np.ones(len(now.points), bool)
        out[self.tracked.index] = False
        if not out.any():
            return True
        moved = float(np.max(np.linalg.norm(now.points[out] - before.points[out], axis=1)))
        if moved > 0.5 * margin:
            log.debug("a vertex outside the SPB's neighbourhood moved %.3g R since it was "
                      "chosen (margin %.3g R): chosen anew", moved, margin)
            return False
        return True
