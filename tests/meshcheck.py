"""An independent checker of mesh invariants, in exact rational arithmetic.

Every core test calls :func:`check_mesh`. It relies on nothing in meshcore but the public
arrays: orientation and the Delaunay conditions are evaluated with ``fractions.Fraction``
(every double is a rational, so this is exact), not with the predicates under test.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

# meshcore.refinement.lepp.WEDGE_DEGREES: inside input angles narrower than this, triangles whose
# shortest edge is constrained are left alone.
WEDGE_DEGREES = 1.0


def _frac_points(points):
    return [(Fraction(float(x)), Fraction(float(y))) for x, y in points]


def orient_exact(a, b, c) -> int:
    d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (d > 0) - (d < 0)


def incircle_exact(a, b, c, d) -> int:
    rows = []
    for p in (a, b, c):
        dx, dy = p[0] - d[0], p[1] - d[1]
        rows.append((dx, dy, dx * dx + dy * dy))
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = rows
    det = (a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0))
    return (det > 0) - (det < 0)


def check_mesh(mesh, *, delaunay: str | None = "constrained", area: float | None = None,
               segments=None, points=None, rel_area_tol: float = 1e-9,
               segment_tol: float = 1e-12):
    """Assert every invariant of ``mesh``.

    - the structural invariants (``mesh.validate()``), and, independently, counter-clockwise
      triangles and symmetric twins;
    - ``delaunay="constrained"``: every free interior edge is locally Delaunay (equivalent to
      constrained Delaunay); ``"true"``: constrained interior edges too;
    - ``area``: the triangles' total area equals it;
    - ``segments`` given as a list of coordinate pairs ((x0, y0), (x1, y1)): each is covered
      by a chain of constrained mesh edges between its ends. The vertices of the chain are
      those exactly on the segment, or, since a midpoint computed in floating point can miss
      the line by an ulp, within a relative ``segment_tol`` of it (0 for an unrefined CDT).
    - ``points``: every one of these coordinates is a mesh vertex.
    """
    mesh.validate()
    pts = _frac_points(mesh.points)
    tris = mesh.triangles
    for t, (i, j, k) in enumerate(tris):
        assert orient_exact(pts[i], pts[j], pts[k]) > 0, f"triangle {t} is not counter-clockwise"
    twins = mesh.twins
    markers = mesh.markers
    n_e = len(twins)
    for e in range(n_e):
        f = int(twins[e])
        if f < 0:
            assert markers[e] != 0, f"boundary half-edge {e} is not constrained"
            continue
        assert twins[f] == e
        if delaunay is None or f < e:
            continue
        if delaunay == "constrained" and markers[e] != 0:
            continue
        t, u = e // 3, f // 3
        a, b, c = (pts[v] for v in tris[t])
        d = pts[tris[u][(f % 3 + 2) % 3]]
        assert incircle_exact(a, b, c, d) <= 0, (
            f"edge {e} of triangle {t} is not locally Delaunay")
    if area is not None:
        got = mesh.area()
        assert abs(got - area) <= rel_area_tol * max(1.0, abs(area)), (got, area)
    if points is not None:
        have = {(float(x), float(y)) for x, y in mesh.points}
        for p in points:
            assert (float(p[0]), float(p[1])) in have, f"input point {p} is not a mesh vertex"
    if segments is not None:
        _check_segments(mesh, pts, segments, Fraction(segment_tol))


def _check_segments(mesh, pts, segments, tol):
    index = {p: v for v, p in enumerate(pts)}
    constrained = set()
    seg = mesh.segments
    for u, w in seg:
        constrained.add((int(u), int(w)))
        constrained.add((int(w), int(u)))
    for (x0, y0), (x1, y1) in segments:
        a = (Fraction(float(x0)), Fraction(float(y0)))
        b = (Fraction(float(x1)), Fraction(float(y1)))
        assert a in index and b in index, f"segment end {a} or {b} is not a vertex"
        # The mesh vertices exactly on the segment, ordered along it.
        on = []
        lo_x, hi_x = min(a[0], b[0]), max(a[0], b[0])
        lo_y, hi_y = min(a[1], b[1]), max(a[1], b[1])
        for v, p in enumerate(pts):
            cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            length2 = (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2
            slack_x = tol * (hi_x - lo_x + hi_y - lo_y)
            inside_box = (lo_x - slack_x <= p[0] <= hi_x + slack_x
                          and lo_y - slack_x <= p[1] <= hi_y + slack_x)
            if inside_box and abs(cross) <= tol * length2:
                t = (p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1])
                on.append((t, v))
        on.sort()
        chain = [v for _, v in on]
        assert chain[0] == index[a] and chain[-1] == index[b]
        for u, w in zip(chain[:-1], chain[1:], strict=False):
            assert (u, w) in constrained, f"segment {a}-{b} is not covered between {u} and {w}"


def check_min_edge(mesh, input_vertices, snap: float = 1e-10):
    """Assert that no mesh edge is shorter than the snapping tolerance (``snap`` times the
    input's bounding box diagonal; 1e-10 is meshcore's default): neither the repairs nor the
    refinement may make one."""
    v = np.asarray(input_vertices, dtype=np.float64).reshape(-1, 2)
    span = v.max(axis=0) - v.min(axis=0)
    tol = snap * float(np.hypot(span[0], span[1]))
    p, t = np.asarray(mesh.points), np.asarray(mesh.triangles)
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    shortest = float(np.hypot(*(p[edges[:, 0]] - p[edges[:, 1]]).T).min())
    assert shortest >= tol, f"a mesh edge is {shortest:.3g} long, below the tolerance {tol:.3g}"


def polygon_area(coords) -> float:
    c = np.asarray(coords, float)
    x, y = c[:, 0], c[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def cos2_threshold(min_angle: float) -> Fraction:
    """cos^2 of the angle threshold, as the refinement defines it (exactly 3/4 at 30 degrees)."""
    import math

    if min_angle == 30.0:
        return Fraction(3, 4)
    return Fraction(math.cos(math.radians(min_angle)) ** 2)


def _in_narrow_wedge(pts, tri, apex, cos2) -> bool:
    """Exactly: the three corners belong to one narrow apex A (its mark, or ``-2 - A`` for a
    far end of its segments), none is A, and each two are below the angle of ``cos2`` as
    seen from A (meshcore.refinement.lepp.in_narrow_wedge)."""
    owners = {int(apex[v]) if apex[v] >= 0 else (-2 - int(apex[v]) if apex[v] <= -2 else -1)
              for v in tri}
    if len(owners) != 1:
        return False
    owner = owners.pop()
    if owner < 0 or owner in (int(v) for v in tri):
        return False
    o = pts[owner]
    for k in range(3):
        b, c = pts[tri[k]], pts[tri[(k + 1) % 3]]
        ux, uy, wx, wy = b[0] - o[0], b[1] - o[1], c[0] - o[0], c[1] - o[1]
        dot = ux * wx + uy * wy
        if not (dot > 0 and dot * dot > cos2 * (ux * ux + uy * uy) * (wx * wx + wy * wy)):
            return False
    return True


def check_quality(mesh, min_angle: float, max_area: float | None = None,
                  region_max_area: dict | None = None):
    """Assert, exactly, that every triangle with an angle below ``min_angle`` is one the
    refinement must leave alone, and that no triangle's area exceeds its limit (``max_area``,
    ``region_max_area`` by material id, and the mesh's own limit per component).

    Left alone are triangles with a boundary-constrained angle below the threshold (both of
    the triangle's edges at that corner constrained) and triangles whose shortest edge spans
    a narrow input angle: a free edge between two vertices on segments of the same narrow
    apex (``mesh.vertex_apex``), or a constrained one of a triangle inside an input angle
    below WEDGE_DEGREES (see :func:`_in_narrow_wedge`). Returns the number of triangles
    left alone."""
    pts = _frac_points(mesh.points)
    markers = mesh.triangle_edge_markers()
    cos2 = cos2_threshold(min_angle)
    wedge_cos2 = Fraction(max(float(cos2), math.cos(math.radians(WEDGE_DEGREES)) ** 2))
    exempt = 0
    limits = dict(region_max_area or {})
    apex = mesh.vertex_apex
    for t, tri in enumerate(mesh.triangles):
        p = [pts[v] for v in tri]
        lengths = [(p[(k + 1) % 3][0] - p[k][0]) ** 2 + (p[(k + 1) % 3][1] - p[k][1]) ** 2
                   for k in range(3)]
        k_short = min(range(3), key=lambda k: (float(lengths[k]), k))
        a, b = apex[tri[k_short]], apex[tri[(k_short + 1) % 3]]
        spans = markers[t, k_short] == 0 and a >= 0 and a == b
        if markers[t, k_short] != 0:
            spans = _in_narrow_wedge(pts, tri, apex, wedge_cos2)
        small = []
        for k in range(3):
            a, b, c = p[k], p[(k + 1) % 3], p[(k + 2) % 3]
            ux, uy, wx, wy = b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]
            dot = ux * wx + uy * wy
            below = dot > 0 and dot * dot > cos2 * (ux * ux + uy * uy) * (wx * wx + wy * wy)
            if below:
                # Edges at corner k: edge k (from vertex k) and edge k-1 (into vertex k).
                small.append((k, markers[t, k] != 0 and markers[t, (k + 2) % 3] != 0))
        if small:
            if spans or any(constrained for _, constrained in small):
                exempt += 1
            else:
                raise AssertionError(
                    f"triangle {t} has an improvable angle below {min_angle} at corner "
                    f"{small[0][0]}: {[tuple(map(float, q)) for q in p]}")
        limit = min(max_area if max_area is not None else float("inf"),
                    limits.get(int(mesh.regions[t]), float("inf")))
        if limit < float("inf"):
            area2 = ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                     - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]))
            assert area2 / 2 <= Fraction(limit), f"triangle {t} is larger than {limit}"
    return exempt


def _circumcentre(a, b, c):
    bx, by = b[0] - a[0], b[1] - a[1]
    cx, cy = c[0] - a[0], c[1] - a[1]
    d = 2 * (bx * cy - by * cx)
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    return (a[0] + (cy * b2 - by * c2) / d, a[1] + (bx * c2 - cx * b2) / d)


def check_nonobtuse(mesh):
    """Assert, exactly, the three properties of the final mesh (the paper's Definition 7):

    - no angle above 90 degrees lies opposite a boundary or interface edge;
    - the mesh is a true Delaunay triangulation (every interior edge, constrained or not,
      locally Delaunay), which follows from the first property and is checked on its own;
    - the Voronoi point (circumcentre) of every boundary triangle lies in that triangle's own
      region: found by an exact walk from the triangle that never crosses a constrained edge.
    """
    check_mesh(mesh, delaunay="true")
    pts = _frac_points(mesh.points)
    tris = mesh.triangles
    markers = mesh.triangle_edge_markers()
    twins = mesh.twins
    for t, tri in enumerate(tris):
        p = [pts[v] for v in tri]
        for k in range(3):
            if markers[t, k] == 0:
                continue
            a, b, c = p[k], p[(k + 1) % 3], p[(k + 2) % 3]
            dot = (a[0] - c[0]) * (b[0] - c[0]) + (a[1] - c[1]) * (b[1] - c[1])
            assert dot >= 0, f"triangle {t}: obtuse angle opposite constrained edge {k}"
        if not markers[t].any():
            continue
        centre = _circumcentre(*p)
        u = t
        for _ in range(len(tris) + 1):
            q = [pts[v] for v in tris[u]]
            out = [k for k in range(3) if orient_exact(q[k], q[(k + 1) % 3], centre) < 0]
            if not out:
                break
            k = out[0]
            e = 3 * u + k
            assert markers[u, k] == 0 and twins[e] >= 0, (
                f"the Voronoi point of boundary triangle {t} lies beyond a constrained edge")
            u = int(twins[e]) // 3
        else:
            raise AssertionError(f"the walk from triangle {t} to its Voronoi point did not end")
        assert mesh.regions[u] == mesh.regions[t]
