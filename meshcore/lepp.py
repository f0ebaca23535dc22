"""Lepp-Delaunay refinement (the paper's section 4): compiled kernels of the resumable loop.

One step of the loop:

1. take the current target triangle, or the next one in the work queue that still exists and
   still needs work: a smallest angle below the threshold (not a boundary-constrained angle),
   or an area above its region's limit;
2. compute its longest-edge propagation path Lepp(t): t0 = t, then t(i+1) is the neighbour
   across the longest edge of t(i), until the longest edge is constrained (a terminal boundary
   triangle) or is also the longest edge of the neighbour (a terminal pair);
3. choose the point (Figure 9, see :func:`choose_split`): the midpoint of the terminal edge,
   or of a boundary or interface edge of the terminal triangles that this midpoint would
   encroach upon;
4. insert it by splitting that edge, then restore the constrained Delaunay property with flips;
   every triangle the insertion touched is checked and queued when it needs work.

The target stays current until it is destroyed ("while t remains without being modified").

All state lives in arrays (see ``ST_*``), so a run can stop after any number of steps and go on
later, bit for bit as if it had never stopped: the batch path calls :func:`advance` with a large
budget, the stepping interface with a budget of one.

Conventions for ties: the longest edge of a triangle is found with squared lengths in floating
point; an edge by which the path entered a triangle wins ties (so the path ends there: the
shortest path, as the paper asks), and otherwise the lower edge index k wins. Along a path the
longest edge then strictly grows, so a path never revisits a triangle.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from numba import njit, objmode

from .kernels import legalize, split_edge
from .topology import next_edge, prev_edge

# Indices into the int64 state vector.
ST_HEAD = 0        # work queue: first live entry
ST_TAIL = 1        # work queue: one past the last entry
ST_CUR = 2         # current target triangle, or -1
ST_CA = 3          # its three vertices, to tell whether it still exists
ST_CB = 4
ST_CC = 5
ST_CASE = 6        # why the current target needs work (CASE_*)
ST_NV = 7          # number of vertices
ST_NT = 8          # number of triangles
ST_STEPS = 9       # insertions so far
ST_MAX_POINTS = 10
ST_SEED_DONE = 11  # 1 once the initial queue has been filled
ST_COUNT0 = 16     # insertions per case: ST_COUNT0 + case
ST_LEN = 32

# Why a target needs work / what kind of point went in.
CASE_NONE = 0
CASE_BAD_ANGLE = 1
CASE_TOO_LARGE = 2
CASE_NAMES = ("none", "bad-angle", "too-large")

# Where the point goes (event field EV_WHERE).
WHERE_TERMINAL = 0     # midpoint of the terminal edge
WHERE_BOUNDARY = 1     # midpoint of a constrained edge of t* (Figure 9's boundary rule)
WHERE_SHELL = 2        # a constrained edge at a small input angle, split on a concentric shell

# Status returned by advance().
DONE = 0
BUDGET_SPENT = 1
NEED_ROOM = 2
POINT_LIMIT = 3
PEEKED = 4

# Event record of the latest (or, after a peek, the next) step: int64 fields.
EV_CASE = 0
EV_TARGET = 1
EV_TERMINAL = 2     # terminal half-edge (in t*)
EV_SPLIT = 3        # the half-edge split by the insertion
EV_WHERE = 4
EV_PATH_LEN = 5
EV_FLIPS = 6
EV_VERTEX = 7       # the inserted vertex
EV_NEW_T0 = 8       # first new triangle slot; new triangles are EV_NEW_T0 .. EV_NEW_T0 + k - 1
EV_NEW_COUNT = 9
EV_LEN = 12

# Float parameters.
PAR_COS2 = 0        # cos^2 of the angle threshold
PAR_MAX_AREA = 1    # global area limit (inf: none)
PAR_LEN = 4


@njit(cache=True)
def _sqlen(points, tri, e):
    a = tri[e]
    b = tri[next_edge(e)]
    dx = points[b, 0] - points[a, 0]
    dy = points[b, 1] - points[a, 1]
    return dx * dx + dy * dy


def _angle_below_exact(ax, ay, bx, by, cx, cy, cos2):
    """Exact: is the angle at a, between ab and ac, below the threshold with cos^2 = cos2?"""
    ax, ay, bx, by, cx, cy = (Fraction(v) for v in (ax, ay, bx, by, cx, cy))
    ux, uy, wx, wy = bx - ax, by - ay, cx - ax, cy - ay
    dot = ux * wx + uy * wy
    if dot <= 0:
        return False
    return dot * dot > Fraction(cos2) * (ux * ux + uy * uy) * (wx * wx + wy * wy)


@njit(cache=True)
def angle_below(ax, ay, bx, by, cx, cy, cos2):
    """Whether the angle at a of triangle abc is below the threshold (cos2 = its cos^2 < 1).

    Decided in floating point with a margin, and exactly (rationals) inside the margin, so a
    triangle at exactly the threshold (30-60-90, say) is never taken for a bad one.
    """
    ux = bx - ax
    uy = by - ay
    wx = cx - ax
    wy = cy - ay
    dot = ux * wx + uy * wy
    uu = ux * ux + uy * uy
    ww = wx * wx + wy * wy
    lhs = dot * dot
    rhs = cos2 * uu * ww
    if dot > 0.0 and lhs > rhs * (1.0 + 1e-12):
        return True
    if dot <= 0.0 and -dot > 1e-12 * np.sqrt(uu * ww):
        return False
    if lhs < rhs * (1.0 - 1e-12):
        return False
    with objmode(below="boolean"):
        below = _angle_below_exact(ax, ay, bx, by, cx, cy, cos2)
    return below


@njit(cache=True)
def area_limit(region_id, limit_ids, limit_values, global_limit):
    """The area limit of a region: its seed's, the global one, whichever is smaller."""
    lo = 0
    hi = limit_ids.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if limit_ids[mid] < region_id:
            lo = mid + 1
        else:
            hi = mid
    if lo < limit_ids.shape[0] and limit_ids[lo] == region_id:
        return min(limit_values[lo], global_limit)
    return global_limit


