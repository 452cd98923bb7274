"""The one-sided (Möbius) film on the standard band's boundary, solved by the Möbius
system (``geometry.kind = "mobius"``), and the reduced area Hessian it is judged by: the
Hessian's boundary term against the exact film between tori, against Evolver's own on
the held film, the limit w -> 0 of the tube, the continuation in the band's half-width."""

import math

import numpy as np
import pytest

from orchestrate.__main__ import main
from orchestrate.evolver.render import render_scene
from orchestrate.evolver.session import Session
from orchestrate.files import read_json
from orchestrate.physics.area_hessian import WallVertices, reduced_hessian
from orchestrate.physics.space_curve import MobiusBoundary
from orchestrate.physics.tube import lowest_eigenvalue, tube_catenoid
from orchestrate.physics.tube_mesh import tube_catenoid_mesh
from orchestrate.run.film import Film
from orchestrate.scene import scene_from_dict
from orchestrate.studies.mobius_static import continuation, mobius_scene, solve

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def test_committed_scene_runs_end_to_end(tmp_path):
    """``python -m orchestrate run runs/mobius_static.toml``: the free SPB meets the tube
    at right angles (Newton on the SPB to 1e-8) and lies on it; the same film with its
    SPB held is stiffer than with it free (the held problem is the free one restricted
    to a subspace); the reduced Hessian agrees with Evolver's own on the held film to
    2% at edge 0.1 (their normals' weighting differs, next tests); the SPB and the film
    are written."""
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "runs" / "mobius_static.toml"), "--out", str(out),
                 "--quiet"]) == 0
    s = read_json(out / "summary.json")
    assert s["status"] == "ok" and s["kind"] == "mobius" and s["cos_psi_max"] < 1e-8
    assert s["spb_gap_max"] < 1e-12
    assert s["eigenvalues_held"][0] > s["eigenvalues_free"][0] == s["lowest_eigenvalue"] > 0
    assert s["evolver_eigenvalue_held"] == pytest.approx(s["eigenvalues_held"][0], rel=0.02)
    lines = (out / "spb_loop.csv").read_text().splitlines()
    assert lines[0] == "U,v,x,y,z,cos_psi" and len(lines) == s["spb_vertices"] + 1
    assert (out / "mobius_film.dmp").stat().st_size > 0


def test_python_hessian_carries_the_tube_curvature_term(tmp_path):
    """On the film between two tori relaxed by the catenoid system: the reduced
    Hessian's lowest eigenvalue with the SPB free converges at second order to the
    exact second variation's (with its Robin term 1/w; measured errors 2.3e-2, 5.7e-3);
    held, the SPB is a Dirichlet boundary and the film is stiffer."""
    d, w = 0.6, 0.1
    shape = tube_catenoid(d, w)
    scene = scene_from_dict({"geometry": {"half_separation": d}, "rings": {"tube_radius": w},
                             "symmetry": {"mirrors": ["x", "y", "z"]},
                             "relax": {"tolerance": 1e-10, "max_iterations": 40}},
                            tmp_path / "tubes.toml")
    errors = []
    for counts in ((8, 10), (16, 20)):
        fe = tmp_path / "tubes.fe"
        fe.write_text(render_scene(scene, tube_catenoid_mesh(shape, frozenset("xyz"),
                                                             counts=counts), d, "exact"))
        session = Session(fe, scene.domain.labels, None, wall=scene.wall)
        try:
            film = Film(scene, session)
            film.relax(force_check=True, min_sweeps=2)
            m, (c,) = film.mesh, film.contacts
        finally:
            session.close()
        free = reduced_hessian(m, [WallVertices(scene.wall, c.chain.vertices, c.normal)],
                               np.zeros(len(m.points), bool))
        held = reduced_hessian(m, [], m.on_constraint(scene.wall.label))
        errors.append(free.lowest(1)[0] - lowest_eigenvalue(shape))
        assert held.lowest(1)[0] > free.lowest(1)[0] + 1.0
    assert abs(errors[1]) < 1e-2
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_held_film_python_and_evolver_eigenvalues_agree_as_the_mesh_refines():
    """The wire's film (its boundary fixed): the reduced Hessian (area-weighted normal
    lines) and Evolver's (hessian_normal_one, linear metric) differ by their normals'
    weighting, O(h^2): 1.2% at edge 0.1, 0.3% at 0.05."""
    gaps = []
    for edge in (0.1, 0.05):
        r = solve(mobius_scene(0.5, 0.0, edge))
        assert r["converged"] and r["eigenvalues_held"][0] > 0
        assert r["cos_psi_max"] is None and "eigenvalues_free" not in r
        gaps.append(abs(r["eigenvalues_held"][0] / r["evolver_eigenvalue_held"] - 1))
    assert gaps[0] < 0.02 and gaps[1] < gaps[0] / 3


