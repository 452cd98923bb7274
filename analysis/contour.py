"""SPB contours ``x = zeta(z)`` from ``spb.csv``, frame by frame.

Frame: the plate plane, ``zeta`` the distance from the axis and ``z`` the axial
coordinate, both in ``R``. A contour is ordered from the ring foot (``z = zring``,
``zeta ~ 1``) towards the neck end. Arc length ``s`` is measured from the ring foot
in the ``(zeta, z)`` plane, in ``R``.

"Near the ring" (:func:`near_ring`) is the part of the contour within an arc length
``near_ring`` of the foot: a geometric window that does not depend on the mesh or on
how far the contour extends towards the neck.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Frame:
    """One recorded SPB contour: ``z``, ``zeta``, ``cos_psi`` from the ring foot on."""

    step: int
    tau: float
    z: np.ndarray
    zeta: np.ndarray
    cos_psi: np.ndarray

    @property
    def s(self) -> np.ndarray:
        """Arc length from the ring foot (R)."""
        return arclength(self.z, self.zeta)


def arclength(z: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Cumulative arc length along the polyline ``(zeta, z)`` from its first point (R)."""
    seg = np.hypot(np.diff(np.asarray(zeta, float)), np.diff(np.asarray(z, float)))
    return np.concatenate([[0.0], np.cumsum(seg)])


def frames(spb: pd.DataFrame) -> Iterator[Frame]:
    """The contours of ``spb`` (a table with ``step, tau, chain, z, zeta, cos_psi``),
    in step order.

    When a step holds several chains the one meeting the ring (highest first ``z``) is
    taken; rows keep their file order, which is from the ring foot on. A contour
    written neck-first (first ``z`` below the last) is reversed.
    """
    for step, rows in spb.groupby("step", sort=True):
        if rows["chain"].nunique() > 1:
            first_z = rows.groupby("chain", sort=False)["z"].first()
            rows = rows[rows["chain"] == first_z.idxmax()]
        z = rows["z"].to_numpy(float)
        zeta = rows["zeta"].to_numpy(float)
        cos_psi = rows["cos_psi"].to_numpy(float)
        if len(z) > 1 and z[0] < z[-1]:
            z, zeta, cos_psi = z[::-1], zeta[::-1], cos_psi[::-1]
        yield Frame(step=int(step), tau=float(rows["tau"].iloc[0]), z=z, zeta=zeta,
                    cos_psi=cos_psi)


def near_ring(z: np.ndarray, zeta: np.ndarray, length: float,
              min_points: int = 0) -> np.ndarray:
    """Indices of the contour points within arc length ``length`` (R) of the ring foot.

    If fewer than ``min_points`` points qualify, the ``min_points`` nearest the foot
    are returned (or the whole contour if shorter).
    """
    s = arclength(z, zeta)
    idx = np.flatnonzero(s <= length * (1 + 1e-12))
    if len(idx) < min_points:
        idx = np.arange(min(min_points, len(s)))
    return idx
