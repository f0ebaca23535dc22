"""The refinement's two work queues: triangles that need work, in the order found.

A queue is an ``(n, QUEUE_WIDTH)`` int32 array of rows ``(t, a, b, c, case)``: the triangle,
its three vertices when queued (to tell whether it still exists: a triangle slot is reused
when a flip or split replaces the triangle) and why it needs work. Its live part runs from
``state[head]`` to ``state[tail]`` (see meshcore.refinement.state): the Lepp queue between
Field.HEAD and Field.TAIL, the obtuse queue between Field.OBTUSE_HEAD and Field.OBTUSE_TAIL.
Rows are appended at the tail and popped at the head; a full queue is copied into a longer
one, without its consumed head.

The Lepp queue of our variant (Param.WORST_FIRST) is a priority queue instead: a binary heap
on ``queue[head:tail]`` (head stays where seeding left it), smallest angle first, then first
come first (rows ``(..., key, seq)``, see :func:`lepp_key`), and after it the triangles too
large, in the order found (one key: the seeded ones in the heap, those found in the Lepp
stage in a first-in first-out queue kept in the obtuse queue's array, which the Lepp stage
does not use; in the postprocess, where it does, in the heap). With off-centres
(meshcore.refinement.lepp.offcentre_in_lepp) taking the worst triangle first saves points: a
bad triangle's off-centre then goes in before its milder neighbours are refined around it
(benchmarks/bench_points.py). Triangle's own order differs: shortest edge first (its queues
are keyed by the squared shortest edge); in our loop that order cost points (1.027 times
Triangle's vertices over bench_points' set, against 1.007 smallest angle first, before the
coarsening).

The target being worked on is kept in the state as a row of its own (Field.CURRENT ..
Field.CURRENT_CASE, Field.OBTUSE_CURRENT .. Field.OBTUSE_CASE): it stays the target until it
is destroyed ("while t remains without being modified", Figure 9).
"""

from __future__ import annotations

import numpy as np

from .._compile import FLOATS, INT32_ROWS, INT32S, INT64S, POINTS, njit
from ..kernels import fan_start
from ..topology import prev_edge
from .lepp import needs_work
from .nonobtuse import obtuse_target
from .state import QUEUE_KEY, QUEUE_SEQ, QUEUE_WIDTH, Case, Field, Param, Phase


@njit(cache=True, inline="always")
def _same_triangle(tri, t, a, b, c):
    e0 = 3 * t
    x = tri[e0]
    y = tri[e0 + 1]
    z = tri[e0 + 2]
    return ((x == a and y == b and z == c) or (x == b and y == c and z == a)
            or (x == c and y == a and z == b))


@njit(cache=True)
def grown_queue(queue, state, head_slot, tail_slot):
    """A longer copy of the queue's live part (the consumed head is dropped)."""
    head = state[head_slot]
    tail = state[tail_slot]
    live = tail - head
    longer = np.empty((max(2 * live, 64) + 64, QUEUE_WIDTH), np.int32)
    longer[:live] = queue[head:tail]
    state[head_slot] = 0
    state[tail_slot] = live
    return longer


@njit(cache=True, inline="always")
def append(queue, state, t, tri, tail_slot, case):
    """Append triangle ``t`` (row: t, its three vertices, ``case``) to the queue whose tail
    is ``state[tail_slot]``, known to have room.

    On the Lepp queue, while the triangle keeps those vertices the case stays true: it
    depends only on the triangle's corners, the markers of its edges and its component, none
    of which change without the triangle being replaced."""
    tail = state[tail_slot]
    queue[tail, 0] = t
    queue[tail, 1] = tri[3 * t]
    queue[tail, 2] = tri[3 * t + 1]
    queue[tail, 3] = tri[3 * t + 2]
    queue[tail, 4] = case
    state[tail_slot] = tail + 1


# Priorities on the worst-first Lepp queue: a bad angle's bucket of its sin^2 (finer than the
# angles' differences that matter, coarse enough that ties keep their order of arrival, and
# so neighbouring triangles together), every triangle too large after every bad one.
KEY_BUCKETS = 4096
KEY_TOO_LARGE = KEY_BUCKETS


