"""Geometries imported from drawings (.dxf through ezdxf, .svg): regions, holes, interfaces.

Each test draws what it reads (ezdxf writes the DXF, the SVG is text), meshes it, and compares
the mesh with the geometry intended: areas per region against the exact shapes (a curve's
segments lie within the tolerance of it, so the error is bounded), markers by where the
segments lie. Bad drawings go through the command line: exit 2, one line naming the entity.
"""

from __future__ import annotations

import math
import os
import re
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh, polygon_area
from strategies import star

import meshcore
from meshcore import cli
from meshcore.errors import InputError
from meshcore.examples import EXAMPLES_DIR
from meshcore.io import GEOMETRY_READERS, read_geometry, read_mesh

ezdxf = pytest.importorskip("ezdxf")


def _areas(mesh) -> dict[int, float]:
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    return {int(r): float(area[mesh.regions == r].sum()) for r in np.unique(mesh.regions)}


def _segments_where(mesh, predicate) -> set[int]:
    """The markers of the mesh's segments whose midpoints satisfy ``predicate(x, y)``."""
    middle = mesh.points[mesh.segments].mean(axis=1)
    return {int(m) for (x, y), m in zip(middle, mesh.segment_markers, strict=True)
            if predicate(x, y)}


def _mesh(path, **options):
    geometry = read_geometry(path)
    mesh = meshcore.mesh_geometry(geometry, min_angle=options.pop("min_angle", 20),
                                  **options).mesh
    check_mesh(mesh)
    return geometry, mesh


def _diagonal(*corners) -> float:
    return float(np.linalg.norm(np.subtract(*corners)))


def test_drawings_are_geometry_readers():
    assert ".dxf" in GEOMETRY_READERS and ".svg" in GEOMETRY_READERS


# -- DXF -----------------------------------------------------------------------------------

def _dxf(tmp_path, draw, name="drawing.dxf"):
    document = ezdxf.new("R2010")
    draw(document.modelspace(), document)
    path = tmp_path / name
    document.saveas(path)
    return path


def test_dxf_layers_give_materials_holes_and_interfaces(tmp_path):
    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (4, 0), (4, 2), (0, 2)], close=True,
                           dxfattribs={"layer": "silicon"})
        msp.add_circle((1, 1), 0.5, dxfattribs={"layer": "oxide"})
        msp.add_circle((3, 1), 0.5, dxfattribs={"layer": "Hole"})
        msp.add_line((2, 0), (2, 2), dxfattribs={"layer": "junction"})
        msp.add_text("not geometry", dxfattribs={"layer": "notes"})

    geometry, mesh = _mesh(_dxf(tmp_path, draw))
    # Labels are numbered in order of appearance; regions take their loop's label.
    assert sorted(set(zip(geometry.region_ids.tolist(), geometry.region_names))) == [
        (1, "silicon"), (2, "oxide")]
    assert len(geometry.holes) == 1 and np.hypot(*(geometry.holes[0] - (3, 1))) < 0.5
    tolerance = 1e-3 * _diagonal((0, 0), (4, 2))
    disk = math.pi * 0.25
    areas = _areas(mesh)
    # A circle's segments are chords: the polygon is inside, within tolerance x perimeter.
    assert 0 < disk - areas[2] <= math.pi * tolerance
    assert 0 < disk - (8 - areas[1] - areas[2]) <= math.pi * tolerance
    assert set(areas) == {1, 2}
    # The circles' vertices lie on them; no chord strays more than the tolerance.
    for centre, marker in (((1, 1), 2), ((3, 1), 3)):
        on = mesh.segments[mesh.segment_markers == marker]
        radius = np.hypot(*(mesh.points[on] - centre).transpose(2, 0, 1))
        np.testing.assert_allclose(radius, 0.5, rtol=1e-12)
        middle = np.hypot(*(mesh.points[on].mean(axis=1) - centre).T)
        assert (0.5 - middle).max() <= tolerance
    assert _segments_where(mesh, lambda x, y: abs(x - 2) < 1e-12) == {4}
    assert _segments_where(mesh, lambda x, y: y in (0, 2) or x in (0, 4)) == {1}


