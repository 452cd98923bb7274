"""The [rings] section (orchestrate.scene.rings): its key through the house's generic
section reader, and the hostile combinations the catenoid kind refuses
(orchestrate.scene.kinds: tubes touching, beyond the fold, a plate through the wire, a
geometry without two rings, the mirrors one tube needs, friction)."""

import pytest

from orchestrate.physics.catenoid import D_CRITICAL
from orchestrate.physics.tube import fold
from orchestrate.scene.fields import SceneError
from orchestrate.scene.load import _build, scene_from_dict
from orchestrate.scene.rings import Rings, max_half_separation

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


def scene(w, d=0.6, **sections):
    """A scene table of the film between tubes of radius ``w`` at tube centres z = +-d,
    one eighth stored, validated (sections given replace or add to it)."""
    data = {"geometry": {"half_separation": d}, "rings": {"tube_radius": w},
            "symmetry": {"mirrors": ["x", "y", "z"]}, **sections}
    return scene_from_dict(data, PATH)


@pytest.mark.parametrize("w, d, sections, key, words", [
    (0.3, 0.3, {}, "rings.tube_radius", "tubes touch"),
    (0.4, 0.35, {}, "rings.tube_radius", "tubes touch"),
    (0.1, 0.6, {"plate": {"thickness": 0.008}, "symmetry": {"mirrors": ["x", "z"]}},
     "plate", "pass through"),
    (0.1, 0.6, {"geometry": {"kind": "ring_rod"}, "rod": {}, "symmetry": {"mirrors": []}},
     "rings.tube_radius", "catenoid"),
    (0.1, 0.667, {}, "geometry.half_separation", "fold"),
    (0.0, 0.665, {}, "geometry.half_separation", "fold"),
    (0.1, 0.6, {"symmetry": {"mirrors": ["x", "y"]}}, "symmetry.mirrors", '"z"'),
    (0.1, 0.6, {"symmetry": {"mirrors": ["z"]}}, "symmetry.mirrors", '"x" or "y"'),
    (0.1, 0.6, {"friction": {"exponent": "2/3"}}, "friction", "static"),
])
def test_hostile_combinations(w, d, sections, key, words):
    with pytest.raises(SceneError) as err:
        data = {"geometry": {"half_separation": d}}
        data["geometry"].update(sections.pop("geometry", {}))
        scene(w, **{**data, **sections})
    assert err.value.key == key and words in str(err.value), str(err.value)


def test_allowed_combinations():
    scene(0.0, d=0.6, plate={"thickness": 0.008}, symmetry={"mirrors": ["x", "z"]})
    s = scene(0.1, d=0.6)
    assert s.wall.label == "tube_top" and s.domain.labels[0] == "tube_top"
    assert s.wall.height == 0.6 and s.wall.tube_radius == 0.1
    assert scene(0.0).wall is None  # a wire of zero thickness: no wall
    # beyond the rings' d_c but below the tubes' fold: a film exists
    d = 0.5 * (D_CRITICAL + fold(0.1).half_separation)
    assert D_CRITICAL < d < max_half_separation(0.1)
    scene(0.1, d=d)
    assert max_half_separation(0.0) == pytest.approx(D_CRITICAL, abs=1e-12)
