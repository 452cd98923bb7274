"""The per-step exchange sized by the SPB changes nothing in the simulation: a run whose
sweeps read back only the SPB's neighbourhood, and send ``release_plate`` only when a
vertex may lie on the plate face, is the run that reads back the whole film and releases
before every sweep, to the bit, but for ``max_offset`` (measured over the neighbourhood
on the steps between whole exports)."""

import csv
from pathlib import Path

import pytest

from analysis.kernel import runformat as fmt
from orchestrate.evolver import surface
from orchestrate.run.engine import Engine
from orchestrate.run.rundir import RunDir
from orchestrate.scene import load_scene, scene_variant
from orchestrate.systems import system_for

ROOT = Path(__file__).resolve().parents[2]


def run(tmp_path: Path, name: str, steps: int) -> list[dict]:
    path = scene_variant(ROOT / "runs" / "hemicatenoid_n23_s5_quick.toml",
                         {"stop": {"max_steps": steps}}, name, tmp_path / f"{name}.toml")
    with RunDir(tmp_path / name) as rd:
        Engine(system_for(load_scene(path)), rd).run()
    with open(tmp_path / name / fmt.TIMESERIES, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.evolver
def test_reading_back_the_neighbourhood_alone_changes_nothing(tmp_path, monkeypatch):
    steps = 120
    near = run(tmp_path, "near", steps)
    real_command, real_sweep = surface.Surface._export_command, surface.Surface._sweep

    def whole(self, near=False):
        return real_command(self, near=False)

    def always_release(self, *args, **kwargs):
        self.may_touch = True
        return real_sweep(self, *args, **kwargs)

    monkeypatch.setattr(surface.Surface, "_export_command", whole)
    monkeypatch.setattr(surface.Surface, "_sweep", always_release)
    every = run(tmp_path, "whole", steps)
    assert len(near) == len(every) == steps + 1
    for a, b in zip(near, every):
        for key in a:
            if key not in ("wall_s", "max_offset"):
                assert a[key] == b[key], f"step {a['step']}: {key} {a[key]} != {b[key]}"
