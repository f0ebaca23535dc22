"""Contacts: a marker and a name for selected boundary or interface segments.

A box-method or finite-volume solver finds its contacts (gate, source, drain, substrate) and
interfaces by the name of a segment group in the mesh file. The user selects segments (the
select tool: click, Shift+click), then *Edit > Name contact...* (Ctrl+K, or a double click on
a segment) asks for a marker and a name: the segments get the marker, the marker the name.
One undoable step on the document's stack; the names are saved in the project JSON
(``"marker_names"``) and written into every mesh file (meshcore.io.names).

The name is checked as the mesh writers check it (meshcore.io.names.check_name), and against
the regions' names and the other markers' names, while the user types, so a name no mesh file
could carry never reaches the document.
"""

from __future__ import annotations

from PySide6 import QtWidgets

from .model.contacts import name_contact, name_problem, proposal
from .model.geometry import GeometryState
from .widgets import make_action

PRESETS = ("gate", "source", "drain", "substrate", "bulk", "interface")


class ContactDialog(QtWidgets.QDialog):
    """Asks for a marker and a name, refusing (with the reason shown) a name no mesh file
    could carry or one another group has."""

    def __init__(self, state: GeometryState, segments, parent=None):
        super().__init__(parent)
        self.state, self.segments = state, list(segments)
        self.setWindowTitle("Name contact")
        marker, name = proposal(state, self.segments)
        self.marker_box = QtWidgets.QSpinBox()
        self.marker_box.setRange(-2**31, 2**31 - 1)
        self.marker_box.setValue(marker)
        self.name_box = QtWidgets.QComboBox()
        self.name_box.setEditable(True)
        self.name_box.addItems(PRESETS)
        self.name_box.setEditText(name)
        self.problem_label = QtWidgets.QLabel()
        self.problem_label.setStyleSheet("color: #b00020")
        self.buttons = QtWidgets.QDialogButtonBox(
            QtWidgets.QDialogButtonBox.StandardButton.Ok
            | QtWidgets.QDialogButtonBox.StandardButton.Cancel)
        self.buttons.accepted.connect(self.accept)
        self.buttons.rejected.connect(self.reject)
        form = QtWidgets.QFormLayout(self)
        form.addRow(QtWidgets.QLabel(f"{len(self.segments)} segment(s) selected"))
        form.addRow("Marker", self.marker_box)
        form.addRow("Name", self.name_box)
        form.addRow(self.problem_label)
        form.addRow(self.buttons)
        self.marker_box.valueChanged.connect(self._check)
        self.name_box.editTextChanged.connect(self._check)
        self._check()

    def answer(self) -> tuple[int, str]:
        return self.marker_box.value(), self.name_box.currentText()

    def _check(self) -> None:
        problem = name_problem(self.state, self.segments, *self.answer())
        self.problem_label.setText(problem or "")
        self.buttons.button(QtWidgets.QDialogButtonBox.StandardButton.Ok).setEnabled(
            problem is None)


def ask(window, segments) -> tuple[int, str] | None:
    """The user's marker and name for ``segments``; None when cancelled. A window's dialogs
    object may answer instead (tests script it): ``dialogs.contact(state, segments)``."""
    scripted = getattr(window.dialogs, "contact", None)
    if scripted is not None:
        return scripted(window.document.state, segments)
    dialog = ContactDialog(window.document.state, segments, window)
    if dialog.exec() != QtWidgets.QDialog.DialogCode.Accepted:
        return None
    return dialog.answer()


def name_selected_segments(window, extra=None) -> bool:
    """Ask for a contact's marker and name for the selected segments (and ``extra``, a
    segment double-clicked) and push the edit; False when nothing was named."""
    segments = sorted({i for kind, i in window.editing.selection if kind == "segment"}
                      | ({extra} if extra is not None else set()))
    if not segments:
        window.show_message("Select boundary or interface segments first (click, Shift+click), "
                            "then name them")
        return False
    answer = ask(window, segments)
    if answer is None:
        return False
    marker, name = answer
    state = window.document.state
    problem = name_problem(state, segments, marker, name)
    if problem is not None:
        window.show_message(f"Cannot name the contact: {problem}")
        return False
    window.document.push(f"Name contact {name or marker}",
                         name_contact(state, segments, marker, name))
    window.show_message(f"{len(segments)} segment(s): marker {marker}"
                        + (f", named {name!r}" if name else ""))
    return True


def install(window):
    """Make the window's *Name contact...* action (returned, for its menus)."""
    contact_action = make_action(
        window, "Name &contact...", lambda: name_selected_segments(window), "Ctrl+K",
        "Give the selected boundary or interface segments a marker and a name (a contact: "
        "gate, source, drain, substrate), which the mesh files carry")
    window.contact_action = contact_action
    return contact_action
