"""Select and move vertices, hole seeds and region seeds; select segments.

Click selects what lies under the pointer (Shift or Ctrl adds to the selection); dragging a
vertex or seed moves it (and the rest of the selection with it), snapped to other vertices,
segments or the grid; a drag elsewhere pans the view. Selected boundary or interface
segments become a named contact (a marker and a name, app/contacts.py) with Ctrl+K or a
double click on a segment.
"""

from __future__ import annotations

import itertools

from PySide6 import QtCore, QtGui

from .base import Tool

_drag_ids = itertools.count(1)


class SelectTool(Tool):
    """Emits ``selected(items, additive)`` with items a list of (kind, index), and
    ``moved(items, dx, dy, drag_id, finished)`` with the total offset since the drag began."""

    name = "select"
    selected = QtCore.Signal(object, bool)
    moved = QtCore.Signal(object, float, float, int, bool)
    activated = QtCore.Signal(object)

    def __init__(self, selection_source, parent=None):
        """selection_source() returns the current selection, a set of (kind, index)."""
        super().__init__(parent)
        self.selection_source = selection_source
        self.cursor = QtGui.QCursor(QtCore.Qt.CursorShape.ArrowCursor)
        self._drag = None

    def activate(self, canvas) -> None:
        super().activate(canvas)
        self.message.emit("Click to select (Shift adds), drag vertices or seeds to move them, "
                          "Delete removes the selection, Ctrl+K names the selected segments "
                          "as a contact")

    def click(self, x, y, button, modifiers, double) -> None:
        if button != QtCore.Qt.MouseButton.LeftButton:
            return
        hit = self.canvas.hit(x, y)
        additive = bool(modifiers & (QtCore.Qt.KeyboardModifier.ShiftModifier
                                     | QtCore.Qt.KeyboardModifier.ControlModifier))
        if double and hit is not None:
            self.activated.emit(hit)
            return
        self.selected.emit([hit] if hit is not None else [], additive)

    def drag_start(self, x, y, modifiers) -> bool:
        hit = self.canvas.hit(x, y)
        if hit is None or hit[0] == "segment":
            return False
        selection = set(self.selection_source())
        items = sorted(selection | {hit}) if hit in selection else [hit]
        if hit not in selection:
            self.selected.emit([hit], False)
        state = self.canvas.document.state
        kind, i = hit
        origin = {"vertex": state.vertices, "hole": state.holes,
                  "region": state.region_points}[kind][i]
        moving_vertices = [j for k, j in items if k == "vertex"]
        self._drag = (items, float(origin[0]), float(origin[1]), next(_drag_ids),
                      moving_vertices, kind == "vertex")
        return True

    def _offset(self, x, y):
        items, ox, oy, drag_id, moving, is_vertex = self._drag
        if is_vertex:
            x, y, _ = self.canvas.snap(x, y, exclude_vertices=moving)
        elif self.canvas.snap_to_grid:
            x, y, _ = self.canvas.snap(x, y, exclude_vertices=range(
                self.canvas.document.state.n_vertices))
        return x - ox, y - oy

    def drag_move(self, x, y) -> None:
        if self._drag is None:
            return
        dx, dy = self._offset(x, y)
        self.moved.emit(self._drag[0], dx, dy, self._drag[3], False)

    def drag_finish(self, x, y) -> None:
        if self._drag is None:
            return
        dx, dy = self._offset(x, y)
        self.moved.emit(self._drag[0], dx, dy, self._drag[3], True)
        self._drag = None

    def cancel(self) -> None:
        self._drag = None
