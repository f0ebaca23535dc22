"""The drawing area: a pyqtgraph plot with equal axes whose mouse input goes to a tool.

The canvas knows the document only to read it (hit tests, snapping). It routes clicks, drags,
hover and keys to the active tool; a drag that the tool does not claim pans the view, the
wheel zooms, the right button drags to zoom (pyqtgraph's ViewBox). Tools report what was drawn
through their own signals; the main window turns that into edits.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

from .model import geom_ops

# Pixels within which the pointer grabs a vertex, a segment or a seed.
PICK_PIXELS = 8
# after_next_paint's callbacks run after this many milliseconds at the latest (a window that is
# minimised or covered does not paint).
AFTER_PAINT_LATEST_MS = 250


class EditViewBox(pg.ViewBox):
    """A ViewBox that hands left clicks and claimed drags to the canvas's tool."""

    def __init__(self, canvas: Canvas):
        super().__init__(lockAspect=True, enableMenu=False)
        self.canvas = canvas
        self._tool_drag = False

    def mouseClickEvent(self, ev):
        tool = self.canvas.tool
        if tool is not None and ev.button() in (QtCore.Qt.MouseButton.LeftButton,
                                                QtCore.Qt.MouseButton.RightButton):
            x, y = self.canvas.scene_to_data(ev.scenePos())
            tool.click(x, y, ev.button(), ev.modifiers(), ev.double())
            ev.accept()
            return
        super().mouseClickEvent(ev)

    def mouseDragEvent(self, ev, axis=None):
        tool = self.canvas.tool
        if ev.button() == QtCore.Qt.MouseButton.LeftButton and tool is not None:
            if ev.isStart():
                x, y = self.canvas.scene_to_data(ev.buttonDownScenePos())
                self._tool_drag = bool(tool.drag_start(x, y, ev.modifiers()))
            if self._tool_drag:
                x, y = self.canvas.scene_to_data(ev.scenePos())
                if ev.isFinish():
                    self._tool_drag = False
                    tool.drag_finish(x, y)
                else:
                    tool.drag_move(x, y)
                ev.accept()
                return
        super().mouseDragEvent(ev, axis)


