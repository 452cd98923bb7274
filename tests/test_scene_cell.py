"""The Hele-Shaw cell's scene sections (orchestrate/scene/cell.py): every key's range and
the facts between sections, as the generic reader of orchestrate/scene/load.py builds
them (the lead wires them into load_scene with the lamella system)."""

from pathlib import Path

import pytest

from orchestrate.scene.cell import Cell, Drive, Pillar, check_cell
from orchestrate.scene.fields import SceneError
from orchestrate.scene.load import _build

PATH = Path("runs/lamella.toml")


def build(cell=None, drive=None, pillar=None, friction=True):
    sections = [(_build(cls, table, PATH, name) if table is not None else None)
                for cls, table, name in ((Cell, cell, "cell"), (Drive, drive, "drive"),
                                         (Pillar, pillar, "pillar"))]
    check_cell(PATH, *sections, friction)
    return sections


def refused(key, match="", **sections):
    with pytest.raises(SceneError) as err:
        build(**sections)
    msg = str(err.value)
    assert msg.startswith(f"{PATH}: {key}: expected"), msg
    assert "\n" not in msg  # one line
    assert match in msg, msg
    return msg


def test_the_committed_scenes_sections_are_accepted():
    cell, drive, _ = build(cell={"width": 2.0, "start": 1.0}, drive={"pressure": 1.0})
    assert (cell.gap, cell.width, cell.start) == (1.0, 2.0, 1.0)
    assert (drive.kind, drive.pressure, drive.speed) == ("pressure", 1.0, 0.0)
    _, drive, pillar = build(cell={}, drive={"kind": "flux", "speed": 0.2},
                             pillar={"radius": 0.5, "position": 3.0})
    assert (drive.kind, drive.speed, pillar.radius, pillar.position) == ("flux", 0.2, 0.5, 3.0)
    assert build(cell={}) [1:] == [None, None]  # a lamella at rest: no drive, no pillar


@pytest.mark.parametrize("pressure", [4, 4.0, 4.5, 0, -1.0])
def test_pressure_at_or_above_4_blows_the_lamella_through(pressure):
    msg = refused("drive.pressure", "blows through", cell={}, drive={"pressure": pressure})
    assert "(0, 4)" in msg


@pytest.mark.parametrize("speed", [0, 1, 1.0, 1.5, -0.1])
def test_flux_speed_outside_0_1(speed):
    refused("drive.speed", "(0, 1)", cell={}, drive={"kind": "flux", "speed": speed})


@pytest.mark.parametrize("key,value,expect", [
    ("width", 0.0, "(0, 100]"), ("width", 101.0, "(0, 100]"), ("gap", 0.0, "[1e-9, 1e9]"),
    ("start", float("inf"), "finite"), ("width", "2", "(0, 100]"), ("depth", 1.0, "unknown key")])
def test_cell_keys(key, value, expect):
    refused(f"cell.{key}", expect, cell={key: value})


def test_drive_kind_and_its_value():
    refused("drive.kind", '"pressure"', cell={}, drive={"kind": "suction"})
    refused("drive.pressure", "needs it", cell={}, drive={"kind": "pressure"})
    refused("drive.speed", "needs it", cell={}, drive={"kind": "flux"})
    refused("drive.speed", "no speed", cell={}, drive={"pressure": 1.0, "speed": 0.2})
    refused("drive.pressure", "no pressure", cell={},
            drive={"kind": "flux", "speed": 0.2, "pressure": 1.0})


def test_a_drive_without_a_film_to_push():
    refused("[drive]", "nothing to act on", drive={"pressure": 1.0})
    refused("[pillar]", "nothing to act on", pillar={})


def test_a_drive_without_a_friction_law():
    refused("[friction]", "no equilibrium", cell={}, drive={"pressure": 1.0}, friction=False)


def test_a_pillar_without_a_drive():
    refused("[pillar]", "never reaches it", cell={}, pillar={"radius": 0.5, "position": 3.0})


@pytest.mark.parametrize("radius", [1.0, 1.5])
def test_a_pillar_as_wide_as_the_period_closes_the_channel(radius):
    refused("pillar.radius", "closes the channel", cell={"width": 2.0},
            drive={"pressure": 1.0}, pillar={"radius": radius, "position": 5.0})
    refused("pillar.radius", "a positive number", cell={}, drive={"pressure": 1.0},
            pillar={"radius": 0.0})


def test_a_pillar_overlapping_the_starting_lamella():
    # flat start (flux): the pillar's upstream face must be downstream of z = start
    refused("pillar.position", "overlap", cell={"start": 1.0},
            drive={"kind": "flux", "speed": 0.2}, pillar={"radius": 0.5, "position": 1.4})
    build(cell={"start": 1.0}, drive={"kind": "flux", "speed": 0.2},
          pillar={"radius": 0.5, "position": 1.51})
    # pressure 3: the relaxed start is the arc, whose front leads by the sagitta
    # h c / (2 (1 + sqrt(1 - c^2))) = 0.2268 h at c = 3/4
    msg = refused("pillar.position", "front", cell={"start": 1.0}, drive={"pressure": 3.0},
                  pillar={"radius": 0.5, "position": 1.7})
    assert "1.22" in msg
    build(cell={"start": 1.0}, drive={"pressure": 3.0}, pillar={"radius": 0.5, "position": 1.73})


def test_a_flux_too_fast_for_the_channel_beside_the_pillar():
    # V W / (W - 2a) = 0.6 * 2 / 1 = 1.2 v0 beside a pillar of radius 0.5 in W = 2
    refused("drive.speed", "blow through", cell={"width": 2.0},
            drive={"kind": "flux", "speed": 0.6}, pillar={"radius": 0.5, "position": 3.0})
    build(cell={"width": 2.0}, drive={"kind": "flux", "speed": 0.45},
          pillar={"radius": 0.5, "position": 3.0})
