"""``make clean`` and ``make clobber``: delete what the project made, never what git tracks.

Usage: ``python -m orchestrate.clean [--clobber] [--dry-run] [ROOT]`` (ROOT: the checkout,
default the working directory). Standard library only, so it runs without ``.venv``.

* ``clean`` deletes every directory under ``ROOT/runs/`` that holds the marker file
  :data:`analysis.kernel.runformat.MARKER`, which the run-directory code, sweeps, figures and
  studies write into each directory they create. A directory without the marker is kept
  (a folder of your own, or a run made before markers existed: it is listed).
* ``clobber`` also deletes the builds: ``.venv/`` (it holds ``pyvenv.cfg``),
  ``evolver/bin/`` (it holds the build's ``VERSION``), ``evolver/build/`` and
  ``evolver/doc/`` (marked by ``evolver/build.sh``).

Inside a directory to delete, a file that git tracks is kept (and the folders leading to
it); so is everything when ROOT is a git checkout whose file list git cannot give.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

#: :data:`analysis.kernel.runformat.MARKER`, spelled out: importing ``analysis`` needs pandas, and
#: ``make clean`` must run without ``.venv`` (a test checks the two agree).
MARKER = ".spb-output"

#: Build directories ``clobber`` removes, each with the file that shows the build made it.
BUILDS = {".venv": "pyvenv.cfg", "evolver/bin": "VERSION", "evolver/build": MARKER,
          "evolver/doc": MARKER}


def tracked_files(root: Path) -> set[Path] | None:
    """Files git tracks under ``root`` (absolute); empty if ``root`` is not a checkout,
    None if it is one but git cannot list them (then nothing is deleted)."""
    if not (root / ".git").exists():
        return set()
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True,
                             timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return {root / os.fsdecode(p) for p in out.split(b"\0") if p}


def marked_directories(top: Path) -> tuple[list[Path], list[Path]]:
    """(directories under ``top`` holding the marker, not descending into them;
    unmarked directories directly under ``top``)."""
    marked, unmarked = [], []
    if not top.is_dir():
        return marked, unmarked
    for d in sorted(p for p in top.iterdir() if p.is_dir() and not p.is_symlink()):
        if (d / MARKER).is_file():
            marked.append(d)
        else:
            inner, _ = marked_directories(d)
            marked += inner
            if not inner:
                unmarked.append(d)
    return marked, unmarked


def remove(directory: Path, tracked: set[Path], dry_run: bool) -> list[Path]:
    """Delete ``directory`` except the tracked files in it; returns the kept files."""
    keep = sorted(p for p in tracked if directory in p.parents)
    if dry_run:
        return keep
    if not keep:
        shutil.rmtree(directory)
        return keep
    for dirpath, dirnames, filenames in os.walk(directory, topdown=False):
        here = Path(dirpath)
        for name in filenames:
            if here / name not in tracked:
                (here / name).unlink()
        for name in dirnames:
            sub = here / name
            if sub.is_symlink():
                sub.unlink()
            elif not any(sub.iterdir()):
                sub.rmdir()
    return keep


def clean(root: Path, clobber: bool = False, dry_run: bool = False) -> list[str]:
    """Delete the project's outputs (and builds with ``clobber``); returns report lines."""
    root = root.resolve()
    tracked = tracked_files(root)
    if tracked is None:
        return [f"error: git cannot list the tracked files of {root}: nothing deleted"]
    marked, unmarked = marked_directories(root / "runs")
    if clobber:
        marked += [root / d for d, sign in BUILDS.items() if (root / d / sign).is_file()]
    lines = []
    verb = "would remove" if dry_run else "removed"
    for d in marked:
        keep = remove(d, tracked, dry_run)
        lines.append(f"{verb} {d.relative_to(root)}/" +
                     (f" (kept {len(keep)} tracked files)" if keep else ""))
    for d in unmarked:
        if not any(d in p.parents for p in tracked):
            lines.append(f"kept {d.relative_to(root)}/ (not marked as made by a run: "
                         "remove it by hand if it is one)")
    return lines or ["nothing to clean"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m orchestrate.clean",
                                description=__doc__.split("\n")[0])
    p.add_argument("root", nargs="?", type=Path, default=Path.cwd())
    p.add_argument("--clobber", action="store_true", help="also the builds (.venv, evolver)")
    p.add_argument("--dry-run", action="store_true", help="only say what would go")
    args = p.parse_args(argv)
    lines = clean(args.root, args.clobber, args.dry_run)
    print("\n".join(lines))
    return 1 if lines[0].startswith("error") else 0


if __name__ == "__main__":
    sys.exit(main())
