"""Every question the app asks the user, in one replaceable object.

Tests swap :class:`Dialogs` for a scripted stand-in so nothing ever blocks on a modal dialog.
"""

from __future__ import annotations

from PySide6 import QtGui, QtWidgets

from meshcore.io import GEOMETRY_READERS

# Names for the Open dialog's filters; an extension without one is listed by itself.
FORMAT_NAMES = {".json": "Project", ".poly": "Triangle poly", ".node": "Triangle node",
                ".dxf": "DXF drawing", ".svg": "SVG drawing"}


def geometry_filter(extensions=GEOMETRY_READERS) -> str:
    """The Open dialog's filter: every geometry the core reads, then one filter per format
    (so an importer added to meshcore.io shows up here by itself)."""
    patterns = " ".join(f"*{e}" for e in extensions)
    each = [f"{FORMAT_NAMES.get(e, e.lstrip('.').upper() + ' file')} (*{e})"
            for e in extensions]
    return ";;".join([f"Geometries ({patterns})", *each])


GEOMETRY_FILTER = geometry_filter()
SAVE_FILTER = "Project (*.json);;Triangle poly (*.poly)"
MESH_FILTER = ("VTK XML (*.vtu);;Gmsh 2.2 (*.msh);;Triangle .node/.ele (*.ele);;"
               "Project JSON (*.json)")


class Dialogs:
    def __init__(self, parent=None):
        self.parent = parent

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
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self.parent, "Open geometry", "",
                                                        GEOMETRY_FILTER)
        return path or None

    def save_path(self, caption: str, file_filter: str, suggested: str = "") -> str | None:
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self.parent, caption, suggested,
                                                        file_filter)
        return path or None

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
        area_box = QtWidgets.QDoubleSpinBox()
        area_box.setDecimals(6)
        area_box.setRange(0, 1e12)
        area_box.setValue(max_area)
        area_box.setSpecialValueText("none")
        form.addRow("material id", id_box)
        form.addRow("name", name_box)
        form.addRow("colour", color_button)
        form.addRow("max triangle area", area_box)
        buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.StandardButton.Ok
                                             | QtWidgets.QDialogButtonBox.StandardButton.Cancel)
        buttons.accepted.connect(dialog.accept)
        buttons.rejected.connect(dialog.reject)
        form.addRow(buttons)
        if dialog.exec() != QtWidgets.QDialog.DialogCode.Accepted:
            return None
        return id_box.value(), name_box.text(), chosen["color"], area_box.value()

    def ask_recover(self, description: str) -> bool:
        answer = QtWidgets.QMessageBox.question(
            self.parent, "Recover unsaved work",
            f"leppmesh did not close properly last time. Recover the unsaved geometry "
            f"({description})?")
        return answer == QtWidgets.QMessageBox.StandardButton.Yes

    def error(self, title: str, text: str) -> None:
        QtWidgets.QMessageBox.warning(self.parent, title, text)
