"""Find the problems of a geometry that a user should see before meshing.

The mesher repairs some of these itself (duplicate vertices, crossing segments, vertices lying
on segments) and rejects others; an editor wants all of them at once, each with a place to mark
on the canvas. :func:`find_problems` returns them as a list of :class:`Problem`, never raises on
bad geometry, and uses numpy only (no Qt, no numba), so it runs on every edit.

Kinds, in the order they are reported:

- ``"zero-length-segment"``: both ends of a segment at the same place;
- ``"duplicate-vertex"``: two vertices at the same place (within a tolerance);
- ``"crossing-segments"``: two segments cross at a point inside both;
- ``"overlapping-segments"``: two collinear segments share a stretch of positive length;
- ``"vertex-on-segment"``: a vertex lies inside a segment it is not an end of;
- ``"unclosed-boundary"``: a boundary polygon has a gap (a vertex touched by an odd number
  of boundary segments);
- ``"dangling-end"``: when boundaries cannot be told from interfaces, a segment end that no
  other segment touches.

Candidate pairs come from a sweep over bounding boxes sorted by x, so the cost grows with the
number of pairs whose x ranges overlap, not with the square of the number of segments.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

# Problems of one kind beyond this many are summarised: a broken file can have thousands.
MAX_PER_KIND = 200
# Candidate pairs handled per numpy batch, to bound memory.
_BATCH = 1 << 20


@dataclass(frozen=True)
class Problem:
    """One problem: what (``kind``), a sentence for the user, and where to mark it."""

    kind: str
    message: str
    x: float
    y: float
    vertices: tuple[int, ...] = field(default=())
    segments: tuple[int, ...] = field(default=())

    @property
    def location(self) -> tuple[float, float]:
        return (self.x, self.y)


def geometry_problems(geometry, open_segment_mask=None) -> list[Problem]:
    """:func:`find_problems` of a :class:`meshcore.geometry.Geometry`."""
    return find_problems(geometry.vertices, geometry.segments,
                         open_segment_mask=open_segment_mask)


def find_problems(vertices, segments, *, open_segment_mask=None,
                  tolerance: float | None = None) -> list[Problem]:
    """All problems of the planar straight-line graph (vertices, segments).

    vertices: (n, 2) float64; segments: (m, 2) integer indices into vertices.
    open_segment_mask: (m,) bool, True for segments that may form open polylines (material
    interfaces). The others are boundary segments and must form closed polygons. When None,
    every segment end that touches no other segment is reported as a dangling end.
    tolerance: distance under which two points count as the same place; by default 1e-10
    times the size of the geometry.
    """
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    s = np.asarray(segments, dtype=np.int64).reshape(-1, 2)
    problems: list[Problem] = []
    if len(s):
        valid = ((s >= 0) & (s < len(v))).all(axis=1)
        if not valid.all():
            bad = int(np.flatnonzero(~valid)[0])
            return [Problem("bad-index", f"segment {bad} refers to a vertex that does not exist",
                            0.0, 0.0, segments=(bad,))]
    finite = np.isfinite(v).all(axis=1)
    if not finite.all():
        bad = int(np.flatnonzero(~finite)[0])
        return [Problem("non-finite", f"vertex {bad} has a non-finite coordinate", 0.0, 0.0,
                        vertices=(bad,))]
    if len(v) == 0:
        return problems
    if tolerance is None:
        extent = float(np.max(v.max(axis=0) - v.min(axis=0)))
        scale = max(extent, float(np.abs(v).max()), 1e-300)
        tolerance = 1e-10 * scale
    problems += _zero_length(v, s, tolerance)
    problems += _duplicates(v, tolerance)
    problems += _crossings(v, s, tolerance)
    problems += _vertices_on_segments(v, s, tolerance)
    problems += _open_ends(v, s, open_segment_mask)
    return problems


def _limited(kind: str, items: list[Problem], total: int) -> list[Problem]:
    if total > len(items):
        last = items[-1]
        items.append(Problem(kind, f"... and {total - len(items)} more problems of this kind",
                             last.x, last.y))
    return items


def _zero_length(v, s, tol) -> list[Problem]:
    if not len(s):
        return []
    length = np.hypot(*(v[s[:, 1]] - v[s[:, 0]]).T)
    bad = np.flatnonzero(length <= tol)
    out = [Problem("zero-length-segment",
                   f"segment {i} has zero length (both ends at {_fmt(v[s[i, 0]])})",
                   *map(float, v[s[i, 0]]), vertices=tuple(map(int, s[i])), segments=(int(i),))
           for i in bad[:MAX_PER_KIND]]
    return _limited("zero-length-segment", out, len(bad)) if out else out


def _duplicates(v, tol) -> list[Problem]:
    lo = v - tol
    hi = v + tol
    out: list[Problem] = []
    total = 0
    for i, j in _self_pairs(lo, hi):
        close = np.hypot(*(v[i] - v[j]).T) <= tol
        i, j = i[close], j[close]
        total += len(i)
        for a, b in zip(i[: MAX_PER_KIND - len(out)], j[: MAX_PER_KIND - len(out)], strict=True):
            a, b = sorted((int(a), int(b)))
            out.append(Problem("duplicate-vertex",
                               f"vertices {a} and {b} are at the same place {_fmt(v[a])}",
                               *map(float, v[a]), vertices=(a, b)))
    out.sort(key=lambda p: p.vertices)
    return _limited("duplicate-vertex", out, total) if out else out


def _crossings(v, s, tol) -> list[Problem]:
    if len(s) < 2:
        return []
    a, b = v[s[:, 0]], v[s[:, 1]]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    crossing: list[Problem] = []
    overlapping: list[Problem] = []
    n_cross = n_overlap = 0
    for i, j in _self_pairs(lo, hi):
        keep = (hi[i, 1] >= lo[j, 1]) & (hi[j, 1] >= lo[i, 1])
        # Segments that share an end vertex meet there by design.
        shared = (s[i][:, :, None] == s[j][:, None, :]).any(axis=(1, 2))
        keep &= ~shared
        i, j = i[keep], j[keep]
        if not len(i):
            continue
        p, q, r, t = a[i], b[i], a[j], b[j]
        o1 = _orient(p, q, r)
        o2 = _orient(p, q, t)
        o3 = _orient(r, t, p)
        o4 = _orient(r, t, q)
        length_i = np.hypot(*(q - p).T)
        length_j = np.hypot(*(t - r).T)
        # |orient| / length is a distance: compare it with the tolerance.
        flat_i = (np.abs(o1) <= tol * length_i) & (np.abs(o2) <= tol * length_i)
        proper = (o1 * o2 < 0) & (o3 * o4 < 0) & ~flat_i
        proper &= (np.abs(o1) > tol * length_i) & (np.abs(o2) > tol * length_i)
        proper &= (np.abs(o3) > tol * length_j) & (np.abs(o4) > tol * length_j)
        for k in np.flatnonzero(proper):
            n_cross += 1
            if len(crossing) >= MAX_PER_KIND:
                continue
            frac = o3[k] / (o3[k] - o4[k])
            x, y = p[k] + frac * (q[k] - p[k])
            si, sj = sorted((int(i[k]), int(j[k])))
            crossing.append(Problem("crossing-segments",
                                    f"segments {si} and {sj} cross at {_fmt((x, y))}",
                                    float(x), float(y), segments=(si, sj)))
        # Collinear pairs: overlapping when their projections share a stretch.
        for k in np.flatnonzero(flat_i):
            d = q[k] - p[k]
            dd = float(d @ d)
            u0 = float((r[k] - p[k]) @ d) / dd
            u1 = float((t[k] - p[k]) @ d) / dd
            lo_u, hi_u = max(0.0, min(u0, u1)), min(1.0, max(u0, u1))
            if (hi_u - lo_u) * np.sqrt(dd) <= tol:
                continue
            n_overlap += 1
            if len(overlapping) >= MAX_PER_KIND:
                continue
            x, y = p[k] + 0.5 * (lo_u + hi_u) * d
            si, sj = sorted((int(i[k]), int(j[k])))
            overlapping.append(Problem("overlapping-segments",
                                       f"segments {si} and {sj} overlap near {_fmt((x, y))}",
                                       float(x), float(y), segments=(si, sj)))
    crossing.sort(key=lambda p: p.segments)
    overlapping.sort(key=lambda p: p.segments)
    out = _limited("crossing-segments", crossing, n_cross) if crossing else []
    return out + (_limited("overlapping-segments", overlapping, n_overlap) if overlapping else [])


def _vertices_on_segments(v, s, tol) -> list[Problem]:
    if not len(s):
        return []
    a, b = v[s[:, 0]], v[s[:, 1]]
    lo, hi = np.minimum(a, b) - tol, np.maximum(a, b) + tol
    out: list[Problem] = []
    total = 0
    order = np.argsort(v[:, 0], kind="stable")
    xs = v[order, 0]
    first = np.searchsorted(xs, lo[:, 0], "left")
    last = np.searchsorted(xs, hi[:, 0], "right")
    for seg, pos in _expand_ranges(first, last):
        vert = order[pos]
        keep = (v[vert, 1] >= lo[seg, 1]) & (v[vert, 1] <= hi[seg, 1])
        keep &= (vert != s[seg, 0]) & (vert != s[seg, 1])
        seg, vert = seg[keep], vert[keep]
        if not len(seg):
            continue
        p, q, c = a[seg], b[seg], v[vert]
        d = q - p
        length = np.hypot(*d.T)
        ok = length > tol
        seg, vert, p, q, c, d, length = (x[ok] for x in (seg, vert, p, q, c, d, length))
        u = ((c - p) * d).sum(axis=1) / (length * length)
        dist = np.abs(_orient(p, q, c)) / length
        inside = (dist <= tol) & (u * length > tol) & ((1 - u) * length > tol)
        for k in np.flatnonzero(inside):
            total += 1
            if len(out) >= MAX_PER_KIND:
                continue
            i, sg = int(vert[k]), int(seg[k])
            out.append(Problem("vertex-on-segment",
                               f"vertex {i} at {_fmt(c[k])} lies on segment {sg} "
                               f"(from vertex {int(s[sg, 0])} to {int(s[sg, 1])}); "
                               "split the segment there",
                               *map(float, c[k]), vertices=(i,), segments=(sg,)))
    out.sort(key=lambda p: (p.vertices, p.segments))
    return _limited("vertex-on-segment", out, total) if out else out


def _open_ends(v, s, open_segment_mask) -> list[Problem]:
    if not len(s):
        return []
    out: list[Problem] = []
    if open_segment_mask is None:
        degree = np.bincount(s.ravel(), minlength=len(v))
        ends = np.flatnonzero(degree == 1)
        for i in ends[:MAX_PER_KIND]:
            out.append(Problem("dangling-end",
                               f"vertex {int(i)} ends a segment that no other segment continues",
                               *map(float, v[i]), vertices=(int(i),)))
        return _limited("dangling-end", out, len(ends)) if out else out
    mask = np.asarray(open_segment_mask, dtype=bool).reshape(-1)
    closed = s[~mask]
    degree = np.bincount(closed.ravel(), minlength=len(v))
    # A closed polygon touches each of its vertices with exactly two segments (or an even
    # number where polygons share a vertex); an odd count marks a gap.
    ends = np.flatnonzero(degree % 2 == 1)
    for i in ends[:MAX_PER_KIND]:
        out.append(Problem("unclosed-boundary",
                           f"the boundary is not closed at vertex {int(i)} {_fmt(v[i])}: "
                           "connect it to the polygon's other end",
                           *map(float, v[i]), vertices=(int(i),)))
    return _limited("unclosed-boundary", out, len(ends)) if out else out


def _orient(p, q, r) -> np.ndarray:
    """Twice the signed area of (p, q, r) per row; > 0 counter-clockwise (floating point)."""
    return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])


def _self_pairs(lo, hi) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Pairs (i, j), i != j, each once, of boxes whose x ranges overlap, in batches."""
    order = np.argsort(lo[:, 0], kind="stable")
    xs = lo[order, 0]
    # For the box at sorted position k, the later boxes starting before it ends.
    first = np.arange(len(order)) + 1
    last = np.searchsorted(xs, hi[order, 0], "right")
    for k, pos in _expand_ranges(first, np.maximum(last, first)):
        yield order[k], order[pos]


def _expand_ranges(first, last) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """For each owner k, the positions first[k] .. last[k]-1, as flat (owner, position)."""
    counts = last - first
    total = int(counts.sum())
    if total == 0:
        return
    cum = np.cumsum(counts)
    start = 0
    while start < len(counts):
        stop = int(np.searchsorted(cum, (cum[start - 1] if start else 0) + _BATCH, "right"))
        stop = max(stop, start + 1)
        c = counts[start:stop]
        owner = np.repeat(np.arange(start, stop), c)
        offset = np.arange(len(owner)) - np.repeat(np.cumsum(c) - c, c)
        yield owner, first[owner] + offset
        start = stop


def _fmt(point) -> str:
    return f"({float(point[0]):.6g}, {float(point[1]):.6g})"
