"""Parameter sweeps: one base scene, some of its keys varied, every case an ordinary run.

Usage: ``python -m orchestrate sweep SWEEP.toml [--out DIR] [--workers N | --scheduler
tcp://host:8786] [--dry-run]``, with a sweep file such as::

    name = "dt_edge"                               # optional; default: the file's stem
    base = "../hemicatenoid_n23_s5_quick.toml"     # the scene, relative to this file
    mode = "product"                               # or "zip" (the lists side by side)
    [vary]                                         # dotted scene keys -> lists of values
    "time.dt" = [4e-3, 2e-3, 1e-3]
    "mesh.edge" = [0.08, 0.04]
    [set]                                          # optional: one value for every case
    "stop.t_max" = 0.3

All is checked before any work; an error names the file, the key and what was expected.
A case is named by its values (``dt=0.001_edge=0.04``, ``exponent=2over3``), its resolved
scene written to ``OUT/cases/<case>.toml``, and it runs in ``OUT/<case>/`` as a subprocess
``python -m orchestrate run`` (a crash cannot take the sweep down): complete cases are
skipped, interrupted ones resumed, so running a sweep again continues it; a case directory
that ran another scene (base or sweep edited since) is refused. Cases run on local cores
(``--workers``, default all) or unchanged on a Dask cluster (``--scheduler``; OUT on a file
system the workers share). A log line per finished case; at the end ``OUT/sweep.csv`` (a
row per case) and ``OUT/sweep.json`` (the sweep, when and where it ran). Exit 1 if a case
failed, 2 for bad input; Ctrl-C or SIGTERM interrupts the runs at a checkpoint.

How long: planning well under a second; a case as long as its run (quick scenes 20-60 s,
published ones minutes to hours, quick with ``stop.t_max = 0.2`` ~4 s) plus ~1 s start-up.

API: ``load_sweep(path)`` / ``sweep_from_dict(dict, path)`` -> :class:`Sweep`; ``plan(sweep)
-> list[Case]``; ``run_sweep(sweep, out, workers=, scheduler=, dry_run=)`` -> the rows of
sweep.csv; ``run_case(spec)`` is the unit of work a local thread or a Dask worker runs.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import tomllib
import uuid
from pathlib import Path
from typing import Any

from analysis.kernel import runformat as fmt
from orchestrate import paths
from orchestrate.files import read_json, write_atomic, write_json
from analysis.kernel.outcome import Ending, ending_of
from orchestrate.run.rundir import now
from orchestrate.scene import SceneError, scene_differences, scene_to_dict
from orchestrate.sweep.plan import (Case, Sweep, SweepError, load_sweep, plan,
                                    sweep_from_dict)

log = logging.getLogger(__name__)

#: summary.json fields copied into sweep.csv (blank where a run has none).
SUMMARY_FIELDS = ("status", "ending", "pinched", "t_pinch", "t_end", "steps", "wall_s",
                  "area_norm_initial", "cuts_after_pinch", "area_norm", "neck_radius")

def _summary(run_dir: Path) -> dict[str, Any]:
    try:
        return dict(read_json(run_dir / fmt.SUMMARY))
    except (OSError, ValueError, TypeError):
        return {}


def state(run_dir: Path) -> str:
    """What a case directory needs: "complete", "resume", "force" (it failed with nothing
    to resume from: start over) or "new"."""
    summary = _summary(run_dir)
    ending = ending_of(summary)
    if ending is not None and ending.success:
        return "complete"
    if (run_dir / fmt.CHECKPOINT_STATE).exists():
        return "resume"
    return "force" if summary or (run_dir / fmt.TIMESERIES).exists() else "new"


def _stale(case: Case, run_dir: Path) -> str:
    """Where the scene a case directory ran differs from the case's ("" if nowhere; a key
    new in the schema is no difference)."""
    try:
        ran = tomllib.loads((run_dir / fmt.SCENE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return ""
    return "; ".join(scene_differences(ran, scene_to_dict(case.scene))[:3])


def _sweep_dir(sw: Sweep, out: Path) -> None:
    """Refuse an ``out`` that is a file, or a non-empty folder that is not a sweep's."""
    if out.exists() and not out.is_dir():
        raise SweepError(sw.path, "--out", "a folder for the sweep", str(out))
    kind = fmt.marker_kind(out) if out.is_dir() else None
    # a sweep's folder from before markers: its case folders, sweep.json, sweep.csv
    foreign = {e.name for e in out.iterdir() if not e.is_dir() and e.name not in
               (fmt.SWEEP_JSON, fmt.SWEEP_CSV)} if out.is_dir() and kind is None else set()
    if (kind not in (None, "sweep") or foreign):
        raise SweepError(sw.path, "--out", f"a new or empty folder, or this sweep's own; {out} "
                         f"holds {'a ' + kind if kind else 'other files'}", str(out))



