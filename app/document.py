"""The document as Qt sees it: :class:`app.model.document.GeometryDocument` (the state, its file
and its undo history, Qt-free) with signals, and the Undo and Redo actions over its history.

Views connect to ``changed`` and redraw; ``pathChanged`` and ``dirtyChanged`` keep the title.
"""

from __future__ import annotations

import pathlib

from PySide6 import QtCore, QtGui

from .model.document import GeometryDocument
from .model.geometry import GeometryState


class Document(QtCore.QObject):
    """The current geometry, its file, and its undo history (``model``)."""

    changed = QtCore.Signal()
    pathChanged = QtCore.Signal()
    dirtyChanged = QtCore.Signal(bool)
    historyChanged = QtCore.Signal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.model = GeometryDocument(on_changed=self.changed.emit,
                                      on_path_changed=self.pathChanged.emit,
                                      on_dirty_changed=self.dirtyChanged.emit,
                                      on_history_changed=self.historyChanged.emit)

    @property
    def state(self) -> GeometryState:
        return self.model.state

    @property
    def path(self) -> pathlib.Path | None:
        return self.model.path

    @property
    def history(self):
        return self.model.history

    @property
    def dirty(self) -> bool:
        return self.model.dirty

    def push(self, text: str, after: GeometryState, merge_key=None) -> None:
        self.model.push(text, after, merge_key)

    def undo(self) -> None:
        self.model.undo()

    def redo(self) -> None:
        self.model.redo()

    def set_clean(self) -> None:
        self.model.set_clean()

    def reset(self, state: GeometryState, path: pathlib.Path | None = None,
              dirty: bool = False) -> None:
        self.model.reset(state, path, dirty)

    def set_path(self, path) -> None:
        self.model.set_path(path)

    def write_recovery(self, path: pathlib.Path) -> None:
        self.model.write_recovery(path)

    read_recovery = staticmethod(GeometryDocument.read_recovery)

    def undo_actions(self, parent: QtCore.QObject) -> tuple[QtGui.QAction, QtGui.QAction]:
        """Undo and Redo, enabled when there is something to undo or redo, their text naming
        it ("&Undo Place region"), as QUndoStack's actions were."""
        undo, redo = QtGui.QAction("&Undo", parent), QtGui.QAction("&Redo", parent)
        undo.triggered.connect(lambda _checked=False: self.undo())
        redo.triggered.connect(lambda _checked=False: self.redo())

        def update() -> None:
            history = self.history
            for action, prefix, possible, text in (
                    (undo, "&Undo", history.can_undo, history.undo_text),
                    (redo, "&Redo", history.can_redo, history.redo_text)):
                action.setEnabled(possible)
                action.setText(f"{prefix} {text}" if text else prefix)

        self.historyChanged.connect(update)
        update()
        return undo, redo
