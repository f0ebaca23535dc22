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
2. **record** the insertion: counts per case, and the points a construction leaves to come;
3. **insert** the point (:mod:`meshcore.refinement.insertion`), unless it is refused;
4. **queue** every triangle the insertion touched that needs work
   (:mod:`meshcore.refinement.queue`).

The steps run in one core compiled without numba's runtime (:func:`_advance_core`), which
holds the arrays for the whole call: there no array read or bound takes a reference count.
It cannot allocate, so when a step needs a longer array (the Lepp path, the flip stack or
log, a queue) or the obtuse queue's seeding, it hands back (a Pause) to
:func:`advance_inline`, which does that and calls it again to go on where it stopped.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._compile import BOOLEAN, FLOATS, INT8S, INT32_ROWS, INT32S, INT64, INT64S, POINTS, njit
from ..kernels import FLIPS_DONE, grown_to
from .insertion import BEYOND_SCRATCH, finish_flips, insert_planned, refuse_unsafe
from .lepp import plan_lepp
from .nonobtuse import plan_obtuse, plan_pending
from .queue import make_queue_room, pop_target, queue_star, seed_obtuse_queue
from .state import Case, EventField, Field, FloatField, Param, Pause, Phase, Status, Work

# The arrays of a Work record as a tuple, for the loop's core (see _advance_core): compiled
# without numba's runtime, it cannot read a record (a structref needs the runtime), but a
# tuple of arrays is plain values there, which the helpers read as they read the record.
WorkArrays = namedtuple("WorkArrays", [name for name, _ in Work.FIELDS])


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

    The steps run in :func:`_advance_core`, which holds the arrays for the whole call; here
    is only what it hands back (a Pause) because it allocates: a longer array, the obtuse
    queue's seeding.
    """
    # near_beyond's search runs on the flip stack (see insertion.near_vertex).
    work.stack = grown_to(work.stack, BEYOND_SCRATCH)
    resume, v, inside, e = Pause.NONE, -1, -1, -1
    while True:
        status, pause, budget, v, inside, x, y, z = _advance_core(
            work.points, work.tri, work.twin, work.marker, work.component, work.vedge,
            work.vertex_marker, work.state, work.state_float, work.queue, work.obtuse_queue,
            work.params, work.component_area, work.apex, work.seg_apex, work.event,
            work.event_point, work.path, work.flips, work.stack, work.record, budget,
            peek_only, resume, v, inside, e)
        if pause == Pause.NONE:
            return status
        if pause == Pause.PATH:
            work.path = grown_to(work.path, 2 * work.path.shape[0])
            resume = Pause.NONE
        elif pause == Pause.FLIPS:
            finish_flips(work, x, y, z)
            resume, e = Pause.STAR, -1
        elif pause == Pause.STAR:
            make_queue_room(work)
            resume, e = Pause.STAR, x
        else:
            work.state[Field.PHASE] = Phase.OBTUSE
            work.obtuse_queue = seed_obtuse_queue(work.points, work.tri, work.marker,
                                                  work.state, work.obtuse_queue, work.seg_apex,
                                                  work.params[Param.WEDGE_COS2])
            return Status.PHASE_CHANGE


# Compiled without numba's runtime: every array the step's inlined helpers bind and every
# field they read would otherwise take an atomic reference count, about 50 increments and
# as many decrements per insertion, a fifth of the loop's time (benchmarks/RESULTS.md, "The
# refinement loop's core without the runtime").
@njit(cache=True, _nrt=False)
def _advance_core(points, tri, twin, marker, component, vedge, vertex_marker, state,
                  state_float, queue, obtuse_queue, params, component_area, apex, seg_apex,
                  event, event_point, path, flips, stack, record, budget, peek_only, resume,
                  v, inside, e):
    """:func:`advance_inline`'s steps on the arrays of a Work record: plan, insert, record,
    queue, until a Status, or until a step needs what only numba's runtime does (a longer
    array, the obtuse queue's seeding). Returns ``(status, pause, budget, v, inside, x, y,
    z)``: with Pause.NONE, the Status and nothing else; otherwise the budget left, the
    vertex being inserted and the triangle it went inside, and with Pause.FLIPS the flips'
    counts (n_flips, sp, n_logged) for :func:`~meshcore.refinement.insertion.finish_flips`,
    with Pause.STAR the half-edge ``x`` of v's star to go on from. Called again with
    ``resume`` (Pause.STAR: the star of ``v`` from half-edge ``e``, its flips done; else
    Pause.NONE), it goes on exactly where it stopped: Pause.PATH stops before the plan
    changed anything, the others mid-step."""
    work = WorkArrays(points, tri, twin, marker, component, vedge, vertex_marker, state,
                      state_float, queue, obtuse_queue, params, component_area, apex, seg_apex,
                      event, event_point, path, flips, stack, record)
    while True:
        if resume != Pause.STAR:
            pend_b, pend_a, pend_r = -1, -1, 0.0
            if state[Field.PENDING_B] >= 0:
                if not plan_pending(work):
                    continue
            elif pop_target(work, False):
                if not plan_lepp(work):
                    return Status.DONE, Pause.PATH, budget, -1, -1, 0, 0, 0
            elif params[Param.NONOBTUSE] <= 0.0:
                return Status.DONE, Pause.NONE, budget, -1, -1, 0, 0, 0
            elif state[Field.PHASE] == Phase.LEPP:
                return Status.DONE, Pause.PHASE, budget, -1, -1, 0, 0, 0
            elif pop_target(work, True):
                pend_b, pend_a, pend_r = plan_obtuse(work)
            else:
                return Status.DONE, Pause.NONE, budget, -1, -1, 0, 0, 0
            if state[Field.N_VERTICES] >= state[Field.MAX_POINTS]:
                return Status.POINT_LIMIT, Pause.NONE, budget, -1, -1, 0, 0, 0
            if not _room(work):
                return Status.NEED_ROOM, Pause.NONE, budget, -1, -1, 0, 0, 0
            if refuse_unsafe(work):
                continue
            if peek_only:
                return Status.PEEKED, Pause.NONE, budget, -1, -1, 0, 0, 0
            # Recorded before the insertion, which neither reads nor writes what it counts,
            # so that a step paused in its flips or its star is recorded once.
            _record(work, event[EventField.CASE], pend_b, pend_a, pend_r)
            v, inside, flipped, n_flips, sp, n_logged = insert_planned(work)
            if flipped != FLIPS_DONE:
                return Status.DONE, Pause.FLIPS, budget, v, inside, n_flips, sp, n_logged
            e = -1
        e = queue_star(work, v, inside, e)
        if e >= 0:
            return Status.DONE, Pause.STAR, budget, v, inside, e, 0, 0
        resume = Pause.NONE
        budget -= 1
        if budget <= 0:
            return Status.BUDGET_SPENT, Pause.NONE, budget, -1, -1, 0, 0, 0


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
