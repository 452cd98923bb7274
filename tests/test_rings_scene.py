"""The [rings] section (orchestrate.scene.rings): its key through the house's generic
section reader, and the hostile combinations (tubes touching, tube as thick as the
ring, beyond the fold, a plate or a rod through the wire, a geometry without rings)."""

import pytest

from orchestrate.physics.catenoid import D_CRITICAL
from orchestrate.physics.tube import fold
from orchestrate.scene.fields import SceneError
from orchestrate.scene.load import _build
from orchestrate.scene.rings import Rings, check_rings, max_half_separation

PATH = "runs/tube.toml"


def read(table):
    return _build(Rings, table, PATH, "rings")


def test_key_reads_and_defaults_to_a_wire_of_zero_thickness():
    assert read({}).tube_radius == 0.0 and not read({}).thick
    assert read({"tube_radius": 0.05}).tube_radius == 0.05
    assert read({"tube_radius": 0}).tube_radius == 0.0  # an integer is a number


@pytest.mark.parametrize("table, key", [
    ({"tube_radius": 1.0}, "rings.tube_radius"),  # w >= R: the tube fills the ring
    ({"tube_radius": 1.5}, "rings.tube_radius"),
    ({"tube_radius": -0.1}, "rings.tube_radius"),
    ({"tube_radius": float("nan")}, "rings.tube_radius"),
    ({"tube_radius": "0.1"}, "rings.tube_radius"),
    ({"tube_radius": True}, "rings.tube_radius"),
    ({"tube_raduis": 0.1}, "rings.tube_raduis"),  # a typo
])
def test_bad_values_name_the_file_and_the_key(table, key):
    with pytest.raises(SceneError) as err:
        read(table)
    assert err.value.key == key and str(err.value).startswith(PATH)


def combination(w, d=0.6, kind="catenoid", plate=False, rod=False):
    check_rings(Rings(w), PATH, kind, d, plate, rod)


@pytest.mark.parametrize("kwargs, key, words", [
    ({"w": 0.3, "d": 0.3}, "rings.tube_radius", "tubes touch"),
    ({"w": 0.4, "d": 0.35}, "rings.tube_radius", "tubes touch"),
    ({"w": 0.1, "plate": True}, "plate", "pass through"),
    ({"w": 0.1, "rod": True}, "rod", "no [rod]"),
    ({"w": 0.1, "kind": "frame"}, "rings.tube_radius", "catenoid"),
    ({"w": 0.1, "d": 0.667}, "geometry.half_separation", "fold"),
])
def test_hostile_combinations(kwargs, key, words):
    with pytest.raises(SceneError) as err:
        combination(**kwargs)
    assert err.value.key == key and words in str(err.value)


def test_allowed_combinations():
    combination(0.0, d=0.6, plate=True)  # zero thickness: today's rings, plate allowed
    combination(0.1, d=0.6)
    # beyond the rings' d_c but below the tubes' fold: a film exists
    d = 0.5 * (D_CRITICAL + fold(0.1).half_separation)
    assert D_CRITICAL < d < max_half_separation(0.1)
    combination(0.1, d=d)
    assert max_half_separation(0.0) == pytest.approx(D_CRITICAL, abs=1e-12)
