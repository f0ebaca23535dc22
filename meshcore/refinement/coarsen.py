r"""Coarsening, our variant's last stage: remove the inserted vertices the mesh does not need.

The Lepp stage and the postprocess insert points one target at a time; when they are done,
some of those points are no longer needed: removing the vertex and retriangulating its star
leaves a mesh that still meets every guarantee. This stage removes each such vertex, in
index order, and again around each removal until none is left (greedy, so deterministic).

Only vertices the refinement inserted strictly inside a region without an area limit are
candidates: never an input vertex, nor a vertex on a boundary or interface edge (their removal
would change the constrained edges). Where an area limit applies, the vertices are left: few
could go (28 of 46,923 vertices at 1e5 triangles, 197 of 457,144 at 1e6, on
benchmarks/bench_pipeline.py's job), and visiting each one's star costs about a quarter of a
microsecond of cache misses, a fifth of an insertion (so a run with a global limit skips the
stage at once). A vertex v is removed when the triangulation of its link (the polygon of its
star, counter-clockwise)::

          c                    c
        /   \                /   \
      d ----- b            d ----- b      the star of v (left) is replaced by a
      | \ v / |    --->    |   / / |      triangulation of its link polygon (right):
      |  / \  |            |  / /  |      k triangles become k - 2, one vertex goes
      e ----- a            e ----- a

is Delaunay (each new triangle's circumcircle holds no vertex of the link, and no vertex
across a free link edge, decided exactly) and each new triangle

- has no angle below the threshold (decided exactly, as the refinement decides its targets),
- has no obtuse angle opposite a boundary or interface edge.

So the constrained Delaunay property, the smallest angle and the nonobtuse boundary hold after
each removal as before it (checked exactly by tests/core/test_coarsen.py), and the mesh is one
the refinement would leave as it is.

The mesh stays compact: the two triangle slots and the vertex slot a removal frees are filled
with the last triangles and the last vertex, whose references are renumbered.
"""

from __future__ import annotations

import numpy as np

from .._compile import FLOATS, INT8S, INT32S, INT64, POINTS, njit
from ..kernels import fan_start
from ..predicates import incircle, orient2d
from ..topology import next_edge, prev_edge
from .lepp import angle_below
from .nonobtuse import obtuse_opposite
from .state import Param

# Stars with more triangles than this are left alone (removing their centre would make long
# thin triangles anyway); it bounds the scratch arrays.
MAX_STAR = 32


@njit(cache=True, inline="always")
def _star(tri, twin, marker, vedge, v, spokes, link):
    """The star of vertex ``v``, counter-clockwise: ``spokes[i]`` the half-edge from v in
    its i-th triangle, ``link[i]`` the far end of that spoke. Returns its number of
    triangles, or 0 when v is on the boundary, on a constrained edge, or has more than
    MAX_STAR triangles."""
    e = vedge[v]
    if e < 0:
        return 0
    start = e
    k = 0
    while True:
        if k == MAX_STAR or twin[e] < 0 or marker[e] != 0:
            return 0
        spokes[k] = e
        link[k] = tri[next_edge(e)]
        k += 1
        e = twin[prev_edge(e)]
        if e < 0:
            return 0
        if e == start:
            return k


@njit(cache=True, inline="always")
def _incircle_float(ax, ay, bx, by, cx, cy, dx, dy):
    """The incircle determinant in floating point (only to choose ears: the triangulation
    chosen is then checked exactly, see :func:`_exactly_delaunay`)."""
    adx = ax - dx
    ady = ay - dy
    bdx = bx - dx
    bdy = by - dy
    cdx = cx - dx
    cdy = cy - dy
    return ((adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
            + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady))


@njit(cache=True, inline="always")
def _ear(points, link, k, a, b, c):
    """Whether link vertices a, b, c (indices into ``link``) make a convex corner whose
    circumcircle holds no other vertex of the link inside, in floating point."""
    ax, ay, bx, by, cx, cy = _corners(points, link[a], link[b], link[c])
    if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) <= 0.0:
        return False
    for i in range(k):
        if i == a or i == b or i == c:
            continue
        w = link[i]
        if _incircle_float(ax, ay, bx, by, cx, cy, points[w, 0], points[w, 1]) > 0.0:
            return False
    return True


