"""The datafile of the one-sided (Möbius) film on the standard band's boundary:
``templates/mobius_tube.fe.j2`` with the boundary ``tube`` (two parameters: a wire of
finite thickness) or ``wire`` (one parameter: zero thickness), rendered with Jinja's
``StrictUndefined``. SPB vertices are written by their boundary parameters (``p1 p2``
or ``p1``) so that Evolver places them on the boundary exactly; coordinates with
Python's shortest exact float repr. Lengths in ``R``.
"""

from __future__ import annotations

import jinja2

from orchestrate.evolver.render import Row
from orchestrate.paths import TEMPLATES
from orchestrate.physics.mobius_mesh import MobiusMesh

TEMPLATE = "mobius_tube.fe.j2"


def boundary_name(tube_radius: float) -> str:
    """The datafile's boundary the SPB lies on: ``tube`` (w > 0) or ``wire`` (w = 0)."""
    return "tube" if tube_radius > 0 else "wire"


def mobius_rows(mm: MobiusMesh, tube_radius: float) -> dict[str, list[Row]]:
    """The ``vertices``, ``edges`` and ``faces`` rows (1-based ids)."""
    name = boundary_name(tube_radius)
    mesh = mm.mesh
    vertices = []
    for i, p in enumerate(mesh.points):
        if mm.on_spb[i]:
            par = mm.params[i] if tube_radius > 0 else mm.params[i, :1]
            vertices.append(Row(id=i + 1, position=" ".join(repr(float(x)) for x in par),
                                attributes=f"  boundary {name}" + ("  fixed" if mesh.fixed[i]
                                                                   else "")))
        else:
            vertices.append(Row(id=i + 1, position=" ".join(repr(float(c)) for c in p),
                                attributes="  fixed" if mesh.fixed[i] else ""))
    edges = [Row(id=k + 1, tail=int(a) + 1, head=int(b) + 1,
                 attributes=f"  boundary {name}" if mesh.edge_ring[k] else "")
             for k, (a, b) in enumerate(mesh.edges)]
    faces = [Row(id=f + 1, edges=" ".join(str(int(e)) for e in fe))
             for f, fe in enumerate(mesh.face_edges())]
    return {"vertices": vertices, "edges": edges, "faces": faces}


def render_mobius(mm: MobiusMesh, half_width: float, tube_radius: float,
                  name: str = "mobius_tube", source: str = "orchestrate.evolver.mobius_render",
                  start: str = "the ruled band", spb_held: bool = False) -> str:
    """The datafile text of the Möbius film ``mm`` on the band of half-width ``half_width``
    with a tube of radius ``tube_radius`` (0: the wire itself)."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             autoescape=False)
    tube = tube_radius > 0
    if spb_held:
        note = "held fixed where the start put it (a wire of that shape)"
    elif tube:
        note = "slides freely on the tube (static solve: the film meets it at Psi = pi/2)"
    else:
        note = "the wire itself (the film's boundary)"
    context = {"name": name, "source": source, "start": start, "spb_note": note,
               "tube": tube, "half_width": repr(float(half_width)),
               "tube_radius": repr(float(tube_radius)), "labels": [],
               "rings": [boundary_name(tube_radius)], **mobius_rows(mm, tube_radius)}
    return env.get_template(TEMPLATE).render(**context)
