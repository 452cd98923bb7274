"""Render Evolver datafiles from the Jinja templates in ``templates/``.

Templates render with ``StrictUndefined``: a missing value is an error, never an
empty string. The mesh sections come from a :class:`orchestrate.physics.mesh.Mesh`;
coordinates are written with Python's shortest exact float repr, so a checkpoint
written this way reloads bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from orchestrate.paths import TEMPLATES
from analysis.kernel.friction import PowerLaw
from orchestrate.physics.mesh import RINGS, Mesh
from orchestrate.scene import Scene, template_name


@dataclass(frozen=True)
class Row:
    """One line of a datafile's mesh section."""

    id: int
    position: str = ""
    attributes: str = ""
    tail: int = 0
    head: int = 0
    edges: str = ""


def _environment(directory: Path) -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(directory)),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              autoescape=False)


def mesh_rows(mesh: Mesh) -> dict[str, list[Row]]:
    """The ``vertices``, ``edges`` and ``faces`` rows of ``mesh`` (1-based ids)."""
    def tags(on_row: np.ndarray, ring: int, fixed: bool, edge: bool = False) -> str:
        attrs = []
        if ring:
            attrs.append(f"boundary {RINGS[ring]}")
        # Evolver refuses constraints on a ring vertex: its position is its parameter.
        names = [] if ring and not edge else [mesh.labels[k] for k in np.flatnonzero(on_row)]
        if names:
            attrs.append("constraints " + " ".join(names))
        if fixed:
            attrs.append("fixed")
        return ("  " + " ".join(attrs)) if attrs else ""

    vertices = []
    for i, p in enumerate(mesh.points):
        position = repr(float(mesh.param[i])) if mesh.ring[i] else \
            " ".join(repr(float(c)) for c in p)
        vertices.append(Row(id=i + 1, position=position,
                            attributes=tags(mesh.on[i], int(mesh.ring[i]), bool(mesh.fixed[i]))))
    edges = [Row(id=k + 1, tail=int(a) + 1, head=int(b) + 1,
                 attributes=tags(mesh.edge_on[k], int(mesh.edge_ring[k]), False, edge=True))
             for k, (a, b) in enumerate(mesh.edges)]
    faces = [Row(id=f + 1, edges=" ".join(str(int(e)) for e in fe))
             for f, fe in enumerate(mesh.face_edges())]
    return {"vertices": vertices, "edges": edges, "faces": faces}


def render_datafile(template: str, context: dict[str, Any], mesh: Mesh,
                    directory: Path = TEMPLATES) -> str:
    """Render ``directory/template`` with ``context`` plus the mesh rows of ``mesh``."""
    env = _environment(directory)
    try:
        tpl = env.get_template(template)
    except jinja2.TemplateNotFound:
        raise FileNotFoundError(f"template not found: {directory / template}") from None
    try:
        return tpl.render(**context, **mesh_rows(mesh))
    except jinja2.UndefinedError as exc:
        raise ValueError(f"{directory / template}: {exc.message}") from None


def datafile_context(scene: Scene, mesh: Mesh, zring: float, start: str) -> dict[str, Any]:
    """Template values for ``scene``'s film with rings at ``z = +-zring`` (in R)."""
    mirrors = sorted(scene.symmetry.mirrors)
    fraction = {0: "all", 1: "one half", 2: "one quarter", 3: "one eighth"}[len(mirrors)]
    tubes = scene.rings is not None and scene.rings.thick  # the rings are tubes: no wire
    rings = [] if tubes else ["ring_top"] if "z" in mirrors or scene.rod is not None \
        else ["ring_top", "ring_bottom"]
    if scene.friction is not None:
        law = scene.friction.law
        rule = (f"v = v0 cos(Psi)^(1/n), n = {law.exponent}" if isinstance(law, PowerLaw) else
                f"f/gamma = {law.label} = 2 cos(Psi), Ca = eta v/gamma")
        spb = (f"moves by the friction law {rule}; "
               "the orchestrator fixes its vertices while the film relaxes")
    elif scene.rod is not None:
        spb = "held fixed (static solve)"
    elif tubes:
        spb = ("slides freely on the wire's surface (static solve: the film meets it at "
               "Psi = pi/2)")
    elif scene.frame is not None:
        spb = "the frame's contour, a fixed wire (static solve: the film meets it at Psi < pi/2)"
    else:
        spb = "free to slide on the plate (static solve: the film meets it at Psi = pi/2)"
    return {"name": _comment(scene.name), "source": _comment(f"scene {scene.path}"),
            "mirrors": mirrors, "fraction": fraction, "spb_note": spb, "start": _comment(start),
            "ring_radius": 1.0, "zring": repr(float(zring)),
            "thickness": repr(float(scene.plate.thickness)) if scene.plate else "0",
            "labels": list(mesh.labels), "rings": rings, "other_walls": [],
            "rod_radius": repr(float(scene.rod.radius)) if scene.rod else "0",
            "rod_offset": repr(float(scene.rod.offset)) if scene.rod else "0",
            "tube_radius": repr(float(scene.rings.tube_radius)) if tubes else "0"}


def _comment(text: str) -> str:
    """``text`` safe inside a ``//`` comment line: a newline in a file name must not end
    the comment and leave the rest to Evolver as a command."""
    return "".join(c if c.isprintable() else "?" for c in text)


def render_scene(scene: Scene, mesh: Mesh, zring: float, start: str) -> str:
    """The datafile text of ``scene``'s film ``mesh`` with rings at ``z = +-zring`` (R);
    ``start`` says in the header what state the film is in."""
    context = datafile_context(scene, mesh, zring, start)
    return render_datafile(template_name(scene), context, mesh)
