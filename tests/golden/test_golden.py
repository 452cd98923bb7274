"""Every quick scene and the two static scenes against their golden references
(tests/golden/<scene>.json, golden_record.py): a fresh run must give what the reference
recorded, bit for bit on the same build, within the stated tolerances on another.

``make golden`` (``pytest tests/golden --save-golden``) rewrites the references instead;
the suite never does."""

from __future__ import annotations

import warnings
from pathlib import Path

import golden_record as golden
import pytest

from orchestrate.paths import evolver_binary

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted([p.stem for p in (ROOT / "runs").glob("*_quick.toml")]
                + ["catenoid_static", "hemicatenoid_static"])


def test_every_scene_has_a_reference_and_every_reference_a_scene(request):
    if request.config.getoption("--save-golden"):
        pytest.skip("saving the references")
    refs = sorted(p.stem for p in golden.GOLDEN.glob("*.json"))
    assert refs == SCENES, "run `make golden` after adding or removing a quick scene"


@pytest.mark.evolver
@pytest.mark.parametrize("scene", SCENES)
def test_fresh_run_matches_its_reference(quick_run, scene, request):
    run_dir = quick_run(scene)
    if request.config.getoption("--save-golden"):
        path = golden.save(golden.record(run_dir, scene, evolver_binary()), scene)
        pytest.skip(f"saved {path.relative_to(ROOT)}")
    ref = golden.load(scene)
    verdict = golden.compare(ref, run_dir, evolver_binary())
    for note in verdict.notes:
        warnings.warn(f"{scene}: {note}", stacklevel=1)
    assert not verdict.failures, f"{scene} ({'same' if verdict.same_build else 'another'} " \
        "build):\n" + "\n".join(verdict.failures[:30])
