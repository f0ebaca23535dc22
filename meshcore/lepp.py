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

from .jit import interpreted, njit
from .kernels import find_edge, grown_to, insert_in_triangle, legalize, split_edge
from .predicates import incircle, orient2d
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
ST_PHASE = 12      # 0 while only the Lepp stage has run; 1 once the obtuse postprocess began
ST_OHEAD = 13      # obtuse work queue: first live entry
ST_OTAIL = 14      # obtuse work queue: one past the last entry
ST_OCUR = 15       # current obtuse target, or -1; its vertices in ST_OCA..ST_OCC
ST_OCA = 28
ST_OCB = 29
ST_OCC = 30
ST_COUNT0 = 16     # insertions per case: ST_COUNT0 + case
ST_PEND_B = 40     # an isosceles construction under way at vertex B (-1: none): its points
ST_PEND_R = 41     # N go on B's constrained edges at distance r (float64 bits) from B
ST_PEND_CASE = 42  # the case of those points (CASE_ISOSCELES_N or CASE_CONVERGENT_N)
ST_PEND_A = 43     # for CASE_ISOSCELES_N: the far end of the one edge that gets N
ST_REFUSED = 44    # targets left as they are: their point would come too near a vertex
ST_REFUSED_X = 45  # the first such point (float64 bits)
ST_REFUSED_Y = 46
ST_REFUSED_V = 47  # and the vertex it would come too near
ST_LEN = 48

# Columns of a work-queue row: triangle, its three vertices (to tell it still exists), case.
QUEUE_WIDTH = 5

# Why a target needs work / what kind of point went in.
CASE_NONE = 0
CASE_BAD_ANGLE = 1
CASE_TOO_LARGE = 2
CASE_ONE_EDGE = 3       # obtuse opposite the only constrained edge (Theorem 6)
CASE_TWO_EDGE = 4       # two constrained edges, the smallest and the longest: split the longest
CASE_ISOSCELES = 5      # two constrained edges, interior smallest edge: M (Figure 14)
CASE_ISOSCELES_N = 6    # ... and then N, at |BN| = |BM|
CASE_THREE_EDGE = 7     # all three edges constrained: an isosceles construction's M
CASE_INTERFACE = 8      # obtuse opposite an interface edge: one midpoint fixes both sides
CASE_CONVERGENT = 9     # like CASE_ISOSCELES at a vertex where 3+ constrained edges meet
CASE_CONVERGENT_N = 10  # ... and its points N_j, one on each edge (Figure 18)
CASE_NAMES = ("none", "bad-angle", "too-large", "1-edge", "2-edge", "2-edge-isosceles",
              "2-edge-isosceles-N", "3-edge", "interface", "convergent", "convergent-N")
PHASE_NAMES = ("lepp", "obtuse")

# Where the point goes (event field EV_WHERE).
WHERE_TERMINAL = 0     # midpoint of the terminal edge
WHERE_BOUNDARY = 1     # midpoint of a constrained edge of t* (Figure 9's boundary rule)
WHERE_SHELL = 2        # a constrained edge at a small input angle, split on a concentric shell
WHERE_CENTROID = 3     # the centroid of the terminal quadrilateral (Lepp-centroid)
WHERE_NAMES = ("terminal-edge", "boundary-edge", "concentric-shell", "centroid")

# Kinds of vertex in the apex array: where constrained edges meet at a small angle.
APEX_NONE = 0
APEX_SHELL = 1      # an input angle below 60 degrees: its segments split on concentric shells
APEX_NARROW = 2     # below the threshold too: triangles spanning it are left alone

# Status returned by advance().
DONE = 0
BUDGET_SPENT = 1
NEED_ROOM = 2
POINT_LIMIT = 3
PEEKED = 4
PHASE_CHANGE = 5    # the Lepp stage is done; the obtuse postprocess starts with the next call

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
EV_SPLIT_T0 = 10    # the triangles on either side of the split edge (-1: none)
EV_SPLIT_T1 = 11
EV_TARGET_V = 12    # 12..14: the target's vertices, before the step
EV_TERMINAL_V = 15  # 15, 16: the terminal edge's vertices
EV_SPLIT_V = 17     # 17, 18: the split edge's vertices
EV_PHASE = 19
EV_LEN = 20

# The record of a step or a peek (int64, see write_record): the step count after it,
# the event (EV_*), the point (float64 bits), the Lepp path and the flips.
REC_STEPS = 0      # insertions so far
REC_EV = 1         # EV_LEN fields
REC_POINT = REC_EV + EV_LEN   # x, y
REC_PATH = REC_POINT + 2      # the path (EV_PATH_LEN triangles), then 2 triangles per flip

