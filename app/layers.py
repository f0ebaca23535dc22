"""The canvas's layers: geometry, mesh, highlights, Voronoi points, control volumes, problems,
step marks.

Each layer is a few graphics items fed in bulk from numpy arrays. The dense layers, with a
fill or an edge per triangle (fill by region, fill by quality, the triangles below the angle
threshold, the mesh edges), are raster items (:class:`RasterItem`): the compiled rasteriser of
:mod:`app.raster` draws them into an image of the view's pixels, whole when the view changes
and, after a refinement step, only over the area of the triangles the step changed (the
window hands the stack a MeshData made by MeshData.after_change, which says which); SVG
export gets them as vector paths. The sparse layers are painter paths built straight from
the arrays (see :mod:`app.paths`): edges of one colour one ``QPainterPath`` of line pairs, a
set of filled triangles one path of the set's rim loops, markers one item per class.
Nothing loops over triangles in Python. A layer that is switched off is not built: it is
marked stale and built when switched on. Each layer remembers the arrays it last drew
(``layer.data``) so tests can assert on what is shown.

The control volumes (boxes) come from meshcore.control_volumes: "cv-all" draws every box edge
(edge midpoint to circumcentre, one segment per triangle edge) as one path; "cv-cursor" fills
the box of the vertex nearest the cursor, a shade per region, and reads out its volume. Both
draw negative parts (the half of a corner quad beyond its edge, where the circumcentre lies
across that edge: an obtuse angle opposite it) cross-hatched in red.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

from meshcore.voronoi import (
    HOLE_BOUNDARY,
    INSIDE_REGION,
    INSIDE_TRIANGLE,
    INTERFACE,
    OUTER_BOUNDARY,
    OUTSIDE_REGION,
)

from . import dirty, paths, raster
from .model.mesh_data import reuse_rows

KIND_COLORS = {OUTER_BOUNDARY: "#1d3557", HOLE_BOUNDARY: "#c1121f", INTERFACE: "#2a9d8f"}
KIND_STYLES = {OUTER_BOUNDARY: QtCore.Qt.PenStyle.SolidLine,
               HOLE_BOUNDARY: QtCore.Qt.PenStyle.SolidLine,
               INTERFACE: QtCore.Qt.PenStyle.DashLine}
KIND_LABELS = {OUTER_BOUNDARY: "outer boundary", HOLE_BOUNDARY: "hole boundary",
               INTERFACE: "interface"}
CENTRE_COLORS = {INSIDE_TRIANGLE: "#2b9348", INSIDE_REGION: "#f4a261",
                 OUTSIDE_REGION: "#d00000"}
CENTRE_LABELS = {INSIDE_TRIANGLE: "Voronoi point inside its triangle",
                 INSIDE_REGION: "inside its region only", OUTSIDE_REGION: "outside its region"}
# Minimum-angle classes of the quality fill: (upper bound in degrees, colour).
QUALITY_BINS = [(10, "#d7191c"), (20, "#fd8d3c"), (30, "#fed976"), (40, "#d9f0a3"),
                (50, "#78c679"), (60.001, "#238443")]

REGION_ALPHA = 150
QUALITY_ALPHA = 200
# The small-angle set: its fill, and the pen of its outline (colour, alpha).
SMALL_COLOURS = (("#ffba08", 90), ("#e85d04", 160))
SMALL_FILL = raster.premultiplied(*SMALL_COLOURS[0])
SMALL_PEN = raster.premultiplied(*SMALL_COLOURS[1])
MESH_COLOUR = ("#495057", 200)

CV_EDGE_COLOR = "#b5179e"
NEGATIVE_COLOR = "#d00000"
# A box part is negative when its circumcentre lies beyond the edge by more than rounding:
# at a right angle the distance is zero only to about 1e-16 of the edge length.
NEGATIVE_RTOL = 1e-9

# Canvas labels stay short; the full message is in the status bar and the marker's tooltip.
SHORT_PROBLEM = {"crossing-segments": "segments cross", "overlapping-segments": "segments overlap",
                 "vertex-on-segment": "vertex on a segment", "duplicate-vertex": "duplicate vertex",
                 "unclosed-boundary": "boundary not closed", "dangling-end": "dangling end",
                 "zero-length-segment": "zero-length segment",
                 "seed-outside": "seed outside the domain"}


def _shorten(text: str, n: int = 40) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


@dataclass
class LegendEntry:
    label: str
    color: str
    style: str = "line"  # "line", "dash", "dot", "fill", "hatch", "xhatch", "cross", "point",
    # "star", "path" (a white dashed line over the Lepp fill)


@dataclass
class Layer:
    key: str
    title: str
    visible: bool
    legend: list[LegendEntry]
    items: list = field(default_factory=list)
    data: dict = field(default_factory=dict)

    def set_visible(self, visible: bool) -> None:
        self.visible = visible
        for item in self.items:
            item.setVisible(visible)


def pen(color, width=1.0, style=QtCore.Qt.PenStyle.SolidLine):
    p = pg.mkPen(color, width=width)
    p.setStyle(style)
    p.setCosmetic(True)
    return p


def with_alpha(color: str, alpha: int) -> QtGui.QColor:
    c = QtGui.QColor(color)
    c.setAlpha(alpha)
    return c


def part_shade(region_color: str) -> str:
    """The shade of a box part over its region's fill: the same hue, darker."""
    return QtGui.QColor(region_color).darker(150).name()