@njit(cache=True, inline="always")
def _corners(points, pa, pb, pc):
    """The coordinates of vertices pa, pb, pc: (ax, ay, bx, by, cx, cy)."""
    return (points[pa, 0], points[pa, 1], points[pb, 0], points[pb, 1], points[pc, 0],
            points[pc, 1])


@njit(cache=True, inline="always")
def _good_triangle(points, link, spokes, marker, k, a, b, c, cos2):
    """A new triangle (link indices a, b, c) has no angle below the threshold and no obtuse
    angle opposite a constrained link edge."""
    pa = link[a]
    pb = link[b]
    pc = link[c]
    ax, ay, bx, by, cx, cy = _corners(points, pa, pb, pc)
    if cos2 < 1.0 and (angle_below(ax, ay, bx, by, cx, cy, cos2)
                       or angle_below(bx, by, cx, cy, ax, ay, cos2)
                       or angle_below(cx, cy, ax, ay, bx, by, cos2)):
        return False
    # Its link edges (consecutive corners): one opposite an obtuse angle must be free.
    if b == (a + 1) % k and marker[next_edge(spokes[a])] != 0 and obtuse_opposite(
            points, pa, pb, pc):
        return False
    if c == (b + 1) % k and marker[next_edge(spokes[b])] != 0 and obtuse_opposite(
            points, pb, pc, pa):
        return False
    if a == (c + 1) % k and marker[next_edge(spokes[c])] != 0 and obtuse_opposite(
            points, pc, pa, pb):
        return False
    return True


@njit(cache=True, inline="always")
def _replacement(points, marker, link, spokes, k, remaining, ears, cos2):
    """The triangulation of v's link polygon (``link[:k]``, counter-clockwise) that would
    replace its star, by clipping Delaunay ears (``ears[j]``: three link indices,
    counter-clockwise, j < k - 2), each checked at once (:func:`_good_triangle`): False as
    soon as one fails, or when no ear is found."""
    n = k
    for i in range(k):
        remaining[i] = i
    j = 0
    while n > 3:
        found = -1
        for i in range(n):
            if _ear(points, link, k, remaining[(i + n - 1) % n], remaining[i],
                    remaining[(i + 1) % n]):
                found = i
                break
        if found < 0:
            return False
        ears[j, 0] = remaining[(found + n - 1) % n]
        ears[j, 1] = remaining[found]
        ears[j, 2] = remaining[(found + 1) % n]
        if not _good_triangle(points, link, spokes, marker, k, ears[j, 0], ears[j, 1],
                              ears[j, 2], cos2):
            return False
        j += 1
        for i in range(found, n - 1):
            remaining[i] = remaining[i + 1]
        n -= 1
    ears[j, 0] = remaining[0]
    ears[j, 1] = remaining[1]
    ears[j, 2] = remaining[2]
    return _good_triangle(points, link, spokes, marker, k, remaining[0], remaining[1],
                          remaining[2], cos2)


