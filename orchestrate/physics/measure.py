"""What a run records about the film at each step (docs/model.md, "What is measured").

Frames and units: lengths in ``R``; the SPB contour is ``x = zeta(z)`` in the plate
plane; areas are normalised by ``pi R^2`` for a hemicatenoid and ``2 pi R^2`` for a
catenoid, for the *whole* film (the stored part times ``2^mirrors``), so that the
exact catenoid gives ``x sech^2 x + tanh x`` in both cases.
"""

from __future__ import annotations

import math

import numpy as np

from orchestrate.physics.contact import ContactAngles
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.spb import SpbChain


def area_scale(mirrors: tuple[str, ...] | frozenset[str], plate: bool) -> float:
    """Factor turning the stored film's area into the normalised whole-film area."""
    return 2.0 ** len(mirrors) / (math.pi if plate else 2.0 * math.pi)


def neck_radius(mesh: Mesh, chains: list[SpbChain]) -> float:
    """``zeta_n``: the smallest distance of the SPB from the axis in the plate (R).

    At a mirror end the minimum sits on the end vertex by symmetry; elsewhere a
    parabola through the three vertices around the minimum refines it. NaN when
    there is no SPB; the neck of a plate-less catenoid is :func:`ring_neck_radius`.
    """
    best = math.nan
    for ch in chains:
        p = mesh.points[ch.vertices]
        zeta = np.abs(p[:, 0])
        i = int(np.argmin(zeta))
        value = float(zeta[i])
        if 0 < i < len(zeta) - 1:
            z = p[i - 1:i + 2, 2]
            c = np.polyfit(z - z[1], zeta[i - 1:i + 2], 2)
            if c[0] > 0:
                zmin = -c[1] / (2 * c[0])
                if abs(zmin) <= max(abs(z[0] - z[1]), abs(z[2] - z[1])):
                    value = float(np.polyval(c, zmin))
        best = value if math.isnan(best) else min(best, value)
    return best


def ring_neck_radius(mesh: Mesh) -> float:
    """Neck of a catenoid without plate: the smallest distance of a vertex from the
    axis (R), refined by a parabola in ``z`` through the rings of vertices nearest to
    the minimum. Exact vertices of the discrete film, not the smooth surface."""
    r = np.hypot(mesh.points[:, 0], mesh.points[:, 1])
    return float(r[mesh.ring == 0].min()) if (mesh.ring == 0).any() else math.nan


def axisymmetric_area(mesh: Mesh, chains: list[SpbChain], mirror_z: bool) -> float:
    """Area of the surface of revolution of the SPB contour, over ``pi R^2``.

    ``pi * integral of zeta ds`` over the whole contour (both halves in ``z``) is the
    half surface of revolution, the hemicatenoid's axisymmetric area; averaged over
    the stored chains.
    """
    if not chains:
        return math.nan
    vals = []
    for ch in chains:
        p = mesh.points[ch.vertices]
        zeta = np.abs(p[:, 0])
        ds = np.linalg.norm(np.diff(p[:, [0, 2]], axis=0), axis=1)
        vals.append(float(np.sum(0.5 * (zeta[1:] + zeta[:-1]) * ds)))
    return (2.0 if mirror_z else 1.0) * float(np.mean(vals))


def ring_angle_deg(mesh: Mesh, chains: list[SpbChain]) -> float:
    """``theta``: tangent angle of the contour where it meets the top ring, from the
    axis ``z``, in degrees (90 for a flat disc; ``arctan(sinh(d/a))`` for a catenoid).

    One-sided second-order difference through the three SPB vertices nearest to
    the ring, in arc length.
    """
    for ch in chains:
        p = mesh.points[ch.vertices]
        end = -1 if mesh.ring[ch.vertices[-1]] == 1 else (0 if mesh.ring[ch.vertices[0]] == 1 else None)
        if end is None or len(p) < 3:
            continue
        q = p[::-1] if end == -1 else p  # q[0] is the ring foot
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q[:3, [0, 2]], axis=0), axis=1))])
        dzeta = _one_sided(s, np.abs(q[:3, 0]))
        dz = _one_sided(s, q[:3, 2])
        # Going from the foot into the film: zeta decreases, z decreases on a catenoid.
        return math.degrees(math.atan2(-dzeta, -dz))
    return math.nan


def _one_sided(s: np.ndarray, f: np.ndarray) -> float:
    """df/ds at s[0] from a parabola through three points."""
    c = np.polyfit(s, f, 2)
    return float(c[1])


def spb_length(mesh: Mesh, chains: list[SpbChain]) -> float:
    """Total length of the stored SPB chains (R)."""
    return float(sum(np.linalg.norm(np.diff(mesh.points[ch.vertices], axis=0), axis=1).sum()
                     for ch in chains))


def cos_psi_range(contacts: list[ContactAngles], mesh: Mesh) -> tuple[float, float]:
    """min and max of ``cos Psi`` over the SPB vertices that may move."""
    vals = np.concatenate([c.cos_psi[c.chain.movable(mesh)] for c in contacts]) \
        if contacts else np.zeros(0)
    if vals.size == 0:
        return math.nan, math.nan
    return float(vals.min()), float(vals.max())


def spb_heights(mesh: Mesh, chains: list[SpbChain]) -> tuple[float, float, float]:
    """Lowest, highest and length-weighted mean height ``z`` of the SPB (R): where it
    is on a rod. The mean weighs each vertex by its share of SPB length."""
    if not chains:
        return math.nan, math.nan, math.nan
    z = np.concatenate([mesh.points[ch.vertices, 2] for ch in chains])
    w = []
    for ch in chains:
        seg = np.linalg.norm(np.diff(mesh.points[ch.vertices], axis=0), axis=1)
        share = np.zeros(len(ch.vertices))
        share[:-1] += 0.5 * seg
        share[1:] += 0.5 * seg
        w.append(share)
    w = np.concatenate(w)
    return float(z.min()), float(z.max()), float(np.sum(w * z) / np.sum(w))


def ray_crossings(mesh: Mesh, origin: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Distances ``t >= 0`` (in units of ``|direction|``) at which the ray ``origin + t
    direction`` crosses the film's facets, ascending (Möller-Trumbore; a crossing through
    an edge or a vertex shared by several facets is counted once per facet)."""
    p, f = mesh.points, mesh.faces
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    e1, e2 = b - a, c - a
    d = np.asarray(direction, float)
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = np.asarray(origin, float) - a
    u = inv * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = inv * (q @ d)
    t = inv * np.einsum("ij,ij->i", e2, q)
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0)
    return np.sort(t[hit])
