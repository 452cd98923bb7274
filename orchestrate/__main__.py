"""Command line: ``python -m orchestrate {render,check,run,sweep} FILE.toml [options]``.

* ``render SCENE [-o FILE]``: write the scene's initial ``.fe`` (for hand editing);
* ``check SCENE``: validate the scene and print it resolved (every default filled in);
* ``run SCENE [--out DIR] [--force | --resume] [--datafile FE] [--quiet]``: run it into
  ``runs/<name>/`` (or DIR); a static scene writes ``summary.json`` only, a dynamic
  one the whole run directory (see ``orchestrate.run.rundir``);
* ``sweep SWEEP [--out DIR] [--workers N | --scheduler ADDRESS] [--dry-run]``: run a
  parameter sweep, every case a run directory (see ``orchestrate.sweep.execute``).

Errors are one short message on stderr; the full traceback and Evolver's transcript
are in the run directory's logs.

Exit status (the same for ``python -m analysis``):
    0  done
    1  the work ran and failed: a run stopped by a failed health check, some cases of a
       sweep failed, or an unexpected error (a bug)
    2  bad input, refused before any work: a missing or malformed file, a run directory
       the command cannot use, an option out of range, an output folder it must not write
    130  interrupted (Ctrl-C); the outputs so far are kept
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from analysis.kernel import runformat as fmt
from analysis.kernel.outcome import Ending, ending_of
from orchestrate import paths
from orchestrate.evolver.driver import EvolverError
from orchestrate.run.rundir import RunDirError
from orchestrate.api import run_scene
from orchestrate.run.runner import with_datafile
from orchestrate.run.start import DatafileError
from orchestrate.systems import initial_datafile
from orchestrate.scene import SceneError, load_scene, report, scene_to_toml
from orchestrate.sweep import execute as sweep

log = logging.getLogger("orchestrate")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m orchestrate", description=__doc__.split("\n")[0],
                                epilog=__doc__[__doc__.index("Exit status"):],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="write the scene's .fe datafile")
    r.add_argument("scene", type=Path)
    r.add_argument("-o", "--output", type=Path, help="output file (default: stdout)")
    c = sub.add_parser("check", help="validate a scene and print it resolved")
    c.add_argument("scene", type=Path)
    run = sub.add_parser("run", help="run a scene")
    run.add_argument("scene", type=Path)
    run.add_argument("--out", type=Path, help="run directory (default runs/<name>/)")
    g = run.add_mutually_exclusive_group()
    g.add_argument("--force", action="store_true", help="overwrite an existing run")
    g.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    run.add_argument("--datafile", type=Path, help="run this (hand-edited) .fe instead")
    run.add_argument("--quiet", action="store_true", help="no progress, only warnings")
    sweep.add_arguments(sub.add_parser("sweep", help="run a parameter sweep"))
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    if getattr(args, "quiet", False):
        for h in logging.getLogger().handlers:  # the console; run.log keeps INFO
            h.setLevel(logging.WARNING)
    try:
        if args.command == "sweep":
            return sweep.main(args)
        return _command(args)
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line here, the traceback on request
        if os.environ.get("ORCHESTRATE_DEBUG"):
            raise
        print(f"error: unexpected {type(exc).__name__}: {_first_line(exc)} (a bug; "
              "ORCHESTRATE_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _command(args) -> int:
    try:
        scene = load_scene(args.scene)
        if getattr(args, "datafile", None):
            scene = with_datafile(scene, args.datafile)
    except (SceneError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.command == "check":
        print(scene_to_toml(scene) + report(scene), end="")
        return 0
    if args.command == "render":
        return _render(scene, args.output)
    return _run(scene, args)


def _render(scene, output: Path | None) -> int:
    text = initial_datafile(scene)
    if output is None:
        sys.stdout.write(text)
        return 0
    try:
        if output.is_dir():
            raise IsADirectoryError(21, "is a directory; give a file name such as "
                                        f"{output / (scene.name + '.fe')}")
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_text(text, encoding="utf-8")
    except OSError as exc:
        print(f"error: render -o {output}: cannot write it ({exc.strerror or exc})",
              file=sys.stderr)
        return 2
    print(f"wrote {output}", file=sys.stderr)
    return 0


def _run(scene, args) -> int:
    from orchestrate.run.progress import Progress

    out = args.out or paths.run_dir(scene.name)
    progress = Progress(scene.name, enabled=not args.quiet)
    try:
        summary = run_scene(scene, out, force=args.force, resume=args.resume,
                            progress=progress)
    except (RunDirError, SceneError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ninterrupted; partial outputs kept in {out} (resume with --resume)",
              file=sys.stderr)
        return 130
    except (EvolverError, RuntimeError, OSError, ValueError) as exc:
        code = 2 if isinstance(exc, DatafileError) else 1
        print(f"error: {scene.name} failed: {_first_line(exc)} (outputs kept in {out}; "
              f"details in {Path(out) / fmt.RUN_LOG}, {fmt.EVOLVER_LOG})", file=sys.stderr)
        return code
    status = str(summary["status"])
    steps = f" after {summary['steps']} steps" if "steps" in summary else ""
    print(f"{scene.name}: {status}{steps} -> {out}", file=sys.stderr)
    ending = ending_of(summary)
    if ending is Ending.INTERRUPTED:
        return 130
    return 0 if ending is not None and ending.success else 1


if __name__ == "__main__":
    sys.exit(main())