def quad_half_areas(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Corner quads (q, 4, 2) = (v, M_next, C, M_prev) are two right triangles each: half 0
    (v, M_next, C) and half 1 (v, C, M_prev). Returns their signed areas (q, 2) and (q, 2)
    bool: negative beyond rounding (the circumcentre lies across that half's mesh edge)."""
    vx, vy = quads[:, 0, 0], quads[:, 0, 1]
    ax, ay = quads[:, 1, 0] - vx, quads[:, 1, 1] - vy
    cx, cy = quads[:, 2, 0] - vx, quads[:, 2, 1] - vy
    bx, by = quads[:, 3, 0] - vx, quads[:, 3, 1] - vy
    area = np.empty((len(quads), 2))
    area[:, 0] = 0.5 * (ax * cy - ay * cx)
    area[:, 1] = 0.5 * (cx * by - cy * bx)
    # |v M| is half the mesh edge of that half.
    limit = np.empty((len(quads), 2))
    limit[:, 0] = ax * ax + ay * ay
    limit[:, 1] = bx * bx + by * by
    with np.errstate(invalid="ignore"):
        negative = area < -NEGATIVE_RTOL * limit
    return area, negative


def quad_half_triangles(quads: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(k, 3, 2): the halves of the corner quads that ``mask`` (q, 2) picks (see
    quad_half_areas), in quad order, half 0 before half 1."""
    q, half = np.nonzero(mask)
    out = np.empty((len(q), 3, 2))
    out[:, 0] = quads[q, 0]
    out[:, 1] = quads[q, np.where(half == 0, 1, 2)]
    out[:, 2] = quads[q, np.where(half == 0, 2, 3)]
    return out


def box_rim_spokes(quads: np.ndarray, regions: np.ndarray) -> np.ndarray:
    """(k, 2, 2): the pieces of mesh edges (vertex to midpoint) that bound one vertex's box:
    those on the rim of the mesh (one quad has them) or on an interface (two quads of
    different regions). quads (q, 4, 2) and regions (q,) of a single vertex."""
    mids = np.concatenate([quads[:, 1], quads[:, 3]])
    if not len(mids):
        return np.zeros((0, 2, 2))
    regs = np.concatenate([regions, regions])
    # Both triangles beside an edge compute its midpoint as the same two numbers summed.
    unique, inverse, counts = np.unique(mids, axis=0, return_inverse=True,
                                        return_counts=True)
    inverse = inverse.reshape(-1)
    lo = np.full(len(counts), np.iinfo(np.int64).max)
    hi = np.full(len(counts), np.iinfo(np.int64).min)
    np.minimum.at(lo, inverse, regs)
    np.maximum.at(hi, inverse, regs)
    bounding = unique[(counts == 1) | (lo != hi)]
    origin = np.broadcast_to(quads[0, 0], bounding.shape)
    return np.stack([origin, bounding], axis=1)


def _pixel_size(item) -> float:
    """Item units per screen pixel (0 when not in a view)."""
    scene = item.scene()
    views = scene.views() if scene is not None else []
    if not views:
        return 0.0
    t = item.deviceTransform(views[0].viewportTransform())
    scale = float(np.hypot(t.m11(), t.m12()))
    return 1.0 / scale if scale > 0 else 0.0


def _grown(rect, bounds):
    """(x0, y0, x1, y1) covering both (either may be None)."""
    if rect is None or bounds is None:
        return bounds if rect is None else rect
    return (min(rect[0], bounds[0]), min(rect[1], bounds[1]), max(rect[2], bounds[2]),
            max(rect[3], bounds[3]))


def _qrect(bounds, pad: float = 0.0) -> QtCore.QRectF:
    x0, y0, x1, y1 = bounds
    return QtCore.QRectF(x0 - pad, y0 - pad, x1 - x0 + 2 * pad, y1 - y0 + 2 * pad)


class PathItem(QtWidgets.QGraphicsItem):
    """A path filled with a brush and stroked with a pen, as QGraphicsPathItem draws it, that
    repaints only what changed.

    QGraphicsPathItem repaints the whole item whenever its path changes (and finds its
    bounding rectangle by stroking the whole path). Here a path set from arrays (set_segments,
    set_triangles, set_polyline, set_triangle_set) is compared with the one before
    (app.dirty): nothing is repainted when they draw the same subpaths, and only the area of
    the subpaths that differ, widened by the pen's reach, otherwise. The bounds are the
    path's control points and the item's frame (set_frame: the mesh's bounds for the mesh
    layers), widened by the pen's reach in pixels at the current zoom (the pens are
    cosmetic); a path that stays within them never repaints the whole item. Pens wider than
    a pixel are drawn as their filled stroke outline (see paint).
    """

    def __init__(self, pen_=None, brush=None):
        super().__init__()
        self._path = QtGui.QPainterPath()
        # The path's control-point bounds (x0, y0, x1, y1), or None when empty; the arrays
        # it was made from (None: set as a path).
        self._rect = None
        self._arrays = None
        # Bounds the item keeps whatever its path (set_frame), or None.
        self._frame = None
        # (view transform, the pen's stroke outline in device coordinates) for pens wider
        # than a pixel (see paint).
        self._outline = None
        self._pixel_key = None
        self._pixel_size_now = 0.0
        self._pen = QtGui.QPen(pen_) if pen_ is not None else QtGui.QPen(
            QtCore.Qt.PenStyle.NoPen)
        self._brush = QtGui.QBrush(brush) if brush is not None else QtGui.QBrush(
            QtCore.Qt.BrushStyle.NoBrush)
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        self.setAcceptHoverEvents(False)

    # -- QGraphicsPathItem's API --------------------------------------------------------------
    def pen(self) -> QtGui.QPen:
        return QtGui.QPen(self._pen)

    def setPen(self, pen_: QtGui.QPen) -> None:
        self.prepareGeometryChange()
        self._pen = QtGui.QPen(pen_)
        self._outline = None
        self.update()

    def brush(self) -> QtGui.QBrush:
        return QtGui.QBrush(self._brush)

    def setBrush(self, brush: QtGui.QBrush) -> None:
        self._brush = QtGui.QBrush(brush)
        self.update()

    def path(self) -> QtGui.QPainterPath:
        return QtGui.QPainterPath(self._path)

    def setPath(self, path: QtGui.QPainterPath) -> None:
        self._arrays = None
        rect = None if path.isEmpty() else path.controlPointRect()
        self._replace(path, _grown(self._frame, None if rect is None else (
            rect.left(), rect.top(), rect.right(), rect.bottom())))

    def set_frame(self, bounds) -> None:
        """Bounds (x0, y0, x1, y1) the item's bounds always cover (None: its path's only):
        a path that changes within them is repainted only where it changed, never whole
        because its own bounds grew (a mesh layer's frame is the mesh's bounds)."""
        if bounds == self._frame:
            return
        self._frame = bounds
        content = None if self._path.isEmpty() else self._path.controlPointRect()
        rect = _grown(bounds, None if content is None else (
            content.left(), content.top(), content.right(), content.bottom()))
        if rect != self._rect:
            self._replace(self._path, rect)

    def shape(self) -> QtGui.QPainterPath:
        return self._path

    def paint(self, painter, option, widget=None) -> None:
        pen_ = self._pen
        engine = painter.paintEngine()
        t = painter.transform()
        if (pen_.style() == QtCore.Qt.PenStyle.NoPen or pen_.widthF() <= 1.0
                or engine is None or engine.type() in VECTOR_ENGINES
                or t.m12() != 0 or t.m21() != 0):
            painter.setPen(pen_)
            painter.setBrush(self._brush)
            painter.drawPath(self._path)
            return
        # A pen wider than a pixel: Qt's raster engine strokes it differently where the
        # clip's edge crosses it, so a partial repaint would not give the pixels of a whole
        # one. The stroke's outline, filled, does (fills do not depend on the clip).
        painter.setPen(QtCore.Qt.PenStyle.NoPen)
        if self._brush.style() != QtCore.Qt.BrushStyle.NoBrush:
            painter.setBrush(self._brush)
            painter.drawPath(self._path)
        key = (t.m11(), t.m22(), t.dx(), t.dy())
        if self._outline is None or self._outline[0] != key:
            stroker = QtGui.QPainterPathStroker(pen_)
            stroker.setWidth(pen_.widthF())
            self._outline = (key, stroker.createStroke(t.map(self._path)))
        painter.save()
        painter.resetTransform()
        painter.fillPath(self._outline[1], pen_.brush())
        painter.restore()

    # -- bounds -------------------------------------------------------------------------------
    def _pixel(self) -> float:
        """Item units per screen pixel (0 when not in a view), kept by view scale."""
        scene = self.scene()
        views = scene.views() if scene is not None else []
        if not views:
            return 0.0
        view = views[0].viewportTransform()
        own = self.sceneTransform()
        key = (view.m11(), view.m12(), own.m11(), own.m12(), own.m21(), own.m22())
        if key != self._pixel_key:
            self._pixel_key = key
            self._pixel_size_now = _pixel_size(self)
        return self._pixel_size_now

    def _reach(self) -> float:
        """How far the pen draws beyond the path, in item units: half its width, as much
        again for a mitre, and a pixel of rounding."""
        pen_ = self._pen
        width = 0.0 if pen_.style() == QtCore.Qt.PenStyle.NoPen else max(pen_.widthF(), 1.0)
        return (width + 2) * self._pixel()

    def boundingRect(self) -> QtCore.QRectF:
        if self._rect is None:
            return QtCore.QRectF()
        return _qrect(self._rect, self._reach())

    # -- content ------------------------------------------------------------------------------
    def _replace(self, path, rect) -> None:
        """A new path, the whole item repainted."""
        self.prepareGeometryChange()
        self._path, self._rect = path, rect
        self._outline = None
        self.update()

    def _set_arrays(self, x, y, line_to, winding: bool = False) -> None:
        new = (np.asarray(x, np.float64), np.asarray(y, np.float64),
               np.asarray(line_to, np.int32))
        areas = None
        if self._arrays is not None and self._arrays[3] == winding:
            areas = dirty.changed_subpaths_areas(self._arrays[:3], new)
            if not areas:
                return  # it draws the same (the subpaths perhaps in another order)
        path = paths.build_path(*new, winding=winding)
        rect = dirty.points_bounds(new[0], new[1])
        self._arrays = (*new, winding)
        if areas is None or _grown(self._rect, rect) != self._rect:
            self._replace(path, _grown(self._frame, rect))
            return
        self._path = path
        self._outline = None
        reach = self._reach()
        for area in areas:
            self.update(_qrect(area, reach))

    def set_segments(self, xy: np.ndarray) -> None:
        """xy (n, 2, 2): segment ends."""
        self._set_arrays(*paths.segments_arrays(xy))

    def set_triangles(self, corners: np.ndarray) -> None:
        """corners (n, 3, 2): triangles, each a closed subpath (a few: the pen draws each)."""
        self._set_arrays(*paths.triangles_arrays(corners), winding=True)

    def set_polyline(self, xy: np.ndarray) -> None:
        self._set_arrays(*paths.polyline_arrays(xy))

    def set_triangle_set(self, data, mask: np.ndarray) -> None:
        """The masked triangles of a MeshData, filled through their rim loops (the pen draws
        the outline of the set)."""
        self._set_arrays(*paths.outline_arrays(data.points, data.triangles, data.neighbors,
                                               mask), winding=True)

    def clear(self) -> None:
        self.setPath(QtGui.QPainterPath())


class PassiveScatter(pg.ScatterPlotItem):
    """Markers that only show: pyqtgraph's scene would otherwise give them the clicks meant
    for the tools (it ignores acceptedMouseButtons)."""

    def mouseClickEvent(self, ev):
        ev.ignore()


class MarkerItem(pg.GraphicsObject):
    """Markers of a fixed size in pixels: one sprite, rendered once, stamped at every point by
    a single native ``drawPixmapFragments`` call. pyqtgraph's ScatterPlotItem does the same
    but rebuilds Python-side structures on every change, which costs a stepping redraw
    several milliseconds.

    ``setData(pos=(n, 2))`` and ``getData() -> (x, y)`` as ScatterPlotItem.
    """

    def __init__(self, color, size=6.0, outline="#212529", width=1.0, symbol="dot"):
        super().__init__()
        self.color = QtGui.QColor(color)
        self.outline = QtGui.QColor(outline) if outline else None
        self.size, self.width, self.symbol = float(size), float(width), symbol
        self._xy = np.zeros((0, 2))
        self._bounds = QtCore.QRectF()
        # The points' bounds (x0, y0, x1, y1), grown while partial updates go on, or None;
        # bounds they always cover (set_frame), or None.
        self._extent_xy = None
        self._frame = None
        self._sprite = None
        self._fragments = None
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        self.setAcceptHoverEvents(False)

    def setData(self, pos=None, **_ignored) -> None:
        """New points. Only the area of the markers that appeared or went is repainted when
        the others stay, in the same order (app.dirty); the bounds only grow meanwhile."""
        xy = np.array(pos if pos is not None else np.zeros((0, 2)), np.float64).reshape(-1, 2)
        bounds = dirty.points_bounds(xy[:, 0], xy[:, 1]) if len(xy) else None
        areas = dirty.changed_points_areas(self._xy, xy) if len(self._xy) else (
            dirty.EVERYTHING)
        if not areas:
            self._xy = xy
            return
        grown = _grown(self._extent_xy, bounds)
        if areas is not dirty.EVERYTHING and grown == self._extent_xy:
            self._xy = xy
            pad = self._extent() * self._pixel()
            for area in areas:
                self.update(_qrect(area, pad))
            return
        self._xy = xy
        self._set_extent(_grown(self._frame, bounds))

    def set_frame(self, bounds) -> None:
        """Bounds (x0, y0, x1, y1) the item's bounds always cover (see PathItem.set_frame)."""
        if bounds == self._frame:
            return
        self._frame = bounds
        xy = self._xy
        self._set_extent(_grown(bounds, dirty.points_bounds(xy[:, 0], xy[:, 1]) if len(xy)
                                else None))

    def _set_extent(self, extent) -> None:
        """New bounds, the whole item repainted."""
        self.prepareGeometryChange()
        self._extent_xy = extent
        self._bounds = QtCore.QRectF() if extent is None else _qrect(extent)
        self.update()

    def _pixel(self) -> float:
        vx, vy = self.pixelVectors()
        if vx is None:
            return 0.0
        return max(abs(vx.x()), abs(vx.y()), abs(vy.x()), abs(vy.y()))

    def getData(self):
        return self._xy[:, 0], self._xy[:, 1]

    def _extent(self) -> float:
        return self.size + 2 * self.width + 2

    def _make_sprite(self, ratio: float) -> QtGui.QPixmap:
        side = int(np.ceil(self._extent() * ratio))
        pixmap = QtGui.QPixmap(side, side)
        pixmap.fill(QtCore.Qt.GlobalColor.transparent)
        painter = QtGui.QPainter(pixmap)
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing, True)
        painter.translate(side / 2, side / 2)
        painter.scale(ratio, ratio)
        pen = (QtGui.QPen(self.outline, self.width) if self.outline is not None
               else QtGui.QPen(QtCore.Qt.PenStyle.NoPen))
        painter.setPen(pen)
        painter.setBrush(self.color)
        if self.symbol == "star":
            painter.drawPath(_star_path(self.size / 2))
        else:
            painter.drawEllipse(QtCore.QPointF(0, 0), self.size / 2, self.size / 2)
        painter.end()
        pixmap.setDevicePixelRatio(ratio)
        return pixmap

    def viewTransformChanged(self):
        self.prepareGeometryChange()

    def boundingRect(self) -> QtCore.QRectF:
        if self._extent_xy is None:
            return QtCore.QRectF()
        vx, vy = self.pixelVectors()
        if vx is None:
            return self._bounds
        pad = self._extent() * max(abs(vx.x()), abs(vx.y()), abs(vy.x()), abs(vy.y()))
        return self._bounds.adjusted(-pad, -pad, pad, pad)

    def paint(self, painter, option, widget=None) -> None:
        from pyqtgraph.Qt import internals

        n = len(self._xy)
        if not n:
            return
        ratio = widget.devicePixelRatioF() if widget is not None else 1.0
        if self._sprite is None or self._sprite.devicePixelRatio() != ratio:
            self._sprite = self._make_sprite(ratio)
        t = painter.transform()
        x, y = self._xy[:, 0], self._xy[:, 1]
        if self._fragments is None:
            self._fragments = internals.PrimitiveArray(QtGui.QPainter.PixmapFragment, 10)
        self._fragments.resize(n)
        frags = self._fragments.ndarray()
        frags[:, 0] = np.clip(t.m11() * x + t.m21() * y + t.dx(), -2.0 ** 30, 2.0 ** 30)
        frags[:, 1] = np.clip(t.m12() * x + t.m22() * y + t.dy(), -2.0 ** 30, 2.0 ** 30)
        side = self._sprite.width()
        frags[:, 2:6] = (0, 0, side, side)
        frags[:, 6:10] = (1 / ratio, 1 / ratio, 0.0, 1.0)
        painter.resetTransform()
        painter.drawPixmapFragments(*self._fragments.drawargs(), self._sprite)
        painter.setTransform(t)


