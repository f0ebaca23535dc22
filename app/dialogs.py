"""Every question the app asks the user, in one replaceable object.

Tests swap :class:`Dialogs` for a scripted stand-in so nothing ever blocks on a modal dialog.
"""

from __future__ import annotations

import pathlib

from PySide6 import QtGui, QtWidgets

from meshcore.io import GEOMETRY_READERS, GEOMETRY_WRITERS, MESH_FORMATS
from meshcore.io.formats import BY_EXTENSION

from .widgets import AreaBox


def _name(extension: str) -> str:
    known = BY_EXTENSION.get(extension)
    return known.name if known else extension.lstrip(".").upper() + " file"


def geometry_filter(extensions=GEOMETRY_READERS) -> str:
    """The Open dialog's filter: every geometry the core reads, then one filter per format
    (so an importer added to meshcore.io shows up here by itself)."""
    patterns = " ".join(f"*{e}" for e in extensions)
    each = [f"{_name(e)} (*{e})" for e in extensions]
    return ";;".join([f"Geometries ({patterns})", *each])


def formats_filter(extensions) -> str:
    """One filter per format, in the order given: "VTK XML (*.vtu);;Gmsh 2.2 (*.msh)"."""
    return ";;".join(f"{_name(e)} (*{e})" for e in extensions)


GEOMETRY_FILTER = geometry_filter()
SAVE_FILTER = formats_filter(GEOMETRY_WRITERS)
MESH_FILTER = formats_filter(MESH_FORMATS)


def filter_suffixes(file_filter: str) -> list[str]:
    """The extensions a filter names, in order: "VTK XML (*.vtu);;Gmsh (*.msh)" ->
    [".vtu", ".msh"]."""
    out = []
    for part in file_filter.split(";;"):
        inside = part[part.rfind("(") + 1:part.rfind(")")] if "(" in part else ""
        out += [p[1:] for p in inside.split() if p.startswith("*.") and p[1:] not in out]
    return out


def with_suffix(path: str, file_filter: str, chosen_filter: str = "") -> tuple[str, str]:
    """``path`` with the extension of the chosen filter (else the first) when it has none, as
    Save As does; returns (path, the extension added or "")."""
    import pathlib

    if not path or pathlib.Path(path).suffix:
        return path, ""
    suffixes = filter_suffixes(chosen_filter) or filter_suffixes(file_filter)
    if not suffixes:
        return path, ""
    return path + suffixes[0], suffixes[0]


class Dialogs:
    """The window's questions. ``document_path()``: the document's file (None when it has
    none); the file dialogs start in the folder last chosen in one of them, else in the
    document's, else in the working directory."""

    def __init__(self, parent=None, document_path=None):
        self.parent = parent
        self._document_path = document_path or (lambda: None)
        self.last_directory: str | None = None

    def start_directory(self) -> str:
        """Where a file dialog opens ("" : the working directory)."""
        if self.last_directory:
            return self.last_directory
        path = self._document_path()
        return str(pathlib.Path(path).parent) if path else ""

    def _chosen(self, path: str) -> str:
        if path:
            self.last_directory = str(pathlib.Path(path).parent)
        return path

    def _suggested(self, suggested: str) -> str:
        """``suggested`` (a file name, or a path) in the start directory when it names no
        folder of its own."""
        if suggested and pathlib.Path(suggested).parent != pathlib.Path("."):
            return suggested
        start = self.start_directory()
        return str(pathlib.Path(start) / suggested) if start else suggested

    def ask_save_changes(self, name: str) -> str:
        """"save", "discard" or "cancel"."""
        box = QtWidgets.QMessageBox(self.parent)
        box.setWindowTitle("Unsaved changes")
        box.setText(f"Save the changes to {name}?")
        buttons = QtWidgets.QMessageBox.StandardButton
        box.setStandardButtons(buttons.Save | buttons.Discard | buttons.Cancel)
        box.setDefaultButton(buttons.Save)
        answer = box.exec()
        return {buttons.Save: "save", buttons.Discard: "discard"}.get(answer, "cancel")

    def open_path(self) -> str | None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self.parent, "Open geometry",
                                                        self.start_directory(),
                                                        GEOMETRY_FILTER)
        return self._chosen(path) or None

    def save_path(self, caption: str, file_filter: str, suggested: str = "") -> str | None:
        path, chosen = QtWidgets.QFileDialog.getSaveFileName(
            self.parent, caption, self._suggested(suggested), file_filter)
        return self._chosen(with_suffix(path, file_filter, chosen)[0]) or None

    def region_properties(self, region_id: int, name: str, color: str,
                          max_area: float) -> tuple[int, str, str, float] | None:
        dialog = QtWidgets.QDialog(self.parent)
        dialog.setWindowTitle("Region")
        form = QtWidgets.QFormLayout(dialog)
        id_box = QtWidgets.QSpinBox()
        id_box.setRange(0, 1_000_000)
        id_box.setValue(region_id)
        name_box = QtWidgets.QLineEdit(name)
        color_button = QtWidgets.QPushButton(color or "choose...")
        chosen = {"color": color}

        def pick():
            c = QtWidgets.QColorDialog.getColor(QtGui.QColor(chosen["color"] or "#8ecae6"),
                                                dialog)
            if c.isValid():
                chosen["color"] = c.name()
                color_button.setText(c.name())

        color_button.clicked.connect(pick)
        area_box = AreaBox(max_area)
        area_reason = QtWidgets.QLabel()
        area_reason.setStyleSheet("color: #d00000")
        area_reason.setWordWrap(True)
        area_reason.setVisible(False)
        form.addRow("material id", id_box)
        form.addRow("name", name_box)
        form.addRow("colour", color_button)
        form.addRow("max triangle area", area_box)
        form.addRow(area_reason)
        buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.StandardButton.Ok
                                             | QtWidgets.QDialogButtonBox.StandardButton.Cancel)
        buttons.accepted.connect(dialog.accept)
        buttons.rejected.connect(dialog.reject)
        ok = buttons.button(QtWidgets.QDialogButtonBox.StandardButton.Ok)

        def area_checked(_text=""):
            area_reason.setText(area_box.error or "")
            area_reason.setVisible(bool(area_box.error))
            ok.setEnabled(not area_box.error)

        area_box.textChanged.connect(area_checked)
        form.addRow(buttons)
        if dialog.exec() != QtWidgets.QDialog.DialogCode.Accepted:
            return None
        return id_box.value(), name_box.text(), chosen["color"], area_box.value()

    def record_options(self, at_step: int):
        """The Record dialog: a :class:`app.record.RecordOptions`, or None."""
        from .record import ask_options

        return ask_options(self.parent, at_step)

    def record_progress(self):
        """A progress window for a recording (its Cancel stops it), or None for none."""
        dialog = QtWidgets.QProgressDialog("Recording...", "Stop here", 0, 0, self.parent)
        dialog.setWindowTitle("Record steps")
        dialog.setMinimumDuration(500)
        return dialog

    def ask_recover(self, description: str) -> bool:
        answer = QtWidgets.QMessageBox.question(
            self.parent, "Recover unsaved work",
            f"leppmesh did not close properly last time. Recover the unsaved geometry "
            f"({description})?")
        return answer == QtWidgets.QMessageBox.StandardButton.Yes

    def error(self, title: str, text: str) -> None:
        QtWidgets.QMessageBox.warning(self.parent, title, text)
