"""Insert a vertex on a segment, splitting it in two."""

from __future__ import annotations

from PySide6 import QtCore

from .base import Tool


class InsertVertexTool(Tool):
    """Emits ``insert(segment, x, y)`` with the clicked point projected onto the segment."""

    name = "insert"
    insert = QtCore.Signal(int, float, float)

    def activate(self, canvas) -> None:
        super().activate(canvas)
        self.message.emit("Click on a segment to insert a vertex there")

    def click(self, x, y, button, modifiers, double) -> None:
        if button != QtCore.Qt.MouseButton.LeftButton or double:
            return
        s, d, p = self.canvas.nearest_segment(x, y)
        if s < 0 or d > self.canvas.pick_distance():
            self.message.emit("No segment there: click on a segment")
            return
        state = self.canvas.document.state
        a, b = state.vertices[state.segments[s]]
        if (p == a).all() or (p == b).all():
            self.message.emit("That is an end of the segment: click between its ends")
            return
        self.insert.emit(int(s), float(p[0]), float(p[1]))
