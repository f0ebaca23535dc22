"""Records (meshcore._compile.records): named arrays passed to kernels as one argument, the
same fields in compiled code and in Python."""

from __future__ import annotations

import numpy as np
import pytest

from meshcore._compile import INT32S, INT64S, njit
from meshcore._compile.records import numba_type, record

Pair = record("Pair", [("values", INT64S), ("grown", INT32S)])


@njit(cache=False)
def _grow_twice(values, grown):
    pair = Pair(values, grown)
    for _ in range(2):
        _append(pair, 7)
    return pair.values[0], pair.grown


@njit(cache=False, inline="always")
def _append(pair, value):
    # A field replaced inside a helper is replaced for the caller: the record is shared.
    longer = np.empty(pair.grown.shape[0] + 1, np.int32)
    longer[:-1] = pair.grown
    longer[-1] = value
    pair.grown = longer
    pair.values[0] += 1


@pytest.mark.nojit
def test_a_kernel_builds_a_record_reads_and_replaces_its_fields():
    values = np.zeros(1, np.int64)
    count, grown = _grow_twice(values, np.array([3], np.int32))
    assert count == 2 and values[0] == 2
    assert grown.tolist() == [3, 7, 7]


def test_python_builds_the_same_fields_and_numba_knows_their_types():
    from meshcore import _compile

    _compile.require_jit("the test asks numba for the record's type")
    pair = Pair(np.zeros(1, np.int64), np.zeros(2, np.int32))
    assert pair.grown.shape == (2,)
    assert Pair.FIELDS == (("values", INT64S), ("grown", INT32S))
    assert Pair.__module__ == __name__
    with pytest.raises(TypeError, match="takes 2 fields"):
        Pair(np.zeros(1, np.int64))
    fields = numba_type(Pair).field_dict
    assert [str(fields[name]) for name in ("values", "grown")] == [
        "array(int64, 1d, C)", "array(int32, 1d, C)"]


def test_a_field_cannot_take_a_name_the_constructor_uses():
    with pytest.raises(ValueError, match="'made'"):
        record("Bad", [("made", INT64S)])
