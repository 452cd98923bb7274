"""The systems: one module per ``geometry.kind``, found through a registry.

Each module defines a :class:`orchestrate.run.system.System` subclass and registers
it with :func:`register` under its ``kind`` and whether it is ``dynamic`` (stepped by
the engine) or static (solved once):

==================  =======  =================================================  =========================
``geometry.kind``   dynamic  what                                               module
==================  =======  =================================================  =========================
``catenoid``        no       a film between two rings (a plate: hemicatenoid;    :mod:`.catenoid`
                             tubes: rings of wire of finite thickness),
                             relaxed, with its stability
``catenoid``        yes      the hemicatenoid's collapse, its pinch and cuts     :mod:`.hemicatenoid`
``ring_rod``        yes      an SPB climbing a rod inside a ring                 :mod:`.ring_rod`
``ring_rod``        no       the ring-and-rod film with its SPB held             :mod:`.ring_rod`
``frame``           no       a film on a fixed frame (Fig 5)                     :mod:`.frame`
``hele_shaw``       yes      a lamella pushed through a Hele-Shaw cell, past a   :mod:`.hele_shaw`
                             pillar (its events: :mod:`.pillar`)
``mobius``          no       the one-sided film on a band's boundary, its SPB    :mod:`.mobius`
                             on a tube around it (free or held), with stability
==================  =======  =================================================  =========================

Adding a system is one module here (registered, and imported below), its scene
section (:mod:`orchestrate.scene`) and its tests; nothing else changes.
"""

from __future__ import annotations

from orchestrate.run.system import System
from orchestrate.scene import Scene, SceneError

#: (geometry.kind, dynamic) -> the system's class
SYSTEMS: dict[tuple[str, bool], type[System]] = {}


def register(cls: type[System]) -> type[System]:
    """Class decorator: make ``cls`` the system of its ``(kind, dynamic)``."""
    key = (cls.kind, cls.dynamic)
    if key in SYSTEMS:
        raise ValueError(f"two systems for geometry.kind = {cls.kind!r} "
                         f"({'dynamic' if cls.dynamic else 'static'}): "
                         f"{SYSTEMS[key].__name__} and {cls.__name__}")
    SYSTEMS[key] = cls
    return cls


def system_for(scene: Scene) -> System:
    """The system that runs ``scene``."""
    cls = SYSTEMS.get((scene.geometry.kind, scene.dynamic))
    if cls is None:
        raise SceneError(scene.path, "friction" if scene.dynamic else "geometry.kind",
                         f"a scene a system runs: geometry.kind = {scene.geometry.kind!r} "
                         f"has no {'dynamic' if scene.dynamic else 'static'} system")
    return cls(scene)


def initial_datafile(scene: Scene) -> str:
    """The rendered datafile of the scene's initial film (what ``render`` writes)."""
    return system_for(scene).initial_datafile()


# the systems register themselves on import
from orchestrate.systems import catenoid, frame, hele_shaw, hemicatenoid, mobius, ring_rod  # noqa: E402,F401
