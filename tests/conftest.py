"""Shared test fixtures.

Tests under ``tests/evolver/`` drive the real Surface Evolver binary
(``evolver/bin/evolver`` or ``$EVOLVER``); ``make test`` builds it first. Without
the binary they are skipped with a message saying how to get it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from polling import wait_until

from orchestrate.paths import evolver_binary

ROOT = Path(__file__).resolve().parent.parent


def pytest_addoption(parser):
    parser.addoption("--save-golden", action="store_true",
                     help="rewrite the golden references (tests/golden/*.json) from fresh "
                          "runs instead of comparing with them (make golden)")


def pytest_collection_modifyitems(config, items):
    binary = evolver_binary()
    have = binary.is_file() and os.access(binary, os.X_OK)
    skip = pytest.mark.skip(reason=f"no Evolver binary at {binary} (run `make evolver`)")
    for item in items:
        if "/tests/evolver/" in str(item.fspath) or "/tests/stress/" in str(item.fspath):
            item.add_marker(pytest.mark.evolver)
        if "evolver" in item.keywords and not have:
            item.add_marker(skip)


@pytest.fixture
def scene_file(tmp_path):
    """Write a scene TOML text to a file and return its path."""
    def write(text: str, name: str = "scene.toml") -> Path:
        p = tmp_path / name
        p.write_text(text)
        return p
    return write


def _evolvers_started_here(me: str, tmp_root: str) -> list[str]:
    out = subprocess.run(["ps", "-eo", "pid,ppid,args"], capture_output=True, text=True).stdout
    left = []
    for ln in out.splitlines()[1:]:
        parts = ln.split(None, 2)
        if len(parts) < 3 or "evolver" not in parts[2].split()[0]:
            continue
        # a child of this pytest, or any Evolver working on a file under pytest's tmp dir
        # (one started by a run subprocess that the test killed)
        if parts[1] == me or tmp_root in parts[2]:
            left.append(ln)
    return left


@pytest.fixture(scope="session", autouse=True)
def no_leftover_evolvers(tmp_path_factory):
    """Fail the session if an Evolver started by the tests is still running."""
    tmp_root = str(tmp_path_factory.getbasetemp())
    yield

    def left() -> list[str]:
        return _evolvers_started_here(str(os.getpid()), tmp_root)

    wait_until(lambda: not left())  # a killed run's Evolver gets its parent-death signal
    assert not left(), f"Evolver processes outlived the tests: {left()}"


@pytest.fixture(scope="session")
def synthetic_experiment():
    """``make(run_dir, v0=0.52, t_pinch=0.412, noise=5e-5, window=0.15, seed=0)``: a
    Measurement made from a run, as a camera would record it: the run's neck radius
    (and axisymmetric area) at ring radius R = 4 cm, speed scale ``v0`` (m/s), the run's
    pinch at ``t_pinch`` (s), sampled every 1 ms over the ``window`` (s) before it
    (ending 1 ms short), Gaussian noise ``noise`` (m) on the radius; gamma 35 mN/m,
    eta 9.6 mPa s."""
    import math

    import numpy as np

    from analysis.experiment import Measurement
    from analysis.fit import run_curves
    from analysis.load import load_run

    def make(run_dir, v0=0.52, t_pinch=0.412, noise=5e-5, window=0.15, seed=0):
        R = 0.04
        curves = run_curves(load_run(run_dir))
        t = np.arange(t_pinch - window, t_pinch - 1e-3 + 1e-12, 1e-3)
        tau = (t - t_pinch) * v0 / R
        zeta = R * curves.neck_at(tau) + np.random.default_rng(seed).normal(0, noise, t.size)
        return Measurement(t=t, neck_radius=zeta, area=math.pi * R ** 2 * curves.area_at(tau),
                           neck_speed=None, ring_radius=R, gamma=0.035, eta=0.0096)
    return make


def _run_scene(scene: Path, out: Path) -> Path:
    """``python -m orchestrate run scene --out out --quiet``, asserted to succeed."""
    proc = subprocess.run([sys.executable, "-m", "orchestrate", "run", str(scene), "--out",
                           str(out), "--quiet"], capture_output=True, text=True, cwd=ROOT,
                          timeout=1200)
    assert proc.returncode == 0, f"{scene.name}: {proc.stderr[-2000:]}"
    return out


@pytest.fixture(scope="session")
def run_scene():
    """``run_scene(scene, out)``: run a scene file into ``out`` (a fresh directory),
    asserted to succeed; returns ``out``."""
    return _run_scene


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    """``quick_run(name)``: the run directory of the committed scene ``runs/<name>.toml``,
    run once per session into a temporary folder (never into the repository's runs/)."""
    base = tmp_path_factory.mktemp("quick_runs")
    done: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in done:
            out = base / name
            scene = ROOT / "runs" / f"{name}.toml"
            with open(scene, "rb") as fh:
                frame_run = tomllib.load(fh).get("frame", {}).get("run")
            if frame_run:  # a frame made from a committed run: that run's quick twin here
                from orchestrate.scene import scene_variant

                scene = scene_variant(scene, {"frame": {"run": str(get(frame_run))}}, name,
                                      base / f"{name}.toml")
            done[name] = _run_scene(scene, out)
        return done[name]

    return get
