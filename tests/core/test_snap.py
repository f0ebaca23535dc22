"""Near-degenerate input: the snapping tolerance of the triangulation (issue 13, part 1).

Vertices closer than the tolerance merge, a vertex closer to a segment splits it, a crossing
closer to an end of the two segments is that end, and no repair makes an edge shorter than the
tolerance; every repair is reported. The tolerance is relative to the bounding box diagonal
(default ``SNAP_DEFAULT``); ``snap=0`` takes the input exactly, as before.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh

from meshcore import Geometry, mesh_geometry, triangulate
from meshcore.cdt import build_cdt
from meshcore.cli import main
from meshcore.errors import GeometryError
from meshcore.geometry import snap_distance
from meshcore.io import read_geometry, read_mesh
from meshcore.options import SNAP_DEFAULT

# The reported case: a self-crossing bow-tie, and a square whose first corner lies on the
# bow-tie's diagonal (the app snapped it there). FIRST_CORNER is where that corner is written.
BOWTIE = """# a bow-tie and a square whose first corner lies on its diagonal
8 2 0 0
1 1 1
2 8 8
3 8 1
4 1 8
5 {x} {y}
6 10 5
7 10 10
8 5 10
8 0
1 1 2
2 2 3
3 3 4
4 4 1
5 5 6
6 6 7
7 7 8
8 8 5
0
"""
# The bow-tie's two triangles (12.25 each) and the square (25), less their overlap (4.5).
BOWTIE_AREA = 45.0
ULP_OFF = repr(math.nextafter(5.0, 6.0))

OVERLAPPING_SQUARES = """# two squares that overlap, each a closed loop
8 2 0 0
1 0 0
2 2 0
3 2 2
4 0 2
5 1 1
6 3 1
7 3 3
8 1 3
8 0
1 1 2
2 2 3
3 3 4
4 4 1
5 5 6
6 6 7
7 7 8
8 8 5
0
"""


def edge_lengths(mesh) -> np.ndarray:
    p, t = mesh.points, mesh.triangles
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return np.hypot(*(p[e[:, 0]] - p[e[:, 1]]).T)


def triangle_areas(mesh) -> np.ndarray:
    p, t = mesh.points, mesh.triangles
    return 0.5 * np.abs((p[t[:, 1], 0] - p[t[:, 0], 0]) * (p[t[:, 2], 1] - p[t[:, 0], 1])
                        - (p[t[:, 1], 1] - p[t[:, 0], 1]) * (p[t[:, 2], 0] - p[t[:, 0], 0]))


def run(*args) -> tuple[int, str]:
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, err.getvalue()


@pytest.fixture(params=["on-diagonal", "one-ulp-off"])
def bowtie(request, tmp_path):
    x = "5" if request.param == "on-diagonal" else ULP_OFF
    path = tmp_path / "bowtie.poly"
    path.write_text(BOWTIE.format(x=x, y=5))
    return path


@pytest.mark.parametrize("options", [[], ["--min-angle", "0"], ["--max-points", "100000"],
                                     ["--no-nonobtuse"], ["--snap", "0"],
                                     ["--snap", "0", "--no-nonobtuse"],
                                     ["--snap", "0", "--min-angle", "0"],
                                     ["--snap", "0", "--max-points", "100000"]],
                         ids=["defaults", "min-angle-0", "max-points", "no-nonobtuse",
                              "snap-0", "snap-0-no-nonobtuse", "snap-0-min-angle-0",
                              "snap-0-max-points"])
def test_the_reported_bowtie_meshes_from_the_command_line(bowtie, tmp_path, options):
    output = tmp_path / "out.vtu"
    code, err = run("mesh", str(bowtie), "-o", str(output), *options)
    # Before: "internal error: ZeroDivisionError" in the control volumes, or a run past
    # ten million points.
    assert code == 0, err
    assert "internal error" not in err and "Traceback" not in err
    mesh = read_mesh(output)
    check_mesh(mesh, area=BOWTIE_AREA)
    # Hundreds of vertices at most, exact input or snapped: no runaway toward the cap.
    assert mesh.n_vertices < 5000
    if "--snap" not in options:
        tol = snap_distance(read_geometry(str(bowtie)).vertices, SNAP_DEFAULT)
        assert edge_lengths(mesh).min() >= tol


def test_the_one_ulp_corner_is_snapped_onto_the_diagonal_and_reported(tmp_path):
    path = tmp_path / "bowtie.poly"
    path.write_text(BOWTIE.format(x=ULP_OFF, y=5))
    geometry = read_geometry(str(path))
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    messages = [r.message for r in mesh.repairs]
    # The corner splits the diagonal instead of making a crossing 1e-15 away from it.
    assert any("vertex 4 (line 7)" in m and "segment 0 (line 12)" in m
               and "within the snapping tolerance" in m for m in messages), messages
    assert not any("(5, 5)" in m and "crosses" in m for m in messages), messages
    assert edge_lengths(mesh).min() > 0.5
    # Exactly as given, the crossing stays 1 ulp from the corner (the behaviour of before).
    exact = build_cdt(geometry, snap=0)
    check_mesh(exact)
    assert edge_lengths(exact).min() < 1e-14


def test_the_exact_bowtie_is_the_same_with_and_without_snapping(tmp_path):
    path = tmp_path / "bowtie.poly"
    path.write_text(BOWTIE.format(x=5, y=5))
    geometry = read_geometry(str(path))
    snapped = mesh_geometry(geometry, stats=False).mesh
    exact = mesh_geometry(geometry, stats=False, snap=0).mesh
    assert np.array_equal(snapped.points, exact.points)
    assert np.array_equal(snapped.triangles, exact.triangles)


def test_overlapping_squares_from_poly_mesh_their_union_with_interfaces(tmp_path):
    path = tmp_path / "squares.poly"
    path.write_text(OVERLAPPING_SQUARES)
    output = tmp_path / "squares.vtu"
    code, err = run("mesh", str(path), "-o", str(output))
    assert code == 0, err
    assert err.count("crosses another segment") == 2
    mesh = read_mesh(output)
    check_mesh(mesh, area=7.0, segments=[((0, 0), (2, 0)), ((2, 0), (2, 2)), ((2, 2), (0, 2)),
                                         ((0, 2), (0, 0)), ((1, 1), (3, 1)), ((3, 1), (3, 3)),
                                         ((3, 3), (1, 3)), ((1, 3), (1, 1))],
               points=[(2, 1), (1, 2)])
    # The second square's edges inside the first (and the first's inside the second) are
    # interfaces: constrained edges with a triangle on both sides, between three regions.
    interior = (mesh.twins >= 0) & (mesh.markers != 0)
    assert interior.any()
    assert len(np.unique(mesh.regions)) == 3
    areas = {}
    for region, area in zip(mesh.regions, triangle_areas(mesh), strict=True):
        areas[int(region)] = areas.get(int(region), 0.0) + area
    assert sorted(round(v, 9) for v in areas.values()) == [1.0, 3.0, 3.0]


def square_with(extra_vertices, extra_segments):
    v = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), *extra_vertices]
    s = [(0, 1), (1, 2), (2, 3), (3, 0), *extra_segments]
    return Geometry(v, s)


def test_close_vertices_merge_and_the_repair_names_both():
    geometry = square_with([(0.3, 0.4), (0.3 + 3e-12, 0.4), (0.7, 0.6)], [(4, 6), (5, 6)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    merged = [r for r in mesh.repairs if r.kind == "duplicate-vertex"]
    assert len(merged) == 1 and "vertex 5 lies 3e-12 from vertex 4" in merged[0].message
    assert mesh.n_vertices == 6
    # The two interfaces 4-6 and 5-6 are the same segment now: one interface edge.
    assert int(((mesh.twins >= 0) & (mesh.markers != 0)).sum()) == 2
    assert build_cdt(geometry, snap=0).n_vertices == 7


def test_a_segment_that_becomes_zero_length_vanishes_and_is_reported():
    geometry = square_with([(0.5, 0.5), (0.5, 0.5 + 1e-12), (0.2, 0.2)], [(4, 5), (5, 6)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    kinds = [r.kind for r in mesh.repairs]
    assert "zero-length-segment" in kinds and "duplicate-vertex" in kinds
    assert edge_lengths(mesh).min() > 0.1


def test_a_segment_given_with_zero_length_vanishes_and_is_reported():
    """From the API too (the readers drop them as they read): a segment from a vertex to
    itself, or between two vertices at one point, bounds nothing; the caller's geometry is
    left as it was."""
    geometry = square_with([(0.5, 0.5), (0.5, 0.5), (0.2, 0.2)], [(4, 5), (6, 6), (4, 6)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    dropped = [r.message for r in mesh.repairs if r.kind == "zero-length-segment"]
    assert dropped == ["segment 4 has zero length (both ends at (0.5, 0.5)): dropped",
                       "segment 5 has zero length (both ends at (0.2, 0.2)): dropped"]
    assert len(geometry.segments) == 7
    with pytest.raises(GeometryError, match="segment 4 has zero length"):
        geometry.check()


def test_a_vertex_beside_a_segment_splits_it():
    # An interface ending 1e-13 short of the boundary edge x = 1: it touches it, by the
    # tolerance, so the boundary edge is split there.
    geometry = square_with([(0.5, 0.5), (1.0 - 1e-13, 0.25)], [(4, 5)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    assert any(r.kind == "vertex-on-segment" and "vertex 5 lies" in r.message
               and "from segment 1 at" in r.message and "snapping tolerance" in r.message
               for r in mesh.repairs), [r.message for r in mesh.repairs]
    # The gap is gone: no sliver triangle spans it, as one does when taken exactly.
    assert triangle_areas(mesh).min() > 0.01
    assert triangle_areas(build_cdt(geometry, snap=0)).min() < 1e-12


def test_a_crossing_by_a_hair_is_the_segment_end():
    # The second interface ends 1e-12 past the first: its end is taken to be on the first
    # (which it splits) rather than making a crossing 1e-12 from it.
    d = 1e-12
    geometry = square_with([(0.1, 0.1), (0.9, 0.9), (0.7, 0.2), (0.5 - d, 0.5 + d)],
                           [(4, 5), (6, 7)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    messages = [r.message for r in mesh.repairs]
    assert any("vertex 7 lies" in m and "from segment 4 at" in m for m in messages), messages
    assert not any("crosses" in m for m in messages)
    assert edge_lengths(mesh).min() > 0.1


def test_crossings_within_the_tolerance_of_each_other_are_one():
    # Three interfaces through (0.5, 0.5), one off by 1e-13: one crossing vertex, not two.
    geometry = square_with([(0.1, 0.5), (0.9, 0.5), (0.5, 0.1), (0.5, 0.9),
                            (0.1, 0.1 + 1e-13), (0.9, 0.9 + 1e-13)],
                           [(4, 5), (6, 7), (8, 9)])
    mesh = build_cdt(geometry)
    check_mesh(mesh)
    near_centre = np.hypot(*(mesh.points - 0.5).T) < 1e-9
    assert near_centre.sum() == 1
    assert edge_lengths(mesh).min() > 0.1
    exact = build_cdt(geometry, snap=0)
    assert (np.hypot(*(exact.points - 0.5).T) < 1e-9).sum() == 3


def test_the_snap_option_and_keyword_are_checked():
    geometry = square_with([], [])
    with pytest.raises(Exception, match="snapping tolerance"):
        triangulate(geometry, snap=-1)
    code, err = run("mesh", "nothing.poly", "-o", "x.vtu", "--snap", "abc")
    assert code == 2


def test_the_snap_option_reaches_the_core(tmp_path):
    # A vertex 1e-7 (relative) from the boundary: kept at the default, snapped at 1e-6.
    path = tmp_path / "near.poly"
    path.write_text("6 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n5 0.5 0.5\n6 0.9999999 0.3\n"
                    "5 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n5 5 6\n0\n")
    for snap, split in (("1e-10", False), ("1e-6", True)):
        code, err = run("mesh", str(path), "-o", str(tmp_path / "o.vtu"), "--snap", snap,
                        "--min-angle", "0")
        assert code == 0, err
        assert ("vertex 5 (line 7) lies 1e-07 from segment 1 (line 10)" in err) == split, err


# -- property tests: points perturbed by a few ulps onto segments and onto each other --------


def ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


QUAD = [(0.1, 0.2), (3.7, 0.45), (3.2, 2.9), (0.35, 2.5)]


def quad_area() -> float:
    x = [p[0] for p in QUAD]
    y = [p[1] for p in QUAD]
    return 0.5 * abs(sum(x[i] * y[(i + 1) % 4] - x[(i + 1) % 4] * y[i] for i in range(4)))


def check_snapped(geometry):
    mesh = mesh_geometry(geometry, stats=False, max_points=20_000).mesh
    check_mesh(mesh, area=quad_area())
    tol = snap_distance(geometry.vertices, SNAP_DEFAULT)
    assert edge_lengths(mesh).min() >= tol
    return mesh


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edge=st.integers(0, 3), t=st.floats(0.05, 0.95), kx=st.integers(-4, 4),
       ky=st.integers(-4, 4), inner=st.tuples(st.floats(1.2, 2.2), st.floats(1.0, 1.8)))
def test_a_vertex_a_few_ulps_from_a_boundary_edge_gives_a_valid_mesh(edge, t, kx, ky, inner):
    a, b = QUAD[edge], QUAD[(edge + 1) % 4]
    on = (ulps(a[0] + t * (b[0] - a[0]), kx), ulps(a[1] + t * (b[1] - a[1]), ky))
    geometry = Geometry(QUAD + [on, inner], [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5)])
    mesh = check_snapped(geometry)
    # The interface's end is on the boundary now: a mesh vertex at it, on a boundary edge.
    assert ((mesh.points == on).all(axis=1)).any()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(centre=st.tuples(st.floats(1.2, 2.2), st.floats(1.0, 1.8)),
       kx=st.integers(-4, 4), ky=st.integers(-4, 4),
       ends=st.lists(st.tuples(st.floats(0.6, 3.0), st.floats(0.7, 2.3)), min_size=2,
                     max_size=3))
def test_vertices_a_few_ulps_apart_merge_into_a_valid_mesh(centre, kx, ky, ends):
    twin = (ulps(centre[0], kx), ulps(centre[1], ky))
    vertices = QUAD + [centre, twin] + list(ends)
    segments = [(0, 1), (1, 2), (2, 3), (3, 0)]
    # Interfaces from the centre and from its perturbed twin.
    for i in range(len(ends)):
        segments.append((4 + i % 2, 6 + i))
    geometry = Geometry(vertices, segments)
    if any(math.dist(e, centre) < 1e-3 for e in ends):
        return
    mesh = check_snapped(geometry)
    near = np.hypot(*(mesh.points - np.array(centre)).T) < 1e-9
    assert near.sum() == 1


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(t=st.floats(0.1, 0.9), s=st.floats(0.1, 0.9), k=st.integers(-3, 3),
       angle=st.floats(0.3, 2.8))
def test_a_crossing_a_few_ulps_from_a_vertex_gives_a_valid_mesh(t, s, k, angle):
    # An interface across the quadrilateral, and a second one through a point on it (moved
    # by a few ulps): their crossing comes out within rounding of that point.
    a, b = (0.6, 0.9), (3.0, 2.0)
    on = (ulps(a[0] + t * (b[0] - a[0]), k), a[1] + t * (b[1] - a[1]))
    dx, dy = 0.5 * math.cos(angle), 0.5 * math.sin(angle)
    far = (on[0] + s * dx, on[1] + s * dy)
    back = (on[0] - 1e-13 * dx, on[1] - 1e-13 * dy)
    geometry = Geometry(QUAD + [a, b, far, back], [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5),
                                                  (6, 7)])
    check_snapped(geometry)
