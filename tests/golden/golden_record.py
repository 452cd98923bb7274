"""Golden reference outputs: what a run of a committed scene gave, kept small and readable
(``tests/golden/<scene>.json``), and the comparison of a fresh run with it.

A reference holds the summary values that matter for its kind of run and a thinned time
series (every k-th row of a few key columns, and the last row; a frame's whole contour),
plus the SHA-256 of the run's whole table with the wall-clock columns removed, and the
*build* it was made on (:func:`build`): the Evolver binary's SHA-256 and the numeric
stack that does the orchestrator's arithmetic (Python, numpy and its SIMD kernels, scipy,
libc, machine).

Two tolerances (:func:`compare`):

* **same build** (every entry of :func:`build` equal): a run is deterministic, so the
  whole table must be bit-identical (its hash); when it is not, every value kept must
  still agree to ``TIGHT`` (relative 1e-9; integers and text exactly), and the test
  says that the run is no longer bit-identical and by how much it moved.
* **another build**: round-off differs, and the adaptive step control, remeshing and
  cuts turn round-off into other steps; the outcome must be the same (status, pinch,
  cuts), times within ``T_TOL`` = 0.010 R/v0 (the error bar the README quotes for
  ``t_p``, 6.338 +- 0.010 R/v0: a build that moved a time by more would move a published
  number), lengths and areas within ``LENGTH_TOL`` (a curve shifted by ``T_TOL`` at the
  largest speed, ``v0``: 0.010 R), counts within ``COUNT_RTOL`` (5 %). The curves are
  compared on their own time axes (interpolated at the reference's times), before the
  pinch, where they are smooth.

Regenerate: ``make golden`` (``python -m pytest tests/golden --save-golden``); never run
by the suite itself.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import platform
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

GOLDEN = Path(__file__).resolve().parent
RECIPE = ("make golden  (= .venv/bin/python -m pytest tests/golden --save-golden): runs "
          "the scene with the current code and rewrites this file; review the diff")

#: Same build: floats to this relative difference (absolute below 1e-12).
TIGHT = 1e-9
#: Another build: times (R/v0), lengths and areas (R, pi R^2), counts (relative).
T_TOL = 0.010
LENGTH_TOL = 0.010
COUNT_RTOL = 0.05
#: Another build: cos Psi (a contact angle's cosine; 0.010 is 0.6 deg at Psi = 90 deg).
COS_TOL = 0.010
#: Another build: the lowest eigenvalue of the area Hessian (1/R^2), relative.
EIG_RTOL = 0.01

#: Rows kept of a time series: about this many, evenly, and the last.
ROWS_KEPT = 40
#: Columns never hashed or compared: wall-clock time.
WALL_CLOCK = ("wall_s", "cpu_s", "evolver_cpu_s", "python_cpu_s", "evolver_wait_s")


@dataclass(frozen=True)
class System:
    """What a reference keeps of one kind of run: summary keys by class, the time-series
    file and its columns (the first is the time), and the column kinds for the loose
    comparison."""

    summary: tuple[str, ...]
    series_file: str | None = None
    series: tuple[str, ...] = ()
    times: frozenset = frozenset()
    counts: frozenset = frozenset()
    cosines: frozenset = frozenset()
    eigen: frozenset = frozenset()
    exact: frozenset = frozenset({"status", "pinched", "kind"})
    #: rows compared across builds: before the pinch (a collapse) or all
    smooth_phase: str | None = None


COLLAPSE = System(
    summary=("status", "pinched", "steps", "t_pinch", "t_end", "area_norm",
             "area_norm_initial", "neck_radius", "cuts_after_pinch", "cut_area_norm",
             "sweeps", "kind"),
    series_file="timeseries.csv",
    series=("t", "step", "phase", "dt", "area_norm", "area_axisym_norm", "neck_radius",
            "theta_ring_deg", "cos_psi_min", "cos_psi_max", "vertices", "facets",
            "relax_iterations", "health"),
    times=frozenset({"t_pinch", "t_end", "t", "dt"}),
    counts=frozenset({"steps", "sweeps", "step", "vertices", "facets", "relax_iterations"}),
    cosines=frozenset({"cos_psi_min", "cos_psi_max"}),
    exact=frozenset({"status", "pinched", "kind", "cuts_after_pinch"}),
    smooth_phase="collapse")

ROD = System(
    summary=("status", "pinched", "steps", "t_end", "area_norm", "area_norm_initial",
             "s_end", "sweeps", "kind"),
    series_file="timeseries.csv",
    series=("t", "step", "dt", "s_min", "s_max", "s_mean", "cos_psi_min", "cos_psi_max",
            "area_norm", "vertices", "facets", "relax_iterations", "health"),
    times=frozenset({"t_end", "t", "dt"}),
    counts=frozenset({"steps", "sweeps", "step", "vertices", "facets", "relax_iterations"}),
    cosines=frozenset({"cos_psi_min", "cos_psi_max"}))

FRAME = System(
    summary=("status", "kind", "area_norm", "cos_psi_min", "cos_psi_max", "lowest_eigenvalue",
             "cos_psi_max_difference", "run_step", "run_t_minus_tp", "run_area_norm",
             "half_separation", "vertices", "facets", "relax_iterations", "stl_triangles"),
    series_file="contour.csv",
    series=("z", "zeta", "cos_psi", "run_cos_psi", "on_ring"),
    times=frozenset({"run_t_minus_tp"}),
    counts=frozenset({"run_step", "vertices", "facets", "relax_iterations", "stl_triangles"}),
    cosines=frozenset({"cos_psi_min", "cos_psi_max", "cos_psi_max_difference", "cos_psi",
                       "run_cos_psi"}),
    eigen=frozenset({"lowest_eigenvalue"}),
    exact=frozenset({"status", "kind", "on_ring"}))

STATIC = System(
    summary=("status", "area_norm", "neck_radius", "lowest_eigenvalue", "cos_psi_min",
             "cos_psi_max", "exact_area_norm", "exact_neck_radius", "vertices", "facets",
             "relax_iterations", "thickness", "half_separation"),
    counts=frozenset({"vertices", "facets", "relax_iterations"}),
    cosines=frozenset({"cos_psi_min", "cos_psi_max"}),
    eigen=frozenset({"lowest_eigenvalue"}))

LAMELLA = System(  # times in h/v0, lengths in h (the lamella's units)
    summary=("status", "steps", "t_end", "area_norm", "area_norm_initial", "outcome",
             "contact_t", "detach_t", "pressure_peak", "pressure_end", "speed_end",
             "area_norm_end", "sweeps", "kind"),
    series_file="timeseries.csv",
    series=("t", "step", "phase", "dt", "pressure", "spb_position", "spb_speed",
            "cos_psi_min", "cos_psi_max", "area_norm", "wrap_deg", "vertices", "facets",
            "relax_iterations", "health"),
    times=frozenset({"t_end", "t", "dt", "contact_t", "detach_t"}),
    counts=frozenset({"steps", "sweeps", "step", "vertices", "facets", "relax_iterations"}),
    cosines=frozenset({"cos_psi_min", "cos_psi_max"}),
    exact=frozenset({"status", "kind", "outcome"}),
    smooth_phase="approach")

SYSTEMS = {"collapse": COLLAPSE, "ring_rod": ROD, "frame": FRAME, "static": STATIC,
           "hele_shaw": LAMELLA}


def system_of(summary: dict) -> str:
    """The kind of run a ``summary.json`` describes (a key of :data:`SYSTEMS`)."""
    if summary.get("kind") in ("ring_rod", "frame", "hele_shaw"):
        return summary["kind"]
    return "static" if "relax_method" in summary else "collapse"


# -- the build -----------------------------------------------------------------------------
def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def numpy_simd() -> list[str]:
    """The SIMD targets numpy dispatches to on this CPU (they can round differently)."""
    try:
        from numpy._core import _multiarray_umath as m
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as m
    return sorted(k for k in getattr(m, "__cpu_dispatch__", ())
                  if m.__cpu_features__.get(k))


def build(evolver: Path) -> dict[str, Any]:
    """What decides the round-off of a run: the Evolver binary and the numeric stack."""
    import scipy

    return {"evolver_sha256": sha256_file(evolver), "python": platform.python_version(),
            "numpy": np.__version__, "numpy_simd": numpy_simd(), "scipy": scipy.__version__,
            "libc": "-".join(platform.libc_ver()), "machine": platform.machine()}


def build_differences(ref: dict, now: dict) -> list[str]:
    return [f"{k}: {ref.get(k)!r} then, {now.get(k)!r} now" for k in sorted(set(ref) | set(now))
            if ref.get(k) != now.get(k)]


# -- reading a run -------------------------------------------------------------------------
def _value(text: str) -> Any:
    """A CSV cell as JSON: int, float, None (empty) or text."""
    if text == "":
        return None
    for cast in (int, float):
        try:
            v = cast(text)
        except ValueError:
            continue
        return None if isinstance(v, float) and math.isnan(v) else v
    return text


def read_table(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def table_sha256(path: Path) -> str:
    """SHA-256 of a CSV with the wall-clock columns removed (the rest as written)."""
    header, rows = read_table(path)
    keep = [i for i, c in enumerate(header) if c not in WALL_CLOCK]
    h = hashlib.sha256()
    for row in [header, *rows]:
        h.update((",".join(row[i] for i in keep) + "\n").encode())
    return h.hexdigest()


def thin(n: int, every: int | None = None) -> tuple[int, list[int]]:
    """``(k, rows)``: every k-th of ``n`` rows (about :data:`ROWS_KEPT`) and the last."""
    k = every or max(1, math.ceil(n / ROWS_KEPT))
    rows = list(range(0, n, k))
    if n and rows[-1] != n - 1:
        rows.append(n - 1)
    return k, rows


def record(run_dir: Path, scene: str, evolver: Path) -> dict[str, Any]:
    """The reference of the run in ``run_dir`` (made from ``runs/<scene>.toml``)."""
    summary = json.loads((run_dir / "summary.json").read_text())
    meta_file = run_dir / "meta.json"
    meta = json.loads(meta_file.read_text()) if meta_file.is_file() else {}
    kind = system_of(summary)
    sys_ = SYSTEMS[kind]
    ref: dict[str, Any] = {
        "scene": f"runs/{scene}.toml", "system": kind, "recipe": RECIPE,
        "made_by": {"git_commit": meta.get("git_commit"), "git_dirty": meta.get("git_dirty"),
                    "evolver_version": meta.get("evolver_version"), "build": build(evolver)},
        "summary": {k: summary.get(k) for k in sys_.summary},
    }
    if sys_.series_file:
        path = run_dir / sys_.series_file
        header, rows = read_table(path)
        col = {c: i for i, c in enumerate(header)}
        every = 1 if kind == "frame" else None
        k, kept = thin(len(rows), every)
        ref["series"] = {"file": sys_.series_file, "rows_total": len(rows), "every": k,
                         "sha256": table_sha256(path), "columns": list(sys_.series),
                         "rows": [[_value(rows[i][col[c]]) for c in sys_.series]
                                  for i in kept]}
    return ref


# -- writing and reading references ----------------------------------------------------------
def path_of(scene: str) -> Path:
    return GOLDEN / f"{scene}.json"


def dumps(ref: dict) -> str:
    """JSON, one list (a time-series row, the columns) per line: small diffs when a
    reference is regenerated."""
    def emit(value: Any, indent: str) -> str:
        if isinstance(value, dict) and value:
            inner = indent + " "
            items = [f"{inner}{json.dumps(k)}: {emit(v, inner)}" for k, v in value.items()]
            return "{\n" + ",\n".join(items) + "\n" + indent + "}"
        if isinstance(value, list) and value and isinstance(value[0], list):
            inner = indent + " "
            return "[\n" + ",\n".join(inner + json.dumps(r) for r in value) + "\n" + indent + "]"
        return json.dumps(value)
    return emit(ref, "") + "\n"


def save(ref: dict, scene: str) -> Path:
    path = path_of(scene)
    path.write_text(dumps(ref), encoding="utf-8")
    return path


def load(scene: str) -> dict:
    return json.loads(path_of(scene).read_text(encoding="utf-8"))


# -- comparing -------------------------------------------------------------------------------
@dataclass
class Verdict:
    """The outcome of a comparison: ``failures`` (the test fails on any), ``notes`` (said,
    not failed: e.g. not bit-identical but within ``TIGHT``) and the mode used."""

    same_build: bool
    failures: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _tight(name: str, ref: Any, now: Any, out: list[str]) -> float:
    """Compare on the same build; returns the relative difference (0 when exact)."""
    if isinstance(ref, float) and isinstance(now, (int, float)) and not isinstance(now, bool):
        d = abs(now - ref)
        rel = d / max(abs(ref), 1e-300)
        if d > max(TIGHT * abs(ref), 1e-12):
            out.append(f"{name}: {now!r}, reference {ref!r} (relative {rel:.2g} > {TIGHT:g})")
        return rel if d else 0.0
    if ref != now:
        out.append(f"{name}: {now!r}, reference {ref!r} (must be equal)")
    return 0.0


def _loose(sys_: System, name: str, ref: Any, now: Any, out: list[str]) -> None:
    """Compare across builds with the tolerance of the quantity's kind."""
    if name in sys_.exact or isinstance(ref, (str, bool)) or ref is None or now is None:
        if ref != now:
            out.append(f"{name}: {now!r}, reference {ref!r} (must be equal on any build)")
        return
    if name in sys_.counts:
        tol, what = max(1.0, COUNT_RTOL * abs(ref)), f"{COUNT_RTOL:.0%}"
    elif name in sys_.eigen:
        tol, what = EIG_RTOL * abs(ref), f"{EIG_RTOL:.0%}"
    elif name in sys_.cosines:
        tol, what = COS_TOL, f"{COS_TOL:g}"
    elif name in sys_.times:
        tol, what = T_TOL, f"{T_TOL:g} R/v0"
    else:
        tol, what = LENGTH_TOL, f"{LENGTH_TOL:g}"
    if not abs(now - ref) <= tol:
        out.append(f"{name}: {now!r}, reference {ref!r} (differs by {abs(now - ref):.3g} > "
                   f"{what}, the other-build tolerance)")


