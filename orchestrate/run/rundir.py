"""Run directories: self-describing, written atomically, never overwritten by accident.

A run writes into ``runs/<scene-name>/`` (or ``--out DIR``) the files that
:mod:`analysis.kernel.runformat` defines (the one definition of names, columns and units):
the resolved scene, provenance, the starting datafile, Evolver's transcript and the
orchestrator's log, ``timeseries.csv``, ``spb.csv``, snapshots and their index, the last
checkpoint and ``summary.json``. This module holds the directory (lock, fresh start,
resume) and the CSV writers.

A lock file (``run.lock``, holding the owner's pid) keeps a second run out of a
directory in use.
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import io
import math
import os
import platform
import socket
import subprocess
import sys
from pathlib import Path
from typing import Any, Iterable

from analysis.kernel import runformat as fmt
from orchestrate.files import read_json, write_atomic, write_json
from orchestrate.paths import ROOT, evolver_binary


class RunDirError(RuntimeError):
    """The run directory cannot be used as asked."""


def usable_as_run_dir(p: Path) -> None:
    """Raise :class:`RunDirError` unless ``p`` is missing, empty or a run directory."""
    if p.exists() and not p.is_dir():
        raise RunDirError(f"{p} is a file, not a directory: give --out a folder")
    if not p.is_dir():
        return
    kind = fmt.marker_kind(p)
    if kind not in (None, "run"):
        raise RunDirError(f"{p} holds a {kind} (its {fmt.MARKER} says so), not a run: "
                          "give --out another folder")
    try:
        entries = {e.name for e in p.iterdir()}
    except OSError as exc:
        raise RunDirError(f"cannot read {p}: {exc.strerror}") from None
    legacy = entries & {fmt.META, fmt.SUMMARY, fmt.CHECKPOINT_STATE, fmt.TIMESERIES}
    if kind is None and entries - {fmt.LOCK} and not legacy:
        shown = ", ".join(sorted(entries)[:3]) + (", ..." if len(entries) > 3 else "")
        raise RunDirError(f"{p} is not empty ({shown}) and is not a run directory: refusing "
                          "to write a run among other files; give --out a new or empty folder")


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunDir:
    """One run's output directory; use as a context manager to hold its lock."""

    def __init__(self, path: Path, force: bool = False, resume: bool = False):
        self.path = Path(path)
        self.force, self.resume = force, resume
        self._locked = False

    # -- lifetime ---------------------------------------------------------------------
    def __enter__(self) -> "RunDir":
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def open(self) -> None:
        """Create (or re-enter, with ``resume``) the directory and take its lock.

        A new or empty folder becomes a run directory (marked with
        :data:`analysis.kernel.runformat.MARKER`); an existing one must be a run directory (marked,
        or holding a run from before markers); any other non-empty folder is refused, so
        a run never mixes its files with others (nor ``make clean`` deletes them)."""
        p = self.path
        usable_as_run_dir(p)
        try:
            fmt.make_output_dir(p, "run")
        except OSError as exc:
            raise RunDirError(f"cannot create run directory {p}: {exc.strerror}") from None
        if not os.access(p, os.W_OK):
            raise RunDirError(f"run directory {p} is not writable")
        self._take_lock()
        if fmt.marker_kind(p) is None:
            try:
                fmt.mark(p, "run")
            except OSError as exc:
                self.release()
                raise RunDirError(f"cannot write in {p}: {exc.strerror}") from None
        has_output = any((p / n).exists() for n in (fmt.TIMESERIES, fmt.SUMMARY,
                                                    fmt.CHECKPOINT_STATE))
        if has_output and not (self.force or self.resume):
            self.release()
            raise RunDirError(f"{p} already holds a run; use --resume to continue it or "
                              "--force to start over (or --out to write elsewhere)")
        if self.resume and not (p / fmt.CHECKPOINT_STATE).exists():
            self.release()
            raise RunDirError(f"nothing to resume in {p}: no {fmt.CHECKPOINT_STATE}")
        if self.force and not self.resume:
            for name in fmt.RUN_OUTPUTS:
                (p / name).unlink(missing_ok=True)
            snaps = p / fmt.SNAPSHOT_DIR
            if snaps.is_dir():
                for f in snaps.iterdir():
                    f.unlink()

    def _take_lock(self) -> None:
        lock = self.path / fmt.LOCK
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(lock.read_text().split()[0])
                except (ValueError, IndexError, OSError):
                    pid = -1
                if pid > 0 and pid != os.getpid() and _pid_alive(pid):
                    raise RunDirError(f"{self.path} is in use by another run (pid {pid}, "
                                      f"lock {lock})") from None
                lock.unlink(missing_ok=True)  # stale: its owner is gone
                continue
            except OSError as exc:
                raise RunDirError(f"cannot write in {self.path}: {exc.strerror}") from None
            with os.fdopen(fd, "w") as fh:
                fh.write(f"{os.getpid()} {socket.gethostname()} {now()}\n")
            self._locked = True
            return
        raise RunDirError(f"cannot take the lock {lock}")

    def release(self) -> None:
        if self._locked:
            (self.path / fmt.LOCK).unlink(missing_ok=True)
            self._locked = False

    # -- files ------------------------------------------------------------------------
    def file(self, name: str) -> Path:
        return self.path / name

    def write_text(self, name: str, text: str) -> None:
        write_atomic(self.path / name, text)

    def write_json(self, name: str, obj: Any) -> None:
        write_json(self.path / name, obj)

    def digest(self, names: tuple[str, ...], last_step: int) -> dict[str, Any]:
        """What the CSV files ``names`` hold up to ``last_step`` (:func:`csv_digest`), and
        the snapshot files ``snapshots.csv`` lists until then: what a checkpoint vouches
        for, so that a resume can check it."""
        files = {n: csv_digest(self.file(n), last_step) for n in names}
        files["snapshot_files"] = snapshot_files(self.file(fmt.SNAPSHOTS), last_step)
        return files

    def verify(self, digest: dict[str, Any] | None, last_step: int) -> None:
        """Raise :class:`RunDirError` (one line) unless the run's files still hold what
        the checkpoint at ``last_step`` recorded (``digest``; None: a checkpoint from
        before digests, taken on trust)."""
        if not digest:
            return
        problems = []
        for name, want in digest.items():
            if name == "snapshot_files":
                gone = [f for f in want if not self.file(f).is_file()]
                if gone:
                    problems.append(f"{len(gone)} of the {len(want)} snapshots it lists "
                                    f"are missing ({gone[0]}{', ...' if len(gone) > 1 else ''})")
                continue
            have = csv_digest(self.file(name), last_step)
            if have["rows"] != want["rows"]:
                problems.append(f"{name} has {have['rows']} of the {want['rows']} rows up to "
                                f"step {last_step}")
            elif have["sha256"] != want["sha256"]:
                problems.append(f"{name} was changed since (its rows up to step "
                                f"{last_step} differ)")
        if problems:
            raise RunDirError(f"cannot resume {self.path}: {'; '.join(problems)}, so the "
                              f"checkpoint at step {last_step} does not match the run's files; "
                              "start over with --force")

    def snapshot_path(self, step: int) -> Path:
        d = self.path / fmt.SNAPSHOT_DIR
        d.mkdir(exist_ok=True)
        return d / fmt.snapshot_name(step)


