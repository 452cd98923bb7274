"""Where everything lives: the one module that knows the project's layout."""

from __future__ import annotations

import os
from pathlib import Path

#: Repository root (the directory holding `orchestrate/`, `templates/`, `runs/`).
ROOT = Path(__file__).resolve().parent.parent
TEMPLATES = ROOT / "templates"
EVOLVER_DIR = ROOT / "evolver"
RUNS = ROOT / "runs"


def evolver_binary() -> Path:
    """The Evolver binary: ``$EVOLVER`` if set, else ``evolver/bin/evolver``."""
    env = os.environ.get("EVOLVER")
    return Path(env) if env else EVOLVER_DIR / "bin" / "evolver"


def command_file(name: str) -> Path:
    """A procedure file shipped in ``evolver/`` (e.g. ``"spb.cmd"``)."""
    return EVOLVER_DIR / name


def run_dir(scene_name: str) -> Path:
    """Default output directory of a scene: ``runs/<scene-name>/``."""
    return RUNS / scene_name
