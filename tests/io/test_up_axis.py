"""``io.up_axis``: the spellings, the fixed rotations between up conventions, and the guess on bundled and real
meshes (the bundled shapes are z up; the Sumner horses and camel and the armadillo are y up)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from lieshape import shapes
from lieshape.errors import LieshapeError
from lieshape.io.data import data_dir
from lieshape.io.meshes import read_mesh
from lieshape.io.up_axis import UP_AXES, axis_vector, guess_up, parse_up, rotate, rotation


def test_spellings():
    assert [parse_up(s) for s in ("z", "+Z", " -y", "x")] == ["+z", "+z", "-y", "+x"]
    for bad in ("w", "+-z", "", "zz", "up"):
        with pytest.raises(LieshapeError, match="--up: expected an up axis, one of"):
            parse_up(bad, "--up")


@pytest.mark.parametrize(("a", "b"), list(itertools.product(UP_AXES, UP_AXES)))
def test_rotations_are_exact_proper_and_take_up_to_up(a, b):
    R = rotation(a, b)
    assert set(np.unique(R)) <= {-1.0, 0.0, 1.0}
    np.testing.assert_array_equal(R @ R.T, np.eye(3))
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_array_equal(R @ axis_vector(a), axis_vector(b))
    np.testing.assert_array_equal(rotation(b, a), R.T)  # the way back is the inverse


def test_the_gltf_and_blender_conventions():
    """z up -> y up is (x, y, z) -> (x, z, -y) (glTF export); y up -> z up its inverse (Blender's import)."""
    p = np.array([[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(rotate(p, "+z", "+y"), [[1.0, 3.0, -2.0]])
    np.testing.assert_array_equal(rotate(p, "+y", "+z"), [[1.0, -3.0, 2.0]])
    assert rotate(p, "+y", "y") is not None and np.array_equal(rotate(p, "-x", "-x"), p)


@pytest.mark.parametrize("name", ["bar", "cylinder", "capsule", "spiky_plane", "helix", "tet_bar"])
def test_bundled_meshes_are_guessed_z_up(name):
    V, F = getattr(shapes, name)()
    up, reason = guess_up(V, F)
    assert up == "+z", reason


@pytest.mark.parametrize("up", ["+y", "-y", "+x", "-z"])
def test_the_spiky_plane_turned_any_way(up):
    """An open height field is recognised by its normals whichever way it is turned."""
    V, F = shapes.spiky_plane()
    assert guess_up(rotate(V, "+z", up), F).up == up


def test_a_bar_written_y_up_is_guessed_y_up():
    V, F = shapes.bar()
    assert guess_up(rotate(V, "+z", "+y"), F).up == "+y"
    assert guess_up(rotate(V, "+z", "+x"), F).up == "+x"


REAL = [
    "sumner/horse-gallop/0001.obj",
    "sumner/horse-gallop/0020.obj",
    "sumner/horse-poses/horse-01.obj",
    "sumner/horse-poses/horse-07.obj",
    "sumner/camel_ref.obj",
    "meshes/armadillo-86k.obj",
]


@pytest.mark.parametrize("rel", [pytest.param(rel, marks=pytest.mark.data(rel)) for rel in REAL])
@pytest.mark.filterwarnings("ignore:.*repaired")  # the camel has 14 duplicate faces
def test_real_meshes_are_guessed_y_up(rel):
    V, F = read_mesh(data_dir() / rel, repair=True)
    up, reason = guess_up(V, F)
    assert up == "+y", reason
