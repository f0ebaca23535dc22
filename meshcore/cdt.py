"""Constrained Delaunay triangulation of a planar straight-line graph.

The steps, each a compiled kernel over the half-edge arrays:

1. Delaunay triangulation of all input vertices inside a large enclosing triangle, inserted
   in Hilbert order and located by walking from the previous one. Coincident vertices merge.
2. Segment recovery, one segment at a time: walk from one end to the other through the
   triangles the segment crosses. A vertex met exactly on the segment splits it there; a
   constrained edge crossed splits both at the crossing (a new vertex). Otherwise the crossed
   edges are flipped away (Sloan's method) and Lawson flips restore the constrained Delaunay
   property. Every repair is recorded so the user sees it.
3. Regions: triangles are grouped into components that constrained edges separate. The
   component around the enclosing triangle and those of hole seeds are removed; region seeds
   give the others their material id; a component without a seed gets an id of its own.
4. Compaction into the final arrays, without the enclosing triangle and unused vertices.
"""

from __future__ import annotations

import copy

import numpy as np

from ._compile import BOOLS, FLOAT64, FLOATS, INT32S, INT64, INT64_ROWS, INT64S, POINTS, njit
from .errors import GeometryError, MeshingError
from .geometry import Geometry, column_max, column_min, rows_all, rows_any, snap_distance
from .kernels import (
    IN_TRIANGLE,
    LOCATE_FAILED,
    ON_VERTEX,
    find_edge,
    flip,
    grown_to,
    insert_in_triangle,
    legalize,
    legalize_new_point,
    legalize_spokes,
    locate,
    split_edge,
)
from .options import SNAP_DEFAULT
from .predicates import orient2d
from .topology import next_edge, prev_edge

# Kinds of repair recorded by the segment kernel (column 0 of the repair log).
REPAIR_DUPLICATE = 0
REPAIR_CROSSING = 1
REPAIR_ON_SEGMENT = 2
REPAIR_NEAR_SEGMENT = 3   # a vertex within the snapping distance of a segment splits it
REPAIR_NEAR_END = 4       # a segment crosses another within the snapping distance of its end
REPAIR_KINDS = ("duplicate-vertex", "crossing-segments", "vertex-on-segment",
                "vertex-on-segment", "vertex-on-segment")
# Columns of the repair log: kind, x, y, input segment (-1: a piece of one split by snapping),
# vertex (-1: none), distance.
REPAIR_WIDTH = 6

# Status of the resumable segment kernel.
SEGMENTS_RECOVERED = 0
SEGMENTS_NEED_ROOM = 1
SEGMENTS_FAILED = 2


def _hilbert_tables() -> tuple[np.ndarray, np.ndarray]:
    """The Hilbert curve as a state machine over the quadrant bits, one level at a time.

    At each level the curve's remaining part is the standard one seen through a transform:
    the quadrants transposed (x and y swapped) and/or mirrored (both coordinates flipped).
    The two commute, so a state is ``2 * swapped + mirrored``. Indexed by
    ``4 * state + 2 * x_bit + y_bit``: ``digit`` is the quadrant's place along the curve
    (0-3) and ``following`` the state inside it. Entering quadrant (rx, ry) of the transformed
    square, the textbook rotation (``if ry == 0: if rx == 1: mirror; swap``) updates it.
    """
    digit = np.empty(16, np.int64)
    following = np.empty(16, np.int64)
    for state in range(4):
        swapped, mirrored = state >> 1, state & 1
        for x_bit in (0, 1):
            for y_bit in (0, 1):
                rx, ry = x_bit ^ mirrored, y_bit ^ mirrored
                if swapped:
                    rx, ry = ry, rx
                next_swapped, next_mirrored = swapped, mirrored
                if ry == 0:
                    next_mirrored ^= rx
                    next_swapped ^= 1
                digit[4 * state + 2 * x_bit + y_bit] = (3 * rx) ^ ry
                following[4 * state + 2 * x_bit + y_bit] = 2 * next_swapped + next_mirrored
    return digit, following


_HILBERT_DIGIT, _HILBERT_NEXT = _hilbert_tables()


def hilbert_order(points: np.ndarray) -> np.ndarray:
    """Indices sorting ``points`` (n, 2) along a Hilbert curve, so walks stay short."""
    if len(points) == 0:
        return np.zeros(0, np.int64)
    return np.argsort(_hilbert_keys(points, 16, _HILBERT_DIGIT, _HILBERT_NEXT))


@njit(cache=True, export=(POINTS, INT64, INT64S, INT64S))
def _hilbert_keys(points, order_bits, digit, following):
    """Each point's place along the Hilbert curve through a ``2**order_bits`` grid over the
    points' bounding square: the quadrant digits, top level first, read from the state
    tables of :func:`_hilbert_tables` (no branch per level)."""
    n = points.shape[0]
    lo_x = points[:, 0].min()
    lo_y = points[:, 1].min()
    span = max(points[:, 0].max() - lo_x, points[:, 1].max() - lo_y)
    if span <= 0.0:
        span = 1.0
    side = (1 << order_bits) - 1
    keys = np.empty(n, np.int64)
    for i in range(n):
        x = min(int((points[i, 0] - lo_x) / span * side), side)
        y = min(int((points[i, 1] - lo_y) / span * side), side)
        key = 0
        state = 0
        for level in range(order_bits - 1, -1, -1):
            q = 4 * state + 2 * ((x >> level) & 1) + ((y >> level) & 1)
            key = 4 * key + digit[q]
            state = following[q]
        keys[i] = key
    return keys


@njit(cache=True, export=(POINTS, INT64S, INT32S, INT32S, INT32S, INT32S, INT64S, INT64))
def build_delaunay(points, order, tri, twin, marker, vedge, duplicate_of, super_v):
    """Delaunay triangulation of ``points[order]`` inside the triangle ``super_v..super_v+2``.

    ``duplicate_of[v]`` is set to the vertex that ``v`` coincides with, or left at ``v``.
    Returns ``(n_triangles, ok)``.
    """
    tri[0] = super_v
    tri[1] = super_v + 1
    tri[2] = super_v + 2
    for k in range(3):
        twin[k] = -1
        marker[k] = 0
        vedge[super_v + k] = k
    # Room for legalize_new_point: as many suspects as a vertex can have triangles around it.
    stack = np.empty(order.shape[0] + 8, np.int32)
    return _insert_vertices(points, order, tri, twin, marker, vedge, duplicate_of, stack)