# Float parameters.
PAR_COS2 = 0        # cos^2 of the angle threshold
PAR_MAX_AREA = 1    # global area limit (inf: none)
PAR_CENTROID = 2    # > 0: insert the terminal quadrilateral's centroid (Lepp-centroid)
PAR_NONOBTUSE = 3   # > 0: after the Lepp stage, remove obtuse angles opposite constrained edges
PAR_MIN_EDGE2 = 4   # squared shortest edge an insertion may make (the snapping distance)
PAR_WEDGE_COS2 = 5  # cos^2 of WEDGE_DEGREES (or of the threshold, if smaller): see in_narrow_wedge
PAR_LEN = 6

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
    (PAR_WEDGE_COS2: WEDGE_DEGREES): the triangle is inside a very narrow input angle,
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
def _spans_narrow_angle(points, tri, mk, shortest, seg_apex, wedge_cos2):
    """Whether the shortest edge (half-edge ``shortest``) of a triangle spans a narrow input
    angle (below the threshold): Shewchuk's rule for triangles that no refinement can fix,
    since splitting them only moves the problem toward the apex. A free shortest edge spans
    it when it joins two vertices on segments of one narrow apex; a constrained one (the
    edge closing the wedge, or a piece of one of its segments) when the whole triangle is
    inside a wedge below WEDGE_DEGREES (see :func:`in_narrow_wedge`)."""
    if mk[shortest] != 0:
        return in_narrow_wedge(points, tri, seg_apex, shortest // 3, wedge_cos2)
    p = tri[shortest]
    q = tri[next_edge(shortest)]
    return seg_apex[p] >= 0 and seg_apex[p] == seg_apex[q]


@njit(cache=True, inline="always")
def needs_work(points, tri, mk, region, t, params, component_area, seg_apex):
    """CASE_BAD_ANGLE, CASE_TOO_LARGE or CASE_NONE for triangle ``t``.

    A triangle with a boundary-constrained angle below the threshold (both of its edges at
    that corner constrained: an input angle no insertion can improve) is never a target for
    its angles. Splitting it, even for another small angle, would shorten the edges at the
    input angle and start a cascade toward its apex. Nor is a triangle whose shortest edge
    spans such a narrow input angle (see :func:`_spans_narrow_angle`), free, or constrained
    inside an angle below WEDGE_DEGREES (the edge closing it: refining there made another
    such triangle beside the closing edge at every step).
    """
    cos2 = params[PAR_COS2]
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
        n_constrained = int(mk[e0] != 0) + int(mk[e0 + 1] != 0) + int(mk[e0 + 2] != 0)
        if bad and n_constrained >= 2:
            # A boundary-constrained angle below the threshold (both of its edges
            # constrained: an input angle no insertion can improve) leaves the triangle
            # alone whatever its other angles.
            for k in range(3):
                e = e0 + k
                if mk[e] == 0 or mk[prev_edge(e)] == 0:
                    continue
                p = tri[e]
                q = tri[next_edge(e)]
                r = tri[prev_edge(e)]
                if angle_below(points[p, 0], points[p, 1], points[q, 0], points[q, 1],
                               points[r, 0], points[r, 1], cos2):
                    bad = False
                    break
        if bad and not _spans_narrow_angle(points, tri, mk, shortest, seg_apex,
                                              params[PAR_WEDGE_COS2]):
            return CASE_BAD_ANGLE
    limit = min(component_area[region[t]], params[PAR_MAX_AREA])
    if limit < np.inf:
        area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        # Conservative by a hair: a triangle at the limit to rounding is split too.
        if 0.5 * area2 > limit * (1.0 - 1e-12):
            return CASE_TOO_LARGE
    return CASE_NONE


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
def lepp_path(points, tri, tw, mk, t, path):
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
        if mk[e] != 0 or tw[e] < 0:
            return n, e, path
        f = tw[e]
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
def encroached_edge(points, tri, tw, mk, terminal, px, py):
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
        h = terminal if side == 0 else tw[terminal]
        if h < 0:
            continue
        t = h // 3
        e0 = 3 * t
        if mk[e0] == 0 and mk[e0 + 1] == 0 and mk[e0 + 2] == 0:
            continue
        smallest = _shortest_edge(points, tri, t)
        for k in range(3):
            e = e0 + k
            if e == h or e == smallest or mk[e] == 0:
                continue
            length = _sqlen(points, tri, e)
            if length > best_len and _encroaches(points, tri, e, px, py):
                best = e
                best_len = length
    return best


@njit(cache=True, inline="always")
def split_point(points, tri, tw, mk, apex, e):
    """Where to split edge ``e``. Returns ``(x, y, where)``; ``where`` is WHERE_TERMINAL for
    the plain midpoint.

    - A constrained edge with one end at the apex of a small input angle is split where a
      power of two (times the unit) from the apex comes nearest the midpoint
      (WHERE_SHELL). Points on such concentric shells keep the triangles at a small input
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
    if mk[e] == 0 or (apex[a] > 0) == (apex[b] > 0):
        return mx, my, WHERE_TERMINAL
    if apex[b] > 0:
        a, b = b, a
        ax, ay, bx, by = bx, by, ax, ay
    length = np.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    shell = 2.0 ** np.round(np.log2(0.5 * length))
    if not (0.25 * length < shell < 0.75 * length):
        return mx, my, WHERE_TERMINAL
    s = shell / length
    return ax + s * (bx - ax), ay + s * (by - ay), WHERE_SHELL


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
def _near_beyond(points, tri, tw, mk, t0, t1, px, py, min2):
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
            f = tw[h]
            if f < 0 or mk[h] != 0 or _edge_dist2(points, tri, h, px, py) >= min2:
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
def _unsafe_point(points, tri, tw, mk, e, px, py, min2, centroid):
    """Whether inserting (px, py) into the triangles at half-edge ``e`` (on the edge, or, for
    a ``centroid``, inside the triangle on its side of it) would make an edge shorter than
    sqrt(min2), or a triangle that rounding folds (a point computed in floating point lies
    off a thin triangle's edge by more than its width), or, split onto the edge off its
    line, a new edge that is not locally Delaunay. Returns a vertex it comes too near (or a
    corner of the triangle it would spoil), or -1 when the insertion is safe."""
    a = tri[e]
    b = tri[next_edge(e)]
    c = tri[prev_edge(e)]
    f = tw[e]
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
            if h == e or h == f or tw[h] < 0 or mk[h] != 0:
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
                return _near_beyond(points, tri, tw, mk, t0, t1, px, py, min2)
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
def _push(queue, st, t, tri, case):
    """Append triangle ``t``, its vertices and why it needs work to the Lepp queue; returns
    the queue. While the triangle keeps those vertices, the case stays true: it depends only
    on the triangle's corners, the markers of its edges and its region, none of which change
    without the triangle being replaced."""
    return _push_to(queue, st, t, tri, ST_HEAD, ST_TAIL, case)


@njit(cache=True, inline="always")
def _push_to(queue, st, t, tri, head_slot, tail_slot, case):
    """Append triangle ``t`` (row: t, its three vertices, ``case``) to the queue whose ends
    are ``st[head_slot]``, ``st[tail_slot]``; returns the queue, grown when full."""
    if st[tail_slot] == queue.shape[0]:
        queue = _grown_queue(queue, st, head_slot, tail_slot)
    _append(queue, st, t, tri, tail_slot, case)
    return queue


@njit(cache=True)
def _grown_queue(queue, st, head_slot, tail_slot):
    """A longer copy of the queue's live part (the consumed head is dropped)."""
    head = st[head_slot]
    tail = st[tail_slot]
    live = tail - head
    longer = np.empty((max(2 * live, 64) + 64, QUEUE_WIDTH), np.int32)
    longer[:live] = queue[head:tail]
    st[head_slot] = 0
    st[tail_slot] = live
    return longer


@njit(cache=True, inline="always")
def _append(queue, st, t, tri, tail_slot, case):
    """Append a row to a queue known to have room."""
    tail = st[tail_slot]
    queue[tail, 0] = t
    queue[tail, 1] = tri[3 * t]
    queue[tail, 2] = tri[3 * t + 1]
    queue[tail, 3] = tri[3 * t + 2]
    queue[tail, 4] = case
    st[tail_slot] = tail + 1


@njit(cache=True, inline="always")
def _room(points, tri, st):
    """Whether one more insertion fits: a vertex and two triangles."""
    return st[ST_NV] + 1 <= points.shape[0] and st[ST_NT] + 2 <= tri.shape[0] // 3


@njit(cache=True)
def seed_queue(points, tri, mk, region, st, queue, params, component_area, seg_apex):
    """Queue every triangle that needs work, in index order. Returns the queue."""
    st[ST_HEAD] = 0
    st[ST_TAIL] = 0
    for t in range(st[ST_NT]):
        case = needs_work(points, tri, mk, region, t, params, component_area, seg_apex)
        if case != CASE_NONE:
            queue = _push(queue, st, t, tri, case)
    return queue


@njit(cache=True, inline="always")
def _select(tri, st, queue):
    """Make ST_CUR the next target that needs work (every queued triangle does while it
    exists, see _push); returns False when there is none."""
    cur = st[ST_CUR]
    if cur >= 0 and _same_triangle(tri, cur, st[ST_CA], st[ST_CB], st[ST_CC]):
        # Unchanged, so it still needs work, for the same reason (see _push).
        return True
    st[ST_CUR] = -1
    while st[ST_HEAD] < st[ST_TAIL]:
        h = st[ST_HEAD]
        st[ST_HEAD] = h + 1
        t = queue[h, 0]
        if t >= st[ST_NT] or not _same_triangle(tri, t, queue[h, 1], queue[h, 2], queue[h, 3]):
            continue
        st[ST_CUR] = t
        st[ST_CA] = tri[3 * t]
        st[ST_CB] = tri[3 * t + 1]
        st[ST_CC] = tri[3 * t + 2]
        st[ST_CASE] = queue[h, 4]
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
def obtuse_edge(points, tri, mk, t):
    """The constrained half-edge of ``t`` opposite an obtuse angle, or -1. (A triangle has at
    most one obtuse angle, opposite its longest edge.)"""
    for k in range(3):
        e = 3 * t + k
        if mk[e] != 0 and obtuse_opposite(points, tri[e], tri[next_edge(e)],
                                          tri[prev_edge(e)]):
            return e
    return -1


@njit(cache=True, inline="always")
def obtuse_target(points, tri, mk, seg_apex, wedge_cos2, t):
    """The constrained half-edge of ``t`` the postprocess splits (see :func:`obtuse_edge`),
    or -1, also for a triangle inside an input angle below WEDGE_DEGREES
    (:func:`in_narrow_wedge`): splitting the wedge's segments there makes new obtuse
    triangles between them all the way along (about one vertex per width of the wedge),
    so such a triangle is left as it is."""
    e = obtuse_edge(points, tri, mk, t)
    if e >= 0 and in_narrow_wedge(points, tri, seg_apex, t, wedge_cos2):
        return -1
    return e


@njit(cache=True)
def seed_obtuse_queue(points, tri, mk, st, queue2, seg_apex, wedge_cos2):
    """Queue every boundary- or interface-obtuse triangle the postprocess is to fix, in index
    order."""
    st[ST_OHEAD] = 0
    st[ST_OTAIL] = 0
    for t in range(st[ST_NT]):
        if obtuse_target(points, tri, mk, seg_apex, wedge_cos2, t) >= 0:
            queue2 = _push_to(queue2, st, t, tri, ST_OHEAD, ST_OTAIL, CASE_NONE)
    return queue2


@njit(cache=True)
def _select_obtuse(points, tri, mk, st, queue2, seg_apex, wedge_cos2):
    """Make ST_OCUR the next triangle that still exists and is still obtuse opposite a
    constrained edge; returns it, or -1."""
    cur = st[ST_OCUR]
    if cur >= 0 and _same_triangle(tri, cur, st[ST_OCA], st[ST_OCB], st[ST_OCC]):
        if obtuse_target(points, tri, mk, seg_apex, wedge_cos2, cur) >= 0:
            return cur
    st[ST_OCUR] = -1
    while st[ST_OHEAD] < st[ST_OTAIL]:
        h = st[ST_OHEAD]
        st[ST_OHEAD] = h + 1
        t = queue2[h, 0]
        if t >= st[ST_NT] or not _same_triangle(tri, t, queue2[h, 1], queue2[h, 2],
                                                 queue2[h, 3]):
            continue
        if obtuse_target(points, tri, mk, seg_apex, wedge_cos2, t) >= 0:
            st[ST_OCUR] = t
            st[ST_OCA] = tri[3 * t]
            st[ST_OCB] = tri[3 * t + 1]
            st[ST_OCC] = tri[3 * t + 2]
            return t
    return -1


@njit(cache=True)
def plan_obtuse(points, tri, tw, mk, vedge, apex, t):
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
    e_long = obtuse_edge(points, tri, mk, t)
    n_constrained = 0
    e_other = -1
    for k in range(3):
        e = 3 * t + k
        if mk[e] != 0:
            n_constrained += 1
            if e != e_long:
                e_other = e
    if n_constrained == 1:
        case = CASE_INTERFACE if tw[e_long] >= 0 else CASE_ONE_EDGE
        px, py, _ = split_point(points, tri, tw, mk, apex, e_long)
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
        px, py, _ = split_point(points, tri, tw, mk, apex, e_m)
        r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
        return CASE_THREE_EDGE, e_m, px, py, b, a, r
    smallest = _shortest_edge(points, tri, t)
    if smallest == e_other:
        px, py, _ = split_point(points, tri, tw, mk, apex, e_long)
        return CASE_TWO_EDGE, e_long, px, py, -1, -1, 0.0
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
    case = CASE_ISOSCELES
    shortest_at_b, n_two_edge = _fan_census(points, tri, tw, mk, vedge, b)
    if n_two_edge >= 2 and shortest_at_b >= 0:
        e_m = shortest_at_b
        case = CASE_CONVERGENT
        a = -1
    px, py, _ = split_point(points, tri, tw, mk, apex, e_m)
    r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
    return case, e_m, px, py, b, a, r


@njit(cache=True, inline="always")
def _fan_start(tw, vedge, b):
    """Where rotations around vertex ``b`` start: its boundary half-edge when it has one
    (reached rotating clockwise), any half-edge from it otherwise. From there each triangle
    at ``b`` is visited counter-clockwise through ``tw[prev_edge(e)]``; on an open fan the
    last triangle's edge into ``b`` is the other boundary edge."""
    e = vedge[b]
    e0 = e
    while True:
        g = tw[e]
        if g < 0:
            return e
        e = next_edge(g)
        if e == e0:
            return e


@njit(cache=True)
def legalize_spokes(points, tri, tw, mk, vedge, v, stack, flips, n_logged):
    """Lawson flips from the free edges at vertex ``v``, for a point put on an edge it is
    not exactly on (a midpoint or a crossing computed in floating point): there the edges
    at ``v`` need not be locally Delaunay, as they are for a point exactly on the edge.
    Returns ``(n_flips, stack, flips, n_logged)`` as :func:`legalize` does."""
    e = _fan_start(tw, vedge, v)
    start = e
    sp = 0
    while True:
        if mk[e] == 0 and tw[e] >= 0:
            stack = grown_to(stack, sp + 1)
            stack[sp] = e
            sp += 1
        g = tw[prev_edge(e)]
        if g < 0 or g == start:
            break
        e = g
    return legalize(points, tri, tw, mk, vedge, stack, sp, flips, n_logged, True)


@njit(cache=True)
def _fan_census(points, tri, tw, mk, vedge, b):
    """At vertex ``b``: its shortest constrained edge (a half-edge, or -1) and the number of
    its triangles whose two edges at ``b`` are both constrained."""
    best = -1
    best_len = np.inf
    n_two_edge = 0
    e = _fan_start(tw, vedge, b)
    start = e
    while True:
        if mk[e] != 0 and mk[prev_edge(e)] != 0:
            n_two_edge += 1
        for h in (e, prev_edge(e)):
            if mk[h] != 0 and (h == e or tw[prev_edge(e)] < 0):
                length = _sqlen(points, tri, h)
                if length < best_len:
                    best = h
                    best_len = length
        g = tw[prev_edge(e)]
        if g < 0 or g == start:
            return best, n_two_edge
        e = g


@njit(cache=True)
def _next_fan_split(points, tri, tw, mk, vedge, b, r):
    """A constrained edge at ``b`` whose first piece is longer than ``r`` (it still needs its
    point N at distance r): ``(half-edge, its far vertex)``, or (-1, -1)."""
    e = _fan_start(tw, vedge, b)
    start = e
    while True:
        for h in (e, prev_edge(e)):
            if mk[h] == 0 or not (h == e or tw[prev_edge(e)] < 0):
                continue
            x = tri[next_edge(h)] if h == e else tri[h]
            if _sqlen(points, tri, h) > (r * (1.0 + 1e-9)) ** 2:
                return h, x
        g = tw[prev_edge(e)]
        if g < 0 or g == start:
            return -1, -1
        e = g


# nogil: the loop touches no Python object (the exact fallbacks take the GIL for their
# call), so other threads (the app's GUI) run while it does.
@njit(cache=True, nogil=True)
def advance(points, tri, tw, mk, region, vedge, vmarker, st, queue, queue2, params,
            component_area, apex, seg_apex, budget, peek_only, ev, evf, path, flips, stack):
    """The loop, :func:`advance_inline`, compiled on its own: the batch runs' entry."""
    return advance_inline(points, tri, tw, mk, region, vedge, vmarker, st, queue, queue2,
                          params, component_area, apex, seg_apex, budget, peek_only, ev, evf,
                          path, flips, stack)


# Also inlined into the stepping call (meshcore.packed), where the inner call and its
# returned tuple cost a tenth of a step.
@njit(cache=True, inline="always")
def advance_inline(points, tri, tw, mk, region, vedge, vmarker, st, queue, queue2, params,
                   component_area, apex, seg_apex, budget, peek_only, ev, evf, path, flips,
                   stack):
    """Run up to ``budget`` insertions: the Lepp stage, then (with PAR_NONOBTUSE) the obtuse
    postprocess, whose insertions may hand new work back to the Lepp stage, which always
    goes first. Returns ``(status, queue, queue2, path, flips, stack)`` (arrays may have been
    replaced by longer ones). PHASE_CHANGE marks the end of the first Lepp stage: call again
    to go on.

    With ``peek_only`` the next step is planned and written to ``ev``/``evf`` (the point)/
    ``path`` but nothing is inserted (status PEEKED, or DONE when no target is left). After
    each insertion ``ev``, ``path[:ev[EV_PATH_LEN]]`` and ``flips[:2 * ev[EV_FLIPS]]`` (the
    two triangles of each flip) describe it.
    """
    # The angle below which an input angle's apex is APEX_NARROW (see small_angle_apexes).
    cos2_narrow = params[PAR_COS2] if params[PAR_COS2] < 1.0 else params[PAR_WEDGE_COS2]
    narrow = np.arccos(np.sqrt(cos2_narrow))
    very_narrow = np.arccos(np.sqrt(params[PAR_WEDGE_COS2]))
    while True:
        phase = 0
        pending = False
        case = CASE_NONE
        pend_b = -1
        pend_a = -1
        pend_r = 0.0
        stf = st.view(np.float64)
        if st[ST_PEND_B] >= 0:
            # The points N of an isosceles construction, one per constrained edge at B.
            b = st[ST_PEND_B]
            r = stf[ST_PEND_R]
            if st[ST_PEND_A] >= 0:
                x = st[ST_PEND_A]
                e = find_edge(tri, tw, vedge, b, x)
                if e < 0:
                    e = find_edge(tri, tw, vedge, x, b)
                if e >= 0 and (mk[e] == 0 or _sqlen(points, tri, e) <= (r * (1 + 1e-9)) ** 2):
                    e = -1
                st[ST_PEND_A] = -1
                if e < 0:
                    st[ST_PEND_B] = -1
                    continue
                # One N only: the next call finds nothing left to do.
                st[ST_PEND_A] = -2
            elif st[ST_PEND_A] == -2:
                st[ST_PEND_B] = -1
                continue
            else:
                e, x = _next_fan_split(points, tri, tw, mk, vedge, b, r)
            if e < 0:
                st[ST_PEND_B] = -1
                continue
            length = np.sqrt(_sqlen(points, tri, e))
            px = points[b, 0] + r / length * (points[x, 0] - points[b, 0])
            py = points[b, 1] + r / length * (points[x, 1] - points[b, 1])
            phase = 1
            pending = True
            case = st[ST_PEND_CASE]
            t = e // 3
            where = WHERE_BOUNDARY
            n_path = 1
            path[0] = t
            terminal = e
        elif _select(tri, st, queue):
            case = st[ST_CASE]
        elif params[PAR_NONOBTUSE] <= 0.0:
            return DONE, queue, queue2, path, flips, stack
        elif st[ST_PHASE] == 0:
            st[ST_PHASE] = 1
            queue2 = seed_obtuse_queue(points, tri, mk, st, queue2, seg_apex,
                                        params[PAR_WEDGE_COS2])
            return PHASE_CHANGE, queue, queue2, path, flips, stack
        else:
            t = _select_obtuse(points, tri, mk, st, queue2, seg_apex,
                               params[PAR_WEDGE_COS2])
            if t < 0:
                return DONE, queue, queue2, path, flips, stack
            phase = 1
            case, e, px, py, pend_b, pend_a, pend_r = plan_obtuse(points, tri, tw, mk, vedge,
                                                                  apex, t)
            where = WHERE_TERMINAL if mk[e] == 0 else WHERE_BOUNDARY
            n_path = 1
            path[0] = t
            terminal = e
        if st[ST_NV] >= st[ST_MAX_POINTS]:
            return POINT_LIMIT, queue, queue2, path, flips, stack
        if not _room(points, tri, st):
            return NEED_ROOM, queue, queue2, path, flips, stack
        if phase == 0:
            t = st[ST_CUR]
            n_path, terminal, path = lepp_path(points, tri, tw, mk, t, path)
            e = terminal
            if params[PAR_CENTROID] > 0.0 and mk[e] == 0 and tw[e] >= 0:
                # Lepp-centroid: the centroid of the terminal quadrilateral.
                a = tri[e]
                b = tri[next_edge(e)]
                c = tri[prev_edge(e)]
                d = tri[prev_edge(tw[e])]
                px = 0.25 * (points[a, 0] + points[b, 0] + points[c, 0] + points[d, 0])
                py = 0.25 * (points[a, 1] + points[b, 1] + points[c, 1] + points[d, 1])
                where = WHERE_CENTROID
            else:
                px, py, where = split_point(points, tri, tw, mk, apex, e)
            enc = encroached_edge(points, tri, tw, mk, terminal, px, py)
            if enc >= 0:
                e = enc
                px, py, where = split_point(points, tri, tw, mk, apex, e)
                if where == WHERE_TERMINAL:
                    where = WHERE_BOUNDARY
        near = _unsafe_point(points, tri, tw, mk, e, px, py, params[PAR_MIN_EDGE2],
                             where == WHERE_CENTROID)
        if near >= 0:
            # The point would make an edge shorter than the snapping distance (or than
            # rounding can resolve), or a triangle that rounding folds: features that close
            # cannot be refined apart, so the target is left as it is, and counted.
            if st[ST_REFUSED] == 0:
                stf[ST_REFUSED_X] = px
                stf[ST_REFUSED_Y] = py
                st[ST_REFUSED_V] = near
            st[ST_REFUSED] += 1
            if pending:
                st[ST_PEND_B] = -1
            elif phase == 0:
                st[ST_CUR] = -1
            else:
                st[ST_OCUR] = -1
            continue
        ev[EV_PHASE] = phase
        ev[EV_CASE] = case
        ev[EV_TARGET] = t
        for k in range(3):
            ev[EV_TARGET_V + k] = tri[3 * t + k]
        ev[EV_TERMINAL_V] = tri[terminal]
        ev[EV_TERMINAL_V + 1] = tri[next_edge(terminal)]
        ev[EV_SPLIT_V] = tri[e]
        ev[EV_SPLIT_V + 1] = tri[next_edge(e)]
        evf[0] = px
        evf[1] = py
        ev[EV_TERMINAL] = terminal
        ev[EV_SPLIT] = e
        ev[EV_WHERE] = where
        ev[EV_PATH_LEN] = n_path
        ev[EV_FLIPS] = 0
        ev[EV_VERTEX] = st[ST_NV]
        ev[EV_NEW_T0] = st[ST_NT]
        ev[EV_NEW_COUNT] = 0
        if peek_only:
            return PEEKED, queue, queue2, path, flips, stack
        v = st[ST_NV]
        points[v, 0] = px
        points[v, 1] = py
        n_t = st[ST_NT]
        inside = -1
        if where == WHERE_CENTROID:
            a = tri[e]
            b = tri[next_edge(e)]
            side = orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], px, py)
            if side != 0.0:
                inside = e // 3 if side > 0.0 else tw[e] // 3
        if inside >= 0:
            vmarker[v] = 0
            seg_apex[v] = -1
            ev[EV_SPLIT_T0] = inside
            ev[EV_SPLIT_T1] = -1
            n_t_new = insert_in_triangle(tri, tw, mk, vedge, inside, v, n_t, stack)
            sp = 3
            region[n_t] = region[inside]
            region[n_t + 1] = region[inside]
        else:
            n_t_new, sp = _split_for_lepp(
                points, tri, tw, mk, vedge, region, vmarker, seg_apex, narrow, very_narrow, e,
                v, n_t, stack, ev)
        st[ST_NV] = v + 1
        st[ST_NT] = n_t_new
        n_flips, stack, flips, _ = legalize(points, tri, tw, mk, vedge, stack, sp, flips, 0)
        ev[EV_FLIPS] = n_flips
        ev[EV_NEW_COUNT] = n_t_new - n_t
        st[ST_STEPS] += 1
        st[ST_COUNT0 + case] += 1
        if case == CASE_ISOSCELES or case == CASE_CONVERGENT or case == CASE_THREE_EDGE:
            st[ST_PEND_B] = pend_b
            st[ST_PEND_A] = pend_a
            stf[ST_PEND_R] = pend_r
            st[ST_PEND_CASE] = CASE_CONVERGENT_N if case == CASE_CONVERGENT else CASE_ISOSCELES_N
        # Queue what the insertion touched. Every flip after an insertion replaces two
        # triangles by two that have the new vertex as a corner, so the triangles the step
        # made or changed are exactly the star of v: each is checked once.
        # A point inside a triangle has a closed star; one on an edge may sit on the boundary.
        e = vedge[v] if inside >= 0 else _fan_start(tw, vedge, v)
        start = e
        while True:
            # Growth is done here, on its rare path, so that the common one passes the
            # queues without reference counting.
            if st[ST_TAIL] == queue.shape[0]:
                queue = _grown_queue(queue, st, ST_HEAD, ST_TAIL)
            if st[ST_OTAIL] == queue2.shape[0]:
                queue2 = _grown_queue(queue2, st, ST_OHEAD, ST_OTAIL)
            _check_and_push(points, tri, mk, region, st, queue, queue2, params,
                            component_area, seg_apex, e // 3)
            g = tw[prev_edge(e)]
            if g < 0 or g == start:
                break
            e = g
        budget -= 1
        if budget <= 0:
            return BUDGET_SPENT, queue, queue2, path, flips, stack


@njit(cache=True, inline="always")
def write_record(st, ev, evf, path, flips, record):
    """Write the record of the step (or peek) just made into ``record`` (see ``REC_*``);
    returns False, having written only the step count, when it needs more room than that."""
    record[REC_STEPS] = st[ST_STEPS]
    n_path = ev[EV_PATH_LEN]
    n_flips = 2 * ev[EV_FLIPS]
    if REC_PATH + n_path + n_flips > record.shape[0]:
        return False
    # Element by element: slice assignments would cost more than the step.
    for k in range(EV_LEN):
        record[REC_EV + k] = ev[k]
    point = record[REC_POINT: REC_PATH].view(np.float64)
    point[0] = evf[0]
    point[1] = evf[1]
    for k in range(n_path):
        record[REC_PATH + k] = path[k]
    for k in range(n_flips):
        record[REC_PATH + n_path + k] = flips[k]
    return True


@njit(cache=True)
def _wedge_sweep(points, tri, tw, mk, h, ccw):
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
        if mk[crossed] != 0:
            return swept
        g = tw[crossed]
        if g < 0:
            return np.inf
        h = g if ccw else next_edge(g)
        if h == start:
            return np.inf


@njit(cache=True)
def _narrowest_wedges(points, tri, tw, mk, e):
    """The narrower of the two wedges that constrained half-edge ``e`` (a -> b) bounds at a,
    and the same at b (inf for a side outside the mesh)."""
    # Triangle (a, b, c) lies counterclockwise from a -> b at a, clockwise from b -> a at b.
    at_a = _wedge_sweep(points, tri, tw, mk, e, True)
    at_b = _wedge_sweep(points, tri, tw, mk, next_edge(e), False)
    g = tw[e]
    if g >= 0:
        at_a = min(at_a, _wedge_sweep(points, tri, tw, mk, next_edge(g), False))
        at_b = min(at_b, _wedge_sweep(points, tri, tw, mk, g, True))
    return at_a, at_b


@njit(cache=True)
def _wedge_along(points, tri, tw, mk, vedge, c, x, y):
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
                    if mk[g] == 0:
                        continue
                    far = tri[next_edge(h)] if k == 0 else tri[prev_edge(h)]
                    ux = points[far, 0] - points[c, 0]
                    uy = points[far, 1] - points[c, 1]
                    cos = (ux * dx + uy * dy) / (np.hypot(ux, uy) * np.hypot(dx, dy))
                    if cos > best_cos:
                        best_cos = cos
                        at_origin, at_dest = _narrowest_wedges(points, tri, tw, mk, g)
                        wedge = at_origin if k == 0 else at_dest
            if ccw:
                g = tw[prev_edge(h)]
                if g < 0 or g == e0:
                    break
                h = g
            else:
                g = tw[h]
                if g < 0:
                    break
                h = next_edge(g)
                if h == e0:
                    return wedge
    return wedge


@njit(cache=True)
def segment_owner(points, tri, tw, mk, vedge, seg_apex, narrow, very_narrow, e, px, py):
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
    such wedge are taken as before: the first end with an apex."""
    a = tri[e]
    b = tri[next_edge(e)]
    best = -1
    best_d2 = np.inf
    best_wedge = np.inf
    for k in range(2):
        c = seg_apex[a] if k == 0 else seg_apex[b]
        if c < 0 or c == best:
            continue
        wedge = _wedge_along(points, tri, tw, mk, vedge, c, px, py)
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
def _split_for_lepp(points, tri, tw, mk, vedge, region, vmarker, seg_apex, narrow, very_narrow,
                    e, v, n_t, stack, ev):
    """Put the new vertex v on edge e; returns (n_triangles, n_stack). ``narrow``: see
    :func:`segment_owner`."""
    vmarker[v] = mk[e]
    seg_apex[v] = -1
    if mk[e] != 0:
        seg_apex[v] = segment_owner(points, tri, tw, mk, vedge, seg_apex, narrow, very_narrow,
                                    e, points[v, 0], points[v, 1])
    split_t0 = e // 3
    split_t1 = tw[e] // 3 if tw[e] >= 0 else -1
    ev[EV_SPLIT_T0] = split_t0
    ev[EV_SPLIT_T1] = split_t1
    n_t_new, sp = split_edge(tri, tw, mk, vedge, e, v, n_t, stack)
    region[n_t] = region[split_t0]
    if split_t1 >= 0:
        region[n_t + 1] = region[split_t1]
    return n_t_new, sp


@njit(cache=True, inline="always")
def _check_and_push(points, tri, mk, region, st, queue, queue2, params, component_area,
                    seg_apex, t):
    """Queue triangle ``t`` where it needs work; both queues must have room for one more."""
    case = needs_work(points, tri, mk, region, t, params, component_area, seg_apex)
    if case != CASE_NONE:
        _append(queue, st, t, tri, ST_TAIL, case)
    if st[ST_PHASE] > 0 and obtuse_target(points, tri, mk, seg_apex,
                                           params[PAR_WEDGE_COS2], t) >= 0:
        _append(queue2, st, t, tri, ST_OTAIL, CASE_NONE)


@njit(cache=True)
def small_angle_apexes(points, tri, tw, mk, n_vertices, vedge, shell_degrees, cos2_narrow):
    """APEX_* kind per vertex: where two consecutive constrained edges bound a wedge of the
    domain narrower than ``shell_degrees`` (APEX_SHELL), or narrower than the threshold whose
    cos^2 is ``cos2_narrow`` (APEX_NARROW)."""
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
                if wedge < narrow_limit:
                    apex[v] = APEX_NARROW
                elif wedge < shell_limit and apex[v] == APEX_NONE:
                    apex[v] = APEX_SHELL
                wedge = 0.0
            g = tw[prev_edge(e)]
            if g < 0 or g == start:
                break
            e = g
    return apex
