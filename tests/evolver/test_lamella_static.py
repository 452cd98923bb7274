"""Static lamellae in the Hele-Shaw cell, relaxed by the real Evolver, against the exact
arc (orchestrate/physics/lamella.py; the solves are orchestrate/studies/lamella_static.py,
whose tables docs/lamella.md quotes)."""

import math

import numpy as np
import pytest

from orchestrate.evolver.hele_shaw_cell import CellFilm
from orchestrate.evolver.hele_shaw_render import PillarGeometry, render_hele_shaw
from orchestrate.physics.hele_shaw_mesh import flat_lamella, on_arc
from orchestrate.physics.lamella import QuarterArc
from orchestrate.physics.mesh import Mesh
from orchestrate.physics.pressure_contact import facet_volumes
from orchestrate.studies.lamella_static import (EDGES, held_pressure, held_volume,
                                                observed_orders)

DRAFT = EDGES[0]  # 4 rows of triangles over h/2


@pytest.mark.parametrize("pressure", [1.0, 3.0])
def test_the_held_lamella_under_pressure_is_the_arc(tmp_path, pressure):
    r = held_pressure(tmp_path, pressure, DRAFT)
    # measured at the draft edge 0.144 h: shape 3.3e-4 (P = 1) and 2.6e-3 (P = 3), area
    # 1.8e-4 and 4.1e-3, mean cos Psi 1.2e-4 and 4.1e-3; bounds about twice that (the
    # convergence test below shows these are the O(edge^2) mesh errors)
    scale = (pressure / 3.0) ** 2
    assert r["shape"] < 6e-3 * scale + 1e-3
    assert abs(r["area"]) < 8e-3 * scale + 5e-4
    # cos Psi at the SPB, from the gradient of A - p_E V, against c = P/4 = h p_E / 2 (the
    # unit conversion: the pressure was rendered as p_E = P/2)
    assert abs(r["cos_psi_mean"]) < 8e-3 * scale + 5e-4
    assert r["cos_psi_max"] < 0.01  # per vertex, the corners included
    assert r["p_evolver"] == pytest.approx(pressure / 2, rel=1e-14)


def test_held_lamella_error_is_second_order_in_the_edge(tmp_path):
    rows = [held_pressure(tmp_path, 1.0, e) for e in EDGES]
    for key in ("shape", "area", "cos_psi_mean"):
        orders = observed_orders(list(EDGES), [r[key] for r in rows])
        # measured 1.95-2.00 on these self-similar lattices
        assert all(1.8 < o < 2.2 for o in orders), (key, orders)
    # per vertex, cos Psi is first order at the mirror corners (their mirrored fan is
    # split by a vertex on the mirror): measured orders 1.08, 1.04
    orders = observed_orders(list(EDGES), [r["cos_psi_max"] for r in rows])
    assert all(0.8 < o < 1.4 for o in orders), orders
    # cos Psi from the area gradient alone (orchestrate/physics/contact.py) is biased by
    # the half fan's curvature force: -3.1e-2 at the draft edge, first order
    bias = [r["area_gradient_mean"] for r in rows]
    assert all(b < -100 * abs(r["cos_psi_mean"]) for b, r in zip(bias, rows))
    assert all(0.9 < o < 1.1 for o in observed_orders(list(EDGES), bias))


def test_the_unit_conversion_holds_for_another_gap(tmp_path):
    # The same cell twice as large: P = h Δp/γ = 2 h p_E renders p_E = P/4 at gap 2 (P/2
    # at gap 1), and the lamella must be the gap-1 one scaled by 2: the same cos Psi and
    # area over the flat film's, twice the shape error
    one = held_pressure(tmp_path, 2.0, DRAFT)
    two = held_pressure(tmp_path, 2.0, 2 * DRAFT, gap=2.0, width=4.0, spb_z=2.0)
    assert (one["p_evolver"], two["p_evolver"]) == (1.0, 0.5)
    assert two["vertices"] == one["vertices"]
    for key in ("cos_psi_mean", "cos_psi_max", "area"):
        assert two[key] == pytest.approx(one[key], rel=1e-6, abs=1e-12)
    assert two["shape"] == pytest.approx(2 * one["shape"], rel=1e-6)


@pytest.mark.parametrize("c", [0.25, 0.75])
def test_evolvers_pressure_for_a_prescribed_volume_is_the_arcs(tmp_path, c):
    rows = [held_volume(tmp_path, c, e) for e in EDGES]
    for r in rows:
        assert abs(r["volume"]) < 1e-12  # the prescribed volume is met
    errors = [r["pressure"] for r in rows]
    # the polyhedral film holds less gas than the smooth arc of its shape, so it bulges
    # more: measured 1.6e-2 (c = 1/4) and 5.1e-2 (c = 3/4) at the draft edge, 2nd order
    assert abs(errors[0]) < 0.025 * (1 + 3 * (c > 0.5))
    orders = observed_orders(list(EDGES), errors)
    assert all(1.8 < o < 2.2 for o in orders), orders


def _film(tmp_path, mesh, **kw):
    fe = tmp_path / "cell.fe"
    fe.write_text(render_hele_shaw(mesh, name="cell", source="test", width=2.0, **kw))
    return CellFilm(fe, mesh.labels, drive=bool({"pressure", "volume"} & set(kw)),
                    pillar=kw.get("pillar"))