@njit(cache=True, _nrt=False)
def _insert_vertices(points, order, tri, twin, marker, vedge, duplicate_of, stack):
    """:func:`build_delaunay`'s insertion loop, from its first triangle. Compiled without
    numba's runtime: it allocates nothing, and each array the inlined insertions bind would
    otherwise cost an atomic reference count per point (a sixth of the loop's time)."""
    n_triangles = 1
    t = 0
    seed = 1
    for i in range(order.shape[0]):
        v = order[i]
        kind, t, e, seed = locate(points, tri, twin, points[v, 0], points[v, 1], t, seed)
        if kind == LOCATE_FAILED:
            return n_triangles, False
        if kind == ON_VERTEX:
            duplicate_of[v] = tri[e]
            continue
        if kind == IN_TRIANGLE:
            n_triangles = insert_in_triangle(tri, twin, marker, vedge, t, v, n_triangles, stack)
            sp = 3
        else:
            n_triangles, sp = split_edge(tri, twin, marker, vedge, e, v, n_triangles, stack)
        legalize_new_point(points, tri, twin, marker, vedge, stack, sp)
        t = vedge[v] // 3
    return n_triangles, True


@njit(cache=True)
def _mark(twin, marker, e, m):
    marker[e] = m
    if twin[e] >= 0:
        marker[twin[e]] = m


@njit(cache=True)
def _log_repair(repairs, n_repairs, kind, x, y, index, vertex=-1, distance=0.0):
    if n_repairs < repairs.shape[0]:
        repairs[n_repairs, 0] = kind
        repairs[n_repairs, 1] = x
        repairs[n_repairs, 2] = y
        repairs[n_repairs, 3] = index
        repairs[n_repairs, 4] = vertex
        repairs[n_repairs, 5] = distance
    return n_repairs + 1


@njit(cache=True, inline="always")
def _near_segment(points, ax, ay, bx, by, length2, tol_area, q):
    """Whether vertex ``q`` lies within the snapping distance of segment a-b (``tol_area`` is
    that distance times |ab|: twice the area of a triangle a, b, q that thin) and projects
    inside it. Tolerances decide what the user meant, in floating point; the exact
    predicates still decide the topology."""
    o = orient2d(ax, ay, bx, by, points[q, 0], points[q, 1])
    along = (points[q, 0] - ax) * (bx - ax) + (points[q, 1] - ay) * (by - ay)
    return abs(o) < tol_area and 0.0 < along < length2


@njit(cache=True)
def _split_keeps_orientation(points, tri, twin, h, px, py):
    """Whether putting (px, py) on the edge of half-edge h = u->w leaves the (two or) four
    triangles it makes counter-clockwise (a crossing computed in floating point lies off
    both segments by rounding, which can fold a triangle when it lands on a vertex)."""
    u = tri[h]
    w = tri[next_edge(h)]
    c = tri[prev_edge(h)]
    if orient2d(points[u, 0], points[u, 1], px, py, points[c, 0], points[c, 1]) <= 0.0:
        return False
    if orient2d(px, py, points[w, 0], points[w, 1], points[c, 0], points[c, 1]) <= 0.0:
        return False
    f = twin[h]
    if f >= 0:
        d = tri[prev_edge(f)]
        if orient2d(points[w, 0], points[w, 1], px, py, points[d, 0], points[d, 1]) <= 0.0:
            return False
        if orient2d(px, py, points[u, 0], points[u, 1], points[d, 0], points[d, 1]) <= 0.0:
            return False
    return True


@njit(cache=True)
def _crosses(points, a, b, u, w):
    """Whether u-w strictly crosses the line of a-b (u, w on opposite sides, none of a, b)."""
    if u == a or u == b or w == a or w == b:
        return False
    ou = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                  points[u, 0], points[u, 1])
    ow = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                  points[w, 0], points[w, 1])
    return (ou > 0.0 and ow < 0.0) or (ou < 0.0 and ow > 0.0)


@njit(cache=True)
def _push_halves(seg_stack, n_stack, a, mid, b, m, index):
    """Replace segment a-b by a-mid and mid-b (a-mid on top, so it is recovered first)."""
    seg_stack[n_stack, 0] = mid
    seg_stack[n_stack, 1] = b
    seg_stack[n_stack, 2] = m
    seg_stack[n_stack, 3] = index
    seg_stack[n_stack + 1, 0] = a
    seg_stack[n_stack + 1, 1] = mid
    seg_stack[n_stack + 1, 2] = m
    seg_stack[n_stack + 1, 3] = index
    return n_stack + 2


@njit(cache=True)
def _log_on_segment(points, repairs, n_repairs, ax, ay, bx, by, length2, z, index):
    """Log vertex z found on (exactly) or beside (within the snapping distance) segment a-b."""
    o = orient2d(ax, ay, bx, by, points[z, 0], points[z, 1])
    if o == 0.0:
        return _log_repair(repairs, n_repairs, REPAIR_ON_SEGMENT, points[z, 0], points[z, 1],
                           index, z, 0.0)
    return _log_repair(repairs, n_repairs, REPAIR_NEAR_SEGMENT, points[z, 0], points[z, 1],
                       index, z, abs(o) / np.sqrt(length2))


# What tracing a segment a-b from a found (see _trace_segment).
_TRACE_EDGE = 0       # a-b is an edge already
_TRACE_VERTEX = 1     # a vertex on a-b, or within the snapping distance of it
_TRACE_SEGMENT = 2    # a-b crosses a constrained edge
_TRACE_CROSSED = 3    # only unconstrained edges cross a-b (queued)
_TRACE_FAILED = 4     # no way through (robust predicates should rule it out)


@njit(cache=True, inline="always")
def _append_pair(rows, head, n_rows, u, w):
    """Append the row (u, w) to ``rows[head:n_rows]``, moving the live rows to the front of a
    new array when it is full. Returns ``(rows, head, n_rows)``."""
    if n_rows == rows.shape[0]:
        live = n_rows - head
        bigger = np.empty((max(2 * live + 2, 64), 2), np.int64)
        bigger[:live] = rows[head:n_rows]
        rows = bigger
        n_rows = live
        head = 0
    rows[n_rows, 0] = u
    rows[n_rows, 1] = w
    return rows, head, n_rows + 1


