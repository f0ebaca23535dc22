"""The rough edges a new user hit (issue 15), each driven through the real widgets: key clicks
into the boxes, mouse clicks on the plot's viewport, the window's shortcuts."""

import numpy as np
import pytest
from conftest import SQUARE, click, draw
from PySide6 import QtCore, QtGui, QtWidgets

Key = QtCore.Qt.Key
CTRL = QtCore.Qt.KeyboardModifier.ControlModifier
SHIFT = QtCore.Qt.KeyboardModifier.ShiftModifier


def type_into(qtbot, box, text, enter=True):
    """Select all in the box and type the text, as a user does, then Enter."""
    box.setFocus()
    box.selectAll()
    qtbot.keyClick(box, Key.Key_Delete)
    qtbot.keyClicks(box, text)
    if enter:
        qtbot.keyClick(box, Key.Key_Return)


# -- 1. the max area box -----------------------------------------------------------------------
@pytest.mark.parametrize("typed, value", [("1e-9", 1e-9), ("0.000000001", 1e-9),
                                          ("0.00001", 1e-5), ("2.5E3", 2500.0),
                                          ("0.5", 0.5), ("7", 7.0)])
def test_max_area_accepts_any_positive_number_as_typed(qtbot, window, typed, value):
    box = window.max_area_box
    type_into(qtbot, box, typed)
    assert box.text() == typed  # shown as typed
    assert box.value() == value
    assert window.mesh_settings()[1] == value


@pytest.mark.parametrize("typed", ["", "none", "None"])
def test_max_area_empty_or_none_is_no_limit(qtbot, window, typed):
    box = window.max_area_box
    type_into(qtbot, box, "0.5")
    type_into(qtbot, box, typed)
    assert box.error is None and window.mesh_settings()[1] is None


@pytest.mark.parametrize("typed, why", [("abc", "not a number"), ("-1", "negative"),
                                        ("0", "zero"), ("1e-9x", "not a number"),
                                        ("inf", "not a finite")])
def test_max_area_refuses_invalid_text_visibly(qtbot, window, typed, why):
    draw(qtbot, window, "outer", SQUARE)
    box = window.max_area_box
    type_into(qtbot, box, "0.5")
    type_into(qtbot, box, typed)
    assert box.text() == typed  # never rewritten
    assert box.error and why in box.error
    assert "d00000" in box.styleSheet()  # red
    assert "Max area refused" in window.message_label.toolTip()
    assert why in window.message_label.toolTip()
    # Meshing refuses too, saying why, and does not mesh with a mangled value.
    with qtbot.waitSignal(window.meshFinished) as done:
        window.mesh_action.trigger()
    assert done.args == [False] and window.session.mesh is None
    assert "Max area refused" in window.message_label.toolTip()
    type_into(qtbot, box, "0.25")
    assert box.error is None and box.styleSheet() == "" and box.value() == 0.25


def test_a_tiny_max_area_reaches_the_mesher(qtbot, window):
    """1e-3 of the square's area per triangle: far more triangles than with no limit (the
    spin box turned 0.00001-like values into none)."""
    draw(qtbot, window, "outer", SQUARE)
    type_into(qtbot, window.max_area_box, "0.5")
    window.meshing.mesh_now(synchronous=True)
    coarse = window.session.mesh.n_triangles
    type_into(qtbot, window.max_area_box, "5e-2")
    window.meshing.mesh_now(synchronous=True)
    fine = window.session.mesh
    assert fine.n_triangles > 5 * coarse
    a, b, c = (fine.points[fine.triangles[:, k]] for k in range(3))
    doubled = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    assert doubled.max() / 2 <= 5e-2 * (1 + 1e-9)


# -- 8. long descriptions, export extensions, Ctrl+Shift+Z -------------------------------------
def test_long_status_text_is_elided_with_a_tooltip(qtbot, window):
    window.resize(1280, 800)
    qtbot.wait(20)
    text = ("Next step 1234 (obtuse-angle postprocess): " + "a long reason " * 40
            + "at (1.234, 5.678)")
    window.show_message(text)
    label = window.message_label
    metrics = QtGui.QFontMetrics(label.font())
    assert metrics.horizontalAdvance(label.text()) <= label.contentsRect().width()
    assert label.text().endswith("\N{HORIZONTAL ELLIPSIS}")
    assert label.toolTip() == text and label.fullText() == text
    # The window did not grow to fit it.
    assert window.width() == 1280
    window.show_message("short")
    assert label.text() == "short"