# -- execution --------------------------------------------------------------------------
_LIVE: set[subprocess.Popen] = set()
_LIVE_LOCK = threading.Lock()
_STOPPING = threading.Event()


def _record(case: str, action: str, status: str, summary: dict, exit_code: Any = "",
            elapsed_s: float = 0.0, host: str = "", ending: Ending | None = None
            ) -> dict[str, Any]:
    """A case's record: ``status`` in words; ``ending`` (how the run ended, None: it did
    not run or ended without a summary) decides whether it succeeded."""
    return {"case": case, "action": action, "status": status, "summary": summary,
            "exit_code": exit_code, "elapsed_s": elapsed_s, "host": host, "ending": ending}


def succeeded(record: dict[str, Any]) -> bool:
    return record["ending"] is not None and record["ending"].success


def run_case(spec: dict[str, str]) -> dict[str, Any]:
    """Run one case (``spec``: ``case``, ``scene``, ``out``, ``log``, absolute paths) in a
    subprocess ``python -m orchestrate run`` and return its record; a failed run is a
    record, not an exception. This is what a local thread or a Dask worker executes."""
    out, host = Path(spec["out"]), socket.gethostname()
    todo = state(out)
    cmd = [sys.executable, "-m", "orchestrate", "run", spec["scene"], "--out", str(out),
           "--quiet"] + {"resume": ["--resume"], "force": ["--force"]}.get(todo, [])
    action = {"new": "run", "force": "rerun"}.get(todo, todo)
    env = {**os.environ, **{k: os.environ.get(k, "1") for k in  # one core per run
                            ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}}
    t0 = time.monotonic()
    Path(spec["log"]).parent.mkdir(parents=True, exist_ok=True)
    with open(spec["log"], "a", encoding="utf-8") as logf:
        logf.write(f"# {now()} {host}: {' '.join(cmd)}\n")
        logf.flush()
        with _LIVE_LOCK:  # its own session: Ctrl-C reaches it only through _stop_live
            if _STOPPING.is_set():
                return _record(spec["case"], action, "not run: sweep interrupted", {})
            # in a checkout, from its root: the subprocess imports this checkout's code
            proc = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.PIPE, text=True,
                                    cwd=paths.ROOT if paths.CHECKOUT else None, env=env,
                                    start_new_session=True)
            _LIVE.add(proc)
        try:
            err = proc.communicate()[1]
        finally:
            with _LIVE_LOCK:
                _LIVE.discard(proc)
        logf.write(err)
    summary = _summary(out)
    ending = ending_of(summary) if proc.returncode in (0, 1) else None
    status = str(summary.get("status", ""))
    if ending is None or (proc.returncode and ending.success):
        # no summary of this run's own (bad input, a crash), or one that does not say
        # why the command failed: the command's last words
        last = next((ln for ln in reversed(err.splitlines()) if ln.strip()), "")
        status = f"failed: exit {proc.returncode}: {last.removeprefix('error: ')}"
        ending = Ending.FAILED
    return _record(spec["case"], action, status, summary, proc.returncode,
                   time.monotonic() - t0, host, ending)


def _stop_live(grace: float = 10.0) -> None:
    """Interrupt the runs still going (each writes a checkpoint), then kill what is left."""
    with _LIVE_LOCK:
        _STOPPING.set()
        procs = list(_LIVE)
    for sig in (signal.SIGINT, signal.SIGKILL):
        for p in procs:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + grace
        while any(p.poll() is None for p in procs) and time.monotonic() < deadline:
            time.sleep(0.1)