@njit(cache=True, inline="always")
def lepp_key(points, tri, t, case):
    """The priority of triangle ``t`` on the worst-first Lepp queue (smaller: sooner)."""
    if case != Case.BAD_ANGLE:
        return KEY_TOO_LARGE
    a = tri[3 * t]
    b = tri[3 * t + 1]
    c = tri[3 * t + 2]
    ux = points[b, 0] - points[a, 0]
    uy = points[b, 1] - points[a, 1]
    wx = points[c, 0] - points[a, 0]
    wy = points[c, 1] - points[a, 1]
    area2 = ux * wy - uy * wx
    len_ab = ux * ux + uy * uy
    len_ca = wx * wx + wy * wy
    len_bc = (wx - ux) * (wx - ux) + (wy - uy) * (wy - uy)
    # sin^2 of the smallest angle: area2^2 over the product of its two edges (the longer two).
    shortest = min(len_ab, len_bc, len_ca)
    product = len_ab * len_bc * len_ca / shortest if shortest > 0.0 else 0.0
    sin2 = area2 * area2 / product if product > 0.0 else 0.0
    return min(int(sin2 * KEY_BUCKETS), KEY_BUCKETS - 1)


@njit(cache=True, inline="always")
def _before(queue, i, j):
    """Whether heap row i goes before row j: smaller key, then earlier arrival."""
    return (queue[i, QUEUE_KEY] < queue[j, QUEUE_KEY]
            or (queue[i, QUEUE_KEY] == queue[j, QUEUE_KEY]
                and queue[i, QUEUE_SEQ] < queue[j, QUEUE_SEQ]))


@njit(cache=True, inline="always")
def _swap_rows(queue, i, j):
    for k in range(QUEUE_WIDTH):
        x = queue[i, k]
        queue[i, k] = queue[j, k]
        queue[j, k] = x


@njit(cache=True, inline="always")
def heap_append(queue, state, t, tri, points, case):
    """Push a row on the worst-first Lepp queue, known to have room."""
    tail = state[Field.TAIL]
    append(queue, state, t, tri, Field.TAIL, case)
    queue[tail, QUEUE_KEY] = lepp_key(points, tri, t, case)
    queue[tail, QUEUE_SEQ] = state[Field.N_PUSHED]
    state[Field.N_PUSHED] += 1
    head = state[Field.HEAD]
    i = tail - head
    while i > 0:
        parent = (i - 1) // 2
        if not _before(queue, head + i, head + parent):
            break
        _swap_rows(queue, head + i, head + parent)
        i = parent


@njit(cache=True, inline="always")
def _heap_remove_top(queue, state):
    """Drop the top row of the worst-first Lepp queue (not empty)."""
    head = state[Field.HEAD]
    last = state[Field.TAIL] - 1
    state[Field.TAIL] = last
    if last == head:
        return
    for k in range(QUEUE_WIDTH):
        queue[head, k] = queue[last, k]
    n = last - head
    i = 0
    while True:
        child = 2 * i + 1
        if child >= n:
            break
        if child + 1 < n and _before(queue, head + child + 1, head + child):
            child += 1
        if not _before(queue, head + child, head + i):
            break
        _swap_rows(queue, head + i, head + child)
        i = child


@njit(cache=True,
      export=(POINTS, INT32S, INT32S, INT32S, INT64S, INT32_ROWS, FLOATS, FLOATS, INT32S))
def seed_queue(points, tri, marker, component, state, queue, params, component_area, seg_apex):
    """Queue every triangle that needs work, in index order (by priority when the queue is
    taken worst first). Returns the queue."""
    state[Field.HEAD] = 0
    state[Field.TAIL] = 0
    state[Field.N_PUSHED] = 0
    worst_first = params[Param.WORST_FIRST] > 0.0
    for t in range(state[Field.N_TRIANGLES]):
        case = needs_work(points, tri, marker, component, t, params, component_area, seg_apex)
        if case == Case.NONE:
            continue
        if state[Field.TAIL] == queue.shape[0]:
            queue = grown_queue(queue, state, Field.HEAD, Field.TAIL)
        if worst_first:
            heap_append(queue, state, t, tri, points, case)
        else:
            append(queue, state, t, tri, Field.TAIL, case)
    return queue