# Paint engines that record drawing commands rather than pixels: a raster layer paints into
# them with Qt's own paths, so an SVG or PDF export stays vector graphics.
VECTOR_ENGINES = {QtGui.QPaintEngine.Type.SVG, QtGui.QPaintEngine.Type.Picture,
                  QtGui.QPaintEngine.Type.Pdf, QtGui.QPaintEngine.Type.MacPrinter}
# Pixels added around a changed area before it is redrawn (lines reach the pixels that hold
# their ends).
DIRTY_PAD = 2
# A raster layer of this many triangles on is not redrawn in the GUI thread when the view
# moves (zoom, pan): its picture at the old view is shown moved and scaled to the new one
# while the new one is drawn in a worker thread (at 1e6 triangles a whole redraw costs the
# GUI thread 100-250 ms per layer and frame). Below, a redraw costs less than a frame.
VIEW_IN_WORKER_TRIANGLES = 200_000


_view_executor = None
_view_lock = threading.Lock()


def _view_pool():
    """The one worker thread that draws the raster layers at a new view (one picture after
    the other: the other core stays free for the GUI thread, which meanwhile paints the
    moved pictures and goes on zooming or panning)."""
    global _view_executor
    with _view_lock:
        if _view_executor is None:
            from concurrent.futures import ThreadPoolExecutor

            _view_executor = ThreadPoolExecutor(max_workers=1,
                                                thread_name_prefix="leppmesh-view")
        return _view_executor


class RasterItem(pg.GraphicsObject):
    """A dense mesh layer (fills, edges) drawn by the compiled rasteriser of
    :mod:`app.raster` into an image of the view's pixels, kept between paints.

    The image is redrawn whole when the view transform or the widget size changes, and
    only where the data changed otherwise: :meth:`invalidate` with the data-space bounds of
    what a refinement step changed marks that rectangle, and the next paint clears and
    redraws just those pixels (exactly what a whole redraw would put there, see
    app.raster). ``render(image, sx, sy, ox, oy, x0, y0, x1, y1)`` draws the layer into
    ``image`` (h, w, 4) uint8 within the clip [x0, x1) x [y0, y1); ``vector(painter)``
    draws it with Qt paths, for vector devices (SVG export) and rotated views.
    ``frames`` counts the whole redraws, ``partial_frames`` the partial ones, and ``drawn``
    is what the last whole redraw's render returned (for tests).
    """

    def __init__(self, render=None, vector=None):
        super().__init__()
        self.render, self.vector = render, vector
        self._bounds = QtCore.QRectF()
        self._image = None
        self._qimage = None
        self._key = None
        self._dirty: list[tuple[float, float, float, float]] = []
        self._whole = True
        self.frames = 0
        self.partial_frames = 0
        # What the last whole redraw returned (triangles filled, edges drawn).
        self.drawn = 0
        # A whole picture drawn elsewhere (app.prepare), (view key, image, drawn), used by the
        # next paint when it is at that view; prepared_frames counts those used.
        self._offered = None
        self.prepared_frames = 0
        # The view change (see VIEW_IN_WORKER_TRIANGLES): the content's size (triangles, set
        # by the layer stack), a counter of contents (a picture drawn for an older one is
        # dropped), the view being drawn in a worker and the one wanted next; moved_frames
        # counts the paints that showed the picture moved, view_frames the pictures of a new
        # view drawn in a worker.
        self.triangles = 0
        self.view_in_worker_triangles = VIEW_IN_WORKER_TRIANGLES
        self._content = 0
        self._view_future = None
        self._view_wanted = None
        self.moved_frames = 0
        self.view_frames = 0
        # Set by draw_exactly: the next paint draws the picture at its view, here.
        self._exact = False
        self._view_drawn.connect(self._take_view, QtCore.Qt.ConnectionType.QueuedConnection)
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        self.setAcceptHoverEvents(False)

    _view_drawn = QtCore.Signal(int, object)

    def draw_exactly(self) -> None:
        """The next paint draws the picture at the view it paints (not moved from another
        view): for a screenshot of the window."""
        self._exact = True
        self.update()

    def settle(self) -> None:
        """Wait for a picture being drawn in a worker (before the arrays it reads are patched
        in place by a step, see MeshData.after_change); it is dropped."""
        future, self._view_future = self._view_future, None
        self._view_wanted = None
        self._content += 1
        if future is not None:
            future.exception()

    def _draw_view_in_worker(self, key) -> None:
        """Have the picture at view ``key`` drawn in a worker (one at a time: a view asked
        for meanwhile is drawn next, the last one asked for only)."""
        if self._view_future is not None:
            self._view_wanted = key
            return
        content, render = self._content, self.render
        future = _view_pool().submit(_render_whole, render, key)
        self._view_future = future

        def done(_future, content=content):
            try:
                self._view_drawn.emit(content, _future)
            except RuntimeError:
                pass  # the item went away meanwhile

        future.add_done_callback(done)

    def _take_view(self, content: int, future) -> None:
        """In the GUI thread: a picture drawn in a worker, kept as the item's picture at
        its view when the content is still the one it was drawn of."""
        if future is not self._view_future:
            return
        self._view_future = None
        wanted, self._view_wanted = self._view_wanted, None
        if content != self._content or future.exception() is not None:
            self._whole = True
            self.update()
            return
        view, image, drawn = future.result()
        self._image, self._key, self.drawn = image, view, drawn
        self._qimage = pg.functions.ndarray_to_qimage(
            self._image, QtGui.QImage.Format.Format_ARGB32_Premultiplied)
        self.view_frames += 1
        if wanted is not None and wanted != view:
            self._draw_view_in_worker(wanted)
        self.update()

    def _show_moved(self, painter, key, ratio) -> None:
        """Paint the picture at its own view (self._key) moved and scaled to view ``key``:
        a data point at device x = sx0 x + ox0 there is at sx x + ox here."""
        sx0, sy0, ox0, oy0, width, height = self._key
        sx, sy, ox, oy = key[:4]
        fx, fy = sx / sx0, sy / sy0
        target = QtCore.QRectF((ox - fx * ox0) / ratio, (oy - fy * oy0) / ratio,
                               width * fx / ratio, height * fy / ratio)
        painter.save()
        painter.resetTransform()
        painter.drawImage(target, self._qimage, QtCore.QRectF(0, 0, width, height))
        painter.restore()
        self.moved_frames += 1

    def set_source(self, render, vector, bounds) -> None:
        """New content: redrawn whole at the next paint. ``bounds`` (x0, y0, x1, y1) in data
        coordinates, or None when empty."""
        self.prepareGeometryChange()
        self.render, self.vector = render, vector
        self._bounds = (QtCore.QRectF() if bounds is None else
                        QtCore.QRectF(bounds[0], bounds[1], bounds[2] - bounds[0],
                                      bounds[3] - bounds[1]))
        self._whole = True
        self._dirty = []
        self._offered = None
        self._content += 1
        self.update()

    def offer(self, view, image, drawn) -> None:
        """The whole picture of the current content at ``view`` (a view_key), drawn by the
        same render elsewhere: the next paint shows it instead of drawing, if the view is
        still that one (otherwise it draws, as always)."""
        if self._whole and self.render is not None:
            self._offered = (tuple(view), image, drawn)

    def view_key(self):
        """(sx, sy, ox, oy, width, height): the device transform and image size the next
        paint in the canvas will draw at, as paint computes them; None when not shown in a
        view or rotated."""
        scene = self.scene()
        views = scene.views() if scene is not None else []
        if not views:
            return None
        view = views[0]
        t = self.deviceTransform(view.viewportTransform())
        if t.m12() != 0 or t.m21() != 0:
            return None
        viewport = view.viewport()
        ratio = float(viewport.devicePixelRatioF())
        width = int(np.ceil(viewport.width() * ratio))
        height = int(np.ceil(viewport.height() * ratio))
        if width <= 0 or height <= 0:
            return None
        return (t.m11() * ratio, t.m22() * ratio, t.dx() * ratio, t.dy() * ratio, width,
                height)

    def invalidate(self, render, vector, area) -> None:
        """Content changed within ``area`` (x0, y0, x1, y1, data coordinates) only (None:
        nowhere): that part of the view alone is repainted."""
        self.render, self.vector = render, vector
        self._offered = None
        self._content += 1
        if area is None:
            return
        self._dirty.append(area)
        b = self._bounds
        inside = (not b.isNull() and b.left() <= area[0] and b.top() <= area[1]
                  and area[2] <= b.right() and area[3] <= b.bottom())
        if not inside:
            self.prepareGeometryChange()
            self._bounds = _qrect(_grown(None if b.isNull() else (
                b.left(), b.top(), b.right(), b.bottom()), area))
            self.update()
            return
        vx, vy = self.pixelVectors()
        if vx is None:
            self.update()
            return
        pixel = max(abs(vx.x()), abs(vx.y()), abs(vy.x()), abs(vy.y()))
        self.update(_qrect(area, (DIRTY_PAD + 2) * pixel))

    def clear(self) -> None:
        self.set_source(None, None, None)

    def viewTransformChanged(self):
        self.prepareGeometryChange()
        self._pad = None

    def boundingRect(self) -> QtCore.QRectF:
        if self._bounds.isNull():
            return QtCore.QRectF()
        if getattr(self, "_pad", None) is None:
            vx, vy = self.pixelVectors()
            if vx is None:
                return self._bounds
            self._pad = (DIRTY_PAD + 1) * max(abs(vx.x()), abs(vx.y()), abs(vy.x()),
                                              abs(vy.y()))
        pad = self._pad
        return self._bounds.adjusted(-pad, -pad, pad, pad)

    def image(self) -> np.ndarray | None:
        """The pixels as last painted ((h, w, 4) premultiplied B, G, R, A), or None."""
        return self._image

    def paint(self, painter, option, widget=None) -> None:
        if self.render is None:
            return
        t = painter.transform()
        engine = painter.paintEngine()
        if (t.m12() != 0 or t.m21() != 0 or engine is None
                or engine.type() in VECTOR_ENGINES):
            if self.vector is not None:
                self.vector(painter)
            return
        device = painter.device()
        ratio = float(device.devicePixelRatioF()) if widget is not None else 1.0
        width = int(np.ceil(device.width() * ratio))
        height = int(np.ceil(device.height() * ratio))
        if width <= 0 or height <= 0:
            return
        sx, sy = t.m11() * ratio, t.m22() * ratio
        ox, oy = t.dx() * ratio, t.dy() * ratio
        key = (sx, sy, ox, oy, width, height)
        if self._image is None or self._image.shape[:2] != (height, width):
            self._image = np.zeros((height, width, 4), np.uint8)
            self._qimage = pg.functions.ndarray_to_qimage(
                self._image, QtGui.QImage.Format.Format_ARGB32_Premultiplied)
            self._whole = True
        offered, self._offered = self._offered, None
        exact, self._exact = self._exact, False
        if (widget is not None and not exact and not self._whole and not self._dirty
                and self._key is not None and key != self._key and self._key[4:] == key[4:]
                and offered is None and self.triangles >= self.view_in_worker_triangles):
            # The view of the canvas moved (same size, same content): the picture moved,
            # the new one drawn in a worker, shown when it comes (_take_view). (Not when
            # painting into an image, an export: that is drawn exactly, here.)
            self._draw_view_in_worker(key)
            self._show_moved(painter, key, ratio)
            return
        if self._whole and offered is not None and offered[0] == key:
            self._image = offered[1]
            self._qimage = pg.functions.ndarray_to_qimage(
                self._image, QtGui.QImage.Format.Format_ARGB32_Premultiplied)
            self.drawn = offered[2]
            self.prepared_frames += 1
        elif self._whole or key != self._key:
            self._image[:] = 0
            self.drawn = self.render(self._image, sx, sy, ox, oy, 0, 0, width, height)
            self.frames += 1
        else:
            for x0, y0, x1, y1 in self._dirty:
                xs = sorted((sx * x0 + ox, sx * x1 + ox))
                ys = sorted((sy * y0 + oy, sy * y1 + oy))
                if not (np.isfinite(xs).all() and np.isfinite(ys).all()):
                    continue
                i0 = int(max(0, np.floor(xs[0]) - DIRTY_PAD))
                i1 = int(min(width, np.ceil(xs[1]) + DIRTY_PAD + 1))
                j0 = int(max(0, np.floor(ys[0]) - DIRTY_PAD))
                j1 = int(min(height, np.ceil(ys[1]) + DIRTY_PAD + 1))
                if i0 >= i1 or j0 >= j1:
                    continue
                self._image[j0:j1, i0:i1] = 0
                self.render(self._image, sx, sy, ox, oy, i0, j0, i1, j1)
                self.partial_frames += 1
        self._key, self._whole, self._dirty = key, False, []
        # Only the part of the image the layer covers is composited (the rest is empty).
        b = self._bounds
        xs = sorted((sx * b.left() + ox, sx * b.right() + ox))
        ys = sorted((sy * b.top() + oy, sy * b.bottom() + oy))
        i0 = int(max(0, np.floor(xs[0]) - DIRTY_PAD))
        i1 = int(min(width, np.ceil(xs[1]) + DIRTY_PAD + 1))
        j0 = int(max(0, np.floor(ys[0]) - DIRTY_PAD))
        j1 = int(min(height, np.ceil(ys[1]) + DIRTY_PAD + 1))
        if i0 >= i1 or j0 >= j1:
            return
        painter.save()
        painter.resetTransform()
        painter.drawImage(QtCore.QRectF(i0 / ratio, j0 / ratio, (i1 - i0) / ratio,
                                        (j1 - j0) / ratio),
                          self._qimage, QtCore.QRectF(i0, j0, i1 - i0, j1 - j0))
        painter.restore()


