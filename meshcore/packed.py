"""The refinement state packed into one compiled object, so that a step costs one cheap call.

Stepping calls the refinement loop once per insertion. Passed as 22 separate arrays, the
state costs numba about 60 ns per array to unbox, several microseconds a call: more than the
insertion itself. Packed here into the loop's own record,
:data:`meshcore.refinement.state.Work` (a numba structref: one pointer to unbox), and called
through the compiled entry point for that one signature, a call costs about 0.3 µs. The loop
is the one batch runs use (:func:`meshcore.refinement.loop.advance_inline`, which
:func:`meshcore.refinement.loop.advance` wraps), inlined here; this module only carries the
record to it and back.

The record holds references to the refiner's arrays, not copies: the kernel's writes are the
refiner's. The loop may replace the growable work arrays (queues, path, flips, stack) by
longer ones; the status says so, and the refiner then takes them back with
:func:`work_arrays`. When the refiner replaces an array itself (growing the mesh, restoring a
checkpoint) it packs a new struct.

Not available under ``NUMBA_DISABLE_JIT=1`` (``AVAILABLE`` is False): the refiner then steps
through the unpacked call, which runs the same Python source.
"""

from __future__ import annotations

from numba import config, njit, types
from numba.experimental import structref

from . import _compile
from ._compile import record_types, records

# advance_packed calls the refinement's kernels from numba code: make them numba's dispatchers
# (not the ahead-of-time module's, see meshcore._compile) before anything here compiles, so
# that those it references are inlined as they are written to be.
_compile.require_jit("the packed stepping call (meshcore.packed) calls the kernels from "
                     "numba code")

from .refinement import event, loop  # noqa: E402
from .refinement.state import Field, Status, Work  # noqa: E402

AVAILABLE = not config.DISABLE_JIT


class RefineState(structref.StructRefProxy):
    """The Python handle of a packed state, a :data:`~meshcore.refinement.state.Work` record
    (its fields are read in compiled code only)."""


structref.define_boxing(record_types.RecordType, RefineState)

# (Under NUMBA_DISABLE_JIT=1 numba knows no record types: nothing here is used then.)
STATE_TYPE = records.numba_type(Work) if AVAILABLE else None


@njit(cache=True)
def pack(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float, queue,
         obtuse_queue, params, component_area, apex, seg_apex, event, event_point, path, flips,
         stack, record):
    """The state of :func:`meshcore.refinement.loop.advance`, its arguments in its order, in
    one record, with the buffer each call writes its record into (see
    :func:`advance_packed`)."""
    return Work(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float,
                queue, obtuse_queue, params, component_area, apex, seg_apex, event,
                event_point, path, flips, stack, record)


# Flags added to the status advance_packed returns.
REPLACED = 8      # the loop replaced some work array: take them back with work_arrays
NO_RECORD = 16    # the record did not fit (or there was no step to record)


@njit(cache=True)
def advance_packed(s, budget, peek_only):
    """:func:`meshcore.refinement.loop.advance` on a packed state; writes the event into its
    record buffer (see :func:`meshcore.refinement.event.write_record`). Returns ``(code,
    n_triangles)``: the status with the flags above, and the triangle count after the
    call."""
    queue, obtuse_queue, path, flips, stack = s.queue, s.obtuse_queue, s.path, s.flips, s.stack
    status = loop.advance_inline(s, budget, peek_only)
    flags = 0
    # A replaced array can have the old one's length (a queue regrown after its head was
    # consumed), so compare addresses.
    if (queue.ctypes.data != s.queue.ctypes.data
            or obtuse_queue.ctypes.data != s.obtuse_queue.ctypes.data
            or path.ctypes.data != s.path.ctypes.data
            or flips.ctypes.data != s.flips.ctypes.data
            or stack.ctypes.data != s.stack.ctypes.data):
        flags |= REPLACED
    made = status == Status.BUDGET_SPENT or status == Status.PEEKED
    if not (made and event.write_record(s.state, s.event, s.path, s.flips, s.record)):
        flags |= NO_RECORD
    return status | flags, s.state[Field.N_TRIANGLES]


@njit(cache=True)
def work_arrays(s):
    """The work arrays the loop may have replaced: (queue, obtuse_queue, path, flips, stack)."""
    return s.queue, s.obtuse_queue, s.path, s.flips, s.stack


def entry_point():
    """The compiled entry of :func:`advance_packed`, called as ``entry(state, budget,
    peek_only)`` with exactly those types (a :class:`RefineState`, an int, a bool).

    Calling it skips the dispatcher's type resolution, which for a structref runs in Python
    on every call (about 0.7 µs, twice the call itself). Loaded from numba's cache, or
    compiled, once.
    """
    return advance_packed.compile((STATE_TYPE, types.int64, types.boolean))