class Canvas(pg.PlotWidget):
    """Plot widget with the edit view box, snapping and hit testing.

    Signals: ``mouseMoved(x, y)`` in data coordinates (for the status bar).
    """

    mouseMoved = QtCore.Signal(float, float)

    def __init__(self, document, parent=None):
        self.view_box = None
        vb = EditViewBox(self)
        super().__init__(parent=parent, viewBox=vb, background="w")
        self.view_box = vb
        self.document = document
        self.tool = None
        self.snap_to_grid = False
        self.snap_to_vertices = True
        self.snap_to_segments = True
        self.grid_step: float | None = None  # None: follows the zoom
        self.plotItem.showGrid(x=True, y=True, alpha=0.15)
        self.plotItem.hideButtons()
        for name in ("left", "bottom"):
            axis = self.plotItem.getAxis(name)
            axis.setPen(pg.mkPen("#666"))
            axis.setTextPen(pg.mkPen("#333"))
        # Layers replace their paths after every refinement step; a BSP index of the scene
        # would be rebuilt each time for nothing (the hit tests use the document, not Qt).
        self.scene().setItemIndexMethod(QtWidgets.QGraphicsScene.ItemIndexMethod.NoIndex)
        self.scene().sigMouseMoved.connect(self._mouse_moved)
        self.setFocusPolicy(QtCore.Qt.FocusPolicy.StrongFocus)
        # after_next_paint's callbacks, waiting for the next paint of the canvas.
        self._after_paint: list = []
        self._after_paint_timer = QtCore.QTimer(self)
        self._after_paint_timer.setSingleShot(True)
        self._after_paint_timer.setInterval(AFTER_PAINT_LATEST_MS)
        self._after_paint_timer.timeout.connect(self._run_after_paint)

    # -- paints -----------------------------------------------------------------------------
    def after_next_paint(self, callback) -> None:
        """Call ``callback()`` once the canvas has painted next: at once when it is not
        shown, and after AFTER_PAINT_LATEST_MS at the latest (nothing waits on a paint that
        does not come). For work that would otherwise compete with that paint for the
        cores (a new mesh's statistics, app.prepare)."""
        if not self.isVisible():
            callback()
            return
        self._after_paint.append(callback)
        if not self._after_paint_timer.isActive():
            self._after_paint_timer.start()

    def _run_after_paint(self) -> None:
        self._after_paint_timer.stop()
        callbacks, self._after_paint = self._after_paint, []
        for callback in callbacks:
            callback()

    def paintEvent(self, event):  # noqa: N802 - Qt's name
        super().paintEvent(event)
        if self._after_paint:
            self._run_after_paint()

    # -- coordinates ----------------------------------------------------------------------
    def scene_to_data(self, scene_pos) -> tuple[float, float]:
        p = self.view_box.mapSceneToView(scene_pos)
        return float(p.x()), float(p.y())

    def data_to_viewport(self, x: float, y: float) -> QtCore.QPoint:
        """Viewport pixel of a data point (what a test clicks)."""
        scene = self.view_box.mapViewToScene(QtCore.QPointF(x, y))
        return self.mapFromScene(scene)

    def pixel_size(self) -> float:
        """Data units per screen pixel."""
        px = self.view_box.viewPixelSize()
        size = max(abs(px[0]), abs(px[1]))
        return size if size > 0 and math.isfinite(size) else 1e-3

    def pick_distance(self) -> float:
        return PICK_PIXELS * self.pixel_size()

    def auto_grid_step(self) -> float:
        (x0, x1), _ = self.view_box.viewRange()
        width = max(abs(x1 - x0), 1e-12)
        return 10.0 ** math.floor(math.log10(width / 4.0)) / 10.0 * 2.0

    def _mouse_moved(self, scene_pos):
        x, y = self.scene_to_data(scene_pos)
        self.mouseMoved.emit(x, y)
        if self.tool is not None:
            self.tool.hover(x, y)

    # -- tools ----------------------------------------------------------------------------
    def set_tool(self, tool) -> None:
        if self.tool is not None:
            self.tool.deactivate()
        self.tool = tool
        if tool is not None:
            tool.activate(self)
            self.setCursor(tool.cursor)

    def keyPressEvent(self, ev: QtGui.QKeyEvent):
        if self.tool is not None and self.tool.key(ev.key()):
            ev.accept()
            return
        super().keyPressEvent(ev)

    # -- hit tests and snapping (read the document; change nothing) -------------------------
    def nearest_vertex(self, x, y, exclude=()) -> tuple[int, float]:
        v = self.document.state.vertices
        if not len(v):
            return -1, math.inf
        d = np.hypot(v[:, 0] - x, v[:, 1] - y)
        if len(exclude):
            d[list(exclude)] = np.inf
        i = int(np.argmin(d))
        return i, float(d[i])

    def nearest_segment(self, x, y, exclude_vertices=()) -> tuple[int, float, np.ndarray]:
        state = self.document.state
        if not state.n_segments:
            return -1, math.inf, np.zeros(2)
        s = state.segments
        a, b = state.vertices[s[:, 0]], state.vertices[s[:, 1]]
        dist, _, closest = geom_ops.project_on_segments(x, y, a, b)
        if len(exclude_vertices):
            dist[np.isin(s, list(exclude_vertices)).any(axis=1)] = np.inf
        i = int(np.argmin(dist))
        return i, float(dist[i]), closest[i]

    def hit(self, x, y):
        """What lies under (x, y): ("vertex" | "hole" | "region" | "segment", index) or None."""
        tol = self.pick_distance()
        state = self.document.state
        best = None
        i, d = self.nearest_vertex(x, y)
        if d <= tol:
            best = ("vertex", i, d)
        for kind, pts in (("hole", state.holes), ("region", state.region_points)):
            if len(pts):
                dist = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
                j = int(np.argmin(dist))
                if dist[j] <= tol and (best is None or dist[j] < best[2]):
                    best = (kind, j, float(dist[j]))
        if best is not None:
            return best[0], best[1]
        j, d, _ = self.nearest_segment(x, y)
        if d <= tol:
            return "segment", j
        return None

    def snap(self, x, y, exclude_vertices=()) -> tuple[float, float, str]:
        """The point the pointer at (x, y) stands for: a vertex, a point on a segment, a grid
        node, or itself; and which of these it is."""
        tol = self.pick_distance()
        if self.snap_to_vertices:
            i, d = self.nearest_vertex(x, y, exclude_vertices)
            if d <= tol:
                vx, vy = self.document.state.vertices[i]
                return float(vx), float(vy), "vertex"
        if self.snap_to_segments:
            j, d, p = self.nearest_segment(x, y, exclude_vertices)
            if d <= tol:
                return float(p[0]), float(p[1]), "segment"
        if self.snap_to_grid:
            step = self.grid_step or self.auto_grid_step()
            return round(x / step) * step, round(y / step) * step, "grid"
        return x, y, ""

    def fit(self, bounds=None) -> None:
        """Show the given (x0, y0, x1, y1) bounds, or the document's, with a margin."""
        bounds = bounds or self.document.state.bounds()
        if bounds is None:
            self.view_box.setRange(xRange=(-1, 11), yRange=(-1, 11), padding=0)
            return
        x0, y0, x1, y1 = bounds
        w, h = max(x1 - x0, 1e-9), max(y1 - y0, 1e-9)
        self.view_box.setRange(xRange=(x0, x0 + w), yRange=(y0, y0 + h), padding=0.08)
