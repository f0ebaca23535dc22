"""Lepp-Delaunay quality improvement (the paper's section 4): targets, the Lepp, the point.

One step of the Lepp stage (the loop itself is :mod:`meshcore.refinement.loop`):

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

Conventions for ties: the longest edge of a triangle is found with squared lengths in floating
point; an edge by which the path entered a triangle wins ties (so the path ends there: the
shortest path, as the paper asks), and otherwise the lower edge index k wins. Along a path the
longest edge then strictly grows, so a path never revisits a triangle.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .._compile import FLOAT64, INT32S, INT64, POINTS, interpreted, njit
from ..predicates import incircle, orient2d
from ..topology import next_edge, prev_edge
from .event import write_plan
from .insertion import near_vertex
from .state import PAPER_RULES_ALONE, Apex, Case, Field, Param, Phase, Where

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
def needs_work(points, tri, marker, component, t, params, component_area, seg_apex):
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
    limit = min(component_area[component[t]], params[Param.MAX_AREA])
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
def lepp_path(work, t):
    """Fill ``work.path`` with Lepp(t); returns ``(n_path, terminal half-edge in the last
    triangle)``, the terminal -1 when the Lepp outgrows the path (rare: the caller grows it
    and plans again, which the walk, changing nothing, allows). ``work``: a
    :data:`~meshcore.refinement.state.Work`."""
    n, e, _, _ = _lepp_walk(work.points, work.tri, work.twin, work.marker, work.path, 0, t, -1)
    return n, e


@njit(cache=True, inline="always")
def _lepp_walk(points, tri, twin, marker, path, n, t, entry):
    """:func:`lepp_path`'s walk, from triangle ``t`` entered by half-edge ``entry`` (-1 at the
    start) with ``n`` triangles in ``path`` so far. Returns ``(n, terminal half-edge, t,
    entry)``, or, when ``path`` has no room for two more triangles, terminal -1 with where
    the walk stands, to go on from there on a longer path. Allocates nothing: inlined into
    the loop's core, which numba's runtime does not run, the arrays its inlined helpers bind
    at each step keep no reference counts."""
    while n + 2 <= path.shape[0]:
        path[n] = t
        n += 1
        # entry is never the longest here: the previous step saw it was not the neighbour's.
        e = _longest(points, tri, t, entry)
        if marker[e] != 0 or twin[e] < 0:
            return n, e, t, entry
        f = twin[e]
        u = f // 3
        # Terminal pair when the shared edge is also the longest of the neighbour.
        if _longest(points, tri, u, f) == f:
            path[n] = u
            n += 1
            return n, f, t, entry
        entry = f
        t = u
    return n, -1, t, entry


@njit(cache=True, inline="always")
def _encroaches(points, tri, e, px, py):
    """Whether (px, py) lies in the closed diametral circle of edge ``e``."""
    a = tri[e]
    b = tri[next_edge(e)]
    return ((points[a, 0] - px) * (points[b, 0] - px)
            + (points[a, 1] - py) * (points[b, 1] - py)) <= 0.0


# Inlined into the loop's core, which numba's runtime does not run: no reference counts on
# the arrays it and its helpers bind, and no call to pass them through.
@njit(cache=True, inline="always")
def encroached_edge(points, tri, twin, marker, terminal, px, py):
    """Figure 9's boundary rule: a boundary or interface edge of the terminal triangles, not
    their smallest edge, that would see (px, py) inside its diametral circle (the longest
    such), or -1.

    Our reading (README.md, "The algorithm"; docs/paper-comparison.md, item 2): when the
    point planned for the terminal triangles would land just beside a constrained edge
    (Figure 8), that edge's midpoint goes in instead. Testing encroachment, not just the
    presence of a constrained edge, keeps the rule from splitting a boundary edge far from
    where the Lepp ended, which can cascade.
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
def _midpoint(points, tri, e):
    a = tri[e]
    b = tri[next_edge(e)]
    return 0.5 * (points[a, 0] + points[b, 0]), 0.5 * (points[a, 1] + points[b, 1])


