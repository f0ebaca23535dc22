"""Compiled primitives on the half-edge arrays: flips, point insertion, edge splits, walks.

Every routine takes the raw arrays (see :mod:`meshcore.topology` for the conventions) and keeps
``tri``, ``twin``, ``marker`` and ``vedge`` consistent. None of them allocates per call in the
hot path; callers guarantee capacity (room for two more triangles per inserted vertex).
The same source runs under ``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

import numpy as np

from ._compile import FLOAT64, INT32S, INT64, INT64_ROWS, INT64S, POINTS, njit
from .predicates import incircle_inline, orient2d
from .topology import next_edge, prev_edge

# Results of locate(): where a point fell.
IN_TRIANGLE = 0
ON_EDGE = 1
ON_VERTEX = 2
LOCATE_FAILED = 3


@njit(cache=True, inline="always")
def _link(twin, marker, x, y, m):
    twin[x] = y
    marker[x] = m
    if y >= 0:
        twin[y] = x
        marker[y] = m


@njit(cache=True, inline="always")
def flip(tri, twin, marker, vedge, e):
    """Flip the edge of half-edge ``e``, which must have a twin and form a convex quad.

    ::

               c                      c
              /|\\                    / \\
             / | \\                  / t0\\
       e2   /  |  \\  e1           a-------b      before: t0 = (a, b, c) with e = a->b,
           / t0|t1 \\              \\  t1 /               t1 = (b, a, d) with twin f = b->a
          a    |    b     <--      \\   /
           \\   |e  /                 d            after:  t0 = (c, a, d), t1 = (d, b, c)
            \\  |  /                                      new diagonal e2 = d->c, f2 = c->d
             \\ | /       (left: after, the diagonal c-d; right: before, the diagonal a-b)
               d

    Outer edges keep their twins and markers; returns nothing.
    """
    f = twin[e]
    e1 = next_edge(e)
    e2 = prev_edge(e)
    f1 = next_edge(f)
    f2 = prev_edge(f)
    a = tri[e]
    b = tri[e1]
    c = tri[e2]
    d = tri[f2]
    te1 = twin[e1]
    me1 = marker[e1]
    te2 = twin[e2]
    me2 = marker[e2]
    tf1 = twin[f1]
    mf1 = marker[f1]
    tf2 = twin[f2]
    mf2 = marker[f2]
    tri[e] = c
    tri[e1] = a
    tri[e2] = d
    tri[f] = d
    tri[f1] = b
    tri[f2] = c
    _link(twin, marker, e, te2, me2)
    _link(twin, marker, e1, tf1, mf1)
    _link(twin, marker, f, tf2, mf2)
    _link(twin, marker, f1, te1, me1)
    _link(twin, marker, e2, f2, 0)
    vedge[a] = e1
    vedge[b] = f1
    vedge[c] = e
    vedge[d] = f


# Results of lawson_flips(): why it returned.
FLIPS_DONE = 0        # no suspect left: the triangulation is constrained Delaunay again
FLIPS_NEED_ROOM = 1   # the next flip needs a longer stack or flip log: grow it, call again


@njit(cache=True, _nrt=False)
def lawson_flips(points, tri, twin, marker, vedge, stack, sp, flip_log, n_logged, all_sides):
    """The flip loop of :func:`legalize` and :func:`legalize_new_point`: Lawson's flips from
    the suspect half-edges ``stack[:sp]`` (constrained edges never flip), each flip's two
    triangles appended to ``flip_log`` from ``n_logged`` on when it is not empty. Returns
    ``(status, n_flips, sp, n_logged)``: FLIPS_DONE, or FLIPS_NEED_ROOM when a flip would
    push past the end of ``stack`` (four items past ``sp`` with ``all_sides``, two without)
    or log past the end of ``flip_log``. Then nothing of that flip is done, its suspect is
    back on ``stack[:sp]``, and a call on longer arrays from that ``sp`` and ``n_logged``
    goes on exactly where this one stopped.

    Compiled without numba's runtime (``_nrt=False``, as :func:`locate`): it allocates
    nothing, so none of the arrays the inlined :func:`flip` binds keeps atomic reference
    counts (in the refinement loop they cost legalize 14.7 M instructions to its own 175.5 M
    in two meshings at 1e5 triangles: benchmarks/RESULTS.md).
    """
    return lawson_flips_inline(points, tri, twin, marker, vedge, stack, sp, flip_log, n_logged,
                               all_sides)


@njit(cache=True, inline="always")
def lawson_flips_inline(points, tri, twin, marker, vedge, stack, sp, flip_log, n_logged,
                        all_sides):
    """:func:`lawson_flips`, inlined: for the refinement loop's core, which numba's runtime
    does not run either, so that its six arrays are not passed through a call on every
    insertion (42 fields written to the stack and read back)."""
    logging = flip_log.shape[0] > 0
    pushed = 4 if all_sides else 2
    n_flips = 0
    while sp > 0:
        sp -= 1
        e = stack[sp]
        f = twin[e]
        if f < 0 or marker[e] != 0:
            continue
        a = tri[e]
        b = tri[next_edge(e)]
        c = tri[prev_edge(e)]
        d = tri[prev_edge(f)]
        if incircle_inline(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                    points[c, 0], points[c, 1], points[d, 0], points[d, 1]) <= 0.0:
            continue
        if sp + pushed > stack.shape[0] or (logging and n_logged + 2 > flip_log.shape[0]):
            return FLIPS_NEED_ROOM, n_flips, sp + 1, n_logged
        flip(tri, twin, marker, vedge, e)
        n_flips += 1
        if logging:
            flip_log[n_logged] = e // 3
            flip_log[n_logged + 1] = f // 3
            n_logged += 2
        # After the flip, t0 = (c, a, d) and t1 = (d, b, c): a->d and d->b face c, the new
        # point when there is one.
        stack[sp] = next_edge(e)
        stack[sp + 1] = f
        sp += 2
        if all_sides:
            stack[sp] = e
            stack[sp + 1] = next_edge(f)
            sp += 2
    return FLIPS_DONE, n_flips, sp, n_logged


@njit(cache=True)
def legalize(points, tri, twin, marker, vedge, stack, sp, flip_log, n_logged, all_sides=False):
    """Lawson's flips from the suspect half-edges ``stack[:sp]``, restoring the constrained
    Delaunay property (constrained edges never flip): :func:`lawson_flips`, on a stack and a
    flip log grown as it needs.

    After an insertion the suspects face the new point p, and after a flip only the two edges
    then facing p can be illegal. With ``all_sides`` (no new point, as after segment
    recovery) all four outer edges of each flip become suspects. When ``flip_log`` is not
    empty, the two triangles of each flip are appended to it from ``n_logged`` on (it grows
    as needed). Returns ``(n_flips, stack, flip_log, n_logged)``; stack and log may be new,
    larger arrays.
    """
    n_flips = 0
    while True:
        status, n, sp, n_logged = lawson_flips(points, tri, twin, marker, vedge, stack, sp,
                                               flip_log, n_logged, all_sides)
        n_flips += n
        if status == FLIPS_DONE:
            return n_flips, stack, flip_log, n_logged
        stack, flip_log = _grown_for_flip(stack, sp, flip_log, n_logged)


@njit(cache=True, inline="always")
def _grown_for_flip(stack, sp, flip_log, n_logged):
    """The stack and flip log that :func:`lawson_flips` asked for (FLIPS_NEED_ROOM, having
    returned ``sp`` and ``n_logged``): room for one more flip's suspects and its log."""
    stack = grown_to(stack, sp + 3)
    if flip_log.shape[0] > 0:
        flip_log = grown_to(flip_log, n_logged + 2)
    return stack, flip_log


