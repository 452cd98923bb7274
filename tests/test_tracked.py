"""The per-step export of the SPB's neighbourhood (orchestrate/evolver/tracked.py): its
positions go into the last mesh, every other row and array kept; a file of the wrong
size is refused naming what was expected."""

import numpy as np
import pytest

from orchestrate.evolver.export import ExportError
from orchestrate.evolver.tracked import Tracked, read_tracked
from orchestrate.physics.catenoid import catenoid
from orchestrate.physics.mesh import Domain, catenoid_mesh


def test_a_tracked_export_goes_into_the_last_mesh(tmp_path):
    mesh = catenoid_mesh(catenoid(0.6), Domain(frozenset("xz"), 0.004), 0.1)
    index = np.array([1, 4, 7])
    tracked = Tracked(index, mesh.ids[index])
    new = mesh.points[index] + 0.25
    path = tmp_path / "export.bin"
    np.concatenate([[3.0], np.column_stack([new, np.zeros(3)]).ravel()]).tofile(path)
    got = read_tracked(path, mesh, tracked)
    np.testing.assert_array_equal(got.points[index], new)
    others = np.setdiff1d(np.arange(len(mesh.points)), index)
    np.testing.assert_array_equal(got.points[others], mesh.points[others])
    assert got.faces is mesh.faces and mesh.points[1, 0] != new[0, 0]
    np.array([2.0, 1.0, 2.0]).tofile(path)
    with pytest.raises(ExportError, match="expected 3 tracked vertices"):
        read_tracked(path, mesh, tracked)
