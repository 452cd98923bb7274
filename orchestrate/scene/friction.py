"""The ``[friction]`` section of a scene: the friction law as data, its checks, its
resolved form and its record in ``summary.json``.

The friction force per unit SPB length over the tension, ``f / gamma``, a function of the
capillary number ``Ca = eta v / gamma``, is declared in one of three ways::

    [friction]                  # one power, f/gamma = A Ca^n, as in the published model
    exponent = "2/3"            # and v0 (default 1), or gamma, eta and prefactor (A)

    [friction]                  # a sum of powers, f/gamma = sum_k A_k Ca^(n_k)
    gamma = 0.035               # N/m
    eta = 0.0096                # Pa s
    [[friction.terms]]
    prefactor = 0.94
    exponent = "1/3"
    [[friction.terms]]
    prefactor = 6.82
    exponent = "2/3"

    [friction]                  # measured pairs, joined by power laws (log-log)
    gamma = 0.035
    eta = 0.0096
    table = "data/friction.csv" # relative to the scene file; header "Ca,f_over_gamma"

The film balances ``f = 2 gamma cos Psi`` (:mod:`analysis.kernel.friction`).

Units. The speed unit ``v0`` is always the extremal speed, where ``f = 2 gamma``
(``Psi = 0``): ``v0 = (gamma/eta) Ca_max``. With one term this is
``(gamma/eta)(2/A)^(1/n)``, or the scene's ``v0`` when gamma and eta are not given, and
nothing else changes. With several terms or a table, gamma and eta are required
(they give ``v0`` in m/s) and so is ``geometry.ring_radius``, in metres: every time
recorded is then in seconds (``t = tau R/v0``) and lengths are in ``R``, so in metres
times ``ring_radius``; the dimensionless ``tau = t v0 / R`` is ``t / time_unit``.
``summary.json`` records which (``units``: ``"SI"`` or ``"scene"``).
"""

from __future__ import annotations

import csv
import dataclasses
import math
from fractions import Fraction
from pathlib import Path
from typing import Any

from analysis.kernel.friction import (MAX_EXPONENT, MIN_EXPONENT, PowerLaw, SumLaw,
                                          TableLaw, parse_exponent)
from orchestrate.scene.sections import Friction, FrictionTerm, Scene, SceneError

#: Keys of the single power law that a sum or a table replaces.
POWER_KEYS = ("exponent", "prefactor", "v0")
TERM_EXPECT = {"prefactor": "a positive number (A_k of f/gamma = sum_k A_k Ca^(n_k))",
               "exponent": f'a rational in [{MIN_EXPONENT}, {MAX_EXPONENT}] such as "2/3"'}
TABLE_HEADER = ("Ca", "f_over_gamma")


def read_terms(value: Any, path: Path) -> tuple[FrictionTerm, ...]:
    """``[[friction.terms]]``: an array of tables, each with ``prefactor`` and ``exponent``."""
    if not isinstance(value, list) or not value or not all(isinstance(t, dict) for t in value):
        raise SceneError(path, "friction.terms", "an array of tables [[friction.terms]], each "
                                                 "with prefactor and exponent", value)
    terms = []
    for k, table in enumerate(value):
        where = f"friction.terms[{k}]"
        unknown = sorted(set(table) - set(TERM_EXPECT))
        if unknown:
            raise SceneError(path, f"{where}.{unknown[0]}", "prefactor or exponent (unknown key: "
                                                            "a typo?)")
        for key in TERM_EXPECT:
            if key not in table:
                raise SceneError(path, f"{where}.{key}", TERM_EXPECT[key] + " (missing)")
        a = table["prefactor"]
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (a > 0 and
                                                                         math.isfinite(a)):
            raise SceneError(path, f"{where}.prefactor", TERM_EXPECT["prefactor"], a)
        try:
            n = parse_exponent(table["exponent"])
        except ValueError:
            n = None
        if n is None or not MIN_EXPONENT <= n <= MAX_EXPONENT:
            raise SceneError(path, f"{where}.exponent", TERM_EXPECT["exponent"],
                             table["exponent"])
        terms.append(FrictionTerm(float(a), n))
    seen = [t.exponent for t in terms]
    if len(set(seen)) < len(seen):
        raise SceneError(path, "friction.terms", "distinct exponents (merge terms of equal "
                                                 "exponent into one)", [str(n) for n in seen])
    return tuple(terms)