@njit(cache=True, _nrt=False)
def legalize_new_point(points, tri, twin, marker, vedge, stack, sp):
    """:func:`legalize` after inserting a point p, without a flip log, on a stack that never
    grows; returns the number of flips.

    Precondition: ``stack`` holds at least as many items as p will have triangles around it
    (the number of vertices plus 3 always suffices). Every suspect on the stack is the edge
    facing p of a distinct triangle at p: a flip pops one and pushes the two that then face
    p, in the two triangles it made, and touches no other triangle at p. So the stack never
    holds more items than p has triangles, and :func:`lawson_flips` never asks for room.
    Returning no array keeps the insertion loop that calls this free of reference counting
    (a quarter of build_delaunay's time when it called :func:`legalize`, which returns its
    stack); compiled without numba's runtime, as :func:`lawson_flips` is.
    """
    _, n_flips, _, _ = lawson_flips(points, tri, twin, marker, vedge, stack, sp, stack[:0], 0,
                                    False)
    return n_flips


@njit(cache=True, inline="always")
def grown_to(a, n):
    """``a`` (a 1-d int32 array) if it holds ``n`` items, else a copy with room (doubling)."""
    if n <= a.shape[0]:
        return a
    longer = np.empty(max(n, 2 * a.shape[0] + 8), np.int32)
    longer[: a.shape[0]] = a
    return longer


