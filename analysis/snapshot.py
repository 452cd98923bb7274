"""Read a film mesh from an Evolver datafile or dump (``.fe`` / ``.dmp``).

``read(path)`` opens the file and hands it to :func:`read_text`. Only what the
figures need is read: ``PARAMETER`` values, the ``vertices``, ``edges`` and ``faces``
sections (a ring vertex given by its parameter ``p1`` is placed on the ring
``(ringr cos p1, ringr sin p1, +-zring)``), and per vertex its constraint names
(``constraints plate mirror_z``), its boundary (``boundary ring_top``; ring vertices
have no constraints) and whether it is ``fixed``. Lengths in ``R``, in the lab frame
of the datafile.

:func:`write_text` writes a :class:`Snapshot` back as a minimal datafile with the same
sections, so that ``read_text(write_text(s))`` reproduces ``s`` (round-trip tests,
hand-made fixtures).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class SnapshotError(ValueError):
    """The file is not a film datafile this reader understands."""


@dataclass
class Snapshot:
    """A film mesh: ``points`` (N,3), ``faces`` (F,3) vertex indices, ``on_plate`` (N,).

    ``constraints[i]`` is the set of constraint names of vertex ``i`` (lower case),
    ``boundary[i]`` its boundary name (``""`` if none), ``fixed[i]`` whether it is
    fixed, ``vertex_ids[i]`` its id in the datafile. Vertices are in increasing id.
    """

    points: np.ndarray
    faces: np.ndarray
    on_plate: np.ndarray
    parameters: dict[str, float]
    path: Path | None = None
    constraints: tuple[frozenset[str], ...] = ()
    boundary: tuple[str, ...] = ()
    fixed: np.ndarray | None = None
    vertex_ids: np.ndarray | None = None

    def on(self, constraint: str) -> np.ndarray:
        """Boolean mask (N,) of the vertices on ``constraint`` (e.g. ``"mirror_z"``)."""
        name = constraint.lower()
        return np.array([name in c for c in self.constraints], bool)


_SECTION = re.compile(r"^\s*(vertices|edges|faces|facets|bodies|read)\b", re.IGNORECASE)
_PARAM = re.compile(r"^\s*PARAMETER\s+(\w+)\s*=\s*([-+0-9.eE]+)", re.IGNORECASE)
# Vertex attributes that end a list of constraint names.
_KEYWORDS = {"fixed", "boundary", "boundaries", "constraint", "constraints", "bare",
             "original", "no_refine", "axial_point", "density", "tension", "color"}


def read(path: Path | str) -> Snapshot:
    """Read the datafile or dump at ``path`` (see :func:`read_text`)."""
    path = Path(path)
    with open(path, encoding="utf-8", errors="replace") as fh:
        snap = read_text(fh.read(), name=str(path))
    snap.path = path
    return snap


def _strip_comment(line: str) -> str:
    line = re.sub(r"/\*.*?\*/", " ", line)
    return line.split("//", 1)[0].strip()


def _attributes(words: list[str]) -> tuple[frozenset[str], str, bool]:
    """Constraint names, boundary name and fixed flag from a vertex's attribute words."""
    low = [w.lower() for w in words]
    names: set[str] = set()
    ring = ""
    for i, w in enumerate(low):
        if w in ("constraint", "constraints"):
            for item in low[i + 1:]:
                if item in _KEYWORDS:
                    break
                names.update(p for p in item.split(",") if p)
        elif w in ("boundary", "boundaries") and i + 1 < len(low):
            ring = words[i + 1]
    return frozenset(names), ring, "fixed" in low


