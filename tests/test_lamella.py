"""The exact translating lamella (orchestrate/physics/lamella.py) against independent
computations: the circle through the contact lines built here from its centre and radius,
differentiated and integrated numerically."""

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import quad

from orchestrate.physics import lamella as L
from analysis.kernel.friction import PowerLaw, SumLaw

PRESSURES = [0.1, 1.0, 2.0, 3.0, 3.9]


def circle_profile(pressure, gap, spb_z):
    """z(y) of the circle of radius 2h/P (Laplace: Δp = 2γ/r, P = hΔp/γ) through
    (0, spb_z) and (h, spb_z), bulging downstream: built from its centre, not from the
    module's formulas."""
    r = 2.0 * gap / pressure
    zc = spb_z - math.sqrt(r * r - gap * gap / 4.0)
    return lambda y: zc + math.sqrt(r * r - (y - gap / 2.0) ** 2), r


@pytest.mark.parametrize("pressure", PRESSURES)
@pytest.mark.parametrize("gap", [1.0, 2.5])
def test_the_arc_meets_the_plate_at_cos_psi_p_over_4(pressure, gap):
    z, r = circle_profile(pressure, gap, 1.0)
    dy = 1e-6 * gap
    slope = (z(dy) - z(0.0)) / dy  # dz/dy where the film leaves the plate
    # the film's direction (dy, dz) against the plate's in-plane normal +z
    cos_psi = slope / math.hypot(1.0, slope)
    assert cos_psi == pytest.approx(L.contact_cosine(pressure), abs=1e-5)  # O(dy) forward difference
    assert cos_psi == pytest.approx(gap / (2.0 * r), abs=1e-5)
    assert L.arc_radius(pressure, gap) == pytest.approx(r, rel=1e-15)


@pytest.mark.parametrize("pressure", PRESSURES)
def test_the_module_profile_is_that_circle_and_its_curvature_is_laplaces(pressure):
    z, r = circle_profile(pressure, 1.0, 0.7)
    arc = L.QuarterArc(L.contact_cosine(pressure), 0.7)
    y = np.linspace(0.0, 1.0, 41)
    assert np.allclose(arc.profile(y), [z(v) for v in y], atol=1e-14, rtol=0)
    assert np.abs(arc.distance(np.stack([0 * y, y, arc.profile(y)], 1))).max() < 1e-14
    # curvature z''/(1 + z'^2)^(3/2) by central differences at mid-gap and near the plate
    for y0 in (0.5, 0.05):
        d = 1e-4
        z1 = (z(y0 + d) - z(y0 - d)) / (2 * d)
        z2 = (z(y0 + d) - 2 * z(y0) + z(y0 - d)) / d ** 2
        kappa = -z2 / (1 + z1 * z1) ** 1.5
        # 1/r = Δp/(2γ) = P/(2h); tolerance: the O(d^2) difference error and rounding ~1e-8/d^2
        assert kappa == pytest.approx(pressure / 2.0, rel=2e-4)


@pytest.mark.parametrize("pressure", PRESSURES)
def test_the_arcs_length_over_the_gap_is_arcsin_c_over_c(pressure):
    z, _ = circle_profile(pressure, 1.0, 0.0)
    c = L.contact_cosine(pressure)
    # the length of the arc as a curve parametrised by its angle from the centre: no
    # singular slope at the plates even near c = 1
    r = 2.0 / pressure
    theta = math.asin(c)
    length = quad(lambda t: r, -theta, theta)[0]
    # and as the integral of sqrt(1 + z'^2) dy, with z' by central differences
    dz = lambda y: (z(y + 1e-6) - z(y - 1e-6)) / 2e-6
    length_y = quad(lambda y: math.sqrt(1 + dz(y) ** 2), 1e-6, 1 - 1e-6, limit=200)[0]
    assert L.area_norm(c) == pytest.approx(length, rel=1e-12)
    assert L.area_norm(c) == pytest.approx(length_y, rel=1e-5)  # the difference quotients' error
    arc = L.QuarterArc(c, 0.0, gap=1.0, width=3.0)
    assert arc.area == pytest.approx(1.5 * 0.5 * length, rel=1e-12)


def test_area_norm_is_one_for_a_flat_lamella_and_pi_over_2_at_blow_through():
    assert L.area_norm(0.0) == 1.0
    assert L.area_norm(1e-6) == pytest.approx(1.0, abs=1e-12)
    assert L.area_norm(1.0) == pytest.approx(math.pi / 2)  # the semicircle over its diameter
    assert np.allclose(L.area_norm(np.array([0.0, 0.5])), [1.0, math.asin(0.5) / 0.5])


@pytest.mark.parametrize("c", [1e-4, 0.01, 0.3, 0.7, 0.99])
@pytest.mark.parametrize("gap", [1.0, 0.4])
def test_half_segment_and_volume_against_quadrature(c, gap):
    arc = L.QuarterArc(c, 2.0, gap=gap, width=1.5)
    S = quad(lambda y: arc.profile(np.array([y]))[0] - 2.0, 0.0, gap / 2.0,
             epsabs=1e-16, epsrel=1e-13)[0]
    assert L.half_segment(c, gap) == pytest.approx(S, rel=1e-9)
    assert arc.volume == pytest.approx(0.75 * (gap / 2.0 * 2.0 + S), rel=1e-12)
    # the front leads the contact line by the sagitta
    assert arc.front_z - 2.0 == pytest.approx(arc.profile(np.array([gap / 2]))[0] - 2.0,
                                              rel=1e-12)
    d = 1e-6
    fd = (L.half_segment(c + d, gap) - L.half_segment(c - d, gap)) / (2 * d)
    assert L.half_segment_slope(c, gap) == pytest.approx(fd, rel=1e-6)


