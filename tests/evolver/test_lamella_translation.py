"""The quasi-static translating lamella stepped by the prototype
(orchestrate/studies/lamella_proto.py) in the real Evolver, against the exact law:
speed law.speed(P/4) under a pressure, pressure 4 V^n under a flux."""

from fractions import Fraction

import numpy as np
import pytest

from analysis.kernel.friction import PowerLaw
from orchestrate.physics.lamella import area_norm, flux_steps
from orchestrate.studies.lamella_proto import (EDGES, carry_rigidly, flux_run, pressure_run,
                                               translate)
from orchestrate.studies.lamella_static import observed_orders
from orchestrate.physics.hele_shaw_mesh import flat_lamella

DRAFT = EDGES[0]
EXPONENTS = [Fraction(1, 2), Fraction(2, 3), Fraction(1)]


@pytest.mark.parametrize("n", EXPONENTS)
def test_under_a_pressure_the_lamella_runs_at_v0_c_to_the_1_over_n(tmp_path, n):
    track, exact = pressure_run(tmp_path, n, DRAFT, pressure=1.0, travel=2.0)
    speed = track.speed()
    # at the draft edge (0.144 h) the speed is within 0.16 % (n = 1/2), 0.12 % (2/3),
    # 0.08 % (1) of (P/4)^(1/n), second order in the edge (docs/lamella.md); the
    # acceptance bound is 1 %, here 0.5 %
    assert np.abs(speed[1:] / exact - 1).max() < 5e-3
    # it travelled 2 h, 14 edges, the mesh carried along: still the arc, the SPB straight
    assert track.spb_z[-1] - track.spb_z[0] > 1.98
    assert max(track.spb_spread) < 1e-3  # measured 2.8e-4: the corners' lag
    assert track.area_norm[-1] == pytest.approx(area_norm(0.25), rel=5e-4)


@pytest.mark.parametrize("n", EXPONENTS)
def test_under_a_flux_the_pressure_settles_at_4_v_to_the_n(tmp_path, n):
    track, exact = flux_run(tmp_path, n, DRAFT, flux=0.2, duration=4.0)
    # the settled pressure: within 0.20 % (n = 1/2), 0.13 % (2/3), 0.06 % (1) of 4 V^n
    # at the draft edge, second order; bound 0.5 %
    assert track.pressure[-1] == pytest.approx(exact, rel=5e-3)
    # the gas moves the lamella at V exactly once it has settled (its projected area is
    # the cross-section's): measured to 3e-8
    assert track.speed()[-1] == pytest.approx(0.2, rel=1e-6)
    assert track.area_norm[-1] == pytest.approx(area_norm(exact / 4), rel=1e-3)
    # along the way it follows the stepped exact lamella (the same explicit Euler steps
    # on the exact arc), to the mesh's error in the volume a given bulge holds (1.6e-2
    # at c = 1/4 in the static test): measured at most 0.8 % of 4 V^n
    z, p = flux_steps(0.2, PowerLaw(n), track.t[1], len(track.t) - 1, start=1.0)
    assert np.abs(np.array(track.pressure) - p).max() < 0.015 * exact
    assert np.abs(np.array(track.spb_z) - z).max() < 0.01


def test_the_rigid_carry_moves_each_vertex_with_the_nearest_spb_vertex():
    mesh = flat_lamella(2.0, 1.0, 0.25)
    spb = np.flatnonzero(mesh.on_constraint("plate"))
    move = np.linspace(0.1, 0.2, len(spb))
    dz = carry_rigidly(mesh, spb, move)
    assert (dz[spb] == move).all()
    for i in range(len(mesh.points)):
        nearest = spb[np.argmin(np.abs(mesh.points[spb, 0] - mesh.points[i, 0]))]
        assert dz[i] == move[list(spb).index(nearest)] or \
            abs(mesh.points[i, 0] - mesh.points[nearest, 0]) == pytest.approx(0.125)  # a tie


def test_too_long_a_step_lets_the_spb_zigzag_grow(tmp_path):
    # the stiff mode of explicit Euler on the SPB (lamella_proto.COURANT): at 1.5 edge /
    # (dv/dc) the relaxation broke within ten steps (measured); the prototype uses 0.4
    law = PowerLaw(Fraction(2, 3))
    slope = float(law.slope(np.array([0.25]))[0])
    with pytest.raises(RuntimeError, match="did not settle"):
        translate(tmp_path, "pressure", 1.0, law, DRAFT, 1.5 * DRAFT / slope, 20)


@pytest.mark.physics
def test_speed_and_pressure_converge_at_second_order(tmp_path):
    # the table of docs/lamella.md (python -m orchestrate.studies.lamella_proto):
    # measured orders 1.99-2.00 for every n and drive
    for n in EXPONENTS:
        runs = [pressure_run(tmp_path, n, e) for e in EDGES]
        errors = [np.mean(tr.speed()[-5:]) / v - 1 for tr, v in runs]
        assert all(1.8 < o < 2.2 for o in observed_orders(list(EDGES), errors))
        runs = [flux_run(tmp_path, n, e) for e in EDGES]
        errors = [tr.pressure[-1] / p - 1 for tr, p in runs]
        assert all(1.8 < o < 2.2 for o in observed_orders(list(EDGES), errors))
