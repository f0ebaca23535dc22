"""A checkbox per layer, each followed by its legend (a swatch and a label per entry)."""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

from ..layers import LAYERS

SWATCH = 14
HATCHES = {"hatch": QtCore.Qt.BrushStyle.BDiagPattern, "xhatch": QtCore.Qt.BrushStyle.FDiagPattern,
           "cross": QtCore.Qt.BrushStyle.DiagCrossPattern}


LINE_STYLES = {"dash": QtCore.Qt.PenStyle.DashLine, "dot": QtCore.Qt.PenStyle.DotLine}


def _star(centre: QtCore.QPointF, radius: float) -> QtGui.QPolygonF:
    """A five-pointed star (the marker of the point inserted next)."""
    import math

    points = []
    for i in range(10):
        r = radius if i % 2 == 0 else radius * 0.45
        angle = -math.pi / 2 + i * math.pi / 5
        points.append(QtCore.QPointF(centre.x() + r * math.cos(angle),
                                     centre.y() + r * math.sin(angle)))
    return QtGui.QPolygonF(points)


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
    elif style == "star":
        painter.setBrush(c)
        painter.setPen(QtGui.QPen(QtGui.QColor("#000000"), 1))
        painter.drawPolygon(_star(QtCore.QPointF(SWATCH, SWATCH / 2), SWATCH / 2 - 0.5))
    elif style == "path":
        # The Lepp path's dashed line is white: drawn over the Lepp's own fill, as it is.
        painter.setBrush(QtGui.QColor(67, 97, 238, 140))
        painter.setPen(QtCore.Qt.PenStyle.NoPen)
        painter.drawRect(1, 1, SWATCH * 2 - 2, SWATCH - 2)
        painter.setPen(QtGui.QPen(c, 2.0, QtCore.Qt.PenStyle.DashLine))
        painter.drawLine(3, SWATCH // 2, SWATCH * 2 - 3, SWATCH // 2)
    else:
        p = QtGui.QPen(c, 2.5)
        if style in LINE_STYLES:
            p.setStyle(LINE_STYLES[style])
        painter.setPen(p)
        painter.drawLine(2, SWATCH // 2, SWATCH * 2 - 2, SWATCH // 2)
    painter.end()
    return pix


class LayersPanel(QtWidgets.QScrollArea):
    """Emits ``toggled(key, visible)``; updates itself when the stack's legends change: a
    layer's legend rows are rebuilt only when its entries changed, and shown or hidden as
    the layer has content (Back after a run to the end gives the step layer content again:
    rebuilding the whole panel for that took 60 to 90 ms at any mesh size)."""

    toggled = QtCore.Signal(str, bool)

    def __init__(self, stack, parent=None):
        super().__init__(parent)
        self.stack = stack
        self.setWidgetResizable(True)
        body = QtWidgets.QWidget()
        self._layout = QtWidgets.QVBoxLayout(body)
        self._layout.setContentsMargins(6, 6, 6, 6)
        self._layout.setSpacing(2)
        self._checkboxes: dict[str, QtWidgets.QCheckBox] = {}
        # Per layer: (its legend's entries, the widget showing them).
        self._legends: dict[str, tuple[tuple, QtWidgets.QWidget]] = {}
        # In the registry's panel order (app.layers.LAYERS).
        for key in (spec.key for spec in sorted(LAYERS, key=lambda spec: spec.panel_order)):
            layer = self.stack.layers[key]
            box = QtWidgets.QCheckBox(layer.title)
            box.setChecked(layer.visible)
            box.toggled.connect(lambda on, k=key: self.toggled.emit(k, on))
            self._layout.addWidget(box)
            self._checkboxes[key] = box
            legend = QtWidgets.QWidget()
            self._layout.addWidget(legend)
            self._legends[key] = ((), legend)
        self._layout.addStretch(1)
        self.setWidget(body)
        # Updated once per turn of the event loop, however many legends changed in it.
        self._refresh_timer = QtCore.QTimer(self)
        self._refresh_timer.setSingleShot(True)
        self._refresh_timer.setInterval(0)
        self._refresh_timer.timeout.connect(self.refresh)
        self.refresh()
        stack.legendChanged.connect(self._refresh_timer.start)

    @property
    def checkboxes(self) -> dict[str, QtWidgets.QCheckBox]:
        """The layers' check boxes (as the panel is once its pending update is done)."""
        if self._refresh_timer.isActive():
            self.refresh()
        return self._checkboxes

    def refresh(self) -> None:
        self._refresh_timer.stop()
        for key, box in self._checkboxes.items():
            layer = self.stack.layers[key]
            if box.isChecked() != layer.visible:
                blocked = box.blockSignals(True)
                box.setChecked(layer.visible)
                box.blockSignals(blocked)
            entries = tuple((e.label, e.color, e.style) for e in layer.legend)
            shown, legend = self._legends[key]
            if entries != shown:
                new = _legend_widget(entries)
                self._layout.replaceWidget(legend, new)
                legend.deleteLater()
                legend = new
                self._legends[key] = (entries, legend)
            legend.setVisible(bool(entries) and self.stack.has_content(key))

    def legend_labels(self, key: str) -> list[str]:
        """The labels of the legend rows shown under a layer (none when hidden)."""
        entries, legend = self._legends[key]
        return [label for label, _, _ in entries] if not legend.isHidden() else []


def _legend_widget(entries: tuple) -> QtWidgets.QWidget:
    """A swatch and a label per legend entry (label, colour, style)."""
    widget = QtWidgets.QWidget()
    layout = QtWidgets.QVBoxLayout(widget)
    layout.setContentsMargins(0, 0, 0, 0)
    layout.setSpacing(2)
    for label, color, style in entries:
        row = QtWidgets.QHBoxLayout()
        row.setContentsMargins(22, 0, 0, 0)
        icon = QtWidgets.QLabel()
        icon.setPixmap(swatch(color, style))
        row.addWidget(icon)
        text = QtWidgets.QLabel(label)
        text.setStyleSheet("color: #444;")
        row.addWidget(text, 1)
        layout.addLayout(row)
    return widget
