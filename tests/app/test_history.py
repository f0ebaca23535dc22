"""The undo history (app.model.history) keeps QUndoStack's rules, which the app used before."""

from app.model.geometry import GeometryState
from app.model.history import Edit, UndoHistory


def states(n):
    return [GeometryState(name=str(i)) for i in range(n)]


def test_a_drag_merges_into_one_edit_but_not_onto_the_saved_one():
    s = states(5)
    history = UndoHistory()
    history.record(Edit("Move", s[0], s[1], merge_key=("move", 1)))
    history.record(Edit("Move", s[1], s[2], merge_key=("move", 1)))
    assert history.index == 1 and history.edits[0].after is s[2]
    history.set_clean()
    history.record(Edit("Move", s[2], s[3], merge_key=("move", 1)))
    assert history.index == 2  # the saved state stays reachable
    history.record(Edit("Move", s[3], s[4], merge_key=("move", 2)))
    assert history.index == 3
    assert [history.undo(), history.undo(), history.undo()] == [s[3], s[2], s[0]]
    assert history.undo() is None and not history.can_undo


def test_an_edit_drops_the_redo_and_a_saved_state_it_held():
    s = states(4)
    history = UndoHistory()
    history.record(Edit("Draw", s[0], s[1]))
    history.record(Edit("Draw", s[1], s[2]))
    history.set_clean()
    assert history.undo() is s[1] and not history.is_clean
    assert history.redo_text == "Draw" and history.redo() is s[2] and history.is_clean
    history.undo()
    history.record(Edit("Delete", s[1], s[3]))
    assert not history.can_redo and history.undo_text == "Delete"
    assert history.clean_index == -1 and not history.is_clean
    history.clear()
    assert history.is_clean and not history.can_undo
