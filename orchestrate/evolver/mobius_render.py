"""The datafile of the one-sided (Möbius) film on the boundary of a band:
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


def _comment(text: str) -> str:
    """``text`` safe inside a ``//`` comment line (no newline ends the comment early)."""
    return "".join(c if c.isprintable() else "?" for c in text)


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
                  half_twists: int = 1, name: str = "mobius_tube",
                  source: str = "orchestrate.evolver.mobius_render",
                  start: str = "the ruled band", spb_note: str = "") -> str:
    """The datafile text of the Möbius film ``mm`` on the band of half-width
    ``half_width`` with ``half_twists`` half-twists and a tube of radius ``tube_radius``
    (0: the wire itself); ``spb_note`` says in the header what holds the SPB."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             autoescape=False)
    tube = tube_radius > 0
    note = spb_note or ("held fixed by the orchestrator while the film relaxes (fix_spb); "
                        "a free SPB is moved by it on the tube" if tube
                        else "the wire itself (the film's fixed boundary)")
    context = {"name": _comment(name), "source": _comment(source), "start": _comment(start),
               "spb_note": _comment(note), "tube": tube, "half_width": repr(float(half_width)),
               "tube_radius": repr(float(tube_radius)), "half_twists": int(half_twists),
               "labels": [], "rings": [boundary_name(tube_radius)],
               **mobius_rows(mm, tube_radius)}
    return env.get_template(TEMPLATE).render(**context)