@njit(cache=True, inline="always")
def _exactly_delaunay(points, tri, twin, marker, link, spokes, k, ears):
    """The replacement, decided exactly: each new triangle counter-clockwise with no other
    vertex of the link in it or on its sides (so the ears triangulate the polygon), and each
    of its free edges locally Delaunay (its circumcircle holds neither the other triangle's
    far vertex across a diagonal, nor the far vertex across a free link edge, strictly
    inside). Locally Delaunay everywhere is constrained Delaunay."""
    for j in range(k - 2):
        pa = link[ears[j, 0]]
        pb = link[ears[j, 1]]
        pc = link[ears[j, 2]]
        ax, ay, bx, by, cx, cy = _corners(points, pa, pb, pc)
        if orient2d(ax, ay, bx, by, cx, cy) <= 0.0:
            return False
        for i in range(k):
            w = link[i]
            if w == pa or w == pb or w == pc:
                continue
            wx = points[w, 0]
            wy = points[w, 1]
            if (orient2d(ax, ay, bx, by, wx, wy) >= 0.0 and orient2d(bx, by, cx, cy, wx, wy) >= 0.0
                    and orient2d(cx, cy, ax, ay, wx, wy) >= 0.0):
                return False
        for m in range(3):
            i = ears[j, m]
            i_next = ears[j, (m + 1) % 3]
            x = -1
            if i_next == (i + 1) % k:
                outer = next_edge(spokes[i])
                g = twin[outer]
                if g >= 0 and marker[outer] == 0:
                    x = tri[prev_edge(g)]
            else:
                # A diagonal: the far vertex of the new triangle on its other side.
                for jj in range(k - 2):
                    for mm in range(3):
                        if ears[jj, mm] == i_next and ears[jj, (mm + 1) % 3] == i:
                            x = link[ears[jj, (mm + 2) % 3]]
            if x >= 0 and incircle(ax, ay, bx, by, cx, cy, points[x, 0], points[x, 1]) > 0.0:
                return False
    return True


@njit(cache=True, inline="always")
def _move_triangle(tri, twin, marker, component, vedge, s, f):
    """Move triangle slot ``s`` into the free slot ``f``, fixing the references to it."""
    for m in range(3):
        h = 3 * s + m
        w = tri[h]
        tri[3 * f + m] = w
        marker[3 * f + m] = marker[h]
        g = twin[h]
        twin[3 * f + m] = g
        if g >= 0:
            twin[g] = 3 * f + m
        if vedge[w] == h:
            vedge[w] = 3 * f + m
    component[f] = component[s]


@njit(cache=True, inline="always")
def _clear_triangle(tri, twin, marker, s):
    for m in range(3):
        tri[3 * s + m] = -1
        twin[3 * s + m] = -1
        marker[3 * s + m] = 0


@njit(cache=True, inline="always")
def _move_vertex(points, tri, twin, vedge, vertex_marker, apex, seg_apex, last, v):
    """Move vertex ``last`` into the free slot ``v``, renumbering its star. (``last`` is an
    inserted vertex: no other vertex's seg_apex names it, only input vertices are apexes.)"""
    points[v, 0] = points[last, 0]
    points[v, 1] = points[last, 1]
    vertex_marker[v] = vertex_marker[last]
    apex[v] = apex[last]
    seg_apex[v] = seg_apex[last]
    vedge[v] = vedge[last]
    e = fan_start(twin, vedge, v)
    start = e
    while True:
        tri[e] = v
        g = twin[prev_edge(e)]
        if g < 0 or g == start:
            break
        e = g
    points[last, 0] = 0.0
    points[last, 1] = 0.0
    vedge[last] = -1
    vertex_marker[last] = 0
    apex[last] = 0
    seg_apex[last] = -1