def compare(ref: dict, run_dir: Path, evolver: Path) -> Verdict:
    """Compare the run in ``run_dir`` with the reference ``ref`` (module docstring)."""
    now = record(run_dir, Path(ref["scene"]).stem, evolver)
    same = not build_differences(ref["made_by"]["build"], now["made_by"]["build"])
    v = Verdict(same_build=same)
    if not same:
        v.notes.append("another build than the reference's, loose tolerances: " +
                       "; ".join(build_differences(ref["made_by"]["build"],
                                                   now["made_by"]["build"])))
    sys_ = SYSTEMS[ref["system"]]
    if now["system"] != ref["system"]:
        v.failures.append(f"system: {now['system']!r}, reference {ref['system']!r}")
        return v
    largest = 0.0
    for key, r in ref["summary"].items():
        n = now["summary"].get(key)
        if same:
            largest = max(largest, _tight(f"summary {key}", r, n, v.failures))
        else:
            _loose(sys_, key, r, n, v.failures)
    if "series" in ref:
        rs, ns = ref["series"], now["series"]
        if same:
            largest = max(largest, _series_tight(rs, ns, v))
        else:
            _series_loose(sys_, rs, ns, v)
    if same and largest:
        v.notes.append(f"not bit-identical to the reference; the largest relative change "
                       f"of a value kept is {largest:.2g} (within {TIGHT:g})")
    return v