def test_dxf_lines_that_meet_end_to_end_are_a_loop_and_keep_their_markers(tmp_path):
    def draw(msp, _):
        msp.add_line((0, 0), (3, 0), dxfattribs={"layer": "anode"})
        msp.add_line((3, 1), (3, 0), dxfattribs={"layer": "wall"})   # drawn backwards
        msp.add_line((3, 1), (0, 1), dxfattribs={"layer": "cathode"})
        msp.add_line((0, 1), (0, 0), dxfattribs={"layer": "wall"})

    geometry, mesh = _mesh(_dxf(tmp_path, draw))
    assert geometry.region_names == [""]    # a loop of mixed layers has no label
    assert _areas(mesh) == {int(geometry.region_ids[0]): pytest.approx(3.0, rel=1e-12)}
    assert _segments_where(mesh, lambda x, y: y == 0) == {1}
    assert _segments_where(mesh, lambda x, y: x in (0, 3)) == {2}
    assert _segments_where(mesh, lambda x, y: y == 1) == {3}


def test_dxf_nesting_makes_one_material_per_layer_with_interfaces(tmp_path):
    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (4, 0), (4, 4), (0, 4)], close=True)
        msp.add_lwpolyline([(1, 1), (3, 1), (3, 3), (1, 3)], close=True)

    geometry, mesh = _mesh(_dxf(tmp_path, draw))
    # Both on layer 0: one material, and the inner square stays as an interface.
    assert len(geometry.region_points) == 2 and set(geometry.region_ids.tolist()) == {1}
    assert _areas(mesh) == {1: pytest.approx(16.0, rel=1e-12)}
    inner = mesh.points[mesh.segments].mean(axis=1)
    on_inner = ((np.abs(inner - 2).max(axis=1) - 1) ** 2 < 1e-24)
    assert on_inner.sum() >= 4
    assert math.isclose(sum(np.linalg.norm(np.subtract(*mesh.points[s])) for s in
                            mesh.segments[on_inner]), 8.0, rel_tol=1e-12)


def test_dxf_bulges_arcs_ellipses_splines_and_blocks(tmp_path):
    def draw(msp, document):
        # A stadium: two straight sides and two semicircles (bulge 1), 4 x 2.
        msp.add_lwpolyline([(0, 0, 1), (0, 2, 0), (-4, 2, 1), (-4, 0, 0)], format="xyb",
                           close=True, dxfattribs={"layer": "stadium"})
        # A half disk from an ARC and a LINE that meet.
        msp.add_arc((10, 0), 1, 0, 180, dxfattribs={"layer": "half"})
        msp.add_line((9, 0), (11, 0), dxfattribs={"layer": "half"})
        # An ellipse, semi-axes 2 and 1.
        msp.add_ellipse((20, 0), major_axis=(0, 2), ratio=0.5, dxfattribs={"layer": "ellipse"})
        # A spline that ends where it starts, inside the ellipse: a mere interface (its
        # layer says so), so it bounds no region.
        msp.add_open_spline([(19.5, -0.3), (20.5, -0.3), (20.5, 0.3), (19.5, 0.3),
                             (19.5, -0.3)], dxfattribs={"layer": "interface"})
        # A block of one unit square, inserted at x = 30 scaled by 2 and rotated 90 degrees.
        block = document.blocks.new("SQUARE")
        block.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
        msp.add_blockref("SQUARE", (30, 0), dxfattribs={"xscale": 2, "yscale": 2,
                                                         "rotation": 90, "layer": "blocks"})

    geometry, mesh = _mesh(_dxf(tmp_path, draw))
    ids = dict(zip(geometry.region_names, geometry.region_ids.tolist()))
    assert set(ids) == {"stadium", "half", "ellipse", "blocks"}
    tolerance = 1e-3 * _diagonal((-5, -2), (32, 2))
    areas = _areas(mesh)
    assert 0 < 8 + math.pi - areas[ids["stadium"]] <= 2 * math.pi * tolerance
    assert 0 < math.pi / 2 - areas[ids["half"]] <= math.pi * tolerance
    ellipse_perimeter = 9.7  # Ramanujan's approximation for semi-axes 2 and 1 is 9.688
    assert 0 < 2 * math.pi - areas[ids["ellipse"]] <= ellipse_perimeter * tolerance
    assert areas[ids["blocks"]] == pytest.approx(4.0, rel=1e-12)
    square = mesh.points[mesh.triangles[mesh.regions == ids["blocks"]]].reshape(-1, 2)
    np.testing.assert_allclose([square.min(axis=0), square.max(axis=0)],
                               [[28, 0], [30, 2]], atol=1e-12)
    spline = mesh.segments[mesh.segment_markers == list(ids).index("ellipse") + 3]
    assert len(spline) > 4


