"""``make clean`` and ``make clobber`` in a clone: git status clean after, no tracked file
lost, only directories the project marked as its own deleted.

The clone gets the outputs a user makes: a static run (real Evolver, about a second), a
run directory opened and left, a figure folder, a folder of the user's own, a marker
written by accident into a tracked folder (``runs/studies``), and for clobber a fake
build (``.venv/pyvenv.cfg``, ``evolver/bin/VERSION``, ``evolver/build/``).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.kernel import runformat as fmt
from orchestrate import clean
from orchestrate.paths import evolver_binary

ROOT = Path(__file__).resolve().parents[2]


def test_clean_spells_the_marker_as_the_format_does():
    assert clean.MARKER == fmt.MARKER


def sh(cwd: Path, *cmd: str, env: dict | None = None) -> str:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})})
    assert proc.returncode == 0, f"{cmd}: {proc.stderr}"
    return proc.stdout


@pytest.fixture
def clone(tmp_path):
    if shutil.which("git") is None or shutil.which("make") is None:
        pytest.skip("needs git and make")
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    dest = tmp_path / "clone"
    sh(tmp_path, "git", "clone", "-q", "--no-hardlinks", str(ROOT), str(dest))
    return dest


def test_make_clean_in_a_clone_leaves_git_status_clean(clone):
    tracked = sh(clone, "git", "ls-files").split()
    env = {"EVOLVER": str(evolver_binary())}
    py = sys.executable  # the clone's code: python -m from the clone's root imports it
    sh(clone, py, "-m", "orchestrate", "run", "runs/catenoid_static.toml", "--quiet", env=env)
    sh(clone, py, "-c", "from pathlib import Path; from orchestrate.run.rundir import RunDir; "
                        "RunDir(Path('runs/left_open')).open()")
    sh(clone, py, "-c", "from analysis.kernel.runformat import make_output_dir; "
                        "make_output_dir('runs/figures/sub')")
    (clone / "runs" / "studies" / fmt.MARKER).write_text("run\n")  # marked by accident
    (clone / "runs" / "studies" / "stray.csv").write_text("1\n")
    mine = clone / "runs" / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my own\n")
    assert (clone / "runs" / "catenoid_static" / "summary.json").exists()
    out = sh(clone, "make", "--no-print-directory", "clean")
    assert "removed runs/catenoid_static/" in out and "kept runs/mine/" in out
    assert "removed runs/studies/ (kept" in out  # its tracked files stayed
    assert (mine / "notes.txt").exists()  # not marked: kept
    shutil.rmtree(mine)
    assert sh(clone, "git", "status", "--porcelain") == ""
    assert all((clone / f).is_file() for f in tracked)
    for gone in ("catenoid_static", "left_open", "figures"):
        assert not (clone / "runs" / gone).exists(), gone


def test_make_clobber_removes_the_builds_and_nothing_tracked(clone):
    (clone / ".venv").mkdir()
    (clone / ".venv" / "pyvenv.cfg").write_text("home = /usr/bin\n")
    (clone / "evolver" / "bin").mkdir()
    (clone / "evolver" / "bin" / "VERSION").write_text("Surface Evolver 2.70\n")
    (clone / "evolver" / "bin" / "evolver").write_text("#!/bin/sh\n")
    (clone / "evolver" / "build").mkdir()
    (clone / "evolver" / "build" / fmt.MARKER).write_text("output\n")
    (clone / "evolver" / "doc").mkdir()  # not marked: kept, and ignored by git
    out = sh(clone, "make", "--no-print-directory", "clobber")
    for d in (".venv", "evolver/bin", "evolver/build"):
        assert f"removed {d}/" in out and not (clone / d).exists(), d
    assert (clone / "evolver" / "doc").is_dir()
    assert sh(clone, "git", "status", "--porcelain") == ""
    assert (clone / "evolver" / "build.sh").is_file() and (clone / "evolver" / "film.cmd").is_file()