@njit(cache=True, inline="always")
def _remove(points, tri, twin, marker, component, vedge, vertex_marker, apex, seg_apex,
            n_vertices, n_triangles, v, spokes, link, k, ears, outer_twin, outer_marker,
            slots):
    """Replace the star of ``v`` (``spokes``, ``link``: k triangles) by the k - 2 triangles
    of ``ears``, then fill the freed slots (two triangles, vertex v) from the ends. Returns
    the new ``(n_vertices, n_triangles)``."""
    region = component[spokes[0] // 3]
    for i in range(k):
        outer = next_edge(spokes[i])
        outer_twin[i] = twin[outer]
        outer_marker[i] = marker[outer]
        slots[i] = spokes[i] // 3
    for j in range(k - 2):
        t = slots[j]
        component[t] = region
        for m in range(3):
            h = 3 * t + m
            a = ears[j, m]
            b = ears[j, (m + 1) % 3]
            tri[h] = link[a]
            vedge[link[a]] = h
            if b == (a + 1) % k:
                # Link edge a: it keeps its marker and its neighbour outside the star.
                g = outer_twin[a]
                twin[h] = g
                marker[h] = outer_marker[a]
                if g >= 0:
                    twin[g] = h
                continue
            # A diagonal: its twin is the same pair the other way, in another new triangle.
            marker[h] = 0
            for jj in range(k - 2):
                for mm in range(3):
                    if ears[jj, mm] == b and ears[jj, (mm + 1) % 3] == a:
                        twin[h] = 3 * slots[jj] + mm
    # Free the last two slots, the higher first (so a move never reads a freed slot).
    f_hi = max(slots[k - 2], slots[k - 1])
    f_lo = min(slots[k - 2], slots[k - 1])
    for f in (f_hi, f_lo):
        n_triangles -= 1
        if f != n_triangles:
            _move_triangle(tri, twin, marker, component, vedge, n_triangles, f)
        _clear_triangle(tri, twin, marker, n_triangles)
    n_vertices -= 1
    if v != n_vertices:
        _move_vertex(points, tri, twin, vedge, vertex_marker, apex, seg_apex, n_vertices, v)
    else:
        vedge[v] = -1
    return n_vertices, n_triangles


@njit(cache=True, inline="always")
def _removable(points, tri, twin, marker, component, vedge, v, params, component_area,
               spokes, link, remaining, ears):
    """The number of triangles of v's star when v can go (see the module's docstring), with
    ``ears`` its replacement; 0 otherwise. The cheap tests first: most vertices fail one."""
    e = vedge[v]
    if e < 0 or component_area[component[e // 3]] < np.inf:
        return 0
    k = _star(tri, twin, marker, vedge, v, spokes, link)
    if k < 3:
        return 0
    if not _replacement(points, marker, link, spokes, k, remaining, ears, params[Param.COS2]):
        return 0
    if not _exactly_delaunay(points, tri, twin, marker, link, spokes, k, ears):
        return 0
    return k


@njit(cache=True, nogil=True,
      export=(POINTS, INT32S, INT32S, INT32S, INT32S, INT32S, INT32S, INT8S, INT32S, INT64,
              INT64, INT64, FLOATS, FLOATS))
def coarsen_mesh(points, tri, twin, marker, component, vedge, vertex_marker, apex, seg_apex,
            n_vertices, n_triangles, first_inserted, params, component_area):
    """Remove every vertex from ``first_inserted`` on that can go (the module's docstring):
    each in index order, then again each vertex of the link of a removal, until none is
    left. Returns ``(n_vertices, n_triangles, n_removed)``."""
    if params[Param.MAX_AREA] < np.inf:
        # An area limit everywhere: no candidate (see the module's docstring).
        return n_vertices, n_triangles, 0
    spokes = np.empty(MAX_STAR, np.int32)
    link = np.empty(MAX_STAR, np.int32)
    remaining = np.empty(MAX_STAR, np.int32)
    ears = np.empty((MAX_STAR, 3), np.int32)
    outer_twin = np.empty(MAX_STAR, np.int32)
    outer_marker = np.empty(MAX_STAR, np.int32)
    slots = np.empty(MAX_STAR, np.int32)
    todo = np.zeros(n_vertices, np.bool_)
    todo[first_inserted:] = True
    removed = 0
    again = True
    while again:
        again = False
        v = first_inserted
        while v < n_vertices:
            if not todo[v]:
                v += 1
                continue
            todo[v] = False
            k = _removable(points, tri, twin, marker, component, vedge, v, params,
                           component_area, spokes, link, remaining, ears)
            if k == 0:
                v += 1
                continue
            for i in range(k):
                w = link[i]
                if w >= first_inserted and not todo[w]:
                    todo[w] = True
                    if w < v:
                        again = True
            last = n_vertices - 1
            n_vertices, n_triangles = _remove(
                points, tri, twin, marker, component, vedge, vertex_marker, apex, seg_apex,
                n_vertices, n_triangles, v, spokes, link, k, ears, outer_twin, outer_marker,
                slots)
            removed += 1
            # The last vertex now sits at v: look at it there (as at its own turn).
            if last != v:
                todo[v] = todo[last]
                todo[last] = False
                if todo[v]:
                    continue
            v += 1
    return n_vertices, n_triangles, removed
