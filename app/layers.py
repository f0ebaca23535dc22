"""The canvas's layers: geometry, mesh, highlights, Voronoi points, problems, step marks.

Each layer is a few graphics items fed in bulk from numpy arrays: all edges of one colour are
one ``QPainterPath`` built by ``pg.arrayToQPath(..., connect='pairs')``, all filled triangles
of one colour one path of closed triangles, all markers of one class one scatter item. Nothing
loops over triangles in Python. Each layer remembers the arrays it last drew (``layer.data``)
so tests can assert on what is shown.
"""

from __future__ import annotations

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

# Canvas labels stay short; the full message is in the status bar and the marker's tooltip.
SHORT_PROBLEM = {"crossing-segments": "segments cross", "overlapping-segments": "segments overlap",
                 "vertex-on-segment": "vertex on a segment", "duplicate-vertex": "duplicate vertex",
                 "unclosed-boundary": "boundary not closed", "dangling-end": "dangling end",
                 "zero-length-segment": "zero-length segment"}


def _shorten(text: str, n: int = 40) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


Z = {"fill-region": -30, "fill-quality": -29, "small-angles": -20, "boundary-obtuse": -19,
     "interface-obtuse": -18, "mesh": -10, "voronoi": -5, "constrained": 0, "geometry": 10,
     "all-centres": 20, "boundary-centres": 21, "step": 30, "problems": 40}


@dataclass
class LegendEntry:
    label: str
    color: str
    style: str = "line"  # "line", "dash", "fill", "point"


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