@njit(cache=True, inline="always")
def insert_in_triangle(tri, twin, marker, vedge, t, v, n_triangles, stack):
    """Split triangle ``t`` = (a, b, c) into (a, b, v), (b, c, v), (c, a, v).

    Uses slots ``n_triangles`` and ``n_triangles + 1``; pushes the three edges facing ``v``
    onto ``stack[0:3]`` for :func:`legalize`. Returns the new triangle count.
    """
    e0 = 3 * t
    e1 = e0 + 1
    e2 = e0 + 2
    a = tri[e0]
    b = tri[e1]
    c = tri[e2]
    g0 = 3 * n_triangles
    h0 = g0 + 3
    te1 = twin[e1]
    me1 = marker[e1]
    te2 = twin[e2]
    me2 = marker[e2]
    tri[e2] = v
    tri[g0] = b
    tri[g0 + 1] = c
    tri[g0 + 2] = v
    tri[h0] = c
    tri[h0 + 1] = a
    tri[h0 + 2] = v
    _link(twin, marker, g0, te1, me1)
    _link(twin, marker, h0, te2, me2)
    _link(twin, marker, e1, g0 + 2, 0)
    _link(twin, marker, g0 + 1, h0 + 2, 0)
    _link(twin, marker, h0 + 1, e2, 0)
    vedge[v] = e2
    vedge[a] = e0
    vedge[b] = g0
    vedge[c] = h0
    stack[0] = e0
    stack[1] = g0
    stack[2] = h0
    return n_triangles + 2


@njit(cache=True, inline="always")
def split_edge(tri, twin, marker, vedge, e, v, n_triangles, stack):
    """Put vertex ``v`` on the edge of half-edge ``e`` = a->b.

    ::

                 c                         t0 = (a, v, c)   t2 = (v, b, c)
                / \\                        t1 = (b, v, d)   t3 = (v, a, d)
               / | \\
              /t0|t2\\          a-v and v-b keep the edge's marker (a split segment stays
             a---v---b         constrained); v-c and v-d are free.
              \\t3|t1/
               \\ | /           On the boundary (no twin) only t0 and t2 exist.
                 d

    Returns ``(new n_triangles, number of edges pushed on stack)``.
    """
    f = twin[e]
    m = marker[e]
    e1 = next_edge(e)
    e2 = prev_edge(e)
    a = tri[e]
    b = tri[e1]
    c = tri[e2]
    g0 = 3 * n_triangles
    te1 = twin[e1]
    me1 = marker[e1]
    tri[e1] = v
    tri[g0] = v
    tri[g0 + 1] = b
    tri[g0 + 2] = c
    _link(twin, marker, g0 + 1, te1, me1)
    _link(twin, marker, e1, g0 + 2, 0)
    vedge[v] = e1
    vedge[a] = e
    vedge[b] = g0 + 1
    vedge[c] = e2
    stack[0] = e2
    stack[1] = g0 + 1
    if f < 0:
        _link(twin, marker, e, -1, m)
        _link(twin, marker, g0, -1, m)
        return n_triangles + 1, 2
    f1 = next_edge(f)
    f2 = prev_edge(f)
    d = tri[f2]
    h0 = g0 + 3
    tf1 = twin[f1]
    mf1 = marker[f1]
    tri[f1] = v
    tri[h0] = v
    tri[h0 + 1] = a
    tri[h0 + 2] = d
    _link(twin, marker, h0 + 1, tf1, mf1)
    _link(twin, marker, f1, h0 + 2, 0)
    _link(twin, marker, e, h0, m)
    _link(twin, marker, g0, f, m)
    vedge[a] = e
    vedge[d] = f2
    stack[2] = f2
    stack[3] = h0 + 1
    return n_triangles + 2, 4


