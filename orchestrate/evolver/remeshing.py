"""Mesh maintenance of the film held by a running Evolver: refine and delete edges,
equiangulate and vertex-average (the procedures ``remesh_edges`` and ``smooth_film`` of
``evolver/film.cmd``). A part of :class:`orchestrate.evolver.surface.Surface`; what the
loop does with it is :mod:`orchestrate.run.maintenance`. Lengths in ``R``.
"""

from __future__ import annotations

import re

from orchestrate.evolver.driver import MAX_LINE, EvolverError

#: Evolver's own complaints when deleting edges tangles its data structures ("Really
#: strange configuration around deleted edge", "Internal error: Trying to free invalid
#: element"): the process's surface is no longer trustworthy.
BROKEN_BY_DELETE = ("WARNING 1919", "WARNING 1311")


class RemeshBroke(EvolverError):
    """Deleting edges tangled Evolver's surface: restart it from the film before."""


class MeshMaintenance:
    """The mesh operations of :class:`orchestrate.evolver.surface.Surface` (which gives
    ``_run``, ``_changed_topology``, ``_sided``, ``_pinned`` and ``ev``)."""

    def remesh_edges(self, edge_min: float, edge_max: float, needle: float,
                     near_edge_max: float | None = None, near_y: float = -1e30
                     ) -> tuple[int, int]:
        """Refine edges longer than ``edge_max`` (and longer than ``near_edge_max`` where
        they come below ``y = near_y``), then delete those shorter than ``edge_min`` or
        than ``needle`` times the longest edge of their facets; returns (vertices
        added, vertices removed)."""
        near = edge_max if near_edge_max is None else near_edge_max
        self._changed_topology()
        # on a plate: contacts pinned by a convergence check are released first (an edge
        # at a fixed vertex may not be deleted), the new vertices held above the plate
        # (and off every other one-sided wall)
        cmd = one_line(f"quiet on; remesh_edges({edge_min:.17g}, {edge_max:.17g}, "
                        f"{needle:.17g}, {near:.17g}, {near_y:.17g})", "; ".join(
                            [w.hold for w in self._sided] + ["quiet off"]))
        if self._sided:  # on one line where it fits (Evolver splits a long one)
            cmd = one_line("; ".join(w.release for w in self._sided), cmd)
        try:
            out = self._run(cmd)
        except EvolverError as exc:
            if any(w in p for p in exc.problems for w in BROKEN_BY_DELETE):
                raise RemeshBroke(str(exc).splitlines()[0], command=exc.command,
                                  tail=exc.tail, datafile=exc.datafile,
                                  problems=exc.problems) from None
            raise
        self._pinned = False
        m = re.search(r"@EDGES (-?\d+) (-?\d+)", out)
        if not m:
            raise EvolverError("remesh_edges printed no counts", tail=out,
                               datafile=self.ev.datafile)
        return int(m.group(1)), int(m.group(2))

    def smooth(self, average: bool = True) -> tuple[int, int]:
        """Equiangulate, then (``average``) vertex-average the free vertices once;
        returns (edges swapped, vertices averaged)."""
        self._changed_topology()
        out = self._run(f"quiet on; smooth_film({int(average)}); quiet off")
        m = re.search(r"@SMOOTH (-?\d+) (-?\d+)", out)
        if not m:
            raise EvolverError("smooth_film printed no counts", tail=out,
                               datafile=self.ev.datafile)
        return int(m.group(1)), int(m.group(2))


def one_line(first: str, then: str) -> str:
    """``first`` and ``then`` as one input line where they fit (Evolver answers every
    line with a prompt, which the driver must read), else as two."""
    if not then:
        return first
    if "\n" in first or "\n" in then or len(first) + len(then) + 2 >= MAX_LINE:
        return f"{first}\n{then}"
    return f"{first}; {then}"