def test_a_free_spb_with_no_pressure_meets_the_plate_at_right_angles(tmp_path):
    # from the bent arc of c = 1/2, no drive, the SPB free: gradient descent (the rigid
    # translation along z is a zero mode: Newton's Hessian is singular without a body)
    mesh = on_arc(flat_lamella(2.0, 1.0, DRAFT), QuarterArc(0.5, 1.0))
    with _film(tmp_path, mesh) as film:
        for _ in range(6):
            film.surface.relax_sweep("g", g_steps=50)
        m = film.surface.export()
        assert np.abs(film.contact(m, 0.0).cos_psi).max() < 1e-5  # measured 7e-8
        assert np.ptp(m.points[:, 2]) < 1e-5  # flat
        assert film.surface.area() == pytest.approx(0.5, abs=1e-10)


def test_a_free_spb_holding_a_volume_is_flat_at_zero_pressure(tmp_path):
    arc = QuarterArc(0.5, 1.0)
    mesh = on_arc(flat_lamella(2.0, 1.0, DRAFT), arc)
    with _film(tmp_path, mesh, volume=arc.volume) as film:
        # gradient descent: on a flat film the sliding of SPB vertices along the SPB is a
        # zero mode, and Newton stalled short of flat (p_E -3e-4) at this edge
        film.surface._run("init_gas")
        for _ in range(8):
            film.surface.relax_sweep("g", g_steps=50)
        m = film.surface.export()
        p_e = film.gas()[1]
        assert abs(p_e) < 1e-6  # measured 1e-8, cos Psi 7e-8, flat to 3e-8
        assert np.abs(film.contact(m, p_e).cos_psi).max() < 1e-6
        # flat where it holds the gas: z = V / ((W/2)(h/2))
        assert np.allclose(m.points[:, 2], arc.volume / 0.5, atol=1e-6)


def test_a_free_spb_under_pressure_has_no_equilibrium_the_film_translates(tmp_path):
    with _film(tmp_path, flat_lamella(2.0, 1.0, DRAFT), pressure=1.0) as film:
        film.surface.fix_plate(True)
        film.relax()
        film.surface.fix_plate(False)
        spb = []
        for _ in range(3):
            film.surface.relax_sweep("g", g_steps=40)
            m = film.surface.export()
            spb.append(m.points[m.on_constraint("plate"), 2].mean())
        moves = np.diff([1.0] + spb)
        # each batch of descent steps carries it downstream by a like amount (measured
        # 0.13, 0.086, 0.086 h per 40 steps): no rest in sight
        assert (moves > 0.02).all() and moves[-1] > 0.5 * moves[0]


def _pillar_sheet(phi, a=0.5, zp=3.0, edge=0.125):
    """A warped sheet from the pillar (at the angle phi from its upstream generator) to
    the mirror x = W/2, its left column on the constraint pillar."""
    m = flat_lamella(2.0, zp, edge, pillar=True)
    x1, z1 = a * math.sin(phi), zp - a * math.cos(phi)
    p = m.points.copy()
    s = p[:, 0] / 1.0
    p[:, 0] = x1 + s * (1.0 - x1)
    p[:, 2] = z1 + s * (zp - z1) + 0.1 * s * (1 - s) * np.sin(3 * p[:, 1])
    on = m.on.copy()
    on[:, m.labels.index("pillar")] = on[:, m.labels.index("mirror_x")]
    on[:, m.labels.index("mirror_x")] = False
    return Mesh(points=p, faces=m.faces, labels=m.labels, on=on, ring=m.ring,
                param=m.param, fixed=m.fixed), x1


@pytest.mark.parametrize("phi", [math.pi / 2, math.pi / 3, math.pi / 5])
def test_the_pillars_content_integral_closes_the_gas_volume(tmp_path, phi):
    from scipy.integrate import quad

    a, zp = 0.5, 3.0
    mesh, x1 = _pillar_sheet(phi, a, zp)
    with _film(tmp_path, mesh, volume=1.0, pillar=PillarGeometry(a, zp)) as film:
        volume = film.gas()[0]
    # the gas: under the sheet (its facets, normals -z) and, for 0 < x < x1, in front of
    # the pillar's upstream face z = zp - sqrt(a^2 - x^2), over the half gap
    under_sheet = -facet_volumes(mesh.points, mesh.faces).sum()
    before_pillar = 0.5 * quad(lambda x: zp - math.sqrt(a * a - x * x), 0.0, x1)[0]
    assert volume == pytest.approx(under_sheet + before_pillar, abs=1e-12)
    if phi == math.pi / 2:  # flat through the axis: the box minus a quarter disc
        assert before_pillar == pytest.approx(0.5 * (a * zp - math.pi * a * a / 4))


def test_the_film_does_not_enter_the_pillar(tmp_path):
    # the arc's front (P = 1) would pass the pillar's upstream face by 0.03 h; the
    # one-sided constraint outside_pillar holds it there (release_pillar before each
    # sweep, as on the plate: without it Newton ran away within four sweeps)
    a, arc = 0.5, QuarterArc(0.25, 1.0)
    zp = arc.front_z - 0.03 + a
    mesh = flat_lamella(2.0, 1.0, DRAFT, pillar=True)
    with _film(tmp_path, mesh, pressure=1.0, pillar=PillarGeometry(a, zp)) as film:
        film.surface.fix_plate(True)
        for _ in range(4):
            film.surface._run("release_pillar")
            film.surface.relax_sweep("hessian")
        p = film.surface.export().points
    inside = p[:, 0] ** 2 + (p[:, 2] - zp) ** 2 - a * a
    assert inside.min() > -1e-9
    assert (np.abs(inside) < 1e-8).sum() >= 2  # it rests on the pillar
    # the corner of the mirrors x = 0 and y = h/2 is the first to meet it, and rests there
    corner = np.flatnonzero((p[:, 0] == 0) & (p[:, 1] == 0.5))
    assert p[corner, 2] == pytest.approx(zp - a, abs=1e-8)
