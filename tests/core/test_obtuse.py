"""The nonobtuse-boundary postprocess (the paper's section 5): every case, and the final mesh."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from meshcheck import check_min_edge, check_nonobtuse, check_quality
from strategies import loop, polygons

from meshcore import Geometry, mesh_geometry
from meshcore.cdt import build_cdt
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner

PAPER_EXAMPLES = ["spiral", "strip", "circles", "angles"]
TRIANGLE_EXAMPLES = ["A", "box", "double_hex", "double_hex2", "double_hex3", "face", "la",
                     "square_circle_hole"]


@pytest.mark.parametrize("name", PAPER_EXAMPLES)
def test_paper_examples_end_nonobtuse_and_keep_30_degrees(name):
    result = mesh_geometry(read_geometry(example_path(name)), min_angle=30)
    check_nonobtuse(result.mesh)
    check_quality(result.mesh, 30.0)
    assert result.stages["final"]["boundary_obtuse"] == 0
    assert result.stages["lepp"]["vertices"] <= result.stages["final"]["vertices"]


@pytest.mark.parametrize("name", TRIANGLE_EXAMPLES)
def test_triangle_examples_end_nonobtuse(name):
    triangle = pytest.importorskip("triangle")
    data = triangle.get_data(name)
    regions = np.asarray(data.get("regions", np.zeros((0, 4))), float).reshape(-1, 4)
    geometry = Geometry(data["vertices"], data.get("segments", np.zeros((0, 2))),
                        holes=data.get("holes", np.zeros((0, 2))), region_points=regions[:, :2],
                        region_ids=regions[:, 2].astype(int), region_max_areas=regions[:, 3])
    mesh = mesh_geometry(geometry, min_angle=30, stats=False).mesh
    check_nonobtuse(mesh)
    check_quality(mesh, 30.0)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons())
def test_random_polygons_with_interfaces_end_nonobtuse(case):
    geometry, area, n_regions, seg_coords = case
    mesh = mesh_geometry(geometry, min_angle=30, stats=False, max_points=200_000).mesh
    check_nonobtuse(mesh)
    check_quality(mesh, 30.0)
    check_min_edge(mesh, geometry.vertices)
    assert mesh.area() == pytest.approx(area, rel=1e-9)


def test_no_nonobtuse_stops_after_the_lepp_stage():
    geometry = read_geometry(example_path("spiral"))
    lepp_only = mesh_geometry(geometry, nonobtuse=False)
    assert lepp_only.stages["final"]["boundary_obtuse"] > 0
    assert lepp_only.stages["final"] == lepp_only.stages["lepp"]
    full = mesh_geometry(geometry)
    assert full.stages["lepp"] == lepp_only.stages["lepp"]


# -- one small geometry per case -----------------------------------------------------------

def _cases_taken(geometry, min_angle=30.0, **kwargs):
    refiner = Refiner(build_cdt(geometry), min_angle=min_angle, **kwargs)
    cases = []
    while (event := refiner.step()) is not None:
        if event["phase"] == "obtuse":
            cases.append(event["case"])
    check_nonobtuse(refiner.mesh)
    return cases


def test_one_edge_case():
    # The spiral's Lepp mesh has obtuse angles opposite single boundary edges (paper: 28).
    cases = _cases_taken(read_geometry(example_path("spiral")))
    assert "1-edge" in cases and set(cases) == {"1-edge"}


def test_two_edge_case_with_smallest_and_longest_constrained():
    # Triangle B-D-C: BD (longest) and BC (smallest) on the boundary, DC interior, and an
    # obtuse angle at C.
    v = [(0, 0), (4, 0), (4, 3), (0, 3), (0.3, 0.6)]
    assert "2-edge" in _cases_taken(Geometry(v, loop(0, 5)), min_angle=0.0)


def test_two_edge_isosceles_case():
    # The circles example: four interfaces leave the outer circle at 15 degrees, and the
    # triangles there are obtuse opposite the arc with an interior smallest edge.
    cases = _cases_taken(read_geometry(example_path("circles")))
    assert "2-edge-isosceles" in cases
    assert cases.count("2-edge-isosceles") == cases.count("2-edge-isosceles-N")
    # N always follows its M.
    for i, case in enumerate(cases):
        if case == "2-edge-isosceles":
            assert cases[i + 1] == "2-edge-isosceles-N"


def test_three_edge_case():
    # A small obtuse triangle region cut out by interfaces: all three edges constrained.
    # It gets an isosceles construction: M halves a short edge at one end B of the longest
    # edge, then N goes on the longest edge at |BN| = |BM|.
    import math

    v = [(0, 0), (6, 0), (6, 6), (0, 6), (2, 2), (4, 2), (3.3, 2.4)]
    s = loop(0, 4) + [(4, 5), (5, 6), (6, 4)]
    refiner = Refiner(build_cdt(Geometry(v, s)), min_angle=0.0)
    events = []
    while (event := refiner.step()) is not None:
        events.append(event)
    check_nonobtuse(refiner.mesh)
    cases = [e["case"] for e in events]
    assert "3-edge" in cases
    i = cases.index("3-edge")
    assert cases[i + 1] == "2-edge-isosceles-N"
    m, n = events[i]["point"], events[i + 1]["point"]
    # B is the end of the longest edge (2, 2)-(4, 2) with the smaller angle: (2, 2), the one
    # farther from C. The other end gets its own construction later, if it needs one.
    assert n[1] == pytest.approx(2.0)
    assert math.dist(m, (2, 2)) == pytest.approx(math.dist(n, (2, 2)), rel=1e-9)


def test_interface_case():
    # An interface across a square, and a lone vertex just above it: the CDT triangle on the
    # interface is obtuse opposite it. One midpoint fixes both sides.
    v = [(0, 0), (4, 0), (4, 4), (0, 4), (0, 2), (4, 2), (2, 2.3)]
    s = [(0, 1), (1, 5), (5, 2), (2, 3), (3, 4), (4, 0), (4, 5)]
    assert "interface" in _cases_taken(Geometry(v, s), min_angle=0.0)


def test_insertion_counts_are_reported():
    result = mesh_geometry(read_geometry(example_path("circles")))
    assert result.inserted["2-edge-isosceles"] == result.inserted["2-edge-isosceles-N"] > 0
    assert set(result.inserted) >= {"bad-angle", "too-large", "1-edge", "2-edge",
                                    "2-edge-isosceles", "3-edge", "interface", "convergent",
                                    "convergent-N"}


def test_convergent_interfaces_get_an_isosceles_fan():
    # Interfaces fan out from A = (0, 0) on the bottom boundary, 10 degrees apart, with
    # lengths alternating 5 and 3: each wedge is one 2-edge triangle, obtuse opposite its
    # longer interface, and the wedges are adjacent (Figure 18).
    import math

    v = [(-8.0, 0.0), (0.0, 0.0), (8.0, 0.0), (8.0, 8.0), (-8.0, 8.0)]
    s = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)]
    for i, degrees in enumerate(range(60, 130, 10)):
        length = 5.0 if i % 2 == 0 else 3.0
        a = math.radians(degrees)
        v.append((length * math.cos(a), length * math.sin(a)))
        s.append((1, len(v) - 1))
    refiner = Refiner(build_cdt(Geometry(v, s)), min_angle=0.0)
    events = []
    while (event := refiner.step()) is not None:
        events.append(event)
    check_nonobtuse(refiner.mesh)
    cases = [e["case"] for e in events]
    assert "convergent" in cases
    # After the fan's M, every constrained edge at A gets its N_j at the same distance.
    first = cases.index("convergent")
    fan = [events[first]]
    for event in events[first + 1:]:
        if event["case"] != "convergent-N":
            break
        fan.append(event)
    distances = [math.dist(e["point"], (0.0, 0.0)) for e in fan]
    assert len(fan) >= 3
    assert max(distances) == pytest.approx(min(distances), rel=1e-9)


def test_expected_insertions_beside_the_counts(tmp_path):
    import json

    from meshcore.cli import main

    for name in ("spiral", "circles"):
        stats_file = tmp_path / f"{name}.json"
        assert main(["mesh", str(example_path(name)), "-o", str(tmp_path / f"{name}.vtu"),
                     "--stats", str(stats_file), "-q"]) == 0
        inserted = json.loads(stats_file.read_text())["inserted"]
        expected = inserted["expected"]
        assert {"1-edge", "interface", "2-edge-isosceles", "total"} <= set(expected)
        if name == "spiral":
            # Corollary 7: one point per 1-edge boundary-obtuse triangle, exactly.
            assert expected["n_1b"] == 22 and inserted["1-edge"] == expected["1-edge"]
        else:
            # Corollary 9's bound holds for the isosceles constructions (M and N).
            assert expected["n_2b"] == 4
            made = inserted["2-edge-isosceles"] + inserted["2-edge-isosceles-N"]
            assert 2 * expected["n_2b"] <= made <= expected["2-edge-isosceles"]
