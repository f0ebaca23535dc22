"""The compiled pass behind :func:`meshcore.quality.stage_row` (kept apart so that importing
:mod:`meshcore.quality` does not load numba)."""

from __future__ import annotations

import numpy as np

from ._compile import BOOLS, FLOAT64, FLOATS, INT8S, INT32S, INT64, POINTS, njit

# meshcore.refinement.lepp.WEDGE_DEGREES (see meshcore.quality.in_narrow_wedge).
WEDGE_DEGREES = 1.0


# nogil: a pass over millions of triangles takes a few hundred ms, which the app's GUI
# thread need not wait for (under numba's JIT; the ahead-of-time module's calls hold the GIL).
@njit(cache=True, nogil=True,
      export=(POINTS, INT32S, INT32S, INT32S, INT64, FLOAT64, FLOAT64, INT32S, INT32S, BOOLS,
              INT8S, FLOATS, FLOATS, INT8S, FLOATS, FLOATS))
def row_sums(points, tri, marker, apex, n_triangles, min_angle, obtuse_tolerance,
             previous_tri, previous_marker, unchanged, previous_kind, previous_smallest,
             previous_largest, kind, smallest_out, largest_out):
    """Per set (improvable, left alone): count, min of the smallest angles, their sum, max of
    the largest angles, their sum; then the number of boundary-obtuse triangles.

    Returns a (3, 5) float64 array: rows improvable, left alone, and [b-obtuse, 0, 0, 0, 0].
    The sets are those of :func:`meshcore.quality.left_alone`. ``obtuse_tolerance`` >= 0.

    The angle at corner k is degrees(atan2(|u x w|, u . w)) of its two edge vectors, as in
    :func:`meshcore.quality.triangle_angles`, and the results are bit for bit those of
    computing all three; but atan2 is most of the cost, so it is computed for the smallest
    and largest corners only (and for a corner between two constrained edges, which decides
    "left alone"), found by comparing the (dot, |cross|) pairs directly, see _surely_below.
    Where two angles are too close to order that way (0.07% of the triangles of a refined
    mesh) all three are computed.

    Per-triangle values: with ``kind`` (int8, n_triangles long; empty: not wanted) each
    triangle's set (0 or 1, plus 2 when boundary-obtuse), smallest and largest angle are
    written out. A triangle t below ``len(previous_kind)`` whose corners and half-edge markers
    equal ``previous_tri`` and ``previous_marker`` there, and whose corners (and their narrow
    apexes, whose points the wedge test reads) are ``unchanged`` (the same point and apex
    as then; ``unchanged`` empty: all of them), takes its values from the previous arrays
    instead of computing them: the
    caller passes the arrays of an earlier pass at the same min_angle (a refinement's earlier
    stage), so those values are the ones a fresh computation gives, and the sums, added in
    the same order, are the same to the last bit.
    """
    out = np.zeros((3, 5))
    out[0, 1] = np.inf
    out[1, 1] = np.inf
    out[0, 3] = -np.inf
    out[1, 3] = -np.inf
    dots = np.empty(3)
    crosses = np.empty(3)
    angles = np.empty(3)
    n_previous = previous_kind.shape[0]
    keep = kind.shape[0] > 0
    for t in range(n_triangles):
        if (t < n_previous and tri[3 * t] == previous_tri[3 * t]
                and tri[3 * t + 1] == previous_tri[3 * t + 1]
                and tri[3 * t + 2] == previous_tri[3 * t + 2]
                and marker[3 * t] == previous_marker[3 * t]
                and marker[3 * t + 1] == previous_marker[3 * t + 1]
                and marker[3 * t + 2] == previous_marker[3 * t + 2]
                and _corners_unchanged(tri, apex, unchanged, t)):
            row = previous_kind[t] & 1
            obtuse = previous_kind[t] >= 2
            smallest = previous_smallest[t]
            largest = previous_largest[t]
        else:
            stuck, obtuse, smallest, largest = _triangle_values(
                points, tri, marker, apex, t, min_angle, obtuse_tolerance, dots, crosses,
                angles)
            row = 1 if stuck else 0
        if keep:
            kind[t] = row + (2 if obtuse else 0)
            smallest_out[t] = smallest
            largest_out[t] = largest
        out[row, 0] += 1
        out[row, 1] = min(out[row, 1], smallest)
        out[row, 2] += smallest
        out[row, 3] = max(out[row, 3], largest)
        out[row, 4] += largest
        if obtuse:
            out[2, 0] += 1
    return out


@njit(cache=True, inline="always")
def _corners_unchanged(tri, apex, unchanged, t):
    """Triangle t's corners, and the narrow apexes they belong to, are ``unchanged``; an
    empty ``unchanged``: every vertex of the previous mesh is (the caller checked), and a
    slot whose corners are the previous ones has only such vertices."""
    if unchanged.shape[0] == 0:
        return True
    for k in range(3):
        v = tri[3 * t + k]
        if not unchanged[v]:
            return False
        a = apex[v]
        owner = a if a >= 0 else (-2 - a if a <= -2 else -1)
        if owner >= 0 and not unchanged[owner]:
            return False
    return True


