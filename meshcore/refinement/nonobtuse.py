"""The nonobtuse-boundary postprocess (the paper's section 5): after the Lepp stage, remove
every obtuse angle opposite a boundary or interface edge, so that the final mesh is a true
Delaunay triangulation whose boundary triangles have their circumcentres inside their own
region (what control-volume solvers need).

The cases, by the constrained edges of an obtuse triangle t = (A, B, C) with its obtuse angle
at C, opposite the constrained edge AB (the longest):

=============================  ==================================  =======================
constrained edges of t          point(s) inserted                    Case, function
=============================  ==================================  =======================
AB only, on the boundary        the midpoint of AB (Theorem 6)       ONE_EDGE,
                                                                     :func:`figure10_one_edge`
AB only, an interface           the midpoint of AB, which fixes      INTERFACE,
                                both sides (Figure 17)               :func:`figure10_one_edge`
AB and the smallest edge BC     the midpoint of AB (Figure 11)       TWO_EDGE,
                                                                     :func:`figure11_two_edge`
AB and BC, the smallest edge    M halves BC, then N on BA with       ISOSCELES, ISOSCELES_N,
CA interior                     abs(BN) = abs(BM): the isosceles     :func:`figure14_isosceles`
                                construction (Figures 14, 15)
the same where interfaces       M halves the shortest constrained    CONVERGENT, CONVERGENT_N,
converge on B (two or more of   edge at B, then every constrained    :func:`figure18_isosceles_fan`
B's triangles have both edges   edge at B gets its N_j at abs(BM):
at B constrained)               the isosceles fan (Figure 18)
all three edges                 an isosceles construction at the     THREE_EDGE, ISOSCELES_N,
                                end of AB with the smaller angle     :func:`three_edge_isosceles`
                                (not in the paper)
=============================  ==================================  =======================

The points N of a construction go in one step each after its M (:func:`plan_pending`), before
anything else; new obtuse triangles they leave (1-edge ones, Figure 16) are queued and fixed
in turn. Triangles inside very narrow input angles are left alone (:func:`obtuse_target`).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .._compile import interpreted, njit
from ..kernels import fan_start, find_edge
from ..topology import next_edge, prev_edge
from .event import write_plan
from .lepp import _shortest_edge, _sqlen, in_narrow_wedge, variant_split_point
from .state import Case, Field, FloatField, Param, Phase, Where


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


# Each construction returns ``(case, half-edge to split, x, y, B, A, r)``: the point inserted
# now, and for an isosceles construction the points still to come, at distance r from B: on
# edge BA (A >= 0), or on every constrained edge at B (A = -1, a fan). B = -1 when there
# are none.

@njit(cache=True, inline="always")
def figure10_one_edge(points, tri, twin, marker, apex, paper, e_long):
    """One constrained edge AB, opposite the obtuse angle: its midpoint (Theorem 6, Figure
    10); for an interface edge the same midpoint fixes the triangles on both sides (Figure
    17)."""
    case = Case.INTERFACE if twin[e_long] >= 0 else Case.ONE_EDGE
    px, py, _ = variant_split_point(points, tri, twin, marker, apex, paper, e_long)
    return case, e_long, px, py, -1, -1, 0.0


@njit(cache=True, inline="always")
def figure11_two_edge(points, tri, twin, marker, apex, paper, e_long):
    """Two constrained edges, the longest AB and the smallest BC: the midpoint of AB (Figure
    11: the boundary-constrained angle at B leaves room for it)."""
    px, py, _ = variant_split_point(points, tri, twin, marker, apex, paper, e_long)
    return Case.TWO_EDGE, e_long, px, py, -1, -1, 0.0


@njit(cache=True, inline="always")
def figure14_isosceles(points, tri, twin, marker, apex, paper, e_long, e_other):
    """Two constrained edges AB (the longest) and BC, the smallest edge CA interior: the
    isosceles construction (Figures 14, 15). M halves BC, and N on BA has abs(BN) =
    abs(BM), so that B, N, M make an isosceles triangle::

                 A            t = (A, B, C) with the obtuse angle at C, opposite the
                / \\          constrained edge AB (its longest); BC the other
               /   \\         constrained edge, CA the interior smallest edge:
              N     \\        M halves BC, and N on BA has |BN| = |BM|, so B, N, M
             /       C        make an isosceles triangle (Figure 15). Where more
                              constrained edges meet at B, each gets its N (Figure 18).
            /     M /
           B-------
    """
    # B is the vertex the two constrained edges share.
    if tri[next_edge(e_other)] == tri[e_long]:
        b = tri[e_long]
        a = tri[next_edge(e_long)]
    else:
        b = tri[next_edge(e_long)]
        a = tri[e_long]
    # At the midpoint in both variants, as the paper has it: on a shell (split_point) M
    # cost the circles example 57 points after the Lepp stage, at the midpoint 23 (issue
    # 16 item 4; docs/paper-comparison.md's Table 5 has today's counts).
    px, py, _ = variant_split_point(points, tri, twin, marker, apex, True, e_other)
    r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
    return Case.ISOSCELES, e_other, px, py, b, a, r


@njit(cache=True, inline="always")
def figure18_isosceles_fan(points, tri, twin, marker, apex, paper, b, shortest_at_b):
    """Interfaces converging on B, so that several of B's triangles have both their edges at
    B constrained: M halves the shortest constrained edge at B, and every constrained edge
    at B gets its N_j at the same distance (the isosceles fan of Figure 18)."""
    px, py, _ = variant_split_point(points, tri, twin, marker, apex, paper, shortest_at_b)
    r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
    return Case.CONVERGENT, shortest_at_b, px, py, b, -1, r


@njit(cache=True, inline="always")
def three_edge_isosceles(points, tri, twin, marker, apex, paper, e_long):
    """All three edges constrained: an isosceles construction at the end of the longest edge
    with the smaller angle (M on the shorter edge there, N on the longest); the loop makes a
    second one at the other end if the triangle left there is obtuse."""
    p = tri[e_long]
    q = tri[next_edge(e_long)]
    if _sqlen(points, tri, next_edge(e_long)) < _sqlen(points, tri, prev_edge(e_long)):
        b, a, e_m = p, q, prev_edge(e_long)
    else:
        b, a, e_m = q, p, next_edge(e_long)
    px, py, _ = variant_split_point(points, tri, twin, marker, apex, paper, e_m)
    r = np.sqrt((px - points[b, 0]) ** 2 + (py - points[b, 1]) ** 2)
    return Case.THREE_EDGE, e_m, px, py, b, a, r


@njit(cache=True)
def obtuse_case(points, tri, twin, marker, vedge, apex, paper, t):
    """Section 5's case for an obtuse triangle ``t`` (see the table above), and its
    construction's result ``(case, half-edge to split, x, y, B, A, r)``."""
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
        return figure10_one_edge(points, tri, twin, marker, apex, paper, e_long)
    if n_constrained == 3:
        return three_edge_isosceles(points, tri, twin, marker, apex, paper, e_long)
    if _shortest_edge(points, tri, t) == e_other:
        return figure11_two_edge(points, tri, twin, marker, apex, paper, e_long)
    b = tri[e_long] if tri[next_edge(e_other)] == tri[e_long] else tri[next_edge(e_long)]
    shortest_at_b, n_two_edge = _fan_census(points, tri, twin, marker, vedge, b)
    if n_two_edge >= 2 and shortest_at_b >= 0:
        return figure18_isosceles_fan(points, tri, twin, marker, apex, paper, b, shortest_at_b)
    return figure14_isosceles(points, tri, twin, marker, apex, paper, e_long, e_other)


