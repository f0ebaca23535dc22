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

from .._compile import BOOLEAN, FLOATS, INT8S, INT32_ROWS, INT32S, INT64, INT64S, POINTS, njit
from .insertion import insert_planned, refuse_unsafe
from .lepp import plan_lepp
from .nonobtuse import plan_obtuse, plan_pending
from .queue import pop_target, queue_star, seed_obtuse_queue
from .state import Case, EventField, Field, FloatField, Param, Phase, Status


# nogil: the loop touches no Python object (the exact fallbacks take the GIL for their
# call), so other threads (the app's GUI) run while it does.
@njit(cache=True, nogil=True,
      export=(POINTS, INT32S, INT32S, INT32S, INT32S, INT32S, INT32S, INT64S, FLOATS, INT32_ROWS,
              INT32_ROWS, FLOATS, FLOATS, INT8S, INT32S, INT64, BOOLEAN, INT64S, FLOATS, INT32S,
              INT32S, INT32S))
def advance(points, tri, twin, marker, component, vedge, vertex_marker, state, state_float,
            queue, obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only,
            event, event_point, path, flips, stack):
    """The loop, :func:`advance_inline`, compiled on its own: the batch runs' entry. Returns
    the status as a plain int (a Status value)."""
    status, queue, obtuse_queue, path, flips, stack = advance_inline(
        points, tri, twin, marker, component, vedge, vertex_marker, state, state_float, queue,
        obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only, event,
        event_point, path, flips, stack)
    return status.value, queue, obtuse_queue, path, flips, stack


# Also inlined into the stepping call (meshcore.packed), where the inner call and its
# returned tuple cost a tenth of a step.
@njit(cache=True, inline="always")
def advance_inline(points, tri, twin, marker, component, vedge, vertex_marker, state,
                   state_float, queue, obtuse_queue, params, component_area, apex, seg_apex,
                   budget, peek_only, event, event_point, path, flips, stack):
    """Run up to ``budget`` insertions: the Lepp stage, then (with Param.NONOBTUSE) the obtuse
    postprocess. Returns ``(status, queue, obtuse_queue, path, flips, stack)``: a Status, and
    the work arrays (they may have been replaced by longer ones). Status.PHASE_CHANGE marks
    the end of the first Lepp stage: call again to go on.

    ``state`` (int64, Field) and ``state_float`` (float64, FloatField) hold the scalar
    state, ``params`` (Param) the run's settings; see meshcore.refinement.state.

    With ``peek_only`` the next step is planned and written to ``event`` (EventField),
    ``event_point`` (the point) and ``path`` but nothing is inserted (Status.PEEKED, or
    Status.DONE when no target is left). After each insertion ``event``,
    ``path[:event[EventField.PATH_LEN]]`` and ``flips[:2 * event[EventField.FLIPS]]`` (the
    two triangles of each flip) describe it.
    """
    wedge_cos2 = params[Param.WEDGE_COS2]
    while True:
        pend_b, pend_a, pend_r = -1, -1, 0.0
        if state[Field.PENDING_B] >= 0:
            if not plan_pending(points, tri, twin, marker, vedge, state, state_float, event,
                                event_point, path):
                continue
        elif pop_target(points, tri, marker, state, queue, Field.HEAD, Field.TAIL,
                        Field.CURRENT, seg_apex, wedge_cos2, False):
            path = plan_lepp(points, tri, twin, marker, apex, params, state, event,
                             event_point, path)
        elif params[Param.NONOBTUSE] <= 0.0:
            return Status.DONE, queue, obtuse_queue, path, flips, stack
        elif state[Field.PHASE] == Phase.LEPP:
            state[Field.PHASE] = Phase.OBTUSE
            obtuse_queue = seed_obtuse_queue(points, tri, marker, state, obtuse_queue,
                                             seg_apex, wedge_cos2)
            return Status.PHASE_CHANGE, queue, obtuse_queue, path, flips, stack
        elif pop_target(points, tri, marker, state, obtuse_queue, Field.OBTUSE_HEAD,
                        Field.OBTUSE_TAIL, Field.OBTUSE_CURRENT, seg_apex, wedge_cos2, True):
            pend_b, pend_a, pend_r = plan_obtuse(points, tri, twin, marker, vedge, apex, params,
                                                 state, event, event_point, path)
        else:
            return Status.DONE, queue, obtuse_queue, path, flips, stack
        if state[Field.N_VERTICES] >= state[Field.MAX_POINTS]:
            return Status.POINT_LIMIT, queue, obtuse_queue, path, flips, stack
        if not _room(points, tri, state):
            return Status.NEED_ROOM, queue, obtuse_queue, path, flips, stack
        if refuse_unsafe(points, tri, twin, marker, params, state, state_float, event,
                         event_point):
            continue
        if peek_only:
            return Status.PEEKED, queue, obtuse_queue, path, flips, stack
        v, inside, stack, flips = insert_planned(points, tri, twin, marker, component, vedge,
                                                 vertex_marker, seg_apex, params, state, event,
                                                 event_point, stack, flips)
        _record(state, state_float, event[EventField.CASE], pend_b, pend_a, pend_r)
        queue, obtuse_queue = queue_star(points, tri, twin, marker, component, vedge, state, queue,
                                         obtuse_queue, params, component_area, seg_apex, v,
                                         inside)
        budget -= 1
        if budget <= 0:
            return Status.BUDGET_SPENT, queue, obtuse_queue, path, flips, stack


@njit(cache=True, inline="always")
def _room(points, tri, state):
    """Whether one more insertion fits: a vertex and two triangles."""
    return (state[Field.N_VERTICES] + 1 <= points.shape[0]
            and state[Field.N_TRIANGLES] + 2 <= tri.shape[0] // 3)


@njit(cache=True, inline="always")
def _record(state, state_float, case, pend_b, pend_a, pend_r):
    """Count the insertion of a ``case`` point; an isosceles construction's M leaves its
    points N to come (at distance ``pend_r`` from ``pend_b``, see
    :func:`~meshcore.refinement.nonobtuse.obtuse_case`), and the one N on an edge BA ends
    its construction. (Marked here, once inserted, not when planned: a peek plans too.)"""
    state[Field.STEPS] += 1
    state[Field.COUNTS + case] += 1
    if case == Case.ISOSCELES or case == Case.CONVERGENT or case == Case.THREE_EDGE:
        state[Field.PENDING_B] = pend_b
        state[Field.PENDING_A] = pend_a
        state_float[FloatField.PENDING_R] = pend_r
        state[Field.PENDING_CASE] = (Case.CONVERGENT_N if case == Case.CONVERGENT
                                     else Case.ISOSCELES_N)
    elif case == Case.ISOSCELES_N:
        state[Field.PENDING_B] = -1
        state[Field.PENDING_A] = -1