def _executor(scheduler: Any, workers: int | None, n_cases: int):
    """``(submit, as_completed, slots, close)``: local threads, or a Dask client (from an
    address, or one given)."""
    if scheduler is None:
        n = max(1, min(workers or len(os.sched_getaffinity(0)), n_cases))
        pool = cf.ThreadPoolExecutor(max_workers=n, thread_name_prefix="sweep")
        # not `with`: its exit would wait for the runs before _stop_live could end them
        return pool.submit, cf.as_completed, n, lambda: pool.shutdown(False, cancel_futures=True)
    from distributed import as_completed

    client = scheduler if hasattr(scheduler, "submit") else _connect(scheduler)
    return (lambda fn, spec: client.submit(fn, spec, key=f"{spec['case']}-{uuid.uuid4().hex[:8]}"),
            as_completed, max(1, sum(client.nthreads().values())),
            client.close if client is not scheduler else lambda: None)


class SchedulerError(RuntimeError):
    """The Dask scheduler cannot be reached (or its address is not one)."""


def _connect(address: str, timeout: float = 10.0):
    """A Dask client for ``address`` (``tcp://host:port``), or :class:`SchedulerError`."""
    from distributed import Client

    if not isinstance(address, str) or "://" not in address and ":" not in address:
        raise SchedulerError(f"--scheduler {address!r}: expected an address such as "
                             "tcp://host:8786")
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        why = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SchedulerError(f"--scheduler {address}: no Dask scheduler answered within "
                             f"{timeout:g} s ({why[:160]})") from None