def test_free_spb_on_a_thin_tube_tends_to_the_wire_film():
    """b = 0.5, edge 0.1 (the same mesh at every w). Free on the tube the film meets it
    at right angles; as w -> 0 its lowest eigenvalue tends to the wire film's (within
    the mesh's 1e-3) and its area falls short of the wire film's by w times the curve's
    length L (the boundary moved in by w along the film's conormal), plus O(w^2)
    (measured -2.5 w^2). Held where the start put it (v = pi, a band narrower by w) the
    film is another one, stiffer and larger than the free one."""
    curve = MobiusBoundary(0.5)
    t = np.linspace(0, 4 * math.pi, 20001)
    length = float(np.trapezoid(np.linalg.norm(curve.velocity(t), axis=1), t))
    wire = solve(mobius_scene(0.5, 0.0, 0.1))
    for w in (0.04, 0.02):
        free = solve(mobius_scene(0.5, w, 0.1, counts=(63, 10)))
        held = solve(mobius_scene(0.5, w, 0.1, "held", counts=(63, 10)))
        assert free["converged"] and free["cos_psi_max"] < 1e-8
        assert free["spb_gap_max"] < 1e-12 and free["vertices"] == wire["vertices"]
        assert abs((wire["area"] - free["area"]) / w - length) < 4 * w
        assert free["eigenvalues_free"][0] == pytest.approx(wire["eigenvalues_held"][0], rel=1e-3)
        assert held["lowest_eigenvalue"] == held["eigenvalues_held"][0]
        assert held["eigenvalues_held"][0] > free["eigenvalues_free"][0]
        assert held["area"] > free["area"]  # the free SPB has found the smaller area


def test_continuation_follows_the_film_as_the_band_widens():
    """Each film starts from the one before: converged at every step, area growing with
    b, the lowest eigenvalue falling from b = 0.5 to 0.7 (measured 7.49, 4.13, 1.72)."""
    rows = continuation([0.5, 0.6, 0.7], 0.0, 0.1)
    assert [r["converged"] for r in rows] == [True, True, True]
    areas = [r["area"] for r in rows]
    lams = [r["eigenvalues_held"][0] for r in rows]
    assert areas == sorted(areas) and lams == sorted(lams, reverse=True)
    assert lams[-1] > 0


def test_held_on_the_tube_is_the_wire_film_of_the_narrower_band():
    """Held where the start puts it (v = pi, the tube's side facing the band) the SPB is
    C - w m, the boundary of the band of half-width b - w: the film is the wire's film of
    that band on the same mesh, to the relaxation's tolerance (so the held family loses
    stability w further out in b than the wire's)."""
    held = solve(mobius_scene(0.55, 0.05, 0.1, "held"))
    wire = solve(mobius_scene(0.5, 0.0, 0.1))
    assert held["vertices"] == wire["vertices"]
    assert held["area"] == pytest.approx(wire["area"], rel=1e-9)
    assert held["eigenvalues_held"][0] == pytest.approx(wire["eigenvalues_held"][0], rel=1e-6)


def test_a_band_with_three_half_twists_has_a_one_sided_film_too():
    """Its boundary is a trefoil knot (b = 0.3, edge 0.1): the film relaxes, its free SPB
    meets the tube at right angles, it is stable (free below held, both positive)."""
    scene = scene_from_dict({"geometry": {"kind": "mobius"}, "mesh": {"edge": 0.1},
                             "mobius": {"half_width": 0.3, "tube_radius": 0.05,
                                        "half_twists": 3},
                             "relax": {"tolerance": 1e-10, "max_iterations": 40}}, "k3.toml")
    r = solve(scene)
    assert r["converged"] and r["cos_psi_max"] < 1e-8 and r["spb_gap_max"] < 1e-12
    assert 0 < r["eigenvalues_free"][0] < r["eigenvalues_held"][0]
