"""The simulated collapse (shapes.collapse) and its icosphere: deterministic, registered, physical, cached."""

from __future__ import annotations

import numpy as np
import pytest

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.shapes.collapse import _hinges, _volume, simulate


@pytest.mark.parametrize("level", [0, 1, 3])
def test_icosphere_is_a_closed_outward_unit_sphere(level):
    V, F = shapes.icosphere(level, radius=2.0)
    assert V.shape == (10 * 4**level + 2, 3) and F.shape == (20 * 4**level, 3)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 2.0)
    edges, hinges = _hinges(F)
    assert len(hinges) == len(edges) == 3 * len(F) // 2  # every edge between two faces: closed, manifold
    X = V[F]
    normals = np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    assert (np.einsum("ij,ij->i", normals, X.mean(axis=1)) > 0).all()
    # the volume converges to the ball's from below
    assert 0.6 * 32 / 3 * np.pi < _volume(V, F) < 4 / 3 * np.pi * 8


@pytest.fixture(scope="module")
def small():
    return simulate(level=2, frames=44)


def test_frames_are_registered_finite_and_deterministic(small):
    frames, F = small
    assert frames.shape == (44, 162, 3) and np.isfinite(frames).all()
    np.testing.assert_array_equal(F, shapes.icosphere(2)[1])
    again, _ = simulate(level=2, frames=44)
    np.testing.assert_array_equal(frames, again)  # bit for bit
    other, _ = simulate(level=2, frames=44, seed=1)
    assert not np.array_equal(frames, other)


def test_the_balloon_falls_lands_and_loses_its_air(small):
    frames, F = small
    keep = 0.3
    volumes = np.array([_volume(x, F) for x in frames])
    assert volumes[-1] == pytest.approx(keep * volumes[0], rel=0.05)
    assert (np.diff(volumes) < 1e-9 * volumes[0]).all()  # the air only leaks
    assert frames[:, :, 2].min() >= 0.0  # the ground holds
    assert frames[0, :, 2].min() == pytest.approx(0.05)  # the drop
    assert frames[-1, :, 2].max() < 0.8 * frames[0, :, 2].max()  # collapsed
    edges, _ = _hinges(F)
    rest = np.linalg.norm(np.diff(frames[0][edges], axis=1)[:, 0], axis=1)
    for x in frames:  # the skin barely stretches
        length = np.linalg.norm(np.diff(x[edges], axis=1)[:, 0], axis=1)
        assert np.abs(length / rest - 1).max() < 0.2


def test_frames_are_cached_by_their_options(tmp_path, monkeypatch):
    monkeypatch.setenv("LIESHAPE_CACHE", str(tmp_path))
    frames, F = shapes.collapse(level=1, frames=5)
    files = list(tmp_path.glob("collapse-*.npz"))
    assert len(files) == 1
    np.testing.assert_array_equal(frames, simulate(level=1, frames=5)[0])
    with np.load(files[0]) as data:
        data["frames"][...]  # readable
    files[0].write_bytes(b"")  # an empty file: simulated again, not an error
    again, F2 = shapes.collapse(level=1, frames=5)
    np.testing.assert_array_equal(again, frames)
    np.testing.assert_array_equal(F2, F)
    shapes.collapse(level=1, frames=6)
    assert len(list(tmp_path.glob("collapse-*.npz"))) == 2  # other options, another file
    assert not list(tmp_path.glob("*.tmp*"))


def test_bad_options_are_refused():
    with pytest.raises(LieshapeError):
        simulate(level=0)
    with pytest.raises(LieshapeError):
        simulate(level=1, frames=1)
    with pytest.raises(LieshapeError):
        simulate(level=1, keep=0.0)