@njit(cache=True, inline="always")
def _trace_segment(points, tri, twin, marker, vedge, a, b, tol, queue):
    """Follow segment a-b from a: first the triangle around a that it leaves a through, then
    the triangles it crosses, queueing each crossed edge (as its two ends, right then left).
    Returns ``(found, h, z, n_queue, queue)``: a _TRACE_* value, the half-edge a-b
    (_TRACE_EDGE) or the constrained edge crossed (_TRACE_SEGMENT), the vertex found
    (_TRACE_VERTEX), and the queued crossings (_TRACE_CROSSED)."""
    ax = points[a, 0]
    ay = points[a, 1]
    bx = points[b, 0]
    by = points[b, 1]
    length2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay)
    tol_area = tol * np.sqrt(length2)
    e = vedge[a]
    n_turns = 0
    while True:
        x = tri[next_edge(e)]
        y = tri[prev_edge(e)]
        if x == b:
            return _TRACE_EDGE, e, -1, 0, queue
        ox = orient2d(ax, ay, points[x, 0], points[x, 1], bx, by)
        toward_b = (points[x, 0] - ax) * (bx - ax) + (points[x, 1] - ay) * (by - ay)
        if ox == 0.0 and toward_b > 0.0:
            return _TRACE_VERTEX, -1, x, 0, queue
        if tol_area > 0.0 and abs(ox) < tol_area and 0.0 < toward_b < length2:
            return _TRACE_VERTEX, -1, x, 0, queue
        if ox > 0.0 and orient2d(ax, ay, points[y, 0], points[y, 1], bx, by) < 0.0:
            break
        g = twin[prev_edge(e)]
        n_turns += 1
        if g < 0 or n_turns > 1_000_000:
            return _TRACE_FAILED, -1, -1, 0, queue
        e = g
    h = next_edge(e)
    n_queue = 0
    while True:
        if tol_area > 0.0:
            # A vertex of a crossed edge within the snapping distance of the segment.
            if _near_segment(points, ax, ay, bx, by, length2, tol_area, tri[h]):
                return _TRACE_VERTEX, -1, tri[h], n_queue, queue
            if _near_segment(points, ax, ay, bx, by, length2, tol_area, tri[next_edge(h)]):
                return _TRACE_VERTEX, -1, tri[next_edge(h)], n_queue, queue
        if marker[h] != 0:
            return _TRACE_SEGMENT, h, -1, n_queue, queue
        f = twin[h]
        if f < 0:
            return _TRACE_FAILED, -1, -1, n_queue, queue
        queue, _, n_queue = _append_pair(queue, 0, n_queue, tri[h], tri[next_edge(h)])
        z = tri[prev_edge(f)]
        if z == b:
            return _TRACE_CROSSED, -1, -1, n_queue, queue
        oz = orient2d(ax, ay, bx, by, points[z, 0], points[z, 1])
        if oz == 0.0:
            return _TRACE_VERTEX, -1, z, n_queue, queue
        h = next_edge(f) if oz > 0.0 else prev_edge(f)


@njit(cache=True, inline="always")
def _split_crossing(points, tri, twin, marker, vedge, vertex_marker, seg_stack, n_stack,
                    repairs, n_repairs, stack, n_vertices, n_triangles, a, b, m, index, h, tol):
    """Segment a-b (marker m, input ``index``) crosses the constrained edge h = u-w: split
    both at the crossing, a new vertex, and stack a-b's halves. A crossing within ``tol`` of
    an end of either segment is that end, and so is one that rounding would put onto a
    vertex or fold a triangle with: the segment that does not end there is split at it.
    Returns ``(n_vertices, n_triangles, n_stack, n_repairs, stack)``."""
    ax = points[a, 0]
    ay = points[a, 1]
    bx = points[b, 0]
    by = points[b, 1]
    length2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay)
    empty_log = np.empty(0, np.int32)
    u = tri[h]
    w = tri[next_edge(h)]
    ou = orient2d(ax, ay, bx, by, points[u, 0], points[u, 1])
    ow = orient2d(ax, ay, bx, by, points[w, 0], points[w, 1])
    s = ou / (ou - ow)
    px = points[u, 0] + s * (points[w, 0] - points[u, 0])
    py = points[u, 1] + s * (points[w, 1] - points[u, 1])
    nearest = -1
    nearest_d2 = tol * tol
    for k in range(4):
        q = u if k == 0 else (w if k == 1 else (a if k == 2 else b))
        d2 = (points[q, 0] - px) ** 2 + (points[q, 1] - py) ** 2
        if d2 < nearest_d2 or (nearest < 0 and d2 == 0.0):
            nearest = q
            nearest_d2 = d2
    if nearest < 0 and not _split_keeps_orientation(points, tri, twin, h, px, py):
        nearest_d2 = np.inf
        for k in range(4):
            q = u if k == 0 else (w if k == 1 else (a if k == 2 else b))
            d2 = (points[q, 0] - px) ** 2 + (points[q, 1] - py) ** 2
            if d2 < nearest_d2:
                nearest = q
                nearest_d2 = d2
    if nearest == u or nearest == w:
        # An end of the crossed segment lies (all but) on this one: split this one.
        n_repairs = _log_on_segment(points, repairs, n_repairs, ax, ay, bx, by, length2,
                                    nearest, index)
        n_stack = _push_halves(seg_stack, n_stack, a, nearest, b, m, index)
        return n_vertices, n_triangles, n_stack, n_repairs, stack
    if nearest >= 0:
        # This segment ends (all but) on the crossed one: split that one at the end, then
        # recover this one again.
        m2 = marker[h]
        _mark(twin, marker, h, 0)
        stack[0] = h
        _, stack, _, _ = legalize(points, tri, twin, marker, vedge, stack, 1, empty_log, 0, True)
        d = abs(orient2d(points[u, 0], points[u, 1], points[w, 0], points[w, 1],
                         points[nearest, 0], points[nearest, 1]))
        d /= np.sqrt((points[w, 0] - points[u, 0]) ** 2 + (points[w, 1] - points[u, 1]) ** 2)
        n_repairs = _log_repair(repairs, n_repairs, REPAIR_NEAR_END, points[nearest, 0],
                                points[nearest, 1], index, nearest, d)
        seg_stack[n_stack, 0] = a
        seg_stack[n_stack, 1] = b
        seg_stack[n_stack, 2] = m
        seg_stack[n_stack, 3] = index
        n_stack = _push_halves(seg_stack, n_stack + 1, u, nearest, w, m2, -1)
        return n_vertices, n_triangles, n_stack, n_repairs, stack
    p = n_vertices
    points[p, 0] = px
    points[p, 1] = py
    vertex_marker[p] = marker[h]
    n_triangles, sp = split_edge(tri, twin, marker, vedge, h, p, n_triangles, stack)
    _, stack, _, _ = legalize(points, tri, twin, marker, vedge, stack, sp, empty_log, 0)
    if orient2d(points[u, 0], points[u, 1], points[w, 0], points[w, 1], px, py) != 0.0:
        # The crossing, rounded, is off the edge it split.
        _, stack, _, _ = legalize_spokes(points, tri, twin, marker, vedge, p, stack,
                                         empty_log, 0)
    n_repairs = _log_repair(repairs, n_repairs, REPAIR_CROSSING, px, py, index)
    n_stack = _push_halves(seg_stack, n_stack, a, p, b, m, index)
    return n_vertices + 1, n_triangles, n_stack, n_repairs, stack


