"""Read a run directory written by the orchestrator (read-only).

A run directory holds ``summary.json``, ``scene.toml``, ``timeseries.csv``,
``spb.csv``, ``snapshots.csv`` and ``snapshots/step_XXXXXXX.dmp`` (Evolver dumps).
:func:`load_run` reads the first five, checks the columns and keys the analysis
relies on, and adds one derived column ``tau`` to every table:

    tau = t_minus_tp / time_unit      (t - t_p in R/v0)

where ``time_unit`` (``summary.json``) is ``R/v0`` in the scene's time unit. For a
run that never pinched ``tau = t / time_unit`` (time from the start) and
:attr:`Run.pinched` is false. Lengths stay in ``R``. Every error names the file at
fault.
"""

from __future__ import annotations

import io
import json
import logging
import math
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import pandas as pd

from analysis.kernel import runformat as fmt
from analysis import snapshot as _snapshot
from analysis.units import exponent

log = logging.getLogger(__name__)


class RunError(ValueError):
    """A run directory is missing a file or holds a file the analysis cannot use."""


class OutputError(ValueError):
    """An output folder the analysis must not write into (a run or a sweep directory)."""


def run_directory_holding(path: Path | str) -> Path | None:
    """The run or sweep directory that ``path`` is or lies inside, None if there is none:
    a folder marked as a run or a sweep (:data:`analysis.kernel.runformat.MARKER`), or one
    holding a run's ``summary.json`` or ``timeseries.csv`` (a run from before markers)."""
    path = Path(path).absolute()
    for d in (path, *path.parents):
        if fmt.marker_kind(d) in ("run", "sweep") or (d / fmt.SUMMARY).is_file() \
                or (d / fmt.TIMESERIES).is_file():
            return d
    return None


def refuse_run_directory(out: Path | str, example: str) -> None:
    """Raise :class:`OutputError` when the output folder ``out`` is, or lies inside, a run
    or sweep directory: a run directory holds what its run wrote and nothing else (``run``
    refuses to write among other files, and ``--force`` would leave these behind)."""
    held = run_directory_holding(out)
    if held is not None:
        where = "is" if held == Path(out).absolute() else "lies inside"
        kind = "sweep" if fmt.marker_kind(held) == "sweep" else "run"
        raise OutputError(f"--out {out}: {where} the {kind} directory {held}, which holds what "
                          f"its {kind} wrote and nothing else: give --out another folder, e.g. "
                          f"{example}")


#: What the analysis needs of a run (names from :mod:`analysis.kernel.runformat`, the contract).
SUMMARY_KEYS = fmt.SUMMARY_REQUIRED
TIMESERIES_COLUMNS = tuple(fmt.names(fmt.TIMESERIES_COLUMNS))
SPB_COLUMNS = tuple(fmt.names(fmt.SPB_COLUMNS))
SNAPSHOT_COLUMNS = tuple(fmt.names(fmt.SNAPSHOT_COLUMNS))


@dataclass(frozen=True)
class Run:
    """One run directory, read. Tables carry the extra column ``tau`` (t - t_p, R/v0)."""

    path: Path
    summary: dict
    scene: dict
    timeseries: pd.DataFrame
    spb: pd.DataFrame
    snapshots: pd.DataFrame

    @property
    def friction_law(self) -> str:
        """``"power"`` (one term ``A Ca^n``), ``"sum"`` (of powers) or ``"table"``."""
        return str(self.summary.get("friction_law", "power"))

    @property
    def n_label(self) -> str:
        """The friction law for legends and tables: its exponent as written in
        ``summary.json`` (e.g. ``"2/3"``) for one power; for a sum or a table its
        ``law_label`` and effective exponent (``"0.94 Ca^1/3 + 6.82 Ca^2/3, n_eff 0.5919"``)."""
        if self.friction_law == "power":
            return str(self.summary["n"])
        return f"{self.summary.get('law_label', self.friction_law)}, n_eff {self.summary['n']}"

    @property
    def n(self) -> Fraction:
        """The friction exponent ``n`` as a fraction; for a sum or a table the effective
        exponent ``d ln f / d ln Ca`` at ``f = 2 gamma`` (where the neck closes)."""
        return exponent(self.summary["n"])

    @property
    def pinched(self) -> bool:
        return bool(self.summary["pinched"])

    @property
    def time_unit(self) -> float:
        """``R/v0`` in the scene's time unit."""
        return float(self.summary["time_unit"])

    @property
    def name(self) -> str:
        return self.path.name

    def snapshot_file(self, step: int) -> Path:
        """Path of the snapshot taken at ``step`` (KeyError if there is none)."""
        rows = self.snapshots[self.snapshots["step"] == step]
        if rows.empty:
            raise KeyError(f"{self.path / 'snapshots.csv'}: no snapshot at step {step}")
        return self.path / str(rows["file"].iloc[0])

    def snapshot(self, step: int) -> _snapshot.Snapshot:
        """The film mesh at ``step`` (one quarter, lab frame, lengths in R)."""
        path = self.snapshot_file(step)
        if not path.is_file():
            raise RunError(f"{path}: snapshot listed in snapshots.csv is missing")
        return _snapshot.read(path)

    def nearest_snapshot(self, tau: float) -> pd.Series:
        """The row of ``snapshots`` whose ``tau`` is nearest to ``tau`` (R/v0)."""
        if self.snapshots.empty:
            raise RunError(f"{self.path / 'snapshots.csv'}: no snapshots listed")
        i = (self.snapshots["tau"] - tau).abs().idxmin()
        return self.snapshots.loc[i]


