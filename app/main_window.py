"""The main window: turns what the tools report into undo commands, runs meshing, shows it all.

Flow (the CGAL Qt demo's): a tool emits what the user drew -> a slot here builds the next
geometry state -> ``document.push`` records it on the undo stack -> ``document.changed``
redraws the geometry layers, the problem marks and the vertex table.
"""

from __future__ import annotations

import os
import pathlib
import time
import warnings

import numpy as np
import pyqtgraph as pg
import pyqtgraph.exporters  # noqa: F401 - registers the exporters used below
from PySide6 import QtCore, QtGui, QtWidgets

from meshcore import checks
from meshcore.errors import InputError, RepairWarning
from meshcore.io import GEOMETRY_READERS
from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY

from . import config, contacts, geom_ops
from . import document as doc_ops
from .canvas import Canvas
from .dialogs import MESH_FILTER, SAVE_FILTER, Dialogs, with_suffix
from .document import HEALED_PROBLEMS, REPAIR_PROBLEM_KIND, Document, GeometryState
from .layers import LayerStack
from .mesh_data import MeshData
from .meshing import MeshJob, run_meshing
from .outdated import OutdatedMark
from .panels import LayersPanel, StatisticsPanel, VertexTable
from .prepare import OFF_THREAD_TRIANGLES, Preparer
from .stepper import Stepper
from .tools import InsertVertexTool, PolylineTool, RegionTool, SelectTool
from .widgets import AreaBox, ElidedLabel

AUTOSAVE_SECONDS = 60
OUTDATED_STATUS = ("the mesh shown is out of date: Mesh (Ctrl+M) or Step starts again from the "
                   "edited geometry; Undo or Redo back to the mesh's geometry makes it current")


def _example_path(name: str):
    try:
        from meshcore.examples import example_path
    except ImportError:
        return None
    try:
        return example_path(name)
    except Exception:  # noqa: BLE001 - a missing example is reported by the caller
        return None


def _unique_keys(*keys) -> list[QtGui.QKeySequence]:
    """Key sequences for setShortcuts: standard keys expanded, each sequence once."""
    out: list[QtGui.QKeySequence] = []
    for key in keys:
        sequences = (QtGui.QKeySequence.keyBindings(key)
                     if isinstance(key, QtGui.QKeySequence.StandardKey)
                     else [QtGui.QKeySequence(key)])
        out.extend(q for q in sequences if not q.isEmpty() and q not in out)
    return out


def _empty_path(item) -> bool:
    """Whether a scene item is a path item with an empty path."""
    try:
        path = item.path()
    except (AttributeError, TypeError):
        return False
    return isinstance(path, QtGui.QPainterPath) and path.isEmpty()


def _example_names() -> list[str]:
    try:
        from meshcore.examples import example_names
    except ImportError:
        return []
    return example_names()