def test_export_mesh_without_extension_adds_one(qtbot, window, dialogs, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    dialogs.save_path_answer = str(tmp_path / "result")
    window.export_mesh_action.trigger()
    assert (tmp_path / "result.vtu").exists()
    assert not dialogs.errors
    assert "result.vtu" in window.message_label.toolTip()


def test_save_path_dialog_adds_the_chosen_filters_extension():
    from app.dialogs import MESH_FILTER, with_suffix

    assert with_suffix("/x/out", MESH_FILTER, "Gmsh 2.2 (*.msh)") == ("/x/out.msh", ".msh")
    assert with_suffix("/x/out", MESH_FILTER) == ("/x/out.vtu", ".vtu")
    assert with_suffix("/x/out.ele", MESH_FILTER) == ("/x/out.ele", "")


def test_ctrl_shift_z_redoes(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    window.activateWindow()
    window.canvas.setFocus()
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    assert window.document.state.is_empty
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL | SHIFT)
    assert window.document.state.n_segments == 4
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    qtbot.keyClick(window.canvas, Key.Key_Y, CTRL)
    assert window.document.state.n_segments == 4




def press(qtbot, window, action):
    """A real click on the toolbar button of an action."""
    button = window.meshing_toolbar.widgetForAction(action)
    assert button is not None and button.isEnabled(), action.text()
    qtbot.mouseClick(button, QtCore.Qt.MouseButton.LeftButton)


def status(window):
    return window.message_label.toolTip()


# -- 3. Undo during a run to the end -----------------------------------------------------------
def test_undo_during_a_run_to_the_end_says_what_happened(qtbot, window):
    window.min_angle_box.setValue(30.0)
    window.max_area_box.setValue(0.0001)  # millions of triangles: seconds of refinement
    assert window.files.open_example("circles")
    stepper = window.stepper
    window.set_tool("region")
    click(qtbot, window, 1.0, 1.0)  # an edit to undo (a seed, in the outer material)
    press(qtbot, window, stepper.end_action)
    assert stepper.busy
    qtbot.waitUntil(lambda: status(window).startswith("Refining:"), timeout=60000)
    assert stepper.busy, "the run ended before the undo: make it longer"
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    qtbot.wait(300)  # late progress reports of the stopped run must not come back
    text = status(window)
    assert not text.startswith("Refining"), text
    assert "Run stopped at step" in text and "geometry changed" in text
    assert "out of date" in text
    assert not stepper.busy and not window.progress.isVisible()
    assert window.outdated_mark.shown


# -- 6. edits keep the result, marked out of date -----------------------------------------------
def test_placing_a_seed_keeps_the_mesh_marked_out_of_date(qtbot, window, dialogs, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    mesh = window.session.mesh
    n = window.layers.layers["mesh"].data["n_triangles"]
    mark = window.outdated_mark
    assert not mark.shown and not mark.banner.isVisible()
    window.set_tool("region")
    click(qtbot, window, 3, 3)
    assert window.session.mesh is mesh and window.layers.layers["mesh"].data["n_triangles"] == n
    assert mark.shown and mark.banner.isVisible() and mark.veil.isVisible()
    assert "Mesh out of date" in mark.banner.text() and "out of date" in status(window)
    # An out-of-date mesh is not exported as if it were the geometry's.
    dialogs.save_path_answer = str(tmp_path / "stale.vtu")
    window.export_mesh_action.trigger()
    assert not (tmp_path / "stale.vtu").exists() and "out of date" in status(window)
    # Undo brings back the geometry the mesh was made from: up to date again; Redo: not.
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    assert not mark.shown and not mark.banner.isVisible() and window.session.mesh is mesh
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL | SHIFT)
    assert mark.shown
    window.meshing.mesh_now(synchronous=True)
    assert not mark.shown and window.session.mesh is not mesh


def test_undo_during_play_keeps_the_session(qtbot, window):
    window.min_angle_box.setValue(30.0)
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "interface", [(2, 2), (8, 7)], close=False)
    stepper = window.stepper
    press(qtbot, window, stepper.step_action)  # the session starts
    r = stepper.session.refiner
    press(qtbot, window, stepper.play_action)
    qtbot.waitUntil(lambda: r.n_inserted >= 3, timeout=10000)
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)  # the interface goes
    assert not stepper.playing
    n = r.n_inserted
    qtbot.wait(300)
    assert r.n_inserted == n and stepper.session.refiner is r  # paused, kept
    assert window.outdated_mark.shown and "Play paused" in status(window)
    assert window.layers.layers["mesh"].data["n_triangles"] == r.mesh.n_triangles
    assert window.layers.layers["step"].data == {}
    # Redo: the same session, up to date, its next step drawn again and steppable.
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL | SHIFT)
    assert not window.outdated_mark.shown
    assert window.layers.layers["step"].data["target"] == r.peek()["target"]
    press(qtbot, window, stepper.step_action)
    assert stepper.session.refiner is r and r.n_inserted == n + 1
    # After an edit, Step starts from the edited geometry.
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    press(qtbot, window, stepper.step_action)
    assert stepper.session.refiner is not r and stepper.session.refiner.n_inserted == 0
    assert not window.outdated_mark.shown
    assert window.session.mesh.n_vertices == 4  # the square's triangulation, without the interface