def test_dxf_shared_and_partly_shared_edges_become_shared_segments(tmp_path):
    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True,
                           dxfattribs={"layer": "a"})
        msp.add_lwpolyline([(2, 0), (4, 0), (4, 1), (2, 1)], close=True,
                           dxfattribs={"layer": "b"})
        # Sits on the top edge of both, its corners in the middle of their edges.
        msp.add_lwpolyline([(1, 1), (3, 1), (3, 2), (1, 2)], close=True,
                           dxfattribs={"layer": "c"})
        # A contact drawn over part of the boundary marks it.
        msp.add_line((0, 0), (1, 0), dxfattribs={"layer": "contact"})

    geometry, mesh = _mesh(_dxf(tmp_path, draw))
    keys = {tuple(sorted(s)) for s in geometry.segments.tolist()}
    assert len(keys) == len(geometry.segments)   # no segment twice
    assert len(geometry.vertices) == 11          # the corners and the contact's end, once
    assert _areas(mesh) == {1: pytest.approx(2), 2: pytest.approx(2), 3: pytest.approx(2)}
    assert _segments_where(mesh, lambda x, y: y == 0 and x < 1) == {4}
    assert _segments_where(mesh, lambda x, y: y == 0 and x > 1) == {1, 2}
    # Repairs are for flawed input; a clean drawing needs none.
    assert meshcore.mesh_geometry(geometry).mesh.repairs == []


# -- SVG -----------------------------------------------------------------------------------

def _svg(tmp_path, body: str, name="drawing.svg"):
    path = tmp_path / name
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                    '<svg xmlns="http://www.w3.org/2000/svg" '
                    'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
                    'viewBox="0 0 100 60">\n' + textwrap.dedent(body).strip() + "\n</svg>\n")
    return path


def test_svg_shapes_transforms_layers_and_classes(tmp_path):
    path = _svg(tmp_path, """
        <g inkscape:groupmode="layer" inkscape:label="silicon" transform="translate(10,5)">
          <rect x="0" y="0" width="80" height="40"/>
          <path id="p7" class="junction" d="M 0 30 C 20 20 60 40 80 30"/>
        </g>
        <g transform="scale(2)">
          <circle class="oxide" cx="15" cy="10" r="4" transform="translate(5,2.5)"/>
        </g>
        <polygon class="hole" points="60,10 70,10 70,20 60,20" transform="rotate(30 65 15)"/>
        <g style="fill:none;display:none"><rect width="1000" height="1000"/></g>
        <defs><rect id="unused" width="500" height="500"/></defs>
        <text x="0" y="0">a label</text>
    """)
    geometry, mesh = _mesh(path)
    ids = dict(zip(geometry.region_names, geometry.region_ids.tolist()))
    assert set(ids) == {"silicon", "oxide"}
    # y points up: the rectangle (10..90) x (5..45) is (10..90) x (-45..-5).
    np.testing.assert_array_equal([mesh.points.min(axis=0), mesh.points.max(axis=0)],
                                  [[10, -45], [90, -5]])
    tolerance = 1e-3 * _diagonal((10, 5), (90, 45))
    areas = _areas(mesh)
    disk = math.pi * 8**2    # r = 4, scaled by 2; centre (2 (15 + 5), 2 (10 + 2.5)) = (40, 25)
    assert 0 < disk - areas[ids["oxide"]] <= 2 * math.pi * 8 * tolerance
    assert areas[ids["silicon"]] + areas[ids["oxide"]] == pytest.approx(3200 - 100, rel=1e-12)
    oxide = mesh.points[mesh.triangles[mesh.regions == ids["oxide"]]].reshape(-1, 2)
    np.testing.assert_allclose(np.hypot(*(oxide - (40, -25)).T).max(), 8, rtol=1e-12)
    # The rotated square hole: its corners turned by 30 degrees about (65, 15).
    hole = geometry.vertices[np.hypot(*(geometry.vertices - (65, -15)).T) < 7.5]
    turned = np.array([[60, 10], [70, 10], [70, 20], [60, 20]]) - (65, 15)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    turned = turned @ np.array([[c, s], [-s, c]]) + (65, 15)
    np.testing.assert_allclose(sorted(map(tuple, hole)),
                               sorted(map(tuple, turned * (1, -1))), atol=1e-12)
    # The cubic interface: its vertices lie on the curve, x(t) = 60 t + 60 t^2 - 40 t^3 + 10
    # (increasing), y(t) = 30 - 30 t + 90 t^2 - 60 t^3 + 5, before the flip.
    points = geometry.vertices[np.unique(geometry.segments[geometry.segment_markers == 2])]
    assert len(points) > 4
    for x, y in points:
        t = [r.real for r in np.roots([-40, 60, 60, 10 - x]) if abs(r.imag) < 1e-9
             and -1e-9 <= r.real <= 1 + 1e-9]
        assert len(t) == 1
        assert -y == pytest.approx(35 - 30 * t[0] + 90 * t[0] ** 2 - 60 * t[0] ** 3, abs=1e-9)


