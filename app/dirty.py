"""What changed between two drawings of a layer, so that only that part of the view is
repainted (issue 15: a refinement step changes a handful of triangles, and its repaint should
cost that, not the mesh).

Pure numpy, no Qt. Two kinds of drawing:

- a path given as its points and, per point, whether it starts a subpath (app.paths):
  :func:`changed_subpaths_areas` returns the areas of the subpaths that are in one drawing
  and not in the other (as multisets). Qt fills and strokes a path in one pass, each pixel
  covered once whatever the order of the subpaths, and a dash pattern starts afresh at each
  subpath, so the pixels of two paths differ only within those bounds (plus the pen's reach);
- markers stamped one after the other at points: :func:`changed_points_areas` returns the
  areas of the points whose number of occurrences differs; the others must keep their order
  (a marker drawn over another blends with it), else the answer is "everything".

Both compare exactly: subpaths are paired by a hash of their bits and every pair is then
checked element by element, so a hash collision can only make the area larger, never miss a
change.
"""

from __future__ import annotations

import numpy as np

# Everything changed (the caller repaints the whole item).
EVERYTHING = "everything"
# Up to this many changed subpaths or points get a box each; more, one box around them all.
MAX_AREAS = 32
# Up to this many points in the two drawings together, the answer is simply every subpath or
# point of both (comparing costs more than it saves), a box each: no more than MAX_AREAS, or
# a change of one marker among 40 spread over the view repainted the box around all 40 (the
# boundary Voronoi points, at every step of a run).
SMALL = MAX_AREAS

_MIX = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9,
                 0x27D4EB2F165667C5], np.uint64)


def _bits(values: np.ndarray) -> np.ndarray:
    """The float64 values' bits as uint64, with -0.0 as 0.0 (they draw the same)."""
    values = np.ascontiguousarray(values, np.float64) + 0.0
    return values.view(np.uint64)


def _subpaths(line_to) -> tuple[np.ndarray, np.ndarray]:
    """(start index, length) of every subpath."""
    n = len(line_to)
    starts = np.flatnonzero(np.asarray(line_to) == 0)
    if n and (not len(starts) or starts[0] != 0):
        starts = np.concatenate([[0], starts])
    return starts, np.diff(np.append(starts, n))


