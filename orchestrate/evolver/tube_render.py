"""The datafile of the film between two rings of wire of finite thickness (tori):
``templates/tube_catenoid.fe.j2``, rendered with ``StrictUndefined`` through
:func:`orchestrate.evolver.render.render_datafile` (so every value the template and its
partials name must be given here).

The film's SPBs slide freely on the tori (a static solve: no friction); the mesh is
:func:`orchestrate.physics.tube_mesh.tube_catenoid_mesh` or one read back from Evolver.
Lengths in ``R``.
"""

from __future__ import annotations

from typing import Any

from orchestrate.evolver.render import render_datafile
from orchestrate.physics.mesh import Mesh

TEMPLATE = "tube_catenoid.fe.j2"

_FRACTION = {0: "all", 1: "one half", 2: "one quarter", 3: "one eighth"}


def _comment(text: str) -> str:
    """``text`` safe inside a ``//`` comment line (no newline ends the comment early)."""
    return "".join(c if c.isprintable() else "?" for c in text)


def tube_context(mesh: Mesh, half_separation: float, tube_radius: float,
                 mirrors: frozenset[str], name: str, source: str, start: str) -> dict[str, Any]:
    """Template values: the tubes' centre circles at ``z = +-half_separation`` with wire
    radius ``tube_radius`` (R), the film stored within the mirror planes ``mirrors``."""
    if not 0 < tube_radius < half_separation:
        raise ValueError(f"tube radius {tube_radius!r} must be in (0, half_separation = "
                         f"{half_separation!r}): the wires would touch")
    mirrors_sorted = sorted(mirrors)
    return {"name": _comment(name), "source": _comment(source), "start": _comment(start),
            "mirrors": mirrors_sorted, "fraction": _FRACTION[len(mirrors_sorted)],
            "spb_note": "slides freely on the wire's surface (static solve: the film meets it "
                        "at Psi = pi/2)",
            "ring_radius": 1.0, "zring": repr(float(half_separation)),
            "tube_radius": repr(float(tube_radius)),
            "labels": list(mesh.labels), "rings": []}


def render_tube_catenoid(mesh: Mesh, half_separation: float, tube_radius: float,
                         mirrors: frozenset[str], name: str = "tube_catenoid",
                         source: str = "orchestrate.evolver.tube_render",
                         start: str = "the exact free film") -> str:
    """The datafile text of the film ``mesh`` between tubes of radius ``tube_radius`` whose
    centre circles lie at ``z = +-half_separation`` (R)."""
    context = tube_context(mesh, half_separation, tube_radius, frozenset(mirrors), name,
                           source, start)
    return render_datafile(TEMPLATE, context, mesh)
