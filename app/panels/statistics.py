"""The paper's table per stage, inserted points per case, and the angle histogram."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtWidgets

DASH = "\N{EM DASH}"
# Columns of the paper's tables 1-4.
COLUMNS = [("vertices", "vertices"), ("triangles", "triangles"),
           ("min_angle", "min angle"), ("mean_min_angle", "avg min angle"),
           ("max_angle", "max angle"), ("mean_max_angle", "avg max angle"),
           ("boundary_obtuse", "b-obtuse triangles")]


def quality_stage_row(mesh, min_angle: float = 30.0):
    """``meshcore.quality.stage_row`` of a mesh, or None when that is unavailable."""
    try:
        from meshcore import quality

        return quality.stage_row(mesh, min_angle=min_angle)
    except (ImportError, AttributeError, TypeError):
        return None


def _number(value) -> str:
    return DASH if value is None else (f"{value:.2f}" if isinstance(value, float) else str(value))


def _cell(row, key) -> str:
    """A cell as the paper prints it: "improvable - constrained" where a stage has triangles
    whose small angle is an input angle (see meshcore.quality)."""
    if not isinstance(row, dict) or row.get(key) is None and key not in row:
        return DASH
    text = _number(row.get(key))
    constrained = row.get("constrained")
    if constrained:
        if key == "triangles":
            text += f" ({constrained.get('triangles')})"
        elif key in constrained:
            text += " - " + _number(constrained.get(key))
    return text


class StatisticsPanel(QtWidgets.QWidget):
    def __init__(self, parent=None):
        super().__init__(parent)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        self.table = QtWidgets.QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels([title for _, title in COLUMNS])
        self.table.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.horizontalHeader().setSectionResizeMode(
            QtWidgets.QHeaderView.ResizeMode.ResizeToContents)
        self.table.setMaximumHeight(110)
        layout.addWidget(QtWidgets.QLabel("Quality per stage (as in the paper's tables)"))
        layout.addWidget(self.table)
        self.cases = QtWidgets.QTableWidget(0, 2)
        self.cases.setHorizontalHeaderLabels(["case", "inserted points"])
        self.cases.horizontalHeader().setStretchLastSection(True)
        self.cases.setMaximumHeight(80)
        self.cases.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
        layout.addWidget(QtWidgets.QLabel("Inserted points per case"))
        layout.addWidget(self.cases)
        self.histogram = pg.PlotWidget(background="w")
        self.histogram.setMinimumHeight(150)
        self.histogram.setLabel("bottom", "angle", units="\N{DEGREE SIGN}")
        self.histogram.setLabel("left", "triangles")
        self.histogram.addLegend(offset=(-5, 5))
        self.histogram.setMouseEnabled(x=False, y=False)
        self.histogram.getAxis("left").enableAutoSIPrefix(False)
        self.histogram.setXRange(0, 180, padding=0.02)
        self.histogram.hideButtons()
        self.min_curve = self.histogram.plot([0, 1], [0], stepMode="center", fillLevel=0,
                                             brush=(0, 119, 182, 120), pen=pg.mkPen("#0077b6"),
                                             name="min angle")
        self.max_curve = self.histogram.plot([0, 1], [0], stepMode="center", fillLevel=0,
                                             brush=(208, 0, 0, 90), pen=pg.mkPen("#d00000"),
                                             name="max angle")
        dash, dot = QtCore.Qt.PenStyle.DashLine, QtCore.Qt.PenStyle.DotLine
        self.threshold_line = pg.InfiniteLine(30, pen=pg.mkPen("#555", style=dash))
        self.right_line = pg.InfiniteLine(90, pen=pg.mkPen("#999", style=dot))
        self.histogram.addItem(self.threshold_line)
        self.histogram.addItem(self.right_line)
        layout.addWidget(QtWidgets.QLabel("Angle histogram"))
        layout.addWidget(self.histogram, 1)
        self.histogram_data: dict = {}
        self.rows: list[tuple[str, object]] = []
        self.set_angles(None, None)

    def set_stages(self, stages: list[tuple[str, object]]) -> None:
        """stages: (name, row) with row a stage_row result (dict or object), or None."""
        self.rows = stages
        self.table.setRowCount(len(stages))
        self.table.setVerticalHeaderLabels([name for name, _ in stages])
        for r, (_, row) in enumerate(stages):
            for c, (key, _) in enumerate(COLUMNS):
                self.table.setItem(r, c, QtWidgets.QTableWidgetItem(_cell(row, key)))

    def set_cases(self, counts: dict[str, int] | None) -> None:
        counts = counts or {}
        self.cases.setRowCount(len(counts))
        for r, (case, n) in enumerate(sorted(counts.items())):
            self.cases.setItem(r, 0, QtWidgets.QTableWidgetItem(str(case)))
            self.cases.setItem(r, 1, QtWidgets.QTableWidgetItem(str(n)))

    def set_angles(self, min_angles, max_angles, threshold: float = 30.0) -> None:
        edges = np.arange(0, 181, 2.5)
        if min_angles is None or not len(min_angles):
            self.min_curve.setData(edges, np.zeros(len(edges) - 1))
            self.max_curve.setData(edges, np.zeros(len(edges) - 1))
            self.histogram_data = {}
            self.histogram.setYRange(0, 1)
            return
        h_min, _ = np.histogram(min_angles, bins=edges)
        h_max, _ = np.histogram(max_angles, bins=edges)
        self.min_curve.setData(edges, h_min)
        self.max_curve.setData(edges, h_max)
        self.threshold_line.setValue(threshold)
        self.histogram.enableAutoRange(axis="y")
        self.histogram_data = {"edges": edges, "min": h_min, "max": h_max}