@njit(cache=True, _nrt=False, export=(POINTS, INT32S, INT32S, FLOAT64, FLOAT64, INT64, INT64))
def locate(points, tri, twin, px, py, t, seed):
    """Walk from triangle ``t`` to the one containing (px, py).

    A visibility walk with a pseudo-random choice of the first edge tested, which ends on
    Delaunay triangulations. Returns ``(kind, t, e, seed)``: IN_TRIANGLE with e = -1, ON_EDGE
    with the half-edge e it lies on, ON_VERTEX with e a half-edge starting at that vertex, or
    LOCATE_FAILED when the walk leaves the mesh (t = -1) or exceeds its step budget.
    Compiled without numba's runtime (it allocates nothing), so its array reads keep no
    reference counts: it runs once per inserted point.
    """
    n_steps = 0
    max_steps = 8 * (tri.shape[0] // 3) + 64
    while True:
        n_steps += 1
        if n_steps > max_steps or t < 0:
            return LOCATE_FAILED, t, -1, seed
        seed = (seed * 1103515245 + 12345) & 0x7FFFFFFF
        start = (seed >> 16) % 3
        moved = False
        n_zero = 0
        zero_e = -1
        for i in range(3):
            e = 3 * t + (start + i) % 3
            a = tri[e]
            b = tri[next_edge(e)]
            o = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
            if o < 0.0:
                t = twin[e] // 3 if twin[e] >= 0 else -1
                moved = True
                break
            if o == 0.0:
                n_zero += 1
                zero_e = e
        if moved:
            continue
        if n_zero == 0:
            return IN_TRIANGLE, t, -1, seed
        # On an edge, or on a vertex when two edge lines pass through the point.
        for k in range(3):
            e = 3 * t + k
            v = tri[e]
            if points[v, 0] == px and points[v, 1] == py:
                return ON_VERTEX, t, e, seed
        return ON_EDGE, t, zero_e, seed


@njit(cache=True)
def find_edge(tri, twin, vedge, u, w):
    """The half-edge u->w, or -1. Rotates around u both ways, so it works on the boundary."""
    e0 = vedge[u]
    if e0 < 0:
        return -1
    e = e0
    while True:
        if tri[next_edge(e)] == w:
            return e
        g = twin[prev_edge(e)]
        if g < 0:
            break
        e = g
        if e == e0:
            return -1
    e = e0
    while True:
        g = twin[e]
        if g < 0:
            return -1
        e = next_edge(g)
        if e == e0:
            return -1
        if tri[next_edge(e)] == w:
            return e


@njit(cache=True, export=(INT32S, INT64))
def half_edges_by_origin(tri, n_vertices):
    """The half-edges grouped by origin vertex: those leaving v are
    ``order[start[v]:start[v + 1]]``, in increasing order (a counting sort)."""
    start = np.zeros(n_vertices + 1, np.int64)
    for e in range(tri.shape[0]):
        start[tri[e] + 1] += 1
    for v in range(n_vertices):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    order = np.empty(tri.shape[0], np.int64)
    for e in range(tri.shape[0]):
        order[fill[tri[e]]] = e
        fill[tri[e]] += 1
    return start, order


@njit(cache=True, export=(INT32S, INT64S, INT64S))
def match_twins(tri, start, order):
    """The twin of every half-edge u -> w: the first half-edge w -> u leaving w (-1: none).
    ``start``, ``order``: :func:`half_edges_by_origin`."""
    twin = np.full(tri.shape[0], -1, np.int32)
    for e in range(tri.shape[0]):
        u = tri[e]
        w = tri[next_edge(e)]
        for k in range(start[w], start[w + 1]):
            f = order[k]
            if tri[next_edge(f)] == u:
                twin[e] = f
                break
    return twin


@njit(cache=True, export=(INT32S, INT64S, INT64S, INT64_ROWS, INT32S, INT32S))
def mark_segments(tri, start, order, segments, markers, marker):
    """Give each half-edge along segment s (either way) the marker ``markers[s]``; a later
    segment on the same edge wins, and a segment that is no edge marks nothing."""
    for s in range(segments.shape[0]):
        for a, b in ((segments[s, 0], segments[s, 1]), (segments[s, 1], segments[s, 0])):
            for k in range(start[a], start[a + 1]):
                e = order[k]
                if tri[next_edge(e)] == b:
                    marker[e] = markers[s]


# Not inlined, and compiled without numba's runtime (it allocates nothing), for the reference
# counts its loop would keep on the arrays it binds.
@njit(cache=True, _nrt=False)
def fan_start(twin, vedge, b):
    """Where rotations around vertex ``b`` start: its boundary half-edge when it has one
    (reached rotating clockwise), any half-edge from it otherwise. From there each triangle
    at ``b`` is visited counter-clockwise through ``twin[prev_edge(e)]``; on an open fan the
    last triangle's edge into ``b`` is the other boundary edge."""
    e = vedge[b]
    e0 = e
    while True:
        g = twin[e]
        if g < 0:
            return e
        e = next_edge(g)
        if e == e0:
            return e


@njit(cache=True)
def legalize_spokes(points, tri, twin, marker, vedge, v, stack, flips, n_logged):
    """Lawson flips from the free edges at vertex ``v``, for a point put on an edge it is
    not exactly on (a midpoint or a crossing computed in floating point): there the edges
    at ``v`` need not be locally Delaunay, as they are for a point exactly on the edge.
    Returns ``(n_flips, stack, flips, n_logged)`` as :func:`legalize` does."""
    e = fan_start(twin, vedge, v)
    start = e
    sp = 0
    while True:
        if marker[e] == 0 and twin[e] >= 0:
            stack = grown_to(stack, sp + 1)
            stack[sp] = e
            sp += 1
        g = twin[prev_edge(e)]
        if g < 0 or g == start:
            break
        e = g
    return legalize(points, tri, twin, marker, vedge, stack, sp, flips, n_logged, True)
