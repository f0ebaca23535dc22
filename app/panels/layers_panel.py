"""A checkbox per layer, each followed by its legend (a swatch and a label per entry)."""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

from ..layers import LAYERS

SWATCH = 14
HATCHES = {"hatch": QtCore.Qt.BrushStyle.BDiagPattern, "xhatch": QtCore.Qt.BrushStyle.FDiagPattern,
           "cross": QtCore.Qt.BrushStyle.DiagCrossPattern}


def swatch(color: str, style: str) -> QtGui.QPixmap:
    pix = QtGui.QPixmap(SWATCH * 2, SWATCH)
    pix.fill(QtCore.Qt.GlobalColor.transparent)
    painter = QtGui.QPainter(pix)
    painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
    c = QtGui.QColor(color)
    if style in HATCHES:
        painter.setBrush(QtGui.QBrush(c, HATCHES[style]))
        painter.setPen(QtGui.QPen(c.darker(130), 1))
        painter.drawRect(3, 2, SWATCH * 2 - 6, SWATCH - 4)
    elif style == "fill":
        painter.setBrush(c)
        painter.setPen(QtGui.QPen(c.darker(130), 1))
        painter.drawRect(3, 2, SWATCH * 2 - 6, SWATCH - 4)
    elif style == "point":
        painter.setBrush(c)
        painter.setPen(QtGui.QPen(QtGui.QColor("#212529"), 1))
        painter.drawEllipse(QtCore.QPointF(SWATCH, SWATCH / 2), 4.5, 4.5)
    else:
        p = QtGui.QPen(c, 2.5)
        if style == "dash":
            p.setStyle(QtCore.Qt.PenStyle.DashLine)
        painter.setPen(p)
        painter.drawLine(2, SWATCH // 2, SWATCH * 2 - 2, SWATCH // 2)
    painter.end()
    return pix


class LayersPanel(QtWidgets.QScrollArea):
    """Emits ``toggled(key, visible)``; rebuilds itself when the stack's legends change."""

    toggled = QtCore.Signal(str, bool)

    def __init__(self, stack, parent=None):
        super().__init__(parent)
        self.stack = stack
        self.setWidgetResizable(True)
        self._checkboxes: dict[str, QtWidgets.QCheckBox] = {}
        # Rebuilt once per turn of the event loop, however many legends changed in it
        # (opening a file changes three: tens of milliseconds each).
        self._refresh_timer = QtCore.QTimer(self)
        self._refresh_timer.setSingleShot(True)
        self._refresh_timer.setInterval(0)
        self._refresh_timer.timeout.connect(self.refresh)
        self.refresh()
        stack.legendChanged.connect(self._refresh_timer.start)

    @property
    def checkboxes(self) -> dict[str, QtWidgets.QCheckBox]:
        """The layers' check boxes (as the panel is once its pending rebuild is done)."""
        if self._refresh_timer.isActive():
            self.refresh()
        return self._checkboxes

    def refresh(self) -> None:
        self._refresh_timer.stop()
        body = QtWidgets.QWidget()
        layout = QtWidgets.QVBoxLayout(body)
        layout.setContentsMargins(6, 6, 6, 6)
        layout.setSpacing(2)
        self._checkboxes = {}
        # In the registry's panel order (app.layers.LAYERS).
        for key in (spec.key for spec in sorted(LAYERS, key=lambda spec: spec.panel_order)):
            layer = self.stack.layers[key]
            box = QtWidgets.QCheckBox(layer.title)
            box.setChecked(layer.visible)
            box.toggled.connect(lambda on, k=key: self.toggled.emit(k, on))
            layout.addWidget(box)
            self._checkboxes[key] = box
            for entry in (layer.legend if self.stack.has_content(key) else []):
                row = QtWidgets.QHBoxLayout()
                row.setContentsMargins(22, 0, 0, 0)
                icon = QtWidgets.QLabel()
                icon.setPixmap(swatch(entry.color, entry.style))
                row.addWidget(icon)
                text = QtWidgets.QLabel(entry.label)
                text.setStyleSheet("color: #444;")
                row.addWidget(text, 1)
                layout.addLayout(row)
        layout.addStretch(1)
        old = self.takeWidget()
        if old is not None:
            old.deleteLater()
        self.setWidget(body)