def read_text(text: str, name: str = "<text>") -> Snapshot:
    """Parse datafile ``text``; ``name`` (usually the path) prefixes every error."""
    params: dict[str, float] = {}
    section = None
    vertices: dict[int, tuple] = {}
    edges: dict[int, tuple[int, int]] = {}
    faces: list[list[int]] = []
    for number, raw in enumerate(text.splitlines(), 1):
        m = _PARAM.match(raw)
        if m:
            params[m.group(1).lower()] = float(m.group(2))
            continue
        m = _SECTION.match(raw)
        if m:
            section = m.group(1).lower()
            if section == "read":
                break
            continue
        line = _strip_comment(raw)
        if not line or section is None:
            continue
        tok = line.split()
        try:
            if section == "vertices":
                vid = int(tok[0])
                nums = []
                for t in tok[1:]:
                    try:
                        nums.append(float(t))
                    except ValueError:
                        break
                cons, ring, fixed = _attributes(tok[1 + len(nums):])
                vertices[vid] = (nums, ring, cons, fixed)
            elif section == "edges":
                edges[int(tok[0])] = (int(tok[1]), int(tok[2]))
            elif section in ("faces", "facets"):
                ids = []
                for t in tok[1:]:
                    try:
                        ids.append(int(t))
                    except ValueError:
                        break
                faces.append(ids)
        except (ValueError, IndexError):
            raise SnapshotError(f"{name}: line {number}: cannot read {section} entry "
                                f"{raw.strip()[:60]!r}") from None
    if not vertices or not faces:
        raise SnapshotError(f"{name}: expected 'vertices' and 'faces' sections")
    ringr = params.get("ringr", 1.0)
    zring = params.get("zring", math.nan)
    order = sorted(vertices)
    index = {v: i for i, v in enumerate(order)}
    points = np.empty((len(order), 3))
    on_plate = np.zeros(len(order), bool)
    fixed = np.zeros(len(order), bool)
    for v in order:
        nums, ring, cons, fix = vertices[v]
        if ring:
            if not nums:
                raise SnapshotError(f"{name}: vertex {v}: expected the ring parameter p1")
            p1 = nums[0]
            z = zring if ring != "ring_bottom" else -zring
            points[index[v]] = (ringr * math.cos(p1), ringr * math.sin(p1), z)
        else:
            if len(nums) < 3:
                raise SnapshotError(f"{name}: vertex {v}: expected x y z")
            points[index[v]] = nums[:3]
        on_plate[index[v]] = "plate" in cons
        fixed[index[v]] = fix
    tri = np.empty((len(faces), 3), int)
    for k, loop in enumerate(faces):
        if len(loop) != 3:
            raise SnapshotError(f"{name}: face {k + 1}: expected 3 edges, got {len(loop)}")
        try:
            tails = [edges[e][0] if e > 0 else edges[-e][1] for e in loop]
            tri[k] = [index[t] for t in tails]
        except KeyError as err:
            raise SnapshotError(f"{name}: face {k + 1}: unknown edge or vertex {err}") from None
    return Snapshot(points=points, faces=tri, on_plate=on_plate, parameters=params,
                    constraints=tuple(vertices[v][2] for v in order),
                    boundary=tuple(vertices[v][1] for v in order), fixed=fixed,
                    vertex_ids=np.array(order, int))


def write_text(snap: Snapshot) -> str:
    """A minimal datafile holding ``snap``: parameters, vertices, edges, faces.

    Ring vertices (non-empty ``boundary``) are written by their angle ``p1``
    (``atan2(y, x)``); declarations of constraints and boundaries are not written,
    so the result is for :func:`read_text`, not for Evolver.
    """
    n = len(snap.points)
    cons = snap.constraints or tuple(frozenset({"plate"}) if p else frozenset()
                                     for p in snap.on_plate)
    ring = snap.boundary or ("",) * n
    fixed = snap.fixed if snap.fixed is not None else np.zeros(n, bool)
    lines = [f"PARAMETER {k} = {v!r}" for k, v in snap.parameters.items()]
    lines += ["", "vertices"]
    for i, p in enumerate(snap.points):
        words = []
        if ring[i]:
            coords = repr(math.atan2(p[1], p[0]))
            words += ["boundary", ring[i]]
        else:
            coords = " ".join(repr(float(c)) for c in p)
        if cons[i]:
            words += ["constraints", *sorted(cons[i])]
        if fixed[i]:
            words.append("fixed")
        lines.append(f"{i + 1}  {coords}  {' '.join(words)}".rstrip())
    edge_id: dict[tuple[int, int], int] = {}
    edge_lines, face_lines = [], []
    for k, f in enumerate(snap.faces):
        signed = []
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            if (b, a) in edge_id:
                signed.append(-edge_id[(b, a)])
                continue
            if (a, b) not in edge_id:
                edge_id[(a, b)] = len(edge_id) + 1
                edge_lines.append(f"{edge_id[(a, b)]}  {a + 1} {b + 1}")
            signed.append(edge_id[(a, b)])
        face_lines.append(f"{k + 1}  " + " ".join(map(str, signed)))
    return "\n".join(lines + ["", "edges", *edge_lines, "", "faces", *face_lines, ""]) + "\n"