@njit(cache=True)
def needs_work(points, tri, mk, region, t, params, limit_ids, limit_values):
    """CASE_BAD_ANGLE, CASE_TOO_LARGE or CASE_NONE for triangle ``t``.

    An angle below the threshold does not count when both of the triangle's edges at that
    vertex are constrained: a boundary-constrained angle, which no insertion can improve.
    """
    cos2 = params[PAR_COS2]
    e0 = 3 * t
    if cos2 < 1.0:
        for k in range(3):
            e = e0 + k
            if mk[e] != 0 and mk[prev_edge(e)] != 0:
                continue
            a = tri[e]
            b = tri[next_edge(e)]
            c = tri[prev_edge(e)]
            if angle_below(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                           points[c, 0], points[c, 1], cos2):
                return CASE_BAD_ANGLE
    limit = area_limit(region[t], limit_ids, limit_values, params[PAR_MAX_AREA])
    if limit < np.inf:
        a = tri[e0]
        b = tri[e0 + 1]
        c = tri[e0 + 2]
        area2 = ((points[b, 0] - points[a, 0]) * (points[c, 1] - points[a, 1])
                 - (points[b, 1] - points[a, 1]) * (points[c, 0] - points[a, 0]))
        # Conservative by a hair: a triangle at the limit to rounding is split too.
        if 0.5 * area2 > limit * (1.0 - 1e-12):
            return CASE_TOO_LARGE
    return CASE_NONE


@njit(cache=True)
def _longest(points, tri, t, entry):
    """Longest half-edge of ``t``; the entry half-edge (or -1) wins ties, then lower k."""
    best = -1
    best_len = -1.0
    for k in range(3):
        e = 3 * t + k
        length = _sqlen(points, tri, e)
        if length > best_len or (length == best_len and e == entry):
            best = e
            best_len = length
    if entry >= 0 and _sqlen(points, tri, entry) >= best_len:
        return entry
    return best


