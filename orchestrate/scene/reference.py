"""The scene reference: every key of a scene file, its default, what it expects (range and
unit) and what each resolution preset sets, written from the schema itself
(:mod:`orchestrate.scene.sections`, :data:`orchestrate.scene.load.PRESETS`), so that
the page cannot drift from the code::

    python -m orchestrate.scene.reference > docs/scene-keys.md

``tests/test_docs.py`` holds the committed page equal to this output.
"""

from __future__ import annotations

import dataclasses
import sys
from fractions import Fraction
from typing import Any

from orchestrate.scene.friction import TABLE_HEADER, TERM_EXPECT
from orchestrate.scene.load import PRESETS
from orchestrate.scene.sections import SECTIONS, TOP_KEYS, Scene

COMMAND = "python -m orchestrate.scene.reference > docs/scene-keys.md"
#: Above each table: its values are the schema's, not measurements (analysis/numbers.py).
EXACT = "<!-- exact: the schema's defaults and ranges, not measurements -->"

#: What the top-level keys mean (their types are :data:`TOP_KEYS`).
TOP_MEANING = {
    "name": "the run's name, and its directory runs/<name>/; a plain file name (letters, "
            "digits and . _ - + = , @, not starting with . or -). Default: the file name",
    "description": "free text, copied into the run's records",
    "preset": "the resolution preset whose [mesh], [time], [relax] values fill in the keys "
              f"the scene does not give: {', '.join(repr(p) for p in PRESETS)} (table below)",
    "template": "the Jinja template in templates/ the starting .fe is rendered from. "
                "Default: by geometry (catenoid.fe.j2, hemicatenoid.fe.j2 with a [plate], "
                "tube_catenoid.fe.j2 with [rings] tube_radius > 0, ring_rod.fe.j2)",
    "datafile": "an Evolver datafile to start from instead of the rendered one (relative "
                "to the scene file); its PARAMETERs thick, zring and tuber replace "
                "plate.thickness, geometry.half_separation and rings.tube_radius",
}
#: Sections whose presence is an effect (absent: not simulated).
OPTIONAL = {"plate": "its presence makes a hemicatenoid (the wall: the plane y = t/2)",
            "rod": "the wall of a ring_rod film (the cylinder)",
            "rings": "with tube_radius > 0, the catenoid's rings are wires of finite "
                     "thickness (tori) and the wall is the top tube (a static solve, "
                     "stored above the mirror z = 0)",
            "frame": "the contour of a fixed frame (geometry.kind = \"frame\")",
            "friction": "its presence makes the run dynamic (without it: a static solve)"}


def _value(v: Any) -> str:
    """A value as a scene file writes it."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (str, Fraction)):
        return f'"{v}"'
    if isinstance(v, tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _preset_value(preset: str, section: str, key: str, default: Any) -> Any:
    return PRESETS[preset].get(section, {}).get(key, default)


def section_table(section: str) -> list[str]:
    """The Markdown table of one section's keys."""
    cls = SECTIONS[section]
    lines = [EXACT, "| key | default | expects |", "|---|---|---|"]
    for f in dataclasses.fields(cls):
        if f.metadata.get("derived") or f.metadata.get("internal"):
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        value = {p: _preset_value(p, section, f.name, default) for p in PRESETS}
        shown = f"`{_value(value['standard'])}`"
        others = [f"{p} `{_value(v)}`" for p, v in value.items()
                  if p != "standard" and v != value["standard"]]
        if others or value["standard"] != default:
            shown += " (" + ", ".join(others) + ("; " if others else "") + \
                f"schema `{_value(default)}`)"
        lines.append(f"| `{f.name}` | {_cell(shown)} | {_cell(f.metadata['expect'])} |")
    return lines


def friction_law_keys() -> list[str]:
    """The keys of a sum of powers and of a table (read by orchestrate.scene.friction)."""
    return ["",
            "Instead of one power (`exponent` with `v0`, or `gamma`, `eta`, `prefactor`), the "
            "law may be a sum of powers or a measured table (both need `gamma`, `eta` and "
            "`geometry.ring_radius` in metres; every time is then in seconds):",
            "",
            "| key | expects |", "|---|---|",
            f"| `[[friction.terms]]` `prefactor` | {_cell(TERM_EXPECT['prefactor'])} |",
            f"| `[[friction.terms]]` `exponent` | {_cell(TERM_EXPECT['exponent'])}; distinct "
            "exponents |",
            f"| `table` | a CSV file (relative to the scene file) with the header "
            f"`{','.join(TABLE_HEADER)}`, rows increasing in both columns and reaching "
            "f/gamma = 2 |"]


def presets_table() -> list[str]:
    """What each resolution preset sets."""
    keys = sorted({(s, k) for p in PRESETS.values() for s, t in p.items() for k in t})
    lines = [EXACT, "| key | " + " | ".join(f"`{p}`" for p in PRESETS) + " |",
             "|---|" + "---|" * len(PRESETS)]
    for s, k in keys:
        default = dataclasses.fields(SECTIONS[s])
        schema = next(f.default for f in default if f.name == k)
        lines.append(f"| `{s}.{k}` | " + " | ".join(
            f"`{_value(_preset_value(p, s, k, schema))}`" for p in PRESETS) + " |")
    return lines


def markdown() -> str:
    """The whole page."""
    out = ["# Scene keys",
           "",
           f"<!-- generated by `{COMMAND}`: edit the schema "
           "(orchestrate/scene/sections.py and friends), not this page -->",
           "",
           "Every key a scene file (TOML) may hold, with its default and what it expects. "
           "A scene is validated before any work starts: an unknown key, a wrong type, an "
           "out-of-range value or a contradiction between sections is one error line naming "
           "the file, the key and what was expected. `python -m orchestrate check SCENE` "
           "prints a scene resolved, every default filled in.",
           "",
           "Units: lengths in the ring radius R (except `geometry.ring_radius` itself, in "
           "your length unit: metres when the friction law gives gamma and eta), speeds in "
           "v0, times in R/v0. The default column is what a scene gets under the default "
           "preset, `standard`; where another preset or the bare schema differs, it says so "
           "in brackets.",
           "",
           "## Top-level keys",
           "",
           "| key | expects |", "|---|---|"]
    out += [f"| `{k}` | {'text' if TOP_KEYS[k] is str else TOP_KEYS[k].__name__}: "
            f"{_cell(TOP_MEANING[k])} |" for k in TOP_KEYS]
    out += ["", "## Presets", "",
            "The keys each resolution preset sets; the scene's own keys override them.", ""]
    out += presets_table()
    for section, cls in SECTIONS.items():
        doc = " ".join((cls.__doc__ or "").split()).replace("``", "`")
        out += ["", f"## [{section}]", "", doc]
        if section in OPTIONAL:
            out += ["", f"Optional: {OPTIONAL[section]}."]
        out += [""] + section_table(section)
        if section == "friction":
            out += friction_law_keys()
    return "\n".join(out) + "\n"


def main() -> int:
    sys.stdout.write(markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())


assert set(TOP_MEANING) == set(TOP_KEYS) and Scene  # every top-level key is described
