"""Place a region seed (material id, name, colour are asked for by the window)."""

from __future__ import annotations

from PySide6 import QtCore

from .base import Tool


class RegionTool(Tool):
    """Emits ``placed(x, y)`` for a click inside the domain."""

    name = "region"
    placed = QtCore.Signal(float, float)

    def activate(self, canvas) -> None:
        super().activate(canvas)
        self.message.emit("Click inside a material to place its region seed")

    def click(self, x, y, button, modifiers, double) -> None:
        if button == QtCore.Qt.MouseButton.LeftButton and not double:
            self.placed.emit(x, y)
