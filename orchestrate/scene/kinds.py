"""What each ``geometry.kind`` asks of a scene: its own section, its template, its checks.

The scene layer's half of a system (the other half, what runs it, is its module in
:mod:`orchestrate.systems`). A kind is one :class:`Kind` in :data:`KINDS`: the section
that only it may declare (``[rod]`` for ``ring_rod``, ``[frame]`` for ``frame``,
``[cell]`` for ``hele_shaw``), the template its film renders with, the contradictions it
refuses, each reported against the key at fault, and the size of its mesh (for the size
guard, :mod:`orchestrate.scene.limits`). Lengths in the scene's length unit.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from orchestrate.physics.catenoid import D_CRITICAL, catenoid
from orchestrate.physics.hele_shaw_mesh import grid_counts
from orchestrate.physics.ring_rod import existence_limit, exists
from orchestrate.physics.space_curve import CurveError, check_closed, thickness
from orchestrate.scene.rings import max_half_separation
from orchestrate.scene.sections import GEOMETRY_KINDS, Scene, SceneError


@dataclass(frozen=True)
class Kind:
    """A geometry kind's demands on a scene."""

    name: str
    #: the section only this kind declares, and always does ("": none)
    section: str
    template: Callable[[Scene], str]
    check: Callable[[Scene], None]
    #: (vertices of the initial mesh, vertices mesh maintenance will keep) of the stored
    #: film, estimated from the scene alone (None: the ring films' estimate,
    #: :func:`orchestrate.scene.limits.estimate_vertices`)
    vertices: Callable[[Scene], tuple[int, int]] | None = None


def _catenoid(s: Scene) -> None:
    """A catenoid exists at the half-separation (up to the fold of its rings, of zero or
    finite thickness); a hemicatenoid must start with its neck wider than the pinch
    radius; an exact catenoid start needs the plate that holds its SPB."""
    p = s.path
    if s.rings is not None and s.rings.thick:
        _tubes(s)
    else:
        _within_fold(s, D_CRITICAL, "rings of wire of zero thickness")
    if s.dynamic and s.plate is not None:
        neck = catenoid(s.geometry.half_separation, s.geometry.branch).neck_radius
        if s.stop.pinch_radius >= neck:
            raise SceneError(p, "stop.pinch_radius", f"less than the initial neck radius "
                                                     f"{neck:.4f} R", s.stop.pinch_radius)
    if s.geometry.start == "exact_catenoid" and s.plate is None:
        _exact_start_refused(s)


def _within_fold(s: Scene, d_max: float, what: str) -> None:
    if s.geometry.half_separation > d_max:
        raise SceneError(s.path, "geometry.half_separation", f"at most {d_max:.7f}, the "
                         f"fold d_c of the film between {what} (no film spans them beyond "
                         "it)", s.geometry.half_separation)


def _tubes(s: Scene) -> None:
    """Rings of wire of finite thickness (``[rings] tube_radius = w > 0``): the tubes
    apart (``w < d``), a free film between them (``d <= d_c(w)``), nothing through the
    wire (no plate, no rod), the film stored above the mirror z = 0 (one tube carries
    its SPB) and within x = 0 or y = 0 (an SPB with ends), and a static solve."""
    p, w, d = s.path, s.rings.tube_radius, s.geometry.half_separation
    if w >= d:
        raise SceneError(p, "rings.tube_radius", f"less than geometry.half_separation = "
                         f"{d:g} (the tubes' centre circles are 2d apart: at w >= d the "
                         "tubes touch)", w)
    _within_fold(s, max_half_separation(w), f"tubes of radius w = {w:g}")
    if s.plate is not None:
        raise SceneError(p, "plate", "no [plate] with [rings] tube_radius > 0 (the plate "
                         "y = 0 would pass through both wires)")
    mirrors = set(s.symmetry.mirrors)
    if "z" not in mirrors or not mirrors & {"x", "y"}:
        raise SceneError(p, "symmetry.mirrors", 'a list holding "z" and "x" or "y" with '
                         "[rings] tube_radius > 0 (the film is stored above z = 0, on one "
                         "tube, and its SPB ends on a mirror)", list(s.symmetry.mirrors))
    if s.friction is not None:
        raise SceneError(p, "friction", "no [friction] with [rings] tube_radius > 0 (the "
                         "film between tubes is a static solve: its SPB slides freely)")
    if s.geometry.start == "exact_catenoid":
        raise SceneError(p, "geometry.start", '"relaxed" with [rings] tube_radius > 0 (the '
                         "exact free film is the start)", s.geometry.start)