def run_sweep(sweep: Sweep | Path | str | dict, out: Path | str | None = None,
              workers: int | None = None, scheduler: Any = None,
              dry_run: bool = False) -> list[dict[str, Any]]:
    """Run (with ``dry_run``: only plan) a sweep into ``out`` (default ``runs/<name>/``);
    return one row per case, as in ``OUT/sweep.csv``. ``scheduler``: a Dask scheduler
    address or a ``distributed.Client``; without it ``workers`` local cores (default all)."""
    sw = sweep if isinstance(sweep, Sweep) else (
        sweep_from_dict(sweep) if isinstance(sweep, dict) else load_sweep(sweep))
    cases = plan(sw)
    out = Path(out or paths.run_dir(sw.name)).resolve()
    _sweep_dir(sw, out)
    for c in cases:
        if why := _stale(c, out / c.name):
            raise SweepError(sw.path, f"case {c.name}", f"{out / c.name} to hold this case's "
                             f"scene, but it ran another ({why}): remove it or use another --out")
    states = {c.name: state(out / c.name) for c in cases}
    if dry_run:
        would = {"complete": "skip (complete)", "new": "run", "resume": "resume (checkpoint)",
                 "force": "start over (failed, no checkpoint)"}
        return [_row(c, _record(c.name, states[c.name], "would " + would[states[c.name]], {}))
                for c in cases]
    client = _connect(scheduler) if isinstance(scheduler, str) else None  # before any file
    fmt.make_output_dir(out, "sweep")
    if fmt.marker_kind(out) is None:
        fmt.mark(out, "sweep")
    (out / "cases").mkdir(exist_ok=True)
    definition = {"name": sw.name, "file": str(sw.path), "base": str(sw.base), "mode": sw.mode,
                  "description": sw.description, "vary": sw.vary, "set": sw.set,
                  "cases": {c.name: c.values for c in cases}, "started": now(),
                  "host": socket.gethostname(), "command": " ".join(sys.argv),
                  "scheduler": scheduler if isinstance(scheduler, str) else
                  repr(scheduler) if scheduler is not None else ""}
    write_json(out / fmt.SWEEP_JSON, definition)
    records, todo = {}, []
    for c in cases:
        if states[c.name] == "complete":
            summary = _summary(out / c.name)
            records[c.name] = _record(c.name, "skip", summary["status"], summary,
                                      ending=ending_of(summary))
            continue
        write_atomic(out / "cases" / f"{c.name}.toml", c.toml)
        todo.append({"case": c.name, "scene": str(out / "cases" / f"{c.name}.toml"),
                     "out": str(out / c.name), "log": str(out / "logs" / f"{c.name}.log")})
    if records:
        log.info("sweep %s: %d of %d cases already complete, skipped", sw.name, len(records),
                 len(cases))
    t0, walls = time.monotonic(), []
    _STOPPING.clear()
    try:
        if todo:
            submit, as_completed, slots, close = _executor(client or scheduler, workers,
                                                           len(todo))
            try:
                futures = {submit(run_case, spec): spec for spec in todo}
                for fut in as_completed(list(futures)):
                    try:
                        rec = fut.result()
                    except Exception as exc:  # could not run it at all (spawn, worker lost)
                        rec = _record(futures[fut]["case"], "run", "failed: could not run: "
                                      f"{type(exc).__name__}: {exc}", {})
                    records[rec["case"]] = rec
                    walls.append(rec["elapsed_s"])
                    left = len(todo) - len(walls)
                    eta = round(-(-left // slots) * sum(walls) / len(walls))  # rounds left
                    log.info("sweep %s: [%d/%d] %s: %s (%.1f s; %d left, ETA %d:%02d:%02d)",
                             sw.name, len(walls), len(todo), rec["case"], rec["status"],
                             rec["elapsed_s"], left, eta // 3600, eta // 60 % 60, eta % 60)
            finally:
                close()
    except BaseException:
        _stop_live()
        raise
    finally:
        for c in cases:
            if c.name not in records:  # interrupted
                summary = _summary(out / c.name)
                records[c.name] = _record(c.name, "unfinished",
                                          summary.get("status", "not run"), summary)
        if client is not None:
            client.close()
        rows = [_row(c, records[c.name]) for c in cases]
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        write_atomic(out / fmt.SWEEP_CSV, buf.getvalue())
        failed = [c.name for c in cases if not succeeded(records[c.name])]
        write_json(out / fmt.SWEEP_JSON, {**definition, "finished": now(),
                                        "wall_s": time.monotonic() - t0, "failed": failed})
    log.info("sweep %s: %d cases, %d failed%s -> %s", sw.name, len(cases), len(failed),
             (": " + ", ".join(failed)) if failed else "", out / fmt.SWEEP_CSV)
    return rows


def _row(c: Case, rec: dict[str, Any]) -> dict[str, Any]:
    """A line of sweep.csv: the case, its varied values, its summary, how it went."""
    def cell(v: Any) -> Any:
        return "+".join(map(str, v)) if isinstance(v, (list, tuple)) else "" if v is None else v

    row = {"case": c.name, **{k: cell(v) for k, v in c.values.items()},
           **{k: cell(rec["summary"].get(k)) for k in SUMMARY_FIELDS}}
    row.update(status=rec["status"],
               ending=rec["ending"].value if rec["ending"] is not None else "",
               action=rec["action"], exit_code=rec["exit_code"],
               elapsed_s=round(rec["elapsed_s"], 3), host=rec["host"])
    return row


# -- command line -----------------------------------------------------------------------
def add_arguments(p) -> None:
    p.add_argument("sweep", type=Path, help="the sweep file (TOML)")
    p.add_argument("--out", type=Path, help="sweep directory (default runs/<name>/)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, help="cases at once on this machine (default: all "
                                               "cores)")
    g.add_argument("--scheduler", help="run the cases on this Dask scheduler (tcp://...)")
    p.add_argument("--dry-run", action="store_true", help="print the plan, run nothing")


def main(args) -> int:
    """``python -m orchestrate sweep``: 0 all cases fine, 1 some failed, 2 bad input."""
    if args.workers is not None and args.workers < 1:
        print("error: --workers: expected a positive integer", file=sys.stderr)
        return 2

    def stop(signum, frame):  # a batch system's SIGTERM: interrupt the runs like Ctrl-C
        raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, stop) if main_thread else None
    logging.getLogger("distributed").setLevel(logging.WARNING)  # the client's chatter
    try:
        rows = run_sweep(args.sweep, args.out, workers=args.workers,
                         scheduler=args.scheduler, dry_run=args.dry_run)
    except (SceneError, FileNotFoundError, SchedulerError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ninterrupted; run the sweep again to continue it", file=sys.stderr)
        return 130
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    if args.dry_run:
        out = Path(args.out or paths.run_dir(load_sweep(args.sweep).name)).resolve()
        print(f"sweep {args.sweep}: {len(rows)} cases into {out}/ (each in {out}/<case>/, "
              f"{fmt.SWEEP_CSV} at {out / fmt.SWEEP_CSV})")
        print("\n".join(f"{r['case']}: {r['status']}" for r in rows))
        return 0
    return 0 if all(r["ending"] and Ending(r["ending"]).success for r in rows) else 1
