"""The main window's widgets, actions, menus and toolbars, built onto the window (as Qt
Designer's setupUi does): docks, the status bar and the settings boxes first (the controllers
are given them), then the actions, which call the controllers, and the menus and toolbars
that hold them."""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

from meshcore.io import GEOMETRY_READERS

from . import contacts
from .controllers.files import example_names
from .controllers.meshing import VARIANT_NAMES
from .panels import LayersPanel, StatisticsPanel, VertexTable
from .widgets import AngleBox, AreaBox, ElidedLabel, make_action

TOOL_LABELS = {"select": ("Select", "S", "Select, move (drag) and delete items"),
               "outer": ("Outer boundary", "B", "Draw the outer boundary polygon"),
               "hole": ("Hole", "H", "Draw a hole (its seed is placed for you)"),
               "interface": ("Interface", "I", "Draw a material interface (open or closed)"),
               "region": ("Region", "R", "Place a region seed: material id, name, colour"),
               "insert": ("Insert vertex", "V", "Insert a vertex on a segment")}


def unique_keys(*keys) -> list[QtGui.QKeySequence]:
    """Key sequences for setShortcuts: standard keys expanded, each sequence once."""
    out: list[QtGui.QKeySequence] = []
    for key in keys:
        sequences = (QtGui.QKeySequence.keyBindings(key)
                     if isinstance(key, QtGui.QKeySequence.StandardKey)
                     else [QtGui.QKeySequence(key)])
        out.extend(q for q in sequences if not q.isEmpty() and q not in out)
    return out


def build_docks(window) -> None:
    window.layers_panel = LayersPanel(window.layers)
    window.layers_panel.toggled.connect(window.layers.show_layer)
    window.stats_panel = StatisticsPanel()
    window.vertex_table = VertexTable()
    window.docks = {}
    for key, title, widget in (("layers", "Layers", window.layers_panel),
                               ("statistics", "Statistics", window.stats_panel),
                               ("vertices", "Vertices", window.vertex_table)):
        dock = QtWidgets.QDockWidget(title, window)
        dock.setObjectName(f"dock-{key}")
        dock.setWidget(widget)
        window.addDockWidget(QtCore.Qt.DockWidgetArea.RightDockWidgetArea, dock)
        window.docks[key] = dock
    window.tabifyDockWidget(window.docks["statistics"], window.docks["vertices"])
    window.docks["statistics"].raise_()
    window.resizeDocks([window.docks["layers"], window.docks["statistics"]], [380, 380],
                       QtCore.Qt.Orientation.Horizontal)
    window.resizeDocks([window.docks["layers"], window.docks["statistics"]], [390, 410],
                       QtCore.Qt.Orientation.Vertical)


def build_status_bar(window) -> None:
    bar = window.statusBar()
    # Elided with the whole text in its tooltip: a step's description can be longer than
    # the window is wide.
    window.message_label = ElidedLabel()
    # A new message must not re-lay out the window (one arrives with every step).
    window.message_label.setSizePolicy(QtWidgets.QSizePolicy.Policy.Ignored,
                                       QtWidgets.QSizePolicy.Policy.Preferred)
    window.message_label.setTextInteractionFlags(
        QtCore.Qt.TextInteractionFlag.TextSelectableByMouse)
    bar.addWidget(window.message_label, 1)
    window.progress = QtWidgets.QProgressBar()
    window.progress.setRange(0, 1000)
    window.progress.setFixedWidth(160)
    window.progress.setVisible(False)
    window.cancel_button = QtWidgets.QPushButton("Cancel")
    window.cancel_button.setVisible(False)
    bar.addPermanentWidget(window.progress)
    bar.addPermanentWidget(window.cancel_button)
    window.coords_label = QtWidgets.QLabel("x, y")
    window.coords_label.setMinimumWidth(190)
    bar.addPermanentWidget(window.coords_label)


# The variant box's entries: what it shows, and the variant (meshcore.options.VARIANTS).
VARIANT_CHOICES = tuple((name, variant) for variant, name in VARIANT_NAMES.items())