def load_run(path: Path | str) -> Run:
    """Read the run directory ``path`` into a :class:`Run`.

    Raises :class:`RunError` naming the file when a file is missing, unreadable, or
    lacks a key or column listed in ``SUMMARY_KEYS`` / ``*_COLUMNS``.
    """
    path = Path(path)
    if not path.is_dir():
        raise RunError(f"{path}: not a run directory")
    summary = _read_summary(path / fmt.SUMMARY)
    scene = _read_scene(path / fmt.SCENE)
    time_unit = float(summary["time_unit"])
    if not (math.isfinite(time_unit) and time_unit > 0):
        raise RunError(f"{path / 'summary.json'}: time_unit must be a positive number, "
                       f"got {summary['time_unit']!r}")
    try:
        exponent(summary["n"])
    except ValueError as err:
        raise RunError(f"{path / 'summary.json'}: {err}") from None
    pinched = bool(summary["pinched"])
    tables = {}
    for name, cols in ((fmt.TIMESERIES, TIMESERIES_COLUMNS), (fmt.SPB, SPB_COLUMNS),
                       (fmt.SNAPSHOTS, SNAPSHOT_COLUMNS)):
        df = _read_table(path / name, cols)
        df["tau"] = _tau(df, time_unit, pinched, path / name)
        tables[name] = df
    if not pinched:
        log.warning("%s: the run did not pinch; tau is the time from the start (R/v0)", path)
    return Run(path=path, summary=summary, scene=scene, timeseries=tables[fmt.TIMESERIES],
               spb=tables[fmt.SPB], snapshots=tables[fmt.SNAPSHOTS])


def read_system_run(path: Path, kind: str, tables: dict[str, tuple],
                    error: type[ValueError]) -> tuple[dict, dict[str, pd.DataFrame]]:
    """The scene (``scene.toml``) and the CSV ``tables`` (file name -> its required
    columns, ``()`` for none) of a run directory of ``geometry.kind = kind``; ``error``
    (the caller's error class) names a missing file, another kind, or a missing column."""
    try:
        with open(path / fmt.SCENE, "rb") as fh:
            scene = tomllib.load(fh)
        read = {name: pd.read_csv(path / name) for name in tables}
    except FileNotFoundError as exc:
        raise error(f"{exc.filename}: missing (is the run finished?)") from None
    if scene.get("geometry", {}).get("kind") != kind:
        raise error(f"{path / fmt.SCENE}: geometry.kind is not \"{kind}\"")
    for name, cols in tables.items():
        missing = [c for c in fmt.names(cols) if c not in read[name]]
        if missing:
            raise error(f"{path / name}: missing column(s) {', '.join(missing)}")
    return scene, read