class PathItem(QtWidgets.QGraphicsPathItem):
    """A path item that skips Qt's per-item shape computation (no hit tests on layers)."""

    def __init__(self, pen_=None, brush=None):
        super().__init__()
        self.setPen(pen_ if pen_ is not None else QtGui.QPen(QtCore.Qt.PenStyle.NoPen))
        self.setBrush(brush if brush is not None else QtGui.QBrush(QtCore.Qt.BrushStyle.NoBrush))
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
        self.setAcceptHoverEvents(False)

    def set_segments(self, xy: np.ndarray) -> None:
        """xy (n, 2, 2): segment ends."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not len(xy):
            self.setPath(QtGui.QPainterPath())
            return
        self.setPath(pg.arrayToQPath(xy[:, 0], xy[:, 1], connect="pairs"))

    def set_triangles(self, corners: np.ndarray) -> None:
        """corners (n, 3, 2): triangles, each a closed subpath (filled by the brush)."""
        corners = np.asarray(corners, dtype=np.float64).reshape(-1, 3, 2)
        if not len(corners):
            self.setPath(QtGui.QPainterPath())
            return
        closed = np.concatenate([corners, corners[:, :1]], axis=1).reshape(-1, 2)
        connect = np.tile(np.array([1, 1, 1, 0], dtype=bool), len(corners))
        self.setPath(pg.arrayToQPath(closed[:, 0], closed[:, 1], connect=connect))


class PassiveScatter(pg.ScatterPlotItem):
    """Markers that only show: pyqtgraph's scene would otherwise give them the clicks meant
    for the tools (it ignores acceptedMouseButtons)."""

    def mouseClickEvent(self, ev):
        ev.ignore()


def scatter(color, symbol="o", size=8, outline=None, width=1.0):
    item = PassiveScatter(symbol=symbol, size=size, brush=pg.mkBrush(color),
                              pen=pg.mkPen(outline, width=width) if outline else pg.mkPen(None),
                              pxMode=True)
    item.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)
    return item


class LayerStack(QtCore.QObject):
    """All layers of a canvas, in drawing order."""

    changed = QtCore.Signal()

    def __init__(self, view_box: pg.ViewBox, parent=None):
        super().__init__(parent)
        self.view_box = view_box
        self.layers: dict[str, Layer] = {}
        self._labels: list[pg.TextItem] = []
        self._problem_labels: list[pg.TextItem] = []
        self._build()

    # -- construction ---------------------------------------------------------------------
    def _add(self, key, title, visible, legend, items) -> Layer:
        layer = Layer(key, title, visible, legend, items)
        for item in items:
            item.setZValue(Z[key])
            self.view_box.addItem(item, ignoreBounds=True)
            item.setVisible(visible)
        self.layers[key] = layer
        return layer

    def _build(self) -> None:
        self.region_fill_items: list[PathItem] = []
        self._add("fill-region", "Fill by region", True, [], [])
        self.quality_items = [PathItem(brush=QtGui.QBrush(with_alpha(c, 200)))
                              for _, c in QUALITY_BINS]
        lows = [0] + [b for b, _ in QUALITY_BINS[:-1]]
        self._add("fill-quality", "Fill by quality (min angle)", False,
                  [LegendEntry(f"{lo:g}-{min(hi, 60):g}\N{DEGREE SIGN}", c, "fill")
                   for lo, (hi, c) in zip(lows, QUALITY_BINS, strict=True)],
                  self.quality_items)
        # Light, so the region colours still show through: in a Delaunay mesh most
        # triangles are below the threshold.
        self.small_item = PathItem(pen(with_alpha("#e85d04", 160), 1.0),
                                   QtGui.QBrush(with_alpha("#ffba08", 90)))
        self._add("small-angles", "Angles below threshold", True,
                  [LegendEntry("min angle < threshold", "#ffba08", "fill")], [self.small_item])
        self.b_obtuse_item = PathItem(pen("#9d0208", 2.0),
                                      QtGui.QBrush(with_alpha("#d00000", 150)))
        self._add("boundary-obtuse", "Boundary-obtuse triangles", True,
                  [LegendEntry("obtuse opposite a boundary edge", "#d00000", "fill")],
                  [self.b_obtuse_item])
        self.i_obtuse_item = PathItem(pen("#5a189a", 2.0),
                                      QtGui.QBrush(with_alpha("#9d4edd", 150)))
        self._add("interface-obtuse", "Interface-obtuse triangles", True,
                  [LegendEntry("obtuse opposite an interface edge", "#9d4edd", "fill")],
                  [self.i_obtuse_item])
        self.mesh_item = PathItem(pen(with_alpha("#495057", 200), 1.0))
        self._add("mesh", "Mesh edges", True, [LegendEntry("triangle edge", "#495057")],
                  [self.mesh_item])
        self.voronoi_item = PathItem(pen(with_alpha("#0077b6", 200), 1.0))
        self._add("voronoi", "Voronoi diagram", False,
                  [LegendEntry("Voronoi edge", "#0077b6")], [self.voronoi_item])
        self.constrained_items = {k: PathItem(pen(KIND_COLORS[k], 2.5, KIND_STYLES[k]))
                                  for k in KIND_COLORS}
        self._add("constrained", "Constrained edges", True,
                  [LegendEntry(KIND_LABELS[k], KIND_COLORS[k],
                               "dash" if k == INTERFACE else "line") for k in KIND_COLORS],
                  list(self.constrained_items.values()))
        self.segment_items = {k: PathItem(pen(KIND_COLORS[k], 2.5, KIND_STYLES[k]))
                              for k in KIND_COLORS}
        self.selected_segments_item = PathItem(pen(with_alpha("#ff9f1c", 220), 7.0))
        self.vertex_item = scatter("#212529", size=6)
        self.hole_item = scatter("#c1121f", symbol="x", size=13)
        self.region_item = scatter("#ffffff", size=13, outline="#212529", width=1.5)
        self.selected_points_item = scatter(with_alpha("#ff9f1c", 160), size=16,
                                            outline="#e36414", width=2)
        self._add("geometry", "Input geometry", True,
                  [LegendEntry("vertex", "#212529", "point"),
                   LegendEntry("hole seed (x)", "#c1121f", "point"),
                   LegendEntry("region seed", "#8ecae6", "point")],
                  [self.selected_segments_item, *self.segment_items.values(), self.vertex_item,
                   self.hole_item, self.region_item, self.selected_points_item])
        self.all_centres_item = scatter(with_alpha("#6c757d", 200), size=3)
        self._add("all-centres", "All circumcentres", False,
                  [LegendEntry("circumcentre", "#6c757d", "point")], [self.all_centres_item])
        self.centre_items = {c: scatter(CENTRE_COLORS[c], size=6, outline="#212529", width=0.5)
                             for c in CENTRE_COLORS}
        self._add("boundary-centres", "Voronoi points of boundary triangles", True,
                  [LegendEntry(CENTRE_LABELS[c], CENTRE_COLORS[c], "point")
                   for c in CENTRE_COLORS], list(self.centre_items.values()))
        self.step_target_item = PathItem(pen("#ff006e", 2.5),
                                         QtGui.QBrush(with_alpha("#ff006e", 90)))
        self.step_lepp_item = PathItem(pen("#fb5607", 2.0),
                                       QtGui.QBrush(with_alpha("#ffbe0b", 80)))
        self.step_edge_item = PathItem(pen("#3a0ca3", 4.0))
        self.step_point_item = scatter("#3a0ca3", symbol="star", size=16, outline="#ffffff")
        self._add("step", "Next refinement step", True,
                  [LegendEntry("target triangle", "#ff006e", "fill"),
                   LegendEntry("Lepp", "#ffbe0b", "fill"),
                   LegendEntry("terminal edge", "#3a0ca3"),
                   LegendEntry("point to insert", "#3a0ca3", "point")],
                  [self.step_lepp_item, self.step_target_item, self.step_edge_item,
                   self.step_point_item])
        self.problem_item = scatter(with_alpha("#ffffff", 0), size=22, outline="#d00000",
                                    width=3)
        self._add("problems", "Geometry problems", True,
                  [LegendEntry("problem (see message)", "#d00000", "point")],
                  [self.problem_item])

    def set_visible(self, key: str, visible: bool) -> None:
        layer = self.layers[key]
        layer.set_visible(visible)
        if key == "geometry":
            for label in self._labels:
                label.setVisible(visible)
        if key == "problems":
            for label in self._problem_labels:
                label.setVisible(visible)
        self.changed.emit()

    # -- geometry -------------------------------------------------------------------------
    def set_geometry(self, state, selection=()) -> None:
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
                      "messages": [p.message for p in problems]}

    # -- mesh -------------------------------------------------------------------------------
    def set_mesh(self, data, state=None) -> None:
        """Draw a mesh's layers from its MeshData (None clears them)."""
        mesh_layers = ("fill-region", "fill-quality", "small-angles", "boundary-obtuse",
                       "interface-obtuse", "mesh", "voronoi", "constrained", "all-centres",
                       "boundary-centres")
        if data is None or data.n_triangles == 0:
            for item in (*self.region_fill_items, *self.quality_items, self.small_item,
                         self.b_obtuse_item, self.i_obtuse_item, self.mesh_item,
                         self.voronoi_item, *self.constrained_items.values()):
                item.setPath(QtGui.QPainterPath())
            for item in (self.all_centres_item, *self.centre_items.values()):
                item.setData(pos=np.zeros((0, 2)))
            for key in mesh_layers:
                self.layers[key].data = {}
            self.mesh_data = None
            self.changed.emit()
            return
        self.mesh_data = data
        p, tri = data.points, data.triangles
        corners = p[tri]
        self._set_region_fill(data, corners, state)
        bins = np.digitize(data.min_angles, [b for b, _ in QUALITY_BINS[:-1]])
        for i, item in enumerate(self.quality_items):
            item.set_triangles(corners[bins == i])
        self.layers["fill-quality"].data = {"bins": bins}
        small = data.small_angle_mask
        self.small_item.set_triangles(corners[small])
        self.layers["small-angles"].data = {"triangles": np.flatnonzero(small),
                                            "threshold": data.angle_threshold}
        self.layers["small-angles"].legend[0].label = (
            f"min angle < {data.angle_threshold:g}\N{DEGREE SIGN}")
        b_obtuse, i_obtuse = data.boundary_obtuse_mask, data.interface_obtuse_mask
        self.b_obtuse_item.set_triangles(corners[b_obtuse])
        self.i_obtuse_item.set_triangles(corners[i_obtuse])
        self.layers["boundary-obtuse"].data = {"triangles": np.flatnonzero(b_obtuse)}
        self.layers["interface-obtuse"].data = {"triangles": np.flatnonzero(i_obtuse)}
        self.mesh_item.set_segments(p[data.edges])
        self.layers["mesh"].data = {"edges": data.edges, "n_triangles": data.n_triangles}
        edges, kinds = data.constrained
        for kind, item in self.constrained_items.items():
            item.set_segments(p[edges[kinds == kind]])
        self.layers["constrained"].data = {"edges": edges, "kinds": kinds}
        self._refresh_optional()
        self.changed.emit()

    def _set_region_fill(self, data, corners, state) -> None:
        for item in self.region_fill_items:
            self.view_box.removeItem(item)
        layer = self.layers["fill-region"]
        ids = np.unique(data.regions)
        items = []
        for region_id in ids:
            color = (state.color_for_region_id(int(region_id)) if state is not None
                     else "#8ecae6")
            item = PathItem(brush=QtGui.QBrush(with_alpha(color, 150)))
            item.set_triangles(corners[data.regions == region_id])
            item.setZValue(Z["fill-region"])
            item.setVisible(layer.visible)
            self.view_box.addItem(item, ignoreBounds=True)
            items.append(item)
        self.region_fill_items = items
        layer.items = items
        names = {}
        if state is not None:
            for i, rid in enumerate(state.region_ids):
                names[int(rid)] = state.region_names[i] if i < len(state.region_names) else ""
        layer.legend = [LegendEntry(f"region {int(r)}" + (f" {names[int(r)]}"
                                                          if names.get(int(r)) else ""),
                                    (state.color_for_region_id(int(r)) if state is not None
                                     else "#8ecae6"), "fill") for r in ids]
        layer.data = {"region_ids": ids, "regions": data.regions}

    def _refresh_optional(self) -> None:
        """The costlier layers are computed only while visible."""
        data = getattr(self, "mesh_data", None)
        if data is None:
            return
        if self.layers["boundary-centres"].visible:
            bc = data.boundary_centres
            for cls, item in self.centre_items.items():
                item.setData(pos=bc.centres[bc.classes == cls])
            self.layers["boundary-centres"].data = {
                "triangles": bc.triangles, "centres": bc.centres, "classes": bc.classes}
        if self.layers["all-centres"].visible:
            centres = data.centres
            self.all_centres_item.setData(pos=centres[np.isfinite(centres).all(axis=1)])
            self.layers["all-centres"].data = {"centres": centres}
        if self.layers["voronoi"].visible:
            self.voronoi_item.set_segments(data.voronoi_edges)
            self.layers["voronoi"].data = {"edges": data.voronoi_edges}

    def show_layer(self, key: str, visible: bool) -> None:
        """Switch a layer, computing its arrays first when it becomes visible."""
        self.layers[key].visible = visible
        if visible:
            self._refresh_optional()
        self.set_visible(key, visible)

    # -- refinement step ----------------------------------------------------------------------
    def set_step(self, event, points=None, triangles=None) -> None:
        """Mark what a refinement step does (peek's dict) on the current mesh; None clears."""
        layer = self.layers["step"]
        empty2 = np.zeros((0, 2))
        if not event or points is None or triangles is None:
            self.step_target_item.setPath(QtGui.QPainterPath())
            self.step_lepp_item.setPath(QtGui.QPainterPath())
            self.step_edge_item.setPath(QtGui.QPainterPath())
            self.step_point_item.setData(pos=empty2)
            layer.data = {}
            return
        n_t = len(triangles)
        target = event.get("target")
        lepp = [t for t in (event.get("lepp") or []) if 0 <= t < n_t]
        self.step_target_item.set_triangles(
            points[triangles[[target]]] if target is not None and 0 <= target < n_t
            else np.zeros((0, 3, 2)))
        self.step_lepp_item.set_triangles(points[triangles[lepp]] if lepp
                                          else np.zeros((0, 3, 2)))
        edge = event.get("terminal_edge")
        self.step_edge_item.set_segments(points[list(edge)][None] if edge is not None
                                         else np.zeros((0, 2, 2)))
        point = event.get("point")
        self.step_point_item.setData(pos=np.array([point], float) if point is not None
                                     else empty2)
        layer.data = dict(event)