@njit(cache=True, inline="always")
def variant_split_point(points, tri, twin, marker, apex, paper, e):
    """Where the variant splits edge ``e``: :func:`split_point` (shells at small input angles)
    in ours, the plain midpoint in the paper's (``paper``: Param.PAPER), which has no shells."""
    if paper:
        px, py = _midpoint(points, tri, e)
        return px, py, Where.TERMINAL
    return split_point(points, tri, twin, marker, apex, e)


@njit(cache=True, inline="always")
def figure9_boundary_edge(points, tri, marker, terminal):
    """Figure 9's boundary rule as written (DESIGN.md's reading; Param.PAPER =
    PAPER_RULES_ALONE, see :func:`plan_lepp`): t* is the last triangle of the Lepp, the one
    of half-edge ``terminal``; if t* has a boundary or interface edge that is not its
    smallest edge, that edge (the longest such, for two) is split instead of the terminal
    edge. Returns its half-edge, or -1. (A terminal boundary triangle returns its terminal
    edge: the rule and the Lepp agree there.)"""
    t = terminal // 3
    smallest = _shortest_edge(points, tri, t)
    best = -1
    best_len = 0.0
    for k in range(3):
        e = 3 * t + k
        if e == smallest or marker[e] == 0:
            continue
        length = _sqlen(points, tri, e)
        if length > best_len:
            best = e
            best_len = length
    return best


@njit(cache=True, inline="always")
def _midpoint_keeps_bad_corner(points, tri, twin, marker, t, terminal, cos2):
    """The kept-corner rule, our termination safeguard for terminal-edge midpoints: whether
    the midpoint M of the interior terminal edge (half-edge ``terminal``), when that edge is
    the target ``t``'s own, would leave t's angle below the threshold at an end V of that
    edge exactly as it is.

    Why it matters: a point on an edge at V never changes the directions of V's edges, so
    the corner between V's other edge in t, V-r, and the ray V-M is t's angle at V. Lawson's
    flips after the insertion touch only the edges facing M, so triangle (V, M, r) stays
    unless V-r flips: it is free and the vertex X across it lies strictly inside the circle
    through V, M and r (the incircle test the flips themselves make). When it stays, the
    step has only handed the same bad angle to a triangle half the size, whose Lepp ends at
    one of its own edges at V again. Where V's star is self-similar under halving (every
    point placed around V a midpoint of what was there), that repeats forever: on a ring of
    radii 10 and 6 (tests/core/test_lepp.py) the corners of 29.73 degrees at the two
    midpoints (+-6.03, +-5.24) came back at half the size every two rounds of about 20
    insertions, to the resolution limit and the point cap. Then the centroid of the terminal
    quadrilateral goes in instead (Rivara's Lepp-centroid point, which our default inserts
    for every interior terminal pair): strictly inside the quadrilateral and off the line of
    the terminal edge, so the corner at V is cut by a new edge direction rather than copied
    at half the size."""
    if marker[terminal] != 0 or twin[terminal] < 0:
        return False
    h = terminal
    if h // 3 != t:
        h = twin[terminal]
        if h // 3 != t:
            return False
    p = tri[h]
    q = tri[next_edge(h)]
    r = tri[prev_edge(h)]
    mx, my = _midpoint(points, tri, h)
    for side in range(2):
        # side 0: V = p, the triangle (p, M, r) and its edge r->p; side 1: V = q, (M, q, r)
        # and its edge q->r.
        v = p if side == 0 else q
        w = q if side == 0 else p
        if not angle_below(points[v, 0], points[v, 1], points[w, 0], points[w, 1],
                           points[r, 0], points[r, 1], cos2):
            continue
        g = prev_edge(h) if side == 0 else next_edge(h)
        if marker[g] != 0 or twin[g] < 0:
            return True
        x = tri[prev_edge(twin[g])]
        if side == 0:
            inside = incircle(points[p, 0], points[p, 1], mx, my, points[r, 0], points[r, 1],
                              points[x, 0], points[x, 1])
        else:
            inside = incircle(mx, my, points[q, 0], points[q, 1], points[r, 0], points[r, 1],
                              points[x, 0], points[x, 1])
        if inside <= 0.0:
            return True
    return False


