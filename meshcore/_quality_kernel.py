"""The compiled pass behind :func:`meshcore.quality.stage_row` (kept apart so that importing
:mod:`meshcore.quality` does not load numba)."""

from __future__ import annotations

import numpy as np

from .jit import njit


@njit(cache=True)
def row_sums(points, tri, mk, apex, n_triangles, min_angle, obtuse_tolerance):
    """Per set (improvable, left alone): count, min of the smallest angles, their sum, max of
    the largest angles, their sum; then the number of boundary-obtuse triangles.

    Returns a (3, 5) float64 array: rows improvable, left alone, and [b-obtuse, 0, 0, 0, 0].
    The sets are those of :func:`meshcore.quality.left_alone`."""
    out = np.zeros((3, 5))
    out[0, 1] = np.inf
    out[1, 1] = np.inf
    out[0, 3] = -np.inf
    out[1, 3] = -np.inf
    angles = np.empty(3)
    dots = np.empty(3)
    norms = np.empty(3)
    lengths = np.empty(3)
    for t in range(n_triangles):
        for k in range(3):
            o = tri[3 * t + k]
            p = tri[3 * t + (k + 1) % 3]
            q = tri[3 * t + (k + 2) % 3]
            ux = points[p, 0] - points[o, 0]
            uy = points[p, 1] - points[o, 1]
            wx = points[q, 0] - points[o, 0]
            wy = points[q, 1] - points[o, 1]
            dot = ux * wx + uy * wy
            angles[k] = np.degrees(np.arctan2(abs(ux * wy - uy * wx), dot))
            dots[k] = dot
            norms[k] = np.hypot(ux, uy) * np.hypot(wx, wy)
            lengths[k] = ux * ux + uy * uy
        any_small = False
        stuck = False
        obtuse = False
        for k in range(3):
            small = angles[k] < min_angle
            any_small = any_small or small
            if small and mk[3 * t + k] != 0 and mk[3 * t + (k + 2) % 3] != 0:
                stuck = True
            # The corner opposite edge k is k + 2.
            c = (k + 2) % 3
            if mk[3 * t + k] != 0 and dots[c] < -obtuse_tolerance * norms[c]:
                obtuse = True
        if any_small and not stuck:
            shortest = 0
            for k in range(1, 3):
                if lengths[k] < lengths[shortest]:
                    shortest = k
            a = apex[tri[3 * t + shortest]]
            b = apex[tri[3 * t + (shortest + 1) % 3]]
            if mk[3 * t + shortest] == 0 and a >= 0 and a == b:
                stuck = True
        row = 1 if stuck else 0
        smallest = min(angles[0], angles[1], angles[2])
        largest = max(angles[0], angles[1], angles[2])
        out[row, 0] += 1
        out[row, 1] = min(out[row, 1], smallest)
        out[row, 2] += smallest
        out[row, 3] = max(out[row, 3], largest)
        out[row, 4] += largest
        if obtuse:
            out[2, 0] += 1
    return out
