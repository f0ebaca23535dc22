"""meshcore.checks: every problem kind found, located, and clean geometry left alone."""

import numpy as np
import pytest

from meshcore.checks import find_problems, geometry_problems
from meshcore.geometry import Geometry

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
LOOP = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def kinds(problems):
    return [p.kind for p in problems]


def test_clean_square_has_no_problems():
    assert find_problems(SQUARE, LOOP, open_segment_mask=np.zeros(4, bool)) == []
    assert geometry_problems(Geometry(SQUARE, LOOP)) == []


def test_crossing_segments_located_at_intersection():
    v = np.array([[0, 0], [2, 2], [0, 2], [2, 0]], float)
    problems = find_problems(v, [[0, 1], [2, 3]], open_segment_mask=np.ones(2, bool))
    assert kinds(problems) == ["crossing-segments"]
    assert problems[0].location == pytest.approx((1.0, 1.0))
    assert problems[0].segments == (0, 1)


def test_bow_tie_boundary_crosses_itself():
    v = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    problems = find_problems(v, LOOP, open_segment_mask=np.zeros(4, bool))
    assert kinds(problems) == ["crossing-segments"]
    assert problems[0].location == pytest.approx((0.5, 0.5))


def test_segments_sharing_an_end_do_not_cross():
    assert find_problems(SQUARE, LOOP) == []


def test_unclosed_boundary_marks_both_ends():
    problems = find_problems(SQUARE, LOOP[:3], open_segment_mask=np.zeros(3, bool))
    assert kinds(problems) == ["unclosed-boundary", "unclosed-boundary"]
    assert {p.vertices for p in problems} == {(0,), (3,)}


def test_open_interface_is_fine_but_dangling_without_mask():
    v = np.vstack([SQUARE, [[0.2, 0.5], [0.8, 0.5]]])
    s = np.vstack([LOOP, [[4, 5]]])
    mask = np.array([False] * 4 + [True])
    assert find_problems(v, s, open_segment_mask=mask) == []
    assert kinds(find_problems(v, s)) == ["dangling-end", "dangling-end"]


def test_duplicate_vertices():
    v = np.vstack([SQUARE, [[1, 1]]])
    problems = find_problems(v, LOOP)
    assert kinds(problems) == ["duplicate-vertex"]
    assert problems[0].vertices == (2, 4)
    assert problems[0].location == (1.0, 1.0)


def test_vertex_on_segment():
    v = np.vstack([SQUARE, [[0.5, 0.0], [0.5, 0.5]]])
    s = np.vstack([LOOP, [[4, 5]]])
    problems = find_problems(v, s, open_segment_mask=np.array([0, 0, 0, 0, 1], bool))
    assert kinds(problems) == ["vertex-on-segment"]
    assert problems[0].vertices == (4,) and problems[0].segments == (0,)
    assert problems[0].location == (0.5, 0.0)


def test_overlapping_collinear_segments():
    v = np.array([[0, 0], [2, 0], [1, 0.0], [3, 0]], float)
    problems = find_problems(v, [[0, 1], [2, 3]], open_segment_mask=np.ones(2, bool))
    assert "overlapping-segments" in kinds(problems)
    overlap = [p for p in problems if p.kind == "overlapping-segments"][0]
    assert overlap.location == pytest.approx((1.5, 0.0))


def test_zero_length_segment():
    v = np.vstack([SQUARE, [[0.5, 0.5], [0.5, 0.5]]])
    problems = find_problems(v, [[4, 5]], open_segment_mask=np.ones(1, bool))
    assert "zero-length-segment" in kinds(problems)


def test_bad_input_is_reported_not_raised():
    assert kinds(find_problems(SQUARE, [[0, 9]])) == ["bad-index"]
    v = SQUARE.copy()
    v[1, 0] = np.nan
    assert kinds(find_problems(v, LOOP)) == ["non-finite"]
    assert find_problems(np.zeros((0, 2)), np.zeros((0, 2), int)) == []


def test_many_segments_only_true_crossings():
    # A fine circle (no problems) crossed once by a chord that ends outside it.
    n = 2000
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    s = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)
    v = np.vstack([v, [[0.0, 0.0], [2.0, 0.1]]])
    s = np.vstack([s, [[n, n + 1]]])
    problems = find_problems(v, s, open_segment_mask=np.r_[np.zeros(n, bool), True])
    assert kinds(problems) == ["crossing-segments"]
    x, y = problems[0].location
    assert np.hypot(x, y) == pytest.approx(1.0, abs=1e-5)


def test_many_problems_are_summarised():
    # 300 parallel vertical segments crossed by one horizontal.
    n = 300
    xs = np.arange(n, dtype=float)
    v = np.concatenate([np.stack([xs, np.zeros(n)], 1), np.stack([xs, np.ones(n)], 1),
                        [[-1, 0.5], [n, 0.5]]])
    s = np.concatenate([np.stack([np.arange(n), np.arange(n) + n], 1), [[2 * n, 2 * n + 1]]])
    problems = find_problems(v, s, open_segment_mask=np.ones(n + 1, bool))
    assert len(problems) == 201
    assert "more problems" in problems[-1].message
