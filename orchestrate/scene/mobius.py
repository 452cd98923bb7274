"""The ``[mobius]`` section of a scene (``geometry.kind = "mobius"``): the one-sided film
spanning the boundary of a band, its SPB on a tube around that curve.

The frame is the boundary ``C(u)`` of the band of core radius ``R = 1``, half-width
``half_width`` and ``half_twists`` half-twists
(:class:`orchestrate.physics.space_curve.MobiusBoundary`; 1: the standard Möbius band);
the wire is the tube of radius ``tube_radius`` around it
(:class:`orchestrate.physics.curve_tube.CurveTube`), or with 0 the curve itself. The
combinations the kind refuses (a tube that overlaps itself, a curve that does not close
or traces itself twice...) are its checks (:mod:`orchestrate.scene.kinds`). Lengths in
``R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from orchestrate.physics.curve_tube import CurveTube
from orchestrate.physics.mobius_mesh import counts_for_edge
from orchestrate.physics.space_curve import MobiusBoundary
from orchestrate.scene.fields import _f, _positive


@dataclass(frozen=True)
class Mobius:
    """The band whose boundary is the wire, the wire's thickness, and the solve."""

    half_width: float = _f(0.5, "a number in (0, 1) (b/R: the band's half-width; the "
                                "standard band's boundary strands are 2b apart)",
                           lambda b: 0 < b < 1)
    tube_radius: float = _f(0.05, "a number in [0, 1) (w/R: the radius of the tube around "
                                  "the boundary curve on which the SPB lies; 0: a wire of "
                                  "zero thickness, the film's fixed boundary)",
                            lambda w: 0 <= w < 1 and math.isfinite(w))
    half_twists: float = _f(1.0, "a number in (0, 9] (the band's half-twists: an odd "
                                 "whole number gives one closed boundary curve, 1 the "
                                 "standard Moebius band, 3 a trefoil)",
                            lambda k: 0 < k <= 9)
    spb: str = _f("free", '"free" (the SPB slides on the tube until the film meets it at '
                          'Psi = pi/2) or "held" (fixed where the start puts it, on the '
                          'side of the tube facing the band)',
                  lambda s: s in ("free", "held"))
    crossed: bool = _f(False, "true or false: cut each mesh cell into four triangles around "
                              "its centre (the mesh then has the standard band's half-turn "
                              "symmetry)")
    grading_around: float = _f(0.0, "a number in [0, 0.9]: mesh columns 1/(1 - g) times "
                                    "closer around u = pi, where the film forms its neck",
                               lambda g: 0 <= g <= 0.9)
    grading_across: float = _f(0.0, "a number in [0, 0.9]: mesh rows 1/(1 - h) times closer "
                                    "across the band's middle",
                               lambda h: 0 <= h <= 0.9)
    columns: int = _f(0, "0 or an integer in [8, 100000]: mesh columns around the band "
                         "(0: from mesh.edge, 2 pi / edge)", lambda k: k == 0 or 8 <= k <= 100_000)
    rows: int = _f(0, "0 or an integer in [2, 10000]: mesh rows across the band (0: from "
                      "mesh.edge, 2 (b - w) / edge)", lambda k: k == 0 or 2 <= k <= 10_000)
    eigenvalues: int = _f(3, "an integer in [1, 20]: how many of the lowest eigenvalues of "
                             "the area Hessian summary.json lists", lambda k: 1 <= k <= 20)
    cos_tolerance: float = _f(1e-8, "a positive number: the free SPB's Newton steps stop "
                                    "when every |cos Psi| is below it", _positive)
    max_newton: int = _f(30, "an integer in [1, 200]: Newton steps of the free SPB at most",
                         lambda k: 1 <= k <= 200)

    def counts(self, edge: float) -> tuple[int, int]:
        """``(columns, rows)`` of the mesh: the keys', else those of ``edge`` (R)."""
        n_u, n_s = counts_for_edge(self.half_width, self.tube_radius, edge)
        return self.columns or n_u, self.rows or n_s

    def curve(self) -> MobiusBoundary:
        """The wire's centre curve."""
        return MobiusBoundary(self.half_width, self.half_twists)

    def tube(self) -> CurveTube | None:
        """The tube around the curve that carries the SPB (unchecked: the kind checks
        it), None for a wire of zero thickness."""
        return CurveTube(self.curve(), self.tube_radius) if self.tube_radius > 0 else None
