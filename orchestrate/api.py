"""The Python API: one call runs a scene into a run directory and returns its summary::

    import orchestrate
    summary = orchestrate.run_scene("runs/hemicatenoid_n23_s5_quick.toml", out="runs/mine")
    summary["status"], summary["t_pinch"]    # "ok", t_p in R/v0; analysis.load_run reads it

The directory gets everything :mod:`analysis.kernel.runformat` defines (``scene.toml``,
``meta.json``, the logs, the series, ``summary.json``). Errors are exceptions:
:class:`orchestrate.scene.SceneError` for bad input (before any work),
:class:`orchestrate.run.rundir.RunDirError` for a directory that cannot be used as
asked, :class:`orchestrate.evolver.driver.EvolverError` and others when the run fails
(its traceback is then in ``run.log``). How long: as long as the run (quick scenes
10-20 s).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from orchestrate.run.progress import Progress
from orchestrate.run.runner import run_system, with_datafile
from orchestrate.scene import Scene, load_scene
from orchestrate.systems import system_for


def run_scene(scene_or_path: Scene | Path | str, out: Path | str | None = None, *,
              force: bool = False, resume: bool = False, datafile: Path | str | None = None,
              progress: Progress | None = None, hooks: tuple = ()) -> dict[str, Any]:
    """Run a scene (a :class:`Scene` or a scene file) into ``out`` (default
    ``runs/<name>/``) and return its summary (also in ``summary.json``).

    ``force``: start over in an existing run directory; ``resume``: continue it from its
    last checkpoint (refused if it ran another scene, or if its files no longer hold
    what the checkpoint recorded); ``datafile``: start from this hand-edited ``.fe``
    (its geometry PARAMETERs override the scene's keys, recorded); ``progress``: a
    progress display (default none); ``hooks``: instruments for the step engine
    (:class:`orchestrate.run.engine.Hooks`).
    """
    scene = scene_or_path if isinstance(scene_or_path, Scene) else load_scene(scene_or_path)
    if datafile is not None:
        scene = with_datafile(scene, datafile)
    return run_system(system_for(scene), out, force=force, resume=resume, progress=progress,
                      hooks=hooks)
