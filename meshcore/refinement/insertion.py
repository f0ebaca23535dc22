"""Putting a planned point into the mesh: the safety checks first, then the insertion.

A point that would make an edge shorter than the snapping distance, or a triangle that
rounding folds, is refused (:func:`refuse_unsafe`): features that close cannot be refined
apart, so the target is left as it is, and counted. Otherwise :func:`insert_planned` puts it
on its edge (splitting the edge and the one or two triangles beside it) or, for a centroid,
inside its triangle, and restores the constrained Delaunay property with flips.
"""

from __future__ import annotations

import numpy as np

from .._compile import njit
from ..kernels import FLIPS_DONE, insert_in_triangle, lawson_flips_inline, legalize, split_edge
from ..predicates import incircle, orient2d
from ..topology import next_edge, prev_edge
from .state import Case, EventField, Field, FloatField, Param, Phase, Where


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


# What near_beyond's search holds at most: triangles to visit, and triangles seen.
BEYOND_STACK = 64
BEYOND_SEEN = 256
# The room it needs in its scratch array.
BEYOND_SCRATCH = BEYOND_STACK + BEYOND_SEEN


# Compiled without numba's runtime, on a scratch array its caller passes: the refinement
# loop's core, which calls it, cannot allocate (meshcore.refinement.loop).
@njit(cache=True, _nrt=False)
def near_beyond(points, tri, twin, marker, t0, t1, px, py, min2, scratch):
    """A vertex nearer (px, py) than sqrt(min2) beyond the triangles t0 and t1 (-1: none)
    that the point could be joined to: the segment to it crosses only free edges within that
    distance of the point, so a search across such edges finds it. Rarely called: only when
    the point is that close to an outer edge of t0 or t1. ``scratch``: an int32 array of at
    least BEYOND_SCRATCH items whose contents do not matter (the loop passes its flip stack,
    idle outside an insertion's flips)."""
    stack = scratch[:BEYOND_STACK]
    seen = scratch[BEYOND_STACK:BEYOND_SCRATCH]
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
    """The exact checks of :func:`unsafe_point` for thin triangles (a, b, c) and (b, a, d)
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


# What unsafe_point returns when only the search of near_beyond can tell (which allocates,
# so its caller runs it).
SEARCH_BEYOND = -2


# Inlined into the loop's core, which numba's runtime does not run, so that the arrays it
# and its helpers bind keep no reference counts, and its call does not pass them (as a call,
# its 28 array fields were written to the stack and read back on every step).
@njit(cache=True, inline="always")
def unsafe_point(points, tri, twin, marker, e, px, py, min2, centroid):
    """Whether inserting (px, py) into the triangles at half-edge ``e`` (on the edge, or, for
    a ``centroid``, inside the triangle on its side of it) would make an edge shorter than
    sqrt(min2), or a triangle that rounding folds (a point computed in floating point lies
    off a thin triangle's edge by more than its width), or, split onto the edge off its
    line, a new edge that is not locally Delaunay. Returns a vertex it comes too near (or a
    corner of the triangle it would spoil), -1 when the insertion is safe, or SEARCH_BEYOND
    when the point is so near an outer edge of the two triangles that :func:`near_beyond`
    must look for a vertex beyond them."""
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
                return SEARCH_BEYOND
    return -1


@njit(cache=True, inline="always")
def near_vertex(work, e, px, py, centroid):
    """:func:`unsafe_point` for (px, py) at half-edge ``e``, with :func:`near_beyond`'s search
    where it asks for one: a vertex the point comes too near (or a corner it would spoil),
    or -1 when the insertion is safe. ``work``: a :data:`~meshcore.refinement.state.Work`,
    its flip stack at least BEYOND_SCRATCH long (the search's scratch)."""
    near = unsafe_point(work.points, work.tri, work.twin, work.marker, e, px, py,
                        work.params[Param.MIN_EDGE2], centroid)
    if near == SEARCH_BEYOND:
        f = work.twin[e]
        near = near_beyond(work.points, work.tri, work.twin, work.marker, e // 3,
                           f // 3 if f >= 0 else -1, px, py, work.params[Param.MIN_EDGE2],
                           work.stack)
    return near


@njit(cache=True, inline="always")
def refuse_unsafe(work):
    """Whether the planned point is refused (see :func:`unsafe_point`): then its target is
    left as it is (the pending construction it belongs to ends), and counted, the first
    such point and the vertex it came near kept (Field.REFUSED, FloatField.REFUSED_X).
    ``work``: a :data:`~meshcore.refinement.state.Work`."""
    e = work.event[EventField.SPLIT]
    px = work.event_point[0]
    py = work.event_point[1]
    near = near_vertex(work, e, px, py, work.event[EventField.WHERE] == Where.CENTROID
                       or work.event[EventField.WHERE] == Where.OFFCENTRE)
    if near < 0:
        return False
    # The point would make an edge shorter than the snapping distance (or than rounding can
    # resolve), or a triangle that rounding folds: features that close cannot be refined
    # apart, so the target is left as it is, and counted.
    state = work.state
    if state[Field.REFUSED] == 0:
        work.state_float[FloatField.REFUSED_X] = px
        work.state_float[FloatField.REFUSED_Y] = py
        state[Field.REFUSED_VERTEX] = near
    state[Field.REFUSED] += 1
    case = work.event[EventField.CASE]
    if case == Case.ISOSCELES_N or case == Case.CONVERGENT_N:
        state[Field.PENDING_B] = -1
        state[Field.PENDING_A] = -1
    elif work.event[EventField.PHASE] == Phase.LEPP:
        state[Field.CURRENT] = -1
    else:
        state[Field.OBTUSE_CURRENT] = -1
    return True


@njit(cache=True, inline="always")
def insert_planned(work):
    """Insert the point planned in the event as vertex Field.N_VERTICES, then flip until the
    triangulation is constrained Delaunay again; the event gets the split triangles, the
    flips and the new triangles. Returns ``(v, inside, status, n_flips, sp, n_logged)``: the
    new vertex, the triangle it went inside (-1: on an edge), and the flips' (see
    :func:`~meshcore.kernels.lawson_flips`): with FLIPS_NEED_ROOM (rare: the flip stack or
    list is full) :func:`finish_flips` goes on from there. Allocates nothing, so that the
    loop's core, compiled without numba's runtime, runs it. ``work``: a
    :data:`~meshcore.refinement.state.Work`."""
    v = work.state[Field.N_VERTICES]
    n_t_new, inside, status, n_flips, sp, n_logged = _insert_point(
        work.points, work.tri, work.twin, work.marker, work.component, work.vedge,
        work.vertex_marker, work.seg_apex, work.params, work.event, work.event_point,
        work.stack, work.flips, v, work.state[Field.N_TRIANGLES])
    work.state[Field.N_VERTICES] = v + 1
    work.state[Field.N_TRIANGLES] = n_t_new
    if status == FLIPS_DONE:
        _log_insertion(work, n_flips)
    return v, inside, status, n_flips, sp, n_logged


@njit(cache=True, inline="always")
def finish_flips(work, n_flips, sp, n_logged):
    """The flips of an insertion whose stack or flip list was full (:func:`insert_planned`
    returned FLIPS_NEED_ROOM with these counts): legalize grows them (the work's stack and
    flips may be replaced by longer ones) and goes on. ``work``: a
    :data:`~meshcore.refinement.state.Work` record."""
    n, work.stack, work.flips, _ = legalize(work.points, work.tri, work.twin, work.marker,
                                            work.vedge, work.stack, sp, work.flips, n_logged)
    _log_insertion(work, n_flips + n)


@njit(cache=True, inline="always")
def _log_insertion(work, n_flips):
    """The event's count of flips and of new triangles (those from the slot the plan noted,
    EventField.NEW_T0, to the triangle count now)."""
    work.event[EventField.FLIPS] = n_flips
    work.event[EventField.NEW_COUNT] = work.state[Field.N_TRIANGLES] - work.event[EventField.NEW_T0]


@njit(cache=True, inline="always")
def _insert_point(points, tri, twin, marker, component, vedge, vertex_marker, seg_apex,
                  params, event, event_point, stack, flips, v, n_t):
    """:func:`insert_planned` on the arrays, with ``n_t`` triangles so far: the event's point
    as vertex ``v``, on its edge or, for a centroid, inside its triangle, then the flips
    (:func:`~meshcore.kernels.lawson_flips`, logged in ``flips``). Returns ``(n_triangles,
    inside, status, n_flips, sp, n_logged)``, the last four the flips', to go on with
    longer arrays when the status asks for room. Allocates nothing: inlined into the loop's
    core, which numba's runtime does not run, its arrays keep no reference counts there
    and are not passed through a call (13 arrays, 91 fields written to the stack and read
    back on every step when it was one)."""
    e = event[EventField.SPLIT]
    px = event_point[0]
    py = event_point[1]
    points[v, 0] = px
    points[v, 1] = py
    inside = -1
    if event[EventField.WHERE] == Where.CENTROID or event[EventField.WHERE] == Where.OFFCENTRE:
        a = tri[e]
        b = tri[next_edge(e)]
        side = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
        if side != 0.0:
            inside = e // 3 if side > 0.0 else twin[e] // 3
    if inside >= 0:
        vertex_marker[v] = 0
        seg_apex[v] = -1
        event[EventField.SPLIT_T0] = inside
        event[EventField.SPLIT_T1] = -1
        n_t_new = insert_in_triangle(tri, twin, marker, vedge, inside, v, n_t, stack)
        sp = 3
        component[n_t] = component[inside]
        component[n_t + 1] = component[inside]
    else:
        n_t_new, sp = _split_for_lepp(points, tri, twin, marker, component, vedge,
                                      vertex_marker, seg_apex, params, event, e, v, n_t, stack)
    status, n_flips, sp, n_logged = lawson_flips_inline(points, tri, twin, marker, vedge,
                                                        stack, sp, flips, 0, False)
    return n_t_new, inside, status, n_flips, sp, n_logged


@njit(cache=True)
def _wedge_sweep(points, tri, twin, marker, h, ccw):
    """The angle at the origin v of half-edge ``h`` swept from h's triangle on, counterclockwise
    (``ccw``) or clockwise around v, until a constrained edge closes the wedge (inf where the
    sweep leaves the mesh first)."""
    v = tri[h]
    swept = 0.0
    start = h
    while True:
        x = tri[next_edge(h)]
        y = tri[prev_edge(h)]
        ux = points[x, 0] - points[v, 0]
        uy = points[x, 1] - points[v, 1]
        wx = points[y, 0] - points[v, 0]
        wy = points[y, 1] - points[v, 1]
        swept += np.arctan2(ux * wy - uy * wx, ux * wx + uy * wy)
        # The edge the sweep crosses next: v -> y counterclockwise, v -> x clockwise.
        crossed = prev_edge(h) if ccw else h
        if marker[crossed] != 0:
            return swept
        g = twin[crossed]
        if g < 0:
            return np.inf
        h = g if ccw else next_edge(g)
        if h == start:
            return np.inf


@njit(cache=True)
def _narrowest_wedges(points, tri, twin, marker, e):
    """The narrower of the two wedges that constrained half-edge ``e`` (a -> b) bounds at a,
    and the same at b (inf for a side outside the mesh)."""
    # Triangle (a, b, c) lies counterclockwise from a -> b at a, clockwise from b -> a at b.
    at_a = _wedge_sweep(points, tri, twin, marker, e, True)
    at_b = _wedge_sweep(points, tri, twin, marker, next_edge(e), False)
    g = twin[e]
    if g >= 0:
        at_a = min(at_a, _wedge_sweep(points, tri, twin, marker, next_edge(g), False))
        at_b = min(at_b, _wedge_sweep(points, tri, twin, marker, g, True))
    return at_a, at_b


@njit(cache=True)
def _wedge_along(points, tri, twin, marker, vedge, c, x, y):
    """The narrower of the two wedges at vertex ``c`` bounded by its constrained edge that
    points toward (x, y) (inf if there is none)."""
    e0 = vedge[c]
    if e0 < 0:
        return np.inf
    dx = x - points[c, 0]
    dy = y - points[c, 1]
    best_cos = -2.0
    wedge = np.inf
    # Each triangle around c once: clockwise from vedge[c], then, if the mesh ends on
    # that side, counterclockwise. In each, the edges c -> next and previous -> c.
    for ccw in (False, True):
        h = e0
        while True:
            if not (ccw and h == e0):
                for k in range(2):
                    g = h if k == 0 else prev_edge(h)
                    if marker[g] == 0:
                        continue
                    far = tri[next_edge(h)] if k == 0 else tri[prev_edge(h)]
                    ux = points[far, 0] - points[c, 0]
                    uy = points[far, 1] - points[c, 1]
                    cos = (ux * dx + uy * dy) / (np.hypot(ux, uy) * np.hypot(dx, dy))
                    if cos > best_cos:
                        best_cos = cos
                        at_origin, at_dest = _narrowest_wedges(points, tri, twin, marker, g)
                        wedge = at_origin if k == 0 else at_dest
            if ccw:
                g = twin[prev_edge(h)]
                if g < 0 or g == e0:
                    break
                h = g
            else:
                g = twin[h]
                if g < 0:
                    break
                h = next_edge(g)
                if h == e0:
                    return wedge
    return wedge


@njit(cache=True)
def segment_owner(points, tri, twin, marker, vedge, seg_apex, params, e, px, py):
    """The narrow apex a point (px, py) inserted on constrained half-edge ``e`` (a -> b)
    belongs to, or the far-end mark (-2 - A) for the edge closing a wedge of apex A, or -1.

    The candidates are the apexes the ends belong to (an apex vertex to itself, a vertex
    inside a segment from an apex to that apex) at which the segment bounds a wedge
    narrower than ``narrow`` (radians). An apex is marked per vertex, so a segment often
    joins two. If the wedge at one of them is below ``very_narrow`` (WEDGE_DEGREES), the
    narrowest wins: such a wedge is thin all along the segment, and its far end is, as
    often as not, the apex of some other, wider angle; taking whichever end the half-edge
    started from split the wedge's vertices between two owners, so that no triangle
    inside it was recognised (the crawls of tests/core/test_runaway.py). Otherwise the
    nearest wins, each apex owning its end of the segment. Ends whose segment bounds no
    such wedge are taken as before: the first end with an apex.

    ``narrow`` is the angle below which an input angle's apex is Apex.NARROW (see
    small_angle_apexes: the threshold, or Param.WEDGE_COS2's angle without one), and
    ``very_narrow`` Param.WEDGE_COS2's."""
    a = tri[e]
    b = tri[next_edge(e)]
    if seg_apex[a] < 0 and seg_apex[b] < 0:
        if seg_apex[a] <= -2 and seg_apex[a] == seg_apex[b]:
            return seg_apex[a]
        return -1
    cos2_narrow = (params[Param.COS2] if params[Param.COS2] < 1.0
                   else params[Param.WEDGE_COS2])
    narrow = np.arccos(np.sqrt(cos2_narrow))
    very_narrow = np.arccos(np.sqrt(params[Param.WEDGE_COS2]))
    best = -1
    best_d2 = np.inf
    best_wedge = np.inf
    for k in range(2):
        c = seg_apex[a] if k == 0 else seg_apex[b]
        if c < 0 or c == best:
            continue
        wedge = _wedge_along(points, tri, twin, marker, vedge, c, px, py)
        if wedge >= narrow:
            continue
        d2 = (points[c, 0] - px) ** 2 + (points[c, 1] - py) ** 2
        if min(wedge, best_wedge) < very_narrow:
            better = wedge < best_wedge
        else:
            better = d2 < best_d2
        if better:
            best = c
            best_d2 = d2
            best_wedge = wedge
    if best >= 0:
        return best
    if seg_apex[a] >= 0:
        return seg_apex[a]
    if seg_apex[b] >= 0:
        return seg_apex[b]
    if seg_apex[a] <= -2 and seg_apex[a] == seg_apex[b]:
        # The edge closing a narrow wedge, between two far ends of the apex's segments.
        return seg_apex[a]
    return -1


@njit(cache=True, inline="always")
def _split_for_lepp(points, tri, twin, marker, component, vedge, vertex_marker, seg_apex,
                    params, event, e, v, n_t, stack):
    """Put the new vertex v on edge e; returns (n_triangles, n_stack). A vertex on a
    constrained edge takes its narrow apex, if any (:func:`segment_owner`)."""
    vertex_marker[v] = marker[e]
    seg_apex[v] = -1
    if marker[e] != 0:
        seg_apex[v] = segment_owner(points, tri, twin, marker, vedge, seg_apex, params, e,
                                    points[v, 0], points[v, 1])
    split_t0 = e // 3
    split_t1 = twin[e] // 3 if twin[e] >= 0 else -1
    event[EventField.SPLIT_T0] = split_t0
    event[EventField.SPLIT_T1] = split_t1
    n_t_new, sp = split_edge(tri, twin, marker, vedge, e, v, n_t, stack)
    component[n_t] = component[split_t0]
    if split_t1 >= 0:
        component[n_t + 1] = component[split_t1]
    return n_t_new, sp
