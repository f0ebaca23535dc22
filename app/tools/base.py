"""The tool interface the canvas drives."""

from __future__ import annotations

from PySide6 import QtCore, QtGui


class Tool(QtCore.QObject):
    """Receives pointer input in data coordinates; subclasses emit what was drawn.

    ``message`` carries a hint for the status bar.
    """

    name = "tool"
    message = QtCore.Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.canvas = None
        self.cursor = QtGui.QCursor(QtCore.Qt.CursorShape.CrossCursor)

    def activate(self, canvas) -> None:
        self.canvas = canvas

    def deactivate(self) -> None:
        self.cancel()
        self.canvas = None

    def cancel(self) -> None:
        """Drop any half-drawn input."""

    def click(self, x, y, button, modifiers, double) -> None:
        pass

    def hover(self, x, y) -> None:
        pass

    def drag_start(self, x, y, modifiers) -> bool:
        """Return True to own this drag (else the view pans)."""
        return False

    def drag_move(self, x, y) -> None:
        pass

    def drag_finish(self, x, y) -> None:
        pass

    def key(self, key) -> bool:
        """Return True when the key was used."""
        return False
