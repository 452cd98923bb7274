"""Mirroring the stored quarter and extracting the z = 0 cross-section."""

from __future__ import annotations

import numpy as np
import pytest

from analysis import geometry, snapshot
from analysis.load import load_run


def _normals(points, faces):
    t = points[faces]
    return np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])


def test_mirrored_copies_and_orientation():
    pts = np.array([[0.1, 0.2, 0.3], [0.5, 0.2, 0.3], [0.1, 0.7, 0.4]])
    faces = np.array([[0, 1, 2]])
    p, f = geometry.mirrored(pts, faces, ("x", "z"))
    assert p.shape == (12, 3) and f.shape == (4, 3)
    np.testing.assert_allclose(p[3:6], pts * [-1, 1, 1])
    np.testing.assert_allclose(p[9:12], pts * [-1, 1, -1])
    n = _normals(p, f)
    # Orientation kept relative to the film: the y-component (away from the plate) keeps
    # its sign in every copy, since no copy is reflected in y.
    assert np.all(np.sign(n[:, 1]) == np.sign(n[0, 1]))


def test_whole_film_of_a_snapshot(sample_run):
    run = load_run(sample_run)
    snap = run.snapshot(int(run.snapshots["step"].iloc[0]))
    p, f = geometry.whole_film(snap)
    assert len(p) == 4 * len(snap.points) and len(f) == 4 * len(snap.faces)
    assert p[:, 0].min() < 0 < p[:, 0].max() and p[:, 2].min() < 0 < p[:, 2].max()
    assert p[:, 1].min() >= snap.parameters["thick"] / 2 - 1e-12
    p2, _ = geometry.whole_film(snap, both_sides=True)
    assert len(p2) == 2 * len(p) and p2[:, 1].min() < 0


def test_cross_section_is_an_ordered_symmetric_arch(sample_run):
    run = load_run(sample_run)
    pre = run.snapshots[run.snapshots["tau"] < 0]
    for step in pre["step"]:
        snap = run.snapshot(int(step))
        xy = geometry.cross_section(snap)
        half = snap.parameters["thick"] / 2
        assert len(xy) >= 3
        assert xy[0, 1] == pytest.approx(half) and xy[-1, 1] == pytest.approx(half)
        np.testing.assert_allclose(xy[::-1, 0], -xy[:, 0], atol=1e-12)   # mirror image
        assert np.all(np.diff(xy[:, 0]) > 0)                              # ordered in x
        assert np.all(xy[:, 1] >= half - 1e-12)
        assert len(xy) == 2 * snap.on("mirror_z").sum() - 1


def test_no_cross_section_after_the_pinch(sample_run):
    run = load_run(sample_run)
    step = int(run.snapshots.loc[run.snapshots["tau"].idxmax(), "step"])
    assert geometry.cross_section(run.snapshot(step)).shape == (0, 2)


def test_cross_section_of_the_tiny_file(tiny_fe):
    xy = geometry.cross_section(snapshot.read(tiny_fe))
    np.testing.assert_allclose(xy, [[-0.6, 0.005], [0.0, 0.6], [0.6, 0.005]])
