"""Fixtures for the analysis tests: the trimmed sample run and a tiny datafile."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"

#: A hand-written quarter-film datafile: two triangles on the plate and mirror z,
#: one ring vertex given by its angle, comments in both styles.
TINY_FE = """// tiny.fe -- two facets, for the reader's tests
PARAMETER ringr = 1.0  // ring radius
PARAMETER zring = 0.5  // ring height
PARAMETER thick = 0.01 /* plate thickness */

constraint plate
formula: y = thick/2

boundary ring_top parameters 1
x1: ringr*cos(p1)
x2: ringr*sin(p1)
x3: zring

vertices
1  0.6 0.005 0.0  constraints plate mirror_z fixed
2  0.0 0.6 0.0  constraints mirror_x,mirror_z
3  0.7 0.005 0.25  constraints plate
4  1.5707963267948966  boundary ring_top fixed  // (0, 1, 0.5)

edges
1  1 2  constraints mirror_z
2  2 3
3  3 1  constraints plate
4  2 4
5  4 3

faces
1  1 2 3
2  -2 4 5
read
// procedures after `read` are not parsed
"""


@pytest.fixture(scope="session")
def sample_run() -> Path:
    """The trimmed prototype run (n = 2/3, stretch 5 %); read-only."""
    return DATA / "sample_run"


@pytest.fixture()
def run_copy(tmp_path: Path, sample_run: Path) -> Path:
    """A writable copy of the sample run, for tests that break it."""
    dst = tmp_path / "run"
    shutil.copytree(sample_run, dst)
    return dst


@pytest.fixture()
def tiny_fe(tmp_path: Path) -> Path:
    p = tmp_path / "tiny.fe"
    p.write_text(TINY_FE)
    return p