@njit(cache=True, inline="always")
def _flip_crossings_away(points, tri, twin, marker, vedge, a, b, m, queue, n_queue, made,
                         stack):
    """Make a-b an edge by flipping the queued edges that cross it (Sloan: an edge whose
    quadrilateral is not convex waits for a later pass; one still crossing after its flip
    goes back in the queue), mark it ``m``, then Lawson flips on the edges the flips made
    restore the constrained Delaunay property. Returns ``(ok, queue, made, stack)``."""
    empty_log = np.empty(0, np.int32)
    head = 0
    n_made = 0
    n_deferred = 0
    while head < n_queue:
        u = queue[head, 0]
        w = queue[head, 1]
        head += 1
        ef = find_edge(tri, twin, vedge, u, w)
        if ef < 0:
            return False, queue, made, stack
        c = tri[prev_edge(ef)]
        d = tri[prev_edge(twin[ef])]
        convex = (
            orient2d(points[c, 0], points[c, 1], points[d, 0], points[d, 1],
                     points[w, 0], points[w, 1]) > 0.0
            and orient2d(points[d, 0], points[d, 1], points[c, 0], points[c, 1],
                         points[u, 0], points[u, 1]) > 0.0
        )
        if not convex:
            n_deferred += 1
            if n_deferred > 4 * n_queue + 1_000_000:
                return False, queue, made, stack
            queue, head, n_queue = _append_pair(queue, head, n_queue, u, w)
            continue
        flip(tri, twin, marker, vedge, ef)
        if _crosses(points, a, b, c, d):
            queue, head, n_queue = _append_pair(queue, head, n_queue, c, d)
        else:
            made, _, n_made = _append_pair(made, 0, n_made, c, d)
    eab = find_edge(tri, twin, vedge, a, b)
    if eab < 0:
        return False, queue, made, stack
    _mark(twin, marker, eab, m)
    sp = 0
    for i in range(n_made):
        en = find_edge(tri, twin, vedge, made[i, 0], made[i, 1])
        if en < 0 or marker[en] != 0:
            continue
        stack = grown_to(stack, sp + 1)
        stack[sp] = en
        sp += 1
    _, stack, _, _ = legalize(points, tri, twin, marker, vedge, stack, sp, empty_log, 0, True)
    return True, queue, made, stack


@njit(cache=True,
      export=(POINTS, INT64, INT32S, INT32S, INT32S, INT32S, INT64, INT64_ROWS, INT64, POINTS,
              INT64, INT32S, FLOAT64))
def insert_segments(points, n_vertices, tri, twin, marker, vedge, n_triangles,
                    seg_stack, n_stack, repairs, n_repairs, vertex_marker, tol):
    """Recover the segments ``seg_stack[:n_stack]`` (rows: a, b, marker, input index).

    ``tol`` is the snapping distance (0: exact). A vertex within it of a segment splits the
    segment there; a crossing within it of a vertex of the two segments is that vertex (the
    segment it ends near is split at it), so no repair makes an edge shorter than ``tol``.
    Crossings that rounding would put onto a vertex are snapped so even at ``tol`` 0.

    Resumable: returns ``(status, n_vertices, n_triangles, n_stack, n_repairs)`` with status
    SEGMENTS_NEED_ROOM when fewer than 8 free vertex or triangle slots remain (grow, call
    again) and SEGMENTS_FAILED when a segment cannot be recovered (which robust predicates
    should rule out).
    """
    cap_v = points.shape[0]
    cap_t = tri.shape[0] // 3
    stack = np.empty(64, np.int32)
    queue = np.empty((64, 2), np.int64)
    made = np.empty((64, 2), np.int64)
    while n_stack > 0:
        if n_vertices + 8 > cap_v or n_triangles + 16 > cap_t or n_stack + 4 > seg_stack.shape[0]:
            return SEGMENTS_NEED_ROOM, n_vertices, n_triangles, n_stack, n_repairs
        a = seg_stack[n_stack - 1, 0]
        b = seg_stack[n_stack - 1, 1]
        m = seg_stack[n_stack - 1, 2]
        index = seg_stack[n_stack - 1, 3]
        n_stack -= 1
        if a == b:
            continue
        found, h, z, n_queue, queue = _trace_segment(points, tri, twin, marker, vedge, a, b,
                                                     tol, queue)
        if found == _TRACE_FAILED:
            return SEGMENTS_FAILED, n_vertices, n_triangles, n_stack, n_repairs
        if found == _TRACE_EDGE:
            _mark(twin, marker, h, m)
        elif found == _TRACE_VERTEX:
            ax = points[a, 0]
            ay = points[a, 1]
            bx = points[b, 0]
            by = points[b, 1]
            length2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay)
            n_repairs = _log_on_segment(points, repairs, n_repairs, ax, ay, bx, by, length2, z,
                                        index)
            n_stack = _push_halves(seg_stack, n_stack, a, z, b, m, index)
        elif found == _TRACE_SEGMENT:
            n_vertices, n_triangles, n_stack, n_repairs, stack = _split_crossing(
                points, tri, twin, marker, vedge, vertex_marker, seg_stack, n_stack, repairs,
                n_repairs, stack, n_vertices, n_triangles, a, b, m, index, h, tol)
        else:
            ok, queue, made, stack = _flip_crossings_away(points, tri, twin, marker, vedge, a,
                                                          b, m, queue, n_queue, made, stack)
            if not ok:
                return SEGMENTS_FAILED, n_vertices, n_triangles, n_stack, n_repairs
    return SEGMENTS_RECOVERED, n_vertices, n_triangles, n_stack, n_repairs