def test_the_semicircle_fills_the_gap_at_blow_through():
    arc = L.QuarterArc(1.0 - 1e-12, 0.0)
    assert arc.sagitta == pytest.approx(0.5, abs=1e-6)
    assert L.half_segment(1.0) == pytest.approx(math.pi / 16)  # a quarter disc of radius 1/2


@pytest.mark.parametrize("c", [0.0, 0.2, 0.6, 0.95])
def test_an_arc_is_recovered_from_its_volume(c):
    arc = L.QuarterArc(c, 1.3, gap=1.0, width=2.0)
    back = L.QuarterArc.from_volume(arc.volume, 1.3, 1.0, 2.0)
    assert back.cos_psi == pytest.approx(c, abs=1e-12)


def test_no_arc_holds_less_gas_than_the_flat_lamella_or_more_than_the_semicircle():
    flat = L.QuarterArc(0.0, 1.0).volume
    with pytest.raises(ValueError, match="no arc"):
        L.QuarterArc.from_volume(flat - 1e-3, 1.0)
    with pytest.raises(ValueError, match="no arc"):
        L.QuarterArc.from_volume(flat + L.half_segment(1.0) + 1e-3, 1.0)


@pytest.mark.parametrize("n", [Fraction(1, 2), Fraction(2, 3), Fraction(1)])
def test_speed_and_flux_pressure_of_a_power_law(n):
    law = PowerLaw(n)
    for p in PRESSURES:
        assert L.speed(p, law) == pytest.approx((p / 4) ** (1 / float(n)), rel=1e-14)
    for v in (0.05, 0.2, 0.9):
        assert L.flux_pressure(v, law) == pytest.approx(4 * v ** float(n), rel=1e-14)
        assert L.speed(L.flux_pressure(v, law), law) == pytest.approx(v, rel=1e-12)


def test_flux_pressure_of_a_sum_law_inverts_its_speed():
    law = SumLaw((0.94, 6.82), (Fraction(1, 3), Fraction(2, 3)))
    for v in (0.01, 0.2, 0.8):
        p = L.flux_pressure(v, law)
        assert 0 < p < 4
        assert L.speed(p, law) == pytest.approx(v, rel=1e-10)


@pytest.mark.parametrize("bad", [4.0, 4.5, -0.1, math.inf, math.nan])
def test_no_lamella_at_or_above_blow_through(bad):
    with pytest.raises(ValueError, match="blows through|0 <= P < 4"):
        L.check_pressure(bad)
    with pytest.raises(ValueError):
        L.speed(bad, PowerLaw(Fraction(2, 3)))


@pytest.mark.parametrize("bad", [1.0, 1.5, -0.2])
def test_a_flux_at_or_above_v0_needs_blow_through(bad):
    with pytest.raises(ValueError, match="P = 4|0 <= V < 1"):
        L.flux_pressure(bad, PowerLaw(Fraction(2, 3)))


@pytest.mark.parametrize("gap", [1.0, 2.0, 0.5])
def test_evolver_pressure_is_delta_p_over_two_gamma(gap):
    # tension 1 stands for 2 gamma: p_E = Δp/(2γ) = P/(2h), and the arc's radius 1/p_E
    for p in PRESSURES:
        pe = L.evolver_pressure(p, gap)
        assert L.pressure_from_evolver(pe, gap) == pytest.approx(p, rel=1e-15)
        assert 1.0 / pe == pytest.approx(L.arc_radius(p, gap), rel=1e-15)


def test_flux_volume_rate_is_a_quarter_of_q():
    # Q = V h W through the whole period's cross-section; a quarter of it is stored
    assert L.flux_volume_rate(0.2, width=3.0, gap=2.0) == pytest.approx(0.2 * 2.0 * 3.0 / 4)


@pytest.mark.parametrize("n", [Fraction(1, 2), Fraction(2, 3), Fraction(1)])
def test_the_stepped_flux_lamella_settles_at_4_v_to_the_n(n):
    law, v = PowerLaw(n), 0.2
    dt = 0.01
    z, p = L.flux_steps(v, law, dt, 600, start=1.0)
    assert p[0] == 0.0 and z[0] == 1.0
    assert p[-1] == pytest.approx(4 * v ** float(n), rel=1e-9)
    assert (z[-1] - z[-2]) / dt == pytest.approx(v, rel=1e-8)  # it moves with the flux
    # the approach is exponential at the linearised rate: the ratio of successive
    # distances to the limit, late in the run, is 1 - rate dt (explicit Euler) to O(dt^2)
    rate = L.flux_relaxation_rate(v, law)
    gap = np.abs(p - p[-1])
    k = np.flatnonzero(gap < 1e-3 * p[-1])[0]
    assert gap[k + 1] / gap[k] == pytest.approx(1 - rate * dt, abs=2e-3 * rate * dt + 1e-4)