@njit(cache=True)
def seed_obtuse_queue(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2):
    """Queue every boundary- or interface-obtuse triangle the postprocess is to fix, in index
    order."""
    state[Field.OBTUSE_HEAD] = 0
    state[Field.OBTUSE_TAIL] = 0
    t = _seed_obtuse_from(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2, 0)
    while t >= 0:
        obtuse_queue = grown_queue(obtuse_queue, state, Field.OBTUSE_HEAD, Field.OBTUSE_TAIL)
        t = _seed_obtuse_from(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2, t)
    return obtuse_queue


@njit(cache=True, _nrt=False)
def _seed_obtuse_from(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2, t):
    """:func:`seed_obtuse_queue`'s scan, from triangle ``t`` on. Returns -1 when done, or the
    triangle to go on from once the queue, full, has room. Compiled without numba's runtime
    (it allocates nothing), so the arrays the inlined :func:`obtuse_target` binds for each
    triangle keep no atomic reference counts (12.4 M instructions of them in two meshings
    at 1e5 triangles, as many as the scan itself: benchmarks/RESULTS.md)."""
    while t < state[Field.N_TRIANGLES]:
        if obtuse_target(points, tri, marker, seg_apex, wedge_cos2, t) >= 0:
            if state[Field.OBTUSE_TAIL] == obtuse_queue.shape[0]:
                return t
            append(obtuse_queue, state, t, tri, Field.OBTUSE_TAIL, Case.NONE)
        t += 1
    return -1


@njit(cache=True, inline="always")
def pop_target(work, obtuse):
    """Make the target row of the Lepp queue (or, with ``obtuse``, of the obtuse queue) the
    next triangle that still exists (and, for the obtuse queue, is still obtuse opposite a
    constrained edge): the current target while it lasts, else the next live row popped
    from the queue. Returns whether there is one. ``work``: a
    :data:`~meshcore.refinement.state.Work`.

    A Lepp row stays true while its triangle exists (see :func:`append`); an obtuse row is
    checked again, since the postprocess may have fixed its triangle from the other side."""
    if obtuse:
        queue = work.obtuse_queue
        head_slot, tail_slot, target_slot = (Field.OBTUSE_HEAD, Field.OBTUSE_TAIL,
                                             Field.OBTUSE_CURRENT)
    else:
        queue = work.queue
        head_slot, tail_slot, target_slot = Field.HEAD, Field.TAIL, Field.CURRENT
    state = work.state
    tri = work.tri
    cur = state[target_slot]
    if cur >= 0 and _same_triangle(tri, cur, state[target_slot + 1], state[target_slot + 2],
                                   state[target_slot + 3]):
        if not obtuse or _still_obtuse(work, cur):
            return True
    state[target_slot] = -1
    heap = not obtuse and work.params[Param.WORST_FIRST] > 0.0
    # Worst first, in the Lepp stage: the heap, then the triangles too large, in the order
    # found, kept in the obtuse queue's array, unused until the postprocess (see
    # _check_and_push). The heap's own rows too large were seeded before any of those.
    large = heap and state[Field.PHASE] == Phase.LEPP
    while True:
        from_large = False
        if state[head_slot] < state[tail_slot]:
            h = state[head_slot]
        elif large and state[Field.OBTUSE_HEAD] < state[Field.OBTUSE_TAIL]:
            queue = work.obtuse_queue
            h = state[Field.OBTUSE_HEAD]
            from_large = True
        else:
            return False
        t = queue[h, 0]
        a = queue[h, 1]
        b = queue[h, 2]
        c = queue[h, 3]
        case = queue[h, 4]
        if from_large:
            state[Field.OBTUSE_HEAD] = h + 1
            queue = work.queue
        elif heap:
            _heap_remove_top(queue, state)
        else:
            state[head_slot] = h + 1
        if t >= state[Field.N_TRIANGLES] or not _same_triangle(tri, t, a, b, c):
            continue
        if obtuse and not _still_obtuse(work, t):
            continue
        state[target_slot] = t
        state[target_slot + 1] = tri[3 * t]
        state[target_slot + 2] = tri[3 * t + 1]
        state[target_slot + 3] = tri[3 * t + 2]
        state[target_slot + 4] = case
        return True


@njit(cache=True, inline="always")
def _still_obtuse(work, t):
    return obtuse_target(work.points, work.tri, work.marker, work.seg_apex,
                         work.params[Param.WEDGE_COS2], t) >= 0


