"""Naming contacts: select boundary or interface segments, give them a marker and a name;
undoable, saved in the project file, written into the mesh files."""

import numpy as np
from conftest import SQUARE, click, draw
from PySide6 import QtCore, QtWidgets

from app import contacts
from app.model import contacts as model_contacts
from meshcore.io import read_geometry, read_mesh

SHIFT = QtCore.Qt.KeyboardModifier.ShiftModifier
OK = QtWidgets.QDialogButtonBox.StandardButton.Ok


def _segment_at(state, x, y):
    """The segment whose midpoint is (x, y)."""
    mid = state.vertices[state.segments].mean(axis=1)
    return int(np.argmin(np.hypot(mid[:, 0] - x, mid[:, 1] - y)))


def _draw_stack(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "interface", [(1, 5), (9, 5)], close=False)
    state = window.document.state
    return _segment_at(state, 5, 1), _segment_at(state, 5, 9), _segment_at(state, 5, 5)


def test_select_segments_and_name_them_a_contact(qtbot, window, dialogs, tmp_path):
    bottom, top, interface = _draw_stack(qtbot, window)
    asked = []

    def contact(state, segments):
        asked.append((segments, model_contacts.proposal(state, segments)))
        return answers.pop(0)

    dialogs.contact = contact
    answers = [(7, "substrate"), (8, "gate")]
    window.set_tool("select")
    click(qtbot, window, 5, 1)
    assert window.editing.selection == {("segment", bottom)}
    qtbot.keyClick(window, QtCore.Qt.Key.Key_K, QtCore.Qt.KeyboardModifier.ControlModifier)
    # A fresh marker is proposed, so that naming it names the selected segments only.
    assert asked[-1] == ([bottom], (4, ""))
    state = window.document.state
    assert int(state.segment_markers[bottom]) == 7 and state.marker_names == ((7, "substrate"),)
    # A double click on a segment names it too (the select tool's double click, as the
    # canvas reports it: pyqtgraph's double clicks do not come through offscreen).
    click(qtbot, window, 5, 9)
    window.editing.tools["select"].click(5, 9, QtCore.Qt.MouseButton.LeftButton,
                                 QtCore.Qt.KeyboardModifier.NoModifier, True)
    assert asked[-1][0] == [top]
    state = window.document.state
    assert dict(state.marker_names) == {7: "substrate", 8: "gate"}
    assert int(state.segment_markers[top]) == 8

    # Each naming is one undo step.
    window.undo_action.trigger()
    assert dict(window.document.state.marker_names) == {7: "substrate"}
    assert int(window.document.state.segment_markers[top]) != 8
    window.redo_action.trigger()
    assert dict(window.document.state.marker_names) == {7: "substrate", 8: "gate"}

    # Saved in the project file, and written into the mesh files.
    dialogs.save_path_answer = str(tmp_path / "stack.json")
    window.save_as_action.trigger()
    assert read_geometry(tmp_path / "stack.json").marker_names == {7: "substrate", 8: "gate"}
    window.meshing.mesh_now(synchronous=True)
    assert window.session.mesh is not None
    assert window.exporting.export_mesh(tmp_path / "stack.msh")
    mesh = read_mesh(tmp_path / "stack.msh")
    assert mesh.marker_names[7] == "substrate" and mesh.marker_names[8] == "gate"
    interface_marker = int(window.document.state.segment_markers[interface])
    assert mesh.marker_names[interface_marker] == f"boundary_{interface_marker}"


def test_several_segments_share_one_contact(qtbot, window, dialogs):
    bottom, top, interface = _draw_stack(qtbot, window)
    dialogs.contact = lambda state, segments: (5, "plates")
    window.set_tool("select")
    click(qtbot, window, 5, 1)
    click(qtbot, window, 5, 9, modifiers=SHIFT)
    window.contact_action.trigger()
    state = window.document.state
    assert state.segment_markers[[bottom, top]].tolist() == [5, 5]
    # Proposed again for both, the contact keeps its marker and name.
    assert model_contacts.proposal(state, [bottom, top]) == (5, "plates")


def test_nothing_selected_names_nothing(qtbot, window, dialogs):
    _draw_stack(qtbot, window)
    dialogs.contact = lambda state, segments: (5, "gate")
    before = window.document.state
    window.set_tool("select")
    window.contact_action.trigger()
    assert window.document.state is before
    assert "Select boundary or interface segments" in window.message_label.text()


def test_the_dialog_refuses_names_no_mesh_file_could_carry(qtbot, window):
    bottom, top, interface = _draw_stack(qtbot, window)
    state = model_contacts.name_contact(window.document.state, [top], 8, "gate")
    dialog = contacts.ContactDialog(state, [bottom], window)
    qtbot.addWidget(dialog)
    assert dialog.marker_box.value() == 9  # no segment has it yet
    for name, problem in (("gate", "marker 8 is already named 'gate'"),
                          ('sub"strate', "quote"), ("  ", "empty"),
                          ("boundary_1", "marker 1 is already named 'boundary_1'"),
                          (" substrate", "space")):
        dialog.name_box.setEditText(name)
        assert not dialog.buttons.button(OK).isEnabled(), name
        assert problem in dialog.problem_label.text(), name
    dialog.name_box.setEditText("substrate")
    assert dialog.buttons.button(OK).isEnabled() and dialog.problem_label.text() == ""
    assert dialog.answer() == (9, "substrate")
    # Giving the bottom the gate's marker joins the gate: its name is then fine.
    dialog.marker_box.setValue(8)
    dialog.name_box.setEditText("gate")
    assert dialog.buttons.button(OK).isEnabled()
    dialog.marker_box.setValue(0)
    assert not dialog.buttons.button(OK).isEnabled()