class MainWindow(QtWidgets.QMainWindow):
    """Signals: ``meshFinished(bool)`` after every meshing run (True when a mesh came back)."""

    meshFinished = QtCore.Signal(bool)

    def __init__(self, dialogs: Dialogs | None = None, autosave_seconds: float | None = None,
                 refiner_factory=None):
        super().__init__()
        self.dialogs = dialogs or Dialogs(self)
        self.document = Document(self)
        self.selection: set[tuple[str, int]] = set()
        self.problems: list = []
        self.repairs: list = []      # what meshing will heal in the outlines, marked
        self.mesh = None
        self.mesh_data: MeshData | None = None
        self.stage_rows: dict = {}
        self.inserted: dict = {}
        self.job: MeshJob | None = None
        self._cdt_row = None
        self._drag_base: tuple[int, GeometryState] | None = None
        # The geometry the mesh on screen (and the stepping session) was made from: an edit
        # marks them out of date rather than dropping them (see app/outdated.py).
        self.mesh_state: GeometryState | None = None
        self._last_peek = None
        # A new mesh's arrays and pictures are prepared off the GUI thread (app.prepare);
        # meshes from this many triangles on (tests set 0 to prepare every one).
        self.off_thread_triangles = OFF_THREAD_TRIANGLES
        self.preparer = Preparer(self._prepared_display, self._prepared_statistics,
                                 self._preparation_failed, self)
        # What the statistics wait for when the angles are being computed: the stepper's
        # last report (shown again once they are in), and callbacks to run once the mesh
        # is on screen.
        self._last_stepper_stats = None
        self._when_shown: list = []
        # The example asked for while the compiled kernels load (see open_example_when_ready).
        self._example_wanted = None

        self.canvas = Canvas(self.document)
        self.layers = LayerStack(self.canvas.view_box, self)
        self.outdated_mark = OutdatedMark(self.canvas, self.layers)
        self.setCentralWidget(self.canvas)
        self.stepper = Stepper(self, refiner_factory)
        self._build_tools()
        self._build_actions()
        self._build_docks()
        self._build_status_bar()
        self._build_menus_and_toolbars()

        self.document.changed.connect(self._document_changed)
        self.document.pathChanged.connect(self._update_title)
        self.document.dirtyChanged.connect(lambda _dirty: self._update_title())
        self.canvas.mouseMoved.connect(self._show_coordinates)
        self.canvas.mouseMoved.connect(self.layers.hover)
        self.layers.message.connect(self.show_message)
        self.stepper.meshChanged.connect(self._stepper_mesh)
        self.stepper.peeked.connect(self._stepper_peek)
        self.stepper.message.connect(self.show_message)
        self.stepper.statsChanged.connect(self._stepper_stats)
        self.stepper.busyChanged.connect(self._stepper_busy)
        self.stepper.progressed.connect(self._stepper_progress)
        self.stepper.runFinished.connect(self._stepper_run_finished)
        self.stepper.outdated = self._mesh_outdated
        self.stepper.start_callback = self.start_stepping
        self.stepper.can_start = lambda: self.document.state.n_vertices >= 3
        self.stepper.settings = self._checked_settings

        self.autosave_timer = QtCore.QTimer(self)
        self.autosave_timer.timeout.connect(self.autosave)
        seconds = AUTOSAVE_SECONDS if autosave_seconds is None else autosave_seconds
        if seconds and seconds > 0:
            self.autosave_timer.start(int(seconds * 1000))

        self.resize(1280, 800)
        self._document_changed()
        self._update_title()
        self.set_tool("select")
        self.canvas.fit()

    # -- construction -----------------------------------------------------------------------
    def _build_tools(self) -> None:
        self.tools = {
            "select": SelectTool(lambda: self.selection, self),
            "outer": PolylineTool(OUTER_BOUNDARY, self),
            "hole": PolylineTool(HOLE_BOUNDARY, self),
            "interface": PolylineTool(INTERFACE, self),
            "region": RegionTool(self),
            "insert": InsertVertexTool(self),
        }
        for tool in self.tools.values():
            tool.message.connect(self.show_message)
        self.tools["select"].selected.connect(self.select_items)
        self.tools["select"].moved.connect(self.move_items)
        self.tools["select"].activated.connect(self._item_activated)
        for key in ("outer", "hole", "interface"):
            self.tools[key].finished.connect(self.add_polyline)
        self.tools["region"].placed.connect(self.place_region)
        self.tools["insert"].insert.connect(self.insert_vertex)

    def _action(self, text, slot=None, shortcut=None, tip="", checkable=False, icon=None):
        a = QtGui.QAction(text, self)
        if icon is not None:
            a.setIcon(self.style().standardIcon(icon))
        if shortcut:
            a.setShortcut(QtGui.QKeySequence(shortcut))
        a.setStatusTip(tip)
        a.setToolTip(tip or text)
        a.setCheckable(checkable)
        if slot is not None:
            a.triggered.connect(slot)
        return a

    def _build_actions(self) -> None:
        sp = QtWidgets.QStyle.StandardPixmap
        keys = QtGui.QKeySequence.StandardKey
        self.new_action = self._action("&New", self.new_document, keys.New, "Start an empty "
                                       "geometry", icon=sp.SP_FileIcon)
        self.open_action = self._action("&Open...", self.open_dialog, keys.Open,
                                        "Open a geometry: " + ", ".join(GEOMETRY_READERS),
                                        icon=sp.SP_DialogOpenButton)
        self.save_action = self._action("&Save", self.save, keys.Save, "Save the geometry",
                                        icon=sp.SP_DialogSaveButton)
        self.save_as_action = self._action("Save &As...", self.save_as, keys.SaveAs)
        self.export_mesh_action = self._action("Export &mesh...", self.export_mesh_dialog,
                                               tip="Write the mesh (.vtu, .msh, .ele, .json)")
        self.export_png_action = self._action("Export view as &PNG...",
                                              lambda: self.export_view_dialog("png"))
        self.export_svg_action = self._action("Export view as S&VG...",
                                              lambda: self.export_view_dialog("svg"))
        self.record_action = self._action(
            "&Record steps...", self.record_dialog, "Ctrl+Shift+R",
            "Record the steps from here to a chosen step, or to the end of the phase, as an "
            "animation (GIF, animated PNG, MP4) with each step's description as a caption")
        self.quit_action = self._action("&Quit", self.close, keys.Quit)
        self.undo_action = self.document.undo_stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcut(keys.Undo)
        self.undo_action.setIcon(self.style().standardIcon(sp.SP_ArrowBack))
        self.redo_action = self.document.undo_stack.createRedoAction(self, "&Redo")
        # Ctrl+Shift+Z and Ctrl+Y whatever the platform's standard key (Ctrl+Y alone on
        # some), as the drawing programs people know have it.
        self.redo_action.setShortcuts(_unique_keys(keys.Redo, "Ctrl+Shift+Z", "Ctrl+Y"))
        self.redo_action.setIcon(self.style().standardIcon(sp.SP_ArrowForward))
        self.delete_action = self._action("&Delete", self.delete_selection, keys.Delete,
                                          "Delete the selected items")
        self.region_props_action = self._action("Region &properties...",
                                                self.edit_selected_region)
        self.snap_grid_action = self._action("Snap to &grid", self._snap_changed, "Ctrl+G",
                                             checkable=True)
        self.snap_vertex_action = self._action("Snap to &vertices", self._snap_changed,
                                               checkable=True)
        self.snap_segment_action = self._action("Snap to s&egments", self._snap_changed,
                                                checkable=True)
        self.snap_vertex_action.setChecked(True)
        self.snap_segment_action.setChecked(True)
        self.fit_action = self._action("&Fit to geometry", lambda: self.canvas.fit(), "F",
                                       "Zoom to show everything")
        self.mesh_action = self._action("&Mesh", self.mesh_now, "Ctrl+M",
                                        "Mesh the geometry with the settings shown: "
                                        "triangulation, then refinement (Ctrl+M)")
        self.cancel_action = self._action("&Cancel", self.cancel_meshing, "Esc",
                                          "Stop the meshing or refinement run in progress")
        self.cancel_action.setEnabled(False)
        self.clear_mesh_action = self._action("C&lear mesh", self.clear_mesh)
        self.tool_group = QtGui.QActionGroup(self)
        self.tool_actions = {}
        labels = {"select": ("Select", "S", "Select, move (drag) and delete items"),
                  "outer": ("Outer boundary", "B", "Draw the outer boundary polygon"),
                  "hole": ("Hole", "H", "Draw a hole (its seed is placed for you)"),
                  "interface": ("Interface", "I", "Draw a material interface (open or closed)"),
                  "region": ("Region", "R", "Place a region seed: material id, name, colour"),
                  "insert": ("Insert vertex", "V", "Insert a vertex on a segment")}
        for key, (text, shortcut, tip) in labels.items():
            a = self._action(text, lambda _=False, k=key: self.set_tool(k), shortcut, tip,
                             checkable=True)
            self.tool_group.addAction(a)
            self.tool_actions[key] = a

    def _build_docks(self) -> None:
        self.layers_panel = LayersPanel(self.layers)
        self.layers_panel.toggled.connect(self.layers.show_layer)
        self.stats_panel = StatisticsPanel()
        self.vertex_table = VertexTable()
        self.vertex_table.vertex_model.edited.connect(self.set_vertex)
        self.docks = {}
        for key, title, widget in (("layers", "Layers", self.layers_panel),
                                   ("statistics", "Statistics", self.stats_panel),
                                   ("vertices", "Vertices", self.vertex_table)):
            dock = QtWidgets.QDockWidget(title, self)
            dock.setObjectName(f"dock-{key}")
            dock.setWidget(widget)
            self.addDockWidget(QtCore.Qt.DockWidgetArea.RightDockWidgetArea, dock)
            self.docks[key] = dock
        self.tabifyDockWidget(self.docks["statistics"], self.docks["vertices"])
        self.docks["statistics"].raise_()
        self.resizeDocks([self.docks["layers"], self.docks["statistics"]], [380, 380],
                         QtCore.Qt.Orientation.Horizontal)
        self.resizeDocks([self.docks["layers"], self.docks["statistics"]], [390, 410],
                         QtCore.Qt.Orientation.Vertical)

    def _build_status_bar(self) -> None:
        bar = self.statusBar()
        # Elided with the whole text in its tooltip: a step's description can be longer than
        # the window is wide.
        self.message_label = ElidedLabel()
        # A new message must not re-lay out the window (one arrives with every step).
        self.message_label.setSizePolicy(QtWidgets.QSizePolicy.Policy.Ignored,
                                         QtWidgets.QSizePolicy.Policy.Preferred)
        self.message_label.setTextInteractionFlags(
            QtCore.Qt.TextInteractionFlag.TextSelectableByMouse)
        bar.addWidget(self.message_label, 1)
        self.progress = QtWidgets.QProgressBar()
        self.progress.setRange(0, 1000)
        self.progress.setFixedWidth(160)
        self.progress.setVisible(False)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.clicked.connect(self.cancel_meshing)
        self.cancel_button.setVisible(False)
        bar.addPermanentWidget(self.progress)
        bar.addPermanentWidget(self.cancel_button)
        self.coords_label = QtWidgets.QLabel("x, y")
        self.coords_label.setMinimumWidth(190)
        bar.addPermanentWidget(self.coords_label)

    def _build_menus_and_toolbars(self) -> None:
        menu = self.menuBar()
        file_menu = menu.addMenu("&File")
        file_menu.addActions([self.new_action, self.open_action])
        self.examples_menu = file_menu.addMenu("Open &example")
        for name in _example_names():
            self.examples_menu.addAction(name, lambda n=name: self.open_example_when_ready(n))
        self.recent_menu = file_menu.addMenu("Open &recent")
        self._rebuild_recent_menu()
        file_menu.addSeparator()
        file_menu.addActions([self.save_action, self.save_as_action])
        file_menu.addSeparator()
        file_menu.addActions([self.export_mesh_action, self.export_png_action,
                              self.export_svg_action, self.record_action])
        file_menu.addSeparator()
        file_menu.addAction(self.quit_action)
        edit_menu = menu.addMenu("&Edit")
        edit_menu.addActions([self.undo_action, self.redo_action, self.delete_action,
                              self.region_props_action, contacts.install(self)])
        edit_menu.addSeparator()
        edit_menu.addActions([self.snap_grid_action, self.snap_vertex_action,
                              self.snap_segment_action])
        tools_menu = menu.addMenu("&Tools")
        tools_menu.addActions(list(self.tool_actions.values()))
        mesh_menu = menu.addMenu("&Mesh")
        mesh_menu.addActions([self.mesh_action, self.cancel_action, self.clear_mesh_action])
        step_menu = menu.addMenu("&Step")
        step_menu.addActions(self.stepper.actions)
        step_menu.addSeparator()
        step_menu.addAction(self.record_action)
        view_menu = menu.addMenu("&View")
        view_menu.addAction(self.fit_action)
        for dock in self.docks.values():
            view_menu.addAction(dock.toggleViewAction())

        files = self.addToolBar("File")
        files.setObjectName("toolbar-file")
        # Icons only: the undo action's text names the command ("Undo Place region").
        files.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonIconOnly)
        files.addActions([self.new_action, self.open_action, self.save_action])
        files.addSeparator()
        files.addActions([self.undo_action, self.redo_action])
        tools = QtWidgets.QToolBar("Tools")
        tools.setObjectName("toolbar-tools")
        tools.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonTextOnly)
        tools.addActions(list(self.tool_actions.values()))
        tools.addSeparator()
        tools.addActions([self.snap_grid_action, self.snap_vertex_action,
                          self.snap_segment_action])
        self.addToolBar(QtCore.Qt.ToolBarArea.LeftToolBarArea, tools)
        meshing = self.addToolBar("Meshing")
        meshing.setObjectName("toolbar-mesh")
        meshing.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonTextBesideIcon)
        meshing.addWidget(QtWidgets.QLabel(" min angle "))
        self.min_angle_box = QtWidgets.QDoubleSpinBox()
        self.min_angle_box.setRange(0.0, 40.0)
        self.min_angle_box.setDecimals(1)
        self.min_angle_box.setSuffix("\N{DEGREE SIGN}")
        self.min_angle_box.setValue(30.0)
        self.min_angle_box.setToolTip("Smallest angle wanted (0: the plain constrained "
                                      "Delaunay triangulation)")
        meshing.addWidget(self.min_angle_box)
        meshing.addWidget(QtWidgets.QLabel(" max area "))
        self.max_area_box = AreaBox()
        self.max_area_box.setFixedWidth(96)
        self.max_area_box.invalid.connect(self.show_message)
        self.max_area_box.valueChanged.connect(lambda _v: self._settings_changed("max area"))
        self.max_area_box.editingFinished.connect(self._area_edited)
        self.min_angle_box.valueChanged.connect(lambda _v: self._settings_changed("min angle"))
        meshing.addWidget(self.max_area_box)
        meshing.addAction(self.mesh_action)
        meshing.addSeparator()
        meshing.addActions(self.stepper.actions)
        meshing.addWidget(self.stepper.speed)
        meshing.addWidget(self.stepper.speed_label)
        self.meshing_toolbar = meshing

    # -- status -----------------------------------------------------------------------------
    def show_message(self, text: str) -> None:
        # A hovered action's status tip covers the label until the pointer leaves it, and a
        # modal dialog (a file dialog) can leave one standing: a new message clears it.
        self.statusBar().clearMessage()
        self.message_label.setText(text)

    def _show_coordinates(self, x: float, y: float) -> None:
        self.coords_label.setText(f"x {x:.6g}   y {y:.6g}")

    def _update_title(self) -> None:
        name = self.document.path.name if self.document.path else "untitled"
        self.setWindowTitle(f"{name}{' *' if self.document.dirty else ''} \N{EM DASH} leppmesh")

    # -- tools and editing ------------------------------------------------------------------
    def set_tool(self, key: str) -> None:
        previous = self.canvas.tool
        self.tool_actions[key].setChecked(True)
        self.canvas.set_tool(self.tools[key])
        pending = getattr(previous, "pending", lambda: "")() if previous is not None else ""
        if pending and previous is not self.tools[key]:
            back = self.tool_actions[previous.name]
            self.show_message(f"{self.tool_actions[key].text()} tool. Kept {pending}: "
                              f"{back.text()} ({back.shortcut().toString()}) goes on with it, "
                              "Esc there drops it")

    def _drop_drawings(self) -> None:
        """A new or opened geometry: half-drawn outlines of the old one go."""
        for tool in self.tools.values():
            tool.cancel()

    def _snap_changed(self) -> None:
        self.canvas.snap_to_grid = self.snap_grid_action.isChecked()
        self.canvas.snap_to_vertices = self.snap_vertex_action.isChecked()
        self.canvas.snap_to_segments = self.snap_segment_action.isChecked()

    def add_polyline(self, kind: int, points, closed: bool) -> None:
        text = {OUTER_BOUNDARY: "Draw outer boundary", HOLE_BOUNDARY: "Draw hole",
                INTERFACE: "Draw interface"}[kind]
        self.document.push(text, doc_ops.add_polyline(self.document.state, points, kind,
                                                      closed))

    def place_region(self, x: float, y: float) -> None:
        state = self.document.state
        if not self._seeds_inside(np.array([[x, y]]))[0]:
            self.show_message("That point is outside the domain: a region seed there is "
                              "ignored when meshing (it is kept, to be dragged inside)")
        region_id = doc_ops.next_region_id(state)
        answer = self.dialogs.region_properties(region_id, f"material {region_id}", "", 0.0)
        if answer is None:
            return
        region_id, name, color, max_area = answer
        self.document.push("Place region", doc_ops.add_region(state, x, y, region_id, name,
                                                              color, max_area))
        if not self._seeds_inside(np.array([[x, y]]))[0]:
            # Kept, with the id chosen: dragged inside (Select tool), it seeds that material.
            self.show_message(f"This region seed (material {region_id}) is outside the domain: "
                              "meshing ignores it. Drag it inside with the Select tool (S), "
                              "or Undo")

    def _seeds_inside(self, points) -> np.ndarray:
        state = self.document.state
        return geom_ops.points_in_domain(points, state.vertices, state.segments,
                                         state.segment_kinds != INTERFACE)

    def _outside_seed_problems(self) -> list:
        """A problem mark at each region seed outside the domain."""
        state = self.document.state
        if not len(state.region_points):
            return []
        inside = self._seeds_inside(state.region_points)
        return [checks.Problem(
            "seed-outside", f"region seed {i} (material {int(state.region_ids[i])}) is "
            "outside the domain: meshing ignores it; drag it inside",
            float(state.region_points[i, 0]), float(state.region_points[i, 1]))
            for i in np.flatnonzero(~inside)]

    def edit_selected_region(self) -> None:
        regions = [i for kind, i in self.selection if kind == "region"]
        if regions:
            self._edit_region(regions[0])
        else:
            self.show_message("Select a region seed first")

    def _edit_region(self, i: int) -> None:
        state = self.document.state
        answer = self.dialogs.region_properties(
            int(state.region_ids[i]), state.region_names[i], state.region_colors[i],
            float(state.region_max_areas[i]))
        if answer is not None:
            self.document.push("Edit region", doc_ops.edit_region(state, i, *answer))

    def _item_activated(self, item) -> None:
        kind, i = item
        if kind == "region":
            self._edit_region(i)
        elif kind == "segment":
            contacts.name_selected_segments(self, extra=i)
        elif kind == "vertex":
            self.docks["vertices"].raise_()
            self.vertex_table.selectRow(i)

    def insert_vertex(self, segment: int, x: float, y: float) -> None:
        self.document.push("Insert vertex",
                           doc_ops.insert_vertex(self.document.state, segment, x, y))

    def set_vertex(self, v: int, x: float, y: float) -> None:
        self.document.push("Edit vertex", doc_ops.set_vertex(self.document.state, v, x, y))

    def select_items(self, items, additive: bool) -> None:
        items = {tuple(i) for i in items}
        if additive:
            self.selection ^= items
        else:
            self.selection = items
        self.layers.set_selection(self.document.state, self.selection)
        if len(self.selection) == 1:
            kind, i = next(iter(self.selection))
            self.show_message(self._describe_item(kind, i))

    def _describe_item(self, kind: str, i: int) -> str:
        state = self.document.state
        if kind == "vertex":
            x, y = state.vertices[i]
            return f"vertex {i} at ({x:.6g}, {y:.6g})"
        if kind == "segment":
            a, b = state.segments[i]
            return (f"segment {i} ({doc_ops.KIND_NAMES[int(state.segment_kinds[i])]}, marker "
                    f"{int(state.segment_markers[i])}) from vertex {a} to {b}")
        if kind == "hole":
            return f"hole seed {i}"
        name = state.region_names[i]
        return f"region seed {i}: material {int(state.region_ids[i])} {name}"

    def move_items(self, items, dx: float, dy: float, drag_id: int, finished: bool) -> None:
        if self._drag_base is None or self._drag_base[0] != drag_id:
            self._drag_base = (drag_id, self.document.state)
        base = self._drag_base[1]
        moved = doc_ops.move_items(base, items, dx, dy, base)
        self.document.push("Move", moved, merge_key=("move", drag_id))
        if finished:
            self._drag_base = None

    def delete_selection(self) -> None:
        if not self.selection:
            self.show_message("Nothing selected")
            return
        groups = {"vertex": [], "segment": [], "hole": [], "region": []}
        for kind, i in self.selection:
            groups[kind].append(i)
        state = doc_ops.delete_items(self.document.state, groups["vertex"], groups["segment"],
                                     groups["hole"], groups["region"])
        self.selection = set()
        self.document.push("Delete", state)

    # -- model changed ------------------------------------------------------------------------
    def _document_changed(self) -> None:
        state = self.document.state
        self.selection = {(k, i) for k, i in self.selection if i < {
            "vertex": state.n_vertices, "segment": state.n_segments, "hole": len(state.holes),
            "region": len(state.region_points)}[k]}
        self.layers.set_geometry(state, self.selection)
        # What the arrangement heals (meshcore.arrangement.heal_graph: crossings, vertices on
        # segments, duplicates) is a repair, marked on the canvas; the rest are problems.
        found = checks.find_problems(state.vertices, state.segments,
                                     open_segment_mask=state.segment_kinds == INTERFACE)
        # Only outlines with something to heal are healed here (a big drawing opened clean
        # costs nothing per edit).
        repairs = state.outline_repairs() if any(
            p.kind in HEALED_PROBLEMS for p in found) else []
        self.problems = [p for p in found if p.kind not in HEALED_PROBLEMS]
        self.problems += self._outside_seed_problems()
        before = len(self.repairs)
        self.repairs = [checks.Problem(REPAIR_PROBLEM_KIND.get(r.kind, r.kind),
                                       f"repaired: {r.message}", r.x, r.y) for r in repairs]
        self.layers.set_problems([*self.problems, *self.repairs])
        self.vertex_table.vertex_model.set_state(state)
        self._geometry_edited()
        self.stepper.update_enabled()
        if self.problems:
            first = self.problems[0]
            more = f" (and {len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
            self.show_message(f"Problem: {first.message}{more}")
        elif len(self.repairs) > before:
            # Said once, when the edit makes it; the mark on the canvas stays.
            self.show_message(f"Meshing will heal this: {self.repairs[-1].message[10:]}")

    # -- a mesh out of date ---------------------------------------------------------------------
    def _mesh_outdated(self) -> bool:
        """Whether a mesh or a stepping session is there, made from another geometry than the
        one being edited."""
        return ((self.mesh is not None or self.stepper.has_session)
                and self.mesh_state is not self.document.state)

    def _geometry_edited(self) -> None:
        """After an edit: keep the mesh and the session, marked out of date (a run or Play in
        progress stops, saying so); Undo/Redo back to their geometry unmarks them."""
        if self.mesh is None and not self.stepper.has_session:
            return
        was_marked = self.outdated_mark.shown
        if not self._mesh_outdated():
            self._update_outdated_mark()
            if was_marked:
                self.show_message("Back at the geometry the mesh was made from: it is up to "
                                  "date again")
            return
        stopped = ""
        if self.stepper.busy:
            self.stepper.cancel()
            stopped = "Geometry changed, the run is stopping: "
        elif self.stepper.playing:
            self.stepper.stop()
            stopped = "Geometry changed, Play paused: "
        self._update_outdated_mark()
        if not was_marked or stopped:
            self.show_message(f"{stopped or 'Geometry changed: '}{OUTDATED_STATUS}")

    def _update_outdated_mark(self) -> None:
        outdated = self._mesh_outdated()
        if outdated != self.outdated_mark.shown:
            self.outdated_mark.show(outdated)
            # The plan of the next step belongs to the old geometry's session.
            self._show_peek(None if outdated else self._last_peek)

    def _stepper_run_finished(self) -> None:
        if self._mesh_outdated():
            r = self.stepper.refiner
            at = f" at step {r.n_inserted}" if r is not None else ""
            self.show_message(f"Run stopped{at}, the geometry changed: {OUTDATED_STATUS}")

    # -- files --------------------------------------------------------------------------------
    def maybe_save(self) -> bool:
        """Ask about unsaved changes; False when the user cancels."""
        if not self.document.dirty:
            return True
        name = self.document.path.name if self.document.path else "untitled"
        answer = self.dialogs.ask_save_changes(name)
        if answer == "save":
            return self.save()
        return answer == "discard"

    def new_document(self) -> None:
        if not self.maybe_save():
            return
        self._example_wanted = None
        self._drop_drawings()
        self.clear_mesh()  # another document's mesh: nothing to keep
        self.document.reset(GeometryState())
        self.canvas.fit()
        self.show_message("New geometry: draw the outer boundary (B)")

    def open_dialog(self) -> None:
        if not self.maybe_save():
            return
        path = self.dialogs.open_path()
        if path:
            self.open_path(path, ask=False)

    def open_example(self, name: str, step: bool = True) -> bool:
        """Open a bundled example; with ``step``, ready to step (its triangulation shown with
        the first step planned)."""
        path = _example_path(name)
        if path is None:
            self.show_message(f"No example named {name!r}")
            return False
        if not self.open_path(path):
            return False
        if step:
            self.start_stepping()
        return True

    def open_example_when_ready(self, name: str) -> None:
        """Open an example as the Examples menu does: at once when the compiled kernels are
        loaded (app.warmup), otherwise as soon as they are, the window answering meanwhile
        (opening it at once would wait for them in the GUI thread: a freeze of a second in
        a fresh process). Opening something else first drops the wish."""
        from . import warmup

        if warmup.done():
            self.open_example(name)
            return
        self._example_wanted = token = object()
        state = self.document.state
        self.show_message(f"Opening {name} as soon as the compiled kernels are loaded...")

        def open_now():
            # Not over what the user did meanwhile (an edit, another file opened).
            if self._example_wanted is token and self.document.state is state:
                self._example_wanted = None
                self.open_example(name)

        warmup.when_ready(open_now)

    def open_path(self, path, ask: bool = True) -> bool:
        """Open a geometry file; False (with a message) when it cannot be read."""
        if ask and not self.maybe_save():
            return False
        self._example_wanted = None
        path = pathlib.Path(path)
        try:
            from meshcore.io import read_geometry

            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", RepairWarning)
                geometry = read_geometry(path, check=False)
        except (InputError, OSError, ImportError) as error:
            self.show_message(f"Cannot open {path.name}: {error}")
            self.dialogs.error("Cannot open file", str(error))
            return False
        state = doc_ops.state_from_geometry(geometry)
        self._drop_drawings()
        self.clear_mesh()
        self.document.reset(state, path)
        self.canvas.fit()
        self._rebuild_recent_menu(config.add_recent_file(str(path)))
        # A drawing healed while it was read: each repair marked where it was made.
        healed = [w.message for w in caught if issubclass(w.category, RepairWarning)]
        self.repairs += [checks.Problem(doc_ops.REPAIR_PROBLEM_KIND.get(r.kind, r.kind),
                                        f"repaired: {r.message}", *r.location)
                         for r in healed if r.location is not None]
        self.layers.set_problems([*self.problems, *self.repairs])
        self.show_message(f"Opened {path.name}: {state.n_vertices} vertices, "
                          f"{state.n_segments} segments"
                          + (f"; {len(healed)} repairs made in reading it (marked)"
                             if healed else ""))
        if self.problems:
            self._document_changed()
        return True

    def save(self) -> bool:
        if self.document.path is None or self.document.path.suffix.lower() not in (
                ".json", ".poly"):
            return self.save_as()
        return self.save_to(self.document.path)

    def save_as(self) -> bool:
        suggested = str(self.document.path.with_suffix(".json")) if self.document.path else ""
        path = self.dialogs.save_path("Save geometry", SAVE_FILTER, suggested)
        if not path:
            return False
        if not pathlib.Path(path).suffix:
            path += ".json"
        return self.save_to(path)

    def save_to(self, path) -> bool:
        path = pathlib.Path(path)
        try:
            from meshcore.io import write_geometry

            write_geometry(self.document.state.to_geometry(), path)
        except (InputError, OSError, ImportError) as error:
            self.show_message(f"Cannot save {path.name}: {error}")
            self.dialogs.error("Cannot save file", str(error))
            return False
        self.document.set_path(path)
        self._rebuild_recent_menu(config.add_recent_file(str(path)))
        self.show_message(f"Saved {path}")
        return True

    def _rebuild_recent_menu(self, files: list[str] | None = None) -> None:
        self.recent_menu.clear()
        files = config.recent_files() if files is None else files
        for f in files:
            self.recent_menu.addAction(f, lambda p=f: self.open_path(p))
        if files:
            self.recent_menu.addSeparator()
            self.recent_menu.addAction("Clear", self._clear_recent)
        self.recent_menu.setEnabled(bool(files))

    def _clear_recent(self) -> None:
        config.clear_recent_files()
        self._rebuild_recent_menu([])

    # -- autosave and recovery ----------------------------------------------------------------
    def autosave(self) -> None:
        if self.document.dirty:
            try:
                self.document.write_recovery(config.recovery_path())
            except OSError as error:
                self.show_message(f"Autosave failed: {error}")

    def offer_recovery(self) -> bool:
        """At start: if the last session crashed with unsaved work, offer it back."""
        path = config.recovery_path()
        if not path.exists():
            return False
        try:
            state, original = Document.read_recovery(path)
        except (OSError, ValueError, KeyError) as error:
            self.show_message(f"The recovery file is unreadable ({error}); removed it")
            path.unlink(missing_ok=True)
            return False
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(path.stat().st_mtime))
        description = f"{original or 'untitled'}, autosaved {when}"
        if self.dialogs.ask_recover(description):
            self.document.reset(state, pathlib.Path(original) if original else None,
                                dirty=True)
            self.canvas.fit()
            self.show_message(f"Recovered unsaved work ({description})")
            return True
        path.unlink(missing_ok=True)
        return False

    def closeEvent(self, event: QtGui.QCloseEvent) -> None:
        if not self.maybe_save():
            event.ignore()
            return
        self.stepper.shutdown()
        if self.job is not None:
            self.job.cancel()
            self.job.wait(10000)
        self.autosave_timer.stop()
        config.recovery_path().unlink(missing_ok=True)
        event.accept()

    # -- meshing --------------------------------------------------------------------------------
    def mesh_settings(self) -> tuple[float, float | None]:
        max_area = self.max_area_box.value()
        return self.min_angle_box.value(), (max_area if max_area > 0 else None)

    def _checked_settings(self) -> tuple[float, float | None] | None:
        """The settings, or None (with the reason in the status bar) while the max area box
        holds text it refused."""
        if self.max_area_box.error:
            self.show_message(f"Max area refused: {self.max_area_box.error}; fix it first")
            self.max_area_box.setFocus()
            return None
        return self.mesh_settings()

    def _area_edited(self) -> None:
        if self.max_area_box.error:
            self.show_message(f"Max area refused: {self.max_area_box.error}")

    def _settings_changed(self, what: str) -> None:
        """A setting changed while a stepping session runs with the old one: say when it
        takes effect (a session keeps the settings it started with)."""
        stepper = self.stepper
        if not stepper.has_session or self._mesh_outdated():
            return
        angle, area = self.mesh_settings()
        now = {"min angle": f"{angle:g}\N{DEGREE SIGN}",
               "max area": f"{area:g}" if area else "none"}[what]
        was = {"min angle": f"{stepper.min_angle:g}\N{DEGREE SIGN}",
               "max area": f"{stepper.max_area:g}" if stepper.max_area else "none"}[what]
        if now == was:
            return
        self.show_message(f"{what.capitalize()} set to {now}: the refinement on screen keeps "
                          f"{was}; Reset (Ctrl+R) restarts the stepping with {now}, Mesh "
                          "(Ctrl+M) meshes with it")

    @property
    def busy(self) -> bool:
        return self.job is not None or self.stepper.busy

    def mesh_now(self, synchronous: bool = False) -> None:
        """Mesh the geometry (meshcore.mesh_geometry): in a worker thread (the window stays
        responsive), or here. Stepping then starts at the end of the refinement."""
        if self.busy:
            self.show_message("A run is in progress: wait for it or cancel it (Esc)")
            return
        state = self.document.state
        if state.n_vertices < 3:
            self.show_message("Nothing to mesh: draw the outer boundary first (B)")
            self.meshFinished.emit(False)
            return
        settings = self._checked_settings()
        if settings is None:
            self.meshFinished.emit(False)
            return
        geometry = state.geometry_to_mesh()
        min_angle, max_area = settings
        self.show_message("Meshing...")
        if synchronous:
            try:
                result = run_meshing(geometry, min_angle, max_area)
            except Exception as error:  # noqa: BLE001 - reported, never a crash
                self._mesh_failed(error)
            else:
                self._mesh_succeeded(result, geometry, state)
            return
        self.job = MeshJob(geometry, min_angle, max_area, self)
        self.job.progressed.connect(self._mesh_progress)
        self.job.succeeded.connect(lambda r, g=geometry, st=state: self._mesh_succeeded(r, g, st))
        self.job.failed.connect(self._mesh_failed)
        self.job.cancelled.connect(self._mesh_cancelled)
        self.job.finished.connect(self._job_done)
        self._set_busy(True, determinate=True)
        self.job.start()

    def cancel_meshing(self) -> None:
        if self.job is not None:
            self.job.cancel()
            self.show_message("Cancelling...")
        elif self.stepper.busy:
            self.stepper.cancel()

    def _set_busy(self, busy: bool, determinate: bool = False) -> None:
        self.progress.setRange(0, 1000 if determinate else 0)
        self.progress.setValue(0)
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        self.cancel_action.setEnabled(busy)
        self.mesh_action.setEnabled(not busy)
        self.stepper.update_enabled()

    def _mesh_progress(self, fraction: float, message: str) -> None:
        self.progress.setValue(int(1000 * max(0.0, min(1.0, fraction))))
        if message:
            self.show_message(f"Meshing: {message}")

    def _job_done(self) -> None:
        job, self.job = self.job, None
        self._set_busy(False)
        if job is not None:
            job.deleteLater()

    def _mesh_succeeded(self, result, geometry=None, state=None) -> None:
        if state is not None and state is not self.document.state:
            self.show_message("The geometry changed while meshing: mesh again (Ctrl+M)")
            self.meshFinished.emit(False)
            return
        min_angle, max_area = self.mesh_settings()
        inserted = dict(result.inserted or {})
        self.mesh_state = state if state is not None else self.document.state
        self.set_mesh(result.mesh, result.stages, inserted, threshold=min_angle)
        self.stepper.start(geometry=geometry if geometry is not None
                           else self.document.state.geometry_to_mesh(),
                           min_angle=min_angle, max_area=max_area,
                           end_steps=sum(inserted.values()))
        # The counts of obtuse triangles are the layers': said once the mesh is on screen.
        data = self.mesh_data
        self.after_shown(lambda: self._say_meshed(result, inserted, data))
        self.meshFinished.emit(True)

    def _say_meshed(self, result, inserted: dict, data) -> None:
        if data is not self.mesh_data:
            return
        summary = data.summary(angles=data.angles_known) if data is not None else {}
        final = self.stage_rows.get("final") or {}
        angle = final.get("min_angle")
        angle = summary.get("min_angle", float("nan")) if angle is None else angle
        forced = (final.get("constrained") or {}).get("min_angle")
        text = (f"Meshed: {summary.get('vertices', 0)} vertices, "
                f"{summary.get('triangles', 0)} triangles, "
                f"min angle {angle:.2f}\N{DEGREE SIGN}"
                + (f" ({forced:.2f}\N{DEGREE SIGN} at small input angles)" if forced else "")
                + f", {sum(inserted.values())} points inserted, "
                f"{summary.get('boundary_obtuse', 0)} boundary-obtuse, "
                f"{summary.get('interface_obtuse', 0)} interface-obtuse")
        repairs = list(getattr(result.mesh, "repairs", []) or [])
        if repairs:
            text += f"; {len(repairs)} repairs made (marked)"
        outside = sum(p.kind == "seed-outside" for p in self.problems)
        if outside:
            text += f"; {outside} region seed{'s' if outside > 1 else ''} outside the domain " \
                    "ignored (marked)"
        self.show_message(text + "; Back steps back from the end")

    def _mesh_failed(self, error) -> None:
        self.show_message(f"Meshing failed: {error}")
        partial = getattr(error, "mesh", None)
        if partial is not None:
            self.set_mesh(partial)
        location = getattr(error, "location", None)
        if location is not None:
            self.layers.set_problems([*self.problems, *self.repairs, checks.Problem(
                "meshing", str(getattr(error, "message", error)), float(location[0]),
                float(location[1]))])
        self.meshFinished.emit(False)

    def _mesh_cancelled(self) -> None:
        self.show_message("Meshing cancelled")
        self.meshFinished.emit(False)

    def set_mesh(self, mesh, rows: dict | None = None, inserted: dict | None = None,
                 threshold: float | None = None) -> None:
        """Show a mesh (None clears), its layers, the histogram, and the statistics: ``rows``
        maps "delaunay", "lepp", "final" to meshcore.quality.stage_row dicts (None: the
        mesh's own row), ``inserted`` counts inserted points per case."""
        self.mesh = mesh
        self.preparer.discard()  # a preparation of the mesh before is not wanted any more
        self._when_shown = []
        if mesh is None:
            self.mesh_state = None
            self._update_outdated_mark()
            self.mesh_data = None
            self.stage_rows, self.inserted = {}, {}
            self.layers.set_mesh(None)
            self.layers.set_step(None)
            self.stats_panel.set_stages([])
            self.stats_panel.set_cases(None)
            self.stats_panel.set_angles(None, None)
            return
        if threshold is None:
            threshold = self.mesh_settings()[0]
        threshold = threshold if threshold > 0 else 30.0
        # A big one is copied in the worker threads too (a result: it does not change).
        self.mesh_data = (MeshData.deferred(mesh, threshold) if self._off_thread(mesh)
                          else MeshData(mesh, threshold))
        self.inserted = dict(inserted or {})
        self.stats_panel.set_cases(self.inserted if inserted is not None else None)
        self.layers.set_step(None)
        if self._show_new_mesh_data(threshold, rows):
            self.stage_rows = dict(rows) if rows else {"final": self.mesh_data.stage_row(
                threshold)}
            self._show_rows()
            self.stats_panel.set_angles(self.mesh_data.min_angles, self.mesh_data.max_angles,
                                        threshold)
        self._update_outdated_mark()
        repairs = list(getattr(mesh, "repairs", []) or [])
        if repairs:
            self.layers.set_problems([*self.problems, *self.repairs, *(checks.Problem(
                r.kind, f"repaired: {r.message}", r.x, r.y) for r in repairs)])

    # -- a new mesh on screen (app.prepare) ----------------------------------------------------
    def _show_new_mesh_data(self, min_angle: float, rows: dict | None = None) -> bool:
        """Put self.mesh_data, a snapshot not derived from the one shown, on screen: here
        (True: the caller shows its statistics) when it is small, otherwise prepared off
        the GUI thread (False): the mesh before leaves the canvas at once (it is not the
        current one), this one appears when its layers are ready, and the statistics say
        "computing..." until its angles are in (given ``rows`` are shown at once)."""
        data = self.mesh_data
        if not self._off_thread(self.mesh):
            self.layers.set_mesh(data, self.document.state)
            self._run_when_shown()
            return True
        self.layers.hide_mesh()
        self.stage_rows = dict(rows) if rows else {"final": self._computing_row()}
        self._show_rows()
        self.stats_panel.set_angles(None, None, computing=True)
        display, statistics = self.layers.preparation_tasks(data, self.document.state,
                                                            min_angle)
        # The copies first (a deferred MeshData): the other tasks read them.
        self.preparer.start(data, {"build": data.build, **display}, statistics)
        return False

    def _off_thread(self, mesh) -> bool:
        return int(mesh.n_triangles) >= self.off_thread_triangles

    def _computing_row(self) -> dict:
        """A statistics column of the mesh shown whose angles are being computed."""
        return {"vertices": int(self.mesh.n_vertices), "triangles": int(self.mesh.n_triangles),
                "computing": True}

    def after_shown(self, callback) -> None:
        """Call ``callback()`` once the current mesh is on screen (now when it is)."""
        if self.preparer.is_pending(self.mesh_data):
            self._when_shown.append(callback)
        else:
            callback()

    def _run_when_shown(self) -> None:
        callbacks, self._when_shown = self._when_shown, []
        for callback in callbacks:
            callback()

    def _prepared_display(self, prep, results: dict) -> None:
        if prep.data is not self.mesh_data:
            return
        self.layers.install_prepared(prep.data, self.document.state, results)
        self._run_when_shown()

    def _prepared_statistics(self, prep, results: dict) -> None:
        data = prep.data
        if data is not self.mesh_data:
            return
        final = self.stage_rows.get("final")
        if isinstance(final, dict) and final.get("computing"):
            self.stage_rows["final"] = results["angles"]["row"]
        if self._last_stepper_stats is not None and self.stepper.refiner is not None:
            self._stepper_stats(self._last_stepper_stats)
        else:
            self._show_rows()
        self.stats_panel.set_angles(data.min_angles, data.max_angles, data.angle_threshold,
                                    counts=results["angles"].get("counts"))

    def _preparation_failed(self, prep, error) -> None:
        """A task failed in the worker: draw the mesh here instead (and say why)."""
        if prep.data is not self.mesh_data:
            return
        self.show_message(f"Drawing the mesh in the background failed ({error}); drawn here")
        if "points" not in prep.data.__dict__:
            prep.data.__dict__.pop("_pending_build", None)
            prep.data.__init__(self.mesh, prep.data.angle_threshold)
        self.layers.set_mesh(prep.data, self.document.state)
        self._prepared_statistics(prep, {"angles": {"row": prep.data.stage_row(
            prep.data.angle_threshold)}})
        self._run_when_shown()

    def _show_rows(self, titles: dict | None = None) -> None:
        titles = {"delaunay": "Delaunay", "lepp": "Lepp-Delaunay", "final": "Final",
                  **(titles or {})}
        self.stats_panel.set_stages([(titles.get(k, k), self.stage_rows.get(k))
                                     for k in ("delaunay", "lepp", "final")
                                     if k in self.stage_rows])

    def clear_mesh(self) -> None:
        self.stepper.clear()
        self.set_mesh(None)

    # -- stepping ---------------------------------------------------------------------------------
    def start_stepping(self) -> bool:
        """Triangulate the geometry (constrained Delaunay) and get ready to step through its
        refinement with the settings shown; False (with a message) when that cannot be."""
        if self.busy:
            self.show_message("A run is in progress: wait for it or cancel it (Esc)")
            return False
        state = self.document.state
        if state.n_vertices < 3:
            self.show_message("Nothing to step: draw the outer boundary first (B)")
            return False
        settings = self._checked_settings()
        if settings is None:
            return False
        try:
            from meshcore.cdt import build_cdt

            cdt = build_cdt(state.geometry_to_mesh())
        except Exception as error:  # noqa: BLE001 - reported, never a crash
            self._mesh_failed(error)
            return False
        min_angle, max_area = settings
        self.mesh_state = state
        self.stepper.start(cdt, min_angle, max_area)  # shows the triangulation and the plan
        return True

    def _stepper_mesh(self, mesh) -> None:
        threshold = self.stepper.min_angle
        # The refiner's own mesh: it changes only in this thread, and this runs after every
        # change; before a run hands the refiner to the worker thread it is copied
        # (_stepper_busy), so that what is shown stays whole meanwhile.
        self.mesh = mesh
        change = self.stepper.last_change
        previous = self.mesh_data
        if self.preparer.is_pending(previous):
            if change is not None and previous is not None and previous.key is not None \
                    and change.from_key == previous.key:
                # A step from the snapshot being prepared, which after_change patches in
                # place: its preparation is finished (waited for) and shown first.
                self.preparer.finish()
            else:
                self.preparer.discard()
                self._when_shown = []
        # Only the triangles the step changed are recomputed and redrawn (issue 15).
        self.mesh_data = MeshData.after_change(previous, self.mesh, change,
                                               threshold if threshold > 0 else 30.0)
        self._last_peek = None  # this mesh's plan follows (peeked)
        derived = self.mesh_data.changed_from is not None
        if derived or self._show_new_mesh_data(self.mesh_data.angle_threshold):
            if derived:
                self.layers.set_mesh(self.mesh_data, self.document.state)
            self.stats_panel.set_angles(self.mesh_data.min_angles, self.mesh_data.max_angles,
                                        self.mesh_data.angle_threshold)
        self._update_outdated_mark()

    def _stepper_peek(self, event) -> None:
        self._last_peek = event
        self._show_peek(None if self._mesh_outdated() else event)

    def _show_peek(self, event) -> None:
        data = self.mesh_data
        if data is None or event is None:
            self.layers.set_step(None)
            return
        self.layers.set_step(event, data.points, data.triangles)

    def _stepper_stats(self, stats) -> None:
        """The table during stepping: the triangulation's row, the current mesh's (from the
        arrays just drawn), and the final row once the refinement is done."""
        from meshcore.quality import stage_row

        cdt = self.stepper.cdt
        if cdt is not None and (self._cdt_row is None or self._cdt_row[0] is not cdt
                                or self._cdt_row[1] != self.stepper.min_angle):
            self._cdt_row = (cdt, self.stepper.min_angle, stage_row(cdt,
                                                                    self.stepper.min_angle))
        self._last_stepper_stats = stats
        # From the arrays just drawn, patched per step (equal to stage_row(self.mesh)); while
        # a new mesh's angles are computed off the GUI thread, "computing..." (this runs
        # again when they are in).
        data = self.mesh_data
        if data is None:
            current = None
        elif self.preparer.is_pending(data) and not data.angles_known:
            current = self._computing_row()
        else:
            current = data.stage_row(self.stepper.min_angle)
        n, done, lepp_row = stats.get("n_inserted", 0), stats.get("done"), stats.get("lepp_row")
        titles = {"delaunay": "Delaunay", "lepp": "Lepp-Delaunay", "final": "Final"}
        if lepp_row is None:
            # In the Lepp stage (or a refinement without the postprocess).
            self.stage_rows = {"delaunay": self._cdt_row[2] if self._cdt_row else None,
                               "lepp": current, "final": current if done else None}
            if not done:
                titles["lepp"] = f"Lepp, step {n}"
        else:
            self.stage_rows = {"delaunay": self._cdt_row[2] if self._cdt_row else None,
                               "lepp": lepp_row, "final": current}
            if not done:
                titles["final"] = f"Obtuse, step {n}"
        self.inserted = dict(stats.get("inserted") or {})
        self._show_rows(titles)
        self.stats_panel.set_cases(self.inserted)

    def _stepper_busy(self, busy: bool) -> None:
        refiner = self.stepper.refiner
        if busy and refiner is not None and self.mesh is refiner.mesh:
            self.mesh = self.mesh.copy()
        self._set_busy(busy or self.job is not None, determinate=False)

    def _stepper_progress(self, n_inserted: int, n_vertices: int) -> None:
        if not self.stepper.busy or self._mesh_outdated():
            return  # a run that was stopped or dropped: its late reports say nothing true
        self.show_message(f"Refining: {n_inserted} points inserted, {n_vertices} vertices")

    # -- export -----------------------------------------------------------------------------------
    def export_mesh_dialog(self) -> None:
        if self.mesh is None:
            self.show_message("No mesh to export: mesh first (Ctrl+M)")
            return
        suggested = str(self.document.path.with_suffix(".vtu")) if self.document.path else ""
        path = self.dialogs.save_path("Export mesh", MESH_FILTER, suggested)
        if path:
            path, added = with_suffix(path, MESH_FILTER)
            if self.export_mesh(path) and added:
                self.show_message(f"Mesh written to {path} ({added} added: no extension was "
                                  "given)")

    def export_mesh(self, path) -> bool:
        if self.mesh is None:
            self.show_message("No mesh to export: mesh first (Ctrl+M)")
            return False
        if self._mesh_outdated():
            self.show_message("The mesh is out of date (the geometry changed): mesh again "
                              "(Ctrl+M) before exporting it")
            return False
        try:
            from meshcore.io import write_mesh

            stats = None
            if self.stage_rows:
                stats = {"stages": {k: r for k, r in self.stage_rows.items() if r},
                         "inserted": self.inserted}
            write_mesh(self.mesh, path, geometry=self.document.state.to_geometry(),
                       stats=stats)
        except (InputError, OSError, ImportError, ValueError) as error:
            self.show_message(f"Cannot export the mesh: {error}")
            self.dialogs.error("Cannot export the mesh", str(error))
            return False
        self.show_message(f"Mesh written to {path}")
        return True

    def export_view_dialog(self, kind: str) -> None:
        filters = {"png": "PNG image (*.png)", "svg": "SVG drawing (*.svg)"}
        path = self.dialogs.save_path(f"Export view as {kind.upper()}", filters[kind])
        if path:
            if pathlib.Path(path).suffix.lower() != "." + kind:
                path += "." + kind
            self.export_view(path)

    def record_dialog(self) -> bool:
        """File > Record steps... (app/record.py)."""
        from .record import record_from_window

        return record_from_window(self)

    def export_view(self, path) -> bool:
        path = os.fspath(path)
        self.preparer.finish()  # the mesh on screen, not the one before it
        try:
            if path.lower().endswith(".svg"):
                self._export_svg(path)
            else:
                exporter = pg.exporters.ImageExporter(self.canvas.plotItem)
                exporter.parameters()["width"] = max(1, int(self.canvas.width() * 2))
                exporter.export(path)
        except OSError as error:
            self.show_message(f"Cannot export the view: {error}")
            return False
        self.show_message(f"View written to {path}")
        return True

    def _export_svg(self, path: str) -> None:
        """The plot as vector graphics. pyqtgraph's SVGExporter cannot parse the SVG that Qt
        writes for plain path items (it fails on them), so Qt's own generator paints the view.

        Three things make that SVG line up, load cleanly and look like the view: the
        generator's resolution is the canvas's (the axes are replayed from a QPicture, which
        QSvgGenerator's default 72 dpi scales by 72/96: a matrix(0.75, ...) on every axis
        item), and empty path items
        (a layer with nothing to show) are hidden while painting (Qt writes them as
        ``d=""``, which QtSvg then reports as "Invalid path data"), and scatter items paint in
        pyqtgraph's export mode (see below)."""
        from PySide6 import QtSvg

        generator = QtSvg.QSvgGenerator()
        generator.setFileName(path)
        size = self.canvas.viewport().size()
        generator.setSize(size)
        generator.setViewBox(QtCore.QRect(QtCore.QPoint(0, 0), size))
        generator.setResolution(self.canvas.logicalDpiX())
        generator.setTitle(self.windowTitle())
        items = self.canvas.scene().items()
        hidden = [item for item in items if item.isVisible() and _empty_path(item)]
        for item in hidden:
            item.setVisible(False)
        # Scatter items otherwise stamp their symbols from an atlas with drawPixmapFragments,
        # which QSvgGenerator writes as the whole atlas at every point; in export mode they
        # draw each symbol as vector paths.
        scatters = [item for item in items if isinstance(item, pg.ScatterPlotItem)]
        painter = QtGui.QPainter(generator)
        for item in scatters:
            item.setExportMode(True, {"antialias": True, "resolutionScale": 1.0,
                                      "painter": painter})
        try:
            self.canvas.render(painter)
        finally:
            painter.end()
            for item in hidden:
                item.setVisible(True)
            for item in scatters:
                item.setExportMode(False)
        if not os.path.exists(path):
            raise OSError(f"could not write {path}")

    def save_screenshot(self, path, size=(1280, 800)) -> bool:
        """Render the whole window at ``size`` pixels into a PNG (a new mesh being prepared
        off the GUI thread is waited for: the picture shows the mesh, not the one before)."""
        self.preparer.finish()
        self.resize(*size)
        app = QtWidgets.QApplication.instance()
        for _ in range(3):
            app.processEvents()
        image = self.grab()
        if image.size() != QtCore.QSize(*size):
            image = image.scaled(*size)
        return image.save(os.fspath(path), "PNG")

