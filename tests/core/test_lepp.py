"""Lepp-Delaunay refinement: quality checked exactly, size control, termination on hard input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh, check_min_edge, check_nonobtuse, check_quality
from strategies import loop, polygons

from meshcore import Geometry, PointLimitError, mesh_geometry, triangulate
from meshcore.examples import example_path
from meshcore.io import read_geometry

PAPER_EXAMPLES = ["spiral", "strip", "circles", "angles"]
TRIANGLE_EXAMPLES = ["A", "box", "double_hex", "double_hex2", "double_hex3", "face", "la",
                     "square_circle_hole"]


def segments_of(geometry):
    return [(geometry.vertices[a], geometry.vertices[b]) for a, b in geometry.segments]


@pytest.mark.parametrize("name", PAPER_EXAMPLES)
def test_paper_examples_reach_30_degrees(name):
    geometry = read_geometry(example_path(name))
    result = mesh_geometry(geometry, min_angle=30, nonobtuse=False)
    mesh = result.mesh
    check_mesh(mesh, segments=segments_of(geometry))
    check_quality(mesh, 30.0)
    cdt = triangulate(geometry)
    assert mesh.area() == pytest.approx(cdt.area(), rel=1e-12)
    # The Lepp stage's row is before the coarsening.
    assert result.stages["lepp"]["vertices"] == mesh.n_vertices + result.removed
    assert (sum(result.inserted.values()) - result.removed
            == mesh.n_vertices - cdt.n_vertices)


def _triangle_geometry(name):
    triangle = pytest.importorskip("triangle")
    data = triangle.get_data(name)
    regions = np.asarray(data.get("regions", np.zeros((0, 4))), float).reshape(-1, 4)
    return Geometry(data["vertices"], data.get("segments", np.zeros((0, 2))),
                    holes=data.get("holes", np.zeros((0, 2))), region_points=regions[:, :2],
                    region_ids=regions[:, 2].astype(int), region_max_areas=regions[:, 3])


@pytest.mark.parametrize("name", TRIANGLE_EXAMPLES)
def test_triangle_examples_reach_30_degrees(name):
    geometry = _triangle_geometry(name)
    mesh = mesh_geometry(geometry, min_angle=30, stats=False).mesh
    check_mesh(mesh)
    check_quality(mesh, 30.0)  # the mesh carries each seed's area limit per component


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons())
def test_random_polygons_with_interfaces_reach_30_degrees(case):
    geometry, area, n_regions, seg_coords = case
    mesh = mesh_geometry(geometry, min_angle=30, stats=False, max_points=200_000).mesh
    check_mesh(mesh, area=area, segments=seg_coords)
    check_quality(mesh, 30.0)
    check_min_edge(mesh, geometry.vertices)
    assert len(np.unique(mesh.regions)) == n_regions


@pytest.mark.nojit
def test_a_small_refinement_without_jit():
    v = [(0, 0), (4, 0), (4, 1), (0, 1)]
    mesh = mesh_geometry(Geometry(v, loop(0, 4)), min_angle=30, stats=False).mesh
    check_mesh(mesh, area=4.0)
    check_quality(mesh, 30.0)


def test_other_thresholds():
    geometry = read_geometry(example_path("circles"))
    for angle in (10.0, 20.0, 25.0):
        mesh = mesh_geometry(geometry, min_angle=angle, stats=False).mesh
        check_quality(mesh, angle)
    with pytest.warns(UserWarning, match="not guaranteed"):
        mesh = mesh_geometry(read_geometry(example_path("spiral")), min_angle=33,
                             stats=False).mesh
    check_quality(mesh, 33.0)


def test_a_threshold_of_60_is_refused():
    from meshcore import InputError

    with pytest.raises(InputError):
        mesh_geometry(read_geometry(example_path("spiral")), min_angle=60)


# -- size control ------------------------------------------------------------------------------

def test_global_max_area():
    v = [(0, 0), (1, 0), (1, 1), (0, 1)]
    mesh = mesh_geometry(Geometry(v, loop(0, 4)), min_angle=30, max_area=0.001,
                         stats=False).mesh
    check_mesh(mesh, area=1.0)
    check_quality(mesh, 30.0, max_area=0.001)
    assert mesh.n_triangles >= 1000


def test_region_max_area_applies_to_its_own_region_only():
    v = [(0, 0), (2, 0), (2, 1), (0, 1), (1, 0), (1, 1)]
    s = [(0, 4), (4, 1), (1, 2), (2, 5), (5, 3), (3, 0), (4, 5)]
    geometry = Geometry(v, s, region_points=[(0.5, 0.5), (1.5, 0.5)], region_ids=[1, 2],
                        region_max_areas=[0.001, 0])
    mesh = mesh_geometry(geometry, min_angle=20, stats=False).mesh
    check_quality(mesh, 20.0, region_max_area={1: 0.001})
    fine = (mesh.regions == 1).sum()
    coarse = (mesh.regions == 2).sum()
    assert fine >= 1000 and coarse < fine / 5
    # Area only, no angle criterion: still refined, through the same Lepp process.
    mesh = triangulate(geometry)
    assert mesh.n_triangles >= 1000
    check_quality(mesh, 0.0, region_max_area={1: 0.001})


# -- termination on hard input -----------------------------------------------------------------

def _refine_hard(geometry, **kwargs):
    result = mesh_geometry(geometry, min_angle=30, max_points=400_000, **kwargs)
    check_mesh(result.mesh)
    check_quality(result.mesh, 30.0)
    return result.mesh


@pytest.mark.parametrize("degrees", [1.0, 5.0, 10.0, 20.0, 29.0])
def test_small_input_angles_terminate(degrees):
    a = math.radians(degrees)
    v = [(0, 0), (10, 0), (10 * math.cos(a), 10 * math.sin(a))]
    mesh = _refine_hard(Geometry(v, loop(0, 3)))
    assert mesh.n_vertices < 20_000


def test_many_small_angles_at_one_vertex_terminate():
    # A fan of interfaces 2 degrees apart meets at the origin.
    v = [(0.0, 0.0)]
    for i in range(11):
        a = math.radians(2 * i)
        v.append((5 * math.cos(a), 5 * math.sin(a)))
    s = [(0, i) for i in range(1, 12)] + [(i, i + 1) for i in range(1, 11)]
    mesh = _refine_hard(Geometry(v, s))
    assert mesh.n_vertices < 50_000


def test_vertices_on_segments_terminate():
    v = [(0, 0), (3, 0), (3, 3), (0, 3), (1, 0), (2, 0), (1.5, 1.5), (1, 3)]
    mesh = _refine_hard(Geometry(v, loop(0, 4) + [(4, 6), (6, 5), (6, 7)]))
    assert mesh.n_vertices < 5000


def test_dangling_interfaces_terminate():
    v = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 1), (3, 1.2), (2, 3), (2.05, 3.7)]
    mesh = _refine_hard(Geometry(v, loop(0, 4) + [(4, 5), (6, 7)]))
    assert mesh.n_vertices < 5000


def test_thin_strip_of_aspect_1e4_terminates():
    v = [(0, 0), (1e4, 0), (1e4, 1), (0, 1)]
    mesh = _refine_hard(Geometry(v, loop(0, 4)))
    assert mesh.area() == pytest.approx(1e4)


def test_features_1e_3_apart_near_1e6_terminate():
    base = 1e6
    v = [(base, base), (base + 1, base), (base + 1, base + 1), (base, base + 1),
         (base + 0.5, base + 0.5), (base + 0.501, base + 0.5), (base + 0.5, base + 0.501)]
    mesh = _refine_hard(Geometry(v, loop(0, 4) + [(4, 5), (5, 6), (6, 4)]))
    assert len(np.unique(mesh.regions)) == 2


def test_point_cap_stops_with_the_mesh_so_far():
    v = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(PointLimitError, match="point cap of 500") as info:
        mesh_geometry(Geometry(v, loop(0, 4)), min_angle=30, max_area=1.2e-3, max_points=500)
    mesh = info.value.mesh
    assert mesh.n_vertices == 500
    check_mesh(mesh, area=1.0)


def test_the_input_mesh_is_left_alone():
    from meshcore.refine import Refiner

    cdt = triangulate(read_geometry(example_path("spiral")))
    before = cdt.points.copy(), cdt.triangles.copy()
    refiner = Refiner(cdt, min_angle=30)
    refiner.run_to_end()
    assert np.array_equal(cdt.points, before[0]) and np.array_equal(cdt.triangles, before[1])
    assert refiner.mesh.n_vertices > cdt.n_vertices


def test_no_warning_at_30_degrees():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mesh_geometry(read_geometry(example_path("strip")), min_angle=30)


def ring_with_interfaces(inner: float, degrees: float) -> Geometry:
    """The circles example's ring (resources/examples/build_examples.py, circles) with the
    hole's radius ``inner`` and the four dangling interfaces leaving the outer circle at
    ``degrees``: outer radius 10 with 56 vertices, the hole with 40, interfaces 1.5 long at
    outer vertices 0, 14, 28 and 42."""
    n_out, n_in = 56, 40
    vertices = []
    for radius, count in ((10.0, n_out), (inner, n_in)):
        vertices += [(radius * math.cos(2 * math.pi * i / count),
                      radius * math.sin(2 * math.pi * i / count)) for i in range(count)]
    segments = loop(0, n_out) + [(n_out + a, n_out + b) for a, b in loop(0, n_in)]
    markers = [1] * n_out + [2] * n_in
    turn = math.radians(degrees)
    for i in range(0, n_out, n_out // 4):
        (x0, y0), (x1, y1) = vertices[i], vertices[(i + 1) % n_out]
        length = math.hypot(x1 - x0, y1 - y0)
        dx, dy = (x1 - x0) / length, (y1 - y0) / length
        vertices.append((x0 + 1.5 * (dx * math.cos(turn) - dy * math.sin(turn)),
                         y0 + 1.5 * (dx * math.sin(turn) + dy * math.cos(turn))))
        segments.append((i, len(vertices) - 1))
        markers.append(3)
    return Geometry(vertices, segments, segment_markers=markers, holes=[(0.0, 0.0)],
                    region_points=[(0.0, 0.5 * (10.0 + inner))])


# The family ends at 124 to 629 vertices with midpoints (inner radius 2 to 9, interfaces at
# 5 to 30 degrees, measured on a grid of 48). Before the kept-corner rule
# (meshcore.refinement.lepp) both variants ran to any point cap with inner radius 6 at every
# angle of that grid (5 to 30 by 5), and with radius 3 at 5 degrees.
RING_CAP = 5000


def _ring_ends(inner: float, degrees: float) -> None:
    geometry = ring_with_interfaces(inner, degrees)
    for options in ({"lepp_point": "midpoint"}, {"variant": "paper"}):
        mesh = mesh_geometry(geometry, max_points=RING_CAP, stats=False, **options).mesh
        check_mesh(mesh)
        check_nonobtuse(mesh)
        if "lepp_point" in options:
            # The paper variant lets the postprocess lower angles; ours keeps the threshold.
            check_quality(mesh, 30.0)


@pytest.mark.parametrize(("inner", "degrees"), [(6.0, 15.0), (6.0, 5.0), (6.0, 30.0), (3.0, 5.0)])
def test_terminal_edge_midpoints_end_on_the_rings_that_ran_away(inner, degrees):
    # Midpoints copied corners of 29.73 degrees at two Lepp midpoints of the ring of radii 10
    # and 6 to half the size every two rounds, forever: the kept-corner rule ends it.
    _ring_ends(inner, degrees)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(inner=st.floats(2.0, 9.0), degrees=st.floats(5.0, 30.0))
def test_terminal_edge_midpoints_end_on_rings_with_dangling_interfaces(inner, degrees):
    _ring_ends(inner, degrees)