def test_ctrl_z_after_mesh_keeps_the_mesh(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", [(4, 4), (6, 4), (6, 6), (4, 6)])
    window.meshing.mesh_now(synchronous=True)
    mesh = window.session.mesh
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    assert window.session.mesh is mesh and window.outdated_mark.shown
    assert window.layers.layers["mesh"].data["n_triangles"] == mesh.n_triangles
    # Back, on the kept session, says why it does nothing.
    press(qtbot, window, window.stepper.back_action)
    assert "Undo or Redo brings it back" in status(window)


# -- 4. a region seed outside the domain --------------------------------------------------------
def test_region_seed_outside_is_reported_marked_and_kept(qtbot, window, dialogs):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", [(4, 4), (6, 4), (6, 6), (4, 6)])
    window.set_tool("region")
    dialogs.region_answer = (7, "oxide", "", 0.0)
    click(qtbot, window, 9.6, 5)  # outside the square
    state = window.document.state
    assert state.region_ids.tolist() == [7]  # kept, with the id chosen
    assert "outside the domain" in status(window)
    kinds = window.layers.layers["problems"].data["kinds"]
    assert kinds == ["seed-outside"]
    np.testing.assert_allclose(window.layers.layers["problems"].data["locations"][0],
                               state.region_points[0])
    # In the hole is outside too.
    dialogs.region_answer = (8, "", "", 0.0)
    click(qtbot, window, 5, 5)
    assert window.layers.layers["problems"].data["kinds"] == ["seed-outside"] * 2
    # Dragged inside, the seed keeps its id and the mark goes.
    window.set_tool("select")
    canvas = window.canvas
    start, end = canvas.data_to_viewport(9.6, 5), canvas.data_to_viewport(8, 5)
    qtbot.mousePress(canvas.viewport(), QtCore.Qt.MouseButton.LeftButton, pos=start)
    for k in range(1, 6):
        qtbot.mouseMove(canvas.viewport(), start + (end - start) * (k / 5))
    qtbot.mouseRelease(canvas.viewport(), QtCore.Qt.MouseButton.LeftButton, pos=end)
    assert window.document.state.region_ids.tolist() == [7, 8]
    assert window.layers.layers["problems"].data["kinds"] == ["seed-outside"]
    window.meshing.mesh_now(synchronous=True)
    assert 7 in set(window.session.mesh.regions.tolist())
    assert "outside the domain ignored" in status(window)


# -- 7. silent no-ops ---------------------------------------------------------------------------
@pytest.mark.parametrize("how", ["enter", "right"])
def test_ending_a_boundary_of_two_points_says_why_not(qtbot, window, how):
    window.set_tool("outer")
    click(qtbot, window, 1, 1)
    click(qtbot, window, 9, 1)
    if how == "enter":
        qtbot.keyClick(window.canvas, Key.Key_Return)
    else:
        click(qtbot, window, 5, 5, button=QtCore.Qt.MouseButton.RightButton)
    assert window.document.state.is_empty
    assert "at least 3 points" in status(window) and "has 2" in status(window)
    assert len(window.editing.tools["outer"].points) == 2  # still drawing


def test_interface_of_one_point_says_why_not(qtbot, window):
    window.set_tool("interface")
    click(qtbot, window, 2, 2)
    qtbot.keyClick(window.canvas, Key.Key_Return)
    assert window.document.state.is_empty and "at least 2 points" in status(window)


def test_closing_a_boundary_of_one_segment_says_why_not(qtbot, window):
    window.set_tool("outer")
    click(qtbot, window, 1, 1)
    click(qtbot, window, 9, 1)
    click(qtbot, window, 1, 1)  # back on the first point: would be one segment
    assert window.document.state.is_empty
    assert len(window.editing.tools["outer"].points) == 2
    assert "one segment" in status(window)
    click(qtbot, window, 9, 9)
    click(qtbot, window, 1, 1)
    assert window.document.state.n_segments == 3


def test_switching_tools_mid_drawing_keeps_the_points(qtbot, window):
    window.set_tool("outer")
    for x, y in [(1, 1), (9, 1), (9, 9)]:
        click(qtbot, window, x, y)
    qtbot.keyClick(window.canvas, Key.Key_S)  # the Select tool's shortcut
    assert window.canvas.tool is window.editing.tools["select"]
    assert "Kept the outer boundary being drawn (3 points)" in status(window)
    # Still shown while another tool is active.
    xs, ys = window.editing.tools["outer"].preview_points.getData()
    assert len(xs) == 3
    qtbot.keyClick(window.canvas, Key.Key_B)
    assert "Going on with the outer boundary being drawn (3 points)" in status(window)
    click(qtbot, window, 1, 9)
    click(qtbot, window, 1, 1)
    assert window.document.state.n_segments == 4


def test_changing_the_min_angle_while_stepping_says_when_it_applies(qtbot, window):
    window.min_angle_box.setValue(30.0)
    draw(qtbot, window, "outer", [(1, 1), (9, 1), (9, 2), (1, 2)])  # thin: steps to take
    press(qtbot, window, window.stepper.step_action)
    assert window.stepper.session.refiner.peek() is not None
    box = window.min_angle_box
    box.setFocus()
    box.selectAll()
    qtbot.keyClicks(box, "20")
    qtbot.keyClick(box, Key.Key_Return)
    assert box.value() == 20.0
    text = status(window)
    assert "Min angle set to 20" in text and "keeps 30" in text and "Reset" in text
    press(qtbot, window, window.stepper.reset_action)
    assert window.stepper.session.min_angle == 20.0


# -- 2. exported SVG pictures -------------------------------------------------------------------
def _matrices(root):
    import re

    out = []
    for element in root.iter():
        transform = element.get("transform") or ""
        m = re.fullmatch(r"matrix\(([^)]*)\)", transform.strip())
        if m:
            out.append((element, [float(v) for v in m.group(1).split(",")]))
    return out


def test_exported_svg_lines_up_and_loads_without_warnings(qtbot, window, tmp_path):
    import xml.etree.ElementTree as ET

    from PySide6 import QtSvg

    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    window.canvas.fit((0, 0, 10, 10))
    qtbot.wait(50)
    path = tmp_path / "view.svg"
    assert window.exporting.export_view(path)
    root = ET.parse(path).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    matrices = _matrices(root)
    assert matrices
    # Every item is drawn either at the view's scale (the data transform: the same scale on
    # both axes, y flipped) or unscaled (axes, grid, labels): nothing at 0.75.
    for _, (a, b, c, d, _e, _f) in matrices:
        assert b == 0 and c == 0
        assert (a, d) == (1, 1) or (a > 1 and abs(a + d) < 1e-6 * a), (a, d)
    # The vertical grid lines stand where the mesh's x = 0, 1, ..., 10 are drawn.
    canvas = window.canvas

    def pixel_x(x):
        scene = canvas.view_box.mapViewToScene(QtCore.QPointF(x, 0))
        return canvas.viewportTransform().map(scene).x()

    origin = pixel_x(0)
    unit = pixel_x(1) - origin
    xs = []
    for group, (a, _, _, _, e, _) in matrices:
        for line in group.iter(f"{ns}polyline"):
            pts = [tuple(map(float, p.split(","))) for p in line.get("points").split()]
            if len(pts) == 2 and pts[0][0] == pts[1][0] and abs(pts[0][1] - pts[1][1]) > 100:
                xs.append(e + a * pts[0][0])
    assert len(xs) >= 5
    data_x = (np.array(xs) - origin) / unit
    near = data_x[(data_x > -0.5) & (data_x < 10.5)]
    # Major lines every 2, minor every 0.2 here: each within a pixel of a multiple of 0.1
    # (at 0.75 scale they drift off by a quarter of their distance from the axis).
    assert np.abs(near * 10 - np.round(near * 10)).max() * unit / 10 < 1.0, near
    # QtSvg loads it and says nothing ("Invalid path data" came from empty paths).
    messages = []
    previous = QtCore.qInstallMessageHandler(lambda kind, context, text: messages.append(text))
    try:
        renderer = QtSvg.QSvgRenderer(str(path))
    finally:
        QtCore.qInstallMessageHandler(previous)
    assert renderer.isValid()
    assert messages == []
    assert 'd=""' not in path.read_text()


def _image_array(image):
    image = image.convertToFormat(QtGui.QImage.Format.Format_RGB888)
    data = bytes(image.constBits())
    rows = np.frombuffer(data, np.uint8).reshape(image.height(), image.bytesPerLine())
    return rows[:, : 3 * image.width()].reshape(image.height(), image.width(), 3).astype(int)


def test_exported_svg_draws_region_seeds_as_the_view_does(qtbot, window, dialogs, tmp_path):
    """Seeds are scatter symbols, stamped from an atlas on screen; in the SVG each must be
    its own symbol (QSvgGenerator wrote the whole atlas at every seed)."""
    from PySide6 import QtSvg

    draw(qtbot, window, "outer", SQUARE)
    window.set_tool("region")
    for k, (x, y) in enumerate([(3, 3), (7, 7), (3, 7), (7, 3)]):
        dialogs.region_answer = (k + 1, "", "", 0.0)
        click(qtbot, window, x, y)
    window.set_tool("select")
    qtbot.wait(50)
    path = tmp_path / "seeds.svg"
    assert window.exporting.export_view(path)
    canvas = window.canvas
    screen = canvas.viewport().grab().toImage()
    renderer = QtSvg.QSvgRenderer(str(path))
    assert renderer.viewBox().size() == screen.size()
    picture = QtGui.QImage(screen.size(), QtGui.QImage.Format.Format_RGB32)
    picture.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(picture)
    renderer.render(painter, QtCore.QRectF(picture.rect()))  # the view box 1:1
    painter.end()
    svg, shown = _image_array(picture), _image_array(screen)
    for x, y in [(3, 3), (7, 7), (3, 7), (7, 3)]:
        at = canvas.viewportTransform().map(canvas.view_box.mapViewToScene(QtCore.QPointF(x, y)))
        px, py = round(at.x()), round(at.y())
        box = np.s_[py - 9: py + 10, px - 9: px + 10]
        # About 19 here from antialiasing and the seed's label; 50 with the atlas stamped.
        assert np.abs(svg[box] - shown[box]).mean() < 32, (x, y)


def test_new_or_open_drops_the_old_documents_mesh(qtbot, window, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    window.document.set_clean()
    window.new_action.trigger()
    assert window.session.mesh is None and not window.outdated_mark.shown
    assert window.files.open_example("circles")
    window.meshing.mesh_now(synchronous=True)
    assert window.files.open_example("spiral", step=False)
    assert window.session.mesh is None and not window.outdated_mark.shown


def test_out_of_date_fades_the_markers_drawn_above_the_geometry(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    markers = window.layers.layers["boundary-centres"].items
    assert all(item.opacity() == 1.0 for item in markers)
    draw(qtbot, window, "hole", [(4, 4), (6, 4), (6, 6), (4, 6)])
    assert all(item.opacity() < 0.5 for item in markers)
    # The geometry being edited is drawn above the veil, undimmed.
    from app.layers import Z

    assert Z["geometry"] > window.outdated_mark.veil.zValue() > Z["constrained"]
    qtbot.keyClick(window.canvas, Key.Key_Z, CTRL)
    assert all(item.opacity() == 1.0 for item in markers)


def test_region_dialog_takes_any_area_notation_and_refuses_the_rest(qtbot, window):
    """The real region dialog, driven by key clicks: OK is disabled (and the reason shown in
    red) while the area is refused; 1e-9 comes back as 1e-9."""
    from app.dialogs import Dialogs
    from app.widgets import AreaBox

    seen = {}

    def drive():
        dialog = QtWidgets.QApplication.activeModalWidget()
        box = dialog.findChild(AreaBox)
        ok = dialog.findChild(QtWidgets.QDialogButtonBox).button(
            QtWidgets.QDialogButtonBox.StandardButton.Ok)
        type_into(qtbot, box, "abc", enter=False)
        seen["refused"] = (not ok.isEnabled(), any(
            "not a number" in label.text() and label.isVisible()
            for label in dialog.findChildren(QtWidgets.QLabel)))
        type_into(qtbot, box, "1e-9", enter=False)
        seen["accepted"] = ok.isEnabled() and box.text() == "1e-9"
        qtbot.mouseClick(ok, QtCore.Qt.MouseButton.LeftButton)

    QtCore.QTimer.singleShot(50, drive)
    answer = Dialogs(window).region_properties(3, "oxide", "", 0.0)
    assert seen == {"refused": (True, True), "accepted": True}
    assert answer == (3, "oxide", "", 1e-9)


def test_a_new_message_is_not_hidden_by_a_stale_status_tip(qtbot, window):
    window.statusBar().showMessage("Place a region seed: material id, name, colour")
    window.show_message("Mesh written to out.vtu")
    assert window.statusBar().currentMessage() == ""
    assert window.message_label.isVisible() and window.message_label.toolTip().startswith(
        "Mesh written")
