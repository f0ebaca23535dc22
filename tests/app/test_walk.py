"""What a walk through the real app under Xvfb found (issue 15's walk), each driven through the
real widgets: clicks on the toolbar's buttons and the plot's viewport, keys typed into the
boxes."""

import pytest
from conftest import SQUARE, click, draw
from PySide6 import QtCore, QtWidgets

Key = QtCore.Qt.Key
CTRL = QtCore.Qt.KeyboardModifier.ControlModifier


def type_into(qtbot, box, text, enter=True):
    """Select all in the box and type the text, as a user does, then Enter."""
    box.setFocus()
    box.selectAll()
    qtbot.keyClick(box, Key.Key_Delete)
    qtbot.keyClicks(box, text)
    if enter:
        qtbot.keyClick(box, Key.Key_Return)


def status(window):
    return window.message_label.toolTip()


def toolbar_buttons(window):
    """{action text: x} of the meshing toolbar's buttons, and whether each widget shows."""
    toolbar = window.meshing_toolbar
    places, shown = {}, []
    for action in toolbar.actions():
        widget = toolbar.widgetForAction(action)
        if widget is None:
            continue
        shown.append(widget.isVisible())
        if isinstance(widget, QtWidgets.QToolButton):
            places[action.text()] = widget.x()
    return places, shown


# -- the meshing toolbar -----------------------------------------------------------------------
def test_the_meshing_toolbar_fits_1280_pixels_and_stays_put_while_playing(qtbot, window):
    """At the default 1280 pixels every control showed but the rate, and Play turning into
    Pause moved the buttons after it: a second click where Play was hit Step, one where Run to
    end was hit Reset."""
    window.resize(1280, 800)
    assert window.files.open_example("spiral")
    qtbot.wait(50)
    before, shown = toolbar_buttons(window)
    assert all(shown), "a control of the meshing toolbar is in its overflow menu"
    button = window.meshing_toolbar.widgetForAction(window.stepper.play_action)
    qtbot.mouseClick(button, QtCore.Qt.MouseButton.LeftButton)
    assert window.stepper.playing and window.stepper.play_action.text() == "Pause"
    qtbot.wait(50)
    during, shown = toolbar_buttons(window)
    assert all(shown)
    assert {k.replace("Pause", "Play"): x for k, x in during.items()} == before
    qtbot.mouseClick(button, QtCore.Qt.MouseButton.LeftButton)
    assert not window.stepper.playing


# -- the status bar says what happened last ----------------------------------------------------
def test_closing_a_boundary_replaces_the_hint_that_it_was_not_closed(qtbot, window):
    """Enter on two points said "Not closed: ..."; closing the outline then said nothing, so
    the closed square stood under "Not closed"."""
    window.set_tool("outer")
    for x, y in SQUARE[:2]:
        click(qtbot, window, x, y)
    qtbot.keyClick(window.canvas, Key.Key_Return)
    assert status(window).startswith("Not closed")
    for x, y in [*SQUARE[2:], SQUARE[0]]:
        click(qtbot, window, x, y)
    assert window.document.state.n_segments == 4
    assert status(window).startswith("Outer boundary drawn (4 points)")
    draw(qtbot, window, "interface", [(2, 5), (5, 6), (8, 5)], close=False)
    assert status(window).startswith("Interface drawn (3 points)")


def test_a_problem_drawn_is_said_rather_than_drawn(qtbot, window):
    # A hole crossing the boundary: the problem is the news, not "Hole drawn".
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", [(8, 4), (10, 4), (10, 6), (8, 6)])
    assert not status(window).startswith("Hole drawn")


def test_escape_says_the_drawing_was_dropped(qtbot, window):
    window.set_tool("hole")
    for x, y in [(3, 3), (5, 3)]:
        click(qtbot, window, x, y)
    qtbot.keyClick(window.canvas, Key.Key_Escape)
    assert status(window) == "Dropped the hole being drawn (2 points)"
    assert window.editing.tools["hole"].points == []