def _no_tubes(s: Scene) -> None:
    """Only the catenoid's rings may be tubes."""
    if s.rings is not None and s.rings.thick:
        raise SceneError(s.path, "rings.tube_radius", '0 unless geometry.kind = "catenoid" '
                         "(the tubes are the catenoid's two coaxial rings)",
                         s.rings.tube_radius)


def _exact_start_refused(s: Scene) -> None:
    raise SceneError(s.path, "geometry.start", '"relaxed" without a [plate] (or for a '
                                               'ring_rod or a frame): "exact_catenoid" holds '
                                               "the SPB where the plate face cuts the catenoid",
                     s.geometry.start)


def _ring_rod(s: Scene) -> None:
    """No [plate] (the rod is the wall); the mirrors the rod allows; the rod inside the
    ring; no stretch; a film that exists between the SPB and the ring."""
    p, g = s.path, s.geometry
    _no_tubes(s)
    _within_fold(s, D_CRITICAL, "rings of wire of zero thickness")
    if s.geometry.start == "exact_catenoid":
        _exact_start_refused(s)
    if s.plate is not None:
        raise SceneError(p, "plate", 'no [plate] with geometry.kind = "ring_rod" (the rod is '
                                     "the wall)")
    mirrors = set(s.symmetry.mirrors)
    allowed = {"x", "y"} if s.rod.offset == 0 else {"y"}
    if not mirrors <= allowed:
        raise SceneError(p, "symmetry.mirrors", "a subset of " + str(sorted(allowed)) +
                         (" (an offset rod keeps only the mirror y = 0)" if s.rod.offset
                          else " (the ring and the coaxial rod: mirrors x = 0, y = 0)"),
                         list(s.symmetry.mirrors))
    if s.rod.offset + s.rod.radius >= 1.0:
        raise SceneError(p, "rod.offset", "offset + radius < 1 (the rod inside the ring)",
                         s.rod.offset)
    if s.stretch.factor:
        raise SceneError(p, "stretch.factor", "0 for a ring_rod (no stretch)", s.stretch.factor)
    rho, h, s0 = s.rod.radius, g.ring_height, s.rod.spb_height
    if not exists(rho, s0, h):
        raise SceneError(p, "rod.spb_height",
                         f"s0 >= h - rho arccosh(R/rho) = {existence_limit(rho, h):.6g} and "
                         f"s0 < h = {h}: no film spans the ring and the SPB otherwise (the film "
                         "meeting a coaxial rod from the ring's side exists iff "
                         "rho cosh((h - s)/rho) <= R)", s0)


def _frame(s: Scene) -> None:
    """One source of the contour, a [plate], no [friction], the mirrors a frame allows."""
    p, f = s.path, s.frame
    _no_tubes(s)
    _within_fold(s, D_CRITICAL, "rings of wire of zero thickness")
    if s.geometry.start == "exact_catenoid":
        _exact_start_refused(s)
    if bool(f.run) == bool(f.contour):
        raise SceneError(p, "frame.run", "either frame.run (a run directory) or "
                                         "frame.contour (a CSV file), not both or neither")
    if s.plate is None:
        raise SceneError(p, "plate", "a [plate] section: the frame's contour lies on the plate")
    if s.friction is not None:
        raise SceneError(p, "friction", "no [friction] for a frame: the contour is a fixed "
                                        "wire, the solve is static")
    if not set(s.symmetry.mirrors) <= {"x", "z"}:
        raise SceneError(p, "symmetry.mirrors", 'a subset of ["x", "z"] for a frame',
                         list(s.symmetry.mirrors))
    source = Path(f.run or f.contour)
    source = source if source.is_absolute() else p.parent / source
    # frame.run is another scene's output: checked when the frame runs (systems/frame.py)
    if f.contour and not source.is_file():
        raise SceneError(p, "frame.contour", "an existing CSV file", str(source))


def _hele_shaw(s: Scene) -> None:
    """A lamella in a cell: its plates and mirrors are the cell's (no [plate], no
    [symmetry] mirrors), no stretch, and a friction law (the lamella moves only by it;
    [cell], [drive] and [pillar] among themselves: :func:`orchestrate.scene.cell.
    check_cell`, run for every scene)."""
    p = s.path
    if s.geometry.start == "exact_catenoid":
        _exact_start_refused(s)
    if s.plate is not None:
        raise SceneError(p, "plate", 'no [plate] with geometry.kind = "hele_shaw" (the '
                                     "cell's plates y = 0 and y = h are its walls)")
    if s.symmetry.mirrors:
        raise SceneError(p, "symmetry.mirrors", "[] for a hele_shaw cell (its mirrors are "
                                                "the cell's: mid-gap, x = 0, x = W/2)",
                         list(s.symmetry.mirrors))
    if s.stretch.factor:
        raise SceneError(p, "stretch.factor", "0 for a hele_shaw cell (no stretch: a drive "
                                              "pushes the lamella)", s.stretch.factor)
    if s.friction is None:
        raise SceneError(p, "[friction]", "a friction law for a hele_shaw cell (its lamella "
                                          "moves by it; there is no static solve)")


