"""Mesh maintenance of a film during a run: refine, delete, equiangulate, average.

What Evolver does (``remesh_edges``, ``smooth_film`` of ``evolver/film.cmd``) and how
the new SPB vertices are put back on the smooth SPB are in
:mod:`orchestrate.physics.remesh`; this is the pass the loop runs on its film every
``mesh.remesh_every`` steps and as a remedy. Lengths in ``R``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchestrate.physics.mesh import facet_angles
from orchestrate.physics.remesh import RemeshCounts, needs_remesh, place_new_spb_vertices

if TYPE_CHECKING:
    from orchestrate.run.film import Film


def remesh(film: "Film", near_spb: bool = True, stages: int = 1, scale: float = 1.0,
           spb_free: bool = False) -> RemeshCounts:
    """Mesh maintenance (see :mod:`orchestrate.physics.remesh`), then relax.

    ``near_spb``: refine near the plate to ``mesh.spb_edge_max``. The loop turns it
    off after the pinch, and deletes edges up to ``mesh.post_pinch_edge_min``: the
    film lying flat on the plate at the SPB end would otherwise gather small
    facets that the advancing end folds over.

    ``scale``: multiplies every edge bound (the start refines to the run's bounds
    divided by ``1 + stretch``, so that the stretched mesh already meets them);
    ``spb_free``: leave the SPB free to slide afterwards (the relaxed start), and
    relax with it free.

    Equiangulation and vertex averaging run only when edges were refined or deleted
    or a facet angle is below ``mesh.smooth_angle_deg``: smoothing a good mesh
    would move vertices for nothing, and a film at rest would never settle.

    ``stages`` > 1 deletes short edges in that many passes of growing length (the
    shortest first), for a mesh where many edges are short at once: the first
    remesh after the pinch, whose larger ``edge_min`` removes a quarter to a half of
    the vertices, once tangled Evolver's surface (``RemeshBroke``; the loop then
    restarts Evolver on the film before and remeshes in stages).
    """
    s, m = film.surface, film.scene.mesh
    on_wall = film.wall is not None  # the film has an SPB on its wall
    old_spb = {int(film.mesh.ids[i]) for ch in film.chains for i in ch.vertices}
    band = film.wall.band_top(m.spb_band) if on_wall else None
    near_y = band if band is not None else -1e30
    near_edge = scale * ((m.spb_edge_max or m.edge_max) if near_spb else m.edge_max)
    edge_min = scale * (m.edge_min if near_spb else max(m.edge_min, m.post_pinch_edge_min))
    edge_max = scale * m.edge_max
    refined = deleted = 0
    # Evolver's pass over every edge (its needle test is interpreted) costs more than
    # a sweep; when no edge is within reach of a bound it would change nothing
    if needs_remesh(film.mesh, edge_min, edge_max, m.needle, near_edge, near_y):
        if on_wall:
            s.fix_plate(False)  # so that short SPB edges merge too
        for k in range(1, stages):  # deletions only, from the shortest
            _, gone = s.remesh_edges(edge_min * k / stages, 1e30, 0.0, 1e30)
            deleted += gone
        added, gone = s.remesh_edges(edge_min, edge_max, m.needle, near_edge, near_y)
        refined, deleted = added, deleted + gone
        if on_wall:
            s.fix_plate(not spb_free)
            if refined:
                film.refresh()
                _place_new_spb_vertices(film, old_spb)
    swapped = averaged = 0
    if refined or deleted or facet_angles(film.mesh).min() < m.smooth_angle_deg:
        swapped, averaged = s.smooth(average=True)
    if refined or deleted or swapped or averaged:
        sweeps = film.relax_stats.iterations
        film.relax(counts_as_step=False)
        film.relax_stats.iterations += sweeps
    return RemeshCounts(refined, deleted, swapped, averaged)


def _place_new_spb_vertices(film: "Film", old_spb: set[int]) -> None:
    """SPB vertices added by refinement onto the smooth SPB, each chain on its wall."""
    for k, members in film.topology.groups:
        wall = film.walls[k]
        idx, where = place_new_spb_vertices(film.mesh, [film.chains[c] for c in members],
                                            old_spb, film.mirrors)
        if len(idx):
            film.surface.set_positions(film.mesh.ids[idx], wall.project(where), axes=wall.axes)
