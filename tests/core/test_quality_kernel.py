"""The compiled statistics pass agrees with the vectorised numpy definitions, and with the
plain loop it shortcuts."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from meshcore import Geometry, mesh_geometry
from meshcore._quality_kernel import WEDGE_DEGREES, _in_narrow_wedge
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.quality import (
    ANGLE_KEYS,
    boundary_obtuse_mask,
    left_alone,
    stage_row,
    triangle_angles,
)


@pytest.mark.parametrize("name", ["spiral", "strip", "circles", "angles"])
@pytest.mark.parametrize("min_angle", [0.0, 30.0])
def test_stage_row_matches_the_numpy_definitions(name, min_angle):
    geometry = read_geometry(example_path(name))
    for mesh in (mesh_geometry(geometry, min_angle=0, stats=False).mesh,
                 mesh_geometry(geometry, min_angle=30, stats=False).mesh):
        row = stage_row(mesh, min_angle)
        angles = triangle_angles(mesh.points, mesh.triangles)
        stuck = left_alone(mesh, min_angle, angles)
        assert row["boundary_obtuse"] == int(boundary_obtuse_mask(mesh).sum())
        for subset, stats in ((~stuck, row), (stuck, row.get("constrained"))):
            if not subset.any():
                assert stats is None or stats.get("triangles", 0) == 0
                continue
            a = angles[subset]
            expected = {"min_angle": a.min(), "mean_min_angle": a.min(axis=1).mean(),
                        "max_angle": a.max(), "mean_max_angle": a.max(axis=1).mean()}
            for key in ANGLE_KEYS:
                assert stats[key] == pytest.approx(expected[key], rel=1e-12, abs=1e-12)
        assert np.count_nonzero(stuck) == row.get("constrained", {}).get("triangles", 0)


@njit(cache=True)
def _row_sums_every_angle(points, tri, mk, apex, n_triangles, min_angle, obtuse_tolerance):
    """The same sums, computing all three angles of every triangle: the plain loop that the
    kernel's shortcut (atan2 for the smallest and largest corner only) must equal bit for
    bit."""
    out = np.zeros((3, 5))
    out[0, 1] = out[1, 1] = np.inf
    out[0, 3] = out[1, 3] = -np.inf
    angles = np.empty(3)
    dots = np.empty(3)
    norms = np.empty(3)
    lengths = np.empty(3)
    for t in range(n_triangles):
        for k in range(3):
            o, p, q = tri[3 * t + k], tri[3 * t + (k + 1) % 3], tri[3 * t + (k + 2) % 3]
            ux, uy = points[p, 0] - points[o, 0], points[p, 1] - points[o, 1]
            wx, wy = points[q, 0] - points[o, 0], points[q, 1] - points[o, 1]
            dots[k] = ux * wx + uy * wy
            angles[k] = np.degrees(np.arctan2(abs(ux * wy - uy * wx), dots[k]))
            norms[k] = np.hypot(ux, uy) * np.hypot(wx, wy)
            lengths[k] = ux * ux + uy * uy
        small = angles < min_angle
        stuck = obtuse = False
        for k in range(3):
            if small[k] and mk[3 * t + k] != 0 and mk[3 * t + (k + 2) % 3] != 0:
                stuck = True
            c = (k + 2) % 3
            if mk[3 * t + k] != 0 and dots[c] < -obtuse_tolerance * norms[c]:
                obtuse = True
        if small.any() and not stuck:
            k = np.argmin(lengths)
            a, b = apex[tri[3 * t + k]], apex[tri[3 * t + (k + 1) % 3]]
            stuck = mk[3 * t + k] == 0 and a >= 0 and a == b
            if mk[3 * t + k] != 0:
                stuck = _in_narrow_wedge(points, tri, apex, t, min(WEDGE_DEGREES, min_angle))
        row = 1 if stuck else 0
        out[row, 0] += 1
        out[row, 1] = min(out[row, 1], angles.min())
        out[row, 2] += angles.min()
        out[row, 3] = max(out[row, 3], angles.max())
        out[row, 4] += angles.max()
        out[2, 0] += obtuse
    return out


def _meshes_with_ties_and_narrow_angles():
    """Right isosceles triangles everywhere (a grid: equal angles, where the shortcut gives
    up), the examples (narrow input angles: corners between two segments), and point clouds
    from 1e-6 to 1e6 in size."""
    grid = np.stack(np.meshgrid(np.arange(20.0), np.arange(20.0)), -1).reshape(-1, 2)
    yield "grid", mesh_geometry(Geometry(vertices=grid), min_angle=0, stats=False).mesh
    for name in ("spiral", "angles", "circles"):
        geometry = read_geometry(example_path(name))
        for min_angle in (0, 30):
            yield name, mesh_geometry(geometry, min_angle=min_angle, stats=False).mesh
    rng = np.random.default_rng(11)
    for scale in (1e-6, 1.0, 1e6):
        points = rng.random((200, 2)) * scale
        yield f"cloud {scale:g}", mesh_geometry(Geometry(vertices=points), min_angle=0,
                                                stats=False).mesh


def test_the_kernel_equals_the_plain_loop_bit_for_bit():
    from meshcore._quality_kernel import row_sums
    from meshcore.quality import OBTUSE_TOLERANCE

    none = (np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0, bool),
            np.zeros(0, np.int8), np.zeros(0), np.zeros(0))
    for name, mesh in _meshes_with_ties_and_narrow_angles():
        arguments = (np.ascontiguousarray(mesh.points, np.float64),
                     np.ascontiguousarray(mesh.triangles, np.int32).reshape(-1),
                     np.ascontiguousarray(mesh.markers, np.int32),
                     np.ascontiguousarray(mesh.vertex_apex, np.int32), mesh.n_triangles)
        for min_angle in (0.0, 20.0, 30.0):
            expected = _row_sums_every_angle(*arguments, min_angle, OBTUSE_TOLERANCE)
            # No previous values, none kept (stage_row), then kept (stage_row_values).
            got = row_sums(*arguments, min_angle, OBTUSE_TOLERANCE, *none, *none[3:])
            np.testing.assert_array_equal(got, expected, err_msg=f"{name} at {min_angle}")
            n_t = mesh.n_triangles
            kept = (np.full(n_t, -1, np.int8), np.full(n_t, np.nan), np.full(n_t, np.nan))
            got = row_sums(*arguments, min_angle, OBTUSE_TOLERANCE, *none, *kept)
            np.testing.assert_array_equal(got, expected, err_msg=f"{name} at {min_angle}")
            # Every triangle from those values: the same sums again.
            unchanged = np.ones(mesh.n_vertices, bool)
            previous = (arguments[1].copy(), arguments[2].copy(), unchanged, *kept)
            got = row_sums(*arguments, min_angle, OBTUSE_TOLERANCE, *previous, *none[3:])
            np.testing.assert_array_equal(got, expected, err_msg=f"{name} at {min_angle}")
            # An empty ``unchanged``: every vertex is (stage_row's shortcut), the same sums.
            every = (previous[0], previous[1], none[2], *kept)
            got = row_sums(*arguments, min_angle, OBTUSE_TOLERANCE, *every, *none[3:])
            np.testing.assert_array_equal(got, expected, err_msg=f"{name} at {min_angle}")
            # ... read from them, not computed: shifted values shift the sums, except in
            # the slots whose corners no longer match, or that have a changed vertex.
            shifted = (previous[0].copy(), previous[1], unchanged.copy(), kept[0],
                       kept[1] + 1.0, kept[2])
            shifted[0][:3] = shifted[0][[1, 2, 0]]
            shifted[2][arguments[1][3:6]] = False
            recomputed = np.zeros(n_t, bool)
            recomputed[0] = True
            corners = arguments[1].reshape(-1, 3)
            apex = arguments[3].astype(np.int64)
            owner = np.where(apex >= 0, apex, np.where(apex <= -2, -2 - apex, -1))[corners]
            recomputed |= ~shifted[2][corners].all(axis=1)
            recomputed |= ((owner >= 0) & ~shifted[2][np.maximum(owner, 0)]).any(axis=1)
            got = row_sums(*arguments, min_angle, OBTUSE_TOLERANCE, *shifted, *none[3:])
            assert got[0, 2] + got[1, 2] == pytest.approx(
                expected[0, 2] + expected[1, 2] + n_t - recomputed.sum(), rel=1e-12)


def test_obtuse_corners_column_by_column_equals_the_corner_vectors_bit_for_bit():
    from meshcore.quality import OBTUSE_TOLERANCE, _corner_vectors, obtuse_corners

    rng = np.random.default_rng(5)
    points = rng.normal(size=(400, 2))
    # Right angles to rounding: the tolerance decides there.
    right = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-17, 1.0]])
    points = np.concatenate([points, right, right * 3.7 + 1.1])
    triangles = rng.integers(0, len(points), (5000, 3))
    triangles[:4] = [[400, 401, 402], [400, 401, 403], [404, 405, 406], [404, 405, 407]]
    to_next, to_prev = _corner_vectors(points, triangles)
    dot = (to_next * to_prev).sum(axis=-1)
    lengths = np.hypot(to_next[..., 0], to_next[..., 1]) * np.hypot(to_prev[..., 0],
                                                                      to_prev[..., 1])
    expected = dot < -OBTUSE_TOLERANCE * lengths
    assert expected.any() and not expected.all()
    assert np.array_equal(obtuse_corners(points, triangles), expected)
