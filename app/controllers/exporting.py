"""Exporting: the mesh to a file (its statistics with it), the view as PNG or SVG, the whole
window as a screenshot, and the steps as an animation (app/record.py)."""

from __future__ import annotations

import os
import pathlib
from collections.abc import Callable

import pyqtgraph as pg
import pyqtgraph.exporters  # noqa: F401 - registers the exporters used below
from PySide6 import QtCore, QtGui, QtWidgets

from meshcore.errors import InputError

from ..dialogs import MESH_FILTER, with_suffix
from ..model.session import MeshSession

VIEW_FILTERS = {"png": "PNG image (*.png)", "svg": "SVG drawing (*.svg)"}


def _empty_path(item) -> bool:
    """Whether a scene item is a path item with an empty path."""
    try:
        path = item.path()
    except (AttributeError, TypeError):
        return False
    return isinstance(path, QtGui.QPainterPath) and path.isEmpty()


class ExportingController(QtCore.QObject):
    """``window``: the main window (the screenshots and recordings are of it);
    ``show_message(text)``; ``is_outdated()`` whether the mesh is of a geometry since edited;
    ``finish_preparation()`` waits for a new mesh being prepared off the GUI thread (a
    picture shows the mesh, not the one before)."""

    def __init__(self, window, session: MeshSession, document, dialogs, canvas, *,
                 show_message: Callable[[str], None], is_outdated: Callable[[], bool],
                 finish_preparation: Callable[[], None], parent=None):
        super().__init__(parent)
        self.window = window
        self.session = session
        self.document = document
        self.dialogs = dialogs
        self.canvas = canvas
        self._show_message = show_message
        self._is_outdated = is_outdated
        self._finish_preparation = finish_preparation

    def export_mesh_dialog(self) -> None:
        if self.session.mesh is None:
            self._show_message("No mesh to export: mesh first (Ctrl+M)")
            return
        suggested = str(self.document.path.with_suffix(".vtu")) if self.document.path else ""
        path = self.dialogs.save_path("Export mesh", MESH_FILTER, suggested)
        if path:
            path, added = with_suffix(path, MESH_FILTER)
            if self.export_mesh(path) and added:
                self._show_message(f"Mesh written to {path} ({added} added: no extension was "
                                   "given)")

    def export_mesh(self, path) -> bool:
        if self.session.mesh is None:
            self._show_message("No mesh to export: mesh first (Ctrl+M)")
            return False
        if self._is_outdated():
            self._show_message("The mesh is out of date (the geometry changed): mesh again "
                               "(Ctrl+M) before exporting it")
            return False
        try:
            from meshcore.io import write_mesh

            write_mesh(self.session.mesh, path, geometry=self.document.state.to_geometry(),
                       stats=self.session.export_statistics())
        except (InputError, OSError, ImportError, ValueError) as error:
            self._show_message(f"Cannot export the mesh: {error}")
            self.dialogs.error("Cannot export the mesh", str(error))
            return False
        self._show_message(f"Mesh written to {path}")
        return True

    def export_view_dialog(self, kind: str) -> None:
        path = self.dialogs.save_path(f"Export view as {kind.upper()}", VIEW_FILTERS[kind])
        if path:
            if pathlib.Path(path).suffix.lower() != "." + kind:
                path += "." + kind
            self.export_view(path)

    def record_dialog(self) -> bool:
        """File > Record steps... (app/record.py)."""
        from ..record import record_from_window

        return record_from_window(self.window)

    def export_view(self, path) -> bool:
        path = os.fspath(path)
        self._finish_preparation()  # the mesh on screen, not the one before it
        try:
            if path.lower().endswith(".svg"):
                self._export_svg(path)
            else:
                exporter = pg.exporters.ImageExporter(self.canvas.plotItem)
                exporter.parameters()["width"] = max(1, int(self.canvas.width() * 2))
                exporter.export(path)
        except OSError as error:
            self._show_message(f"Cannot export the view: {error}")
            return False
        self._show_message(f"View written to {path}")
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
        generator.setTitle(self.window.windowTitle())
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
        self._finish_preparation()
        self.window.layers.draw_exactly()  # not a picture moved to a new view (a zoom)
        self.window.resize(*size)
        app = QtWidgets.QApplication.instance()
        for _ in range(3):
            app.processEvents()
        image = self.window.grab()
        if image.size() != QtCore.QSize(*size):
            image = image.scaled(*size)
        return image.save(os.fspath(path), "PNG")
