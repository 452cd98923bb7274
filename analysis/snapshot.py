"""Read a film mesh from an Evolver datafile or dump (``.fe`` / ``.dmp``).

``read(path)`` opens the file and hands it to :func:`read_text`. Only what the
figures need is read: ``PARAMETER`` values, the ``vertices``, ``edges`` and ``faces``
sections (a ring vertex given by its parameter ``p1`` is placed on the ring
``(ringr cos p1, ringr sin p1, +-zring)``), and which vertices lie on the plate.
Lengths in ``R``, in the lab frame of the datafile.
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
    """A film mesh: ``points`` (N,3), ``faces`` (F,3) vertex indices, ``on_plate`` (N,)."""

    points: np.ndarray
    faces: np.ndarray
    on_plate: np.ndarray
    parameters: dict[str, float]
    path: Path | None = None


_SECTION = re.compile(r"^\s*(vertices|edges|faces|facets|bodies|read)\b", re.IGNORECASE)
_PARAM = re.compile(r"^\s*PARAMETER\s+(\w+)\s*=\s*([-+0-9.eE]+)", re.IGNORECASE)


def read(path: Path | str) -> Snapshot:
    path = Path(path)
    with open(path, encoding="utf-8", errors="replace") as fh:
        snap = read_text(fh.read(), name=str(path))
    snap.path = path
    return snap


def _strip_comment(line: str) -> str:
    line = re.sub(r"/\*.*?\*/", " ", line)
    return line.split("//", 1)[0].strip()


def read_text(text: str, name: str = "<text>") -> Snapshot:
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
                words = tok[1 + len(nums):]
                ring = ""
                if "boundary" in words:
                    ring = words[words.index("boundary") + 1]
                on_plate = "plate" in words
                vertices[vid] = (nums, ring, on_plate)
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
    for v in order:
        nums, ring, plate = vertices[v]
        if ring:
            p1 = nums[0]
            z = zring if ring != "ring_bottom" else -zring
            points[index[v]] = (ringr * math.cos(p1), ringr * math.sin(p1), z)
        else:
            if len(nums) < 3:
                raise SnapshotError(f"{name}: vertex {v}: expected x y z")
            points[index[v]] = nums[:3]
        on_plate[index[v]] = plate
    tri = np.empty((len(faces), 3), int)
    for k, loop in enumerate(faces):
        if len(loop) != 3:
            raise SnapshotError(f"{name}: face {k + 1}: expected 3 edges, got {len(loop)}")
        tails = [edges[e][0] if e > 0 else edges[-e][1] for e in loop]
        tri[k] = [index[t] for t in tails]
    return Snapshot(points=points, faces=tri, on_plate=on_plate, parameters=params)
