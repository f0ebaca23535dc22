"""The vertices as numbers: edit a coordinate to move the vertex (one undo step each)."""

from __future__ import annotations

from PySide6 import QtCore, QtWidgets


class VertexModel(QtCore.QAbstractTableModel):
    """Rows are vertices; columns x, y, marker. Edits are reported, not applied."""

    edited = QtCore.Signal(int, float, float)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.state = None

    def set_state(self, state) -> None:
        self.beginResetModel()
        self.state = state
        self.endResetModel()

    def rowCount(self, parent=None):
        if self.state is None or (parent is not None and parent.isValid()):
            return 0
        return self.state.n_vertices

    def columnCount(self, parent=None):
        return 3

    def headerData(self, section, orientation, role=QtCore.Qt.ItemDataRole.DisplayRole):
        if role != QtCore.Qt.ItemDataRole.DisplayRole:
            return None
        if orientation == QtCore.Qt.Orientation.Horizontal:
            return ["x", "y", "marker"][section]
        return str(section)

    def data(self, index, role=QtCore.Qt.ItemDataRole.DisplayRole):
        if not index.isValid() or self.state is None:
            return None
        r, c = index.row(), index.column()
        if role in (QtCore.Qt.ItemDataRole.DisplayRole, QtCore.Qt.ItemDataRole.EditRole):
            if c < 2:
                value = float(self.state.vertices[r, c])
                return value if role == QtCore.Qt.ItemDataRole.EditRole else f"{value:.10g}"
            return int(self.state.vertex_markers[r])
        return None

    def flags(self, index):
        base = QtCore.Qt.ItemFlag.ItemIsEnabled | QtCore.Qt.ItemFlag.ItemIsSelectable
        if index.column() < 2:
            base |= QtCore.Qt.ItemFlag.ItemIsEditable
        return base

    def setData(self, index, value, role=QtCore.Qt.ItemDataRole.EditRole):
        if role != QtCore.Qt.ItemDataRole.EditRole or index.column() >= 2:
            return False
        try:
            value = float(value)
        except (TypeError, ValueError):
            return False
        r = index.row()
        x, y = (float(c) for c in self.state.vertices[r])
        if index.column() == 0:
            x = value
        else:
            y = value
        self.edited.emit(r, x, y)
        return True


class VertexTable(QtWidgets.QTableView):
    def __init__(self, parent=None):
        super().__init__(parent)
        self.vertex_model = VertexModel(self)
        self.setModel(self.vertex_model)
        self.horizontalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeMode.Stretch)
        self.verticalHeader().setDefaultSectionSize(20)
