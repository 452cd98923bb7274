"""The quarter lamella's mesh, the contact angle under pressure and the cell's datafile
(no Evolver): orchestrate/physics/hele_shaw_mesh.py, pressure_contact.py and
orchestrate/evolver/hele_shaw_render.py."""

import re

import numpy as np
import pytest

from orchestrate.evolver.hele_shaw_render import PillarGeometry, render_hele_shaw
from orchestrate.physics import contact, pressure_contact
from orchestrate.physics.hele_shaw_mesh import cell_labels, flat_lamella, on_arc
from orchestrate.physics.lamella import QuarterArc, evolver_pressure
from orchestrate.physics.mesh import cross
from orchestrate.physics.spb import spb_chains


@pytest.mark.parametrize("width,edge", [(2.0, 0.25), (3.0, 0.1), (1.0, 0.3)])
def test_the_flat_lamella_spans_the_quarter_cell(width, edge):
    m = flat_lamella(width, 1.5, edge)
    assert m.labels == ("plate", "midgap", "mirror_x", "mirror_w")
    assert m.area() == pytest.approx(width / 4.0, rel=1e-14)
    p = m.points
    assert (p[:, 2] == 1.5).all()
    for name, coord, value in (("plate", 1, 0.0), ("midgap", 1, 0.5), ("mirror_x", 0, 0.0),
                               ("mirror_w", 0, width / 2)):
        on = m.on_constraint(name)
        assert on.any() and np.allclose(p[on, coord], value, atol=1e-15)
        assert not np.isclose(p[~on, coord], value).any()
    # every facet's normal points upstream, into the gas
    n = cross(p[m.faces[:, 1]] - p[m.faces[:, 0]], p[m.faces[:, 2]] - p[m.faces[:, 0]])
    assert (n[:, 2] < 0).all()
    # near-equilateral triangles
    sides = np.linalg.norm(p[m.edges[:, 1]] - p[m.edges[:, 0]], axis=1)
    assert sides.max() < 1.6 * edge and sides.min() > 0.3 * edge


def test_the_spb_runs_along_minus_x_so_its_normal_points_downstream():
    m = flat_lamella(2.0, 1.0, 0.2)
    chains = spb_chains(m)
    assert len(chains) == 1
    ch = chains[0]
    assert {ch.mirror_start, ch.mirror_end} == {"mirror_x"} | {""}  # mirror_w is not a plane
    x = m.points[ch.vertices, 0]  # through the origin (see the module docstring)
    assert (np.diff(x) < 0).all() and x[0] == 1.0 and x[-1] == 0.0
    ca = contact.contact_angles(m, chains)[0]
    assert np.allclose(ca.normal, [0, 0, 1])  # N = e_y x T = +z
    assert np.allclose(ca.cos_psi, 0, atol=1e-15)  # the flat film meets the plate at 90 deg


def test_every_plate_vertex_has_the_same_fan_and_the_corners_half_of_a_mirrored_one():
    m = flat_lamella(2.0, 1.0, 0.125)
    p = m.points
    plate = np.flatnonzero(m.on_constraint("plate"))
    corners = plate[(p[plate, 0] == 0) | (p[plate, 0] == 1.0)]
    inner = np.setdiff1d(plate, corners)

    def fan(v):
        f = m.faces[(m.faces == v).any(axis=1)]
        return sorted(tuple(np.round(p[u, :2] - p[v, :2], 12)) for u in np.unique(f) if u != v)

    assert all(fan(v) == fan(inner[0]) for v in inner)
    for v in corners:  # the mirror image of the corner's fan, with it, is the inner fan
        half = fan(v)  # plus the vertex the mirror puts in the middle of a lattice edge
        whole = sorted(set(half) | {(-dx, dy) for dx, dy in half})
        assert set(fan(inner[0])) < set(whole) and len(whole) == len(fan(inner[0])) + 1


def test_on_arc_moves_vertices_along_z_onto_the_arc():
    arc = QuarterArc(0.6, 1.0, 1.0, 2.0)
    m = on_arc(flat_lamella(2.0, 1.0, 0.1), arc)
    flat = flat_lamella(2.0, 1.0, 0.1)
    assert (m.points[:, :2] == flat.points[:, :2]).all()
    assert np.abs(arc.distance(m.points)).max() < 1e-14
    assert m.points[m.on_constraint("plate"), 2] == pytest.approx(1.0)