@njit(cache=True)
def lepp_path(points, tri, tw, mk, t, path):
    """Fill ``path`` with Lepp(t); returns ``(n_path, terminal half-edge in the last triangle,
    path)`` (path may be a new, longer array)."""
    n = 0
    entry = -1
    while True:
        if n == path.shape[0]:
            longer = np.empty(2 * n + 8, np.int32)
            longer[:n] = path[:n]
            path = longer
        path[n] = t
        n += 1
        e = _longest(points, tri, t, entry)
        if mk[e] != 0 or tw[e] < 0:
            return n, e, path
        if e == entry:
            return n, e, path
        f = tw[e]
        u = f // 3
        # Terminal pair when the shared edge is also the longest of the neighbour.
        if _longest(points, tri, u, f) == f:
            if n == path.shape[0]:
                longer = np.empty(2 * n + 8, np.int32)
                longer[:n] = path[:n]
                path = longer
            path[n] = u
            n += 1
            return n, f, path
        entry = f
        t = u


@njit(cache=True)
def _encroaches(points, tri, e, px, py):
    """Whether (px, py) lies in the closed diametral circle of edge ``e``."""
    a = tri[e]
    b = tri[next_edge(e)]
    return ((points[a, 0] - px) * (points[b, 0] - px)
            + (points[a, 1] - py) * (points[b, 1] - py)) <= 0.0


@njit(cache=True)
def choose_split(points, tri, tw, mk, t_last, terminal):
    """Figure 9's boundary rule. Returns ``(half-edge to split, WHERE_*)``.

    Our reading (DESIGN.md, "Notes on the paper"): the terminal edge's midpoint is the point,
    unless a boundary or interface edge l of the terminal triangles, not their smallest edge,
    would see that midpoint inside its diametral circle: then the midpoint of l goes in
    instead (the longest such l), so no point lands just beside the boundary (Figure 8).
    Testing encroachment, not just the presence of l, keeps the rule from splitting a
    boundary edge far from where the Lepp ended, which can cascade.
    """
    a = tri[terminal]
    b = tri[next_edge(terminal)]
    mx = 0.5 * (points[a, 0] + points[b, 0])
    my = 0.5 * (points[a, 1] + points[b, 1])
    best = -1
    best_len = 0.0
    for side in range(2):
        h = terminal if side == 0 else tw[terminal]
        if h < 0:
            continue
        t = h // 3
        e0 = 3 * t
        smallest = e0
        for k in range(1, 3):
            if _sqlen(points, tri, e0 + k) < _sqlen(points, tri, smallest):
                smallest = e0 + k
        for k in range(3):
            e = e0 + k
            if e == h or e == smallest or mk[e] == 0:
                continue
            length = _sqlen(points, tri, e)
            if length > best_len and _encroaches(points, tri, e, mx, my):
                best = e
                best_len = length
    if best >= 0:
        return best, WHERE_BOUNDARY
    return terminal, WHERE_TERMINAL


@njit(cache=True)
def split_point(points, tri, mk, apex, e):
    """Where to split edge ``e``: its midpoint, except for a constrained edge with one end at
    the apex of a small input angle, which is split where a power of two (times the unit)
    from the apex comes nearest the midpoint. Points on such concentric shells keep the
    triangles at a small input angle isosceles, so refinement does not cascade into it."""
    a = tri[e]
    b = tri[next_edge(e)]
    ax = points[a, 0]
    ay = points[a, 1]
    bx = points[b, 0]
    by = points[b, 1]
    mx = 0.5 * (ax + bx)
    my = 0.5 * (ay + by)
    if mk[e] == 0 or apex[a] == apex[b]:
        return mx, my, WHERE_TERMINAL
    if apex[b]:
        a, b = b, a
        ax, ay, bx, by = bx, by, ax, ay
    length = np.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    shell = 2.0 ** np.round(np.log2(0.5 * length))
    if not (0.25 * length < shell < 0.75 * length):
        return mx, my, WHERE_TERMINAL
    s = shell / length
    return ax + s * (bx - ax), ay + s * (by - ay), WHERE_SHELL


@njit(cache=True)
def _same_triangle(tri, t, a, b, c):
    e0 = 3 * t
    x = tri[e0]
    y = tri[e0 + 1]
    z = tri[e0 + 2]
    return ((x == a and y == b and z == c) or (x == b and y == c and z == a)
            or (x == c and y == a and z == b))


