"""app.dirty's areas (pure numpy): a change repaints the changed markers or subpaths, each in
a box of its own when they are few, never the box around everything unchanged."""

from __future__ import annotations

import numpy as np

from app import dirty


def _area(boxes) -> float:
    return sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in boxes)


def test_one_marker_moved_among_forty_repaints_two_points_not_their_bounds():
    rng = np.random.default_rng(1)
    old = rng.uniform(0.0, 10.0, (20, 2))
    new = old.copy()
    new[7] = (5.0, 5.0)
    areas = dirty.changed_points_areas(old, new)
    assert areas is not dirty.EVERYTHING
    x, y = old[7]
    assert sorted(areas) == sorted([(x, y, x, y), (5.0, 5.0, 5.0, 5.0)])
    assert _area(areas) == 0.0


def test_every_point_of_a_small_drawing_gets_a_box_of_its_own():
    old = np.array([[0.0, 0.0], [10.0, 10.0]])
    new = np.array([[0.0, 0.0], [10.0, 0.0]])
    areas = dirty.changed_points_areas(old, new)
    assert len(areas) == 4 and _area(areas) == 0.0
    assert dirty.SMALL <= dirty.MAX_AREAS