@njit(cache=True, export=(INT32S, INT32S, INT32S, INT64))
def label_components(tri, twin, marker, n_triangles):
    """Component id per triangle; constrained edges separate components. Returns labels."""
    label = np.full(n_triangles, -1, np.int32)
    stack = np.empty(n_triangles, np.int32)
    n_labels = 0
    for t0 in range(n_triangles):
        if label[t0] >= 0:
            continue
        label[t0] = n_labels
        stack[0] = t0
        sp = 1
        while sp > 0:
            sp -= 1
            t = stack[sp]
            for k in range(3):
                e = 3 * t + k
                f = twin[e]
                if f < 0 or marker[e] != 0:
                    continue
                u = f // 3
                if label[u] < 0:
                    label[u] = n_labels
                    stack[sp] = u
                    sp += 1
        n_labels += 1
    return label


@njit(cache=True, export=(POINTS, INT64S))
def convex_hull(points, order):
    """Counter-clockwise convex hull of distinct ``points[order]`` (sorted by x, then y),
    keeping the vertices that lie on hull edges so every hull edge joins two neighbours."""
    n = order.shape[0]
    hull = np.empty(2 * n + 1, np.int64)
    k = 0
    for i in range(n):
        p = order[i]
        while k >= 2 and orient2d(points[hull[k - 2], 0], points[hull[k - 2], 1],
                                  points[hull[k - 1], 0], points[hull[k - 1], 1],
                                  points[p, 0], points[p, 1]) < 0.0:
            k -= 1
        hull[k] = p
        k += 1
    lower = k + 1
    for i in range(n - 2, -1, -1):
        p = order[i]
        while k >= lower and orient2d(points[hull[k - 2], 0], points[hull[k - 2], 1],
                                      points[hull[k - 1], 0], points[hull[k - 1], 1],
                                      points[p, 0], points[p, 1]) < 0.0:
            k -= 1
        hull[k] = p
        k += 1
    return hull[: k - 1]


@njit(cache=True, export=(POINTS,))
def _hull_candidates(points):
    """Indices of the points not strictly inside the octagon of extreme points (the rest
    cannot be on the convex hull: Akl and Toussaint's filter)."""
    n = points.shape[0]
    ext = np.zeros(8, np.int64)
    best = np.full(8, -np.inf)
    for i in range(n):
        x = points[i, 0]
        y = points[i, 1]
        vals = (x, x + y, y, y - x, -x, -x - y, -y, x - y)
        for k in range(8):
            if vals[k] > best[k]:
                best[k] = vals[k]
                ext[k] = i
    keep = np.zeros(n, np.bool_)
    for i in range(n):
        inside = True
        for k in range(8):
            a = ext[k]
            b = ext[(k + 1) % 8]
            if a == b:
                continue
            if orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                        points[i, 0], points[i, 1]) <= 0.0:
                inside = False
                break
        keep[i] = not inside
    return np.flatnonzero(keep)


@njit(cache=True, export=(POINTS, INT64S, FLOATS, FLOAT64))
def _cluster_close(points, order, column, tol):
    """Union-find over the vertex pairs closer than ``tol`` but not coincident (coincident
    ones merge as the Delaunay triangulation is built). ``order`` sorts the points by
    ``column`` (x in cells of width tol), then y; a close pair lies in one column or two
    neighbouring ones. Returns each vertex's cluster root, the lowest index in its cluster."""
    n = order.shape[0]
    parent = np.arange(points.shape[0])
    tol2 = tol * tol
    for ii in range(n):
        i = order[ii]
        ci = column[i]
        yi = points[i, 1]
        for step in range(2):
            if step == 0:
                jj = ii + 1
            else:
                # The first point of the next column at or above yi - tol.
                lo = ii + 1
                hi = n
                while lo < hi:
                    mid = (lo + hi) // 2
                    j = order[mid]
                    if column[j] < ci + 1 or (column[j] == ci + 1 and points[j, 1] < yi - tol):
                        lo = mid + 1
                    else:
                        hi = mid
                jj = lo
            while jj < n:
                j = order[jj]
                if column[j] != ci + step or points[j, 1] > yi + tol:
                    break
                jj += 1
                d2 = (points[j, 0] - points[i, 0]) ** 2 + (points[j, 1] - points[i, 1]) ** 2
                if d2 >= tol2 or d2 == 0.0:
                    continue
                ri = i
                while parent[ri] != ri:
                    ri = parent[ri]
                rj = j
                while parent[rj] != rj:
                    rj = parent[rj]
                if ri != rj:
                    parent[max(ri, rj)] = min(ri, rj)
    for v in range(points.shape[0]):
        r = v
        while parent[r] != r:
            r = parent[r]
        parent[v] = r
    return parent


def close_vertex_roots(vertices: np.ndarray, tol: float) -> np.ndarray:
    """For each vertex, the lowest-numbered vertex it merges with at snapping distance
    ``tol`` (itself when none): vertices closer than ``tol`` merge, transitively."""
    n = len(vertices)
    if tol <= 0 or n < 2:
        return np.arange(n)
    column = np.floor((vertices[:, 0] - vertices[:, 0].min()) / tol)
    order = np.lexsort((vertices[:, 1], column)).astype(np.int64)
    return _cluster_close(vertices, order, column, float(tol))


def _hull_segments(vertices: np.ndarray) -> np.ndarray:
    candidates = _hull_candidates(vertices)
    sub = vertices[candidates]
    order = np.lexsort((sub[:, 1], sub[:, 0]))
    sorted_sub = sub[order]
    distinct = np.ones(len(order), bool)
    distinct[1:] = rows_any(sorted_sub[1:] != sorted_sub[:-1])
    order = candidates[order[distinct]]
    hull = convex_hull(vertices, order.astype(np.int64))
    return np.stack([hull, np.roll(hull, -1)], axis=1)