# -- the settings boxes ------------------------------------------------------------------------
def test_a_max_area_refused_while_typing_is_not_left_refused_in_the_status_bar(qtbot, window):
    box = window.max_area_box
    type_into(qtbot, box, "0.000000001")  # passes through "0.00000000": zero, refused
    assert box.error is None and box.value() == 1e-9
    assert status(window) == "Max area set to 1e-09"
    qtbot.keyClicks(box, "x")
    assert "refused" in status(window)
    qtbot.keyClick(box, Key.Key_Backspace)  # the limit in force again: no change to say
    assert status(window) == "Max area 0.000000001: accepted"
    type_into(qtbot, box, "abc")
    type_into(qtbot, box, "")
    assert status(window) == "Max area: none (no limit)" and box.value() == 0.0


def test_a_min_angle_above_the_largest_is_said_not_cut_to_its_first_digit(qtbot, window):
    """Typing 45 gave 4 (the spin box refused the 5 without a word) and the status bar said
    "Min angle set to 4"."""
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("spiral")
    assert window.meshing.start_stepping()
    box = window.min_angle_box
    maximum = box.maximum()
    type_into(qtbot, box, "45")
    assert box.value() == maximum
    assert status(window).startswith(f"Min angle 45\N{DEGREE SIGN} is above "
                                     f"{maximum:g}\N{DEGREE SIGN}")
    # The session on screen keeps its angle: said too.
    assert (f"set to {maximum:g}\N{DEGREE SIGN}. Min angle set to {maximum:g}\N{DEGREE SIGN}: "
            "the refinement on screen keeps 30\N{DEGREE SIGN}") in status(window)


def test_the_variant_is_said_by_the_name_its_box_shows(qtbot, window):
    assert window.files.open_example("spiral")
    assert window.meshing.start_stepping()
    window.variant_box.setCurrentIndex(window.variant_box.findText("paper"))
    assert status(window).startswith("Variant set to paper: the refinement on screen keeps "
                                     "ours;")


def test_the_min_angle_changes_when_typed_not_at_each_key(qtbot, window):
    """Typing 25 during stepping said "Min angle set to 2" first; and typing 30 back over 30
    left "Min angle set to 3" standing."""
    assert window.files.open_example("spiral")
    box = window.min_angle_box
    type_into(qtbot, box, "30")
    assert window.meshing.start_stepping()
    seen = []
    box.valueChanged.connect(seen.append)
    type_into(qtbot, box, "25", enter=False)
    assert seen == [] and "Min angle" not in status(window)
    qtbot.keyClick(box, Key.Key_Return)
    assert seen == [25.0]
    assert status(window).startswith("Min angle set to 25\N{DEGREE SIGN}: the refinement on "
                                     "screen keeps 30\N{DEGREE SIGN}")


@pytest.mark.parametrize("box, typed", [("max_area_box", "0.5"), ("min_angle_box", "25")])
def test_ctrl_z_after_enter_in_a_box_undoes_the_edit_not_the_typing(qtbot, window, box, typed):
    """After Enter the box kept the focus, so Ctrl+Z undid the typing (0.002 became a refused
    0, in the walk while a run went on) instead of the edit."""
    draw(qtbot, window, "outer", SQUARE)
    assert window.document.state.n_segments == 4
    widget = getattr(window, box)
    type_into(qtbot, widget, typed)
    focused = QtWidgets.QApplication.focusWidget()
    assert focused is not None
    qtbot.keyClick(focused, Key.Key_Z, CTRL)
    assert window.document.state.n_segments == 0
    assert widget.value() == float(typed)


def test_refused_text_keeps_the_focus_after_enter(qtbot, window):
    box = window.max_area_box
    type_into(qtbot, box, "-1")
    assert box.error and box.hasFocus()


# -- Record --------------------------------------------------------------------------------------
def test_record_to_a_file_without_an_extension_writes_a_gif(qtbot, window, dialogs, tmp_path):
    """It was refused ("the extension says the format"), while Save As and the exports add
    their extension."""
    from PIL import Image

    from app.record import RecordOptions

    assert window.files.open_example("circles")
    dialogs.record_answer = RecordOptions(str(tmp_path / "steps"), to=3, size=(160, 120))
    assert window.record_action.trigger() is None and not dialogs.errors
    with Image.open(tmp_path / "steps.gif") as im:
        assert im.format == "GIF" and im.n_frames == 4
    assert status(window).endswith(f"to {tmp_path / 'steps.gif'} (.gif added: no extension "
                                   "was given)")


