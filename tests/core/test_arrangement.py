"""Drawings healed into planar arrangements (meshcore.arrangement), one test per kind of damage.

Each test makes its own small drawing (DXF through ezdxf, SVG as text), reads it (the default,
healing path), meshes it and checks the mesh in exact arithmetic (tests/meshcheck.py), the
areas per material against the shapes drawn, and the warnings: each names the entity. The
property tests compare the meshed area with shapely's (GEOS's) union of the arrangement's
faces.
"""

from __future__ import annotations

import math
import random
import re
import textwrap
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh
from strategies import star

import meshcore
from meshcore import cli
from meshcore.arrangement import Entity, arrange, merge_points
from meshcore.errors import InputError, RepairWarning
from meshcore.io import read_geometry, read_mesh

ezdxf = pytest.importorskip("ezdxf")
shapely = pytest.importorskip("shapely")


def _dxf(tmp_path, draw, name="drawing.dxf"):
    document = ezdxf.new("R2010")
    draw(document.modelspace())
    path = tmp_path / name
    document.saveas(path)
    return path


def _svg(tmp_path, body: str, name="drawing.svg"):
    path = tmp_path / name
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">\n'
                    + textwrap.dedent(body).strip() + "\n</svg>\n")
    return path


def _read(path):
    """The healed geometry and the repair warnings issued while reading it."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        geometry = read_geometry(path)
    repairs = [w.message for w in caught if issubclass(w.category, RepairWarning)]
    return geometry, repairs


def _mesh(geometry, min_angle=20.0):
    mesh = meshcore.mesh_geometry(geometry, min_angle=min_angle).mesh
    check_mesh(mesh)
    return mesh


def _areas(mesh, geometry) -> dict[str, float]:
    """Meshed area per material name."""
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    names = dict(zip(geometry.region_ids.tolist(), geometry.region_names, strict=True))
    out: dict[str, float] = {}
    for region in np.unique(mesh.regions).tolist():
        out[names[region]] = out.get(names[region], 0.0) + float(area[mesh.regions == region]
                                                                   .sum())
    return out


def _kinds(repairs) -> set[str]:
    return {r.kind for r in repairs}


def _min_edge(mesh) -> float:
    p = mesh.points
    t = mesh.triangles
    return float(min(np.linalg.norm(p[t[:, k]] - p[t[:, (k + 1) % 3]], axis=1).min()
                     for k in range(3)))


# -- one test per kind of damage ----------------------------------------------------------

def test_an_unordered_line_soup_closes_into_cells(tmp_path):
    """A 3 x 3 map drawn as shuffled LINEs (some backwards, shared borders once): nine
    cells of the map's material; then a cell of LINEs on layer 'hole' inside a square."""
    lines = set()
    for i in range(3):
        for j in range(4):
            lines.add(((i, j), (i + 1, j)))
            lines.add(((j, i), (j, i + 1)))
    lines = sorted(lines)
    random.Random(4).shuffle(lines)

    def draw(msp):
        for k, (a, b) in enumerate(lines):
            msp.add_line(*((b, a) if k % 3 else (a, b)), dxfattribs={"layer": "map"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert repairs == []       # a clean soup: nothing to repair, only to assemble
    assert len(geometry.region_points) == 9 and set(geometry.region_names) == {"map"}
    mesh = _mesh(geometry)
    assert _areas(mesh, geometry) == {"map": pytest.approx(9.0, rel=1e-12)}
    # "map" names the material; its outline keeps the writers' default name (boundary_1),
    # since a physical group's name must be unique across dimensions (issue 14).
    assert geometry.marker_names == {}

    def draw_hole(msp):
        msp.add_lwpolyline([(0, 0), (3, 0), (3, 3), (0, 3)], close=True,
                           dxfattribs={"layer": "plate"})
        for a, b in [((1, 1), (2, 1)), ((1, 2), (2, 2)), ((2, 1), (2, 2)), ((1, 2), (1, 1))]:
            msp.add_line(a, b, dxfattribs={"layer": "hole"})

    geometry, repairs = _read(_dxf(tmp_path, draw_hole, "hole.dxf"))
    assert repairs == [] and len(geometry.holes) == 1
    assert np.abs(geometry.holes[0] - (1.5, 1.5)).max() < 0.5
    assert _areas(_mesh(geometry), geometry) == {"plate": pytest.approx(8.0, rel=1e-12)}


def test_lines_and_arcs_make_a_shape(tmp_path):
    """A slot drawn as two LINEs and two ARCs, out of order: one region, the slot's area."""
    def draw(msp):
        msp.add_arc((4, 1), 1, -90, 90, dxfattribs={"layer": "slot"})
        msp.add_line((0, 0), (4, 0), dxfattribs={"layer": "slot"})
        msp.add_arc((0, 1), 1, 90, 270, dxfattribs={"layer": "slot"})
        msp.add_line((4, 2), (0, 2), dxfattribs={"layer": "slot"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert repairs == []
    mesh = _mesh(geometry)
    area = _areas(mesh, geometry)["slot"]
    tolerance = 1e-3 * math.hypot(6, 2)
    assert 0 < 8 + math.pi - area <= 2 * math.pi * tolerance


def test_a_self_crossing_loop_gives_the_faces_it_encloses(tmp_path):
    def draw(msp):
        # A bow tie (two triangles) and a pentagram (its points and its centre).
        msp.add_lwpolyline([(0, 0), (3, 3), (3, 0), (0, 3)], close=True,
                           dxfattribs={"layer": "bow"})
        star_points = [(10 + 2 * math.sin(4 * math.pi * k / 5), 2 * math.cos(4 * math.pi * k / 5))
                       for k in range(5)]
        msp.add_lwpolyline(star_points, close=True, dxfattribs={"layer": "star"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert {r.kind for r in repairs} == {"self-crossing"}
    assert all(re.search(r"LWPOLYLINE #\w+ on layer '(bow|star)' crosses itself at", str(r))
               for r in repairs)
    mesh = _mesh(geometry)
    areas = _areas(mesh, geometry)
    assert areas["bow"] == pytest.approx(4.5, rel=1e-12)
    pentagram = shapely.make_valid(shapely.Polygon(
        [(10 + 2 * math.sin(4 * math.pi * k / 5), 2 * math.cos(4 * math.pi * k / 5))
         for k in range(5)]), method="structure")
    assert areas["star"] == pytest.approx(pentagram.area, rel=1e-9)
    assert pentagram.area > shapely.make_valid(pentagram.exterior.convex_hull).area * 0.3


def test_overlapping_squares_stack_the_later_on_top(tmp_path):
    def draw(msp):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True,
                           dxfattribs={"layer": "a"})
        msp.add_lwpolyline([(1, 1), (3, 1), (3, 3), (1, 3)], close=True,
                           dxfattribs={"layer": "b"})
        # Drawn after its container, and so on top anyway; then one drawn before its
        # container: nested inside still wins.
        msp.add_lwpolyline([(0.2, 0.2), (0.6, 0.2), (0.6, 0.6), (0.2, 0.6)], close=True,
                           dxfattribs={"layer": "c"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert _kinds(repairs) == {"crossing", "overlap"}
    mesh = _mesh(geometry)
    assert _areas(mesh, geometry) == {"a": pytest.approx(3 - 0.16), "b": pytest.approx(4.0),
                                      "c": pytest.approx(0.16)}
    # The crossing edges stay, as interfaces: the piece of a's border inside b.
    middle = mesh.points[mesh.segments].mean(axis=1)
    assert any(np.allclose(m, (2, 1.5)) for m in middle)


def test_a_shape_drawn_before_its_container_still_lies_on_top(tmp_path):
    def draw(msp):
        msp.add_circle((2, 2), 1, dxfattribs={"layer": "inner"})
        msp.add_lwpolyline([(0, 0), (4, 0), (4, 4), (0, 4)], close=True,
                           dxfattribs={"layer": "outer"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert repairs == []
    areas = _areas(_mesh(geometry), geometry)
    assert areas["outer"] + areas["inner"] == pytest.approx(16)
    assert 3.1 < areas["inner"] < math.pi


def test_closed_polylines_crossing_by_a_hair(tmp_path):
    """Two states whose shared border zigzags across itself by 1e-9: meshed, both areas
    right, no mesh edge shorter than the tolerance."""
    hair = 1e-8   # above rounding (1e-9 of the size), below the tolerance (1e-6)
    border = [(1, 0), (1 + hair, 0.25), (1 - hair, 0.5), (1 + hair, 0.75), (1, 1)]
    west = [(0, 0)] + border + [(0, 1)]
    other = [(1 - hair, 0.25), (1 + hair, 0.5), (1 - hair, 0.75)]
    east = [(1, 0), (2, 0), (2, 1), (1, 1)] + other[::-1]

    def draw(msp):
        msp.add_lwpolyline(west, close=True, dxfattribs={"layer": "west"})
        msp.add_lwpolyline(east, close=True, dxfattribs={"layer": "east"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert {"merged-points"} <= _kinds(repairs)
    mesh = _mesh(geometry)
    areas = _areas(mesh, geometry)
    assert areas["west"] == pytest.approx(1, abs=1e-8)
    assert areas["east"] == pytest.approx(1, abs=1e-8)
    assert _min_edge(mesh) > 1e-6 * math.hypot(2, 1)


def test_one_zero_length_line_among_many(tmp_path):
    def draw(msp):
        for k in range(40):
            x0, x1 = k / 10, (k + 1) / 10
            msp.add_line((x0, 0), (x1, 0))
            msp.add_line((x1, 1), (x0, 1))
        msp.add_line((0, 0), (0, 1))
        msp.add_line((4, 1), (4, 0))
        msp.add_line((2, 0.5), (2, 0.5), dxfattribs={"layer": "stray"})

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert [r.kind for r in repairs] == ["zero-length"]
    assert re.search(r"LINE #\w+ on layer 'stray' has zero length: dropped", str(repairs[0]))
    assert _areas(_mesh(geometry), geometry) == {"0": pytest.approx(4)}


def test_svg_shapes_of_no_size_are_dropped_or_refused_when_strict(tmp_path):
    """SVG renders neither a rect of zero width nor a circle of zero radius: healed, they are
    dropped, each with a warning naming the element and its line; --strict refuses them."""
    source = _svg(tmp_path, """
        <rect id="plate" x="0" y="0" width="40" height="20"/>
        <rect id="flat" x="5" y="5" width="0" height="10"/>
        <circle id="dot" cx="30" cy="10" r="0"/>
    """)
    geometry, repairs = _read(source)
    assert [r.kind for r in repairs] == ["zero-length", "zero-length"]
    assert re.search(r':4: <rect id="flat"> has a width or height that is not positive: '
                     r"not drawn, dropped", str(repairs[0]))
    assert re.search(r':5: <circle id="dot"> has a radius', str(repairs[1]))
    assert repairs[1].location == pytest.approx((30, -10))
    assert sum(_areas(_mesh(geometry), geometry).values()) == pytest.approx(800)
    code = cli.main(["mesh", str(source), "-o", str(tmp_path / "o.vtu"), "--strict"])
    assert code == 2 and not (tmp_path / "o.vtu").exists()


def test_overlapping_svg_countries_paint_in_order(tmp_path):
    """A world map in miniature: countries whose borders overlap their neighbours' (each
    drawn on its own), and an island; the later country wins where they overlap, as SVG
    paints it. SVG's y points down: the mesh is the drawing flipped."""
    path = _svg(tmp_path, """
        <path id="norland" class="norland" d="M 0 0 L 50 0 L 52 30 L 0 30 Z"/>
        <path id="sudland" class="sudland" d="M 0 28 L 51 28 L 50 60 L 0 60 Z"/>
        <polygon id="ostia" class="ostia" points="48,0 100,0 100,60 49,60 52,29"/>
        <circle id="isle" class="isle" cx="20" cy="45" r="5"/>
    """)
    geometry, repairs = _read(path)
    assert {"crossing", "overlap"} <= _kinds(repairs)
    assert all(re.search(r'<(path|polygon|circle) id="\w+">', str(r)) for r in repairs)
    assert all(re.search(r"drawing.svg:\d+: ", str(r)) for r in repairs)
    mesh = _mesh(geometry)
    areas = _areas(mesh, geometry)
    shapes = {
        "norland": shapely.Polygon([(0, 0), (50, 0), (52, 30), (0, 30)]),
        "sudland": shapely.Polygon([(0, 28), (51, 28), (50, 60), (0, 60)]),
        "ostia": shapely.Polygon([(48, 0), (100, 0), (100, 60), (49, 60), (52, 29)]),
    }
    assert sum(areas.values()) == pytest.approx(6000, rel=1e-9)
    # Painted in order: each country less what the later ones cover.
    later = shapely.union_all([shapes["sudland"], shapes["ostia"]])
    assert areas["norland"] == pytest.approx(shapes["norland"].difference(later).area, rel=1e-9)
    assert areas["ostia"] == pytest.approx(shapes["ostia"].area, rel=1e-9)
    assert 0 < math.pi * 25 - areas["isle"] <= 2 * math.pi * 5 * 1e-3 * math.hypot(100, 60)


def test_lines_whose_ends_almost_meet_close_into_a_loop(tmp_path):
    gap = 2e-5   # of a drawing 1.4 across: above the merge tolerance, below the gap one

    def draw(msp):
        msp.add_line((0, 0), (1 - gap, 0), dxfattribs={"layer": "wall"})
        msp.add_line((1, 0), (1, 1 - gap), dxfattribs={"layer": "wall"})
        msp.add_line((1, 1), (gap, 1), dxfattribs={"layer": "wall"})
        msp.add_line((0, 1), (0, gap), dxfattribs={"layer": "wall"})

    source = _dxf(tmp_path, draw)
    geometry, repairs = _read(source)
    assert [r.kind for r in repairs] == ["gap"] * 4
    assert _areas(_mesh(geometry), geometry) == {"wall": pytest.approx(1, abs=1e-4)}
    # As drawn, there is no loop.
    with pytest.raises(InputError, match="no closed loop"):
        read_geometry(source, strict=True)


def test_two_ends_that_almost_meet_meet_each_other():
    """The first end joined onto the second: the second then meets it, and is not joined
    on to a third vertex nearby (which would leave the first end dangling)."""
    lines = [[(0, 0), (10, 0)], [(10, 1e-4), (10, 10)], [(10, 10), (0, 10)],
             [(0, 10), (0, 0)], [(10.0003, 1e-4), (15, 0)]]
    entities = [Entity(np.array(line, float), False, "wall", f"LINE {k}")
                for k, line in enumerate(lines)]
    result = arrange(entities)
    gaps = [r for r in result.repairs if r.kind == "gap"]
    assert [r.message.split(" ends ")[0] for r in gaps] == ["LINE 0", "LINE 4"]
    assert all(r.x == 10 and r.y == 1e-4 for r in gaps)     # both onto LINE 1's end
    geometry = result.geometry
    assert len(geometry.region_points) == 1 and len(geometry.segments) == 4
    mesh = meshcore.triangulate(geometry)
    corners = [(0, 0), (10, 1e-4), (10, 10), (0, 10)]
    assert mesh.area() == pytest.approx(shapely.Polygon(corners).area, rel=1e-12)


def test_a_duplicate_entity_is_dropped(tmp_path):
    def draw(msp):
        msp.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
        msp.add_lwpolyline([(1, 1), (1, 0), (0, 0), (0, 1)], close=True)   # again, reversed

    geometry, repairs = _read(_dxf(tmp_path, draw))
    assert [r.kind for r in repairs] == ["duplicate"]
    assert re.search(r"LWPOLYLINE #\w+ on layer '0' repeats LWPOLYLINE #\w+", str(repairs[0]))
    assert len(geometry.segments) == 4


def test_an_open_line_outside_is_dropped_and_one_inside_stays(tmp_path, capsys):
    def draw(msp):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
        msp.add_line((1, -1), (1, 3), dxfattribs={"layer": "cut"})   # half in, half out

    source = _dxf(tmp_path, draw)
    output = tmp_path / "out.vtu"
    assert cli.main(["mesh", str(source), "-o", str(output)]) == 0
    err = capsys.readouterr().err
    assert re.search(r"warning: .*LINE #\w+ on layer 'cut' lies outside the domain", err)
    mesh = read_mesh(output)
    middle = mesh.points[mesh.segments].mean(axis=1)
    inside = np.isclose(middle[:, 0], 1)
    assert inside.sum() >= 1 and (np.abs(middle[inside, 1] - 1) <= 1).all()
    # The marker of the cut is its layer's, named.
    geometry, _ = _read(source)
    assert geometry.marker_names == {2: "cut"}   # "0" names the material (region 1)


def test_strict_keeps_the_refusal(tmp_path, capsys):
    def draw(msp):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
        msp.add_lwpolyline([(1, 1), (3, 1), (3, 3), (1, 3)], close=True)

    source = _dxf(tmp_path, draw)
    code = cli.main(["mesh", str(source), "-o", str(tmp_path / "o.vtu"), "--strict"])
    err = capsys.readouterr().err
    assert code == 2 and "loops may touch or nest, not cross" in err
    assert not (tmp_path / "o.vtu").exists()


def test_a_crossing_near_a_vertex_is_that_vertex():
    """The app's overlapping outlines of issue 13: the second square's corner sits on the
    first one's diagonal, so a crossing lands within 1e-15 of a vertex."""
    bow = Entity(np.array([(1, 1), (8, 8), (8, 1), (1, 8)], float), True, "a", "bow")
    square = Entity(np.array([(5, 5), (10, 5), (10, 10), (5, 10)], float), True, "b", "sq")
    # Push the corner off the diagonal by an ulp, as snapping in floating point does.
    square.points[0] = (5.000000000000001, 5)
    result = arrange([bow, square])
    geometry = result.geometry
    mesh = _mesh(geometry)
    union = shapely.union_all([shapely.make_valid(shapely.Polygon(bow.points)),
                               shapely.Polygon(square.points)])
    assert mesh.area() == pytest.approx(union.area, rel=1e-9)
    assert _min_edge(mesh) > 1e-7


def test_merge_points_keeps_the_earliest_point():
    points = np.array([(0, 0), (1, 0), (1e-9, 0), (2e-9, 0), (1, 1e-12)])
    vertices, index = merge_points(points, 1.5e-9)
    assert vertices.tolist() == [[0, 0], [1, 0]]
    assert index.tolist() == [0, 1, 0, 0, 1]


# -- properties ------------------------------------------------------------------------------

def _union_of_faces(segments) -> float:
    """GEOS's area of the union of the bounded faces of the lines' arrangement."""
    noded = shapely.node(shapely.MultiLineString([list(s) for s in segments]))
    faces = shapely.polygonize(list(shapely.get_parts(noded)))
    return shapely.union_all(list(shapely.get_parts(faces))).area


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_random_line_soups_mesh_to_the_union_of_their_faces(data):
    k = data.draw(st.integers(3, 14))
    coordinate = st.integers(0, 8).map(lambda v: v / 8)
    segments = []
    for _ in range(k):
        a = (data.draw(coordinate), data.draw(coordinate))
        b = (data.draw(coordinate), data.draw(coordinate))
        if a != b:
            segments.append((a, b))
    # A frame, so that there is a face; drawn as four lines in a random place of the soup.
    frame = [((0, 0), (1, 0)), ((1, 0), (1, 1)), ((1, 1), (0, 1)), ((0, 1), (0, 0))]
    for s in frame:
        segments.insert(data.draw(st.integers(0, len(segments))), s)
    entities = [Entity(np.array(s, float), False, "soup", f"line {i}")
                for i, s in enumerate(segments)]
    geometry = arrange(entities).geometry
    mesh = _mesh(geometry, min_angle=0)
    assert mesh.area() == pytest.approx(_union_of_faces(segments), rel=1e-9)


@settings(max_examples=15, deadline=None)
@given(data=st.data(), fmt=st.sampled_from(["dxf", "svg"]))
def test_random_overlapping_polygons_mesh_to_their_union(tmp_path_factory, data, fmt):
    polygons = []
    for _ in range(data.draw(st.integers(2, 4))):
        points = star(data.draw, data.draw(st.integers(3, 10)), 0.3, 1.0)
        # Offsets in steps of 1/100: two polygons are the same or well apart, not within
        # the tolerance (which would merge them, as it should, but not as GEOS computes).
        offset = st.integers(-80, 80).map(lambda k: k / 100)
        dx, dy = data.draw(offset), data.draw(offset)
        polygons.append([(x + dx, y + dy) for x, y in points])
    directory = tmp_path_factory.mktemp("overlap")
    if fmt == "dxf":
        def draw(msp):
            for k, points in enumerate(polygons):
                msp.add_lwpolyline(points, close=True, dxfattribs={"layer": f"m{k}"})

        path = _dxf(directory, draw)
    else:
        path = _svg(directory, "\n".join(
            f'<polygon id="p{k}" class="m{k}" points="'
            + " ".join(f"{x!r},{-y!r}" for x, y in points) + '"/>'
            for k, points in enumerate(polygons)))
    geometry, _ = _read(path)
    mesh = _mesh(geometry, min_angle=0)
    shapes = [shapely.Polygon(p) for p in polygons]
    # Healing moves a vertex by at most the merge tolerance (onto a nearby vertex or edge):
    # the area may differ from GEOS's by that times the length of the edges.
    corners = np.concatenate(polygons)
    tolerance = 1e-6 * np.linalg.norm(np.ptp(corners, axis=0) * (1, 1))
    slack = 2 * tolerance * sum(shape.length for shape in shapes) + 1e-9
    # Every bounded face is meshed: the shapes' union, and the pockets they enclose.
    edges = [(p[k], p[(k + 1) % len(p)]) for p in polygons for k in range(len(p))]
    assert mesh.area() == pytest.approx(_union_of_faces(edges), abs=slack)
    # Stacked: a polygon inside another lies above it, then the later above the earlier.
    depth = [sum(other.covers(shape) for other in shapes if other is not shape)
             for shape in shapes]
    stack = sorted(range(len(shapes)), key=lambda k: (depth[k], k))
    areas = _areas(mesh, geometry)
    for position, k in enumerate(stack):
        above = shapely.union_all([shapes[j] for j in stack[position + 1:]]) \
            if position + 1 < len(stack) else shapely.Polygon()
        assert areas.get(f"m{k}", 0.0) == pytest.approx(shapes[k].difference(above).area,
                                                        abs=slack)


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_points_one_ulp_off_a_segment_or_a_vertex_are_healed(data):
    """A square on a diagonal: its corner on the segment, moved by an ulp either way, and a
    third square whose corner is an ulp from the second's."""
    t = data.draw(st.floats(0.2, 0.8))
    on = np.array([t * 8.0, t * 8.0])
    nudge = data.draw(st.sampled_from([-1, 0, 1]))
    on[0] = np.nextafter(on[0], on[0] + nudge) if nudge else on[0]
    triangle = Entity(np.array([(0, 0), (8, 8), (8, 0)], float), True, "a", "triangle")
    square = Entity(np.array([on, on + (3, 0), on + (3, 3), on + (0, 3)]), True, "b", "square")
    corner = np.nextafter(on + (3, 3), np.inf)
    third = Entity(np.array([corner, corner + (2, 0), corner + (2, 2), corner + (0, 2)]),
                   True, "c", "third")
    geometry = arrange([triangle, square, third]).geometry
    mesh = _mesh(geometry, min_angle=0)
    union = shapely.union_all([shapely.Polygon(e.points) for e in (triangle, square, third)])
    assert mesh.area() == pytest.approx(union.area, rel=1e-9)
    assert _min_edge(mesh) > 1e-6


def test_the_heal_benchmark_runs_small(capsys):
    """benchmarks/bench_heal.py at a tiny size: its damaged map heals into its n x n cells
    (no timing asserted)."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "bench_heal.py"
    spec = importlib.util.spec_from_file_location("bench_heal", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    lines = bench.damaged_map(800, seed=3)
    result = bench.ours(lines)
    n = round((800 / 2) ** 0.5)
    assert len(result.geometry.region_points) == n * n
    # The map's frame is the square 0..n (its corners are not jittered).
    check_mesh(meshcore.triangulate(result.geometry), area=float(n * n))
    assert bench.main(["--reps", "1", "--sizes", "300"]) == 0
    out = capsys.readouterr().out
    assert "| map | 300 |" in out and "| map + coast | 300 |" in out


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), tolerance=st.sampled_from([1e-3, 3e-3, 0.02]))
def test_near_pairs_are_those_geos_finds(seed, tolerance):
    """The grid that finds the points to merge finds exactly GEOS's dwithin pairs."""
    from meshcore.arrangement import _near_pairs

    rng = np.random.default_rng(seed)
    points = np.round(rng.random((500, 2)) * 20) / 20
    points += rng.normal(0, tolerance, points.shape) * (rng.random((500, 1)) < 0.5)
    i, j = _near_pairs(points, tolerance)
    tree = shapely.STRtree(shapely.points(points))
    a, b = tree.query(shapely.points(points), predicate="dwithin", distance=tolerance)
    assert set(zip(i.tolist(), j.tolist())) == set(zip(a[a < b].tolist(), b[a < b].tolist()))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), big=st.booleans(), hashed=st.booleans())
def test_the_grid_finds_what_geos_finds(seed, big, hashed):
    """The spatial hash the noding uses, and the STRtree it hands crowded or huge boxes to:
    the same overlapping boxes, boxes meeting other boxes, and points in boxes, as GEOS's
    STRtree finds (boxes of every size, some empty, some huge), each pair once; and so does
    the direct comparison later noding rounds make for a few boxes."""
    from meshcore.arrangement import _boxes_meeting, _Grid

    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 400))
    lo = np.round(rng.random((m, 2)) * 20) / 20
    size = rng.exponential(0.05, (m, 2)) * (rng.random((m, 1)) < 0.9)
    if big:
        size[:3] *= 40
    hi = lo + size
    grid = _Grid(lo, hi)
    if not hashed:
        grid.ok = False            # as when the hash would do too much work
    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    tree = shapely.STRtree(boxes)

    def pairs(i, j):
        found = list(zip(i.tolist(), j.tolist()))
        assert len(set(found)) == len(found)      # each pair once
        return set(found)

    a, b = tree.query(boxes)
    assert pairs(*grid.overlapping()) == pairs(a[a < b], b[a < b])
    query_lo = np.round(rng.random((50, 2)) * 22) / 20 - 0.05
    query_hi = query_lo + rng.exponential(0.1, (50, 2))
    x, y = tree.query(shapely.box(query_lo[:, 0], query_lo[:, 1], query_hi[:, 0],
                                  query_hi[:, 1]))
    assert pairs(*grid.meeting(query_lo, query_hi)) == pairs(x, y)
    assert pairs(*_boxes_meeting(query_lo, query_hi, lo, hi)) == pairs(x, y)
    points = np.round(rng.random((200, 2)) * 22) / 20 - 0.05
    x, y = tree.query(shapely.points(points), predicate="intersects")
    assert pairs(*grid.containing(points)) == pairs(x, y)


def test_a_dense_detail_in_a_sparse_drawing_is_handed_to_the_tree():
    """Many short edges crowded into the cells sized for a drawing's long ones would make
    the hash pair each with each (quadratic): it counts the work first, and the STRtree
    answers instead, with the same pairs."""
    from meshcore.arrangement import _Grid

    rng = np.random.default_rng(5)
    sparse = rng.random((3000, 2)) * 100
    dense = 50 + rng.random((3000, 2)) * 0.5
    lo = np.concatenate([sparse, dense])
    hi = lo + np.concatenate([np.full((3000, 2), 1.0), np.full((3000, 2), 0.01)])
    grid = _Grid(lo, hi)
    assert grid.ok                   # the boxes themselves fill few cells each
    calls = []
    tree = grid.tree
    grid.tree = lambda: calls.append(1) or tree()
    i, j = grid.overlapping()
    assert calls, "the crowded cells went to the STRtree"
    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    a, b = shapely.STRtree(boxes).query(boxes)
    assert set(zip(i.tolist(), j.tolist())) == set(zip(a[a < b].tolist(), b[a < b].tolist()))