def _locate_seed(mesh_arrays, n_triangles, x, y):
    """Triangle containing (x, y), or -1 when it lies outside every triangle."""
    from .predicates import orient2d_many

    points, tri, twin = mesh_arrays
    kind, t, _, _ = locate(points, tri[: 3 * n_triangles], twin, x, y, 0, 7)
    if kind != LOCATE_FAILED and t >= 0:
        return t
    # The visibility walk can circle in a constrained triangulation: fall back to a scan.
    t3 = tri[: 3 * n_triangles].reshape(-1, 3)
    p = points[t3]
    q = np.broadcast_to(np.array([x, y]), p[:, 0].shape)
    inside = ((orient2d_many(p[:, 0], p[:, 1], q) >= 0) & (orient2d_many(p[:, 1], p[:, 2], q) >= 0)
              & (orient2d_many(p[:, 2], p[:, 0], q) >= 0))
    hit = np.flatnonzero(inside)
    return int(hit[0]) if len(hit) else -1


def build_cdt(geometry, progress=None, convex_hull_fallback=True, snap=SNAP_DEFAULT):
    """The constrained Delaunay triangulation of ``geometry``, as a compact :class:`Mesh`.

    ``snap`` is the snapping tolerance relative to the bounding box's diagonal (0: take the
    input exactly): vertices closer than it merge, a vertex closer than it to a segment
    splits the segment, a crossing closer than it to an end of the two segments is that end,
    and segments that become shorter vanish; each repair is reported in ``mesh.repairs``, and
    none leaves an edge shorter than the tolerance. Raises :class:`GeometryError` for input
    that no repair can make meshable.

    The stages: the Delaunay triangulation of the vertices inside a super-triangle, snapped
    vertices merged (:func:`_delaunay_of_vertices`); the segments recovered, split where they
    cross or pass too close (:func:`_recover_segments`); the parts between segments labelled
    and the ones outside, in holes or touching the super-triangle dropped
    (:func:`_label_regions`); the rest compacted into the mesh.
    """
    geometry, repairs = _without_zero_length_segments(geometry)
    geometry.check()
    tol = snap_distance(geometry.vertices, snap)
    say = progress or (lambda fraction, message: None)
    segments = geometry.segments
    segment_markers = np.where(geometry.segment_markers == 0, 1, geometry.segment_markers)
    if len(segments) == 0:
        segments = _hull_segments(geometry.vertices)
        segment_markers = np.ones(len(segments), np.int32)

    say(0.0, "Delaunay triangulation")
    mesh, n_triangles, duplicate_of = _delaunay_of_vertices(geometry, len(segments), tol,
                                                            repairs)
    say(0.5, "recovering segments")
    n_vertices, n_triangles = _recover_segments(geometry, mesh, n_triangles, segments,
                                                segment_markers, duplicate_of, tol, repairs)
    say(0.8, "regions")
    regions = _label_regions(geometry, mesh, n_triangles, repairs)
    if regions is None:
        if convex_hull_fallback:
            return _convex_hull_instead(geometry, progress, snap)
        raise GeometryError(
            "the segments enclose no area: the outer boundary must be a closed loop",
            path=geometry.source.path if geometry.source else None)
    live, component, region_table, component_max_area = regions
    say(0.9, "compacting")
    out = _compact(mesh, n_vertices, n_triangles, live, component)
    out.region_table = region_table
    out.component_max_area = component_max_area
    out.repairs = repairs
    out.take_names(geometry)
    say(1.0, "done")
    return out


def _without_zero_length_segments(geometry):
    """Segments whose two ends are one point bound nothing: dropped and reported, as the file
    readers drop them, on a copy (the caller's geometry is left as it is). Returns the
    geometry to mesh and the repairs list, starting with those."""
    from .mesh import Repair

    s, v = geometry.segments, geometry.vertices
    valid = rows_all((s >= 0) & (s < len(v)))
    if not (valid.any() and rows_all(v[s[valid, 0]] == v[s[valid, 1]]).any()):
        return geometry, []
    geometry = copy.copy(geometry)
    geometry.source = copy.deepcopy(geometry.source)
    return geometry, [Repair("zero-length-segment", f"segment {_where_line(i, line)} has zero "
                             f"length (both ends at {_fmt(point)}): dropped", point[0], point[1])
                      for i, line, point in geometry.drop_zero_length_segments()]


def _delaunay_of_vertices(geometry, n_segments, tol, repairs):
    """The Delaunay triangulation of the input vertices and a super-triangle around them, in
    a new :class:`Mesh` with room for the segments' recovery. A vertex within ``tol`` of
    another is not inserted: it merges into it (reported). Returns ``(mesh, n_triangles,
    duplicate_of)``, ``duplicate_of[v]`` the vertex that stands for v (v itself if inserted;
    the super-triangle's corners are n, n + 1, n + 2)."""
    from .mesh import Mesh, Repair

    vertices = geometry.vertices
    n = len(vertices)
    slack_v = 64 + n_segments // 4
    mesh = Mesh.empty(n + 3 + slack_v, 2 * (n + 3 + slack_v) + 16)
    mesh._points[:n] = vertices
    mesh._vertex_marker[:n] = geometry.vertex_markers
    lo = column_min(vertices)
    hi = column_max(vertices)
    centre = 0.5 * (lo + hi)
    radius = max(float((hi - lo).max()), 1e-300) * 100.0
    for k, angle in enumerate((np.pi / 2, np.pi / 2 + 2 * np.pi / 3, np.pi / 2 + 4 * np.pi / 3)):
        mesh._points[n + k] = centre + radius * np.array([np.cos(angle), np.sin(angle)])

    order = hilbert_order(vertices).astype(np.int64)
    duplicate_of = np.arange(n + 3, dtype=np.int64)
    roots = close_vertex_roots(vertices, tol)
    snapped = np.flatnonzero(roots != np.arange(n))
    if len(snapped):
        # Vertices snapped onto another are not inserted: segments use that one instead.
        duplicate_of[snapped] = roots[snapped]
        order = order[roots[order] == order]
    n_triangles, ok = build_delaunay(mesh._points, order, mesh._tri, mesh._twin, mesh._marker,
                                     mesh._vedge, duplicate_of, n)
    if not ok:
        raise MeshingError("point location failed while building the Delaunay triangulation")
    for v in snapped:
        w = int(roots[v])
        distance = float(np.hypot(*(vertices[v] - vertices[w])))
        repairs.append(Repair("duplicate-vertex",
                              f"vertex {_where(geometry, 'vertex', int(v))} lies {distance:.3g} "
                              f"from vertex {_where(geometry, 'vertex', w)} at "
                              f"{_fmt(vertices[w])}, within the snapping tolerance; merged",
                              float(vertices[w, 0]), float(vertices[w, 1])))
    # Vertices snapped onto a vertex that itself coincides with another follow it there.
    duplicate_of[:n] = duplicate_of[duplicate_of[:n]]
    dups = np.flatnonzero((duplicate_of[:n] != np.arange(n)) & (roots == np.arange(n)))
    for v in dups:
        w = int(duplicate_of[v])
        repairs.append(Repair("duplicate-vertex",
                              f"vertex {_where(geometry, 'vertex', int(v))} coincides with vertex "
                              f"{_where(geometry, 'vertex', w)} at {_fmt(vertices[v])}; merged",
                              float(vertices[v, 0]), float(vertices[v, 1])))
    return mesh, n_triangles, duplicate_of