def test_a_refused_recording_closes_its_progress_window_before_saying_why(qtbot, window,
                                                                          dialogs, tmp_path):
    """The "Recording..." window stood beside the error box."""
    from app.record import RecordOptions

    assert window.files.open_example("circles")
    progress = QtWidgets.QProgressDialog("Recording...", "Stop here", 0, 0, window)
    progress.setMinimumDuration(0)
    dialogs.record_progress = lambda: progress
    shown_with_the_error = []
    dialogs.error = lambda title, text: shown_with_the_error.append(progress.isVisible())
    progress.show()
    dialogs.record_answer = RecordOptions(str(tmp_path / "x.avi"), to=3)
    window.record_action.trigger()
    assert shown_with_the_error == [False]


# -- a region seed outside the domain, meshed ------------------------------------------------
def test_a_seed_outside_is_marked_once_after_mesh_not_also_as_a_repair(qtbot, window, dialogs):
    """The mesher's "region seed ... lies outside the domain; ignored" was counted as a
    repair ("1 repairs made (marked)") and marked "repaired" over the seed's own mark."""
    draw(qtbot, window, "outer", SQUARE)
    window.set_tool("region")
    dialogs.region_answer = (3, "", "", 0.0)
    click(qtbot, window, 9.6, 5)
    window.meshing.mesh_now(synchronous=True)
    qtbot.waitUntil(lambda: status(window).startswith("Meshed"))
    assert window.layers.layers["problems"].data["kinds"] == ["seed-outside"]
    assert "repair" not in status(window)
    assert "1 region seed outside the domain ignored (marked)" in status(window)


# -- the scripted modes ------------------------------------------------------------------------
@pytest.mark.parametrize("source, why", [
    (["--open", "missing.poly"], "Cannot open missing.poly:"),
    (["--example", "nope"], "no example named 'nope' (examples: angles, circles"),
])
@pytest.mark.parametrize("mode", [["--screenshot", "out.png"],
                                  ["--record", "out.gif", "--steps", "0:2"]])
def test_a_scripted_run_without_its_geometry_says_so_and_writes_nothing(
        qapp, tmp_path, capsys, monkeypatch, source, why, mode):
    """--example nope --screenshot wrote a picture of an empty window and exited 0; --open of
    a file that could not be read waited forever on a message box nobody could see."""
    from app.main import main

    boxes = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "warning",
                        lambda *a, **k: boxes.append(a) or QtWidgets.QMessageBox.StandardButton.Ok)
    monkeypatch.chdir(tmp_path)
    assert main([*source, *mode]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("leppmesh: ") and why in err[0], err
    assert boxes == []
    assert not (tmp_path / mode[1]).exists()


@pytest.mark.parametrize("stepping", [True, False])
def test_a_setting_typed_back_says_so_instead_of_keeping_the_last_message(qtbot, window,
                                                                          stepping):
    """45 said "set to 40"; typing 30 back (the session's own) said nothing, so "set to 40"
    stood beside a box reading 30."""
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("spiral")
    if stepping:
        assert window.meshing.start_stepping()
    else:
        window.meshing.clear_mesh()
    type_into(qtbot, window.min_angle_box, "45")
    assert "set to 40" in status(window)
    type_into(qtbot, window.min_angle_box, "30")
    assert status(window) == ("Min angle set to 30\N{DEGREE SIGN}"
                              + (", as the refinement on screen has it" if stepping else ""))


def test_switching_between_two_half_drawn_outlines_names_both(qtbot, window):
    """Back to a hole half drawn from an interface half drawn, the status bar named only the
    interface kept, not the hole going on."""
    window.set_tool("hole")
    for x, y in [(3, 3), (5, 3)]:
        click(qtbot, window, x, y)
    qtbot.keyClick(window.canvas, Key.Key_I)
    click(qtbot, window, 2, 8)
    qtbot.keyClick(window.canvas, Key.Key_H)
    assert status(window).startswith("Hole tool, going on with the hole being drawn (2 points)."
                                     " Kept the interface being drawn (1 point): Interface (I)")
    click(qtbot, window, 5, 5)
    click(qtbot, window, 3, 5)
    click(qtbot, window, 3, 3)
    assert window.document.state.n_segments == 4
