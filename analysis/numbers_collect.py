"""Rebuilding an artefact of :mod:`analysis.numbers` from the run and benchmark outputs it
names: ``python -m analysis.numbers collect NAME`` reads the ``collect`` recipe of
``docs/numbers/NAME.json``, reads the outputs, and writes the artefact back with the
commit and machine that made them (from the runs' ``meta.json`` where there is one,
else this checkout and this host).

Recipes (``collect.kind``):

* ``summaries``: one row per run directory of ``runs``; each column ``[header, expr]``
  with ``expr`` one of ``name`` (the directory's name), ``KEY`` (a ``summary.json``
  key, or two keys' ``KEY-KEY``, ``KEY+KEY``, ``KEY/KEY``), ``scene:SECTION.KEY`` (of
  ``scene.toml``) or ``qoi:KEY`` (of :func:`analysis.accuracy.qois`), each optionally
  ``|FORMAT`` (Python's format mini-language) and ``|FORMAT|TEXT`` (the text when the
  value is missing);
* ``json_table``: one row per entry of the list ``list`` in the JSON file ``file``,
  columns ``[header, "KEY|FORMAT"]``;
* ``md_table``: the ``index``-th Markdown table of ``file``, whole or the columns
  ``[header, header in the file]``; ``runs``, if given, the run directories it was made
  from (for the provenance).

``quotes``: ``{key: [file, regex]}``, the regex's first group in that file.
"""

from __future__ import annotations

import datetime
import json
import os
import re
import socket
import subprocess
import tomllib
from pathlib import Path
from typing import Any

from analysis.kernel import runformat as fmt
from analysis.numbers import NUMBERS, ROOT


def _format(value: Any, spec: str, missing: str) -> str:
    if value is None or (isinstance(value, float) and value != value):
        return missing
    return format(value, spec) if spec else str(value)


def _expr(run: Path, expr: str, cache: dict) -> str:
    what, spec, missing = (expr.split("|") + ["", "-"])[:3]
    if what == "name":
        return f"`{run.name}`"
    if what.startswith("scene:"):
        if "scene" not in cache:
            cache["scene"] = tomllib.loads((run / fmt.SCENE).read_text(encoding="utf-8"))
        value: Any = cache["scene"]
        for part in what[6:].split("."):
            value = value.get(part) if isinstance(value, dict) else None
        return _format(value, spec, missing)
    if what.startswith("qoi:"):
        if "qoi" not in cache:
            from analysis.accuracy import qois
            cache["qoi"] = qois(run)
        return _format(cache["qoi"].get(what[4:]), spec, missing)
    if "summary" not in cache:
        cache["summary"] = json.loads((run / fmt.SUMMARY).read_text(encoding="utf-8"))
    summary = cache["summary"]
    pair = re.fullmatch(r"(\w+)([-+/])(\w+)", what)  # two keys' difference, sum, ratio
    if pair and summary.get(pair[1]) is not None and summary.get(pair[3]) is not None:
        a, b = summary[pair[1]], summary[pair[3]]
        return _format(a / b if pair[2] == "/" else a + b if pair[2] == "+" else a - b,
                       spec, missing)
    return _format(summary.get(what), spec, missing)


def summaries(recipe: dict, root: Path) -> tuple[list[str], list[list[str]]]:
    cols = recipe["columns"]
    rows = []
    for run in recipe["runs"]:
        cache: dict = {}
        rows.append([_expr(root / run, expr, cache) for _, expr in cols])
    return [c[0] for c in cols], rows


def json_table(recipe: dict, root: Path) -> tuple[list[str], list[list[str]]]:
    data = json.loads((root / recipe["file"]).read_text(encoding="utf-8"))
    cols = recipe["columns"]
    rows = []
    for entry in data[recipe["list"]]:
        rows.append([_format(entry.get(e.split("|")[0]), *(e.split("|") + ["", "-"])[1:3])
                     for _, e in cols])
    return [c[0] for c in cols], rows


def markdown_tables(text: str) -> list[list[list[str]]]:
    """Every Markdown table of ``text``: rows of stripped cells, the header first."""
    tables, current = [], []
    for line in text.splitlines() + [""]:
        s = line.strip()
        if s.startswith("|"):
            if not s.startswith("|---"):
                current.append([c.strip() for c in re.split(r"(?<!\\)\|", s.strip("|"))])
        elif current:
            tables.append(current)
            current = []
    return tables


def md_table(recipe: dict, root: Path) -> tuple[list[str], list[list[str]]]:
    table = markdown_tables((root / recipe["file"]).read_text(encoding="utf-8"))[recipe["index"]]
    head, rows = table[0], table[1:]
    if "columns" not in recipe:
        return head, rows
    keep = [head.index(src) for _, src in recipe["columns"]]
    return [c[0] for c in recipe["columns"]], [[r[k] for k in keep] for r in rows]


COLLECTORS = {"summaries": summaries, "json_table": json_table, "md_table": md_table}


def _machine(host: str) -> str:
    """The host's name, with this machine's core count when it is this machine."""
    return f"{host} ({os.cpu_count()} cores)" if host == socket.gethostname() else host


def provenance(recipe: dict, root: Path) -> dict:
    """Commit, machine and date of the outputs, from the ``meta.json`` of the recipe's
    ``runs`` when they have one (dirty if any run was made from a tree with uncommitted
    changes; every commit named if they differ), else this checkout and this host."""
    metas = [json.loads((root / r / fmt.META).read_text(encoding="utf-8"))
             for r in recipe.get("runs", []) if (root / r / fmt.META).is_file()]
    metas = [m for m in metas if m.get("git_commit")]
    if metas:
        commits = sorted({m["git_commit"] for m in metas})
        out = {"how": "measured", "commit": metas[0]["git_commit"],
               "dirty": any(m.get("git_dirty") for m in metas),
               "machine": ", ".join(sorted({_machine(m.get("host", "unknown")) for m in metas})),
               "date": max(str(m.get("end") or m.get("start") or "") for m in metas)}
        if len(commits) > 1:
            out["note"] = "runs from commits " + ", ".join(c[:10] for c in commits)
        return out

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], capture_output=True, text=True, cwd=root).stdout

    return {"how": "measured", "commit": git("rev-parse", "HEAD").strip(),
            "dirty": bool(git("status", "--porcelain", "--untracked-files=no").strip()),
            "machine": _machine(socket.gethostname()),
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def collect(name: str, numbers: Path = NUMBERS, root: Path = ROOT) -> Path:
    """Rebuild ``numbers/NAME.json`` from the outputs its recipe names."""
    path = numbers / f"{name}.json"
    art = json.loads(path.read_text(encoding="utf-8"))
    recipe = art.get("collect")
    if not recipe:
        raise ValueError(f"{path}: no collect recipe: its numbers were written by hand from "
                         f"{', '.join(art.get('sources', []))}; update them from there")
    cols, rows = COLLECTORS[recipe["kind"]](recipe, root)
    quotes = dict(art.get("quotes", {}))
    for key, (file, pattern) in recipe.get("quotes", {}).items():
        m = re.search(pattern, (root / file).read_text(encoding="utf-8"))
        if not m:
            raise ValueError(f"{root / file}: no match for {pattern!r} (quote {key})")
        quotes[key] = m[1]
    prov = provenance(recipe, root)
    if recipe.get("note"):
        prov["note"] = "; ".join(filter(None, [prov.get("note"), recipe["note"]]))
    art.update(columns=cols, rows=rows, provenance=prov)
    if quotes:
        art["quotes"] = quotes
    path.write_text(json.dumps(art, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path
