"""The resumable refinement loop: plan, insert, record, queue, one step at a time.

All state lives in arrays (named in :mod:`meshcore.refinement.state`), so a run can stop
after any number of steps and go on later, bit for bit as if it had never stopped: the batch
path calls :func:`advance` with a large budget, the stepping interface (meshcore.packed)
:func:`advance_inline` with a budget of one. Each step:

1. **plan** (into the event record, :mod:`meshcore.refinement.event`; a peek stops here):
   the pending points N of an isosceles construction first
   (:func:`~meshcore.refinement.nonobtuse.plan_pending`), else the next Lepp target
   (:func:`~meshcore.refinement.lepp.plan_lepp`), else, once the Lepp queue is empty, the
   next obtuse one (:func:`~meshcore.refinement.nonobtuse.plan_obtuse`). Postprocess
   insertions hand new work back to the Lepp stage, which always goes first (not in the
   paper's variant, Param.PAPER: there the postprocess only removes obtuse angles, see
   :func:`~meshcore.refinement.queue.queue_star`);
2. **insert** the point (:mod:`meshcore.refinement.insertion`), unless it is refused;
3. **record** the insertion: counts per case, and the points a construction leaves to come;
4. **queue** every triangle the insertion touched that needs work
   (:mod:`meshcore.refinement.queue`).
"""

from __future__ import annotations

import numpy as np

from .._compile import BOOLEAN, FLOATS, INT8S, INT32_ROWS, INT32S, INT64, INT64S, POINTS, njit
from .insertion import insert_planned, refuse_unsafe
from .lepp import plan_lepp
from .nonobtuse import plan_obtuse, plan_pending
from .queue import pop_target, queue_star, seed_obtuse_queue
from .state import Case, EventField, Field, FloatField, Param, Phase, Status, Work


# nogil: the loop touches no Python object (the exact fallbacks take the GIL for their
# call), so other threads (the app's GUI) run while it does.
@njit(cache=True, nogil=True,
      export=(POINTS, INT32S, INT32S, INT32S, INT32S, INT32S, INT32S, INT64S, FLOATS, INT32_ROWS,
              INT32_ROWS, FLOATS, FLOATS, INT8S, INT32S, INT64, BOOLEAN, INT64S, FLOATS, INT32S,
              INT32S, INT32S))
def advance(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float,
            queue, obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only,
            event, event_point, path, flips, stack):
    """:func:`advance_inline` on the arrays of a :data:`~meshcore.refinement.state.Work`
    given one by one (the batch runs' entry; an exported signature holds arrays, not
    records), without its step record. Returns ``(status, queue, obtuse_queue, path, flips,
    stack)``: the status as a plain int (a Status value), and the work arrays (they may have
    been replaced by longer ones)."""
    work = Work(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float,
                queue, obtuse_queue, params, component_area, apex, seg_apex, event,
                event_point, path, flips, stack, np.empty(0, np.int64))
    status = advance_inline(work, budget, peek_only)
    return status.value, work.queue, work.obtuse_queue, work.path, work.flips, work.stack


# Also inlined into the stepping call (meshcore.packed), where the inner call costs a tenth
# of a step.
@njit(cache=True, inline="always")
def advance_inline(work, budget, peek_only):
    """Run up to ``budget`` insertions on ``work`` (a :data:`~meshcore.refinement.state.Work`):
    the Lepp stage, then (with Param.NONOBTUSE) the obtuse postprocess. Returns a Status;
    Status.PHASE_CHANGE marks the end of the first Lepp stage: call again to go on. The work
    arrays (queues, path, flips, stack) may be replaced by longer ones.

    ``work.state`` (int64, Field) and ``work.state_float`` (float64, FloatField) hold the
    scalar state, ``work.params`` (Param) the run's settings; see
    meshcore.refinement.state.

    With ``peek_only`` the next step is planned and written to ``work.event`` (EventField),
    ``work.event_point`` (the point) and ``work.path`` but nothing is inserted
    (Status.PEEKED, or Status.DONE when no target is left). After each insertion the event,
    ``path[:event[EventField.PATH_LEN]]`` and ``flips[:2 * event[EventField.FLIPS]]`` (the
    two triangles of each flip) describe it.
    """
    state = work.state
    while True:
        pend_b, pend_a, pend_r = -1, -1, 0.0
        if state[Field.PENDING_B] >= 0:
            if not plan_pending(work):
                continue
        elif pop_target(work, False):
            plan_lepp(work)
        elif work.params[Param.NONOBTUSE] <= 0.0:
            return Status.DONE
        elif state[Field.PHASE] == Phase.LEPP:
            state[Field.PHASE] = Phase.OBTUSE
            work.obtuse_queue = seed_obtuse_queue(work.points, work.tri, work.marker, state,
                                                  work.obtuse_queue, work.seg_apex,
                                                  work.params[Param.WEDGE_COS2])
            return Status.PHASE_CHANGE
        elif pop_target(work, True):
            pend_b, pend_a, pend_r = plan_obtuse(work)
        else:
            return Status.DONE
        if state[Field.N_VERTICES] >= state[Field.MAX_POINTS]:
            return Status.POINT_LIMIT
        if not _room(work):
            return Status.NEED_ROOM
        if refuse_unsafe(work):
            continue
        if peek_only:
            return Status.PEEKED
        v, inside = insert_planned(work)
        _record(work, work.event[EventField.CASE], pend_b, pend_a, pend_r)
        queue_star(work, v, inside)
        budget -= 1
        if budget <= 0:
            return Status.BUDGET_SPENT


@njit(cache=True, inline="always")
def _room(work):
    """Whether one more insertion fits: a vertex and two triangles."""
    return (work.state[Field.N_VERTICES] + 1 <= work.points.shape[0]
            and work.state[Field.N_TRIANGLES] + 2 <= work.tri.shape[0] // 3)


@njit(cache=True, inline="always")
def _record(work, case, pend_b, pend_a, pend_r):
    """Count the insertion of a ``case`` point; an isosceles construction's M leaves its
    points N to come (at distance ``pend_r`` from ``pend_b``, see
    :func:`~meshcore.refinement.nonobtuse.obtuse_case`), and the one N on an edge BA ends
    its construction. (Marked here, once inserted, not when planned: a peek plans too.)"""
    work.state[Field.STEPS] += 1
    work.state[Field.COUNTS + case] += 1
    if case == Case.ISOSCELES or case == Case.CONVERGENT or case == Case.THREE_EDGE:
        work.state[Field.PENDING_B] = pend_b
        work.state[Field.PENDING_A] = pend_a
        work.state_float[FloatField.PENDING_R] = pend_r
        work.state[Field.PENDING_CASE] = (Case.CONVERGENT_N if case == Case.CONVERGENT
                                     else Case.ISOSCELES_N)
    elif case == Case.ISOSCELES_N:
        work.state[Field.PENDING_B] = -1
        work.state[Field.PENDING_A] = -1
