"""The starting mesh of a one-sided (Möbius) film spanning the boundary of a band with an
odd number ``k`` of half-twists (``k = 1``: the standard band), on a wire of zero
thickness or with its SPB on a tube around the boundary.

The start is the ruled band ``X(u, s) = e_r(u) + s m(u)``, ``u`` in ``[0, 2 pi)``,
``|s| <= b - w``, with ``m(u) = cos(k u/2) e_r + sin(k u/2) e_z`` the ruling (not a minimal
surface: relaxation makes it one). Its edge ``s = +(b - w)`` at ``u`` is the tube point
``C(u) - w m(u)`` (curve parameter ``U = u``, tube angle ``v = pi``: the side facing the
band), and its edge ``s = -(b - w)`` is ``C(u + 2 pi) - w m(u + 2 pi)`` (``U = u + 2 pi``,
``v = pi``) since ``m(u + 2 pi) = -m(u)`` for odd ``k``: one closed SPB, ``U`` in
``[0, 4 pi)``. With ``w = 0`` the edge is the wire ``C`` itself.

Columns ``i = 0 .. n_u - 1`` around, rows ``j = 0 .. n_s`` across, at ``u = xi + g sin(xi)``
and ``s = (b - w)(eta - (h/pi) sin(pi eta))`` for equally spaced ``xi`` in ``[0, 2 pi)``
and ``eta`` in ``[-1, 1]``: the grading ``(g, h)`` packs the cells ``1/(1 - g)`` times
closer around ``u = pi`` and ``1/(1 - h)`` times across the middle ``s = 0`` (where the
standard band's film forms its neck, nearest the axis), and keeps the curve's half-turn
symmetry (``u -> 2 pi - u``, ``s -> -s``); ``(0, 0)``: uniform. The column after the last
is the first one turned over (``(n_u, j) = (0, n_s - j)``), so the facets cannot be
oriented consistently: across that seam two neighbouring facets run their common edge
the same way. Nothing here relies on an orientation. Lengths in ``R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from orchestrate.physics.mesh import Mesh


@dataclass
class MobiusMesh:
    """The mesh and, per vertex, the SPB's boundary parameters ``(U, v)`` (nan off it)."""

    mesh: Mesh
    params: np.ndarray  # (N, 2): curve parameter U and tube angle v of SPB vertices
    on_spb: np.ndarray  # (N,) bool


def band_point(u: np.ndarray, s: np.ndarray, half_twists: int = 1) -> np.ndarray:
    """``e_r(u) + s m(u)``: the ruled band (R)."""
    u, s = np.asarray(u, float), np.asarray(s, float)
    c = np.cos(half_twists * u / 2)
    return np.stack([(1 + s * c) * np.cos(u), (1 + s * c) * np.sin(u),
                     s * np.sin(half_twists * u / 2)], axis=-1)


def graded_around(xi: np.ndarray, g: float) -> np.ndarray:
    """``u = xi + g sin(xi)``: cells ``1/(1 - g)`` times closer around ``u = pi``."""
    return xi + g * np.sin(xi)


def graded_across(eta: np.ndarray, h: float, half: float) -> np.ndarray:
    """``s = half (eta - (h/pi) sin(pi eta))``: cells ``1/(1 - h)`` times closer at ``s = 0``."""
    return half * (eta - h / math.pi * np.sin(math.pi * eta))


def mobius_mesh(b: float, w: float, n_u: int, n_s: int, crossed: bool = False,
                half_twists: int = 1, grading: tuple[float, float] = (0.0, 0.0)) -> MobiusMesh:
    """The ruled band of half-width ``b - w`` with ``half_twists`` (odd) half-twists on
    ``n_u`` columns and ``n_s`` rows, graded by ``grading`` (module docstring); its edge
    vertices carry the boundary ``tube`` (``w > 0``) or ``wire`` (``w = 0``).

    Each cell is cut into two triangles by alternating diagonals, or (``crossed``) into
    four around a vertex at its centre. The standard band's boundary has one symmetry,
    the half-turn about the x axis, ``(x, y, z) -> (x, -y, -z)``, which maps the cell
    ``(i, j)`` onto ``(n_u - 1 - i, n_s - 1 - j)`` (``X(-u, s) = X(2 pi - u, -s)``): the
    crossed mesh has it always, the alternating one when ``n_u + n_s`` is even."""
    if not (0 <= w < b):
        raise ValueError(f"tube radius w = {w!r} must be in [0, b = {b!r})")
    if n_u < 3 or n_s < 2:
        raise ValueError(f"need at least 3 columns and 2 rows, got {n_u} and {n_s}")
    if half_twists < 1 or half_twists % 2 != 1:
        raise ValueError(f"half_twists = {half_twists!r}: an odd positive integer (a "
                         "one-sided band with one boundary curve)")
    g, h = grading
    if not (0 <= g < 1 and 0 <= h < 1):
        raise ValueError(f"grading {grading!r}: each in [0, 1)")
    half = b - w
    xi = 2 * math.pi * np.arange(n_u) / n_u
    eta = np.linspace(-1.0, 1.0, n_s + 1)
    u = graded_around(xi, g)
    s = graded_across(eta, h, half)
    uu, ss = np.meshgrid(u, s, indexing="ij")
    points = band_point(uu, ss, half_twists).reshape(-1, 3)
    n = len(points)
    on_spb = np.zeros((n_u, n_s + 1), bool)
    on_spb[:, 0] = on_spb[:, -1] = True
    params = np.full((n_u, n_s + 1, 2), np.nan)
    params[:, -1, 0] = u  # s = +half: U = u
    params[:, 0, 0] = u + 2 * math.pi  # s = -half: U = u + 2 pi
    params[:, 0, 1] = params[:, -1, 1] = math.pi

    def vid(i: int, j: int) -> int:
        if i == n_u:  # the first column, turned over: (0, n_s - j)
            return n_s - j
        return i * (n_s + 1) + j

    faces = []
    centres = []
    for i in range(n_u):
        for j in range(n_s):
            a, bb, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            if crossed:
                e = n + len(centres)
                mid = graded_around(xi[i] + math.pi / n_u, g)
                across = graded_across(0.5 * (eta[j] + eta[j + 1]), h, half)
                centres.append(band_point(mid, across, half_twists))
                faces += [(a, bb, e), (bb, c, e), (c, d, e), (d, a, e)]
            elif (i + j) % 2 == 0:
                faces += [(a, bb, c), (a, c, d)]
            else:
                faces += [(a, bb, d), (bb, c, d)]
    extra = len(centres)
    if extra:
        points = np.concatenate([points, np.array(centres)])
    ring = np.concatenate([on_spb.ravel(), np.zeros(extra, bool)]).astype(int)
    total = n + extra
    mesh = Mesh(points=points, faces=np.array(faces, int), labels=(),
                on=np.zeros((total, 0), bool), ring=ring, param=np.full(total, math.nan),
                fixed=np.zeros(total, bool))
    return MobiusMesh(mesh, np.concatenate([params.reshape(-1, 2), np.full((extra, 2), np.nan)]),
                      ring > 0)


def counts_for_edge(b: float, w: float, edge: float) -> tuple[int, int]:
    """``(n_u, n_s)`` for a target edge length (R): around the core circle (length 2 pi)
    and across the band (width 2 (b - w))."""
    return max(8, math.ceil(2 * math.pi / edge)), max(2, math.ceil(2 * (b - w) / edge))