@njit(cache=True, inline="always")
def _check_and_push(points, tri, marker, component, params, component_area, seg_apex, state,
                    queue, obtuse_queue, t):
    """Queue triangle ``t`` where it needs work; both queues must have room for one more.

    In the paper's variant (Param.PAPER) the postprocess hands nothing back to the Lepp
    stage: section 5 removes obtuse angles only, and lets the smallest angle drop."""
    if state[Field.PHASE] == Phase.LEPP or params[Param.PAPER] <= 0.0:
        case = needs_work(points, tri, marker, component, t, params, component_area, seg_apex)
        if case != Case.NONE:
            if params[Param.WORST_FIRST] <= 0.0:
                append(queue, state, t, tri, Field.TAIL, case)
            elif case == Case.TOO_LARGE and state[Field.PHASE] == Phase.LEPP:
                # In the order found, after every bad angle: a heap of them all cost
                # O(log n) cache misses per step (0.50 -> 0.91 s at 1e6 triangles).
                append(obtuse_queue, state, t, tri, Field.OBTUSE_TAIL, case)
            else:
                heap_append(queue, state, t, tri, points, case)
    if (state[Field.PHASE] == Phase.OBTUSE
            and obtuse_target(points, tri, marker, seg_apex, params[Param.WEDGE_COS2], t) >= 0):
        append(obtuse_queue, state, t, tri, Field.OBTUSE_TAIL, Case.NONE)


@njit(cache=True, inline="always")
def queue_star(work, v, inside, e):
    """Queue what the insertion of vertex ``v`` (inside triangle ``inside``, or on an edge
    for -1) touched, from its half-edge ``e`` on (-1: from the start). Returns -1 when done,
    or, when a queue is full (rare), the half-edge to go on from once
    :func:`make_queue_room` has grown it. Allocates nothing, so that the loop's core,
    compiled without numba's runtime, runs it. ``work``: a
    :data:`~meshcore.refinement.state.Work`.

    Every flip after an insertion replaces two triangles by two that have the new vertex as
    a corner, so the triangles the step made or changed are exactly the star of v: each is
    checked once. A point inside a triangle has a closed star; one on an edge may sit on the
    boundary."""
    return _queue_star_from(work.points, work.tri, work.twin, work.marker, work.component,
                            work.vedge, work.params, work.component_area, work.seg_apex,
                            work.state, work.queue, work.obtuse_queue, v, inside, e)


@njit(cache=True, inline="always")
def make_queue_room(work):
    """Replace whichever queue is full by a longer one (see :func:`queue_star`). ``work``: a
    :data:`~meshcore.refinement.state.Work` record."""
    if work.state[Field.TAIL] == work.queue.shape[0]:
        work.queue = grown_queue(work.queue, work.state, Field.HEAD, Field.TAIL)
    if work.state[Field.OBTUSE_TAIL] == work.obtuse_queue.shape[0]:
        work.obtuse_queue = grown_queue(work.obtuse_queue, work.state, Field.OBTUSE_HEAD,
                                        Field.OBTUSE_TAIL)


@njit(cache=True, inline="always")
def _queue_star_from(points, tri, twin, marker, component, vedge, params, component_area,
                     seg_apex, state, queue, obtuse_queue, v, inside, e):
    """:func:`queue_star`'s walk around ``v``, from its half-edge ``e`` on (-1: from the
    start). Returns -1 when the star is done, or the half-edge to go on from once the
    queues have room, when one of them is full. Allocates nothing: inlined into the loop's
    core, which numba's runtime does not run, the arrays its inlined helpers
    (:func:`needs_work`, :func:`obtuse_target`) bind for each triangle keep no reference
    counts, and its own 12 are not passed through a call (84 fields written to the stack
    and read back on every step when it was one)."""
    start = vedge[v] if inside >= 0 else fan_start(twin, vedge, v)
    if e < 0:
        e = start
    while True:
        if state[Field.TAIL] == queue.shape[0] or state[Field.OBTUSE_TAIL] == obtuse_queue.shape[0]:
            return e
        _check_and_push(points, tri, marker, component, params, component_area, seg_apex,
                        state, queue, obtuse_queue, e // 3)
        g = twin[prev_edge(e)]
        if g < 0 or g == start:
            return -1
        e = g