def _series_tight(rs: dict, ns: dict, v: Verdict) -> float:
    f = rs["file"]
    if rs["sha256"] == ns["sha256"]:
        return 0.0
    v.notes.append(f"{f}: not bit-identical (hash of the table without wall-clock columns)")
    if ns["rows_total"] != rs["rows_total"]:
        v.failures.append(f"{f}: {ns['rows_total']} rows, reference {rs['rows_total']}")
        return 0.0
    _, kept = thin(ns["rows_total"], rs["every"])
    largest = 0.0
    for j, (row, new) in enumerate(zip(rs["rows"], ns["rows"])):
        for c, a, b in zip(rs["columns"], row, new):
            largest = max(largest, _tight(f"{f} row {kept[j]} {c}", a, b, v.failures))
    return largest


def _series_loose(sys_: System, rs: dict, ns: dict, v: Verdict) -> None:
    """Each reference row against the fresh curve interpolated at its time (the first
    column), over the rows of ``sys_.smooth_phase`` (all rows when None)."""
    f, cols = rs["file"], rs["columns"]
    if f == "contour.csv":  # a static solve: its contour row by row
        if ns["rows_total"] != rs["rows_total"]:
            v.failures.append(f"{f}: {ns['rows_total']} rows, reference {rs['rows_total']}")
            return
        for i, (row, new) in enumerate(zip(rs["rows"], ns["rows"])):
            for c, a, b in zip(cols, row, new):
                _loose(sys_, f"{f} row {i} {c}", a, b, v.failures)
        return
    if not math.isclose(ns["rows_total"], rs["rows_total"], rel_tol=COUNT_RTOL):
        v.failures.append(f"{f}: {ns['rows_total']} rows, reference {rs['rows_total']} "
                          f"(more than {COUNT_RTOL:.0%} apart)")

    def rows_of(s: dict) -> list[dict]:
        out = [dict(zip(s["columns"], r)) for r in s["rows"]]
        if sys_.smooth_phase:
            out = [r for r in out if r.get("phase") == sys_.smooth_phase]
        return out

    ref_rows, new_rows = rows_of(rs), rows_of(ns)
    t_new = np.array([r["t"] for r in new_rows], float)
    for r in ref_rows:
        if not t_new.size or not t_new[0] <= r["t"] <= t_new[-1]:
            continue  # beyond the fresh run's smooth part: its end is compared in the summary
        for c in cols:
            if c in ("t", "step", "phase", "dt", "health") or r[c] is None:
                continue
            y = np.array([np.nan if x[c] is None else x[c] for x in new_rows], float)
            ok = np.isfinite(y)
            if ok.sum() < 2:
                continue
            _loose(sys_, f"{f} at t = {r['t']:.6g} {c}", r[c],
                   float(np.interp(r["t"], t_new[ok], y[ok])), v.failures)
