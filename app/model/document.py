"""The document: the edited geometry's current state, its file and its undo history, with no
Qt. Whoever shows it passes what to call when something changes (app.document passes its
signals)."""

from __future__ import annotations

import json
import pathlib
from collections.abc import Callable

from .geometry import GeometryState
from .history import Edit, UndoHistory


def _nothing(*_args) -> None:
    return None


class GeometryDocument:
    """``on_changed()`` after the state changed, ``on_path_changed()`` after the file did,
    ``on_dirty_changed(dirty)`` when the state stops or starts being the saved one, and
    ``on_history_changed()`` after any change of the history (what Undo and Redo would do)."""

    def __init__(self, on_changed: Callable[[], None] = _nothing,
                 on_path_changed: Callable[[], None] = _nothing,
                 on_dirty_changed: Callable[[bool], None] = _nothing,
                 on_history_changed: Callable[[], None] = _nothing):
        self.state = GeometryState()
        self.path: pathlib.Path | None = None
        self.history = UndoHistory()
        self._on_changed = on_changed
        self._on_path_changed = on_path_changed
        self._on_dirty_changed = on_dirty_changed
        self._on_history_changed = on_history_changed

    @property
    def dirty(self) -> bool:
        return not self.history.is_clean

    def _history_changed(self, was_dirty: bool) -> None:
        self._on_history_changed()
        if self.dirty != was_dirty:
            self._on_dirty_changed(self.dirty)

    def _show(self, state: GeometryState) -> None:
        self.state = state
        self._on_changed()

    def push(self, text: str, after: GeometryState, merge_key=None) -> None:
        """Make ``after`` the current state as one undoable edit."""
        was_dirty = self.dirty
        before = self.state
        self._show(after)
        self.history.record(Edit(text, before, after, merge_key))
        self._history_changed(was_dirty)

    def undo(self) -> None:
        was_dirty = self.dirty
        state = self.history.undo()
        if state is not None:
            self._show(state)
            self._history_changed(was_dirty)

    def redo(self) -> None:
        was_dirty = self.dirty
        state = self.history.redo()
        if state is not None:
            self._show(state)
            self._history_changed(was_dirty)

    def set_clean(self) -> None:
        """The state now is the saved one."""
        was_dirty = self.dirty
        self.history.set_clean()
        self._history_changed(was_dirty)

    def reset(self, state: GeometryState, path: pathlib.Path | None = None,
              dirty: bool = False) -> None:
        """Start over with a state (new or opened file): no undo history."""
        self.history.clear()
        self.path = pathlib.Path(path) if path else None
        self._show(state)
        if dirty:
            # An edit the user has not saved (a recovered session): marked unclean.
            self.history.record(Edit("Recover", GeometryState(), state))
        self._on_history_changed()
        self._on_path_changed()
        self._on_dirty_changed(self.dirty)

    def set_path(self, path) -> None:
        """The geometry was saved to ``path``."""
        self.path = pathlib.Path(path) if path else None
        self.set_clean()
        self._on_path_changed()

    def write_recovery(self, path: pathlib.Path) -> None:
        data = {"state": self.state.to_json(), "path": str(self.path) if self.path else None}
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(data))
        tmp.replace(path)

    @staticmethod
    def read_recovery(path: pathlib.Path) -> tuple[GeometryState, str | None]:
        data = json.loads(path.read_text())
        return GeometryState.from_json(data["state"]), data.get("path")
