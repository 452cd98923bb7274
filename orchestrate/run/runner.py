"""One system, one run directory, start to summary: what ``python -m orchestrate run``
does once the scene's system is found (:func:`orchestrate.run_scene`, in
:mod:`orchestrate.api`, finds it and calls :func:`run_system`).

The directory gets everything :mod:`analysis.kernel.runformat` defines (``scene.toml``,
``meta.json``, the logs, the series, ``summary.json``), so ``analysis.load_run`` accepts
it. Errors are exceptions: :class:`orchestrate.scene.SceneError` for bad input (before
any work), :class:`RunDirError` for a directory that cannot be used as asked,
:class:`orchestrate.evolver.driver.EvolverError` and others when the run fails (its
traceback is then in ``run.log``). How long: as long as the run (quick scenes 10-20 s).
"""

from __future__ import annotations

import dataclasses
import logging
import traceback
from pathlib import Path
from typing import Any

from analysis.kernel import runformat as fmt
from orchestrate import paths
from orchestrate.files import text_file_problem
from orchestrate.run.progress import Progress
from orchestrate.run.rundir import RunDir, RunDirError, meta, now, update_meta
from orchestrate.run.system import System
from orchestrate.scene import Scene, SceneError, read_toml, scene_differences, scene_to_dict, \
    scene_to_toml

log = logging.getLogger("orchestrate")


def with_datafile(scene: Scene, datafile: Path | str) -> Scene:
    """``scene`` run from a hand-edited datafile (``--datafile``), checked to be one."""
    datafile = Path(datafile)
    problem = text_file_problem(datafile)
    if problem:
        raise SceneError(scene.path, "--datafile", f"an Evolver datafile (.fe); {problem}",
                         str(datafile))
    return dataclasses.replace(scene, datafile=datafile.resolve())


def check_resume(scene: Scene, out: Path) -> None:
    """Refuse to resume ``out`` with a scene other than the one it ran (before any step),
    naming the keys that differ."""
    try:
        ran = read_toml(out / fmt.SCENE, "run's resolved scene")
    except FileNotFoundError:
        return  # RunDir says there is nothing to resume
    except SceneError as exc:
        raise RunDirError(f"{out}: --resume: {exc}") from None
    diff = scene_differences(ran, scene_to_dict(scene))
    if diff:
        more = f"; and {len(diff) - 4} more" if len(diff) > 4 else ""
        raise RunDirError(f"{out}: --resume: this run used another scene ({'; '.join(diff[:4])}"
                          f"{more}): resume it with the scene it ran ({out / fmt.SCENE}), or "
                          "start over with --force")


def run_system(system: System, out: Path | str | None = None, *, force: bool = False,
               resume: bool = False, progress: Progress | None = None,
               hooks: tuple = ()) -> dict[str, Any]:
    """Run ``system`` (its ``scene``) into ``out`` (default ``runs/<name>/``) and return
    its summary (also in ``summary.json``): stepped by the engine if the system is
    dynamic, solved once if not.

    ``force``: start over in an existing run directory; ``resume``: continue it from its
    last checkpoint (refused if it ran another scene); ``progress``: a progress display
    (default none); ``hooks``: :class:`orchestrate.run.engine.Hooks` to instrument the
    engine with (benchmarks).
    """
    scene = system.scene
    out = Path(out) if out is not None else paths.run_dir(scene.name)
    if resume:
        check_resume(scene, out)
    rd = RunDir(out, force=force, resume=resume)
    rd.open()
    handler = logging.FileHandler(rd.file(fmt.RUN_LOG), encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    logging.getLogger().addHandler(handler)
    if log.level == logging.NOTSET:  # run.log gets the orchestrator's INFO lines
        log.setLevel(logging.INFO)
    try:
        if not resume:
            rd.write_text(fmt.SCENE, scene_to_toml(scene))
            rd.write_json(fmt.META, meta(scene.path))
        if system.dynamic:
            from orchestrate.run.engine import Engine

            summary = Engine(system, rd, progress, hooks).run(resume=resume)
        else:
            summary = system.solve(rd)
        update_meta(rd, end=now())
        return summary
    except BaseException:
        handler.stream.write(traceback.format_exc())
        raise
    finally:
        logging.getLogger().removeHandler(handler)
        handler.close()
        rd.release()