def read_table(value: Any, path: Path) -> tuple[str, tuple[tuple[float, float], ...]]:
    """``friction.table``: the CSV file (relative to the scene file) and its rows
    ``(Ca, f/gamma)``, checked as :class:`analysis.kernel.friction.TableLaw` does."""
    expect = (f'CSV file with the header "{",".join(TABLE_HEADER)}" and rows of two '
              "positive numbers")
    if not isinstance(value, str) or not value:
        raise SceneError(path, "friction.table", "a " + expect, value)
    file = Path(value) if Path(value).is_absolute() else path.parent / value
    try:
        with open(file, newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError:
        raise SceneError(path, "friction.table", "an existing " + expect, str(file)) from None
    if not rows or tuple(c.strip() for c in rows[0]) != TABLE_HEADER:
        raise SceneError(path, "friction.table", "a " + expect, f"{file}: first row "
                                                         f"{rows[0] if rows else 'missing'}")
    points = []
    for k, row in enumerate(rows[1:], start=1):
        try:
            ca, f = (float(c) for c in row)
        except ValueError:
            raise SceneError(path, "friction.table", "a " + expect,
                             f"{file}: data row {k} {row}") from None
        points.append((ca, f))
    try:
        TableLaw(tuple(p[0] for p in points), tuple(p[1] for p in points))
    except ValueError as err:
        raise SceneError(path, "friction.table", "a friction table the film can use",
                         f"{file}: {err}") from None
    return str(file.resolve()), tuple(points)


def with_law(friction: Friction, raw: dict, path: Path) -> Friction:
    """``friction`` with the terms or the table of the raw section ``raw`` filled in."""
    changes: dict[str, Any] = {}
    if "terms" in raw:
        changes["terms"] = read_terms(raw["terms"], path)
    if "table" in raw:
        changes["table"], changes["table_points"] = read_table(raw["table"], path)
    return dataclasses.replace(friction, **changes) if changes else friction


def check(scene: Scene, data: dict) -> None:
    """Contradictions in ``[friction]`` (``data``: the parsed scene file), each reported
    against the key at fault."""
    p, f = scene.path, scene.friction
    raw = data.get("friction", {})
    if f.terms and f.table:
        raise SceneError(p, "friction.table", "either [[friction.terms]] or a table, not both")
    if not (f.terms or f.table):
        physical = [k for k in ("gamma", "eta", "prefactor") if getattr(f, k)]
        if physical and len(physical) < 3:
            missing = sorted({"gamma", "eta", "prefactor"} - set(physical))
            raise SceneError(p, f"friction.{missing[0]}", "gamma, eta and prefactor together "
                                                          "(or none of them, and v0)")
        # f.v0 is the v0 they give (orchestrate.scene.load): one given beside them must agree
        if physical and "v0" in raw and not math.isclose(raw["v0"], f.v0, rel_tol=1e-12):
            raise SceneError(p, "friction.v0", "either v0 or (gamma, eta, prefactor), not both "
                                               f"(they give v0 = {f.v0:.6g} m/s)", raw["v0"])
        return
    several = bool(f.table) or len(f.terms) > 1
    what = "a table" if f.table else "[[friction.terms]]"
    for key in POWER_KEYS:
        if key in raw and (key != "v0" or several or f.gamma or f.eta):
            hint = ("the prefactors are the terms'" if key != "v0" else
                    "v0 is the speed where f = 2 gamma, from gamma and eta")
            raise SceneError(p, f"friction.{key}", f"no {key} with {what} ({hint})", raw[key])
    if bool(f.gamma) != bool(f.eta):
        missing = "eta" if f.gamma else "gamma"
        raise SceneError(p, f"friction.{missing}", "gamma and eta together (or neither, with "
                                                   "a single term and v0)")
    if several and not f.gamma:
        raise SceneError(p, "friction.gamma", f"gamma (N/m) and eta (Pa s) with {what}: the "
                                              "law is in Ca = eta v / gamma and they set v0")
    section, key = scene.length_key.split(".")
    if several and key not in data.get(section, {}):
        raise SceneError(p, scene.length_key, f"the length unit in metres with {what} (times are "
                                          "then in seconds)")


def toml_table(friction: Friction) -> dict[str, Any]:
    """The resolved ``[friction]`` section as a table for a TOML writer: the keys that apply
    to its kind of law (``terms`` as an array of tables ``[[friction.terms]]``)."""
    f = friction
    if not (f.terms or f.table):
        return {k: str(v) if isinstance(v, Fraction) else v for k, v in
                ((k, getattr(f, k)) for k in ("exponent", "v0", "gamma", "eta", "prefactor"))}
    out: dict[str, Any] = {}
    if f.gamma:
        out.update(gamma=f.gamma, eta=f.eta)
    elif len(f.terms) == 1:
        out["v0"] = f.v0
    if f.table:
        out["table"] = f.table
    if f.terms:
        out["terms"] = [{"prefactor": t.prefactor, "exponent": str(t.exponent)} for t in f.terms]
    return out


def summary(scene: Scene) -> dict[str, Any]:
    """The friction law's keys of ``summary.json`` (meanings: :mod:`analysis.kernel.runformat`)."""
    f = scene.friction
    law = f.law
    kind = "table" if isinstance(law, TableLaw) else "sum" if isinstance(law, SumLaw) \
        else "power"
    terms = None
    if isinstance(law, SumLaw):
        terms = [{"prefactor": a, "exponent": str(n)}
                 for a, n in zip(law.prefactors, law.exponents)]
    elif isinstance(law, PowerLaw) and law.prefactor:
        terms = [{"prefactor": law.prefactor, "exponent": str(law.exponent)}]
    table = None
    if isinstance(law, TableLaw):
        table = {"file": f.table, "ca": list(law.ca), "f_over_gamma": list(law.f_over_gamma)}
    return {
        "n": law.label if kind == "power" else f"{law.n_effective:.4g}",
        "friction_law": kind, "law_label": law.label if kind != "table" else
        f"table {Path(f.table).name}", "friction_terms": terms, "friction_table": table,
        "ca_max": law.ca_max, "gamma": f.gamma or None, "eta": f.eta or None,
        "units": "SI" if f.gamma else "scene",
    }