def _recover_segments(geometry, mesh, n_triangles, segments, segment_markers, duplicate_of,
                      tol, repairs):
    """Insert the segments into the triangulation (:func:`insert_segments`, growing the mesh
    and the stack of segments to go as it asks), and report each repair it made. Returns
    ``(n_vertices, n_triangles)``."""
    from .mesh import Repair

    vertices = geometry.vertices
    n = len(vertices)
    n_vertices = n + 3
    segs = duplicate_of[:n][segments]
    for i in np.flatnonzero((segs[:, 0] == segs[:, 1]) & (segments[:, 0] != segments[:, 1])):
        a, b = vertices[segments[i, 0]], vertices[segments[i, 1]]
        repairs.append(Repair(
            "zero-length-segment",
            f"segment {_where(geometry, 'segment', int(i))} is {float(np.hypot(*(a - b))):.3g} "
            f"long at {_fmt(a)}, below the snapping tolerance; its ends merge and it is "
            f"dropped", float(a[0]), float(a[1])))
    n_stack = len(segs)
    seg_stack = np.zeros((max(2 * n_stack, 64), 4), np.int64)
    seg_stack[:n_stack, 0] = segs[::-1, 0]
    seg_stack[:n_stack, 1] = segs[::-1, 1]
    seg_stack[:n_stack, 2] = segment_markers[::-1]
    seg_stack[:n_stack, 3] = np.arange(n_stack)[::-1]
    repair_log = np.zeros((1024, REPAIR_WIDTH))
    n_repairs = 0
    while True:
        status, n_vertices, n_triangles, n_stack, n_repairs = insert_segments(
            mesh._points, n_vertices, mesh._tri, mesh._twin, mesh._marker, mesh._vedge,
            n_triangles, seg_stack, n_stack, repair_log, n_repairs, mesh._vertex_marker, tol)
        if n_repairs > len(repair_log):
            repair_log = np.resize(repair_log, (2 * n_repairs, REPAIR_WIDTH))
            # Repairs past the log's end were counted, not stored: those are summarised below.
        if status == SEGMENTS_RECOVERED:
            break
        if status == SEGMENTS_FAILED:
            raise MeshingError("segment recovery failed")
        mesh.reserve(2 * n_vertices, 2 * n_triangles + 32)
        if n_stack + 4 > len(seg_stack):
            seg_stack = np.resize(seg_stack, (2 * len(seg_stack), 4))
    stored = min(n_repairs, len(repair_log))
    for kind, x, y, index, vertex, distance in repair_log[:stored]:
        repairs.append(Repair(REPAIR_KINDS[int(kind)],
                              _segment_repair_message(geometry, int(kind), x, y, int(index),
                                                      int(vertex), distance),
                              float(x), float(y)))
    if n_repairs > stored:
        repairs.append(Repair("vertex-on-segment", f"{n_repairs - stored} more segment repairs",
                              float("nan"), float("nan")))
    return n_vertices, n_triangles


def _segment_repair_message(geometry, kind, x, y, index, vertex, distance):
    """The sentence for one repair of the segments' recovery (a row of its repair log)."""
    n = len(geometry.vertices)
    s = _where(geometry, "segment", index) if index >= 0 else None
    segment = "segment " + s if s else "a segment"
    if kind == REPAIR_CROSSING:
        return (f"segment {s or '(a piece of a split one)'} crosses another segment at "
                f"{_fmt((x, y))}; both split there")
    if kind == REPAIR_NEAR_SEGMENT:
        return (f"{_vertex_name(geometry, vertex, n)} lies {distance:.3g} from {segment} at "
                f"{_fmt((x, y))}, within the snapping tolerance; the segment is split there")
    if kind == REPAIR_NEAR_END:
        return (f"{segment} ends {distance:.3g} from another segment at {_fmt((x, y))} "
                f"({_vertex_name(geometry, vertex, n)}), within the snapping tolerance; that "
                f"segment is split there")
    return f"a vertex lies on {segment} at {_fmt((x, y))}; the segment is split there"