def _star_path(radius: float) -> QtGui.QPainterPath:
    """A five-pointed star centred on the origin, tip up (y down, as on screen)."""
    angles = np.pi / 2 + np.arange(10) * np.pi / 5
    r = np.where(np.arange(10) % 2 == 0, radius, radius * 0.45)
    path = QtGui.QPainterPath()
    path.moveTo(r[0] * np.cos(angles[0]), -r[0] * np.sin(angles[0]))
    for a, rr in zip(angles[1:], r[1:], strict=True):
        path.lineTo(rr * np.cos(a), -rr * np.sin(a))
    path.closeSubpath()
    return path


def scatter(color, symbol="o", size=8, outline=None, width=1.0):
    item = PassiveScatter(symbol=symbol, size=size, brush=pg.mkBrush(color),
                              pen=pg.mkPen(outline, width=width) if outline else pg.mkPen(None),
                              pxMode=True)
    item.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
    return item


class LayerStack(QtCore.QObject):
    """All layers of a canvas, in drawing order."""

    changed = QtCore.Signal()
    legendChanged = QtCore.Signal()
    message = QtCore.Signal(str)

    def __init__(self, view_box: pg.ViewBox, parent=None):
        super().__init__(parent)
        self.view_box = view_box
        self.layers: dict[str, Layer] = {}
        self.mesh_data = None
        self._state = None
        self._stale: set[str] = set()
        self._region_items: dict[int, PathItem] = {}
        self._labels: list[pg.TextItem] = []
        self._problem_labels: list[pg.TextItem] = []
        self._cv_part_items: dict[int, PathItem] = {}
        self._cursor: tuple[float, float] | None = None
        # During set_mesh of a MeshData derived from the one shown: (that one, the triangles
        # changed, the data-space area they cover); None otherwise.
        self._change = None
        self._kept: dict[str, tuple] = {}
        self._buffers: dict[str, np.ndarray] = {}
        # Set by hide_mesh: the mesh layers are empty while a new mesh is prepared.
        self._awaiting = False
        self._build()

    # -- construction ---------------------------------------------------------------------
    def _build(self) -> None:
        """Each layer of the registry (LAYERS), in drawing order: its items made by its
        builder, put in the view at its depth, shown as its default says."""
        for spec in LAYERS:
            legend, items = spec.build(self)
            layer = Layer(spec.key, spec.title, spec.visible, legend, items)
            for item in items:
                item.setZValue(spec.z)
                self.view_box.addItem(item, ignoreBounds=True)
                item.setVisible(spec.visible)
            self.layers[spec.key] = layer
        # Over the part fills (added later, at the same depth), under the step marks.
        self.cv_negative_item.setZValue(Z["cv-cursor"] + 0.5)
        self.cv_outline_item.setZValue(Z["cv-cursor"] + 0.6)
        self.cv_vertex_item.setZValue(Z["cv-cursor"] + 0.7)
        self.cv_readout.setZValue(Z["step"] + 1)

    # -- the layers' builders: (legend, items), the items kept as attributes -----------------
    def _build_fill_region(self):
        # The dense layers (a fill or an edge per triangle) are rasterised (RasterItem).
        self.region_item_raster = RasterItem()
        return [], [self.region_item_raster]

    def _build_fill_quality(self):
        self.quality_item = RasterItem()
        lows = [0] + [b for b, _ in QUALITY_BINS[:-1]]
        return ([LegendEntry(f"{lo:g}-{min(hi, 60):g}\N{DEGREE SIGN}", c, "fill")
                 for lo, (hi, c) in zip(lows, QUALITY_BINS, strict=True)], [self.quality_item])

    def _build_small_angles(self):
        # Light, so the region colours still show through: in a Delaunay mesh most
        # triangles are below the threshold.
        self.small_item = RasterItem()
        return [LegendEntry("min angle < threshold", "#ffba08", "fill")], [self.small_item]

    def _build_boundary_obtuse(self):
        # Hatched, so the fills beneath (region, small angles) still show through.
        self.b_obtuse_item = PathItem(pen(with_alpha("#9d0208", 220), 1.5),
                                      QtGui.QBrush(with_alpha("#d00000", 170),
                                                   QtCore.Qt.BrushStyle.BDiagPattern))
        return ([LegendEntry("obtuse opposite a boundary edge", "#d00000", "hatch")],
                [self.b_obtuse_item])

    def _build_interface_obtuse(self):
        self.i_obtuse_item = PathItem(pen(with_alpha("#5a189a", 220), 1.5),
                                      QtGui.QBrush(with_alpha("#7b2cbf", 170),
                                                   QtCore.Qt.BrushStyle.FDiagPattern))
        return ([LegendEntry("obtuse opposite an interface edge", "#7b2cbf", "xhatch")],
                [self.i_obtuse_item])

    def _build_mesh(self):
        self.mesh_item = RasterItem()
        return [LegendEntry("triangle edge", "#495057")], [self.mesh_item]

    def _build_voronoi(self):
        self.voronoi_item = PathItem(pen(with_alpha("#0077b6", 200), 1.0))
        return [LegendEntry("Voronoi edge", "#0077b6")], [self.voronoi_item]

    def _build_cv_all(self):
        cross = QtCore.Qt.BrushStyle.DiagCrossPattern
        self.cv_all_item = PathItem(pen(with_alpha(CV_EDGE_COLOR, 200), 1.0))
        # Light: inside the mesh a fold is normal (an obtuse triangle's neighbour covers it);
        # what a solver cannot take, a negative face, is drawn strong.
        # No pen: a nearly right angle leaves a sliver that a pen would draw as a red line.
        self.cv_all_negative_item = PathItem(brush=QtGui.QBrush(with_alpha(NEGATIVE_COLOR, 110),
                                                                cross))
        self.cv_negative_face_item = PathItem(pen(with_alpha(NEGATIVE_COLOR, 210), 4.0))
        self.cv_negative_legend = LegendEntry("negative part: circumcentre beyond the edge",
                                              NEGATIVE_COLOR, "cross")
        return ([LegendEntry("box edge: edge midpoint to circumcentre", CV_EDGE_COLOR),
                 self.cv_negative_legend,
                 LegendEntry("edge with a negative face (in a region)", NEGATIVE_COLOR)],
                [self.cv_all_negative_item, self.cv_all_item, self.cv_negative_face_item])

    def _build_cv_cursor(self):
        cross = QtCore.Qt.BrushStyle.DiagCrossPattern
        self.cv_outline_item = PathItem(pen("#212529", 2.0))
        self.cv_negative_item = PathItem(pen(NEGATIVE_COLOR, 1.0),
                                         QtGui.QBrush(with_alpha(NEGATIVE_COLOR, 200), cross))
        self.cv_vertex_item = MarkerItem("#ffffff", size=9, outline="#212529", width=2)
        self.cv_readout = pg.TextItem("", color="#212529", anchor=(0, 1),
                                      fill=pg.mkBrush(255, 255, 255, 225),
                                      border=pg.mkPen("#212529"))
        self.cv_readout.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        return ([LegendEntry("box of the nearest vertex, shaded by region",
                             part_shade("#8ecae6"), "fill"),
                 self.cv_negative_legend, LegendEntry("its outline", "#212529")],
                [self.cv_negative_item, self.cv_outline_item, self.cv_vertex_item,
                 self.cv_readout])

    def _build_constrained(self):
        self.constrained_items = {k: PathItem(pen(KIND_COLORS[k], 2.5, KIND_STYLES[k]))
                                  for k in KIND_COLORS}
        return ([LegendEntry(KIND_LABELS[k], KIND_COLORS[k],
                             "dash" if k == INTERFACE else "line") for k in KIND_COLORS],
                list(self.constrained_items.values()))

    def _build_geometry(self):
        self.segment_items = {k: PathItem(pen(KIND_COLORS[k], 2.5, KIND_STYLES[k]))
                              for k in KIND_COLORS}
        self.selected_segments_item = PathItem(pen(with_alpha("#ff9f1c", 220), 7.0))
        self.vertex_item = MarkerItem("#212529", size=6, outline=None)
        self.hole_item = scatter("#c1121f", symbol="x", size=13)
        self.region_item = scatter("#ffffff", size=13, outline="#212529", width=1.5)
        self.selected_points_item = scatter(with_alpha("#ff9f1c", 160), size=16,
                                            outline="#e36414", width=2)
        return ([LegendEntry("vertex", "#212529", "point"),
                 LegendEntry("hole seed (x)", "#c1121f", "point"),
                 LegendEntry("region seed", "#8ecae6", "point")],
                [self.selected_segments_item, *self.segment_items.values(), self.vertex_item,
                 self.hole_item, self.region_item, self.selected_points_item])

    def _build_all_centres(self):
        self.all_centres_item = MarkerItem(with_alpha("#6c757d", 200), size=3, outline=None)
        return [LegendEntry("circumcentre", "#6c757d", "point")], [self.all_centres_item]

    def _build_boundary_centres(self):
        self.centre_items = {c: MarkerItem(CENTRE_COLORS[c], size=6, outline="#212529",
                                           width=0.75) for c in CENTRE_COLORS}
        return ([LegendEntry(CENTRE_LABELS[c], CENTRE_COLORS[c], "point")
                 for c in CENTRE_COLORS], list(self.centre_items.values()))

    def _build_step(self):
        # The next refinement step: saturated colours, unlike the pastel region fills, and on
        # top of everything but the problem marks.
        self.step_lepp_item = PathItem(pen("#3a0ca3", 2.0),
                                       QtGui.QBrush(with_alpha("#4361ee", 140)))
        self.step_target_item = PathItem(pen("#240046", 3.0),
                                         QtGui.QBrush(with_alpha("#3a0ca3", 200)))
        self.step_path_item = PathItem(pen("#ffffff", 1.5, QtCore.Qt.PenStyle.DashLine))
        self.step_edge_item = PathItem(pen("#ff006e", 4.5))
        self.step_split_item = PathItem(pen("#ff006e", 3.5, QtCore.Qt.PenStyle.DotLine))
        self.step_point_item = MarkerItem("#ffd60a", size=24, outline="#000000", width=1.5,
                                          symbol="star")
        return ([LegendEntry("target triangle", "#3a0ca3", "fill"),
                 LegendEntry("its Lepp (longest-edge path)", "#4361ee", "fill"),
                 LegendEntry("the path, target to terminal edge", "#ffffff", "path"),
                 LegendEntry("terminal edge", "#ff006e"),
                 LegendEntry("edge split instead (when another)", "#ff006e", "dot"),
                 LegendEntry("point inserted next", "#ffd60a", "star")],
                [self.step_lepp_item, self.step_target_item, self.step_path_item,
                 self.step_edge_item, self.step_split_item, self.step_point_item])

    def _build_problems(self):
        self.problem_item = scatter(with_alpha("#ffffff", 0), size=22, outline="#d00000",
                                    width=3)
        return [LegendEntry("problem (see message)", "#d00000", "point")], [self.problem_item]

    def set_visible(self, key: str, visible: bool) -> None:
        layer = self.layers[key]
        if visible and key in self._stale:
            self._draw(key)
        layer.set_visible(visible)
        if SPECS[key].labels is not None:
            for label in getattr(self, SPECS[key].labels):
                label.setVisible(visible)
        self.changed.emit()

    # -- geometry -------------------------------------------------------------------------
    def set_geometry(self, state, selection=()) -> None:
        before = self._legend_signature()
        self._state = state
        layer = self.layers["geometry"]
        v, s = state.vertices, state.segments
        for kind, item in self.segment_items.items():
            mask = state.segment_kinds == kind
            item.set_segments(v[s[mask]] if len(s) else np.zeros((0, 2, 2)))
        self.vertex_item.setData(pos=v if len(v) else np.zeros((0, 2)))
        self.hole_item.setData(pos=state.holes if len(state.holes) else np.zeros((0, 2)))
        brushes = [pg.mkBrush(state.region_color(i)) for i in range(len(state.region_points))]
        self.region_item.setData(pos=state.region_points if len(state.region_points)
                                 else np.zeros((0, 2)), brush=brushes or None)
        for label in self._labels:
            self.view_box.removeItem(label)
        self._labels = []
        # One label per region seed: regions are few (materials), not per triangle.
        for i, p in enumerate(state.region_points):
            name = state.region_names[i] if i < len(state.region_names) else ""
            text = f"{int(state.region_ids[i])}" + (f" {name}" if name else "")
            label = pg.TextItem(text, color="#212529", anchor=(-0.15, 1.1))
            label.setPos(float(p[0]), float(p[1]))
            label.setZValue(Z["geometry"] + 1)
            label.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
            label.setVisible(layer.visible)
            self.view_box.addItem(label, ignoreBounds=True)
            self._labels.append(label)
        self.set_selection(state, selection)
        layer.data = {"vertices": v.copy(), "segments": s.copy(),
                      "segment_kinds": state.segment_kinds.copy(), "holes": state.holes.copy(),
                      "region_points": state.region_points.copy()}
        self._legend_may_change(before)

    def set_selection(self, state, selection) -> None:
        pts, segs = [], []
        for kind, i in selection:
            if kind == "vertex" and i < state.n_vertices:
                pts.append(state.vertices[i])
            elif kind == "hole" and i < len(state.holes):
                pts.append(state.holes[i])
            elif kind == "region" and i < len(state.region_points):
                pts.append(state.region_points[i])
            elif kind == "segment" and i < state.n_segments:
                segs.append(state.vertices[state.segments[i]])
        self.selected_points_item.setData(pos=np.array(pts).reshape(-1, 2))
        self.selected_segments_item.set_segments(np.array(segs).reshape(-1, 2, 2))
        self.layers["geometry"].data["selection"] = sorted(selection)

    def set_problems(self, problems) -> None:
        before = self._legend_signature()
        layer = self.layers["problems"]
        xy = np.array([[p.x, p.y] for p in problems], dtype=np.float64).reshape(-1, 2)
        self.problem_item.setData(pos=xy)
        self.problem_item.setToolTip("\n".join(p.message for p in problems[:20]))
        for label in self._problem_labels:
            self.view_box.removeItem(label)
        self._problem_labels = []
        for p in problems[:12]:
            label = pg.TextItem(SHORT_PROBLEM.get(p.kind) or _shorten(p.message),
                                color="#9d0208", anchor=(0, 0),
                                fill=pg.mkBrush(255, 255, 255, 210), border=pg.mkPen("#d00000"))
            label.setPos(p.x, p.y)
            label.setZValue(Z["problems"] + 1)
            label.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
            label.setVisible(layer.visible)
            self.view_box.addItem(label, ignoreBounds=True)
            self._problem_labels.append(label)
        layer.data = {"locations": xy, "kinds": [p.kind for p in problems],
                      "messages": [p.message for p in problems]} if problems else {}
        self._legend_may_change(before)


    # -- mesh -------------------------------------------------------------------------------
    def settle(self) -> None:
        """Wait for the pictures of a new view being drawn in workers (RasterItem.settle):
        before a step patches in place the arrays they read."""
        for item in (self.region_item_raster, self.quality_item, self.small_item,
                     self.mesh_item):
            item.settle()

    def draw_exactly(self) -> None:
        """The raster layers' next paint draws their pictures at the view shown (a
        screenshot of the window follows; RasterItem.draw_exactly)."""
        for item in (self.region_item_raster, self.quality_item, self.small_item,
                     self.mesh_item):
            item.draw_exactly()

    def hide_mesh(self) -> None:
        """Empty the mesh layers now: the mesh they show is not the current one any more,
        and the next (being prepared off the GUI thread, app.prepare) comes with set_mesh.
        Their legends stay meanwhile: the next mesh's are mostly the same, and the layers
        panel is then not rebuilt twice (tens of milliseconds each)."""
        self._awaiting = True
        self.mesh_data = None
        self._stale = set()
        for key in MESH_LAYERS:
            self._clear(key)
        self.changed.emit()

    def set_mesh(self, data, state=None) -> None:
        """Draw a mesh's layers from its MeshData (None clears them). Layers that are
        switched off are only marked stale: they are built when switched on."""
        legend_before = self._legend_signature()
        self._awaiting = False
        if data is not None and data.n_triangles == 0:
            data = None
        prior = self.mesh_data
        derived = getattr(data, "changed_from", None)
        if data is not None and prior is not None and derived is not None and (
                derived[0]() is prior):
            # (The values kept per triangle are patched in place below.)
            self.settle()
            # A step (or its undo) from what is shown: the dense layers redraw the area it
            # changed only (see _show_raster).
            changed = derived[1]
            # (What the changed slots covered before: after_change read it from the prior
            # snapshot before taking its arrays over.)
            area = _union(data.triangle_bounds(changed), derived[2])
            self._change = (prior, changed, area)
        self.mesh_data = data
        self._state = state
        self._stale = set(MESH_LAYERS) if data is not None else set()
        # The mesh's bounds hold whatever its layers and the step marks draw (circumcentres
        # aside): within them a change repaints only itself.
        frame = data.bounds if data is not None else None
        for key in (*MESH_LAYERS, "step"):
            for item in self.layers[key].items:
                if isinstance(item, (PathItem, MarkerItem)):
                    item.set_frame(frame)
        for key in MESH_LAYERS:
            if data is None:
                self._clear(key)
            elif self.layers[key].visible:
                self._draw(key)
            else:
                self.layers[key].data = {}
        self._change = None
        if data is not None:
            self._update_legends(data, state)
        else:
            self.layers["fill-region"].legend = []
        self.changed.emit()
        self._legend_may_change(legend_before)

    def _legend_signature(self):
        return tuple((key, self.has_content(key),
                      tuple((e.label, e.color, e.style) for e in layer.legend))
                     for key, layer in self.layers.items())

    def has_content(self, key: str) -> bool:
        """Whether the layer has something to show (the panel lists legends only then)."""
        if key in MESH_LAYERS:
            return self.mesh_data is not None or self._awaiting
        if key == "geometry":
            return self._state is not None and not self._state.is_empty
        return bool(self.layers[key].data)

    def _legend_may_change(self, before) -> None:
        if self._legend_signature() != before:
            self.legendChanged.emit()

    def _update_legends(self, data, state) -> None:
        names = {}
        if state is not None:
            for i, rid in enumerate(state.region_ids):
                names[int(rid)] = state.region_names[i] if i < len(state.region_names) else ""
        self.layers["fill-region"].legend = [
            LegendEntry(f"region {int(r)}" + (f" {names[int(r)]}" if names.get(int(r)) else ""),
                        self._region_color(int(r)), "fill") for r in data.region_ids]
        self.layers["small-angles"].legend[0].label = (
            f"min angle < {data.angle_threshold:g}\N{DEGREE SIGN}")
        first = int(data.region_ids[0]) if len(data.region_ids) else 0
        self.layers["cv-cursor"].legend[0].color = part_shade(self._region_color(first))

    @staticmethod
    def _region_label(region_id: int, names: dict) -> str:
        name = names.get(region_id)
        return f"{region_id}" + (f" {name}" if name else "")

    def _region_names(self) -> dict:
        state = self._state
        if state is None:
            return {}
        return {int(rid): (state.region_names[i] if i < len(state.region_names) else "")
                for i, rid in enumerate(state.region_ids)}

    def _region_color(self, region_id: int) -> str:
        state = self._state
        return state.color_for_region_id(region_id) if state is not None else "#8ecae6"

    def _clear(self, key: str) -> None:
        layer = self.layers[key]
        for item in layer.items:
            if isinstance(item, (PathItem, RasterItem)):
                item.clear()
            elif isinstance(item, pg.TextItem):
                item.setText("")
            else:
                item.setData(pos=np.zeros((0, 2)))
        layer.data = {}

    def _draw(self, key: str) -> None:
        """Build one mesh layer's items from the current MeshData (its spec's drawer)."""
        self._stale.discard(key)
        data = self.mesh_data
        if data is None:
            self._clear(key)
            return
        SPECS[key].draw(self, data, self.layers[key])

    # -- the mesh layers' drawers: (stack, MeshData, Layer) -----------------------------------
    def _draw_fill_quality(self, data, layer) -> None:
        bins = self._quality_bins(data)
        self._show_raster(self.quality_item, data, *_raster_source("fill-quality", data, bins))
        layer.data = {"bins": bins}

    def _draw_small_angles(self, data, layer) -> None:
        small = data.small_angle_mask
        self._show_raster(self.small_item, data, *_raster_source("small-angles", data))
        layer.data = {"triangles": np.flatnonzero(small), "threshold": data.angle_threshold}

    def _draw_boundary_obtuse(self, data, layer) -> None:
        self.b_obtuse_item.set_triangle_set(data, data.boundary_obtuse_mask)
        layer.data = {"triangles": np.flatnonzero(data.boundary_obtuse_mask)}

    def _draw_interface_obtuse(self, data, layer) -> None:
        self.i_obtuse_item.set_triangle_set(data, data.interface_obtuse_mask)
        layer.data = {"triangles": np.flatnonzero(data.interface_obtuse_mask)}

    def _draw_mesh(self, data, layer) -> None:
        self._show_raster(self.mesh_item, data, *_raster_source("mesh", data))
        layer.data = LazyData({"n_triangles": data.n_triangles}, edges=lambda: data.edges)

    def _draw_constrained(self, data, layer) -> None:
        edges, kinds = data.constrained
        for kind, item in self.constrained_items.items():
            item.set_segments(data.points[_canonical_edges(edges[kinds == kind],
                                                           data.n_vertices)])
        layer.data = {"edges": edges, "kinds": kinds}

    def _draw_boundary_centres(self, data, layer) -> None:
        bc = data.boundary_centres
        for cls, item in self.centre_items.items():
            item.setData(pos=bc.centres[bc.classes == cls])
        layer.data = {"triangles": bc.triangles, "centres": bc.centres, "classes": bc.classes}

    def _draw_all_centres(self, data, layer) -> None:
        centres = data.centres
        self.all_centres_item.setData(pos=centres[np.isfinite(centres).all(axis=1)])
        layer.data = {"centres": centres}

    def _draw_voronoi(self, data, layer) -> None:
        self.voronoi_item.set_segments(data.voronoi_edges)
        layer.data = {"edges": data.voronoi_edges}

    def _draw_control_volumes(self, data, layer) -> None:
        try:
            (self._draw_all_boxes if layer.key == "cv-all" else self._draw_cursor_box)(data)
        except Exception as error:  # noqa: BLE001 - reported; the other layers still draw
            self._clear(layer.key)
            self.message.emit(f"Cannot draw the control volumes: {error}")

    # -- control volumes ----------------------------------------------------------------------
    def hover(self, x: float, y: float) -> None:
        """The cursor is at (x, y): show the box of the vertex nearest it (when that layer is
        on; otherwise it is redrawn from the last position when switched on)."""
        self._cursor = (float(x), float(y))
        data = self.mesh_data
        if data is None:
            return
        if not self.layers["cv-cursor"].visible:
            self._stale.add("cv-cursor")
            return
        if data.nearest_vertex(*self._cursor) != self.layers["cv-cursor"].data.get("vertex"):
            self._draw("cv-cursor")

    def _draw_all_boxes(self, data) -> None:
        """Every box edge as one path of segments: corner k of triangle t gives the segment
        from the midpoint of its edge k to t's circumcentre, so each triangle edge has one
        per side. Negative parts are filled on top, cross-hatched, and the mesh edges whose
        Voronoi face is negative within a region (a negative coupling) drawn thick."""
        quads, _, _ = data.all_corner_quads
        segments = quads[:, 1:3]
        finite = np.isfinite(segments).all(axis=(1, 2))
        self.cv_all_item.set_segments(segments[finite])
        _, negative = quad_half_areas(quads)
        negative_halves = quad_half_triangles(quads, negative)
        self.cv_all_negative_item.set_triangles(negative_halves)
        cv = data.control_volumes
        negative_faces = cv.edges[cv.negative_face_mask(NEGATIVE_RTOL)]
        self.cv_negative_face_item.set_segments(data.points[negative_faces])
        self.layers["cv-all"].data = {"segments": segments[finite],
                                      "negative_halves": negative_halves,
                                      "negative_faces": negative_faces}

    def _kept_item(self, items: dict[int, PathItem], region_id: int,
                   layer: str) -> tuple[PathItem, bool]:
        """The path item kept in ``items`` for a region, and whether it was just made (at
        ``layer``'s depth): items are reused across meshes."""
        item = items.get(region_id)
        if item is not None:
            return item, False
        item = PathItem()
        item.setZValue(Z[layer])
        self.view_box.addItem(item, ignoreBounds=True)
        items[region_id] = item
        return item, True

    def _cv_part_item(self, region_id: int) -> PathItem:
        item, made = self._kept_item(self._cv_part_items, region_id, "cv-cursor")
        if made:
            self.layers["cv-cursor"].items.insert(0, item)
        item.setBrush(QtGui.QBrush(with_alpha(part_shade(self._region_color(region_id)), 170)))
        item.setVisible(self.layers["cv-cursor"].visible)
        return item

    def _draw_cursor_box(self, data) -> None:
        """The box of the vertex nearest the cursor: its positive halves filled per region,
        its negative halves cross-hatched, its outline (box edges, and the pieces of rim and
        interface edges that close it), and a readout of its volume per region."""
        layer = self.layers["cv-cursor"]
        v = data.nearest_vertex(*self._cursor) if self._cursor is not None else -1
        quads, _, regions = data.corner_quads([v]) if v >= 0 else (
            np.zeros((0, 4, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
        if not len(quads):
            self._clear("cv-cursor")
            return
        area, negative = quad_half_areas(quads)
        positive = np.isfinite(area) & ~negative
        shown = set()
        for region_id in np.unique(regions):
            rid = int(region_id)
            self._cv_part_item(rid).set_triangles(
                quad_half_triangles(quads, positive & (regions == region_id)[:, None]))
            shown.add(rid)
        for rid, item in self._cv_part_items.items():
            if rid not in shown:
                item.clear()
        negative_halves = quad_half_triangles(quads, negative)
        self.cv_negative_item.set_triangles(negative_halves)
        edges = np.concatenate([quads[:, 1:3], quads[:, 2:4], box_rim_spokes(quads, regions)])
        self.cv_outline_item.set_segments(edges[np.isfinite(edges).all(axis=(1, 2))])
        self.cv_vertex_item.setData(pos=data.points[[v]])
        cv = data.control_volumes
        columns = np.searchsorted(cv.region_ids, np.unique(regions))
        by_region = {int(cv.region_ids[c]): float(cv.volume_by_region[v, c]) for c in columns}
        negative_area = float(area[negative].sum())
        text = self._readout(v, data.points[v], float(cv.volume[v]), by_region, negative_area)
        self.cv_readout.setText(text)
        self.cv_readout.setPos(*self._readout_anchor(quads))
        layer.data = {"vertex": v, "quads": quads, "regions": regions,
                      "volume": float(cv.volume[v]), "volume_by_region": by_region,
                      "negative_halves": negative_halves, "negative_area": negative_area,
                      "outline": edges, "readout": text}

    def _readout(self, v: int, xy, volume: float, by_region: dict,
                 negative_area: float) -> str:
        names = self._region_names()
        lines = [f"vertex {v} ({xy[0]:.5g}, {xy[1]:.5g})", f"box {volume:.6g}"]
        if len(by_region) > 1:
            lines += [f"  region {self._region_label(rid, names)}: {part:.6g}"
                      for rid, part in by_region.items()]
        elif by_region:
            lines[-1] += f" (region {self._region_label(next(iter(by_region)), names)})"
        if negative_area < 0:
            lines.append(f"  (includes negative parts {negative_area:.3g})")
        return "\n".join(lines)

    @staticmethod
    def _readout_anchor(quads: np.ndarray) -> tuple[float, float]:
        """Above the right of the box: its corner, ignoring circumcentres far out (those of
        slivers) past twice the reach of its edge midpoints."""
        v = quads[0, 0]
        mids = np.concatenate([quads[:, 1], quads[:, 3]])
        reach = 2 * float(np.abs(mids - v).max())
        pts = quads.reshape(-1, 2)
        pts = np.clip(pts[np.isfinite(pts).all(axis=1)], v - reach, v + reach)
        return float(pts[:, 0].max()), float(pts[:, 1].max())

    def _draw_regions(self, data, layer) -> None:
        """A fill per material id, in its colour."""
        ids = data.region_ids
        colours = [self._region_color(int(r)) for r in ids]
        index = self._region_index(data)
        self._show_raster(self.region_item_raster, data,
                          *_raster_source("fill-region", data, index, colours))
        layer.data = {"region_ids": ids, "regions": data.regions}

    # -- rasterised layers --------------------------------------------------------------------
    def _show_raster(self, item: RasterItem, data, render, vector) -> None:
        """Hand a raster item its new content: only the area the current change touched
        when the item shows the mesh that change started from, all of it otherwise."""
        change = self._change
        if change is not None and getattr(item, "drawn_for", None) is change[0]:
            item.invalidate(render, vector, change[2])
        else:
            item.set_source(render, vector, _bounds(data))
        item.drawn_for = data
        item.triangles = data.n_triangles

    def _per_triangle(self, name: str, data, compute):
        """A per-triangle array of ``data`` kept by the stack: after a change only the
        changed rows are computed (``compute(data, rows)``), from the previous one's."""
        kept = self._kept.get(name)
        change = self._change
        if kept is not None and kept[0] is data:
            return kept[1]
        if change is not None and kept is not None and kept[0] is change[0]:
            # In place: the array kept was the previous snapshot's (no one else reads it).
            values = reuse_rows(self._buffers, name, kept[1], data.n_triangles)
            rows = change[1][(change[1] >= 0) & (change[1] < data.n_triangles)]
            values[rows] = compute(data, rows)
        else:
            values = compute(data, slice(None))
        self._kept[name] = (data, values)
        return values

    def _region_index(self, data) -> np.ndarray:
        """(n_triangles,) int32: each triangle's region's place in data.region_ids."""
        return self._per_triangle("region-index", data, _region_index_rows)

    def _quality_bins(self, data) -> np.ndarray:
        return self._per_triangle("quality-bins", data, _quality_bins_rows)

    # -- a new mesh prepared off the GUI thread (app.prepare) ---------------------------------
    def preparation_tasks(self, data, state, min_angle: float) -> tuple[dict, dict]:
        """(display, statistics): the tasks (name: callable) that compute, off the GUI
        thread, what the visible mesh layers of ``data`` need (its cached arrays, the
        per-triangle values kept here, the pictures of the raster layers at the view as it
        is now), and what the statistics need (the angles, the stage row at ``min_angle``:
        of the copy of ``data`` they are given, app.prepare). The display's read ``data``
        only; install_prepared hands the layers their results."""
        visible = {key for key in MESH_LAYERS if self.layers[key].visible}
        views = {}
        self.view_box.prepareForPaint()
        for key, item in (("fill-region", self.region_item_raster),
                          ("fill-quality", self.quality_item),
                          ("small-angles", self.small_item), ("mesh", self.mesh_item)):
            view = item.view_key() if key in visible else None
            if view is not None:
                views[key] = view
        colour_of = state.color_for_region_id if state is not None else (
            lambda _rid: "#8ecae6")

        def picture(key, values=None, colours=None):
            if key not in views:
                return None
            render, _ = _raster_source(key, data, values, colours)
            return _render_whole(render, views[key])

        def mesh():
            return {"image": picture("mesh")}

        def flags():
            data.compute("small_angle_mask", "_obtuse_opposite", "boundary_obtuse_mask",
                         "interface_obtuse_mask")
            return {"image": picture("small-angles")}

        def regions():
            data.compute("region_ids")
            index = _region_index_rows(data, slice(None))
            colours = [colour_of(int(r)) for r in data.region_ids]
            return {"index": index, "colours": colours,
                    "image": picture("fill-region", index, colours)}

        def quality():
            data.compute("_extremes", "min_angles")
            bins = _quality_bins_rows(data, slice(None))
            return {"bins": bins, "image": picture("fill-quality", bins)}

        needs = {"constrained": ("_marked_rows", "constrained"),
                 "boundary-centres": ("_marked_rows", "_triangles32", "_rim", "boundary_centres"),
                 "all-centres": ("centres",), "voronoi": ("centres", "voronoi_edges"),
                 "cv-all": ("all_corner_quads", "control_volumes"),
                 "cv-cursor": ("_vertices_in_triangles", "control_volumes")}

        def arrays(keys):
            def compute():
                data.compute("bounds", *(name for key in keys for name in needs[key]))
                return {}
            return compute

        display = {"mesh": mesh}
        if visible & {"small-angles", "boundary-obtuse", "interface-obtuse"}:
            display["flags"] = flags
        if "fill-region" in visible:
            display["regions"] = regions
        if "fill-quality" in visible:
            display["quality"] = quality
        for key in ("constrained", "boundary-centres"):
            if key in visible:
                display[key] = arrays([key])
        rest = [key for key in ("all-centres", "voronoi", "cv-all", "cv-cursor")
                if key in visible]
        if rest:
            display["others"] = arrays(rest)

        def angles(source):
            # ``source``: a private copy of the snapshot (MeshData.statistics_copy), which a
            # step may be patching meanwhile (app.prepare).
            from .panels.statistics import histogram_counts

            source.compute("_extremes", "min_angles", "max_angles", "small_angle_mask",
                           "_obtuse_opposite", "boundary_obtuse_mask", "interface_obtuse_mask")
            return {"row": source.stage_row(min_angle), "source": source,
                    "min_angle": min_angle,
                    "counts": histogram_counts(source.min_angles, source.max_angles)}

        return display, {"angles": angles}

    def install_prepared(self, data, state, results: dict) -> None:
        """Show ``data`` (as set_mesh) with what preparation_tasks computed: the arrays are
        cached in ``data`` already, the per-triangle values are kept, and each raster layer
        is offered its picture (used by its next paint if the view is still the one it was
        drawn at)."""
        regions = results.get("regions")
        if regions is not None:
            self._kept["region-index"] = (data, regions["index"])
        quality = results.get("quality")
        if quality is not None:
            self._kept["quality-bins"] = (data, quality["bins"])
        self.set_mesh(data, state)
        if self.mesh_data is not data:
            return
        offers = [(self.mesh_item, results.get("mesh")),
                  (self.small_item, results.get("flags")), (self.quality_item, quality)]
        if regions is not None and regions["colours"] == [
                self._region_color(int(r)) for r in data.region_ids]:
            offers.append((self.region_item_raster, regions))
        for item, result in offers:
            if result is not None and result.get("image") is not None:
                item.offer(*result["image"])

    def show_layer(self, key: str, visible: bool) -> None:
        """Switch a layer, building it first when it becomes visible and is stale."""
        self.set_visible(key, visible)

    # -- refinement step ----------------------------------------------------------------------
    def set_step(self, event, points=None, triangles=None) -> None:
        """Mark what the next refinement step does (a Refiner.peek() record) on the mesh it
        was planned on (points (n, 2), triangles (m, 3)); None clears.

        ``layer.data`` keeps the record and what was drawn from it: ``lepp`` (triangle ids, in
        path order), ``lepp_corners`` (k, 3, 2), ``terminal_xy`` and ``split_xy`` (2, 2),
        ``point`` (x, y).
        """
        layer = self.layers["step"]
        before = self._legend_signature()
        if not event or points is None or triangles is None:
            for item in (self.step_target_item, self.step_lepp_item, self.step_path_item,
                         self.step_edge_item, self.step_split_item):
                item.clear()
            self.step_point_item.setData(pos=np.zeros((0, 2)))
            layer.data = {}
            self._legend_may_change(before)
            return
        n_t = len(triangles)
        lepp = [int(t) for t in (event.get("lepp") or []) if 0 <= t < n_t]
        corners = points[triangles[lepp]] if lepp else np.zeros((0, 3, 2))
        self.step_lepp_item.set_triangles(corners)
        target = event.get("target")
        has_target = target is not None and 0 <= target < n_t
        self.step_target_item.set_triangles(points[triangles[[target]]] if has_target
                                            else np.zeros((0, 3, 2)))
        # The path's direction: a dashed line through the centroids, target to terminal.
        self.step_path_item.set_polyline(corners.mean(axis=1) if len(lepp) > 1
                                         else np.zeros((0, 2)))
        terminal = event.get("terminal_edge")
        terminal_xy = points[list(terminal)] if terminal is not None else np.zeros((0, 2))
        self.step_edge_item.set_segments(terminal_xy)
        split = event.get("split_edge")
        other = split is not None and terminal is not None and set(split) != set(terminal)
        split_xy = points[list(split)] if other else np.zeros((0, 2))
        self.step_split_item.set_segments(split_xy)
        point = event.get("point")
        xy = np.array([point], float) if point is not None else np.zeros((0, 2))
        self.step_point_item.setData(pos=xy)
        layer.data = {**event, "lepp": lepp, "lepp_corners": corners,
                      "terminal_xy": terminal_xy, "split_xy": split_xy,
                      "point": tuple(xy[0]) if len(xy) else None}
        self._legend_may_change(before)


class LazyData(dict):
    """A layer's ``data`` whose costly entries (``name=callable``) are computed when first
    read: the mesh layer's edge list, which a raster redraw does not need."""

    def __init__(self, values, **lazy):
        super().__init__(values)
        self._lazy = lazy

    def __missing__(self, key):
        if key not in self._lazy:
            raise KeyError(key)
        value = self[key] = self._lazy.pop(key)()
        return value


def _canonical_edges(edges: np.ndarray, n_vertices: int) -> np.ndarray:
    """Edges (k, 2) each from its lower vertex id, in the order of their ends: the same set
    of edges always gives the same array (and a dash pattern the same direction), however
    the triangles that list them were renumbered by a step (then the path is unchanged and
    nothing is repainted)."""
    edges = np.sort(edges, axis=1)
    return edges[np.argsort(edges[:, 0].astype(np.int64) * n_vertices + edges[:, 1],
                            kind="stable")]


def _bounds(data) -> tuple[float, float, float, float] | None:
    if data is None or not data.n_triangles:
        return None
    return data.bounds


def _union(a, b):
    if a is None or b is None:
        return a if b is None else b
    return min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])


_NO_MASK = np.zeros(0, np.bool_)


class _DeviceView(threading.local):
    """The vertices' device coordinates and, for a clipped redraw, the triangles that touch
    the clip, kept for the last (mesh, view, clip): the raster layers redrawing one change
    share them (one pass over the mesh per change, not one per layer). One per thread
    (app.prepare draws pictures in worker threads)."""

    key = None
    value = None

    def of(self, data, image, sx, sy, ox, oy, x0, y0, x1, y1):
        """(xs, ys, ids): ids None when the clip is the whole image (every triangle)."""
        key = (sx, sy, ox, oy, x0, y0, x1, y1, image.shape[:2])
        if self.key is not None and self.key[0] is data and self.key[1] == key:
            return self.value
        xs, ys = raster.device_coordinates(data.points, sx, sy, ox, oy)
        whole = x0 <= 0 and y0 <= 0 and x1 >= image.shape[1] and y1 >= image.shape[0]
        ids = None if whole else raster.triangles_touching(xs, ys, data.triangles, x0, y0,
                                                           x1, y1)
        self.key, self.value = (data, key), (xs, ys, ids)
        return self.value


_device_view = _DeviceView()


QUALITY_EDGES = [b for b, _ in QUALITY_BINS[:-1]]


def _region_index_rows(data, rows) -> np.ndarray:
    return np.searchsorted(data.region_ids, data.regions[rows]).astype(np.int32)


def _quality_bins_rows(data, rows) -> np.ndarray:
    return np.digitize(data.min_angles[rows], QUALITY_EDGES).astype(np.int32)


# The pictures of the raster layers (see RasterItem): (render, vector) of a MeshData, with the
# layer's per-triangle ``values`` and ``colours`` where it has them. One function per layer
# for the GUI thread's draw and app.prepare's, so that a picture made off the thread is the
# one the item would draw (each is its layer's spec's raster_source).
def _region_fill_source(data, values, colours):
    """``values`` the region index, ``colours`` a colour per region id."""
    palette = (np.stack([raster.premultiplied(c, REGION_ALPHA) for c in colours])
               if len(colours) else np.zeros((0, 4), np.uint8))
    return (_fill_render(data, values, palette),
            _sets_vector(data, [values == i for i in range(len(colours))],
                         [with_alpha(c, REGION_ALPHA) for c in colours]))


def _quality_fill_source(data, values, colours=None):
    """``values`` the quality bins."""
    palette = np.stack([raster.premultiplied(c, QUALITY_ALPHA) for _, c in QUALITY_BINS])
    shades = [with_alpha(c, QUALITY_ALPHA) for _, c in QUALITY_BINS]
    return (_fill_render(data, values, palette),
            _sets_vector(data, [values == i for i in range(len(shades))], shades))


def _small_angles_source(data, values=None, colours=None):
    small = data.small_angle_mask
    index = small.astype(np.int32) - 1
    return (_fill_render(data, index, SMALL_FILL[None, :], small, SMALL_PEN),
            _sets_vector(data, [small], [with_alpha(*SMALL_COLOURS[0])],
                         pen(with_alpha(*SMALL_COLOURS[1]), 1.0)))


def _mesh_edges_source(data, values=None, colours=None):
    return _edges_render(data), _edges_vector(data)


def _raster_source(key: str, data, values=None, colours=None):
    """(render, vector) of the raster layer ``key`` (its spec's raster_source)."""
    return SPECS[key].raster_source(data, values, colours)


def _render_whole(render, view) -> tuple:
    """(view, image, what render returned): the whole picture at ``view`` (RasterItem's
    view_key), as RasterItem.paint draws it."""
    sx, sy, ox, oy, width, height = view
    image = np.zeros((height, width, 4), np.uint8)
    drawn = render(image, sx, sy, ox, oy, 0, 0, width, height)
    return view, image, drawn


def _fill_render(data, index, palette, rim_mask=None, rim_colour=None):
    """A RasterItem render: triangle t filled with palette[index[t]] (none where negative),
    then, with ``rim_mask``, the outline of that set of triangles in ``rim_colour``."""
    triangles, twins = data.triangles, data.twins
    index = np.ascontiguousarray(index)
    palette = np.ascontiguousarray(palette, np.uint8)

    def render(image, sx, sy, ox, oy, x0, y0, x1, y1):
        xs, ys, ids = _device_view.of(data, image, sx, sy, ox, oy, x0, y0, x1, y1)
        if ids is None:
            count = raster.fill_triangles(image, xs, ys, triangles, index, palette, x0, y0,
                                          x1, y1)
        else:
            count = raster.fill_triangles(image, xs, ys, triangles[ids], index[ids], palette,
                                          x0, y0, x1, y1)
        if rim_mask is not None:
            if ids is None:
                raster.draw_edges(image, xs, ys, triangles, twins, rim_mask, True, rim_colour,
                                  x0, y0, x1, y1)
            else:
                raster.draw_edges_of(image, xs, ys, triangles, twins, ids, rim_mask, True,
                                     rim_colour, x0, y0, x1, y1)
        return count

    return render


def _edges_render(data):
    """A RasterItem render of every mesh edge, once."""
    triangles, twins = data.triangles, data.twins
    colour = raster.premultiplied(*MESH_COLOUR)

    def render(image, sx, sy, ox, oy, x0, y0, x1, y1):
        xs, ys, ids = _device_view.of(data, image, sx, sy, ox, oy, x0, y0, x1, y1)
        if ids is None:
            return raster.draw_edges(image, xs, ys, triangles, twins, _NO_MASK, False, colour,
                                     x0, y0, x1, y1)
        return raster.draw_edges_of(image, xs, ys, triangles, twins, ids, _NO_MASK, False,
                                    colour, x0, y0, x1, y1)

    return render


def _sets_vector(data, masks, colours, outline=None):
    """The vector drawing of filled sets of triangles (for SVG export): each mask's rim
    loops, filled with its colour, stroked with ``outline`` when given."""

    def vector(painter):
        painter.save()
        painter.setPen(outline if outline is not None
                       else QtGui.QPen(QtCore.Qt.PenStyle.NoPen))
        for mask, colour in zip(masks, colours, strict=True):
            if np.any(mask):
                painter.setBrush(QtGui.QBrush(colour))
                painter.drawPath(paths.outline_path(data.points, data.triangles,
                                                    data.neighbors, mask))
        painter.restore()

    return vector


def _edges_vector(data):
    def vector(painter):
        painter.save()
        painter.setPen(pen(with_alpha(*MESH_COLOUR), 1.0))
        painter.setBrush(QtGui.QBrush(QtCore.Qt.BrushStyle.NoBrush))
        painter.drawPath(paths.segments_path(data.points[data.edges]))
        painter.restore()

    return vector


@dataclass(frozen=True)
class LayerSpec:
    """One layer, declared: its key and title, its depth (``z``), whether it is shown at
    first, its place in the layers panel, its builder (``build(stack)`` -> (legend, items);
    it keeps the items on the stack), and for a layer drawn from the mesh its drawer
    (``draw(stack, data, layer)``, from a MeshData); the geometry, the problems and the step
    are fed by set_geometry, set_problems and set_step. ``labels``: the stack's attribute
    holding text items that are shown and hidden with the layer; ``raster_source(data,
    values, colours)``: a rasterised layer's picture, (render, vector)."""

    key: str
    title: str
    z: float
    visible: bool
    panel_order: int
    build: Callable
    draw: Callable | None = None
    labels: str | None = None
    raster_source: Callable | None = None


# In drawing order (the stack's order); panel_order: what tells about the refinement first,
# the next step, then the highlights.
LAYERS = (
    LayerSpec("fill-region", "Fill by region", -30, True, 7, LayerStack._build_fill_region,
              LayerStack._draw_regions, raster_source=_region_fill_source),
    LayerSpec("fill-quality", "Fill by quality (min angle)", -29, False, 8,
              LayerStack._build_fill_quality, LayerStack._draw_fill_quality,
              raster_source=_quality_fill_source),
    LayerSpec("small-angles", "Angles below threshold", -20, True, 1,
              LayerStack._build_small_angles, LayerStack._draw_small_angles,
              raster_source=_small_angles_source),
    LayerSpec("boundary-obtuse", "Boundary-obtuse triangles", -19, True, 2,
              LayerStack._build_boundary_obtuse, LayerStack._draw_boundary_obtuse),
    LayerSpec("interface-obtuse", "Interface-obtuse triangles", -18, True, 3,
              LayerStack._build_interface_obtuse, LayerStack._draw_interface_obtuse),
    LayerSpec("mesh", "Mesh edges", -10, True, 5, LayerStack._build_mesh,
              LayerStack._draw_mesh, raster_source=_mesh_edges_source),
    LayerSpec("voronoi", "Voronoi diagram", -5, False, 10, LayerStack._build_voronoi,
              LayerStack._draw_voronoi),
    LayerSpec("cv-all", "Control volumes (all boxes)", -4, False, 12,
              LayerStack._build_cv_all, LayerStack._draw_control_volumes),
    LayerSpec("cv-cursor", "Control volume under the cursor", -3, False, 11,
              LayerStack._build_cv_cursor, LayerStack._draw_control_volumes),
    LayerSpec("constrained", "Constrained edges", 0, True, 6, LayerStack._build_constrained,
              LayerStack._draw_constrained),
    LayerSpec("geometry", "Input geometry", 10, True, 13, LayerStack._build_geometry,
              labels="_labels"),
    LayerSpec("all-centres", "All circumcentres", 20, False, 9,
              LayerStack._build_all_centres, LayerStack._draw_all_centres),
    LayerSpec("boundary-centres", "Voronoi points of boundary triangles", 21, True, 4,
              LayerStack._build_boundary_centres, LayerStack._draw_boundary_centres),
    LayerSpec("step", "Next refinement step", 30, True, 0, LayerStack._build_step),
    LayerSpec("problems", "Geometry problems", 40, True, 14, LayerStack._build_problems,
              labels="_problem_labels"),
)
SPECS = {spec.key: spec for spec in LAYERS}
Z = {spec.key: spec.z for spec in LAYERS}
# The layers drawn from the mesh (built when shown, marked stale when hidden).
MESH_LAYERS = tuple(spec.key for spec in LAYERS if spec.draw is not None)