@njit(cache=True, inline="always")
def _terminal_centroid(points, tri, twin, e):
    """The centroid of the quadrilateral of the interior terminal edge ``e``."""
    a = tri[e]
    b = tri[next_edge(e)]
    c = tri[prev_edge(e)]
    d = tri[prev_edge(twin[e])]
    return (0.25 * (points[a, 0] + points[b, 0] + points[c, 0] + points[d, 0]),
            0.25 * (points[a, 1] + points[b, 1] + points[c, 1] + points[d, 1]))


@njit(cache=True, inline="always")
def _offcentre(points, tri, t, k):
    """Ungor's off-centre of triangle ``t`` (Triangle's point for a bad triangle): on the
    bisector of its shortest edge pq, on t's side, ``k`` times abs(pq) from pq, where the
    corner at the point is about 31.5 degrees for k at 30 (see refine.offcentre_constant).
    Returns ``(found, x, y)``; not found where the circumcentre is nearer (a smallest angle
    above about 15.75 degrees at 30): there the Lepp point goes in."""
    e = _shortest_edge(points, tri, t)
    p = tri[e]
    q = tri[next_edge(e)]
    r = tri[prev_edge(e)]
    dx = points[q, 0] - points[p, 0]
    dy = points[q, 1] - points[p, 1]
    ex = points[r, 0] - points[p, 0]
    ey = points[r, 1] - points[p, 1]
    # From p: the off-centre (the left normal of pq, toward r), and the circumcentre.
    ox = 0.5 * dx - k * dy
    oy = 0.5 * dy + k * dx
    den = 2.0 * (dx * ey - dy * ex)
    if not den > 0.0:
        return False, 0.0, 0.0
    d2 = dx * dx + dy * dy
    e2 = ex * ex + ey * ey
    cx = (ey * d2 - dy * e2) / den
    cy = (dx * e2 - ex * d2) / den
    if ox * ox + oy * oy >= cx * cx + cy * cy:
        return False, 0.0, 0.0
    return True, points[p, 0] + ox, points[p, 1] + oy


@njit(cache=True, inline="always")
def _strictly_inside(points, tri, u, x, y):
    a = tri[3 * u]
    b = tri[3 * u + 1]
    c = tri[3 * u + 2]
    return (orient2d(points[a, 0], points[a, 1], points[b, 0], points[b, 1], x, y) > 0.0
            and orient2d(points[b, 0], points[b, 1], points[c, 0], points[c, 1], x, y) > 0.0
            and orient2d(points[c, 0], points[c, 1], points[a, 0], points[a, 1], x, y) > 0.0)


@njit(cache=True, inline="always")
def offcentre_in_lepp(work, t, n_path):
    """The triangle of Lepp(t) (in ``work.path``) that holds target ``t``'s off-centre
    strictly inside, and the point: ``(u, x, y)``, u = -1 when the Lepp point goes in
    instead: no off-centre (:func:`_offcentre`), or it lies outside the Lepp, or in the
    diametral circle of a constrained edge of its triangle (the Lepp's boundary rule then
    decides), or too near a vertex (insertion.near_vertex).

    The off-centre lies inside t's circumcircle, so it destroys t when it goes into t or
    into the neighbour across a free edge of t; deeper in the Lepp it may not, and then the
    next plan finds the same point too near the vertex it made, and the Lepp point goes in.
    """
    found, x, y = _offcentre(work.points, work.tri, t, work.params[Param.OFFCENTRE])
    if not found:
        return -1, 0.0, 0.0
    for i in range(n_path):
        u = work.path[i]
        if not _strictly_inside(work.points, work.tri, u, x, y):
            continue
        for k in range(3):
            h = 3 * u + k
            if work.marker[h] != 0 and _encroaches(work.points, work.tri, h, x, y):
                return -1, 0.0, 0.0
        if near_vertex(work, 3 * u, x, y, True) >= 0:
            return -1, 0.0, 0.0
        return u, x, y
    return -1, 0.0, 0.0


