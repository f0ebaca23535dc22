"""Lepp-Delaunay refinement (the paper's section 4): compiled kernels of the resumable loop.

One step of the loop:

1. take the current target triangle, or the next one in the work queue that still exists and
   still needs work: a smallest angle below the threshold (not a boundary-constrained angle),
   or an area above its region's limit;
2. compute its longest-edge propagation path Lepp(t): t0 = t, then t(i+1) is the neighbour
   across the longest edge of t(i), until the longest edge is constrained (a terminal boundary
   triangle) or is also the longest edge of the neighbour (a terminal pair);
3. choose the point: for a terminal pair, the centroid of its quadrilateral (Rivara's
   Lepp-centroid, the default) or the midpoint of the terminal edge (the paper's choice);
   for a terminal boundary triangle, the midpoint of its boundary edge; and, Figure 9's
   boundary rule (see :func:`encroached_edge`), the midpoint of a boundary or interface edge
   of the terminal triangles instead when the planned point would encroach upon it;
4. insert it (splitting an edge, or a triangle for a centroid), then restore the
   constrained Delaunay property with flips;
   every triangle the insertion touched is checked and queued when it needs work.

The target stays current until it is destroyed ("while t remains without being modified").

All state lives in arrays (named in :mod:`meshcore.refinement.state`), so a run can stop
after any number of steps and go on later, bit for bit as if it had never stopped: the batch
path calls :func:`advance` with a large budget, the stepping interface with a budget of one.

Conventions for ties: the longest edge of a triangle is found with squared lengths in floating
point; an edge by which the path entered a triangle wins ties (so the path ends there: the
shortest path, as the paper asks), and otherwise the lower edge index k wins. Along a path the
longest edge then strictly grows, so a path never revisits a triangle.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .jit import interpreted, njit
from .kernels import find_edge, grown_to, insert_in_triangle, legalize, split_edge
from .predicates import incircle, orient2d
from .refinement.state import (
    EVENT_FIELD_COUNT,
    QUEUE_WIDTH,
    Apex,
    Case,
    EventField,
    Field,
    FloatField,
    Param,
    Phase,
    Status,
    Where,
)
from .topology import next_edge, prev_edge

# The record of a step or a peek (int64, see write_record): the step count after it,
# the event (EventField), the point (float64 bits), the Lepp path and the flips.
REC_STEPS = 0      # insertions so far
REC_EV = 1         # EVENT_FIELD_COUNT fields
REC_POINT = REC_EV + EVENT_FIELD_COUNT   # x, y
REC_PATH = REC_POINT + 2      # the path (EventField.PATH_LEN triangles), then 2 triangles per flip

# Inside an input angle narrower than this, a triangle whose shortest edge is constrained is
# left alone, and the postprocess splits no constrained edge (see in_narrow_wedge): in a
# wedge of angle theta both need about 1 / theta vertices per halving of the distance to the
# apex (1e5 and more for the inputs of tests/core/test_runaway.py), a few dozen at a degree.
WEDGE_DEGREES = 1.0


@njit(cache=True, inline="always")
def _sqlen(points, tri, e):
    a = tri[e]
    b = tri[next_edge(e)]
    dx = points[b, 0] - points[a, 0]
    dy = points[b, 1] - points[a, 1]
    return dx * dx + dy * dy


@njit(cache=True, inline="always")
def _shortest_edge(points, tri, t):
    """The shortest half-edge of triangle ``t`` (the lower k on ties)."""
    shortest = 3 * t
    for k in range(1, 3):
        if _sqlen(points, tri, 3 * t + k) < _sqlen(points, tri, shortest):
            shortest = 3 * t + k
    return shortest


@interpreted("boolean(float64, float64, float64, float64, float64, float64, float64)")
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
    return _angle_below_exact(ax, ay, bx, by, cx, cy, cos2)


@njit(cache=True, inline="always")
def wedge_owner(seg_apex, v):
    """The narrow apex vertex ``v`` belongs to: its own mark (an apex, or a vertex on one of
    the apex's segments), or, for the far end of such a segment (marked ``-2 - apex``), that
    apex; -1 for none."""
    a = seg_apex[v]
    if a >= 0:
        return a
    if a <= -2:
        return -2 - a
    return -1


@njit(cache=True)
def in_narrow_wedge(points, tri, seg_apex, t, cos2):
    """Whether all three corners of triangle ``t`` belong to one narrow apex A (none of them
    A itself) and lie within an angle below the one whose cos^2 is ``cos2`` as seen from A
    (Param.WEDGE_COS2: WEDGE_DEGREES): the triangle is inside a very narrow input angle,
    where insertions only move the problem along the wedge, one width of it at a time."""
    e0 = 3 * t
    owner = wedge_owner(seg_apex, tri[e0])
    if owner < 0:
        return False
    for k in range(3):
        v = tri[e0 + k]
        if v == owner or wedge_owner(seg_apex, v) != owner:
            return False
    ox = points[owner, 0]
    oy = points[owner, 1]
    for k in range(3):
        p = tri[e0 + k]
        q = tri[e0 + (k + 1) % 3]
        if not angle_below(ox, oy, points[p, 0], points[p, 1], points[q, 0], points[q, 1],
                           cos2):
            return False
    return True


@njit(cache=True)
def _spans_narrow_angle(points, tri, marker, shortest, seg_apex, wedge_cos2):
    """Whether the shortest edge (half-edge ``shortest``) of a triangle spans a narrow input
    angle (below the threshold): Shewchuk's rule for triangles that no refinement can fix,
    since splitting them only moves the problem toward the apex. A free shortest edge spans
    it when it joins two vertices on segments of one narrow apex; a constrained one (the
    edge closing the wedge, or a piece of one of its segments) when the whole triangle is
    inside a wedge below WEDGE_DEGREES (see :func:`in_narrow_wedge`)."""
    if marker[shortest] != 0:
        return in_narrow_wedge(points, tri, seg_apex, shortest // 3, wedge_cos2)
    p = tri[shortest]
    q = tri[next_edge(shortest)]
    return seg_apex[p] >= 0 and seg_apex[p] == seg_apex[q]


@njit(cache=True, inline="always")
def needs_work(points, tri, marker, region, t, params, component_area, seg_apex):
    """Case.BAD_ANGLE, Case.TOO_LARGE or Case.NONE for triangle ``t``.

    A triangle with a boundary-constrained angle below the threshold (both of its edges at
    that corner constrained: an input angle no insertion can improve) is never a target for
    its angles. Splitting it, even for another small angle, would shorten the edges at the
    input angle and start a cascade toward its apex. Nor is a triangle whose shortest edge
    spans such a narrow input angle (see :func:`_spans_narrow_angle`), free, or constrained
    inside an angle below WEDGE_DEGREES (the edge closing it: refining there made another
    such triangle beside the closing edge at every step).
    """
    cos2 = params[Param.COS2]
    e0 = 3 * t
    a = tri[e0]
    b = tri[e0 + 1]
    c = tri[e0 + 2]
    ax = points[a, 0]
    ay = points[a, 1]
    bx = points[b, 0]
    by = points[b, 1]
    cx = points[c, 0]
    cy = points[c, 1]
    if cos2 < 1.0:
        # Squared lengths of edges k = 0, 1, 2 (a->b, b->c, c->a), as _sqlen computes them.
        len0 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay)
        len1 = (cx - bx) * (cx - bx) + (cy - by) * (cy - by)
        len2 = (ax - cx) * (ax - cx) + (ay - cy) * (ay - cy)
        shortest = e0
        shortest_len = len0
        if len1 < shortest_len:
            shortest = e0 + 1
            shortest_len = len1
        if len2 < shortest_len:
            shortest = e0 + 2
            shortest_len = len2
        # The smallest angle is opposite the shortest edge: test that one (and any edge tied
        # with it in floating point, whose angle may be the smaller in exact arithmetic).
        bad = False
        if len0 == shortest_len and angle_below(cx, cy, ax, ay, bx, by, cos2):
            bad = True
        elif len1 == shortest_len and angle_below(ax, ay, bx, by, cx, cy, cos2):
            bad = True
        elif len2 == shortest_len and angle_below(bx, by, cx, cy, ax, ay, cos2):
            bad = True
        # (int() so that numpy booleans add as numbers under NUMBA_DISABLE_JIT too.)
        n_constrained = int(marker[e0] != 0) + int(marker[e0 + 1] != 0) + int(marker[e0 + 2] != 0)
        if bad and n_constrained >= 2:
            # A boundary-constrained angle below the threshold (both of its edges
            # constrained: an input angle no insertion can improve) leaves the triangle
            # alone whatever its other angles.
            for k in range(3):
                e = e0 + k
                if marker[e] == 0 or marker[prev_edge(e)] == 0:
                    continue
                p = tri[e]
                q = tri[next_edge(e)]
                r = tri[prev_edge(e)]
                if angle_below(points[p, 0], points[p, 1], points[q, 0], points[q, 1],
                               points[r, 0], points[r, 1], cos2):
                    bad = False
                    break
        if bad and not _spans_narrow_angle(points, tri, marker, shortest, seg_apex,
                                              params[Param.WEDGE_COS2]):
            return Case.BAD_ANGLE
    limit = min(component_area[region[t]], params[Param.MAX_AREA])
    if limit < np.inf:
        area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        # Conservative by a hair: a triangle at the limit to rounding is split too.
        if 0.5 * area2 > limit * (1.0 - 1e-12):
            return Case.TOO_LARGE
    return Case.NONE


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def lepp_path(points, tri, twin, marker, t, path):
    """Fill ``path`` with Lepp(t); returns ``(n_path, terminal half-edge in the last triangle,
    path)`` (path may be a new, longer array)."""
    n = 0
    entry = -1
    while True:
        if n + 2 > path.shape[0]:
            path = grown_to(path, n + 2)
        path[n] = t
        n += 1
        # entry is never the longest here: the previous step saw it was not the neighbour's.
        e = _longest(points, tri, t, entry)
        if marker[e] != 0 or twin[e] < 0:
            return n, e, path
        f = twin[e]
        u = f // 3
        # Terminal pair when the shared edge is also the longest of the neighbour.
        if _longest(points, tri, u, f) == f:
            path[n] = u
            n += 1
            return n, f, path
        entry = f
        t = u


@njit(cache=True, inline="always")
def _encroaches(points, tri, e, px, py):
    """Whether (px, py) lies in the closed diametral circle of edge ``e``."""
    a = tri[e]
    b = tri[next_edge(e)]
    return ((points[a, 0] - px) * (points[b, 0] - px)
            + (points[a, 1] - py) * (points[b, 1] - py)) <= 0.0


@njit(cache=True, inline="always")
def encroached_edge(points, tri, twin, marker, terminal, px, py):
    """Figure 9's boundary rule: a boundary or interface edge of the terminal triangles, not
    their smallest edge, that would see (px, py) inside its diametral circle (the longest
    such), or -1.

    Our reading (DESIGN.md, "Notes on the paper"): when the point planned for the terminal
    triangles would land just beside a constrained edge (Figure 8), that edge's midpoint goes
    in instead. Testing encroachment, not just the presence of a constrained edge, keeps the
    rule from splitting a boundary edge far from where the Lepp ended, which can cascade.
    """
    best = -1
    best_len = 0.0
    for side in range(2):
        h = terminal if side == 0 else twin[terminal]
        if h < 0:
            continue
        t = h // 3
        e0 = 3 * t
        if marker[e0] == 0 and marker[e0 + 1] == 0 and marker[e0 + 2] == 0:
            continue
        smallest = _shortest_edge(points, tri, t)
        for k in range(3):
            e = e0 + k
            if e == h or e == smallest or marker[e] == 0:
                continue
            length = _sqlen(points, tri, e)
            if length > best_len and _encroaches(points, tri, e, px, py):
                best = e
                best_len = length
    return best


@njit(cache=True, inline="always")
def split_point(points, tri, twin, marker, apex, e):
    """Where to split edge ``e``. Returns ``(x, y, where)``; ``where`` is Where.TERMINAL for
    the plain midpoint.

    - A constrained edge with one end at the apex of a small input angle is split where a
      power of two (times the unit) from the apex comes nearest the midpoint
      (Where.SHELL). Points on such concentric shells keep the triangles at a small input
      angle isosceles, so refinement does not cascade into it.
    """
    a = tri[e]
    b = tri[next_edge(e)]
    ax = points[a, 0]
    ay = points[a, 1]
    bx = points[b, 0]
    by = points[b, 1]
    mx = 0.5 * (ax + bx)
    my = 0.5 * (ay + by)
    if marker[e] == 0 or (apex[a] > 0) == (apex[b] > 0):
        return mx, my, Where.TERMINAL
    if apex[b] > 0:
        a, b = b, a
        ax, ay, bx, by = bx, by, ax, ay
    length = np.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    shell = 2.0 ** np.round(np.log2(0.5 * length))
    if not (0.25 * length < shell < 0.75 * length):
        return mx, my, Where.TERMINAL
    s = shell / length
    return ax + s * (bx - ax), ay + s * (by - ay), Where.SHELL


@njit(cache=True, inline="always")
def _edge_dist2(points, tri, h, px, py):
    """Squared distance from (px, py) to the edge of half-edge ``h``."""
    a = tri[h]
    b = tri[next_edge(h)]
    ux = points[b, 0] - points[a, 0]
    uy = points[b, 1] - points[a, 1]
    wx = px - points[a, 0]
    wy = py - points[a, 1]
    length2 = ux * ux + uy * uy
    s = 0.0 if length2 <= 0.0 else min(max((wx * ux + wy * uy) / length2, 0.0), 1.0)
    dx = wx - s * ux
    dy = wy - s * uy
    return dx * dx + dy * dy


@njit(cache=True)
def _near_beyond(points, tri, twin, marker, t0, t1, px, py, min2):
    """A vertex nearer (px, py) than sqrt(min2) beyond the triangles t0 and t1 (-1: none)
    that the point could be joined to: the segment to it crosses only free edges within that
    distance of the point, so a search across such edges finds it. Rarely called: only when
    the point is that close to an outer edge of t0 or t1."""
    stack = np.empty(64, np.int64)
    seen = np.empty(256, np.int64)
    n_seen = 0
    sp = 0
    for i in range(2):
        t = t0 if i == 0 else t1
        if t >= 0:
            seen[n_seen] = t
            n_seen += 1
            stack[sp] = t
            sp += 1
    while sp > 0 and n_seen < seen.shape[0]:
        sp -= 1
        t = stack[sp]
        for k in range(3):
            h = 3 * t + k
            f = twin[h]
            if f < 0 or marker[h] != 0 or _edge_dist2(points, tri, h, px, py) >= min2:
                continue
            u = f // 3
            known = False
            for i in range(n_seen):
                if seen[i] == u:
                    known = True
                    break
            if known:
                continue
            v = tri[prev_edge(f)]
            if (points[v, 0] - px) ** 2 + (points[v, 1] - py) ** 2 < min2:
                return v
            if n_seen == seen.shape[0] or sp == stack.shape[0]:
                # So many tiny triangles near one point: take it as too close.
                return v
            seen[n_seen] = u
            n_seen += 1
            stack[sp] = u
            sp += 1
    return -1


@njit(cache=True, inline="always")
def _thin(points, x, y, z):
    """Whether triangle x, y, z is so flat (height below 1e-6 of its longest edge) that a
    point rounded near one of its edges may fall outside it: only then do the exact checks
    below need to run (a midpoint is off its edge's line by rounding, so the exact test of
    that would take the slow path at every split)."""
    ux = points[y, 0] - points[x, 0]
    uy = points[y, 1] - points[x, 1]
    wx = points[z, 0] - points[x, 0]
    wy = points[z, 1] - points[x, 1]
    area2 = abs(ux * wy - uy * wx)
    longest = max(ux * ux + uy * uy, wx * wx + wy * wy,
                  (wx - ux) * (wx - ux) + (wy - uy) * (wy - uy))
    return area2 <= 1e-6 * longest


@njit(cache=True)
def _folds(points, a, b, c, d, px, py, centroid):
    """The exact checks of :func:`_unsafe_point` for thin triangles (a, b, c) and (b, a, d)
    (d = -1: none): a corner of the triangle the point would fold or spoil, or -1."""
    side = 0.0
    if centroid:
        side = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
    if side > 0.0:
        # Inside (a, b, c): the other two edges must see it on their left.
        if (orient2d(points[b, 0], points[b, 1], points[c, 0], points[c, 1], px, py) <= 0.0
                or orient2d(points[c, 0], points[c, 1], points[a, 0], points[a, 1],
                            px, py) <= 0.0):
            return c
        return -1
    if side < 0.0:
        if (orient2d(points[a, 0], points[a, 1], points[d, 0], points[d, 1], px, py) <= 0.0
                or orient2d(points[d, 0], points[d, 1], points[b, 0], points[b, 1],
                            px, py) <= 0.0):
            return d
        return -1
    # On the edge: the two (or four) triangles it makes must keep their orientation.
    if (orient2d(points[a, 0], points[a, 1], px, py, points[c, 0], points[c, 1]) <= 0.0
            or orient2d(px, py, points[b, 0], points[b, 1], points[c, 0], points[c, 1]) <= 0.0):
        return c
    if d >= 0 and (orient2d(points[b, 0], points[b, 1], px, py, points[d, 0],
                            points[d, 1]) <= 0.0
                   or orient2d(px, py, points[a, 0], points[a, 1], points[d, 0],
                               points[d, 1]) <= 0.0):
        return d
    # Rounded off the edge's line, the point makes a new edge to the apex on the far side
    # that is locally Delaunay for a point on the line, but need not be for one off it (the
    # legalization after a split checks only the edges facing the point).
    off = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
    if off > 0.0 and d >= 0 and incircle(points[b, 0], points[b, 1], px, py, points[d, 0],
                                         points[d, 1], points[a, 0], points[a, 1]) > 0.0:
        return d
    if off < 0.0 and incircle(points[a, 0], points[a, 1], px, py, points[c, 0], points[c, 1],
                              points[b, 0], points[b, 1]) > 0.0:
        return c
    return -1


@njit(cache=True, inline="always")
def _unsafe_point(points, tri, twin, marker, e, px, py, min2, centroid):
    """Whether inserting (px, py) into the triangles at half-edge ``e`` (on the edge, or, for
    a ``centroid``, inside the triangle on its side of it) would make an edge shorter than
    sqrt(min2), or a triangle that rounding folds (a point computed in floating point lies
    off a thin triangle's edge by more than its width), or, split onto the edge off its
    line, a new edge that is not locally Delaunay. Returns a vertex it comes too near (or a
    corner of the triangle it would spoil), or -1 when the insertion is safe."""
    a = tri[e]
    b = tri[next_edge(e)]
    c = tri[prev_edge(e)]
    f = twin[e]
    d = tri[prev_edge(f)] if f >= 0 else -1
    if _thin(points, a, b, c) or (d >= 0 and _thin(points, b, a, d)):
        v = _folds(points, a, b, c, d, px, py, centroid)
        if v >= 0:
            return v
    for i in range(4):
        v = a if i == 0 else (b if i == 1 else (c if i == 2 else d))
        if v >= 0 and (points[v, 0] - px) ** 2 + (points[v, 1] - py) ** 2 < min2:
            return v
    # A vertex beyond those two triangles can only get an edge to the point through their
    # outer edges, and a short one only through an outer edge that near the point.
    t0 = e // 3
    t1 = f // 3 if f >= 0 else -1
    r = np.sqrt(min2)
    for i in range(2):
        t = t0 if i == 0 else t1
        if t < 0:
            continue
        for k in range(3):
            h = 3 * t + k
            if h == e or h == f or twin[h] < 0 or marker[h] != 0:
                continue
            x0 = points[tri[h], 0]
            x1 = points[tri[next_edge(h)], 0]
            y0 = points[tri[h], 1]
            y1 = points[tri[next_edge(h)], 1]
            # Far from the edge's bounding box (nearly always): not near the edge.
            if (px < min(x0, x1) - r or px > max(x0, x1) + r or py < min(y0, y1) - r
                    or py > max(y0, y1) + r):
                continue
            if _edge_dist2(points, tri, h, px, py) < min2:
                return _near_beyond(points, tri, twin, marker, t0, t1, px, py, min2)
    return -1


@njit(cache=True, inline="always")
def _same_triangle(tri, t, a, b, c):
    e0 = 3 * t
    x = tri[e0]
    y = tri[e0 + 1]
    z = tri[e0 + 2]
    return ((x == a and y == b and z == c) or (x == b and y == c and z == a)
            or (x == c and y == a and z == b))


@njit(cache=True, inline="always")
def _push(queue, state, t, tri, case):
    """Append triangle ``t``, its vertices and why it needs work to the Lepp queue; returns
    the queue. While the triangle keeps those vertices, the case stays true: it depends only
    on the triangle's corners, the markers of its edges and its region, none of which change
    without the triangle being replaced."""
    return _push_to(queue, state, t, tri, Field.HEAD, Field.TAIL, case)


@njit(cache=True, inline="always")
def _push_to(queue, state, t, tri, head_slot, tail_slot, case):
    """Append triangle ``t`` (row: t, its three vertices, ``case``) to the queue whose ends
    are ``state[head_slot]``, ``state[tail_slot]``; returns the queue, grown when full."""
    if state[tail_slot] == queue.shape[0]:
        queue = _grown_queue(queue, state, head_slot, tail_slot)
    _append(queue, state, t, tri, tail_slot, case)
    return queue


@njit(cache=True)
def _grown_queue(queue, state, head_slot, tail_slot):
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
def _append(queue, state, t, tri, tail_slot, case):
    """Append a row to a queue known to have room."""
    tail = state[tail_slot]
    queue[tail, 0] = t
    queue[tail, 1] = tri[3 * t]
    queue[tail, 2] = tri[3 * t + 1]
    queue[tail, 3] = tri[3 * t + 2]
    queue[tail, 4] = case
    state[tail_slot] = tail + 1


@njit(cache=True, inline="always")
def _room(points, tri, state):
    """Whether one more insertion fits: a vertex and two triangles."""
    return (state[Field.N_VERTICES] + 1 <= points.shape[0]
            and state[Field.N_TRIANGLES] + 2 <= tri.shape[0] // 3)


@njit(cache=True)
def seed_queue(points, tri, marker, region, state, queue, params, component_area, seg_apex):
    """Queue every triangle that needs work, in index order. Returns the queue."""
    state[Field.HEAD] = 0
    state[Field.TAIL] = 0
    for t in range(state[Field.N_TRIANGLES]):
        case = needs_work(points, tri, marker, region, t, params, component_area, seg_apex)
        if case != Case.NONE:
            queue = _push(queue, state, t, tri, case)
    return queue


@njit(cache=True, inline="always")
def _select(tri, state, queue):
    """Make Field.CURRENT the next target that needs work (every queued triangle does while it
    exists, see _push); returns False when there is none."""
    cur = state[Field.CURRENT]
    if cur >= 0 and _same_triangle(tri, cur, state[Field.CURRENT_A], state[Field.CURRENT_B],
                                   state[Field.CURRENT_C]):
        # Unchanged, so it still needs work, for the same reason (see _push).
        return True
    state[Field.CURRENT] = -1
    while state[Field.HEAD] < state[Field.TAIL]:
        h = state[Field.HEAD]
        state[Field.HEAD] = h + 1
        t = queue[h, 0]
        if t >= state[Field.N_TRIANGLES] or not _same_triangle(tri, t, queue[h, 1], queue[h, 2],
                                                               queue[h, 3]):
            continue
        state[Field.CURRENT] = t
        state[Field.CURRENT_A] = tri[3 * t]
        state[Field.CURRENT_B] = tri[3 * t + 1]
        state[Field.CURRENT_C] = tri[3 * t + 2]
        state[Field.CURRENT_CASE] = queue[h, 4]
        return True
    return False


@interpreted("boolean(float64, float64, float64, float64, float64, float64)")
def _obtuse_exact(ax, ay, bx, by, cx, cy):
    """Exact: is the angle at c, between ca and cb, above 90 degrees?"""
    ax, ay, bx, by, cx, cy = (Fraction(v) for v in (ax, ay, bx, by, cx, cy))
    return (ax - cx) * (bx - cx) + (ay - cy) * (by - cy) < 0


@njit(cache=True)
def obtuse_opposite(points, a, b, c):
    """Whether the angle at c of triangle abc is above 90 degrees (decided exactly when the
    floating-point dot product is too close to zero to tell: right angles are common)."""
    ux = points[a, 0] - points[c, 0]
    uy = points[a, 1] - points[c, 1]
    wx = points[b, 0] - points[c, 0]
    wy = points[b, 1] - points[c, 1]
    dot = ux * wx + uy * wy
    scale = abs(ux * wx) + abs(uy * wy)
    if dot < -1e-12 * scale:
        return True
    if dot > 1e-12 * scale:
        return False
    return _obtuse_exact(points[a, 0], points[a, 1], points[b, 0], points[b, 1],
                         points[c, 0], points[c, 1])


@njit(cache=True, inline="always")
def obtuse_edge(points, tri, marker, t):
    """The constrained half-edge of ``t`` opposite an obtuse angle, or -1. (A triangle has at
    most one obtuse angle, opposite its longest edge.)"""
    for k in range(3):
        e = 3 * t + k
        if marker[e] != 0 and obtuse_opposite(points, tri[e], tri[next_edge(e)],
                                          tri[prev_edge(e)]):
            return e
    return -1


@njit(cache=True, inline="always")
def obtuse_target(points, tri, marker, seg_apex, wedge_cos2, t):
    """The constrained half-edge of ``t`` the postprocess splits (see :func:`obtuse_edge`),
    or -1, also for a triangle inside an input angle below WEDGE_DEGREES
    (:func:`in_narrow_wedge`): splitting the wedge's segments there makes new obtuse
    triangles between them all the way along (about one vertex per width of the wedge),
    so such a triangle is left as it is."""
    e = obtuse_edge(points, tri, marker, t)
    if e >= 0 and in_narrow_wedge(points, tri, seg_apex, t, wedge_cos2):
        return -1
    return e


@njit(cache=True)
def seed_obtuse_queue(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2):
    """Queue every boundary- or interface-obtuse triangle the postprocess is to fix, in index
    order."""
    state[Field.OBTUSE_HEAD] = 0
    state[Field.OBTUSE_TAIL] = 0
    for t in range(state[Field.N_TRIANGLES]):
        if obtuse_target(points, tri, marker, seg_apex, wedge_cos2, t) >= 0:
            obtuse_queue = _push_to(obtuse_queue, state, t, tri, Field.OBTUSE_HEAD,
                                    Field.OBTUSE_TAIL, Case.NONE)
    return obtuse_queue


@njit(cache=True)
def _select_obtuse(points, tri, marker, state, obtuse_queue, seg_apex, wedge_cos2):
    """Make Field.OBTUSE_CURRENT the next triangle that still exists and is still obtuse opposite a
    constrained edge; returns it, or -1."""
    cur = state[Field.OBTUSE_CURRENT]
    if cur >= 0 and _same_triangle(tri, cur, state[Field.OBTUSE_A], state[Field.OBTUSE_B],
                                   state[Field.OBTUSE_C]):
        if obtuse_target(points, tri, marker, seg_apex, wedge_cos2, cur) >= 0:
            return cur
    state[Field.OBTUSE_CURRENT] = -1
    while state[Field.OBTUSE_HEAD] < state[Field.OBTUSE_TAIL]:
        h = state[Field.OBTUSE_HEAD]
        state[Field.OBTUSE_HEAD] = h + 1
        t = obtuse_queue[h, 0]
        if t >= state[Field.N_TRIANGLES] or not _same_triangle(tri, t, obtuse_queue[h, 1],
                                                               obtuse_queue[h, 2],
                                                               obtuse_queue[h, 3]):
            continue
        if obtuse_target(points, tri, marker, seg_apex, wedge_cos2, t) >= 0:
            state[Field.OBTUSE_CURRENT] = t
            state[Field.OBTUSE_A] = tri[3 * t]
            state[Field.OBTUSE_B] = tri[3 * t + 1]
            state[Field.OBTUSE_C] = tri[3 * t + 2]
            return t
    return -1


@njit(cache=True)
def plan_obtuse(points, tri, twin, marker, vedge, apex, t):
    """Section 5's case for an obtuse triangle ``t``: ``(case, half-edge to split, x, y,
    B, A, r)``; for an isosceles construction the points still to come go at distance r
    from B: on edge BA (A >= 0), or on every constrained edge at B (A = -1, a fan). B = -1
    when there are none.

    ::

                 A            t = (A, B, C) with the obtuse angle at C, opposite the
                / \\          constrained edge AB (its longest); BC the other
               /   \\         constrained edge, CA the interior smallest edge:
              N     \\        M halves BC, and N on BA has |BN| = |BM|, so B, N, M
             /       C        make an isosceles triangle (Figure 15). Where more
                              constrained edges meet at B, each gets its N (Figure 18).
            /     M /
           B-------
    """
    e_long = obtuse_edge(points, tri, marker, t)
    n_constrained = 0
    e_other = -1
    for k in range(3):
        e = 3 * t + k
        if marker[e] != 0:
            n_constrained += 1
            if e != e_long:
                e_other = e
    if n_constrained == 1:
        case = Case.INTERFACE if twin[e_long] >= 0 else Case.ONE_EDGE
        px, py, _ = split_point(points, tri, twin, marker, apex, e_long)
        return case, e_long, px, py, -1, -1, 0.0
    if n_constrained == 3:
        # All three edges constrained: an isosceles construction at the end of the longest
        # edge with the smaller angle (M on the shorter edge there, N on the longest); the
        # loop makes a second one at the other end if the triangle left there is obtuse.
        p = tri[e_long]
        q = tri[next_edge(e_long)]
        if _sqlen(points, tri, next_edge(e_long)) < _sqlen(points, tri, prev_edge(e_long)):
            b, a, e_m = p, q, prev_edge(e_long)
        else:
            b, a, e_m = q, p, next_edge(e_long)
        px, py, _ = split_point(points, tri, twin, marker, apex, e_m)
        r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
        return Case.THREE_EDGE, e_m, px, py, b, a, r
    smallest = _shortest_edge(points, tri, t)
    if smallest == e_other:
        px, py, _ = split_point(points, tri, twin, marker, apex, e_long)
        return Case.TWO_EDGE, e_long, px, py, -1, -1, 0.0
    # The isosceles construction: B is the vertex the two constrained edges share, M halves
    # BC and N on BA has |BN| = |BM| (Figure 15). Where interfaces converge on B, so that
    # several of B's triangles have both their edges at B constrained, M halves the
    # shortest constrained edge at B and every constrained edge at B gets its N_j at the
    # same distance: the isosceles fan of Figure 18.
    if tri[next_edge(e_other)] == tri[e_long]:
        b = tri[e_long]
        a = tri[next_edge(e_long)]
    else:
        b = tri[next_edge(e_long)]
        a = tri[e_long]
    e_m = e_other
    case = Case.ISOSCELES
    shortest_at_b, n_two_edge = _fan_census(points, tri, twin, marker, vedge, b)
    if n_two_edge >= 2 and shortest_at_b >= 0:
        e_m = shortest_at_b
        case = Case.CONVERGENT
        a = -1
    px, py, _ = split_point(points, tri, twin, marker, apex, e_m)
    r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
    return case, e_m, px, py, b, a, r


@njit(cache=True, inline="always")
def _fan_start(twin, vedge, b):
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
    e = _fan_start(twin, vedge, v)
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


@njit(cache=True)
def _fan_census(points, tri, twin, marker, vedge, b):
    """At vertex ``b``: its shortest constrained edge (a half-edge, or -1) and the number of
    its triangles whose two edges at ``b`` are both constrained."""
    best = -1
    best_len = np.inf
    n_two_edge = 0
    e = _fan_start(twin, vedge, b)
    start = e
    while True:
        if marker[e] != 0 and marker[prev_edge(e)] != 0:
            n_two_edge += 1
        for h in (e, prev_edge(e)):
            if marker[h] != 0 and (h == e or twin[prev_edge(e)] < 0):
                length = _sqlen(points, tri, h)
                if length < best_len:
                    best = h
                    best_len = length
        g = twin[prev_edge(e)]
        if g < 0 or g == start:
            return best, n_two_edge
        e = g


@njit(cache=True)
def _next_fan_split(points, tri, twin, marker, vedge, b, r):
    """A constrained edge at ``b`` whose first piece is longer than ``r`` (it still needs its
    point N at distance r): ``(half-edge, its far vertex)``, or (-1, -1)."""
    e = _fan_start(twin, vedge, b)
    start = e
    while True:
        for h in (e, prev_edge(e)):
            if marker[h] == 0 or not (h == e or twin[prev_edge(e)] < 0):
                continue
            x = tri[next_edge(h)] if h == e else tri[h]
            if _sqlen(points, tri, h) > (r * (1.0 + 1e-9)) ** 2:
                return h, x
        g = twin[prev_edge(e)]
        if g < 0 or g == start:
            return -1, -1
        e = g


# nogil: the loop touches no Python object (the exact fallbacks take the GIL for their
# call), so other threads (the app's GUI) run while it does.
@njit(cache=True, nogil=True)
def advance(points, tri, twin, marker, region, vedge, vmarker, state, state_float, queue,
            obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only, event,
            event_point, path, flips, stack):
    """The loop, :func:`advance_inline`, compiled on its own: the batch runs' entry. Returns
    the status as a plain int (a Status value)."""
    status, queue, obtuse_queue, path, flips, stack = advance_inline(
        points, tri, twin, marker, region, vedge, vmarker, state, state_float, queue,
        obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only, event,
        event_point, path, flips, stack)
    return status.value, queue, obtuse_queue, path, flips, stack


# Also inlined into the stepping call (meshcore.packed), where the inner call and its
# returned tuple cost a tenth of a step.
@njit(cache=True, inline="always")
def advance_inline(points, tri, twin, marker, region, vedge, vmarker, state, state_float, queue,
                   obtuse_queue, params, component_area, apex, seg_apex, budget, peek_only,
                   event, event_point, path, flips, stack):
    """Run up to ``budget`` insertions: the Lepp stage, then (with Param.NONOBTUSE) the obtuse
    postprocess, whose insertions may hand new work back to the Lepp stage, which always
    goes first. Returns ``(status, queue, obtuse_queue, path, flips, stack)``: a Status, and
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
    while True:
        phase = Phase.LEPP
        pending = False
        case = Case.NONE
        pend_b = -1
        pend_a = -1
        pend_r = 0.0
        if state[Field.PENDING_B] >= 0:
            # The points N of an isosceles construction, one per constrained edge at B.
            b = state[Field.PENDING_B]
            r = state_float[FloatField.PENDING_R]
            if state[Field.PENDING_A] >= 0:
                x = state[Field.PENDING_A]
                e = find_edge(tri, twin, vedge, b, x)
                if e < 0:
                    e = find_edge(tri, twin, vedge, x, b)
                if e >= 0 and (marker[e] == 0 or _sqlen(points, tri, e) <= (r * (1 + 1e-9)) ** 2):
                    e = -1
                if e < 0:
                    state[Field.PENDING_B] = -1
                    state[Field.PENDING_A] = -1
                    continue
            else:
                e, x = _next_fan_split(points, tri, twin, marker, vedge, b, r)
            if e < 0:
                state[Field.PENDING_B] = -1
                continue
            length = np.sqrt(_sqlen(points, tri, e))
            px = points[b, 0] + r / length * (points[x, 0] - points[b, 0])
            py = points[b, 1] + r / length * (points[x, 1] - points[b, 1])
            phase = Phase.OBTUSE
            pending = True
            case = state[Field.PENDING_CASE]
            t = e // 3
            where = Where.BOUNDARY
            n_path = 1
            path[0] = t
            terminal = e
        elif _select(tri, state, queue):
            case = state[Field.CURRENT_CASE]
        elif params[Param.NONOBTUSE] <= 0.0:
            return Status.DONE, queue, obtuse_queue, path, flips, stack
        elif state[Field.PHASE] == Phase.LEPP:
            state[Field.PHASE] = Phase.OBTUSE
            obtuse_queue = seed_obtuse_queue(points, tri, marker, state, obtuse_queue, seg_apex,
                                        params[Param.WEDGE_COS2])
            return Status.PHASE_CHANGE, queue, obtuse_queue, path, flips, stack
        else:
            t = _select_obtuse(points, tri, marker, state, obtuse_queue, seg_apex,
                               params[Param.WEDGE_COS2])
            if t < 0:
                return Status.DONE, queue, obtuse_queue, path, flips, stack
            phase = Phase.OBTUSE
            case, e, px, py, pend_b, pend_a, pend_r = plan_obtuse(points, tri, twin, marker, vedge,
                                                                  apex, t)
            where = Where.TERMINAL if marker[e] == 0 else Where.BOUNDARY
            n_path = 1
            path[0] = t
            terminal = e
        if state[Field.N_VERTICES] >= state[Field.MAX_POINTS]:
            return Status.POINT_LIMIT, queue, obtuse_queue, path, flips, stack
        if not _room(points, tri, state):
            return Status.NEED_ROOM, queue, obtuse_queue, path, flips, stack
        if phase == Phase.LEPP:
            t = state[Field.CURRENT]
            n_path, terminal, path = lepp_path(points, tri, twin, marker, t, path)
            e = terminal
            if params[Param.CENTROID] > 0.0 and marker[e] == 0 and twin[e] >= 0:
                # Lepp-centroid: the centroid of the terminal quadrilateral.
                a = tri[e]
                b = tri[next_edge(e)]
                c = tri[prev_edge(e)]
                d = tri[prev_edge(twin[e])]
                px = 0.25 * (points[a, 0] + points[b, 0] + points[c, 0] + points[d, 0])
                py = 0.25 * (points[a, 1] + points[b, 1] + points[c, 1] + points[d, 1])
                where = Where.CENTROID
            else:
                px, py, where = split_point(points, tri, twin, marker, apex, e)
            enc = encroached_edge(points, tri, twin, marker, terminal, px, py)
            if enc >= 0:
                e = enc
                px, py, where = split_point(points, tri, twin, marker, apex, e)
                if where == Where.TERMINAL:
                    where = Where.BOUNDARY
        near = _unsafe_point(points, tri, twin, marker, e, px, py, params[Param.MIN_EDGE2],
                             where == Where.CENTROID)
        if near >= 0:
            # The point would make an edge shorter than the snapping distance (or than
            # rounding can resolve), or a triangle that rounding folds: features that close
            # cannot be refined apart, so the target is left as it is, and counted.
            if state[Field.REFUSED] == 0:
                state_float[FloatField.REFUSED_X] = px
                state_float[FloatField.REFUSED_Y] = py
                state[Field.REFUSED_VERTEX] = near
            state[Field.REFUSED] += 1
            if pending:
                state[Field.PENDING_B] = -1
                state[Field.PENDING_A] = -1
            elif phase == Phase.LEPP:
                state[Field.CURRENT] = -1
            else:
                state[Field.OBTUSE_CURRENT] = -1
            continue
        event[EventField.PHASE] = phase
        event[EventField.CASE] = case
        event[EventField.TARGET] = t
        for k in range(3):
            event[EventField.TARGET_V + k] = tri[3 * t + k]
        event[EventField.TERMINAL_V] = tri[terminal]
        event[EventField.TERMINAL_V + 1] = tri[next_edge(terminal)]
        event[EventField.SPLIT_V] = tri[e]
        event[EventField.SPLIT_V + 1] = tri[next_edge(e)]
        event_point[0] = px
        event_point[1] = py
        event[EventField.TERMINAL] = terminal
        event[EventField.SPLIT] = e
        event[EventField.WHERE] = where
        event[EventField.PATH_LEN] = n_path
        event[EventField.FLIPS] = 0
        event[EventField.VERTEX] = state[Field.N_VERTICES]
        event[EventField.NEW_T0] = state[Field.N_TRIANGLES]
        event[EventField.NEW_COUNT] = 0
        if peek_only:
            return Status.PEEKED, queue, obtuse_queue, path, flips, stack
        v = state[Field.N_VERTICES]
        points[v, 0] = px
        points[v, 1] = py
        n_t = state[Field.N_TRIANGLES]
        inside = -1
        if where == Where.CENTROID:
            a = tri[e]
            b = tri[next_edge(e)]
            side = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
            if side != 0.0:
                inside = e // 3 if side > 0.0 else twin[e] // 3
        if inside >= 0:
            vmarker[v] = 0
            seg_apex[v] = -1
            event[EventField.SPLIT_T0] = inside
            event[EventField.SPLIT_T1] = -1
            n_t_new = insert_in_triangle(tri, twin, marker, vedge, inside, v, n_t, stack)
            sp = 3
            region[n_t] = region[inside]
            region[n_t + 1] = region[inside]
        else:
            n_t_new, sp = _split_for_lepp(
                tri, twin, marker, vedge, region, vmarker, seg_apex, e, v, n_t, stack, event)
        state[Field.N_VERTICES] = v + 1
        state[Field.N_TRIANGLES] = n_t_new
        n_flips, stack, flips, _ = legalize(points, tri, twin, marker, vedge, stack, sp, flips, 0)
        event[EventField.FLIPS] = n_flips
        event[EventField.NEW_COUNT] = n_t_new - n_t
        state[Field.STEPS] += 1
        state[Field.COUNTS + case] += 1
        if case == Case.ISOSCELES or case == Case.CONVERGENT or case == Case.THREE_EDGE:
            state[Field.PENDING_B] = pend_b
            state[Field.PENDING_A] = pend_a
            state_float[FloatField.PENDING_R] = pend_r
            state[Field.PENDING_CASE] = (Case.CONVERGENT_N if case == Case.CONVERGENT
                                         else Case.ISOSCELES_N)
        elif case == Case.ISOSCELES_N:
            # The one N on edge BA is in: its construction is done. (Marked here, once
            # inserted, not when planned: a peek plans too.)
            state[Field.PENDING_B] = -1
            state[Field.PENDING_A] = -1
        # Queue what the insertion touched. Every flip after an insertion replaces two
        # triangles by two that have the new vertex as a corner, so the triangles the step
        # made or changed are exactly the star of v: each is checked once.
        # A point inside a triangle has a closed star; one on an edge may sit on the boundary.
        e = vedge[v] if inside >= 0 else _fan_start(twin, vedge, v)
        start = e
        while True:
            # Growth is done here, on its rare path, so that the common one passes the
            # queues without reference counting.
            if state[Field.TAIL] == queue.shape[0]:
                queue = _grown_queue(queue, state, Field.HEAD, Field.TAIL)
            if state[Field.OBTUSE_TAIL] == obtuse_queue.shape[0]:
                obtuse_queue = _grown_queue(obtuse_queue, state, Field.OBTUSE_HEAD,
                                            Field.OBTUSE_TAIL)
            _check_and_push(points, tri, marker, region, state, queue, obtuse_queue, params,
                            component_area, seg_apex, e // 3)
            g = twin[prev_edge(e)]
            if g < 0 or g == start:
                break
            e = g
        budget -= 1
        if budget <= 0:
            return Status.BUDGET_SPENT, queue, obtuse_queue, path, flips, stack


@njit(cache=True, inline="always")
def write_record(state, event, event_point, path, flips, record):
    """Write the record of the step (or peek) just made into ``record`` (see ``REC_*``);
    returns False, having written only the step count, when it needs more room than that."""
    record[REC_STEPS] = state[Field.STEPS]
    n_path = event[EventField.PATH_LEN]
    n_flips = 2 * event[EventField.FLIPS]
    if REC_PATH + n_path + n_flips > record.shape[0]:
        return False
    # Element by element: slice assignments would cost more than the step.
    for k in range(EVENT_FIELD_COUNT):
        record[REC_EV + k] = event[k]
    point = record[REC_POINT: REC_PATH].view(np.float64)
    point[0] = event_point[0]
    point[1] = event_point[1]
    for k in range(n_path):
        record[REC_PATH + k] = path[k]
    for k in range(n_flips):
        record[REC_PATH + n_path + k] = flips[k]
    return True


@njit(cache=True, inline="always")
def _split_for_lepp(tri, twin, marker, vedge, region, vmarker, seg_apex, e, v, n_t, stack, event):
    """Put the new vertex v on edge e; returns (n_triangles, n_stack)."""
    vmarker[v] = marker[e]
    seg_apex[v] = -1
    if marker[e] != 0:
        # A point on a segment from a narrow apex belongs to that apex (an apex vertex
        # belongs to itself).
        # A point on the edge closing a narrow wedge (between two far ends of the apex's
        # segments) is marked as such an end.
        a = tri[e]
        b = tri[next_edge(e)]
        if seg_apex[a] >= 0:
            seg_apex[v] = seg_apex[a]
        elif seg_apex[b] >= 0:
            seg_apex[v] = seg_apex[b]
        elif seg_apex[a] <= -2 and seg_apex[a] == seg_apex[b]:
            seg_apex[v] = seg_apex[a]
    split_t0 = e // 3
    split_t1 = twin[e] // 3 if twin[e] >= 0 else -1
    event[EventField.SPLIT_T0] = split_t0
    event[EventField.SPLIT_T1] = split_t1
    n_t_new, sp = split_edge(tri, twin, marker, vedge, e, v, n_t, stack)
    region[n_t] = region[split_t0]
    if split_t1 >= 0:
        region[n_t + 1] = region[split_t1]
    return n_t_new, sp


@njit(cache=True, inline="always")
def _check_and_push(points, tri, marker, region, state, queue, obtuse_queue, params, component_area,
                    seg_apex, t):
    """Queue triangle ``t`` where it needs work; both queues must have room for one more."""
    case = needs_work(points, tri, marker, region, t, params, component_area, seg_apex)
    if case != Case.NONE:
        _append(queue, state, t, tri, Field.TAIL, case)
    if state[Field.PHASE] == Phase.OBTUSE and obtuse_target(points, tri, marker, seg_apex,
                                           params[Param.WEDGE_COS2], t) >= 0:
        _append(obtuse_queue, state, t, tri, Field.OBTUSE_TAIL, Case.NONE)


@njit(cache=True)
def small_angle_apexes(points, tri, twin, marker, n_vertices, vedge, shell_degrees, cos2_narrow):
    """APEX_* kind per vertex: where two consecutive constrained edges bound a wedge of the
    domain narrower than ``shell_degrees`` (Apex.SHELL), or narrower than the threshold whose
    cos^2 is ``cos2_narrow`` (Apex.NARROW)."""
    apex = np.zeros(points.shape[0], np.int8)
    shell_limit = np.radians(shell_degrees)
    narrow_limit = np.arccos(np.sqrt(cos2_narrow))
    for v in range(n_vertices):
        e = vedge[v]
        if e < 0:
            continue
        # Rotate clockwise to the boundary half-edge, if v is on the boundary.
        e0 = e
        while True:
            g = twin[e]
            if g < 0:
                break
            e = next_edge(g)
            if e == e0:
                break
        # Then to a constrained half-edge, where a wedge begins.
        e0 = e
        while marker[e] == 0:
            g = twin[prev_edge(e)]
            if g < 0 or g == e0:
                break
            e = g
        if marker[e] == 0:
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
            if marker[prev_edge(e)] != 0:
                if wedge < narrow_limit:
                    apex[v] = Apex.NARROW
                elif wedge < shell_limit and apex[v] == Apex.NONE:
                    apex[v] = Apex.SHELL
                wedge = 0.0
            g = twin[prev_edge(e)]
            if g < 0 or g == start:
                break
            e = g
    return apex
