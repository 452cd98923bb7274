"""The linking number of two closed space curves given as polygons: the Gauss integral,
summed exactly segment pair by segment pair.

``Lk(A, B) = (1/4 pi) oint oint (a - b) . (da x db) / |a - b|^3``. For two straight
segments the double integral is the signed solid angle their quadrilateral subtends,
which has a closed form (Klenin and Langowski, Biopolymers 54, 307 (2000)): with
``r_ij`` the vectors from the ends of the first segment (1, 2) to those of the second
(3, 4) and the unit normals ``n_1 = r_13 x r_14``, ``n_2 = r_14 x r_24``, ``n_3 = r_24 x
r_23``, ``n_4 = r_23 x r_13`` (normalised), the solid angle is ``arcsin(n_1.n_2) +
arcsin(n_2.n_3) + arcsin(n_3.n_4) + arcsin(n_4.n_1)`` with the sign of ``(r_34 x r_12) .
r_13``. Summed over all pairs of two closed polygons this is an integer up to rounding
(the polygons' own linking number), however coarse they are, as long as they do not
intersect. Lengths in any unit.
"""

from __future__ import annotations

import numpy as np


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def linking_number(a: np.ndarray, b: np.ndarray) -> float:
    """The Gauss linking integral of the closed polygons ``a`` (k, 3) and ``b`` (m, 3)
    (their last vertex joins their first): an integer to rounding for disjoint curves;
    its sign is that of the curves' orientations."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    p1, p2 = a[:, None, :], np.roll(a, -1, axis=0)[:, None, :]
    p3, p4 = b[None, :, :], np.roll(b, -1, axis=0)[None, :, :]
    r13, r14, r23, r24 = p3 - p1, p4 - p1, p3 - p2, p4 - p2
    n1, n2 = _unit(np.cross(r13, r14)), _unit(np.cross(r14, r24))
    n3, n4 = _unit(np.cross(r24, r23)), _unit(np.cross(r23, r13))

    def asin_dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.arcsin(np.clip(np.einsum("...k,...k->...", u, v), -1.0, 1.0))

    omega = asin_dot(n1, n2) + asin_dot(n2, n3) + asin_dot(n3, n4) + asin_dot(n4, n1)
    sign = np.sign(np.einsum("...k,...k->...", np.cross(p4 - p3, p2 - p1), r13))
    return float(np.sum(omega * sign) / (4 * np.pi))
