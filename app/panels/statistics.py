"""The paper's table per stage, inserted points per case, and the angle histogram."""

from __future__ import annotations

import time

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtWidgets

from meshcore.refinement.state import CASE_TEXT, Case

DASH = "\N{EM DASH}"
# Shown for what is being computed off the GUI thread (a new mesh's angles, app.prepare).
COMPUTING = "computing\N{HORIZONTAL ELLIPSIS}"
# The core's case names ("bad-angle"), as the table says them: the core's one table of them.
CASE_TITLES = {text.label: text.title for case, text in CASE_TEXT.items() if case != Case.NONE}
# The Lepp stage's cases are always listed; the postprocess's once they happen.
ALWAYS_SHOWN = ("bad-angle", "too-large")
# The coarsening's removals: shown after the total of insertions, not in it.
REMOVED = Case.REMOVED.label
MAX_CASE_ROWS = 6
# Columns of the paper's tables 1-4.
COLUMNS = [("vertices", "vertices"), ("triangles", "triangles"),
           ("min_angle", "min angle"), ("mean_min_angle", "mean min"),
           ("max_angle", "max angle"), ("mean_max_angle", "mean max"),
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
        return COMPUTING if isinstance(row, dict) and row.get("computing") else DASH
    text = _number(row.get(key))
    constrained = row.get("constrained")
    if constrained:
        if key == "triangles":
            text += f" ({constrained.get('triangles')})"
        elif key in constrained:
            text += "\N{EN DASH}" + _number(constrained.get(key))
    return text


ROW_HEIGHT = 20
# The angle histogram is redrawn at most this often (seconds): a redraw of the plot costs
# several milliseconds, as much as the rest of a refinement step's redraw.
HISTOGRAM_INTERVAL = 0.1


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


HISTOGRAM_EDGES = np.arange(0, 181, 2.5)


def histogram_counts(min_angles, max_angles) -> tuple[np.ndarray, np.ndarray]:
    """The counts the histogram shows of these angles (thread-safe: app.prepare makes them
    in a worker thread, beside the angles)."""
    return _counts(min_angles, HISTOGRAM_EDGES), _counts(max_angles, HISTOGRAM_EDGES)


def _counts(values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """np.histogram(values, edges)[0] for equally spaced edges, by one bincount (several
    times faster; this runs after every refinement step)."""
    width = edges[1] - edges[0]
    n_bins = len(edges) - 1
    index = np.floor((np.asarray(values) - edges[0]) / width).astype(np.int64)
    index[index == n_bins] = n_bins - 1       # the last edge belongs to the last bin
    inside = (index >= 0) & (index < n_bins)
    return np.bincount(index[inside], minlength=n_bins)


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
        small = self.table.font()
        small.setPointSizeF(small.pointSizeF() * 0.9)
        self.table.setFont(small)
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
        self.computing_label = pg.TextItem(COMPUTING, color="#555", anchor=(0.5, 0.5))
        self.computing_label.setPos(90, 0.5)
        self.computing_label.setVisible(False)
        self.histogram.addItem(self.computing_label, ignoreBounds=True)
        layout.addWidget(self.histogram, 1)
        self._histogram_data: dict = {}
        self._pending_angles = None
        self._last_histogram = -np.inf
        self._histogram_timer = QtCore.QTimer(self)
        self._histogram_timer.setSingleShot(True)
        self._histogram_timer.timeout.connect(self._draw_histogram)
        self.case_counts: dict[str, int] = {}
        self.rows: list[tuple[str, object]] = []
        self.set_angles(None, None)

    def set_stages(self, stages: list[tuple[str, object]]) -> None:
        """stages: (name, row) with row a stage_row result (dict), or None (not reached).
        Cells are updated in place: this runs after every refinement step."""
        self.rows = stages
        names = [name for name, _ in stages]
        if self.table.columnCount() != len(stages):
            self.table.setColumnCount(len(stages))
        for c, name in enumerate(names):
            header = self.table.horizontalHeaderItem(c)
            if header is None:
                self.table.setHorizontalHeaderItem(c, QtWidgets.QTableWidgetItem(name))
            elif header.text() != name:
                header.setText(name)
        right = QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter
        for c, (_, row) in enumerate(stages):
            for r, (key, _) in enumerate(COLUMNS):
                text = _cell(row, key)
                item = self.table.item(r, c)
                if item is None:
                    item = QtWidgets.QTableWidgetItem(text)
                    item.setTextAlignment(right)
                    self.table.setItem(r, c, item)
                elif item.text() != text:
                    item.setText(text)

    def value(self, stage: int, key: str) -> str:
        """The text shown for quantity ``key`` (a COLUMNS key) of the stage-th stage."""
        r = [k for k, _ in COLUMNS].index(key)
        return self.table.item(r, stage).text()

    def set_cases(self, counts: dict[str, int] | None) -> None:
        """Inserted points per case (the core's names: "bad-angle", "too-large"), and their
        total, then the vertices the coarsening removed ("removed"), if any; None empties the
        table."""
        counts = None if counts is None else {str(c): int(n) for c, n in counts.items()}
        inserted = {case: n for case, n in (counts or {}).items() if case != REMOVED}
        rows = [(case, n) for case, n in inserted.items() if n or case in ALWAYS_SHOWN]
        if counts is not None:
            rows.append(("total", sum(inserted.values())))
            if counts.get(REMOVED):
                rows.append((REMOVED, counts[REMOVED]))
        if self.cases.rowCount() != len(rows):
            self.cases.setRowCount(len(rows))
            self.cases.setFixedHeight(ROW_HEIGHT * max(3, min(len(rows), MAX_CASE_ROWS)) + 26)
            self.cases.setVerticalScrollBarPolicy(
                QtCore.Qt.ScrollBarPolicy.ScrollBarAsNeeded if len(rows) > MAX_CASE_ROWS
                else QtCore.Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        right = QtCore.Qt.AlignmentFlag.AlignRight | QtCore.Qt.AlignmentFlag.AlignVCenter
        for r, (case, n) in enumerate(rows):
            for c, text in enumerate((CASE_TITLES.get(case, case), str(n))):
                item = self.cases.item(r, c)
                if item is None:
                    item = QtWidgets.QTableWidgetItem(text)
                    if c == 1:
                        item.setTextAlignment(right)
                    self.cases.setItem(r, c, item)
                elif item.text() != text:
                    item.setText(text)
        self.case_counts = {**(counts or {}), **dict(rows)}

    def set_angles(self, min_angles, max_angles, threshold: float = 30.0,
                   computing: bool = False, counts=None) -> None:
        """The angle histogram of these smallest and largest angles per triangle (None:
        empty; with ``computing``, empty and titled "computing..."; ``counts``: their
        histogram_counts when already made). While stepping this
        comes after every step: the plot is redrawn from the event loop (after the canvas,
        not in the same pause), at most every HISTOGRAM_INTERVAL seconds, and
        ``histogram_data`` is always the latest."""
        if bool(computing) != getattr(self, "computing", None):
            # A label over the plot (a title would lay the whole plot out again).
            self.computing = bool(computing)
            self.computing_label.setVisible(self.computing)
        self._pending_angles = (min_angles, max_angles, threshold, counts)
        if not self._histogram_timer.isActive():
            wait = self._last_histogram + HISTOGRAM_INTERVAL - time.perf_counter()
            self._histogram_timer.start(int(np.ceil(1e3 * max(0.0, wait))))

    @property
    def histogram_data(self) -> dict:
        """The counts shown: "edges", "min", "max" (empty without angles)."""
        if self._pending_angles is not None:
            self._draw_histogram()
        return self._histogram_data

    def _draw_histogram(self) -> None:
        self._histogram_timer.stop()
        pending, self._pending_angles = self._pending_angles, None
        if pending is None:
            return
        self._last_histogram = time.perf_counter()
        min_angles, max_angles, threshold, counts = pending
        edges = HISTOGRAM_EDGES
        if min_angles is None or not len(min_angles):
            self.min_curve.setData(edges, np.zeros(len(edges) - 1))
            self.max_curve.setData(edges, np.zeros(len(edges) - 1))
            self._histogram_data = {}
            self.histogram.setYRange(0, 1)
            return
        h_min, h_max = counts if counts is not None else histogram_counts(min_angles,
                                                                          max_angles)
        self.min_curve.setData(edges, h_min)
        self.max_curve.setData(edges, h_max)
        self.threshold_line.setValue(threshold)
        self.histogram.enableAutoRange(axis="y")
        self._histogram_data = {"edges": edges, "min": h_min, "max": h_max}
