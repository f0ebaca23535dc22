"""The undo history of the edited geometry, with no Qt.

Each edit is a pure function from one :class:`~app.model.geometry.GeometryState` to the next,
so the history keeps states, not commands: undo shows the state before an edit, redo the state
after it. The rules are those of Qt's QUndoStack, which the app used before: a new edit drops
what could be redone; edits with the same ``merge_key`` (one mouse drag) merge into one,
except onto the clean (saved) edit; the clean mark is lost when the edit it marked is dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

from .geometry import GeometryState


@dataclass
class Edit:
    text: str
    before: GeometryState
    after: GeometryState
    merge_key: object = None


class UndoHistory:
    """Edits in order; ``index`` edits are applied, and the state at ``clean_index`` is the
    saved one (-1: none reachable)."""

    def __init__(self):
        self.edits: list[Edit] = []
        self.index = 0
        self.clean_index = 0

    @property
    def is_clean(self) -> bool:
        return self.index == self.clean_index

    @property
    def can_undo(self) -> bool:
        return self.index > 0

    @property
    def can_redo(self) -> bool:
        return self.index < len(self.edits)

    @property
    def undo_text(self) -> str:
        return self.edits[self.index - 1].text if self.can_undo else ""

    @property
    def redo_text(self) -> str:
        return self.edits[self.index].text if self.can_redo else ""

    def record(self, edit: Edit) -> None:
        """An edit just made (its ``after`` is the state now)."""
        del self.edits[self.index:]
        if self.clean_index > self.index:
            self.clean_index = -1
        top = self.edits[-1] if self.edits else None
        if (top is not None and edit.merge_key is not None and top.merge_key == edit.merge_key
                and self.index != self.clean_index):
            top.after = edit.after
            return
        self.edits.append(edit)
        self.index += 1

    def undo(self) -> GeometryState | None:
        """The state before the last applied edit (None: nothing to undo)."""
        if not self.can_undo:
            return None
        self.index -= 1
        return self.edits[self.index].before

    def redo(self) -> GeometryState | None:
        """The state after the next edit (None: nothing to redo)."""
        if not self.can_redo:
            return None
        self.index += 1
        return self.edits[self.index - 1].after

    def set_clean(self) -> None:
        self.clean_index = self.index

    def clear(self) -> None:
        self.edits = []
        self.index = 0
        self.clean_index = 0