def _subpath_hashes(x, y, line_to) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(start index, length, hash) of every subpath."""
    n = len(x)
    starts, lengths = _subpaths(line_to)
    position = np.arange(n) - np.repeat(starts, lengths)
    with np.errstate(over="ignore"):
        element = (_bits(x) * _MIX[0]) ^ (_bits(y) * _MIX[1])
        element = element * (position.astype(np.uint64) * _MIX[2] + _MIX[3])
        hashes = (np.add.reduceat(element, starts) if n else np.zeros(0, np.uint64))
        hashes = hashes ^ (lengths.astype(np.uint64) * _MIX[2])
    return starts, lengths, hashes


def _occurrence(keys: np.ndarray) -> np.ndarray:
    """For each key, how many equal keys come before it in sorted order (0, 1, ...)."""
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    first = np.ones(len(keys), bool)
    first[1:] = sorted_keys[1:] != sorted_keys[:-1]
    group_start = np.maximum.accumulate(np.where(first, np.arange(len(keys)), 0))
    occurrence = np.empty(len(keys), np.int64)
    occurrence[order] = np.arange(len(keys)) - group_start
    return occurrence


def _unique_keys(hashes: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):
        return hashes ^ (_occurrence(hashes).astype(np.uint64) * _MIX[0])


def changed_subpaths_areas(old, new) -> list:
    """Areas (x0, y0, x1, y1) around the subpaths drawn in one of two paths and not in the
    other (a list, empty when the two draw the same subpaths). ``old`` and ``new`` are
    (x, y, line_to): (n,) float64 coordinates and (n,) ints, 0 where a subpath starts."""
    (ox, oy, oc), (nx, ny, nc) = old, new
    if (len(ox) == len(nx) and np.array_equal(ox, nx) and np.array_equal(oy, ny)
            and np.array_equal(np.asarray(oc) == 0, np.asarray(nc) == 0)):
        return []
    if len(ox) + len(nx) <= SMALL:
        # Comparing costs more than it saves: every subpath of both.
        (o_start, o_len), (n_start, n_len) = _subpaths(oc), _subpaths(nc)
        return (_boxes(ox, oy, o_start, o_len, np.ones(len(o_start), bool))
                + _boxes(nx, ny, n_start, n_len, np.ones(len(n_start), bool)))
    o_start, o_len, o_hash = _subpath_hashes(ox, oy, oc)
    n_start, n_len, n_hash = _subpath_hashes(nx, ny, nc)
    _, io, jn = np.intersect1d(_unique_keys(o_hash), _unique_keys(n_hash), assume_unique=True,
                               return_indices=True)
    same_length = o_len[io] == n_len[jn]
    io, jn = io[same_length], jn[same_length]
    # Check every pair element by element.
    lengths = o_len[io]
    pair_first = (np.cumsum(lengths) - lengths).astype(np.int64)
    offset = np.arange(int(lengths.sum())) - np.repeat(pair_first, lengths)
    a = np.repeat(o_start[io], lengths) + offset
    b = np.repeat(n_start[jn], lengths) + offset
    equal = ((_bits(ox)[a] == _bits(nx)[b]) & (_bits(oy)[a] == _bits(ny)[b])
             & ((np.asarray(oc)[a] == 0) == (np.asarray(nc)[b] == 0)))
    if len(equal):
        paired = np.logical_and.reduceat(equal, pair_first)
    else:
        paired = np.zeros(0, bool)
    old_kept = np.zeros(len(o_start), bool)
    new_kept = np.zeros(len(n_start), bool)
    old_kept[io[paired]] = True
    new_kept[jn[paired]] = True
    return (_boxes(ox, oy, o_start, o_len, ~old_kept)
            + _boxes(nx, ny, n_start, n_len, ~new_kept))


def changed_points_areas(old: np.ndarray, new: np.ndarray):
    """Areas (x0, y0, x1, y1) around the points (k, 2) whose number of occurrences differs
    between ``old`` and ``new`` (a list, empty when none does), or EVERYTHING when the
    points common to both are not in the same order (markers drawn over each other would
    blend differently)."""
    old = np.ascontiguousarray(old, np.float64).reshape(-1, 2) + 0.0
    new = np.ascontiguousarray(new, np.float64).reshape(-1, 2) + 0.0
    if old.shape == new.shape and np.array_equal(old, new):
        return []
    if len(old) + len(new) <= SMALL:
        return _point_boxes(np.concatenate([old, new]))
    a, b = old.view(np.complex128).reshape(-1), new.view(np.complex128).reshape(-1)
    values = np.unique(np.concatenate([a, b]))
    in_old = np.zeros(len(values), np.int64)
    in_new = np.zeros(len(values), np.int64)
    np.add.at(in_old, np.searchsorted(values, a), 1)
    np.add.at(in_new, np.searchsorted(values, b), 1)
    differ = values[in_old != in_new]
    if not len(differ):
        return [] if np.array_equal(a, b) else EVERYTHING
    old_same, new_same = ~np.isin(a, differ), ~np.isin(b, differ)
    if not np.array_equal(a[old_same], b[new_same]):
        return EVERYTHING
    return _point_boxes(np.stack([differ.real, differ.imag], axis=1))


def _point_boxes(xy: np.ndarray) -> list:
    """A box per finite point when they are few, else one around them all."""
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy) > MAX_AREAS:
        return [points_bounds(xy[:, 0], xy[:, 1])]
    return [(float(x), float(y), float(x), float(y)) for x, y in xy]


def _boxes(x, y, starts, lengths, pick) -> list:
    """Boxes (x0, y0, x1, y1) around the picked subpaths: one each when they are few, else
    one around them all. Subpaths without a finite point draw nothing and get none."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if not pick.any():
        return []
    if np.count_nonzero(pick) > MAX_AREAS:
        mask = np.repeat(pick, lengths)
        box = points_bounds(x[mask], y[mask])
        return [] if box is None else [box]
    # Only finite points count (fmin and fmax pass over NaN).
    x = np.where(np.isfinite(x), x, np.nan)
    y = np.where(np.isfinite(y), y, np.nan)
    boxes = np.stack([np.fmin.reduceat(x, starts), np.fmin.reduceat(y, starts),
                      np.fmax.reduceat(x, starts), np.fmax.reduceat(y, starts)], axis=1)[pick]
    return [tuple(map(float, box)) for box in boxes[~np.isnan(boxes).any(axis=1)]]


def points_bounds(x: np.ndarray, y: np.ndarray):
    """(x0, y0, x1, y1) of the finite points, or None when there is none."""
    x, y = np.asarray(x), np.asarray(y)
    finite = np.isfinite(x) & np.isfinite(y)
    if not finite.any():
        return None
    x, y = x[finite], y[finite]
    return float(x.min()), float(y.min()), float(x.max()), float(y.max())

