"""Drawing and editing with simulated mouse clicks; assertions on the model and the layers."""

import numpy as np
import pytest
from conftest import HOLE, SQUARE, assert_points, click, draw
from PySide6 import QtCore

from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY


def test_draw_outer_polygon(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    state = window.document.state
    assert_points(state.vertices, SQUARE)
    assert state.segments.tolist() == [[0, 1], [1, 2], [2, 3], [3, 0]]
    assert (state.segment_kinds == OUTER_BOUNDARY).all()
    assert window.editing.problems == []
    drawn = window.layers.layers["geometry"].data
    assert_points(drawn["vertices"], SQUARE)
    assert window.document.dirty


def test_draw_hole_places_a_seed_inside(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    state = window.document.state
    assert state.n_segments == 8
    assert (state.segment_kinds[4:] == HOLE_BOUNDARY).all()
    assert len(state.holes) == 1
    x, y = state.holes[0]
    assert 4 < x < 6 and 4 < y < 6


def test_draw_open_interface_ends_with_enter(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "interface", [(1, 5), (5, 5.5), (9, 5)], close=False)
    state = window.document.state
    interface = state.segment_kinds == INTERFACE
    assert interface.sum() == 2
    # Both ends snapped onto the boundary's segments, so the interface meets it exactly.
    ends = state.vertices[state.segments[interface]].reshape(-1, 2)
    left, right = state.vertices[0, 0], state.vertices[1, 0]
    assert ends[:, 0].min() == left and ends[:, 0].max() == right
    # Open interface ends are fine, and a snapped end is a normal split (issue 15, bug 5):
    # the boundary's segments were split there, so nothing is reported.
    assert window.editing.problems == [] and window.editing.repairs == []
    assert state.n_segments == 4 + 2 + 2
    assert "Problem" not in window.message_label.text()


def test_insert_vertex_on_a_snapped_end_makes_no_duplicate(qtbot, window):
    """The old advice ("split the segment there") followed with Insert vertex: the vertex
    already there is used, not doubled, and no problem appears."""
    from app.model import geometry as doc_ops

    draw(qtbot, window, "outer", SQUARE)
    state = window.document.state
    # As before the fix: an end on the boundary's segment 0 without splitting it.
    on = tuple(state.vertices[state.segments[0]].mean(axis=0).tolist())
    state = doc_ops.replace(state, vertices=np.vstack([state.vertices, [on, (5, 5)]]),
                            segments=np.vstack([state.segments, [[4, 5]]]),
                            segment_kinds=np.r_[state.segment_kinds, [INTERFACE]].astype(np.int8),
                            segment_markers=np.r_[state.segment_markers, [3]].astype(np.int32))
    window.document.push("Unsplit", state)
    # Exactly on the segment: meshing splits it there, so it is no problem and no repair.
    assert window.editing.problems == [] and window.editing.repairs == []
    window.editing.insert_vertex(0, *on)
    state = window.document.state
    assert state.n_vertices == 6 and len(np.unique(state.vertices, axis=0)) == 6
    assert window.editing.problems == [] and window.editing.repairs == []


def test_overlapping_outer_boundaries_mesh_as_their_union(qtbot, window):
    """Issue 13's drawing: a bow tie (1,1)-(8,8)-(8,1)-(1,8) and a square whose first corner
    snapped onto its diagonal. Their union is meshed; the crossings are repairs, marked."""
    import shapely
    from meshcheck import check_mesh
    from test_files_and_mesh import mesh_and_wait

    draw(qtbot, window, "outer", [(1, 1), (8, 8), (8, 1), (1, 8)])
    draw(qtbot, window, "outer", [(5, 5), (10, 5), (10, 10), (5, 10)])
    assert window.editing.problems == []
    assert "crossing-segments" in {r.kind for r in window.editing.repairs}
    marks = window.layers.layers["problems"].data
    assert len(marks["locations"]) == len(window.editing.repairs)
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    check_mesh(window.session.mesh)
    # The shapes as clicked (a click lands near, not on, the point asked for).
    v = window.document.state.vertices
    bow = shapely.make_valid(shapely.Polygon(v[:4]))
    union = shapely.union_all([bow, shapely.Polygon(v[4:8])])
    assert window.session.mesh.area() == pytest.approx(union.area, rel=1e-9)


def test_snapping_reuses_existing_vertices(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "interface", [(1.05, 1.05), (9.03, 8.97)], close=False)
    state = window.document.state
    assert state.n_vertices == 4
    assert state.segments[-1].tolist() == [0, 2]


def test_undo_redo(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    assert window.document.state.n_segments == 8
    window.undo_action.trigger()
    assert window.document.state.n_segments == 4
    assert len(window.document.state.holes) == 0
    assert len(window.layers.layers["geometry"].data["segments"]) == 4
    window.redo_action.trigger()
    assert window.document.state.n_segments == 8
    assert len(window.document.state.holes) == 1
    window.undo_action.trigger()
    window.undo_action.trigger()
    assert window.document.state.is_empty
    assert not window.document.dirty


def test_select_move_and_delete_vertex(qtbot, window):
    draw(qtbot, window, "outer", SQUARE + [(5, 9.5)])
    window.set_tool("select")
    click(qtbot, window, 5, 9.5)
    assert window.editing.selection == {("vertex", 4)}
    assert window.layers.layers["geometry"].data["selection"] == [("vertex", 4)]
    # Drag it down by 1 with real mouse events.
    before = window.document.state.vertices[4].copy()
    canvas = window.canvas
    start, end = canvas.data_to_viewport(5, 9.5), canvas.data_to_viewport(5, 8.5)
    qtbot.mousePress(canvas.viewport(), QtCore.Qt.MouseButton.LeftButton, pos=start)
    for k in range(1, 6):
        pos = start + (end - start) * (k / 5)
        qtbot.mouseMove(canvas.viewport(), pos)
    qtbot.mouseRelease(canvas.viewport(), QtCore.Qt.MouseButton.LeftButton, pos=end)
    assert_points(window.document.state.vertices[4], (5, 8.5), tol=0.1)
    # One drag is one undo step.
    window.undo_action.trigger()
    assert window.document.state.vertices[4].tolist() == before.tolist()
    window.redo_action.trigger()
    click(qtbot, window, *window.document.state.vertices[4])
    window.delete_action.trigger()
    state = window.document.state
    assert state.n_vertices == 4 and state.n_segments == 3
    assert {p.kind for p in window.editing.problems} == {"unclosed-boundary"}


def test_insert_vertex_on_segment(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    window.set_tool("insert")
    click(qtbot, window, 5, 1.02)
    state = window.document.state
    assert state.n_vertices == 5
    assert_points(state.vertices[4], (5, 1))
    assert state.segments[:2].tolist() == [[0, 4], [4, 1]]
    assert (state.segment_kinds == OUTER_BOUNDARY).all()
    assert window.editing.problems == []


def test_region_seed_with_properties(qtbot, window, dialogs):
    draw(qtbot, window, "outer", SQUARE)
    dialogs.region_answer = (7, "silicon", "#ff0000", 0.5)
    window.set_tool("region")
    click(qtbot, window, 3, 3)
    state = window.document.state
    assert state.region_ids.tolist() == [7]
    assert state.region_names == ("silicon",)
    assert state.region_colors == ("#ff0000",)
    assert_points(state.region_points[0], (3, 3))
    assert state.region_max_areas.tolist() == [0.5]


def test_crossing_segments_marked(qtbot, window):
    draw(qtbot, window, "outer", [(1, 1), (9, 9), (9, 1), (1, 9)])
    problems = window.layers.layers["problems"].data
    assert problems["kinds"] == ["crossing-segments"]
    assert_points(problems["locations"][0], (5, 5))
    assert "cross" in window.message_label.text()


def test_vertex_table_edit_moves_vertex(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    model = window.vertex_table.vertex_model
    assert model.rowCount() == 4
    y = window.document.state.vertices[2, 1]
    model.setData(model.index(2, 0), 9.5)
    assert window.document.state.vertices[2].tolist() == [9.5, y]
    window.undo_action.trigger()
    assert window.document.state.vertices[2].tolist()[0] != 9.5


def test_coordinates_shown_in_status_bar(qtbot, window):
    canvas = window.canvas
    qtbot.mouseMove(canvas.viewport(), canvas.data_to_viewport(2.5, 7.5))
    text = window.coords_label.text()
    x, y = (float(t) for t in text.replace("x", "").split("y"))
    assert abs(x - 2.5) < 0.05 and abs(y - 7.5) < 0.05


def test_grid_snap(qtbot, window):
    window.snap_grid_action.trigger()
    window.canvas.grid_step = 1.0
    draw(qtbot, window, "outer", [(1.2, 0.9), (8.8, 1.1), (9.1, 8.7), (0.8, 9.2)])
    assert window.document.state.vertices.tolist() == [[1, 1], [9, 1], [9, 9], [1, 9]]


def test_a_drawing_healed_in_reading_shows_its_repairs(qtbot, window, tmp_path):
    """Opening a DXF whose squares cross: the crossings are repairs, marked where they are."""
    ezdxf = pytest.importorskip("ezdxf")
    document = ezdxf.new("R2010")
    msp = document.modelspace()
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 2), (0, 2)], close=True, dxfattribs={"layer": "a"})
    msp.add_lwpolyline([(1, 1), (3, 1), (3, 3), (1, 3)], close=True, dxfattribs={"layer": "b"})
    path = tmp_path / "crossing.dxf"
    document.saveas(path)
    assert window.files.open_path(path)
    crossings = [r for r in window.editing.repairs if r.kind == "crossing-segments"]
    assert crossings and "LWPOLYLINE #" in crossings[0].message
    assert {(round(r.x, 9), round(r.y, 9)) for r in crossings} <= {(2.0, 1.0), (1.0, 2.0)}
    marks = window.layers.layers["problems"].data
    assert len(marks["locations"]) == len(window.editing.problems) + len(window.editing.repairs)
    assert "repairs made in reading it" in window.message_label.text()
    assert window.editing.problems == []
