"""Small planar helpers for editing: projections, hit distances, a point inside a polygon.

Editing geometry only; nothing here meshes.
"""

from __future__ import annotations

import numpy as np


def project_on_segments(x: float, y: float, a: np.ndarray, b: np.ndarray):
    """Closest points of segments a -> b ((m, 2) each) to (x, y).

    Returns (distance (m,), parameter u in [0, 1] (m,), closest points (m, 2)).
    """
    p = np.array([x, y], dtype=np.float64)
    d = b - a
    dd = (d * d).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(dd > 0, ((p - a) * d).sum(axis=1) / dd, 0.0)
    u = np.clip(u, 0.0, 1.0)
    closest = a + u[:, None] * d
    return np.hypot(*(closest - p).T), u, closest


def polygon_area(points: np.ndarray) -> float:
    """Signed area of a closed polygon (k, 2): positive when counter-clockwise."""
    p = np.asarray(points, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    return 0.5 * float((p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]).sum())


def point_in_polygon(x: float, y: float, polygon: np.ndarray) -> bool:
    """Even-odd rule test of (x, y) against the closed polygon (k, 2)."""
    p = np.asarray(polygon, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    crosses = (p[:, 1] > y) != (q[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = p[:, 0] + (y - p[:, 1]) * (q[:, 0] - p[:, 0]) / (q[:, 1] - p[:, 1])
    return bool(np.count_nonzero(crosses & (xs > x)) % 2)


def interior_point(polygon: np.ndarray) -> tuple[float, float]:
    """A point well inside the simple closed polygon (k, 2), for a hole or region seed.

    Scanlines through the middle of the horizontal bands between vertex heights cut the
    polygon into inside intervals; the middle of the interval that is widest relative to its
    band (so the point stays away from all edges) is returned.
    """
    p = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    q = np.roll(p, -1, axis=0)
    levels = np.unique(p[:, 1])
    if len(levels) < 2:
        c = p.mean(axis=0)
        return float(c[0]), float(c[1])
    gaps = np.diff(levels)
    bands = np.argsort(-gaps)[:64]
    best, best_score = None, -1.0
    for band in bands:
        y = 0.5 * (levels[band] + levels[band + 1])
        crosses = (p[:, 1] > y) != (q[:, 1] > y)
        if not crosses.any():
            continue
        a, b = p[crosses], q[crosses]
        xs = np.sort(a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1]))
        widths = xs[1::2] - xs[0::2]
        i = int(np.argmax(widths))
        score = min(float(widths[i]), float(gaps[band]))
        if score > best_score:
            best_score = score
            best = (0.5 * float(xs[2 * i] + xs[2 * i + 1]), float(y))
    if best is None:
        c = p.mean(axis=0)
        return float(c[0]), float(c[1])
    return best


def points_in_domain(points: np.ndarray, vertices: np.ndarray, segments: np.ndarray,
                     boundary_mask: np.ndarray) -> np.ndarray:
    """(k,) bool: which points lie inside the domain the boundary segments (outer and hole
    boundaries, not interfaces) enclose, by the even-odd rule: inside an outer boundary and
    outside its holes. With no boundary segment every point counts as inside."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(segments, dtype=np.int64).reshape(-1, 2)[np.asarray(boundary_mask, bool)]
    if not len(s):
        return np.ones(len(p), bool)
    a, b = vertices[s[:, 0]], vertices[s[:, 1]]
    x, y = p[:, :1], p[:, 1:]
    crosses = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (
            b[None, :, 1] - a[None, :, 1])
    return np.count_nonzero(crosses & (xs > x), axis=1) % 2 == 1