@njit(cache=True, inline="always")
def plan_obtuse(work):
    """Plan the step for the current obtuse target (Field.OBTUSE_CURRENT) into the event;
    returns what its construction leaves to come, ``(B, A, r)`` (see :func:`obtuse_case`).
    ``work``: a :data:`~meshcore.refinement.state.Work`."""
    t = work.state[Field.OBTUSE_CURRENT]
    case, e, px, py, b, a, r = obtuse_case(work.points, work.tri, work.twin, work.marker,
                                           work.vedge, work.apex,
                                           work.params[Param.PAPER] > 0.0, t)
    work.path[0] = t
    where = Where.TERMINAL if work.marker[e] == 0 else Where.BOUNDARY
    write_plan(work.tri, work.state, work.event, work.event_point, Phase.OBTUSE, case, t, e, e,
               px, py, where, 1)
    return b, a, r


@njit(cache=True, inline="always")
def plan_pending(work):
    """Plan the next point N of the isosceles construction under way at B (Field.PENDING_B)
    into the event: on edge BA (Field.PENDING_A >= 0, Figure 14's N), or on the next
    constrained edge at B that still needs one (a fan, Figure 18's N_j), at the distance
    FloatField.PENDING_R from B. Returns False, the construction ended, when none is left.
    ``work``: a :data:`~meshcore.refinement.state.Work`."""
    points, tri, state = work.points, work.tri, work.state
    b = state[Field.PENDING_B]
    r = work.state_float[FloatField.PENDING_R]
    if state[Field.PENDING_A] >= 0:
        x = state[Field.PENDING_A]
        e = find_edge(tri, work.twin, work.vedge, b, x)
        if e < 0:
            e = find_edge(tri, work.twin, work.vedge, x, b)
        if e >= 0 and (work.marker[e] == 0 or _sqlen(points, tri, e) <= (r * (1 + 1e-9)) ** 2):
            e = -1
    else:
        e, x = _next_fan_split(points, tri, work.twin, work.marker, work.vedge, b, r)
    if e < 0:
        state[Field.PENDING_B] = -1
        state[Field.PENDING_A] = -1
        return False
    length = np.sqrt(_sqlen(points, tri, e))
    px = points[b, 0] + r / length * (points[x, 0] - points[b, 0])
    py = points[b, 1] + r / length * (points[x, 1] - points[b, 1])
    work.path[0] = e // 3
    write_plan(tri, state, work.event, work.event_point, Phase.OBTUSE,
               state[Field.PENDING_CASE], e // 3, e, e, px, py, Where.BOUNDARY, 1)
    return True


@njit(cache=True)
def _fan_census(points, tri, twin, marker, vedge, b):
    """At vertex ``b``: its shortest constrained edge (a half-edge, or -1) and the number of
    its triangles whose two edges at ``b`` are both constrained."""
    best = -1
    best_len = np.inf
    n_two_edge = 0
    e = fan_start(twin, vedge, b)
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
    e = fan_start(twin, vedge, b)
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
