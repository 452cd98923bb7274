"""When deleting edges tangles Evolver's surface (its warnings 1919/1311, met once on the
first remesh after the pinch of a fine mesh), the loop restarts Evolver on the film
before the remesh and deletes the short edges in stages, and the run goes on."""

import json
from pathlib import Path

import pytest

from analysis.kernel import runformat as fmt
from orchestrate.evolver import surface
from orchestrate.evolver.remeshing import RemeshBroke
from orchestrate.run.engine import Engine
from orchestrate.systems import system_for
from orchestrate.run.rundir import RunDir
from orchestrate.scene import load_scene, scene_variant

ROOT = Path(__file__).resolve().parents[2]


def test_a_remesh_that_breaks_evolver_restarts_it_on_the_film_before(tmp_path, monkeypatch):
    path = scene_variant(ROOT / "runs" / "hemicatenoid_n23_s5_quick.toml",
                         {"stop": {"max_steps": 12}, "mesh": {"remesh_every": 5}},
                         "recovery", tmp_path / "recovery.toml")
    scene = load_scene(path)
    real = surface.Surface.remesh_edges
    real_prepare = Engine.prepare
    calls = []  # the loop's remesh calls (the start refines the mesh before step 0)
    started = []

    def prepare(self):
        real_prepare(self)
        started.append(True)

    def breaks_once(self, *args, **kwargs):
        if not started:
            return real(self, *args, **kwargs)
        calls.append(args)
        if len(calls) == 1:
            raise RemeshBroke("Evolver reported: WARNING 1919: Really strange "
                                      "configuration around deleted edge 1")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Engine, "prepare", prepare)
    monkeypatch.setattr(surface.Surface, "remesh_edges", breaks_once)
    monkeypatch.setattr("orchestrate.run.maintenance.needs_remesh", lambda *a, **k: True)
    with RunDir(tmp_path / "run") as rd:
        result = Engine(system_for(scene), rd).run()
    assert result["status"] == "stopped at max_steps = 12"
    assert (tmp_path / "run" / fmt.REMESHED).exists()
    # the retry deleted in four passes of growing length before the whole remesh
    retry = calls[1:5]
    assert [a[0] for a in retry[:3]] == pytest.approx(
        [scene.mesh.edge_min * k / 4 for k in (1, 2, 3)])
    assert retry[3][0] == scene.mesh.edge_min


def test_a_start_that_fails_stops_evolver_and_says_why(tmp_path, monkeypatch):
    """A failure before step 0 (here in the start's refinement) leaves no Evolver running
    and a summary.json naming the failure (the session fixture checks the processes)."""
    scene = load_scene(ROOT / "runs" / "hemicatenoid_n23_s5_quick.toml")

    def broken(self, *args, **kwargs):
        raise RemeshBroke("Evolver reported: WARNING 1919: Really strange "
                                  "configuration around deleted edge 1")

    monkeypatch.setattr(surface.Surface, "remesh_edges", broken)
    monkeypatch.setattr("orchestrate.run.maintenance.needs_remesh", lambda *a, **k: True)
    with RunDir(tmp_path / "run") as rd:
        with pytest.raises(RemeshBroke):
            Engine(system_for(scene), rd).run()
    status = json.loads((tmp_path / "run" / fmt.SUMMARY).read_text())["status"]
    assert "RemeshBroke" in status and "1919" in status
