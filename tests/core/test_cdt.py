"""Constrained Delaunay triangulation: invariants checked exactly, repairs, an oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh, check_min_edge, polygon_area
from strategies import loop, polygons, sane_floats

from meshcore import Geometry, GeometryError, delaunay, triangulate


def hull_area(points) -> float:
    from fractions import Fraction

    pts = sorted({(Fraction(float(x)), Fraction(float(y))) for x, y in points})

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return float(polygon_area(hull))


# -- point sets ------------------------------------------------------------------------------

# Coordinates are 0 or between 1e-40 and 1e40 in magnitude (Geometry.check refuses others).
coordinate = sane_floats(-1e3, 1e3)
small_int = st.integers(-4, 4)


@st.composite
def point_sets(draw):
    kind = draw(st.sampled_from(["float", "grid", "circle"]))
    n = draw(st.integers(3, 60))
    if kind == "float":
        pts = draw(st.lists(st.tuples(coordinate, coordinate), min_size=n, max_size=n))
    elif kind == "grid":
        # Integer grids are full of collinear and co-circular points.
        pts = draw(st.lists(st.tuples(small_int, small_int), min_size=n, max_size=n))
    else:
        k = draw(st.integers(4, 24))
        pts = [(math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)) for i in range(k)]
        pts += draw(st.lists(st.tuples(small_int, small_int), max_size=8))
    pts = np.array(pts, float)
    return pts


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point_sets())
def test_random_point_sets_give_delaunay_triangulations(points):
    from meshcore.geometry import _has_three_noncollinear

    if not _has_three_noncollinear(points):
        with pytest.raises(GeometryError):
            delaunay(points)
        return
    mesh = delaunay(points)
    check_mesh(mesh, delaunay="true", area=hull_area(points), points=points)
    n_unique = len(np.unique(points, axis=0))
    assert mesh.n_vertices == n_unique


@pytest.mark.nojit
def test_small_delaunay_without_jit():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.25, 0.75], [2, 0.5]], float)
    mesh = delaunay(pts)
    check_mesh(mesh, delaunay="true", area=hull_area(pts), points=pts)


def test_large_random_point_set_is_delaunay():
    rng = np.random.default_rng(1)
    pts = rng.random((3000, 2))
    mesh = delaunay(pts)
    check_mesh(mesh, delaunay="true", area=hull_area(pts))
    assert mesh.n_vertices == 3000


def _textbook_hilbert_key(x: int, y: int, order_bits: int) -> int:
    """The Hilbert index of grid cell (x, y) by the rotation algorithm (xy2d), level by
    level, with the branches the compiled state tables replace."""
    n = 1 << order_bits
    key = 0
    s = n // 2
    while s > 0:
        rx = 1 if x & s else 0
        ry = 1 if y & s else 0
        key += s * s * ((3 * rx) ^ ry)
        if ry == 0:
            if rx == 1:
                x, y = n - 1 - x, n - 1 - y
            x, y = y, x
        s //= 2
    return key


@pytest.mark.parametrize("order_bits", [1, 3, 16])
def test_hilbert_keys_are_the_textbook_curve(order_bits):
    from meshcore.cdt import _HILBERT_DIGIT, _HILBERT_NEXT, _hilbert_keys

    rng = np.random.default_rng(order_bits)
    points = np.concatenate([rng.random((500, 2)) * [3.0, 2.0], [[0.0, 0.0], [3.0, 3.0]]])
    side = (1 << order_bits) - 1
    cells = [(min(int(px / 3.0 * side), side), min(int(py / 3.0 * side), side))
             for px, py in points.tolist()]
    expected = [_textbook_hilbert_key(x, y, order_bits) for x, y in cells]
    keys = _hilbert_keys(points, order_bits, _HILBERT_DIGIT, _HILBERT_NEXT)
    assert keys.tolist() == expected
    # And the reference is a curve: consecutive cells along it are neighbours.
    n = 1 << order_bits
    if n <= 64:
        path = sorted((_textbook_hilbert_key(x, y, order_bits), (x, y))
                      for x in range(n) for y in range(n))
        assert [k for k, _ in path] == list(range(n * n))
        assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1
                   for (_, a), (_, b) in zip(path, path[1:]))


def test_cocircular_grid_of_points():
    g = np.arange(12.0)
    pts = np.array([(x, y) for x in g for y in g])
    mesh = delaunay(pts)
    check_mesh(mesh, delaunay="true", area=121.0)
    assert mesh.n_triangles == 2 * 121


def test_features_1e_3_apart_near_1e6():
    base = np.array([1e6, 1e6])
    square = base + np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    fine = base + np.array([[0.5, 0.5], [0.5 + 1e-3, 0.5], [0.5, 0.5 + 1e-3], [0.501, 0.501]])
    pts = np.concatenate([square, fine])
    geometry = Geometry(pts, loop(0, 4) + [(4, 5), (5, 7), (7, 6), (6, 4)])
    mesh = triangulate(geometry)
    check_mesh(mesh, area=1.0, rel_area_tol=1e-6,
               segments=[(pts[a], pts[b]) for a, b in geometry.segments])
    assert len(set(mesh.regions.tolist())) == 2


# -- polygons with holes and interfaces --------------------------------------------------------


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons())
def test_random_polygons_with_holes_and_interfaces(case):
    geometry, area, n_regions, seg_coords = case
    mesh = triangulate(geometry)
    check_mesh(mesh, area=area, rel_area_tol=1e-9, segments=seg_coords)
    check_min_edge(mesh, geometry.vertices)
    assert len(np.unique(mesh.regions)) == n_regions
    assert not mesh.repairs


# -- repairs -----------------------------------------------------------------------------------


def test_crossing_segments_are_split_and_reported():
    v = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 1), (3, 3), (1, 3), (3, 1)]
    geometry = Geometry(v, loop(0, 4) + [(4, 5), (6, 7)])
    mesh = triangulate(geometry)
    check_mesh(mesh, area=16.0)
    kinds = [r.kind for r in mesh.repairs]
    assert kinds == ["crossing-segments"]
    assert (mesh.repairs[0].x, mesh.repairs[0].y) == pytest.approx((2.0, 2.0))
    assert mesh.n_vertices == 9
    # Four constrained pieces meet at the crossing, besides the four sides.
    assert mesh.n_segments == 8


def test_vertex_on_segment_splits_it():
    v = [(0, 0), (4, 0), (4, 4), (0, 4), (2, 0), (2, 2)]
    geometry = Geometry(v, loop(0, 4) + [(4, 5)])
    mesh = triangulate(geometry)
    check_mesh(mesh, area=16.0, segments=[((0, 0), (4, 0)), ((2, 0), (2, 2))])
    assert [r.kind for r in mesh.repairs] == ["vertex-on-segment"]
    assert (mesh.repairs[0].x, mesh.repairs[0].y) == (2.0, 0.0)


def test_duplicate_vertices_are_merged():
    v = [(0, 0), (1, 0), (1, 1), (0, 1), (1, 1)]
    geometry = Geometry(v, [(0, 1), (1, 2), (4, 3), (3, 0)])
    mesh = triangulate(geometry)
    check_mesh(mesh, area=1.0)
    assert mesh.n_vertices == 4
    assert [r.kind for r in mesh.repairs] == ["duplicate-vertex"]


def test_many_crossings_in_a_grid_of_segments():
    # Ten horizontal and ten vertical segments: a hundred crossings.
    v, s = [(0, 0), (11, 0), (11, 11), (0, 11)], loop(0, 4)
    for i in range(1, 11):
        base = len(v)
        v += [(0.5, i), (10.5, i), (i, 0.5), (i, 10.5)]
        s += [(base, base + 1), (base + 2, base + 3)]
    mesh = triangulate(Geometry(v, s))
    check_mesh(mesh, area=121.0)
    assert sum(r.kind == "crossing-segments" for r in mesh.repairs) == 100


def test_holes_and_regions():
    v = [(0, 0), (3, 0), (3, 1), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]
    s = [(0, 4), (4, 6), (6, 1), (1, 2), (2, 7), (7, 5), (5, 3), (3, 0), (4, 5), (6, 7)]
    geometry = Geometry(v, s, holes=[(2.5, 0.5)], region_points=[(0.5, 0.5)], region_ids=[7],
                        region_max_areas=[0.1])
    mesh = triangulate(geometry)
    check_mesh(mesh, area=2.0)
    ids = sorted(set(mesh.regions.tolist()))
    assert ids == [7, 8]  # the seeded region, and one of its own for the unseeded middle
    assert mesh.region_max_area == {7: 0.1}


def test_open_boundary_meshes_the_convex_hull():
    v = [(0, 0), (1, 0), (1, 1), (0, 1)]
    mesh = triangulate(Geometry(v, [(0, 1), (1, 2)]))
    check_mesh(mesh, area=1.0)
    assert mesh.repairs[0].kind == "open-boundary"


@pytest.mark.parametrize("points", [
    [(0, 0), (1, 0), (0, 1e-300)],
    [(0, 0), (1, 0), (0, 1e300)],
    [(0, 0), (1, 1)],
    [(0, 0), (1, 1), (2, 2), (3, 3)],
    [(0, 0), (0, 0), (0, 0)],
])
def test_degenerate_point_sets_are_refused(points):
    with pytest.raises(GeometryError):
        delaunay(np.array(points, float))


# -- the oracle: Triangle's own examples -------------------------------------------------------

TRIANGLE_EXAMPLES = ["A", "box", "double_hex", "double_hex2", "double_hex3", "face", "la",
                     "square_circle_hole"]


def _region_areas(points, triangles, regions):
    p = points[triangles]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    a = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    return {int(r): float(abs(a[regions == r]).sum()) for r in np.unique(regions)}


@pytest.mark.parametrize("name", TRIANGLE_EXAMPLES)
def test_same_area_and_regions_as_triangle(name):
    triangle = pytest.importorskip("triangle")
    data = triangle.get_data(name)
    regions = np.asarray(data.get("regions", np.zeros((0, 4))), float).reshape(-1, 4)
    geometry = Geometry(
        data["vertices"], data.get("segments", np.zeros((0, 2))),
        np.asarray(data.get("segment_markers", np.ones(len(data.get("segments", [])))))
        .reshape(-1), holes=data.get("holes", np.zeros((0, 2))),
        region_points=regions[:, :2], region_ids=regions[:, 2].astype(int),
        region_max_areas=regions[:, 3])
    mesh = triangulate(geometry)
    check_mesh(mesh)
    # box's outer boundary is a single segment, so -p alone would eat everything: both sides
    # mesh the convex hull then (-c).
    switches = "pcA" if name == "box" else "pA"
    theirs = triangle.triangulate(data, switches)
    their_tris = np.asarray(theirs["triangles"])
    their_points = np.asarray(theirs["vertices"])
    their_regions = np.asarray(theirs.get("triangle_attributes", np.zeros((len(their_tris), 1))))
    their_regions = their_regions.reshape(-1).astype(int)
    ours = _region_areas(mesh.points, mesh.triangles, mesh.regions)
    expected = _region_areas(their_points, their_tris, their_regions)
    assert sum(ours.values()) == pytest.approx(sum(expected.values()), rel=1e-12)
    # Region by region: the centroid of each of Triangle's triangles lies in one of ours with
    # the same id. Where Triangle gives 0 to a component without a seed, we give it an id of
    # its own (one not used by any seed).
    seeded = set(regions[:, 2].astype(int).tolist())
    centroids = their_points[their_tris].mean(axis=1)
    p = mesh.points[mesh.triangles]
    for c, theirs_id in zip(centroids, their_regions, strict=False):
        d = [_cross2(p[:, (k + 1) % 3] - p[:, k], c - p[:, k]) for k in range(3)]
        hit = np.flatnonzero((d[0] >= 0) & (d[1] >= 0) & (d[2] >= 0))
        assert len(hit), f"Triangle's centroid {c} is outside our mesh"
        ours_id = int(mesh.regions[hit[0]])
        assert ours_id == theirs_id or (theirs_id == 0 and ours_id not in seeded)


def _cross2(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