def update_meta(rd: "RunDir", **fields: Any) -> None:
    """Add ``fields`` to the run's ``meta.json`` (written whole, atomically)."""
    try:
        info = read_json(rd.file(fmt.META))
    except (OSError, ValueError):
        info = {}
    rd.write_json(fmt.META, {**(info if isinstance(info, dict) else {}), **fields})


def meta(scene_path: Path, argv: Iterable[str] | None = None) -> dict[str, Any]:
    """Provenance of a run: code version, Evolver version, machine, command."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                                  text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.TimeoutExpired):
            return ""

    binary = evolver_binary()
    version_file = binary.parent / "VERSION"
    if version_file.exists():
        evolver_version = version_file.read_text().strip().splitlines()[0]
    else:
        try:
            out = subprocess.run([str(binary), "-V"], capture_output=True, text=True, timeout=10)
            evolver_version = next((ln for ln in out.stdout.splitlines() if "Version" in ln), "")
        except (OSError, subprocess.TimeoutExpired):
            evolver_version = "unknown"
    return {
        "format_version": fmt.FORMAT_VERSION,
        "scene": str(scene_path),
        "git_commit": git("rev-parse", "HEAD"),
        "git_dirty": bool(git("status", "--porcelain", "--untracked-files=no")),
        "evolver": str(binary),
        "evolver_version": evolver_version,
        "host": socket.gethostname(),
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "command": " ".join(argv if argv is not None else sys.argv),
        "start": now(),
    }


class CsvLog:
    """A CSV file appended row by row (flushed every ``flush_every`` rows)."""

    def __init__(self, path: Path, columns: list[str], flush_every: int = 50,
                 keep_until_step: int | None = None):
        self.path, self.columns = path, columns
        self.flush_every = flush_every
        if keep_until_step is not None and path.exists():
            truncate_csv(path, keep_until_step)
            self._fh = open(path, "a", newline="", encoding="utf-8")
        else:
            self._fh = open(path, "w", newline="", encoding="utf-8")
            self._fh.write(",".join(columns) + "\n")
        self._writer = csv.writer(self._fh, lineterminator="\n")
        self._pending = 0

    def write(self, row: dict[str, Any]) -> None:
        self._writer.writerow([_fmt(row.get(c)) for c in self.columns])
        self._pending += 1
        if self._pending >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        self._fh.flush()
        self._pending = 0

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def truncate_csv(path: Path, last_step: int) -> None:
    """Keep the header and the rows up to ``step == last_step``.

    Stops at the first row that is not whole (a run killed mid-write leaves a cut
    line), whose step goes backwards, or that is past ``last_step``.
    """
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return
    head, body = rows[0], rows[1:]
    k = head.index("step")
    kept, previous = [], -1
    for r in body:
        try:
            step = int(r[k])
        except (ValueError, IndexError):
            break
        if len(r) != len(head) or step < previous or step > last_step:
            break
        kept.append(r)
        previous = step
    write_atomic(path, _csv_text([head] + kept))


#: Columns a run fills in after their rows were written (when ``t_p`` is known): not
#: part of a checkpoint's digest.
FILLED_LATER = ("t_minus_tp",)


def csv_digest(path: Path, last_step: int) -> dict[str, Any]:
    """The rows of a run's CSV file up to ``step == last_step`` (a missing file has
    none): their count and the SHA-256 of their text, without the columns filled in
    later (:data:`FILLED_LATER`)."""
    h = hashlib.sha256()
    rows = 0
    if not path.is_file():
        return {"rows": 0, "sha256": h.hexdigest()}
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        head = next(reader, [])
        keep = [i for i, c in enumerate(head) if c not in FILLED_LATER]
        k = head.index("step") if "step" in head else None
        h.update(",".join(head[i] for i in keep).encode())
        for r in reader:
            try:
                if k is None or int(r[k]) > last_step:
                    break
            except (ValueError, IndexError):
                break
            h.update(("\n" + ",".join(r[i] for i in keep if i < len(r))).encode())
            rows += 1
    return {"rows": rows, "sha256": h.hexdigest()}


def snapshot_files(index: Path, last_step: int) -> list[str]:
    """The snapshot files (relative to the run directory) ``snapshots.csv`` lists up to
    ``last_step``."""
    if not index.is_file():
        return []
    with open(index, newline="", encoding="utf-8") as fh:
        out = []
        for r in csv.DictReader(fh):
            try:
                if int(r["step"]) > last_step:
                    break
            except (KeyError, TypeError, ValueError):
                break
            out.append(r["file"])
    return out


def fill_since_pinch(path: Path, t_pinch: float) -> None:
    """Set the column ``t_minus_tp = t - t_pinch`` on every row of a CSV with a ``t``
    column (rows written before the pinch was known have it empty)."""
    if not path.exists():
        return
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return
    head = rows[0]
    kt, kp = head.index("t"), head.index("t_minus_tp")
    for r in rows[1:]:
        if r and r[kt] != "":
            r[kp] = repr(float(r[kt]) - t_pinch)
    write_atomic(path, _csv_text(rows))


def _csv_text(rows: list[list[str]]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()