def test_svg_paths_with_arcs_subpaths_and_rounded_rects(tmp_path):
    path = _svg(tmp_path, """
        <path class="stadium" d="M 0 0 h 4 a 1 1 0 0 1 0 2 h -4 A 1 1 0 0 1 0 0 z"/>
        <rect class="rounded" x="10" y="0" width="4" height="2" rx="0.5"/>
        <path class="ring" d="M 20 0 h 4 v 4 h -4 z M 21 1 h 2 v 2 h -2 z"/>
        <polyline class="closed" points="30,0 32,0 32,2 30,0"/>
    """)
    geometry, mesh = _mesh(path)
    ids = dict(zip(geometry.region_names, geometry.region_ids.tolist()))
    areas = _areas(mesh)
    tolerance = 1e-3 * _diagonal((-1, 0), (32, 4))
    assert 0 < 8 + math.pi - areas[ids["stadium"]] <= 2 * math.pi * tolerance
    assert 0 < 8 - (4 - math.pi) * 0.25 - areas[ids["rounded"]] <= math.pi * tolerance
    # Two subpaths of one path: two loops, nested, one material (no "hole" label).
    assert areas[ids["ring"]] == pytest.approx(16, rel=1e-12)
    assert areas[ids["closed"]] == pytest.approx(2, rel=1e-12)


@settings(max_examples=20, deadline=None)
@given(data=st.data(), with_hole=st.booleans(), fmt=st.sampled_from(["svg", "dxf"]))
def test_random_nested_polygons_mesh_to_their_areas(tmp_path_factory, data, with_hole, fmt):
    """A star-shaped outline holding a ring material, maybe with a hole in it."""
    outer = star(data.draw, data.draw(st.integers(3, 16)), 0.6, 1.0)
    ring = star(data.draw, data.draw(st.integers(3, 12)), 0.3, 0.5)
    hole = star(data.draw, data.draw(st.integers(3, 8)), 0.1, 0.2) if with_hole else None
    shapes = [("outer", outer), ("ring", ring)] + ([("hole", hole)] if with_hole else [])
    directory = tmp_path_factory.mktemp("random")
    if fmt == "svg":
        body = "\n".join(f'<polygon class="{label}" points="'
                         + " ".join(f"{x!r},{-y!r}" for x, y in points) + '"/>'
                         for label, points in shapes)
        path = _svg(directory, body)
    else:
        def draw(msp, _):
            for label, points in shapes:
                msp.add_lwpolyline(points, close=True, dxfattribs={"layer": label})

        path = _dxf(directory, draw)
    geometry, mesh = _mesh(path, min_angle=0)
    # The vertices are those drawn, exactly (SVG's y flipped back).
    drawn = sorted(p for _, points in shapes for p in points)
    assert sorted(map(tuple, geometry.vertices.tolist())) == drawn
    ids = dict(zip(geometry.region_names, geometry.region_ids.tolist()))
    areas = _areas(mesh)
    inner = abs(polygon_area(hole)) if with_hole else 0.0
    assert areas[ids["outer"]] == pytest.approx(abs(polygon_area(outer))
                                                - abs(polygon_area(ring)), abs=1e-9)
    assert areas[ids["ring"]] == pytest.approx(abs(polygon_area(ring)) - inner, abs=1e-9)
    assert set(areas) == {ids["outer"], ids["ring"]}


