"""The starting mesh of the film between two tori (rings of wire of finite thickness).

Rows run along the meridian of the exact free film (:mod:`orchestrate.physics.tube`) at
equal arc length, from the neck (``z = 0``, on ``mirror_z``) or from the bottom SPB to
the top SPB (the last row, on constraint ``tube_top``; the first, without the mirror
``z``, on ``tube_bottom``); columns in the angle around the axis over the arc that the
mirrors leave (:meth:`orchestrate.physics.mesh.Domain.arc`). A scene stores the film
above the mirror ``z = 0`` and within ``x = 0`` or ``y = 0`` (one tube, an SPB with ends:
the catenoid kind's checks, :mod:`orchestrate.scene.kinds`); the other mirror sets are
for tests of closed SPBs. Facet normals point away
from the axis, as on the catenoid's mesh, so that the SPB's in-wall normal ``n_w x T``
points the way it does there. No vertex is fixed: the film has no wire of zero
thickness, only the tubes, on which its SPBs slide. Lengths in ``R``.
"""

from __future__ import annotations

import math

import numpy as np

from orchestrate.physics.mesh import Domain, Mesh, grid_faces
from orchestrate.physics.torus import Torus
from orchestrate.physics.tube import TubeCatenoid

#: The constraint names of the two tubes (the templates declare them).
TUBE_LABELS = ("tube_top", "tube_bottom")


def tube_labels(mirrors: frozenset[str]) -> tuple[str, ...]:
    """The constraints a film between the tubes declares, in datafile order: the tubes
    (only the top one with the mirror ``z``: then the scene's
    :attr:`~orchestrate.physics.mesh.Domain.labels`), then the mirror planes."""
    if "z" in mirrors:
        return Domain(frozenset(mirrors), tube=True).labels
    return TUBE_LABELS + Domain(frozenset(mirrors)).labels


def tube_walls(half_separation: float, tube_radius: float,
               mirrors: frozenset[str]) -> list[Torus]:
    """The walls of the stored film: the top tube, and the bottom one without mirror z."""
    top = Torus(tube_radius, half_separation, label="tube_top")
    if "z" in mirrors:
        return [top]
    return [top, Torus(tube_radius, -half_separation, label="tube_bottom")]


def mesh_counts(shape: TubeCatenoid, mirrors: frozenset[str], edge: float) -> tuple[int, int]:
    """``(rows, columns)``: intervals along the meridian of the stored half (or whole) and
    around the stored arc of the neck circle, for a target edge length ``edge`` (R)."""
    a, u = shape.neck_radius, shape.u
    half = a * math.sinh(u)  # meridian arc length from the neck to the SPB
    rows = max(2, math.ceil(half / edge)) * (1 if "z" in mirrors else 2)
    phi_lo, phi_hi, _, _ = Domain(frozenset(mirrors)).arc(a)
    return rows, max(2, math.ceil((phi_hi - phi_lo) * a / edge))


def tube_catenoid_mesh(shape: TubeCatenoid, mirrors: frozenset[str], edge: float = 0.05,
                       counts: tuple[int, int] | None = None) -> Mesh:
    """A structured mesh on the exact film ``shape`` (its vertices on ``r = a cosh(z/a)``,
    its SPB rows on the tori), restricted by the mirror planes ``mirrors`` (a subset of
    ``{"x", "y", "z"}``). ``counts``: ``(rows, columns)`` instead of those of ``edge``
    (a mesh study doubles them exactly)."""
    mirrors = frozenset(mirrors)
    domain = Domain(mirrors)
    labels = tube_labels(mirrors)
    rows, nphi = counts if counts is not None else mesh_counts(shape, mirrors, edge)
    a, u = shape.neck_radius, shape.u
    # equal arc length along the meridian: s = a sinh(z/a)
    s_max = a * math.sinh(u)
    s = np.linspace(0.0 if "z" in mirrors else -s_max, s_max, rows + 1)
    zs = a * np.arcsinh(s / a)
    zs[-1] = shape.contact[1]
    if "z" not in mirrors:
        zs[0] = -shape.contact[1]
    phi_lo, phi_hi, lo_side, hi_side = domain.arc(1.0)
    closed = not lo_side
    ncol = nphi if closed else nphi + 1
    points, on = [], []
    for j, z in enumerate(zs):
        r = a * math.cosh(z / a)
        for i in range(ncol):
            phi = phi_lo + (phi_hi - phi_lo) * i / nphi
            cons = set()
            if j == rows:
                cons.add("tube_top")
            if j == 0:
                cons.add("mirror_z" if "z" in mirrors else "tube_bottom")
            if i == 0 and lo_side:
                cons.add(lo_side)
            if i == nphi and hi_side:
                cons.add(hi_side)
            points.append((r * math.cos(phi), r * math.sin(phi), z))
            on.append([c in cons for c in labels])

    faces = grid_faces(nphi, rows, ncol, closed)
    n = len(points)
    return Mesh(points=np.array(points, float), faces=np.array(faces, int), labels=labels,
                on=np.array(on, bool).reshape(n, len(labels)), ring=np.zeros(n, int),
                param=np.full(n, math.nan), fixed=np.zeros(n, bool))
