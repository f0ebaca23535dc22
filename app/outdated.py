"""The mark of a mesh that no longer matches the geometry: a veil over the mesh layers and a
banner on the canvas.

An edit (a seed placed, a vertex moved, Undo during Play or after Mesh) does not throw the
mesh or the stepping session away: the window keeps them, dims the mesh under this veil (the
edited geometry is drawn above it, undimmed) and shows the banner until the user meshes or
steps again, or until Undo/Redo brings back the geometry the mesh was made from.
"""

from __future__ import annotations

import pyqtgraph as pg
from PySide6 import QtCore, QtGui, QtWidgets

# Above every mesh layer (the highest, the mesh's constrained edges, is at 0), below the
# geometry being edited (10): the mesh dims, the edited drawing not.
VEIL_Z = 5.0
VEIL_COLOR = QtGui.QColor(255, 255, 255, 170)
BANNER_TEXT = ("Mesh out of date: the geometry changed. Mesh (Ctrl+M) meshes it again; Step "
               "starts stepping from it")
BANNER_STYLE = ("QLabel { background: #fff3bf; color: #5c3c00; border: 1px solid #e8a400; "
                "padding: 3px 6px; }")


class Veil(pg.GraphicsObject):
    """A translucent fill over whatever part of the view is shown."""

    def __init__(self):
        super().__init__()
        self.setZValue(VEIL_Z)
        self.setAcceptedMouseButtons(QtCore.Qt.MouseButton.NoButton)

    def boundingRect(self) -> QtCore.QRectF:  # noqa: N802 - Qt's name
        view = self.getViewBox()
        return view.viewRect() if view is not None else QtCore.QRectF()

    def viewRangeChanged(self) -> None:  # noqa: N802 - pyqtgraph's name
        self.prepareGeometryChange()

    def paint(self, painter, option, widget=None) -> None:
        painter.fillRect(self.boundingRect(), VEIL_COLOR)


# Mesh layers drawn above the geometry (the circumcentre markers) fade to this instead.
FADED_OPACITY = 0.3


class OutdatedMark:
    """Show or hide the veil and the banner on a canvas (``shown`` says which); the mesh
    layers of ``layers`` (a LayerStack) that lie above the veil fade meanwhile."""

    def __init__(self, canvas, layers=None):
        self.canvas = canvas
        self.layers = layers
        self.veil = Veil()
        self.veil.setVisible(False)
        canvas.view_box.addItem(self.veil, ignoreBounds=True)
        self.banner = QtWidgets.QLabel(BANNER_TEXT, canvas)
        self.banner.setStyleSheet(BANNER_STYLE)
        self.banner.setAttribute(QtCore.Qt.WidgetAttribute.WA_TransparentForMouseEvents)
        self.banner.adjustSize()
        self.banner.move(8, 8)
        self.banner.setVisible(False)
        self.shown = False

    def show(self, shown: bool) -> None:
        self.shown = bool(shown)
        self.veil.setVisible(self.shown)
        for item in self._above_veil():
            item.setOpacity(FADED_OPACITY if self.shown else 1.0)
        if self.shown:
            self.banner.adjustSize()
            self.banner.raise_()
        self.banner.setVisible(self.shown)

    def _above_veil(self) -> list:
        if self.layers is None:
            return []
        from .layers import MESH_LAYERS, Z

        return [item for key in MESH_LAYERS if Z.get(key, 0) > VEIL_Z
                for item in self.layers.layers[key].items]