def test_volume_gradient_is_the_derivative_of_the_volume_at_closed_fans():
    # an octahedron: every fan is closed, the swept volume is the gradient of ∫ z dx dy
    rng = np.random.default_rng(1)
    pts = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                   float) + rng.normal(0, 0.1, (6, 3)) + np.array([0.3, -0.2, 2.0])
    faces = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                      [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    g = pressure_contact.volume_gradient(pts, faces)
    d = 1e-6
    for i in range(6):
        for k in range(3):
            q = pts.copy()
            q[i, k] += d
            up = pressure_contact.facet_volumes(q, faces).sum()
            q[i, k] -= 2 * d
            down = pressure_contact.facet_volumes(q, faces).sum()
            assert g[i, k] == pytest.approx((up - down) / (2 * d), abs=1e-9)


def test_volume_gradient_of_a_border_vertex_is_free_of_the_origin_of_z():
    m = on_arc(flat_lamella(2.0, 1.0, 0.25), QuarterArc(0.5, 1.0))
    shifted = m.points + np.array([0.0, 0.0, 7.0])
    a = pressure_contact.volume_gradient(m.points, m.faces)
    b = pressure_contact.volume_gradient(shifted, m.faces)
    assert np.allclose(a, b, atol=1e-14)


@pytest.mark.parametrize("pressure", [1.0, 3.0])
def test_cos_psi_under_pressure_on_the_exact_arc(pressure):
    # Vertices placed on the exact arc: the energy gradient A - pV gives cos Psi = P/4 to
    # third order (measured 8e-6 at edge 1/8 for P = 1, 3.5e-4 for P = 3); the area
    # gradient alone carries the curvature force of the SPB's half fan, a first-order bias
    # (measured -0.025 and -0.071 at edge 1/8, halving with the edge).
    errors = {}
    for edge in (0.125, 0.0625):
        arc = QuarterArc(pressure / 4, 1.0)
        m = on_arc(flat_lamella(2.0, 1.0, edge), arc)
        chains = spb_chains(m)
        energy = pressure_contact.contact_angles(m, chains, evolver_pressure(pressure))[0]
        area_only = contact.contact_angles(m, chains)[0]
        errors[edge] = (np.abs(energy.cos_psi - arc.cos_psi).max(),
                        np.abs(area_only.cos_psi - arc.cos_psi).max())
    for edge, (e_energy, e_area) in errors.items():
        assert e_energy < 1e-3 * pressure ** 2 * (edge / 0.125) ** 2
        assert e_area > 20 * e_energy
    assert errors[0.0625][1] / errors[0.125][1] == pytest.approx(0.5, abs=0.1)  # first order


def test_energy_forces_without_pressure_are_the_area_forces():
    m = on_arc(flat_lamella(2.0, 1.0, 0.2), QuarterArc(0.4, 1.0))
    chains = spb_chains(m)
    a = contact.contact_angles(m, chains)[0]
    b = pressure_contact.contact_angles(m, chains, 0.0)[0]
    assert np.allclose(a.cos_psi, b.cos_psi, atol=1e-15)


def _render(mesh, **kw):
    return render_hele_shaw(mesh, name="cell", source="test", width=2.0, **kw)


def test_without_a_drive_the_datafile_has_no_body_and_without_a_pillar_no_pillar():
    text = _render(flat_lamella(2.0, 1.0, 0.25))
    assert "bodies" not in text and "gas_state" not in text and "content" not in text
    assert not re.search(r"constraint (outside_)?pillar|pillarr|pillarz", text)
    assert "constraint plate" in text and "constraint midgap" in text
    assert re.search(r"PARAMETER halfwidth = 1.0\b", text)


def test_a_pressure_drive_is_the_body_at_p_evolver():
    mesh = flat_lamella(2.0, 1.0, 0.1)
    text = _render(mesh, pressure=1.5)
    body = text.split("bodies")[1].split("read")[0]
    ids = [int(t) for t in re.findall(r"-?\d+", body.split("//")[1].split("pressure")[0])
           if t.startswith("-")]
    assert sorted(ids) == [-(k + 1) for k in reversed(range(len(mesh.faces)))]
    assert "pressure 0.75" in body  # p_E = P / (2h)
    assert all(len(line) < 200 for line in text.splitlines())


def test_a_flux_drive_prescribes_the_volume():
    text = _render(flat_lamella(2.0, 1.0, 0.25), volume=0.5)
    assert "volume 0.5" in text.split("bodies")[1] and "set_gas_volume" in text


def test_a_pillar_brings_its_constraints_and_with_a_drive_its_content():
    mesh = flat_lamella(2.0, 1.0, 0.25, pillar=True)
    assert mesh.labels == cell_labels(True)
    text = _render(mesh, pressure=1.0, pillar=PillarGeometry(0.5, 3.0))
    assert "constraint pillar" in text and "constraint outside_pillar nonnegative" in text
    assert "content:" in text and "PARAMETER pillarz = 3.0" in text
    assert "content:" not in _render(mesh, pillar=PillarGeometry(0.5, 3.0))


def test_bad_combinations_are_refused():
    with pytest.raises(ValueError, match="not both"):
        _render(flat_lamella(2.0, 1.0, 0.25), pressure=1.0, volume=0.5)
    with pytest.raises(ValueError, match="pillar"):
        _render(flat_lamella(2.0, 1.0, 0.25), pillar=PillarGeometry(0.5, 3.0))
    with pytest.raises(ValueError, match="blows through"):
        _render(flat_lamella(2.0, 1.0, 0.25), pressure=4.0)
