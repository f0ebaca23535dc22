"""The refinement's named state is declared once, in order, and everything that lays out the
same arrays follows that declaration (meshcore.refinement.state)."""

from __future__ import annotations

import inspect

import pytest

from meshcore.refinement import state


@pytest.mark.parametrize("enum", [state.Field, state.FloatField, state.Param,
                                  state.EventField, state.Case, state.Where, state.Phase,
                                  state.Status, state.Pause, state.Apex])
def test_each_declaration_is_in_order_without_holes(enum):
    assert [int(member) for member in enum] == list(range(len(enum)))


def test_the_vectors_have_room_for_every_slot():
    # The counts per case are the last block of the int64 state.
    assert state.FIELD_COUNT == max(state.Field) + len(state.Case)
    assert state.Field.COUNTS == max(state.Field)
    assert state.FLOAT_FIELD_COUNT == len(state.FloatField)
    assert state.PARAM_COUNT == len(state.Param)
    assert state.EVENT_FIELD_COUNT == len(state.EventField)


def test_every_value_has_its_words():
    assert set(state.CASE_TEXT) == set(state.Case)
    labels = [case.label for case in state.Case]
    assert len(set(labels)) == len(labels)
    assert all(state.Case.from_label(case.label) is case for case in state.Case)
    assert "30 degrees" in state.Case.BAD_ANGLE.reason(30.0)
    assert set(state.WHERE_TEXT) == set(state.Where)
    assert [phase.label for phase in state.Phase] == ["lepp", "obtuse", "coarsen"]
    assert set(state.PHASE_TEXT) == set(state.Phase)
    assert state.Phase.OBTUSE.title == "obtuse-angle postprocess"


def test_insertion_counts_are_keyed_by_the_case_labels():
    from meshcore import Geometry, triangulate
    from meshcore.refine import Refiner

    square = Geometry([(0, 0), (1, 0), (1, 1), (0, 1)], [(0, 1), (1, 2), (2, 3), (3, 0)])
    counts = Refiner(triangulate(square), max_area=0.1).inserted()
    # The coarsening's removals are counted apart (Refiner.removed): they insert nothing.
    assert list(counts) == [case.label for case in state.Case
                            if case not in (state.Case.NONE, state.Case.REMOVED)]


def test_the_record_the_packed_struct_and_the_exported_signature_follow_one_declaration():
    from meshcore import _compile, packed
    from meshcore._compile import records
    from meshcore.refinement.loop import advance

    declared = dict(state.Work.FIELDS)
    names = list(declared)
    # The batch entry takes the record's arrays one by one (all but the stepping record),
    # in its order, with the same types as its exported signature.
    parameters = list(inspect.signature(advance.py_func).parameters)
    arrays = [p for p in parameters if p not in ("budget", "peek_only")]
    assert arrays == [name for name in names if name != "record"]
    (export,) = _compile.declared_exports()[("meshcore.refinement.loop", "advance")]
    typed = dict(zip(parameters, export, strict=True))
    assert typed["budget"] == _compile.INT64 and typed["peek_only"] == _compile.BOOLEAN
    assert {name: typed[name] for name in arrays} == {name: declared[name] for name in arrays}
    # The stepping call packs the same record.
    assert list(packed.STATE_TYPE.field_dict) == names
    assert packed.STATE_TYPE is records.numba_type(state.Work)
    assert list(inspect.signature(packed.pack.py_func).parameters) == names
