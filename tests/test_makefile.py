"""The Makefile: `make smoke` runs exactly the targets `make help` lists (the others named,
each with its reason), user paths with spaces stay one argument, and a target never
overwrites a run directory it did not make."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MAKEFILE = (ROOT / "Makefile").read_text()
#: The listed targets the smoke may leave out, and why (the Makefile says the same).
MAY_NOT_SMOKE = {"test": "CI runs the suite just before the smoke",
                 "clobber": "it deletes the builds the smoke runs on",
                 "golden": "it rewrites the committed references the suite checks",
                 "smoke": "itself"}


def variable(name: str) -> str:
    """A ``NAME := ...`` of the Makefile, its continuation lines joined."""
    m = re.search(rf"^{name}\s*:?=((?:.*\\\n)*.*)$", MAKEFILE, re.M)
    assert m, f"Makefile: no {name}"
    return " ".join(m.group(1).replace("\\\n", " ").split())


def help_targets() -> list[str]:
    """What `make help` lists: the rules with a ``## `` description (its grep)."""
    return re.findall(r"^([a-zA-Z0-9_.-]+):.*## ", MAKEFILE, re.M)


#: What a make above this test (make test, make smoke) passes down, which would change
#: what these makes do: its flags and variables.
INHERITED = ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "MAKEOVERRIDES", "SMOKE", "OUT", "SCENE",
             "SWEEP", "FIT_DATA", "QUICK", "VTK_SCENE")


def make(*args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in INHERITED}
    return subprocess.run(["make", "--no-print-directory", *args], cwd=ROOT, text=True,
                          capture_output=True, timeout=300, env=env)


def test_make_help_lists_the_targets_found_here():
    out = make("help").stdout
    listed = [ln.split()[0] for ln in out.splitlines() if ln.startswith("  ")
              and not ln.startswith("  variables")]
    assert listed == help_targets()


def test_the_smoke_runs_every_listed_target_but_the_named_exceptions():
    smoked, not_smoked = variable("SMOKED").split(), variable("NOT_SMOKED").split()
    assert len(set(smoked)) == len(smoked), "a target smoked twice"
    assert not set(smoked) & set(not_smoked)
    assert set(smoked) | set(not_smoked) == set(help_targets()), \
        (set(help_targets()) - set(smoked) - set(not_smoked),
         set(smoked) | set(not_smoked) - set(help_targets()))
    assert set(not_smoked) <= set(MAY_NOT_SMOKE), set(not_smoked) - set(MAY_NOT_SMOKE)
    for t in not_smoked:                                  # each with its reason
        assert variable(f"WHY_NOT_SMOKED_{t}"), t
    assert smoked[-1] == "clean"                          # last: it deletes the others' output


def test_a_scene_path_with_spaces_stays_one_argument(tmp_path):
    """`make check/render SCENE="my runs/x.toml"` run on that file; `run`, `sweep` and
    `fit` pass it whole (their commands read back from make -n)."""
    folder = tmp_path / "my runs"
    folder.mkdir()
    scene = folder / "x.toml"
    shutil.copy(ROOT / "runs" / "catenoid_static.toml", scene)
    done = make("check", f"SCENE={scene}")
    assert done.returncode == 0, done.stderr
    assert "half_separation = 0.65" in done.stdout
    done = make("render", f"SCENE={scene}")
    assert done.returncode == 0, done.stderr
    assert (folder / "x.fe").is_file()

    # the others (which would run Evolver) say so in their recipes: the variable, quoted,
    # which make exports to the recipe's shell as it did to check's and render's above
    for target, words, var in (("run", "orchestrate run", "SCENE"),
                               ("sweep", "orchestrate sweep", "SWEEP"),
                               ("fit", "analysis fit", "FIT_DATA")):
        value = scene if var == "SCENE" else folder / "e.csv"
        value.touch()
        out = make("-n", target, f"{var}={value}", "QUICK=1").stdout
        line = next(ln for ln in out.splitlines() if words in ln)
        assert f'"${var}"' in shlex.split(line, posix=False), line


@pytest.mark.evolver
def test_a_target_never_overwrites_a_run_it_did_not_make(tmp_path):
    """A run directory made by hand (orchestrate run: its marker does not say "made by
    make") where a target would write is refused in one line and left as it was; one
    that make made is run again when its stamp is out of date."""
    mine = tmp_path / "a" / "catenoid_static"
    mine.mkdir(parents=True)
    (mine / ".spb-output").write_text("run (made by spb-films; make clean removes this "
                                      "directory)\n")
    (mine / "summary.json").write_text('{"status": "ok", "mine": true}')
    before = {p.name: p.read_bytes() for p in mine.iterdir()}
    done = make(f"OUT={tmp_path / 'a'}", f"{mine}/.complete")
    assert done.returncode == 2
    said = [ln for ln in done.stderr.splitlines() if ln.startswith("error:")]
    assert len(said) == 1 and f"{mine} exists and make did not make it" in said[0], said
    assert {p.name: p.read_bytes() for p in mine.iterdir()} == before
    made = tmp_path / "b" / "catenoid_static"
    assert make(f"OUT={tmp_path / 'b'}", f"{made}/.complete").returncode == 0
    assert (made / ".spb-output").read_text().startswith("run (made by make")
    first = (made / "summary.json").stat().st_mtime_ns
    (made / ".complete").unlink()
    again = make(f"OUT={tmp_path / 'b'}", f"{made}/.complete")
    assert again.returncode == 0, again.stderr
    assert (made / "summary.json").stat().st_mtime_ns > first      # run again, by make
