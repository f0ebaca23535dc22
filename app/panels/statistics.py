"""The paper's table per stage, inserted points per case, and the angle histogram."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtWidgets

DASH = "\N{EM DASH}"
CASE_TITLES = {"bad-angle": "an angle below the minimum", "too-large": "an area above its limit"}
# Columns of the paper's tables 1-4.
COLUMNS = [("vertices", "vertices"), ("triangles", "triangles"),
           ("min_angle", "min angle"), ("mean_min_angle", "avg min angle"),
           ("max_angle", "max angle"), ("mean_max_angle", "avg max angle"),
           ("boundary_obtuse", "b-obtuse")]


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
            text += "\N{EN DASH}" + _number(constrained.get(key))
    return text


ROW_HEIGHT = 20


def _compact_table(n_rows: int, n_columns: int) -> QtWidgets.QTableWidget:
    table = QtWidgets.QTableWidget(n_rows, n_columns)
    table.setEditTriggers(QtWidgets.QAbstractItemView.EditTrigger.NoEditTriggers)
    table.setSelectionMode(QtWidgets.QAbstractItemView.SelectionMode.NoSelection)
    table.verticalHeader().setDefaultSectionSize(ROW_HEIGHT)
    table.verticalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Fixed)
    table.horizontalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Stretch)
    table.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
    table.setVerticalScrollBarPolicy(QtCore.Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
    return table


class StatisticsPanel(QtWidgets.QWidget):
    """One column per stage (Delaunay, Lepp-Delaunay, final), one row per quantity of the
    paper's tables; the inserted points per case; the angle histogram."""

    def __init__(self, parent=None):
        super().__init__(parent)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.setSpacing(4)
        self.table = _compact_table(len(COLUMNS), 0)
        self.table.setVerticalHeaderLabels([title for _, title in COLUMNS])
        self.table.setToolTip("Quality per stage, as in the paper's tables. \"a - b\": a over "
                              "the triangles the refinement can improve, b over those it "
                              "leaves alone (small input angles); their count in brackets")
        self.table.setFixedHeight(ROW_HEIGHT * len(COLUMNS) + 26)
        self.table.horizontalHeader().setSectionResizeMode(
            QtWidgets.QHeaderView.ResizeMode.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        layout.addWidget(self.table)
        self.cases = _compact_table(0, 2)
        self.cases.setHorizontalHeaderLabels(["points inserted, because of", "count"])
        self.cases.horizontalHeader().setSectionResizeMode(
            1, QtWidgets.QHeaderView.ResizeMode.ResizeToContents)
        self.cases.verticalHeader().setVisible(False)
        self.cases.setFixedHeight(ROW_HEIGHT * 3 + 26)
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
        layout.addWidget(self.histogram, 1)
        self.histogram_data: dict = {}
        self.case_counts: dict[str, int] = {}
        self.rows: list[tuple[str, object]] = []
        self.set_angles(None, None)

    def set_stages(self, stages: list[tuple[str, object]]) -> None:
        """stages: (name, row) with row a stage_row result (dict), or None (not reached)."""
        self.rows = stages
        self.table.setColumnCount(len(stages))
        self.table.setHorizontalHeaderLabels([name for name, _ in stages])
        right = QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter
        for c, (_, row) in enumerate(stages):
            for r, (key, _) in enumerate(COLUMNS):
                item = QtWidgets.QTableWidgetItem(_cell(row, key))
                item.setTextAlignment(right)
                self.table.setItem(r, c, item)

    def value(self, stage: int, key: str) -> str:
        """The text shown for quantity ``key`` (a COLUMNS key) of the stage-th stage."""
        r = [k for k, _ in COLUMNS].index(key)
        return self.table.item(r, stage).text()

    def set_cases(self, counts: dict[str, int] | None) -> None:
        """Inserted points per case (the core's names: "bad-angle", "too-large"), and their
        total; None empties the table."""
        rows = [(str(case), int(n)) for case, n in (counts or {}).items()]
        if counts is not None:
            rows.append(("total", sum(n for _, n in rows)))
        self.cases.setRowCount(len(rows))
        for r, (case, n) in enumerate(rows):
            self.cases.setItem(r, 0, QtWidgets.QTableWidgetItem(CASE_TITLES.get(case, case)))
            item = QtWidgets.QTableWidgetItem(str(n))
            item.setTextAlignment(QtCore.Qt.AlignmentFlag.AlignRight
                                  | QtCore.Qt.AlignmentFlag.AlignVCenter)
            self.cases.setItem(r, 1, item)
        self.case_counts = dict(rows)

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