def build_settings_boxes(window) -> None:
    """The meshing settings: min angle and max area (on the meshing toolbar)."""
    window.min_angle_box = AngleBox()
    window.min_angle_box.setRange(0.0, 40.0)
    window.min_angle_box.setDecimals(1)
    window.min_angle_box.setSuffix("\N{DEGREE SIGN}")
    window.min_angle_box.setValue(30.0)
    window.min_angle_box.setToolTip("Smallest angle wanted (0: the plain constrained "
                                    "Delaunay triangulation)")
    window.max_area_box = AreaBox()
    window.max_area_box.setFixedWidth(84)
    window.variant_box = QtWidgets.QComboBox()
    for text, variant in VARIANT_CHOICES:
        window.variant_box.addItem(text, variant)
    window.variant_box.setToolTip("The algorithm: ours (Lepp-centroid, off-centres for the "
                                  "worst triangles, taken worst first, a postprocess that keeps "
                                  "the angle threshold), or the paper's as written (terminal-"
                                  "edge midpoints, section 5's constructions at midpoints, no "
                                  "Lepp refinement during the postprocess)")


def build_actions(window) -> None:
    """The actions, calling the controllers (window.editing, files, meshing, exporting)."""
    sp = QtWidgets.QStyle.StandardPixmap
    keys = QtGui.QKeySequence.StandardKey
    files, editing = window.files, window.editing
    meshing, exporting = window.meshing, window.exporting

    def action(*args, **kwargs):
        return make_action(window, *args, **kwargs)

    window.new_action = action("&New", files.new_document, keys.New, "Start an empty "
                               "geometry", icon=sp.SP_FileIcon)
    window.open_action = action("&Open...", files.open_dialog, keys.Open,
                                "Open a geometry: " + ", ".join(GEOMETRY_READERS),
                                icon=sp.SP_DialogOpenButton)
    window.save_action = action("&Save", files.save, keys.Save, "Save the geometry",
                                icon=sp.SP_DialogSaveButton)
    window.save_as_action = action("Save &As...", files.save_as, keys.SaveAs)
    window.export_mesh_action = action("Export &mesh...", exporting.export_mesh_dialog,
                                       tip="Write the mesh (.vtu, .msh, .ele, .json)")
    window.export_png_action = action("Export view as &PNG...",
                                      lambda: exporting.export_view_dialog("png"))
    window.export_svg_action = action("Export view as S&VG...",
                                      lambda: exporting.export_view_dialog("svg"))
    window.record_action = action(
        "&Record steps...", exporting.record_dialog, "Ctrl+Shift+R",
        "Record the steps from here to a chosen step, or to the end of the phase, as an "
        "animation (GIF, animated PNG, MP4) with each step's description as a caption")
    window.quit_action = action("&Quit", window.close, keys.Quit)
    window.undo_action, window.redo_action = window.document.undo_actions(window)
    window.undo_action.setShortcut(keys.Undo)
    window.undo_action.setIcon(window.style().standardIcon(sp.SP_ArrowBack))
    # Ctrl+Shift+Z and Ctrl+Y whatever the platform's standard key (Ctrl+Y alone on
    # some), as the drawing programs people know have it.
    window.redo_action.setShortcuts(unique_keys(keys.Redo, "Ctrl+Shift+Z", "Ctrl+Y"))
    window.redo_action.setIcon(window.style().standardIcon(sp.SP_ArrowForward))
    window.delete_action = action("&Delete", editing.delete_selection, keys.Delete,
                                  "Delete the selected items")
    window.region_props_action = action("Region &properties...", editing.edit_selected_region)
    window.snap_grid_action = action("Snap to &grid", window.snap_changed, "Ctrl+G",
                                     checkable=True)
    window.snap_vertex_action = action("Snap to &vertices", window.snap_changed,
                                       checkable=True)
    window.snap_segment_action = action("Snap to s&egments", window.snap_changed,
                                        checkable=True)
    window.snap_vertex_action.setChecked(True)
    window.snap_segment_action.setChecked(True)
    window.fit_action = action("&Fit to geometry", lambda: window.canvas.fit(), "F",
                               "Zoom to show everything")
    window.mesh_action = action("&Mesh", meshing.mesh_now, "Ctrl+M",
                                "Mesh the geometry with the settings shown: "
                                "triangulation, then refinement (Ctrl+M)")
    window.cancel_action = action("&Cancel", meshing.cancel, "Esc",
                                  "Stop the meshing or refinement run in progress")
    window.cancel_action.setEnabled(False)
    window.clear_mesh_action = action("C&lear mesh", meshing.clear_mesh)
    window.tool_group = QtGui.QActionGroup(window)
    window.tool_actions = {}
    for key, (text, shortcut, tip) in TOOL_LABELS.items():
        a = action(text, lambda _=False, k=key: window.set_tool(k), shortcut, tip,
                   checkable=True)
        window.tool_group.addAction(a)
        window.tool_actions[key] = a


