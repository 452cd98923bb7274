"""The ``[rings]`` section of a scene: rings of wire of finite thickness.

``[rings] tube_radius`` (``w/R``) makes each of the catenoid's two rings a tube of radius
``w`` around its centre circle (radius ``R``, in the planes ``z = +-d`` with ``d =
geometry.half_separation``, the half-distance of the tube centres); the film meets each
tube along an SPB that slides on it (:mod:`orchestrate.physics.torus`). ``0`` (the
default) is the wire of zero thickness the other scenes use.

Not yet a section of :data:`orchestrate.scene.sections.SECTIONS`: the lead wires it into
the loader (``SECTIONS["rings"] = Rings`` and :func:`check_rings` among the combination
checks, with ``geometry.half_separation``'s range widened to :func:`max_half_separation`
when the tubes have thickness: the fold ``d_c(w)`` exceeds the rings' ``0.6627434``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from orchestrate.physics.tube import fold
from orchestrate.scene.fields import SceneError, _f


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


def max_half_separation(tube_radius: float) -> float:
    """The largest ``geometry.half_separation`` at which a free film spans the tubes: the
    fold ``d_c(w)`` of :func:`orchestrate.physics.tube.fold` (0.6627434 at ``w = 0``)."""
    return fold(tube_radius).half_separation


def check_rings(rings: Rings, path: Path | str, kind: str, half_separation: float,
                has_plate: bool, has_rod: bool) -> None:
    """Contradictions between ``[rings]`` and the rest of the scene, each a
    :class:`SceneError` naming the key at fault: the tubes touching (``w >= d``), a film
    beyond the fold, a tube on a geometry that has no two coaxial rings, a plate or a
    rod through the wire."""
    w, d = rings.tube_radius, half_separation
    if not rings.thick:
        return
    if kind != "catenoid":
        raise SceneError(path, "rings.tube_radius", '0 unless geometry.kind = "catenoid" (the '
                         "tubes are the catenoid's two coaxial rings)", w)
    if has_plate:
        raise SceneError(path, "plate", "no [plate] with [rings] tube_radius > 0 (the plate "
                         "y = 0 would pass through both wires)")
    if has_rod:
        raise SceneError(path, "rod", "no [rod] with [rings] tube_radius > 0")
    if w >= d:
        raise SceneError(path, "rings.tube_radius", f"less than geometry.half_separation = "
                         f"{d:g} (the tubes' centre circles are 2d apart: at w >= d the "
                         "tubes touch)", w)
    d_max = max_half_separation(w)
    if d > d_max:
        raise SceneError(path, "geometry.half_separation", f"at most {d_max:.7f}, the fold "
                         f"d_c(w) of the free film between tubes of radius w = {w:g} (no "
                         "film spans them beyond it)", d)
