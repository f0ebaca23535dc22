"""kernels.lawson_flips, the one flip loop of legalize and legalize_new_point: stopped for room
and called again on longer arrays, it goes on exactly where it stopped."""

from __future__ import annotations

import numpy as np

from meshcore import delaunay
from meshcore.kernels import FLIPS_NEED_ROOM, flip, lawson_flips, legalize
from meshcore.predicates import incircle, orient2d
from meshcore.topology import next_edge, prev_edge


def _spoiled_triangulation(seed: int):
    """A Delaunay triangulation of random points with many interior edges flipped away (each
    flip on a convex quadrilateral, so the result is a valid triangulation that is not
    Delaunay), and every interior half-edge as a suspect."""
    rng = np.random.default_rng(seed)
    mesh = delaunay(rng.random((300, 2)))
    n = 3 * mesh.n_triangles
    points = mesh._points
    tri, twin, marker, vedge = (mesh._tri[:n].copy(), mesh._twin[:n].copy(),
                                mesh._marker[:n].copy(), mesh._vedge.copy())
    n_spoiled = 0
    for e in rng.permutation(n):
        f = twin[e]
        if f < 0 or marker[e] != 0:
            continue
        a, b, c, d = tri[e], tri[next_edge(e)], tri[prev_edge(e)], tri[prev_edge(f)]
        convex = (orient2d(*points[c], *points[d], *points[b]) > 0.0
                  and orient2d(*points[d], *points[c], *points[a]) > 0.0)
        if convex:
            flip(tri, twin, marker, vedge, e)
            n_spoiled += 1
    suspects = np.array([e for e in range(n) if twin[e] >= 0], np.int32)
    return points, tri, twin, marker, vedge, suspects, n_spoiled


def _is_delaunay(points, tri, twin) -> bool:
    for e in range(tri.shape[0]):
        f = twin[e]
        if f < 0:
            continue
        a, b, c, d = tri[e], tri[next_edge(e)], tri[prev_edge(e)], tri[prev_edge(f)]
        if incircle(*points[a], *points[b], *points[c], *points[d]) > 0.0:
            return False
    return True


def test_legalize_grown_from_tight_arrays_flips_as_with_room():
    points, tri, twin, marker, vedge, suspects, n_spoiled = _spoiled_triangulation(3)
    assert n_spoiled > 100
    runs = []
    for stack_room, log_room in ((8 * suspects.shape[0], 8 * n_spoiled + 64), (0, 2)):
        arrays = [a.copy() for a in (tri, twin, marker, vedge)]
        stack = np.concatenate([suspects, np.zeros(stack_room, np.int32)])
        log = np.zeros(log_room, np.int32)
        n_flips, stack, log, n_logged = legalize(points, *arrays, stack, suspects.shape[0], log,
                                                 0, True)
        runs.append((arrays, n_flips, log[:n_logged].copy(), n_logged, log.shape[0]))
    (roomy, n_roomy, log_roomy, logged_roomy, _), (tight, n_tight, log_tight, logged_tight,
                                                    grown_to) = runs
    assert n_roomy == n_tight > 0 and logged_roomy == logged_tight == 2 * n_roomy
    assert grown_to > 2  # the tight run grew its log (and its stack) on the way
    assert np.array_equal(log_roomy, log_tight)
    for a, b in zip(roomy, tight, strict=True):
        assert np.array_equal(a, b)
    assert _is_delaunay(points, tight[0], tight[1])


def test_lawson_flips_stops_with_its_suspect_back_on_the_stack():
    points, tri, twin, marker, vedge, suspects, _ = _spoiled_triangulation(5)
    # No room past the suspects: the first flip would push past the stack's end.
    stack = suspects.copy()
    before = [a.copy() for a in (tri, twin, marker, vedge)]
    status, n_flips, sp, n_logged = lawson_flips(points, tri, twin, marker, vedge, stack,
                                                 stack.shape[0], np.zeros(0, np.int32), 0,
                                                 True)
    assert status == FLIPS_NEED_ROOM and n_logged == 0
    # Edges that do not flip were popped before it; the one that does is on top again.
    e = stack[sp - 1]
    f = twin[e]
    a, b, c, d = tri[e], tri[next_edge(e)], tri[prev_edge(e)], tri[prev_edge(f)]
    assert incircle(*points[a], *points[b], *points[c], *points[d]) > 0.0
    assert n_flips == 0
    for a_before, a_after in zip(before, (tri, twin, marker, vedge), strict=True):
        assert np.array_equal(a_before, a_after)
