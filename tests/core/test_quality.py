"""Quality statistics against triangles computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from meshcore.mesh import Mesh
from meshcore.quality import (
    ROW_KEYS,
    angle_histogram,
    format_table,
    stage_row,
    triangle_angles,
)


def _mesh(points, triangles, boundary, markers=None, regions=None) -> Mesh:
    markers = [1] * len(boundary) if markers is None else markers
    return Mesh.from_arrays(points, triangles, regions, segments=boundary,
                            segment_markers=markers)


def _single(points) -> Mesh:
    return _mesh(points, [[0, 1, 2]], [[0, 1], [1, 2], [2, 0]])


EQUILATERAL = [[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]]
RIGHT = [[0, 0], [1, 0], [0, 1]]


def test_angles_of_an_equilateral_triangle():
    np.testing.assert_allclose(triangle_angles(np.array(EQUILATERAL), [[0, 1, 2]]), [[60] * 3])


def test_angle_k_is_at_vertex_k():
    np.testing.assert_allclose(triangle_angles(np.array(RIGHT), [[0, 1, 2], [1, 2, 0]]),
                               [[90, 45, 45], [45, 45, 90]])


def test_angles_of_a_needle_are_accurate():
    angles = triangle_angles(np.array([[0, 0], [1, 0], [0.5, 1e-9]]), [[0, 1, 2]])
    np.testing.assert_allclose(angles[0, :2], math.degrees(math.atan(2e-9)), rtol=1e-9)
    assert angles.sum() == pytest.approx(180)


def test_row_of_an_equilateral_triangle():
    row = stage_row(_single(EQUILATERAL), min_angle=30)
    assert tuple(row) == ROW_KEYS
    assert row["vertices"] == 3 and row["triangles"] == 1
    for key in ("min_angle", "mean_min_angle", "max_angle", "mean_max_angle"):
        assert row[key] == pytest.approx(60)
    assert row["boundary_obtuse"] == 0


def test_a_right_angle_opposite_the_boundary_is_not_obtuse():
    assert stage_row(_single(RIGHT), 0)["boundary_obtuse"] == 0
    # A right angle by Thales' theorem, whose floating-point cosine is not exactly 0.
    t = 1.0
    thales = [[-1, 0], [1, 0], [math.cos(t), math.sin(t)]]
    assert triangle_angles(np.array(thales), [[0, 1, 2]])[0, 2] == pytest.approx(90)
    assert stage_row(_single(thales), 0)["boundary_obtuse"] == 0


def test_an_obtuse_angle_opposite_a_boundary_edge_counts():
    # 126.87 degrees at (1, 0.5), opposite the edge from (0, 0) to (2, 0).
    row = stage_row(_single([[0, 0], [2, 0], [1, 0.5]]), 0)
    assert row["boundary_obtuse"] == 1
    assert row["max_angle"] == pytest.approx(2 * math.degrees(math.atan(2)))


def test_an_obtuse_angle_opposite_a_free_edge_does_not_count():
    # Two obtuse triangles on either side of the long free diagonal (0,0)-(2,0).
    points = [[0, 0], [2, 0], [1, 0.5], [1, -0.5]]
    mesh = _mesh(points, [[0, 1, 2], [1, 0, 3]], [[1, 2], [2, 0], [0, 3], [3, 1]])
    row = stage_row(mesh, 0)
    assert row["boundary_obtuse"] == 0
    assert row["max_angle"] == pytest.approx(126.8698976)


def test_an_obtuse_angle_opposite_an_interface_counts():
    points = [[0, 0], [2, 0], [1, 0.5], [1, -0.5]]
    mesh = _mesh(points, [[0, 1, 2], [1, 0, 3]],
                 [[1, 2], [2, 0], [0, 3], [3, 1], [0, 1]], markers=[1, 1, 1, 1, 5],
                 regions=[1, 2])
    assert stage_row(mesh, 0)["boundary_obtuse"] == 2


def _wedge() -> Mesh:
    """A thin triangle whose 14.04-degree angle at A lies between two boundary edges, and a
    fine triangle beside it.

    ::

                    C (4, 1)
          .  ' '    |  \\
        A ----------B---- D (5, 0.5)
    """
    points = [[0, 0], [4, 0], [4, 1], [5, 0.5]]
    return _mesh(points, [[0, 1, 2], [1, 3, 2]], [[0, 1], [1, 3], [3, 2], [2, 0]])


def test_triangles_with_a_small_boundary_constrained_angle_are_reported_apart():
    row = stage_row(_wedge(), min_angle=30)
    assert row["vertices"] == 4 and row["triangles"] == 2 and row["boundary_obtuse"] == 0
    # The improvable triangle: 53.13 at D (between two boundary edges, but above 30), 63.43
    # at B and C.
    assert row["min_angle"] == pytest.approx(2 * math.degrees(math.atan(0.5)))
    assert row["mean_min_angle"] == pytest.approx(row["min_angle"])
    assert row["max_angle"] == pytest.approx(90 - math.degrees(math.atan(0.5)))
    constrained = row["constrained"]
    assert constrained["triangles"] == 1
    assert constrained["min_angle"] == pytest.approx(math.degrees(math.atan(0.25)))
    assert constrained["max_angle"] == pytest.approx(90)


def test_below_the_threshold_only_constrained_angles_split_the_row():
    assert "constrained" not in stage_row(_wedge(), min_angle=10)
    row = stage_row(_wedge(), min_angle=0)
    assert "constrained" not in row
    assert row["min_angle"] == pytest.approx(math.degrees(math.atan(0.25)))


def test_angle_histogram():
    mesh = _single(EQUILATERAL)
    counts, edges = angle_histogram(mesh, bins=18)
    assert len(edges) == 19 and edges[0] == 0 and edges[-1] == 180
    assert counts.sum() == 3
    counts, _ = angle_histogram(mesh, bins=[0, 55, 65, 180])
    assert counts.tolist() == [0, 3, 0]
    counts, _ = angle_histogram(_single(RIGHT), bins=[0, 50, 100, 180], which="max")
    assert counts.tolist() == [0, 1, 0]
    counts, _ = angle_histogram(_single(RIGHT), bins=3, which="min")
    assert counts.tolist() == [1, 0, 0]
    with pytest.raises(ValueError):
        angle_histogram(mesh, which="median")


def test_format_table_looks_like_the_papers():
    stages = {"delaunay": stage_row(_single([[0, 0], [2, 0], [1, 0.5]]), 30),
              "lepp": stage_row(_wedge(), 30),
              "final": stage_row(_single(EQUILATERAL), 30)}
    table = format_table(stages)
    lines = table.split("\n")
    assert lines[0].split() == ["Delaunay", "Lepp-Delaunay", "Final"]
    assert lines[1].split() == ["vertices", "3", "4", "3"]
    # The lone obtuse triangle's corners all lie between two boundary edges, and one of its
    # angles is below 30: it has no improvable triangle at all.
    assert lines[2].split() == ["triangles", "1", "(1)", "2", "(1)", "1"]
    assert lines[3].startswith("min. angle")
    assert lines[3].split()[2:] == ["n/a", "-", "26.57", "53.13", "-", "14.04", "60.00"]
    assert lines[7].split() == ["b-obtuse", "triangles", "1", "0", "0"]
    assert "boundary-constrained" in lines[-1]
    # Columns line up.
    assert len({len(line) for line in lines[:8]}) == 1


def test_statistics_of_a_mesh_without_triangles_are_empty():
    row = stage_row(Mesh.from_arrays(np.zeros((0, 2)), np.zeros((0, 3), int)), 30)
    assert row["triangles"] == 0 and row["min_angle"] is None
    assert "n/a" in format_table({"delaunay": row})


@pytest.mark.parametrize("name", ["strip", "spiral"])
def test_the_final_row_is_the_final_meshs(name):
    # strip's postprocess inserts nothing (its final row is the Lepp stage's, not recomputed);
    # spiral's inserts 27 points.
    from meshcore import mesh_geometry
    from meshcore.examples import example_path
    from meshcore.io import read_geometry
    from meshcore.quality import stage_row

    result = mesh_geometry(read_geometry(example_path(name)))
    assert (result.stages["final"] is result.stages["lepp"]) == (name == "strip")
    assert result.stages["final"] == stage_row(result.mesh, 30.0)