@njit(cache=True)
def _push(queue, st, t, tri):
    """Append triangle ``t`` (and its vertices) to the queue; returns the queue, grown when
    full (the consumed head is dropped first)."""
    tail = st[ST_TAIL]
    if tail == queue.shape[0]:
        head = st[ST_HEAD]
        live = tail - head
        longer = np.empty((max(2 * live, 64) + 64, 4), np.int32)
        longer[:live] = queue[head:tail]
        queue = longer
        st[ST_HEAD] = 0
        tail = live
    queue[tail, 0] = t
    queue[tail, 1] = tri[3 * t]
    queue[tail, 2] = tri[3 * t + 1]
    queue[tail, 3] = tri[3 * t + 2]
    st[ST_TAIL] = tail + 1
    return queue


@njit(cache=True)
def _room(points, tri, st):
    """Whether one more insertion fits: a vertex and two triangles."""
    return st[ST_NV] + 1 <= points.shape[0] and st[ST_NT] + 2 <= tri.shape[0] // 3


@njit(cache=True)
def seed_queue(points, tri, mk, region, st, queue, params, limit_ids, limit_values):
    """Queue every triangle that needs work, in index order. Returns the queue."""
    st[ST_HEAD] = 0
    st[ST_TAIL] = 0
    for t in range(st[ST_NT]):
        if needs_work(points, tri, mk, region, t, params, limit_ids, limit_values) != CASE_NONE:
            queue = _push(queue, st, t, tri)
    st[ST_SEED_DONE] = 1
    return queue


@njit(cache=True)
def _select(points, tri, mk, region, st, queue, params, limit_ids, limit_values):
    """Make ST_CUR the next target that needs work; returns False when there is none."""
    cur = st[ST_CUR]
    if cur >= 0 and _same_triangle(tri, cur, st[ST_CA], st[ST_CB], st[ST_CC]):
        case = needs_work(points, tri, mk, region, cur, params, limit_ids, limit_values)
        if case != CASE_NONE:
            st[ST_CASE] = case
            return True
    st[ST_CUR] = -1
    while st[ST_HEAD] < st[ST_TAIL]:
        h = st[ST_HEAD]
        st[ST_HEAD] = h + 1
        t = queue[h, 0]
        if t >= st[ST_NT] or not _same_triangle(tri, t, queue[h, 1], queue[h, 2], queue[h, 3]):
            continue
        case = needs_work(points, tri, mk, region, t, params, limit_ids, limit_values)
        if case == CASE_NONE:
            continue
        st[ST_CUR] = t
        st[ST_CA] = tri[3 * t]
        st[ST_CB] = tri[3 * t + 1]
        st[ST_CC] = tri[3 * t + 2]
        st[ST_CASE] = case
        return True
    return False