def sweep_cases(sweep_dir: Path) -> tuple[dict, list[tuple[str, dict, Path]]]:
    """A sweep directory's ``sweep.json`` and its finished cases: ``(case, values, run
    directory)`` for every case with a ``summary.json``, in the plan's order when
    ``sweep.csv`` gives it (``sweep.json`` sorts by name); the others are logged."""
    meta = json.loads((sweep_dir / fmt.SWEEP_JSON).read_text())
    cases = meta["cases"]
    if (sweep_dir / fmt.SWEEP_CSV).exists():
        order = pd.read_csv(sweep_dir / fmt.SWEEP_CSV).case.tolist()
        cases = {c: cases[c] for c in order if c in cases}
    done = []
    for case, values in cases.items():
        d = sweep_dir / case
        if (d / fmt.SUMMARY).exists():
            done.append((case, values, d))
        else:
            log.warning("%s: no summary.json, skipped", d)
    return meta, done


def _read_summary(file: Path) -> dict:
    try:
        summary = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RunError(f"{file}: missing (is the run finished?)") from None
    except (OSError, json.JSONDecodeError) as err:
        raise RunError(f"{file}: cannot read JSON: {err}") from None
    if not isinstance(summary, dict):
        raise RunError(f"{file}: expected a JSON object")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise RunError(f"{file}: missing key(s) {', '.join(missing)}" +
                       (" (a run written before the format was versioned: run it again)"
                        if "format_version" in missing else ""))
    if summary["format_version"] != fmt.FORMAT_VERSION:
        raise RunError(f"{file}: format_version {summary['format_version']!r}, this analysis "
                       f"reads version {fmt.FORMAT_VERSION} (see analysis/kernel/runformat.py)")
    return summary


def _read_scene(file: Path) -> dict:
    try:
        with open(file, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise RunError(f"{file}: missing") from None
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise RunError(f"{file}: cannot read TOML: {err}") from None


def complete_rows(file: Path) -> bytes:
    """The bytes of a CSV file the orchestrator wrote, up to its last complete row.

    The orchestrator ends every row with a line end, so a file whose last line has none
    was cut while a row was written (a run killed mid-write, a copy cut short): that
    row is dropped, with a warning saying so. A complete row with another number of
    fields than the header means a damaged file: :class:`RunError` names the row.
    """
    try:
        raw = file.read_bytes()
    except FileNotFoundError:
        raise RunError(f"{file}: missing") from None
    except OSError as err:
        raise RunError(f"{file}: cannot read CSV: {err}") from None
    end = raw.rfind(b"\n") + 1
    body, tail = raw[:end], raw[end:]
    lines = body.split(b"\n")[:-1]
    width = lines[0].count(b",") if lines else tail.count(b",")
    rows = [ln for ln in lines[1:] if ln.strip()]
    if body.count(b",") != width * (len(rows) + bool(lines)):
        k = next(i for i, ln in enumerate(rows, start=1) if ln.count(b",") != width)
        raise RunError(f"{file}: data row {k} has {rows[k - 1].count(b',') + 1} fields where "
                       f"the header has {width + 1}: the file is damaged")
    if tail.strip() and lines:
        log.warning("%s: its last row has no line end (%d of %d fields): it was cut while "
                    "being written (a run killed mid-write, or a copy cut short) and is "
                    "ignored", file, tail.count(b",") + 1, width + 1)
    return body if lines else raw


def _read_table(file: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    try:
        df = pd.read_csv(io.BytesIO(complete_rows(file)))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise RunError(f"{file}: cannot read CSV: {err}") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise RunError(f"{file}: missing column(s) {', '.join(missing)}; "
                       f"found {', '.join(map(str, df.columns))}")
    text = fmt.TEXT_COLUMNS  # all other columns are numbers
    for col in df.columns:
        if col in text:
            continue
        if not pd.api.types.is_numeric_dtype(df[col]):
            converted = pd.to_numeric(df[col], errors="coerce")
            bad = converted.isna() & df[col].notna()
            if bad.any():
                row = int(bad.to_numpy().nonzero()[0][0])
                raise RunError(f"{file}: column {col!r}, data row {row + 1}: "
                               f"expected a number, got {df[col].iloc[row]!r}")
            df[col] = converted
    return df


def _tau(df: pd.DataFrame, time_unit: float, pinched: bool, file: Path) -> pd.Series:
    if pinched:
        if df["t_minus_tp"].isna().all() and len(df):
            raise RunError(f"{file}: the run pinched but column t_minus_tp is empty")
        return df["t_minus_tp"] / time_unit
    return df["t"] / time_unit