def _cell_vertices(s: Scene) -> tuple[int, int]:
    """The quarter lamella's lattice, and what maintenance keeps on an area up to twice
    the flat lamella's (the arc at most pi/2 of it, the film beside a pillar more)."""
    c, m = s.cell, s.mesh
    nx, ny = grid_counts(c.width, 1.0, m.edge)
    initial = (nx + 2) * (ny + 1)
    during = int(4 * 2 * (c.width / 4) / m.edge_max ** 2)
    return initial, max(initial, during)


def _mobius(s: Scene) -> None:
    """A one-sided film on the boundary of a band: nothing but its wire (no plate, no
    rings), stored whole, static; a boundary that closes once (an odd number of
    half-twists) and a tube around it that does not overlap itself (below half the
    distance between the curve's strands and its smallest radius of curvature)."""
    p, m = s.path, s.mobius
    _no_tubes(s)
    if s.plate is not None:
        raise SceneError(p, "plate", 'no [plate] with geometry.kind = "mobius" (the wire is '
                                     "the wall)")
    if s.friction is not None:
        raise SceneError(p, "friction", 'no [friction] with geometry.kind = "mobius" (a '
                                        "static solve, its SPB free or held)")
    if s.symmetry.mirrors:
        raise SceneError(p, "symmetry.mirrors", '[] with geometry.kind = "mobius" (the '
                                                "film is stored whole)", list(s.symmetry.mirrors))
    if s.stretch.factor:
        raise SceneError(p, "stretch.factor", '0 with geometry.kind = "mobius"', s.stretch.factor)
    if s.geometry.start == "exact_catenoid":
        _exact_start_refused(s)
    curve = m.curve()
    try:
        check_closed(curve)
    except CurveError as exc:
        raise SceneError(p, "mobius.half_twists", f"a band whose boundary closes ({exc}): "
                         "an odd whole number", m.half_twists) from None
    th = thickness(curve)
    if th.half_strand_distance < 1e-9:
        raise SceneError(p, "mobius.half_twists", "an odd whole number (with an even one the "
                         "boundary over u in [0, 4 pi) traces its curve twice: it intersects "
                         "itself)", m.half_twists)
    w = m.tube_radius
    if w and w >= th.half_strand_distance:
        raise SceneError(p, "mobius.tube_radius", f"below half the distance between the "
                         f"curve's strands, {th.half_strand_distance:.6g} (the tube would "
                         "overlap itself)", w)
    if w and w >= th.radius_of_curvature:
        raise SceneError(p, "mobius.tube_radius", f"below the curve's smallest radius of "
                         f"curvature, {th.radius_of_curvature:.6g} (the tube would fold over "
                         "itself on the inside of the bend)", w)


def _mobius_vertices(s: Scene) -> tuple[int, int]:
    """Its mesh's vertices, kept as they are (a static solve without maintenance)."""
    n_u, n_s = s.mobius.counts(s.mesh.edge)
    n = n_u * (n_s + 1) + (n_u * n_s if s.mobius.crossed else 0)
    return n, n


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("catenoid", "", lambda s: "hemicatenoid.fe.j2" if s.plate is not None
         else "tube_catenoid.fe.j2" if s.wall is not None else "catenoid.fe.j2", _catenoid),
    Kind("ring_rod", "rod", lambda s: "ring_rod.fe.j2", _ring_rod),
    Kind("frame", "frame", lambda s: "hemicatenoid.fe.j2", _frame),
    Kind("hele_shaw", "cell", lambda s: "hele_shaw.fe.j2", _hele_shaw, _cell_vertices),
    Kind("mobius", "mobius", lambda s: "mobius_tube.fe.j2", _mobius, _mobius_vertices),
)}
assert tuple(KINDS) == GEOMETRY_KINDS, "scene.sections.GEOMETRY_KINDS lists the kinds here"


def check(s: Scene) -> None:
    """The scene's kind's own section is declared, no other kind's is, and the kind's
    checks pass."""
    mine = KINDS[s.geometry.kind]
    for kind in KINDS.values():
        if kind.section and (kind is mine) != (getattr(s, kind.section) is not None):
            present = getattr(s, kind.section) is not None
            raise SceneError(s.path, kind.section if present else "geometry.kind",
                             f'a [{kind.section}] section exactly when geometry.kind = '
                             f'"{kind.name}"')
    mine.check(s)