def test_the_bundled_example_drawings_mesh_alike():
    """mosfet.dxf and mosfet.svg draw one device, the SVG 6 units higher (y points down)."""
    results = {}
    for name in ("mosfet.dxf", "mosfet.svg"):
        geometry, mesh = _mesh(EXAMPLES_DIR / name, max_area=0.5)
        names = dict(zip(geometry.region_ids.tolist(), geometry.region_names))
        results[name] = ({names[r]: a for r, a in _areas(mesh).items()},
                         mesh.points.min(axis=0), mesh.points.max(axis=0))
    dxf, svg = results["mosfet.dxf"], results["mosfet.svg"]
    assert set(dxf[0]) == {"silicon", "n+", "oxide", "poly"}
    for material, area in dxf[0].items():
        assert svg[0][material] == pytest.approx(area, rel=1e-9)
    assert dxf[0]["oxide"] == pytest.approx(1.0) and dxf[0]["poly"] == pytest.approx(4.0)
    # Two half discs of radius 1.25, drawn to within 1/1000 of the diagonal.
    wells = math.pi * 1.25**2
    assert 0 < wells - dxf[0]["n+"] <= 2 * math.pi * 1.25 * 1e-3 * math.hypot(10, 5.25)
    np.testing.assert_allclose(dxf[1:], [(0, 0), (10, 5.25)])
    np.testing.assert_allclose(svg[1:], [(0, -6), (10, -0.75)])


def test_the_cli_meshes_a_drawing(tmp_path, capsys):
    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True,
                           dxfattribs={"layer": "si"})

    source = _dxf(tmp_path, draw)
    assert cli.main(["mesh", str(source), "-o", str(tmp_path / "out.vtu"), "-q"]) == 0
    mesh = read_mesh(tmp_path / "out.vtu")
    assert _areas(mesh) == {1: pytest.approx(2, rel=1e-12)}
    # As the README shows it, with the region names reaching Gmsh.
    for name in ("mosfet.dxf", "mosfet.svg"):
        output = tmp_path / f"{name}.msh"
        assert cli.main(["mesh", str(EXAMPLES_DIR / name), "-o", str(output), "-q"]) == 0
        assert b'"n+"' in output.read_bytes() and b'"silicon"' in output.read_bytes()


# -- bad drawings --------------------------------------------------------------------------

def _crossing(msp, _):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
    msp.add_lwpolyline([(1, 1), (3, 1), (3, 3), (1, 3)], close=True)


def _crossing_at_vertices(msp, _):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
    # Crosses the square only where its own vertices lie on the square's edges.
    msp.add_lwpolyline([(1, -1), (3, -1), (3, 1), (2, 1), (1, 1), (1, 0)], close=True)


def _bow_tie(msp, _):
    msp.add_lwpolyline([(0, 0), (3, 3), (3, 0), (0, 2)], close=True)


def _line_only(msp, _):
    msp.add_line((0, 0), (1, 1))


def _line_outside(msp, _):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
    msp.add_line((3, 0), (3, 2))


def _only_holes(msp, _):
    msp.add_circle((0, 0), 1, dxfattribs={"layer": "holes"})


def _zero_length(msp, _):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
    msp.add_line((1, 1), (1, 1))


def _flat_loop(msp, _):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
    msp.add_lwpolyline([(0.5, 1), (1, 1), (1.5, 1)], close=True)


# Drawings that are refused as drawn (``--strict``); all but "no loop" and "only holes" are
# healed by default (tests/core/test_arrangement.py checks the result of each repair).
BAD_DXF = [
    ("crossing loops", _crossing, r"LWPOLYLINE #\w+ on layer '0' crosses LWPOLYLINE #\w+"),
    ("crossing at vertices", _crossing_at_vertices,
     r"LWPOLYLINE #\w+ on layer '0' overlaps LWPOLYLINE #\w+ on layer '0' \(both hold"),
    ("bow tie", _bow_tie, r"LWPOLYLINE #\w+ on layer '0' crosses itself at \(1.2, 1.2\)"),
    ("no loop", _line_only, "no closed loop"),
    ("line outside", _line_outside, r"LINE #\w+ on layer '0' lies outside every region"),
    ("only holes", _only_holes, "every loop of the drawing is a hole"),
    ("zero-length line", _zero_length, r"LINE #\w+ on layer '0' has zero length"),
    ("flat loop", _flat_loop, "encloses no area"),
]


def _one_line_error(capsys, tmp_path, source, *options):
    output = tmp_path / "out.vtu"
    code = cli.main(["mesh", str(source), "-o", str(output), *options])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not output.exists()
    return err


REFUSED_EVEN_HEALED = ("no loop", "only holes")


@pytest.mark.parametrize("what, draw, message", BAD_DXF, ids=[c[0] for c in BAD_DXF])
def test_a_bad_dxf_exits_2_naming_the_entity(tmp_path, capsys, what, draw, message):
    source = _dxf(tmp_path, draw)
    err = _one_line_error(capsys, tmp_path, source, "--strict")
    assert err.startswith(f"leppmesh: {source}: ")
    assert re.search(message, err), err


