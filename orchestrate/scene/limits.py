"""What a scene may ask for: plain names, a mesh the machine can hold, and a report of
what a run of it will use (``python -m orchestrate check``).

Names become file and folder names (``runs/<name>/``) and appear in the rendered
datafile's header, so they must be plain file names. The size guard estimates the
mesh from the ``[mesh]`` keys before anything is built: the initial structured mesh
exactly, the mesh that maintenance keeps from ``edge_max`` and ``spb_edge_max``
(within a factor of about 1.5 of the measured peaks: 291 vertices against 346
estimated at the draft preset), and Evolver's memory from a measured 2.5 kB per vertex.
Lengths in ``R``.
"""

from __future__ import annotations

import math
import unicodedata
from pathlib import Path

from orchestrate.physics.catenoid import D_CRITICAL, catenoid
from orchestrate.physics.mesh import catenoid_mesh_size
from orchestrate.scene.kinds import KINDS
from orchestrate.scene.sections import Scene, SceneError

#: Longest name, in bytes of UTF-8: a case directory ``<sweep>-<case>`` must stay a
#: valid file name (255 bytes on common file systems).
NAME_BYTES = 200
NAME_RULE = (f"a plain file name: letters, digits and . _ - + = , @ only, not starting with "
             f". or -, at most {NAME_BYTES} bytes")
_NAME_PUNCTUATION = set("._-+=,@")

#: Evolver's resident memory: a base plus this much per vertex (measured on the quarter
#: hemicatenoid after a Newton sweep: 7.3 MB at 1768 vertices, 18 MB at 6732).
EVOLVER_BASE_MB, EVOLVER_KB_PER_VERTEX = 3.0, 2.5


def plain_name_problem(name: object, limit: int = NAME_BYTES) -> str | None:
    """Why ``name`` is not a plain file name (None if it is one)."""
    if not isinstance(name, str) or not name:
        return "it is empty"
    bad = [c for c in name if not (c.isalnum() or c in _NAME_PUNCTUATION)]
    if bad:
        c = bad[0]
        what = f"a control character ({unicodedata.name(c, hex(ord(c)))})" \
            if unicodedata.category(c).startswith("C") else "a space" if c.isspace() else \
            "a path separator" if c in "/\\" else f"the character {c!r}"
        return f"it contains {what}"
    if name[0] in ".-":
        return f"it starts with {name[0]!r}"
    if len(name.encode("utf-8")) > limit:
        return f"it is {len(name.encode('utf-8'))} bytes long"
    return None


def check_name(path: Path | str, key: str, name: object, limit: int = NAME_BYTES) -> None:
    """Raise :class:`SceneError` unless ``name`` is a plain file name."""
    why = plain_name_problem(name, limit)
    if why:
        rule = NAME_RULE.replace(str(NAME_BYTES), str(limit))
        raise SceneError(path, key, f"{rule} ({why})", name)


def _shape(scene: Scene):
    """The exact catenoid the size estimate stands on (between tubes, whose films reach
    beyond the rings' d_c, the critical one: their size differs by a few per cent)."""
    return catenoid(min(scene.geometry.half_separation, D_CRITICAL), scene.geometry.branch)


def stored_area(scene: Scene) -> float:
    """Area of the stored part of the initial film (R^2), from the exact catenoid."""
    shape = _shape(scene)
    whole = shape.area_norm * (math.pi if scene.plate is not None else 2 * math.pi)
    return whole / 2 ** len(scene.symmetry.mirrors)


