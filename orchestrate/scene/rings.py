"""The ``[rings]`` section of a scene: rings of wire of finite thickness.

``[rings] tube_radius`` (``w/R``) makes each of the catenoid's two rings a tube of radius
``w`` around its centre circle (radius ``R``, in the planes ``z = +-d`` with ``d =
geometry.half_separation``, the half-distance of the tube centres); the film meets each
tube along an SPB that slides on it (:mod:`orchestrate.physics.torus`). ``0`` (the
default) is the wire of zero thickness the other scenes use. The combinations the
tubes refuse (the tubes touching, a film beyond the fold, a plate through the wire...)
are the catenoid kind's checks (:mod:`orchestrate.scene.kinds`). Lengths in ``R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from orchestrate.physics.torus import Torus
from orchestrate.physics.tube import fold
from orchestrate.physics.wall import Wall
from orchestrate.scene.fields import _f


@dataclass(frozen=True)
class Rings:
    """The rings' wire: a tube of radius ``tube_radius`` around each ring's centre circle."""

    tube_radius: float = _f(0.0, "a number in [0, 1) (w/R: the radius of the rings' wire, "
                                 "a tube around each ring's centre circle of radius R; 0: "
                                 "a wire of zero thickness; at w >= R the tube would fill "
                                 "the ring)",
                            lambda w: 0 <= w < 1 and math.isfinite(w))

    @property
    def thick(self) -> bool:
        """Whether the wire has thickness (a tube wall, SPBs on it)."""
        return self.tube_radius > 0

    def wall(self, half_separation: float) -> Wall | None:
        """The top tube's surface, which carries the SPB (the film is stored above the
        mirror ``z = 0``: one tube suffices), for tube centres at ``z = +-half_separation``;
        None for a wire of zero thickness."""
        return Torus(self.tube_radius, half_separation) if self.thick else None


def max_half_separation(tube_radius: float) -> float:
    """The largest ``geometry.half_separation`` at which a free film spans the tubes: the
    fold ``d_c(w)`` of :func:`orchestrate.physics.tube.fold` (0.6627434 at ``w = 0``)."""
    return fold(tube_radius).half_separation
