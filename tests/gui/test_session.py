"""The handle session's editing comforts and selections: redo and the named history, pivots kept in the handles
JSON, growing / shrinking by geodesic distance (round, unlike rings), mirrored handles."""

from __future__ import annotations

import numpy as np
import pytest

from _surfaces import grid, icosphere
from lieshape.deform.handles import parse_handles
from lieshape.errors import LieshapeError
from lieshape.gui.session import HandleSession


@pytest.fixture
def plane():
    V, F = grid(30, jitter=0.25)
    return V, F, V[F].mean(axis=1)


def _nearest(C, p) -> int:
    return int(np.argmin(np.linalg.norm(C - p, axis=1)))


def test_redo_history_and_go_to(plane):
    V, F, C = plane
    s = HandleSession(V, F)
    s.add_handle([_nearest(C, [-0.5, 0, 0])])
    s.add_handle([_nearest(C, [0.5, 0, 0])], fixed=False)
    s.set_motion(angle_deg=90.0)
    done, undone = s.history()
    assert done == ["add handle 1", "add handle 2", "motion of handle 2"] and undone == []
    assert s.undo() and s.undo()
    assert len(s.handles) == 1 and s.history() == (["add handle 1"], ["add handle 2", "motion of handle 2"])
    assert s.redo() and len(s.handles) == 2 and s.handles[1].angle_deg == 0
    assert s.redo() and s.handles[1].angle_deg == 90 and not s.redo()
    s.go_to(1)
    assert len(s.handles) == 1
    s.go_to(3)
    assert s.handles[1].angle_deg == 90
    s.go_to(2)
    s.set_fixed(True)  # a new change drops what was undone
    assert not s.can_redo() and s.history()[0][-1] == "fixed handle 2"
    with pytest.raises(LieshapeError):
        s.go_to(9)


def test_pivot_keeps_the_pose_and_is_saved(plane):
    V, F, C = plane
    s = HandleSession(V, F)
    s.add_handle(np.flatnonzero(np.linalg.norm(C - [0.5, 0, 0], axis=1) < 0.2), fixed=False)
    s.set_motion(axis=[0, 0, 1], angle_deg=30.0, translate=[0, 0, 0.1])
    before = s.handles[0].matrix()
    s.set_pivot([0.2, 0.3, 0.0])
    np.testing.assert_allclose(s.handles[0].matrix(), before, atol=1e-12)
    np.testing.assert_allclose(s.handles[0].center, [0.2, 0.3, 0.0])
    s.set_motion(angle_deg=90.0, translate=[0, 0, 0])
    p = np.array([0.2, 0.3, 0.0, 1.0])
    np.testing.assert_allclose(s.handles[0].matrix() @ p, p, atol=1e-12)  # the pivot stays put
    s.grow_by(0.1)
    np.testing.assert_allclose(s.handles[0].center, [0.2, 0.3, 0.0])  # a placed pivot survives growing
    s.set_motion(angle_deg=0.0)
    data = s.to_json()
    assert data["handles"][0]["rotate"]["center"] == [0.2, 0.3, 0.0]  # saved before the handle turns
    parsed = parse_handles(data, len(F), 9, s.centroid)
    np.testing.assert_allclose(parsed[0].motion.matrix(), s.handles[0].motion().matrix())
    t = HandleSession(V, F)
    t.load_json(data)
    assert t.handles[0].pivot_set
    np.testing.assert_allclose(t.handles[0].center, [0.2, 0.3, 0.0])
    with pytest.raises(LieshapeError):
        s.set_pivot([np.nan, 0, 0])


def test_grow_by_distance_is_round_and_rings_are_not(plane):
    V, F, C = plane
    h = 2.0 / 30
    s = HandleSession(V, F)
    f = _nearest(C, [0, 0, 0])
    s.add_handle([f])
    s.grow_by(0.4)
    el = s.handles[0].elements
    e = np.linalg.norm(C - C[f], axis=1)
    assert set(np.flatnonzero(e < 0.4 - h)) <= set(el) and e[el].max() < 0.4 + 2 * h
    r = HandleSession(V, F)
    r.add_handle([f])
    r.grow(int(round(0.4 / h)))
    spread = lambda els: e[np.setdiff1d(np.arange(len(F)), els)].min() / e[els].max()  # noqa: E731
    assert spread(el) > 0.75, "the grown patch is not round"
    assert spread(r.handles[0].elements) < spread(el), "rings should be less round than the geodesic growth"
    assert s.shrink_by(0.2) > 0
    kept = s.handles[0].elements
    assert set(np.flatnonzero(e < 0.2 - 2 * h)) <= set(kept) and e[kept].max() < 0.2 + 2 * h
    assert s.shrink_by(5.0) > 0 and s.handles == []  # shrunk away: removed
    s.add_handle([f])
    with pytest.raises(LieshapeError):
        s.grow_by(-1)


def test_grow_by_never_touches_other_handles(plane):
    V, F, C = plane
    s = HandleSession(V, F)
    s.add_handle([_nearest(C, [-0.3, 0, 0])])
    s.add_handle([_nearest(C, [0.3, 0, 0])])
    s.grow_by(2.0)
    owner = s.vertex_owner()
    assert not np.intersect1d(np.unique(F[s.handles[0].elements]), np.unique(F[s.handles[1].elements])).size
    assert (owner >= 0).sum() > 0
    free = s.free(np.arange(len(F)), index=None)
    assert not np.isin(F[free], np.flatnonzero(owner >= 0)).any()


def test_mirror_makes_a_new_handle_or_a_symmetric_one():
    V, F = icosphere(3)
    C = V[F].mean(axis=1)
    s = HandleSession(V, F)
    left = np.flatnonzero(np.linalg.norm(C - [0.9, 0.2, 0.3], axis=1) < 0.3)
    s.add_handle(left, fixed=False)
    k = s.mirror("x")
    assert k == 1 and not s.handles[1].fixed and s.history()[0][-1] == "mirror handle 1 across x"
    np.testing.assert_allclose(np.sort(C[s.handles[1].elements] * [-1, 1, 1], axis=0), np.sort(C[left], axis=0),
                               atol=1e-9)  # fmt: skip
    s.remove(1)
    s.remove(0)
    across = np.flatnonzero(np.linalg.norm(C - [0.15, 0.0, 0.99], axis=1) < 0.35)  # straddles x = 0
    s.add_handle(across)
    assert s.mirror("x") == 0
    el = s.handles[0].elements
    np.testing.assert_allclose(np.sort(C[el] * [-1, 1, 1], axis=0), np.sort(C[el], axis=0), atol=1e-9)


def test_a_pivot_at_a_rest_point_puts_the_gizmo_where_it_maps(plane):
    V, F, C = plane
    s = HandleSession(V, F)
    s.add_handle(np.flatnonzero(np.linalg.norm(C - [0.5, 0, 0], axis=1) < 0.2), fixed=False)
    s.set_motion(axis=[1, 1, 0], angle_deg=70.0, translate=[0.1, -0.2, 0.3])
    h = s.handles[0]
    q = np.array([0.4, 0.3, 0.5])  # a point of the shown (posed) space
    s.set_pivot(h.rest_point(q))
    np.testing.assert_allclose(s.handles[0].gizmo_pose()[1], q, atol=1e-12)
