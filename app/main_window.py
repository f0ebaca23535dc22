"""The main window: the canvas and its layers, the docks, and the controllers that edit,
open and save, mesh and step, and export (app/controllers/), each given in its constructor
what it drives and what it calls. The model they share has no Qt (app/model/): the document
(the geometry, its edits and undo history) and the mesh session (the mesh shown and its
statistics); the widgets are built in app/window_ui.py."""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

from . import collect, config, contacts, window_ui
from .canvas import Canvas
from .controllers.editing import EditingController
from .controllers.exporting import ExportingController
from .controllers.files import FilesController
from .controllers.meshing import MeshingController
from .dialogs import Dialogs
from .document import Document
from .layers import LayerStack
from .model.session import MeshSession
from .outdated import OutdatedMark


class MainWindow(QtWidgets.QMainWindow):
    """Signals: ``meshFinished(bool)`` after every meshing run (True when a mesh came back)."""

    meshFinished = QtCore.Signal(bool)

    def __init__(self, dialogs: Dialogs | None = None, autosave_seconds: float | None = None,
                 refiner_factory=None):
        super().__init__()
        # Cycles are collected in this thread only (see app.collect).
        self.collector = collect.collect_in_gui_thread(self)
        self.dialogs = dialogs or Dialogs(self, document_path=lambda: self.document.path)
        self.document = Document(self)
        self.session = MeshSession()

        self.canvas = Canvas(self.document)
        self.layers = LayerStack(self.canvas.view_box, self)
        self.outdated_mark = OutdatedMark(self.canvas, self.layers)
        self.setCentralWidget(self.canvas)
        window_ui.build_docks(self)
        window_ui.build_status_bar(self)
        window_ui.build_settings_boxes(self)

        self.editing = EditingController(
            self.document, self.layers, self.dialogs, self.vertex_table,
            show_message=self.show_message, geometry_edited=self._geometry_edited,
            show_vertex=self._show_vertex,
            name_segments=lambda extra: contacts.name_selected_segments(self, extra=extra),
            parent=self)
        self.meshing = MeshingController(
            self.document, self.session, self.layers, self.stats_panel, self.outdated_mark,
            settings=self.mesh_settings, checked_settings=self.checked_settings,
            show_message=self.show_message, show_busy=self._show_busy,
            show_progress=self._show_progress, problems=lambda: self.editing.problems,
            repairs=lambda: self.editing.repairs, finished=self.meshFinished.emit,
            refiner_factory=refiner_factory, after_paint=self.canvas.after_next_paint,
            parent=self)
        self.stepper = self.meshing.stepper
        self.files = FilesController(
            self.document, self.dialogs, show_message=self.show_message,
            fit_view=self.canvas.fit, drop_drawings=self.editing.drop_drawings,
            clear_mesh=self.meshing.clear_mesh, start_stepping=self.meshing.start_stepping,
            mark_read_repairs=self.editing.mark_read_repairs,
            problems_found=lambda: bool(self.editing.problems),
            recheck=self.editing.document_changed, recent_changed=self.rebuild_recent_menu,
            set_tool=self.set_tool,
            autosave_seconds=autosave_seconds, parent=self)
        self.exporting = ExportingController(
            self, self.session, self.document, self.dialogs, self.canvas,
            show_message=self.show_message, is_outdated=self.meshing.is_outdated,
            finish_preparation=self.meshing.preparer.finish, parent=self)
        window_ui.build_actions(self)
        window_ui.build_menus_and_toolbars(self)

        self.cancel_button.clicked.connect(self.meshing.cancel)
        self.max_area_box.invalid.connect(self.show_message)
        self.max_area_box.accepted.connect(self.show_message)
        self.min_angle_box.clamped.connect(self._angle_clamped)
        # Enter in a box is the end of it: the canvas takes the keys again, so that the next
        # Ctrl+Z undoes an edit (in the box it undid the typing, turning 0.002 into a refused
        # 0 while a run went on), and the tools' keys reach the canvas.
        self.min_angle_box.returnPressed.connect(self._typing_done)
        self.max_area_box.returnPressed.connect(self._typing_done)
        self.max_area_box.valueChanged.connect(
            lambda _v: self.meshing.settings_changed("max area"))
        self.max_area_box.editingFinished.connect(self._area_edited)
        self.min_angle_box.valueChanged.connect(
            lambda _v: self.meshing.settings_changed("min angle"))
        self.variant_box.currentIndexChanged.connect(
            lambda _i: self.meshing.settings_changed("variant"))
        self.document.changed.connect(self.editing.document_changed)
        self.document.pathChanged.connect(self._update_title)
        self.document.dirtyChanged.connect(lambda _dirty: self._update_title())
        self.canvas.mouseMoved.connect(self._show_coordinates)
        self.canvas.mouseMoved.connect(self.layers.hover)
        self.layers.message.connect(self.show_message)

        self.resize(1280, 800)
        self.editing.document_changed()
        self._update_title()
        self.set_tool("select")
        self.canvas.fit()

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

    def _show_busy(self, busy: bool, determinate: bool) -> None:
        self.progress.setRange(0, 1000 if determinate else 0)
        self.progress.setValue(0)
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        self.cancel_action.setEnabled(busy)
        self.mesh_action.setEnabled(not busy)

    def _show_progress(self, fraction: float) -> None:
        self.progress.setValue(int(1000 * max(0.0, min(1.0, fraction))))

    def _show_vertex(self, i: int) -> None:
        self.docks["vertices"].raise_()
        self.vertex_table.selectRow(i)

    def _geometry_edited(self) -> None:
        self.meshing.geometry_edited()
        self.stepper.update_enabled()

    # -- tools ------------------------------------------------------------------------------
    def set_tool(self, key: str) -> None:
        previous = self.canvas.tool
        tools = self.editing.tools
        self.tool_actions[key].setChecked(True)
        self.canvas.set_tool(tools[key])
        pending = getattr(previous, "pending", lambda: "")() if previous is not None else ""
        if pending and previous is not tools[key]:
            back = self.tool_actions[previous.name]
            # The new tool's own drawing, if it has one, is said too (this message replaces
            # its "Going on with ...").
            own = getattr(tools[key], "pending", lambda: "")()
            self.show_message(f"{self.tool_actions[key].text()} tool"
                              + (f", going on with {own}" if own else "")
                              + f". Kept {pending}: {back.text()} "
                              f"({back.shortcut().toString()}) goes on with it, Esc there "
                              "drops it")

    def snap_changed(self) -> None:
        self.canvas.snap_to_grid = self.snap_grid_action.isChecked()
        self.canvas.snap_to_vertices = self.snap_vertex_action.isChecked()
        self.canvas.snap_to_segments = self.snap_segment_action.isChecked()

    # -- settings ---------------------------------------------------------------------------
    def mesh_settings(self) -> tuple[float, float | None, str]:
        """(min angle, max area or None, variant)."""
        max_area = self.max_area_box.value()
        return (self.min_angle_box.value(), (max_area if max_area > 0 else None),
                self.variant_box.currentData())

    def checked_settings(self) -> tuple[float, float | None, str] | None:
        """The settings, or None (with the reason in the status bar) while the max area box
        holds text it refused."""
        if self.max_area_box.error:
            self.show_message(f"Max area refused: {self.max_area_box.error}; fix it first")
            self.max_area_box.setFocus()
            return None
        return self.mesh_settings()

    def _typing_done(self) -> None:
        if not self.max_area_box.error:  # refused text keeps the focus, to be put right
            self.canvas.setFocus()

    def _angle_clamped(self, text: str) -> None:
        note = self.meshing.settings_note("min angle")
        self.show_message(f"{text}. {note}" if note else text)

    def _area_edited(self) -> None:
        if self.max_area_box.error:
            self.show_message(f"Max area refused: {self.max_area_box.error}")

    # -- recent files -----------------------------------------------------------------------
    def rebuild_recent_menu(self, files: list[str] | None = None) -> None:
        self.recent_menu.clear()
        files = config.recent_files() if files is None else files
        for f in files:
            self.recent_menu.addAction(f, lambda p=f: self.files.open_path_when_ready(p))
        if files:
            self.recent_menu.addSeparator()
            self.recent_menu.addAction("Clear", self.files.clear_recent)
        self.recent_menu.setEnabled(bool(files))

    def closeEvent(self, event: QtGui.QCloseEvent) -> None:
        if not self.files.close():
            event.ignore()
            return
        self.meshing.shutdown()
        event.accept()