def estimate_vertices(scene: Scene) -> tuple[int, int]:
    """(vertices of the initial mesh, vertices mesh maintenance will keep) of the stored
    film: the kind's own estimate (:class:`orchestrate.scene.kinds.Kind`), else the ring
    films'. A mesh with edges up to ``h`` holds about ``4 A / h^2`` vertices on an area
    ``A``; near the SPB (a band ``mesh.spb_band`` high along an SPB about as long as
    the ring's half-separation plus the neck) edges go down to ``mesh.spb_edge_max``."""
    own = KINDS[scene.geometry.kind].vertices
    if own is not None:
        return own(scene)
    g, m = scene.geometry, scene.mesh
    own = KINDS[g.kind].vertices
    if own is not None:  # a film that is no catenoid: its kind counts its mesh
        return own(scene), own(scene)
    shape = _shape(scene)
    initial = catenoid_mesh_size(shape, scene.domain, m.edge, m.z_grading)
    area = stored_area(scene)
    during = 4 * area / m.edge_max ** 2
    if scene.plate is not None and m.spb_edge_max:
        chains = 1 if "x" in scene.symmetry.mirrors else 2
        band = min(area, chains * m.spb_band * (g.half_separation + shape.neck_radius))
        during += 4 * band / m.spb_edge_max ** 2
    return initial, int(during) if scene.dynamic else initial


def memory_mb(vertices: int) -> float:
    """Evolver's estimated resident memory for a film of ``vertices`` vertices (MB)."""
    return EVOLVER_BASE_MB + EVOLVER_KB_PER_VERTEX * vertices / 1000


def check_size(scene: Scene) -> None:
    """Refuse a mesh larger than ``mesh.max_vertices`` (an explicit key raises it)."""
    initial, during = estimate_vertices(scene)
    m, p = scene.mesh, scene.path
    for n, key, what in ((initial, "mesh.edge", "the initial mesh"),
                         (during, "mesh.edge_max", "the mesh kept during the run")):
        if n > m.max_vertices:
            if key == "mesh.edge_max" and m.spb_edge_max and m.spb_edge_max < m.edge_max:
                key = "mesh.edge_max or mesh.spb_edge_max"
            raise SceneError(p, key, f"a mesh of at most mesh.max_vertices = {m.max_vertices} "
                             f"vertices; {what} would have about {n} (Evolver ~"
                             f"{memory_mb(n):.0f} MB): use longer edges, or raise "
                             "mesh.max_vertices if this machine can hold it")


def report(scene: Scene) -> str:
    """What a run of ``scene`` will use, as TOML comment lines (``check`` prints them)."""
    lines = ["", "# --- what a run of this scene uses ---"]
    if scene.friction is not None:
        f, unit = scene.friction, scene.time_unit
        key, length = scene.length_key, scene.length_symbol
        if f.gamma:
            how = (f"prefactor = {f.prefactor:g}: v0 = (gamma/eta)(2/A)^(1/n) with n = "
                   f"{f.exponent}" if not (f.terms or f.table) else
                   "and the law: v0 = (gamma/eta) Ca_max, the speed where f = 2 gamma")
            lines += [f"# v0 = {scene.v0:.6g} m/s, from gamma = {f.gamma:g} N/m, eta = "
                      f"{f.eta:g} Pa s, {how}",
                      f"# {key} is therefore in metres (v0 is in m/s); "
                      f"{length} = {scene.length_unit:g} m",
                      f"# time unit {length}/v0 = {unit:.6g} s: every time in the outputs is "
                      "in it"]
        else:
            lines += [f"# v0 = {scene.v0:g} ({key.split('.')[1]} units per time unit); "
                      f"{length} = {scene.length_unit:g} in your length unit",
                      f"# time unit {length}/v0 = {unit:.6g}: every time in the outputs is in it"]
    else:
        lines.append("# no [friction]: a static solve (relax, report area, neck, stability)")
    if scene.plate is not None:
        lines.append(f"# plate face at y = t/2 = {scene.plate.thickness / 2:g} R")
    initial, during = estimate_vertices(scene)
    lines.append(f"# mesh: {initial} vertices at the start" +
                 (f", about {during} during the run" if scene.dynamic else "") +
                 f" (Evolver ~{memory_mb(max(initial, during)):.0f} MB; limit "
                 f"mesh.max_vertices = {scene.mesh.max_vertices})")
    if scene.datafile is not None:
        lines.append(f"# datafile {scene.datafile}: its PARAMETERs thick and zring replace "
                     "plate.thickness and geometry.half_separation when they differ")
    return "\n".join(lines) + "\n"
