"""The Gauss linking integral of two closed polygons (orchestrate.physics.linking) against
links whose linking number is known: the Hopf link, two far-apart circles, and a curve on
the tube around the standard Möbius band's boundary (the SPB of the one-sided film links
the centre curve twice; wound twice more around the tube it links it not at all)."""

import math

import numpy as np
import pytest

from orchestrate.physics.linking import linking_number
from orchestrate.physics.space_curve import MobiusBoundary


def circle(n, centre=(0, 0, 0), axes=((1, 0, 0), (0, 1, 0))):
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    e1, e2 = (np.array(a, float) for a in axes)
    return np.array(centre, float) + np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2


@pytest.mark.parametrize("n", [5, 12, 200])
def test_the_hopf_link_links_once_whatever_the_polygons(n):
    """The closed form is exact for polygons: an integer to rounding (1e-12) even for
    pentagons; reversing one curve flips the sign; far apart, nothing."""
    a = circle(n)
    b = circle(n + 3, centre=(1, 0, 0), axes=((1, 0, 0), (0, 0, 1)))
    assert linking_number(a, b) == pytest.approx(-1.0, abs=1e-12)
    assert linking_number(a, b[::-1]) == pytest.approx(1.0, abs=1e-12)
    assert linking_number(b, a) == pytest.approx(-1.0, abs=1e-12)  # symmetric
    assert linking_number(a, b + [5, 0, 0]) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("turns, expected", [(0, -2), (1, -1), (2, 0), (-1, -3)])
def test_a_curve_on_the_mobius_tube_links_the_centre_curve_by_its_turns(turns, expected):
    """The SPB of the one-sided film lies on the tube near v = pi (the side facing the
    band): a push-off of the boundary along the band, which links it twice (-2 with this
    orientation); each turn of v around the tube along the loop adds one: two turns,
    and the curve no longer links the centre curve (a two-sided film's SPB)."""
    curve = MobiusBoundary(0.5)
    u = np.linspace(0, 4 * math.pi, 600, endpoint=False)
    c = curve.position(u)
    m, e2 = curve.frame(u)
    v = math.pi + turns * u / 2  # `turns` full turns over u in [0, 4 pi)
    spb = c + 0.05 * (np.cos(v)[:, None] * m + np.sin(v)[:, None] * e2)
    assert linking_number(c, spb) == pytest.approx(expected, abs=1e-9)