def _label_regions(geometry, mesh, n_triangles, repairs):
    """Label the parts the segments bound; drop those touching the super-triangle or holding
    a hole seed, and give the rest their material ids and area limits from the region seeds
    (a seed outside the domain is reported and ignored; an unseeded part gets an id above the
    seeds'). Returns ``(live, component, region_table, component_max_area)`` per triangle
    and per component (the live parts numbered densely in order), or None when nothing is
    enclosed."""
    from .mesh import Repair

    super_v = len(geometry.vertices)
    labels = label_components(mesh._tri, mesh._twin, mesh._marker, n_triangles)
    t3 = mesh._tri[: 3 * n_triangles].reshape(-1, 3)
    n_labels = int(labels.max()) + 1 if n_triangles else 0
    dead = np.zeros(n_labels, bool)
    touches_super = rows_any((t3 >= super_v) & (t3 < super_v + 3))
    dead[labels[touches_super]] = True
    arrays = (mesh._points, mesh._tri, mesh._twin)
    for x, y in geometry.holes:
        t = _locate_seed(arrays, n_triangles, x, y)
        if t >= 0:
            dead[labels[t]] = True
    label_id = np.full(n_labels, np.iinfo(np.int64).min, np.int64)
    label_area = np.full(n_labels, np.inf)
    for i, (x, y) in enumerate(geometry.region_points):
        t = _locate_seed(arrays, n_triangles, x, y)
        if t < 0 or dead[labels[t]]:
            repairs.append(Repair("unused-seed", f"region seed {_where(geometry, 'region', i)} "
                                  f"at {_fmt((x, y))} lies outside the domain; ignored", x, y))
            continue
        label_id[labels[t]] = int(geometry.region_ids[i])
        a = float(geometry.region_max_areas[i])
        label_area[labels[t]] = a if a > 0 else np.inf
    unseeded = np.flatnonzero(~dead & (label_id == np.iinfo(np.int64).min))
    start = int(geometry.region_ids.max()) + 1 if len(geometry.region_ids) else 0
    label_id[unseeded] = start + np.arange(len(unseeded))
    live = ~dead[labels]
    if not live.any():
        return None
    live_labels = np.flatnonzero(~dead)
    component_of = np.full(n_labels, -1, np.int64)
    component_of[live_labels] = np.arange(len(live_labels))
    return (live, component_of[labels], label_id[live_labels].astype(np.int32),
            label_area[live_labels])


def _convex_hull_instead(geometry, progress, snap):
    """Nothing is enclosed: the outer boundary is open. Mesh the convex hull instead, as
    Triangle does with -c, and say so."""
    from .mesh import Repair

    vertices = geometry.vertices
    hull = _hull_segments(vertices)
    closed = Geometry(
        vertices, np.concatenate([geometry.segments, hull]),
        np.concatenate([geometry.segment_markers, np.ones(len(hull), np.int32)]),
        geometry.holes, geometry.region_points, geometry.region_ids,
        geometry.region_max_areas, geometry.vertex_markers, geometry.vertex_attributes,
        geometry.region_names, geometry.region_colors, geometry.name, geometry.source,
        geometry.marker_names)
    out = build_cdt(closed, progress, convex_hull_fallback=False, snap=snap)
    out.repairs.insert(0, Repair(
        "open-boundary", "the segments enclose no area (the outer boundary is not closed); "
        "meshing the convex hull instead", float(vertices[0, 0]), float(vertices[0, 1])))
    return out


def _compact(mesh, n_vertices, n_triangles, live, region):
    """The live triangles and the vertices they use, renumbered in their order, as a
    :class:`Mesh` on ``mesh``'s own arrays (compacted in place: no second copy of a mesh of
    millions of triangles is allocated, filled and paged in)."""
    from .mesh import Mesh

    component = mesh._component
    component[:n_triangles] = region
    n_used, n_live = _compact_in_place(mesh._tri, mesh._twin, mesh._marker, mesh._points,
                                       mesh._vertex_marker, mesh._vedge, component, n_vertices,
                                       n_triangles, live)
    return Mesh(mesh._points, mesh._tri, mesh._twin, mesh._marker, component, mesh._vedge,
                mesh._vertex_marker, n_used, n_live, region_table=np.zeros(0, np.int32))


@njit(cache=True, export=(INT32S, INT32S, INT32S, POINTS, INT32S, INT32S, INT32S, INT64, INT64,
                          BOOLS))
def _compact_in_place(tri, twin, marker, points, vertex_marker, vedge, component, n_vertices,
                      n_triangles, live):
    """Keep the triangles ``live`` marks, and the vertices they use, each in its order: the
    kept ones move down to ``[0, n_live)`` and ``[0, n_used)`` of the same arrays. A kept item
    never moves up (its new index is at most its old one), so one pass in increasing order
    reads each old entry before anything overwrites it. Returns ``(n_used, n_live)``."""
    new_t = np.empty(n_triangles, np.int32)
    n_live = 0
    for t in range(n_triangles):
        if live[t]:
            new_t[t] = n_live
            n_live += 1
        else:
            new_t[t] = -1
    new_v = np.full(n_vertices, -1, np.int32)
    for t in range(n_triangles):
        if live[t]:
            for k in range(3):
                new_v[tri[3 * t + k]] = 0
    n_used = 0
    for v in range(n_vertices):
        if new_v[v] == 0:
            new_v[v] = n_used
            points[n_used, 0] = points[v, 0]
            points[n_used, 1] = points[v, 1]
            vertex_marker[n_used] = vertex_marker[v]
            n_used += 1
    for t in range(n_triangles):
        u = new_t[t]
        if u < 0:
            continue
        component[u] = component[t]
        for k in range(3):
            e = 3 * t + k
            f = twin[e]
            g = 3 * u + k
            tri[g] = new_v[tri[e]]
            marker[g] = marker[e]
            twin[g] = -1 if (f < 0 or new_t[f // 3] < 0) else 3 * new_t[f // 3] + f % 3
    vedge[:n_used] = -1
    for g in range(3 * n_live):
        v = tri[g]
        # A boundary vertex keeps its boundary half-edge, where rotations around it start.
        if vedge[v] < 0 or twin[g] < 0:
            vedge[v] = g
        # Triangle's convention: a vertex on a constrained edge without a marker of its own
        # takes the edge's marker.
        if marker[g] != 0 and vertex_marker[v] == 0:
            vertex_marker[v] = marker[g]
    return n_used, n_live


def _where_line(index: int, line: int | None) -> str:
    return f"{index} (line {line})" if line else str(index)


def _where(geometry, kind: str, index: int) -> str:
    line = geometry.source.line(kind, index) if geometry.source else None
    return f"{index} (line {line})" if line else str(index)


def _vertex_name(geometry, v: int, n_input: int) -> str:
    """An input vertex by number and line, or a crossing made during recovery."""
    if 0 <= v < n_input:
        return f"vertex {_where(geometry, 'vertex', v)}"
    return "a crossing point"


def _fmt(p) -> str:
    return f"({float(p[0]):.6g}, {float(p[1]):.6g})"
