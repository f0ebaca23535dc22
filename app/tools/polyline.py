"""Draw a polygon (outer boundary, hole) or a polyline (interface) point by point.

Click to add points (snapped); click the first point again to close; Enter, a double click or
the right button ends an open interface (and closes a polygon with three or more points);
Backspace removes the last point; Escape drops the drawing. What cannot be done (closing on
fewer than three points, ending an interface of one point) is said in the status bar. Switching
to another tool keeps the points drawn so far (shown, and said): switching back goes on with
them.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore

from meshcore.voronoi import INTERFACE

from ..layers import scatter
from .base import Tool

PREVIEW_PEN = pg.mkPen("#d62828", width=2, style=QtCore.Qt.PenStyle.DashLine)


class PolylineTool(Tool):
    """Emits ``finished(kind, points (k, 2) ndarray, closed)``."""

    finished = QtCore.Signal(int, object, bool)

    def __init__(self, kind: int, parent=None):
        super().__init__(parent)
        self.kind = kind
        self.name = {0: "outer", 1: "hole", 2: "interface"}[kind]
        self.points: list[tuple[float, float]] = []
        self.pointer: tuple[float, float] | None = None
        self.preview_line = pg.PlotCurveItem(pen=PREVIEW_PEN)
        self.preview_points = scatter("#d62828", size=7)
        self.preview_line.setZValue(1000)
        self.preview_points.setZValue(1001)
        self._shown_in = None

    @property
    def what(self) -> str:
        return {0: "outer boundary", 1: "hole", 2: "interface"}[self.kind]

    @property
    def _a_what(self) -> str:
        return ("an " if self.what[0] in "aeiou" else "a ") + self.what

    def pending(self) -> str:
        """What is half drawn ("" when nothing): for the window's message on a tool switch."""
        if not self.points:
            return ""
        n = len(self.points)
        return f"the {self.what} being drawn ({n} point{'s' if n != 1 else ''})"

    @property
    def may_stay_open(self) -> bool:
        return self.kind == INTERFACE

    def activate(self, canvas) -> None:
        super().activate(canvas)
        if self._shown_in is not canvas:
            canvas.view_box.addItem(self.preview_line, ignoreBounds=True)
            canvas.view_box.addItem(self.preview_points, ignoreBounds=True)
            self._shown_in = canvas
        self.pointer = None
        self._redraw()
        if self.points:
            self.message.emit(f"Going on with {self.pending()}: {self._hint()}")
        else:
            self.message.emit(self._hint())

    def deactivate(self) -> None:
        """Another tool takes over: the points drawn so far stay (and stay shown) for when
        this tool comes back; Esc or Backspace there drops them."""
        self.pointer = None
        self._redraw()
        self.canvas = None

    def cancel(self) -> None:
        self.points = []
        self._redraw()

    def _hint(self) -> str:
        what = self.what
        if self.may_stay_open:
            return (f"Draw an {what}: click points; Enter or double click ends it, clicking "
                    "the first point closes it; Esc cancels")
        return (f"Draw the {what}: click points, click the first point (or press Enter) "
                "to close it; Backspace removes a point, Esc cancels")

    def click(self, x, y, button, modifiers, double) -> None:
        if button == QtCore.Qt.MouseButton.RightButton or double:
            self.finish()
            return
        sx, sy, _ = self.canvas.snap(x, y)
        if len(self.points) >= 2:
            fx, fy = self.points[0]
            if np.hypot(sx - fx, sy - fy) <= self.canvas.pick_distance():
                if len(self.points) >= 3:
                    self._emit(closed=True)
                else:
                    self.message.emit(
                        f"Not closed: that would make {self._a_what} of one segment; a closed "
                        f"{self.what} needs at least 3 points, click another one first")
                return
        if self.points and (sx, sy) == self.points[-1]:
            self.message.emit("That is the last point again: click somewhere else (Enter "
                              "ends the drawing, Backspace removes the last point)")
            return
        self.points.append((sx, sy))
        self._redraw()

    def hover(self, x, y) -> None:
        if self.points:
            sx, sy, _ = self.canvas.snap(x, y)
            self.pointer = (sx, sy)
            self._redraw()

    def key(self, key) -> bool:
        if key in (QtCore.Qt.Key.Key_Return, QtCore.Qt.Key.Key_Enter):
            self.finish()
            return True
        if key == QtCore.Qt.Key.Key_Escape:
            if self.points:
                self.message.emit(f"Dropped {self.pending()}")
            self.cancel()
            return True
        if key == QtCore.Qt.Key.Key_Backspace and self.points:
            self.points.pop()
            self._redraw()
            return True
        return False

    def finish(self) -> None:
        """End the drawing: an interface may stay open, a polygon closes; when there are too
        few points for that, say so."""
        n = len(self.points)
        if self.may_stay_open and n >= 2:
            self._emit(closed=False)
        elif n >= 3:
            self._emit(closed=True)
        elif n == 0:
            self.message.emit(f"Nothing to end: click points to draw the {self.what}")
        elif self.may_stay_open:
            self.message.emit("An interface needs at least 2 points: click one more (Esc "
                              "cancels)")
        else:
            self.message.emit(f"Not closed: {self._a_what} needs at least 3 points, this one "
                              f"has {n}; click {3 - n} more (Esc cancels)")

    def _emit(self, closed: bool) -> None:
        points = np.array(self.points, dtype=np.float64)
        self.points = []
        self.pointer = None
        self._redraw()
        self.finished.emit(self.kind, points, closed)

    def _redraw(self) -> None:
        pts = list(self.points)
        if pts and self.pointer is not None:
            pts.append(self.pointer)
        a = np.array(pts, dtype=np.float64).reshape(-1, 2)
        self.preview_line.setData(a[:, 0], a[:, 1])
        self.preview_points.setData(pos=np.array(self.points, dtype=np.float64).reshape(-1, 2))
