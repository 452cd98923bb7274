"""The Martini-glass angle on synthetic contour sequences with known answers."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest

from analysis import martini
from analysis.load import load_run


def bent_contours(theta0: float, kappas, cubic: float = 0.0, length: float = 0.8,
                  spacing: float = 0.01) -> pd.DataFrame:
    """Frames k = 0, 1, ...: from the ring foot (zeta, z) = (1, 0.6) a line at angle
    ``theta0`` (deg, from the z axis) bent by ``kappa_k u^2 + cubic u^3`` sideways,
    ``u`` the distance along the line; in the long format of ``spb.csv``."""
    th = math.radians(theta0)
    along = np.array([-math.sin(th), -math.cos(th)])   # into the film
    side = np.array([math.cos(th), -math.sin(th)])
    u = np.arange(0.0, length + 1e-12, spacing)
    rows = []
    for k, kappa in enumerate(kappas):
        p = np.array([1.0, 0.6]) + u[:, None] * along + (kappa * u ** 2 + cubic * u ** 3)[:, None] * side
        for zeta, z in p:
            rows.append((10 * k, 0.01 * k, 0, z, zeta, 0.0))
    return pd.DataFrame(rows, columns=["step", "tau", "chain", "z", "zeta", "cos_psi"])


def test_line_fit_of_a_line():
    zeta = np.linspace(1, 0.5, 7)
    z = 0.6 - (1 - zeta) / math.tan(math.radians(62))
    theta, std = martini.line_fit(z, zeta)
    assert theta == pytest.approx(62.0) and std == pytest.approx(0.0, abs=1e-12)
    assert martini.line_fit(np.full(4, 0.3), np.linspace(1, 0, 4))[0] == pytest.approx(90.0)
    assert martini.line_fit(np.linspace(0.6, 0, 4), np.full(4, 0.5))[0] == pytest.approx(0.0)


def test_a_cone_in_the_sequence_gives_its_angle_with_zero_spread():
    """Contours bending through straight: the straight one (a cone at 58 deg) is found,
    with zero error bar, whatever the window."""
    kappas = np.linspace(-0.4, 0.4, 41)          # frame 20 is the straight cone
    spb = bent_contours(58.0, kappas)
    for near_ring in (0.1, 0.3, 0.6):
        with warnings.catch_warnings():
            warnings.simplefilter("error", martini.MartiniWarning)
            r = martini.martini_angle(spb, near_ring=near_ring)
        assert r.step == 200 and r.clear
        assert r.theta_star_deg == pytest.approx(58.0, abs=1e-9)
        assert r.err_deg == 0.0 and r.std_min == pytest.approx(0.0, abs=1e-12)


def test_only_cones_is_flagged_flat_but_answers():
    spb = bent_contours(47.0, [0.0] * 6)
    with pytest.warns(martini.MartiniWarning, match="flat"):
        r = martini.martini_angle(spb)
    assert not r.clear
    assert r.theta_star_deg == pytest.approx(47.0) and r.err_deg == pytest.approx(0.0, abs=1e-9)


def test_minimum_at_the_last_frame_is_flagged():
    spb = bent_contours(60.0, np.linspace(0.5, 0.05, 10))
    with pytest.warns(martini.MartiniWarning, match="last frame"):
        r = martini.martini_angle(spb)
    assert not r.clear and r.step == 90


def test_error_bar_is_the_spread_over_the_band():
    """Two frames equally straight (kappa = +-k) and one nearly so: all in the band;
    err = max |theta - theta*| over them."""
    spb = bent_contours(55.0, [-0.5, -0.3, -0.1, 0.1, 0.104, 0.3, 0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error", martini.MartiniWarning)
        r = martini.martini_angle(spb, near_ring=0.3)
    band = r.band_frames
    assert set(band["step"]) == {20, 30, 40}
    assert r.err_deg == pytest.approx((band["theta_deg"] - r.theta_star_deg).abs().max())
    assert r.err_deg > 0


def test_tau_range_and_empty_window():
    spb = bent_contours(55.0, np.linspace(-0.4, 0.4, 9))
    with pytest.warns(martini.MartiniWarning, match="last frame"):
        r = martini.martini_angle(spb, tau_range=(0.0, 0.02))    # frames 0..2 only
    assert r.step == 20 and not r.clear
    with pytest.raises(ValueError, match="points within arc length"):
        martini.martini_angle(spb, near_ring=0.02)


def test_theta_star_moves_with_the_window():
    """Without a cubic term the straight frame, hence theta*, is the same for every
    window. With one (``c u^3``), the straightest frame over a window of length W has
    ``kappa ~ -1.5 c W`` and its fitted line is tilted by ``~ -0.6 c W^2`` (Legendre
    projection of u^3 on [0, W]): theta* moves away from theta0 as W^2."""
    kappas = np.linspace(-0.5, 0.5, 201)
    windows = [0.1, 0.2, 0.3, 0.4, 0.5]
    plain = [martini.martini_angle(bent_contours(58.0, kappas), near_ring=w).theta_star_deg
             for w in windows]
    np.testing.assert_allclose(plain, 58.0, atol=1e-9)
    c = 0.6
    spb = bent_contours(58.0, kappas, cubic=c)
    shifted = np.array([martini.martini_angle(spb, near_ring=w).theta_star_deg for w in windows])
    predicted = 58.0 + np.degrees(0.6 * c * np.array(windows) ** 2)
    assert np.all(np.diff(shifted) > 0)                    # monotone in the window
    # Agreement within 15 % (+0.05 deg): the estimate ignores the discrete points, the
    # orthogonal fit and the difference between arc length and u.
    np.testing.assert_allclose(shifted - 58.0, predicted - 58.0, rtol=0.15, atol=0.05)


def test_window_dependence_on_the_sample_run(sample_run):
    """On the prototype run theta* sits after the pinch and changes by less than a
    degree over windows 0.25-0.6 R (4 to 9 contour points); documented, not tuned."""
    run = load_run(sample_run)
    res = {w: martini.martini_angle(run.spb, near_ring=w) for w in (0.25, 0.3, 0.4, 0.5, 0.6)}
    thetas = np.array([r.theta_star_deg for r in res.values()])
    assert np.ptp(thetas) < 1.0
    assert all(r.tau > 0 and r.clear for r in res.values())
    assert 45.0 < res[martini.NEAR_RING].theta_star_deg < 90.0