@njit(cache=True, inline="always")
def _triangle_values(points, tri, marker, apex, t, min_angle, obtuse_tolerance, dots, crosses,
                     angles):
    """(left alone, boundary-obtuse, smallest angle, largest angle) of triangle t, for
    row_sums (``dots``, ``crosses``, ``angles``: scratch arrays of 3)."""
    for k in range(3):
        o = tri[3 * t + k]
        p = tri[3 * t + (k + 1) % 3]
        q = tri[3 * t + (k + 2) % 3]
        ux = points[p, 0] - points[o, 0]
        uy = points[p, 1] - points[o, 1]
        wx = points[q, 0] - points[o, 0]
        wy = points[q, 1] - points[o, 1]
        dots[k] = ux * wx + uy * wy
        crosses[k] = abs(ux * wy - uy * wx)
        angles[k] = np.nan
    below01, sure01 = _surely_below(dots, crosses, 0, 1)
    below12, sure12 = _surely_below(dots, crosses, 1, 2)
    below02, sure02 = _surely_below(dots, crosses, 0, 2)
    if sure01 and sure12 and sure02:
        if below01 and below02:
            lo = 0
        elif not below01 and below12:
            lo = 1
        else:
            lo = 2
        if not below01 and not below02:
            hi = 0
        elif below01 and not below12:
            hi = 1
        else:
            hi = 2
        angles[lo] = np.degrees(np.arctan2(crosses[lo], dots[lo]))
        angles[hi] = np.degrees(np.arctan2(crosses[hi], dots[hi]))
        smallest = angles[lo]
        largest = angles[hi]
    else:
        for k in range(3):
            angles[k] = np.degrees(np.arctan2(crosses[k], dots[k]))
        smallest = min(angles[0], angles[1], angles[2])
        largest = max(angles[0], angles[1], angles[2])
    stuck = False
    obtuse = False
    for k in range(3):
        if marker[3 * t + k] != 0 and marker[3 * t + (k + 2) % 3] != 0:
            if np.isnan(angles[k]):
                angles[k] = np.degrees(np.arctan2(crosses[k], dots[k]))
            if angles[k] < min_angle:
                stuck = True
        # The corner opposite edge k is k + 2. Its edge lengths are only needed when
        # the edge is constrained and the angle not acute (the tolerance is >= 0).
        c = (k + 2) % 3
        if marker[3 * t + k] != 0 and dots[c] < 0.0:
            o = tri[3 * t + c]
            p = tri[3 * t + (c + 1) % 3]
            q = tri[3 * t + (c + 2) % 3]
            norm = (np.hypot(points[p, 0] - points[o, 0], points[p, 1] - points[o, 1])
                    * np.hypot(points[q, 0] - points[o, 0], points[q, 1] - points[o, 1]))
            if dots[c] < -obtuse_tolerance * norm:
                obtuse = True
    if smallest < min_angle and not stuck:
        shortest = 0
        shortest_length = np.inf
        for k in range(3):
            o = tri[3 * t + k]
            p = tri[3 * t + (k + 1) % 3]
            ux = points[p, 0] - points[o, 0]
            uy = points[p, 1] - points[o, 1]
            length = ux * ux + uy * uy
            if length < shortest_length:
                shortest_length = length
                shortest = k
        a = apex[tri[3 * t + shortest]]
        b = apex[tri[3 * t + (shortest + 1) % 3]]
        if marker[3 * t + shortest] == 0 and a >= 0 and a == b:
            stuck = True
        elif marker[3 * t + shortest] != 0 and _in_narrow_wedge(points, tri, apex, t,
                                                             min(WEDGE_DEGREES, min_angle)):
            stuck = True
    return stuck, obtuse, smallest, largest


@njit(cache=True)
def _in_narrow_wedge(points, tri, apex, t, wedge_degrees):
    """meshcore.quality.in_narrow_wedge for triangle ``t``, in the same floating point."""
    owner = -1
    for k in range(3):
        a = apex[tri[3 * t + k]]
        o = a if a >= 0 else (-2 - a if a <= -2 else -1)
        if o < 0 or (k > 0 and o != owner):
            return False
        owner = o
    for k in range(3):
        v = tri[3 * t + k]
        w = tri[3 * t + (k + 1) % 3]
        if v == owner:
            return False
        ux = points[v, 0] - points[owner, 0]
        uy = points[v, 1] - points[owner, 1]
        wx = points[w, 0] - points[owner, 0]
        wy = points[w, 1] - points[owner, 1]
        if not np.degrees(np.arctan2(abs(ux * wy - uy * wx), ux * wx + uy * wy)) < wedge_degrees:
            return False
    return True


@njit(cache=True, inline="always")
def _surely_below(dots, crosses, i, j):
    """(is the angle at corner i below that at j, is that sure), from (dot, |cross|) alone.

    With x = dot and y = |cross| >= 0 the angle is atan2(y, x) in [0, pi], and for two such
    angles sin(theta_j - theta_i) = (x_i y_j - y_i x_j) / (r_i r_j). When the computed
    numerator d exceeds 1e-12 (|x_i| + y_i)(|x_j| + y_j) in magnitude, its rounding error
    (under 4e-16 of that) cannot flip its sign, and the angles differ by more than 1e-12 rad
    (the L1 norms bound r_i r_j): thousands of times the error of atan2 and of the degrees,
    so the computed angles are in the same strict order. Otherwise (near-equal angles, a
    degenerate triangle, overflow to inf or NaN) it says it is not sure.
    """
    d = dots[i] * crosses[j] - crosses[i] * dots[j]
    margin = 1e-12 * (abs(dots[i]) + crosses[i]) * (abs(dots[j]) + crosses[j])
    return d > margin, abs(d) > margin
