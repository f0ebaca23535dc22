"""The refinement state packed into one compiled object, so that a step costs one cheap call.

Stepping calls the refinement loop once per insertion. Passed as 22 separate arrays, the
state costs numba about 60 ns per array to unbox, several microseconds a call: more than the
insertion itself. Packed here into a numba structref (one pointer to unbox), and called
through the compiled entry point for that one signature, a call costs about 0.3 µs. The loop
is the one batch runs use (:func:`meshcore.refinement.loop.advance_inline`, which
:func:`meshcore.refinement.loop.advance` wraps), inlined here; this module only carries its
arguments.

The struct holds references to the refiner's arrays, not copies: the kernel's writes are the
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

# advance_packed calls the refinement's kernels from numba code: make them numba's dispatchers
# (not the ahead-of-time module's, see meshcore._compile) before anything here compiles, so
# that those it references are inlined as they are written to be.
_compile.require_jit("the packed stepping call (meshcore.packed) calls the kernels from "
                     "numba code")

from .refinement import event, loop  # noqa: E402
from .refinement.state import Field, Status  # noqa: E402

AVAILABLE = not config.DISABLE_JIT


@structref.register
class _RefineStateType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class RefineState(structref.StructRefProxy):
    """The Python handle of a packed state (its fields are read in compiled code only)."""


structref.define_boxing(_RefineStateType, RefineState)

_I32 = types.int32[::1]
_F64 = types.float64[::1]
_QUEUE = types.int32[:, ::1]
STATE_TYPE = _RefineStateType([
    ("points", types.float64[:, ::1]), ("tri", _I32), ("twin", _I32), ("marker", _I32),
    ("component", _I32), ("vedge", _I32), ("vertex_marker", _I32), ("state", types.int64[::1]),
    ("state_float", _F64), ("queue", _QUEUE), ("obtuse_queue", _QUEUE), ("params", _F64),
    ("component_area", _F64), ("apex", types.int8[::1]), ("seg_apex", _I32),
    ("event", types.int64[::1]), ("event_point", _F64), ("path", _I32), ("flips", _I32),
    ("stack", _I32), ("record", types.int64[::1])])


@njit(cache=True)
def pack(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float, queue,
         obtuse_queue, params, component_area, apex, seg_apex, event, event_point, path, flips,
         stack, record):
    """The state of :func:`meshcore.refinement.loop.advance`, its arguments in its order, in
    one struct, with the buffer each call writes its record into (see
    :func:`advance_packed`)."""
    s = structref.new(STATE_TYPE)
    s.points = points
    s.tri = tri
    s.twin = twin
    s.marker = marker
    s.component = component
    s.vedge = vedge
    s.vertex_marker = vertex_marker
    s.state = state
    s.state_float = state_float
    s.queue = queue
    s.obtuse_queue = obtuse_queue
    s.params = params
    s.component_area = component_area
    s.apex = apex
    s.seg_apex = seg_apex
    s.event = event
    s.event_point = event_point
    s.path = path
    s.flips = flips
    s.stack = stack
    s.record = record
    return s


# Flags added to the status advance_packed returns.
REPLACED = 8      # the loop replaced some work array: take them back with work_arrays
NO_RECORD = 16    # the record did not fit (or there was no step to record)


@njit(cache=True)
def advance_packed(s, budget, peek_only):
    """:func:`meshcore.refinement.loop.advance` on a packed state; writes the event into its
    record buffer (see :func:`meshcore.refinement.event.write_record`). Returns ``(code,
    n_triangles)``: the status with the flags above, and the triangle count after the
    call."""
    status, queue, obtuse_queue, path, flips, stack = loop.advance_inline(
        s.points, s.tri, s.twin, s.marker, s.component, s.vedge, s.vertex_marker, s.state,
        s.state_float, s.queue, s.obtuse_queue, s.params, s.component_area, s.apex, s.seg_apex,
        budget, peek_only, s.event, s.event_point, s.path, s.flips, s.stack)
    flags = 0
    # A replaced array can have the old one's length (a queue regrown after its head was
    # consumed), so compare addresses.
    if (queue.ctypes.data != s.queue.ctypes.data
            or obtuse_queue.ctypes.data != s.obtuse_queue.ctypes.data
            or path.ctypes.data != s.path.ctypes.data
            or flips.ctypes.data != s.flips.ctypes.data
            or stack.ctypes.data != s.stack.ctypes.data):
        s.queue = queue
        s.obtuse_queue = obtuse_queue
        s.path = path
        s.flips = flips
        s.stack = stack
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