def build_menus_and_toolbars(window) -> None:
    menu = window.menuBar()
    file_menu = menu.addMenu("&File")
    file_menu.addActions([window.new_action, window.open_action])
    window.examples_menu = file_menu.addMenu("Open &example")
    for name in example_names():
        window.examples_menu.addAction(
            name, lambda n=name: window.files.open_example_when_ready(n))
    window.recent_menu = file_menu.addMenu("Open &recent")
    window.rebuild_recent_menu()
    file_menu.addSeparator()
    file_menu.addActions([window.save_action, window.save_as_action])
    file_menu.addSeparator()
    file_menu.addActions([window.export_mesh_action, window.export_png_action,
                          window.export_svg_action, window.record_action])
    file_menu.addSeparator()
    file_menu.addAction(window.quit_action)
    edit_menu = menu.addMenu("&Edit")
    edit_menu.addActions([window.undo_action, window.redo_action, window.delete_action,
                          window.region_props_action, contacts.install(window)])
    edit_menu.addSeparator()
    edit_menu.addActions([window.snap_grid_action, window.snap_vertex_action,
                          window.snap_segment_action])
    tools_menu = menu.addMenu("&Tools")
    tools_menu.addActions(list(window.tool_actions.values()))
    mesh_menu = menu.addMenu("&Mesh")
    mesh_menu.addActions([window.mesh_action, window.cancel_action, window.clear_mesh_action])
    stepper = window.stepper
    step_menu = menu.addMenu("&Step")
    step_menu.addActions(stepper.actions)
    step_menu.addSeparator()
    step_menu.addAction(window.record_action)
    view_menu = menu.addMenu("&View")
    view_menu.addAction(window.fit_action)
    for dock in window.docks.values():
        view_menu.addAction(dock.toggleViewAction())

    files = window.addToolBar("File")
    files.setObjectName("toolbar-file")
    # Icons only: the undo action's text names the edit ("Undo Place region").
    files.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonIconOnly)
    files.addActions([window.new_action, window.open_action, window.save_action])
    files.addSeparator()
    files.addActions([window.undo_action, window.redo_action])
    tools = QtWidgets.QToolBar("Tools")
    tools.setObjectName("toolbar-tools")
    tools.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonTextOnly)
    tools.addActions(list(window.tool_actions.values()))
    tools.addSeparator()
    tools.addActions([window.snap_grid_action, window.snap_vertex_action,
                      window.snap_segment_action])
    window.addToolBar(QtCore.Qt.ToolBarArea.LeftToolBarArea, tools)
    meshing = window.addToolBar("Meshing")
    meshing.setObjectName("toolbar-mesh")
    meshing.setToolButtonStyle(QtCore.Qt.ToolButtonStyle.ToolButtonTextBesideIcon)
    for text, box in (("min angle", window.min_angle_box), ("max area", window.max_area_box),
                      ("variant", window.variant_box)):
        meshing.addWidget(toolbar_label(text))
        meshing.addWidget(box)
    meshing.addAction(window.mesh_action)
    meshing.addSeparator()
    meshing.addActions(stepper.actions)
    meshing.addWidget(stepper.speed)
    meshing.addWidget(stepper.speed_label)
    window.meshing_toolbar = meshing
    # Play reads Pause while playing: its button is as wide as the wider of the two, so that
    # the buttons after it stay where they were (a second click on the same place pauses,
    # rather than hitting Reset or Step that moved there).
    play_action = stepper.play_action
    shown = play_action.text()
    widths = []
    for text in ("Play", "Pause"):
        play_action.setText(text)
        widths.append(meshing.widgetForAction(play_action).sizeHint().width())
    play_action.setText(shown)
    meshing.widgetForAction(play_action).setMinimumWidth(max(widths))


def toolbar_label(text: str) -> QtWidgets.QLabel:
    """A label before a box on a toolbar: its room from margins, not from spaces in the text
    (the meshing toolbar fits a 1280-pixel window with its speed slider and rate)."""
    label = QtWidgets.QLabel(text)
    label.setContentsMargins(4, 0, 2, 0)
    return label