@njit(cache=True)
def advance(points, tri, tw, mk, region, vedge, vmarker, apex, st, queue, params,
            limit_ids, limit_values, budget, peek_only, ev, path, flips, stack):
    """Run up to ``budget`` insertions of the Lepp stage. Returns
    ``(status, queue, path, flips, stack)`` (arrays may have been replaced by longer ones).

    With ``peek_only`` the next step is planned and written to ``ev``/``path`` but nothing is
    inserted (status PEEKED, or DONE when no target is left). After each insertion ``ev``,
    ``path[:ev[EV_PATH_LEN]]`` and ``flips[:ev[EV_FLIPS]]`` describe it.
    """
    while True:
        if not _select(points, tri, mk, region, st, queue, params, limit_ids, limit_values):
            return DONE, queue, path, flips, stack
        if st[ST_NV] >= st[ST_MAX_POINTS]:
            return POINT_LIMIT, queue, path, flips, stack
        if not _room(points, tri, st):
            return NEED_ROOM, queue, path, flips, stack
        t = st[ST_CUR]
        n_path, terminal, path = lepp_path(points, tri, tw, mk, t, path)
        t_last = path[n_path - 1]
        e, where = choose_split(points, tri, tw, mk, t_last, terminal)
        px, py, shell = split_point(points, tri, mk, apex, e)
        if shell == WHERE_SHELL:
            where = WHERE_SHELL
        ev[EV_CASE] = st[ST_CASE]
        ev[EV_TARGET] = t
        ev[EV_TERMINAL] = terminal
        ev[EV_SPLIT] = e
        ev[EV_WHERE] = where
        ev[EV_PATH_LEN] = n_path
        ev[EV_FLIPS] = 0
        ev[EV_VERTEX] = st[ST_NV]
        ev[EV_NEW_T0] = st[ST_NT]
        ev[EV_NEW_COUNT] = 0
        if peek_only:
            return PEEKED, queue, path, flips, stack
        v = st[ST_NV]
        points[v, 0] = px
        points[v, 1] = py
        vmarker[v] = mk[e]
        split_t0 = e // 3
        split_t1 = tw[e] // 3 if tw[e] >= 0 else -1
        n_t = st[ST_NT]
        n_t_new, sp = split_edge(tri, tw, mk, vedge, e, v, n_t, stack)
        region[n_t] = region[split_t0]
        if split_t1 >= 0:
            region[n_t + 1] = region[split_t1]
        st[ST_NV] = v + 1
        st[ST_NT] = n_t_new
        n_flips, stack, flips, n_logged = legalize(points, tri, tw, mk, vedge, stack, sp,
                                                   flips, 0)
        ev[EV_FLIPS] = n_flips
        ev[EV_NEW_COUNT] = n_t_new - n_t
        st[ST_STEPS] += 1
        st[ST_COUNT0 + st[ST_CASE]] += 1
        # Queue what the insertion touched: the split triangles and both sides of each flip.
        queue = _check_and_push(points, tri, mk, region, st, queue, params, limit_ids,
                                limit_values, split_t0)
        if split_t1 >= 0:
            queue = _check_and_push(points, tri, mk, region, st, queue, params, limit_ids,
                                    limit_values, split_t1)
        for u in range(n_t, n_t_new):
            queue = _check_and_push(points, tri, mk, region, st, queue, params, limit_ids,
                                    limit_values, u)
        for i in range(n_logged):
            f = flips[i]
            queue = _check_and_push(points, tri, mk, region, st, queue, params, limit_ids,
                                    limit_values, f // 3)
            g = tw[prev_edge(f)]
            if g >= 0:
                queue = _check_and_push(points, tri, mk, region, st, queue, params, limit_ids,
                                        limit_values, g // 3)
        budget -= 1
        if budget <= 0:
            return BUDGET_SPENT, queue, path, flips, stack


@njit(cache=True)
def _check_and_push(points, tri, mk, region, st, queue, params, limit_ids, limit_values, t):
    if needs_work(points, tri, mk, region, t, params, limit_ids, limit_values) != CASE_NONE:
        queue = _push(queue, st, t, tri)
    return queue


@njit(cache=True)
def small_angle_apexes(points, tri, tw, mk, n_vertices, vedge, limit_degrees):
    """Vertices where two consecutive constrained edges bound a wedge of the domain narrower
    than ``limit_degrees``. Constrained edges ending there are split on concentric shells."""
    apex = np.zeros(points.shape[0], np.bool_)
    limit = np.radians(limit_degrees)
    for v in range(n_vertices):
        e = vedge[v]
        if e < 0:
            continue
        # Rotate clockwise to the boundary half-edge, if v is on the boundary.
        e0 = e
        while True:
            g = tw[e]
            if g < 0:
                break
            e = next_edge(g)
            if e == e0:
                break
        # Then to a constrained half-edge, where a wedge begins.
        e0 = e
        while mk[e] == 0:
            g = tw[prev_edge(e)]
            if g < 0 or g == e0:
                break
            e = g
        if mk[e] == 0:
            continue
        start = e
        wedge = 0.0
        while True:
            x = tri[next_edge(e)]
            y = tri[prev_edge(e)]
            ux = points[x, 0] - points[v, 0]
            uy = points[x, 1] - points[v, 1]
            wx = points[y, 0] - points[v, 0]
            wy = points[y, 1] - points[v, 1]
            wedge += np.arctan2(ux * wy - uy * wx, ux * wx + uy * wy)
            if mk[prev_edge(e)] != 0:
                if wedge < limit:
                    apex[v] = True
                wedge = 0.0
            g = tw[prev_edge(e)]
            if g < 0 or g == start:
                break
            e = g
    return apex