@njit(cache=True, inline="always")
def plan_lepp(work):
    """Plan the step for the current Lepp target (Field.CURRENT) into the event: its Lepp
    (into the path, replaced by a longer one when the Lepp outgrows it), then the point
    (steps 2 and 3 above; in the paper's variant, Param.PAPER, always a midpoint: of the
    terminal edge, or of the boundary edge the rule picks). ``work``: a
    :data:`~meshcore.refinement.state.Work`. Returns False, having planned nothing, when the
    Lepp outgrows the path: grow it and plan again (the loop's Pause.PATH)."""
    t = work.state[Field.CURRENT]
    n_path, terminal = lepp_path(work, t)
    if terminal < 0:
        return False
    e = terminal
    if work.params[Param.PAPER] > 0.0:
        px, py = _midpoint(work.points, work.tri, e)
        where = Where.TERMINAL
        if (work.params[Param.PAPER] < PAPER_RULES_ALONE
                and _midpoint_keeps_bad_corner(work.points, work.tri, work.twin, work.marker,
                                               t, terminal, work.params[Param.COS2])):
            px, py = _terminal_centroid(work.points, work.tri, work.twin, e)
            where = Where.CENTROID
        # Figure 9's rule as written (DESIGN.md's reading: split l, a constrained edge of t*
        # not its smallest) does not end on our angles example: it splits boundary edges
        # far from where the Lepp ended, and cascades of 29.7- and 15.6-degree triangles
        # then run along the boundary to any point cap (tests/core/test_paper_variant.py;
        # so does the rule on t* with an encroachment test). Our termination safeguard
        # there is our reading of the rule, encroached_edge (either terminal triangle's l,
        # when the planned midpoint lies in its diametral circle); Param.PAPER =
        # PAPER_RULES_ALONE runs the rule as written, to show that it does not end.
        if work.params[Param.PAPER] >= PAPER_RULES_ALONE:
            enc = figure9_boundary_edge(work.points, work.tri, work.marker, terminal)
            if enc == terminal:
                enc = -1
        else:
            enc = encroached_edge(work.points, work.tri, work.twin, work.marker, terminal, px,
                                  py)
        if enc >= 0:
            e = enc
            px, py = _midpoint(work.points, work.tri, e)
            where = Where.BOUNDARY
    else:
        if (work.params[Param.OFFCENTRE] > 0.0
                and work.state[Field.CURRENT_CASE] == Case.BAD_ANGLE):
            u, px, py = offcentre_in_lepp(work, t, n_path)
            if u >= 0:
                # Edge 0 of u, with u on its left: the insertion goes inside u.
                write_plan(work.tri, work.state, work.event, work.event_point, Phase.LEPP,
                           Case.BAD_ANGLE, t, terminal, 3 * u, px, py, Where.OFFCENTRE,
                           n_path)
                return True
        if work.marker[e] == 0 and work.twin[e] >= 0 and (
                work.params[Param.CENTROID] > 0.0
                or _midpoint_keeps_bad_corner(work.points, work.tri, work.twin, work.marker, t,
                                              terminal, work.params[Param.COS2])):
            # Lepp-centroid: the centroid of the terminal quadrilateral (with midpoints, where
            # the kept-corner rule asks for it).
            px, py = _terminal_centroid(work.points, work.tri, work.twin, e)
            where = Where.CENTROID
        else:
            px, py, where = split_point(work.points, work.tri, work.twin, work.marker,
                                        work.apex, e)
        enc = encroached_edge(work.points, work.tri, work.twin, work.marker, terminal, px, py)
        if enc >= 0:
            e = enc
            px, py, where = split_point(work.points, work.tri, work.twin, work.marker,
                                        work.apex, e)
            if where == Where.TERMINAL:
                where = Where.BOUNDARY
    write_plan(work.tri, work.state, work.event, work.event_point, Phase.LEPP,
               work.state[Field.CURRENT_CASE], t, terminal, e, px, py, where, n_path)
    return True


@njit(cache=True, export=(POINTS, INT32S, INT32S, INT32S, INT64, INT32S, FLOAT64, FLOAT64))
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