@pytest.mark.parametrize("what, draw, message", BAD_DXF, ids=[c[0] for c in BAD_DXF])
def test_a_damaged_dxf_is_healed_with_a_warning_naming_the_entity(tmp_path, capsys, what,
                                                                  draw, message):
    source = _dxf(tmp_path, draw)
    if what in REFUSED_EVEN_HEALED:
        err = _one_line_error(capsys, tmp_path, source)
        assert re.search(message, err), err
        return
    output = tmp_path / "out.vtu"
    assert cli.main(["mesh", str(source), "-o", str(output), "--min-angle", "20"]) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if line.startswith("warning: ")]
    assert warnings and all(re.match(rf"warning: {re.escape(str(source))}: "
                                     r"(LINE|LWPOLYLINE) #\w+ on layer '0' ", line)
                            for line in warnings), err
    check_mesh(read_mesh(output))


def test_the_handle_in_a_dxf_error_is_the_entity_s(tmp_path):
    handles = {}

    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True)
        handles["line"] = msp.add_line((3, 0), (3, 2), dxfattribs={"layer": "x"}).dxf.handle

    with pytest.raises(InputError, match=f"LINE #{handles.get('line', '')}") as caught:
        read_geometry(_dxf(tmp_path, draw), strict=True)
    assert f"#{handles['line']} " in str(caught.value)


def test_a_corrupt_dxf_exits_2(tmp_path, capsys):
    source = tmp_path / "broken.dxf"
    source.write_text("0\nSECTION\n2\nENTITIES\n0\nLINE\n")
    err = _one_line_error(capsys, tmp_path, source)
    assert err.startswith(f"leppmesh: {source}: cannot read as DXF")


BAD_SVG = [
    ("malformed path data", '<path id="p1" d="M 0 0 L 1 x"/>', 2,
     r'<path id="p1">: cannot read the path data'),
    ("bad transform", '<rect width="1" height="1" transform="rotat(3)"/>', 2,
     r"<rect> \(no id\): cannot read transform"),
    ("a clone", '<rect id="r" width="1" height="1"/>\n<use id="c1" href="#r"/>', 3,
     r'<use id="c1">: clones'),
    ("units", '<circle id="c" r="1mm"/>', 2, r"r='1mm' is not a number"),
    ("odd points", '<polygon id="q" points="0,0 1,0 1"/>', 2, "expected pairs"),
    ("not XML", '<rect width="1" height="1">', 3, "not well-formed XML"),
    ("crossing", '<rect id="a" width="2" height="2"/>\n<rect id="b" x="1" y="1" width="2" '
     'height="2"/>', 2, r'<rect id="a"> crosses <rect id="b">'),
]


@pytest.mark.parametrize("what, body, line, message", BAD_SVG, ids=[c[0] for c in BAD_SVG])
def test_a_bad_svg_exits_2_naming_the_element_and_line(tmp_path, capsys, what, body, line,
                                                       message):
    source = tmp_path / "bad.svg"
    source.write_text('<svg xmlns="http://www.w3.org/2000/svg">\n' + body
                      + ("\n</svg>\n" if what != "not XML" else "\n"))
    err = _one_line_error(capsys, tmp_path, source, *(["--strict"] if what == "crossing"
                                                      else []))
    assert err.startswith(f"leppmesh: {source}:{line}: "), err
    assert re.search(message, err), err


def test_a_file_that_is_not_svg_is_an_input_error(tmp_path):
    source = tmp_path / "x.svg"
    source.write_text("<html><body/></html>")
    with pytest.raises(InputError, match="not an SVG file"):
        read_geometry(source)
    assert os.listdir(tmp_path) == ["x.svg"]


def test_markers_are_named_by_their_labels_healed_or_strict(tmp_path):
    def draw(msp, _):
        msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True,
                           dxfattribs={"layer": "si"})
        msp.add_line((0, 0), (1, 0), dxfattribs={"layer": "contact"})

    source = _dxf(tmp_path, draw)
    for strict in (False, True):
        geometry = read_geometry(source, strict=strict)
        # "si" names the material, so its outline keeps the default name: a physical
        # group's name is unique across dimensions (issue 14).
        assert geometry.marker_names == {2: "contact"}
        named = {geometry.marker_names.get(m, f"boundary_{m}")
                 for m in geometry.segment_markers.tolist()}
        assert named == {"boundary_1", "contact"}
