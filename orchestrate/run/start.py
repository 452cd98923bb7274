"""The datafile a run starts from: rendered by the scene's system, or the user's
hand-edited ``.fe``; its geometry adopted as the truth; errors blamed on the right file.

A hand-edited datafile defines its own geometry (its ``PARAMETER``s): the run takes
those values instead of the scene's keys, records which (``meta.json``, ``summary.json``)
and applies them again on resume. Which PARAMETERs define a system's geometry, and
which scene keys they stand for, is the system's (``System.datafile_parameters``).
Lengths in ``R``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrate.evolver.driver import EvolverError
from orchestrate.evolver.surface import Surface
from orchestrate.files import write_atomic
from orchestrate.scene import Scene

if TYPE_CHECKING:
    from orchestrate.run.system import System

log = logging.getLogger(__name__)


def write_film_datafile(system: "System", path: Path) -> str:
    """Write the datafile a run starts from: the scene's hand-edited ``.fe`` or the
    system's rendered one. Returns its text."""
    scene = system.scene
    text = scene.datafile.read_text(encoding="utf-8") if scene.datafile else \
        system.initial_datafile()
    write_atomic(path, text)
    return text


@contextlib.contextmanager
def blame_hand_edited(scene: Scene, film: Path) -> Iterator[None]:
    """Re-raise Evolver's load errors against the user's hand-edited ``.fe`` (the file
    they can fix) instead of its copy ``film`` in the run directory."""
    try:
        yield
    except EvolverError as exc:
        if scene.datafile is None:
            raise
        first = str(exc).splitlines()[0].replace(str(film), f"{scene.datafile} (run as {film.name})")
        raise EvolverError(first, tail=exc.tail, datafile=scene.datafile) from None


class DatafileError(ValueError):
    """A datafile that the scene cannot run (one line, naming the file and what is wrong)."""


def read_geometry(surface: Surface, keys: dict[str, str]) -> dict[str, float]:
    """The geometry PARAMETERs ``keys`` names that the loaded datafile defines, read
    back from Evolver."""
    values = {}
    for name in keys:
        if surface.scalar(f'is_defined("{name}")') == 1:
            values[name] = surface.scalar(name)
    return values


#: What each geometry PARAMETER may be, and why (the scene key's own range).
PARAMETER_RANGES = {"thick": ((0.0, 0.5), "a plate thickness in [0, 0.5) R"),
                    "zring": ((0.0, 10.0), "a ring half-separation in (0, 10) R"),
                    "tuber": ((0.0, 1.0), "a wire (tube) radius in (0, 1) R")}


def adopt_datafile(scene: Scene, values: dict[str, float], text: str, source: str,
                   keys: dict[str, str]) -> tuple[Scene, dict[str, Any]]:
    """The scene the run uses with a datafile whose PARAMETERs are ``values``: the
    datafile is the truth for the geometry it defines (``keys``: PARAMETER -> the scene
    key it stands for, "" for ``ringr``), so those replace the scene's keys. Returns
    (that scene, the record for meta.json and summary.json: source, sha256, the values
    used, the scene keys overridden)."""
    where = scene.datafile or source
    if abs(values.get("ringr", 1.0) - 1.0) > 1e-12:
        raise DatafileError(f"{where}: PARAMETER ringr = {values['ringr']:g}: expected 1 "
                            "(lengths are in units of the ring radius; change "
                            "geometry.ring_radius in the scene instead)")
    used, overridden = scene, {}
    for name, key in keys.items():
        if not key:
            continue
        section, field = key.split(".")
        table = getattr(scene, section)
        if table is None:
            continue  # the scene does not declare what the PARAMETER stands for
        if name not in values:
            if section == "plate":
                raise DatafileError(f"{where}: no PARAMETER {name}, but the scene has a "
                                    "[plate] (its face y = thick/2 carries the SPB)")
            continue
        was = getattr(table, field)
        if values[name] == was:
            continue
        (lo, hi), expect = PARAMETER_RANGES.get(name, ((-1e300, 1e300), "a number"))
        if not (lo <= values[name] < hi and (name == "thick" or values[name] > lo)):
            raise DatafileError(f"{where}: PARAMETER {name} = {values[name]:g}: expected "
                                f"{expect}")
        overridden[key] = [was, values[name]]
        used = dataclasses.replace(used, **{section: dataclasses.replace(
            getattr(used, section), **{field: values[name]})})
    record = {"source": str(where), "sha256": hashlib.sha256(text.encode()).hexdigest(),
              "parameters": values, "overridden": overridden}
    for key, (was, now) in overridden.items():
        log.warning("%s overrides %s = %r with %r (the datafile is the truth for the "
                    "geometry it defines)", where, key, was, now)
    return used, record


def apply_overrides(scene: Scene, overridden: dict[str, list[float]]) -> Scene:
    """``scene`` with the datafile's recorded overrides (on resume, from meta.json)."""
    for key, (_, value) in overridden.items():
        section, field = key.split(".")
        table = getattr(scene, section, None)
        if table is not None and hasattr(table, field):
            scene = dataclasses.replace(scene, **{section: dataclasses.replace(
                table, **{field: float(value)})})
    return scene


def resumed_scene(scene: Scene, meta_path: Path) -> tuple[Scene, dict[str, Any]]:
    """On resume: ``scene`` with the overrides its datafile made when the run started,
    and that record (both from ``meta.json``; none for a run from before records)."""
    try:
        record = dict(json.loads(meta_path.read_text(encoding="utf-8")).get("datafile") or {})
    except (OSError, ValueError, AttributeError, TypeError):
        record = {}
    return apply_overrides(scene, record.get("overridden", {})), record
