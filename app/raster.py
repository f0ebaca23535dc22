"""A compiled rasteriser for the dense mesh layers (fills and edges), into premultiplied
ARGB images the size of the view (no Qt here: the canvas item that shows them is in
:mod:`app.layers`).

Qt strokes and fills a mesh through its painter paths: at 1e5 triangles that costs tens of
milliseconds per paint and as much again to build the paths, at 1e6 about a second. Here one
pass over the triangles writes the pixels straight into a numpy image, and a region of it
(the part a refinement step changed) can be redrawn alone, with the same pixels as a whole
redraw: every decision about a pixel depends only on the mesh and the view transform, never
on the region being redrawn, so a clipped redraw writes exactly what the full one writes
there.

Rules (those of Qt's aliased raster engine, which drew these layers before):

- a triangle covers the pixels whose centres lie inside it. A centre exactly on an edge
  belongs to one of the two triangles beside it: the edge's function is evaluated with its
  two ends in a fixed order (lower vertex id first), so both triangles get the same number,
  and the tie goes to the triangle that runs along the edge in that order. Fills of adjacent
  triangles therefore never overlap nor leave gaps, and a translucent fill blends once;
- an edge is a one-pixel line through the pixels it crosses along its major axis, from the
  pixel holding one end to the pixel holding the other (so even an edge shorter than a pixel
  shows one pixel, as Qt's cosmetic pen shows it), computed from its ends in vertex-id
  order, whichever triangle draws it;
- colours are premultiplied (B, G, R, A) bytes, blended "source over".

Device coordinates are ``x' = sx * x + ox``, ``y' = sy * y + oy`` (an axis-aligned view),
computed once per vertex (:func:`device_coordinates`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def premultiplied(rgb: str | tuple, alpha: int) -> np.ndarray:
    """(4,) uint8 (B, G, R, A) premultiplied: the bytes of a Qt ARGB32_Premultiplied pixel on
    a little-endian machine. ``rgb`` "#rrggbb" or (r, g, b)."""
    if isinstance(rgb, str):
        text = rgb.lstrip("#")
        rgb = tuple(int(text[i: i + 2], 16) for i in (0, 2, 4))
    r, g, b = (int(c) for c in rgb)
    a = int(alpha)
    # Qt's qPremultiply: (c * a + 127) / 255 in integers (close to; exact for a = 255, 0).
    return np.array([(b * a + 127) // 255, (g * a + 127) // 255, (r * a + 127) // 255, a],
                    np.uint8)


@njit(cache=True, inline="always")
def _pixels(image):
    """The (h, w, 4) uint8 image as (h, w) uint32 pixels (B, G, R, A from the low byte up, on a
    little-endian machine): a pixel is read, tested and written as one word."""
    return image.reshape(-1).view(np.uint32).reshape(image.shape[0], image.shape[1])


@njit(cache=True, inline="always")
def _packed(colour):
    """(4,) uint8 (B, G, R, A) as the uint32 pixel of _pixels."""
    return np.uint32(np.uint32(colour[0]) | (np.uint32(colour[1]) << np.uint32(8))
                     | (np.uint32(colour[2]) << np.uint32(16))
                     | (np.uint32(colour[3]) << np.uint32(24)))


_LANES = np.uint64(0x00FF00FF00FF00FF)


@njit(cache=True, inline="always")
def _blend(pixels, j, i, colour, alpha):
    """Source over: dst = src + dst (255 - src alpha) / 255 per channel, rounded to nearest
    (Qt's qt_div_255 trick, exact for these products); ``colour`` packed (_packed), ``alpha``
    its alpha. A pixel nothing covers yet (all zero) just takes the colour: fills never
    overlap, so that is most of them. The four channels are spread into 16-bit lanes of one
    word and computed together: a lane's products stay below 2**16 (at most 255 * 255 + 128
    + 254), so no carry crosses into the next, and each lane gets the one-channel result; the
    sum with the source cannot pass 255 in a channel (premultiplied: a channel is at most
    its alpha)."""
    old = pixels[j, i]
    if old == 0:
        pixels[j, i] = colour
        return
    inv = np.uint64(255 - alpha)
    d = np.uint64(old)
    lanes = ((d & np.uint64(0xFF)) | ((d & np.uint64(0xFF00)) << np.uint64(8))
             | ((d & np.uint64(0xFF0000)) << np.uint64(16))
             | ((d & np.uint64(0xFF000000)) << np.uint64(24)))
    x = lanes * inv + np.uint64(0x0080008000800080)
    x = ((x + ((x >> np.uint64(8)) & _LANES)) >> np.uint64(8)) & _LANES
    packed = ((x & np.uint64(0xFF)) | ((x >> np.uint64(8)) & np.uint64(0xFF00))
              | ((x >> np.uint64(16)) & np.uint64(0xFF0000))
              | ((x >> np.uint64(24)) & np.uint64(0xFF000000)))
    pixels[j, i] = np.uint32(packed + np.uint64(colour))


@njit(cache=True, inline="always")
def _edge_value(ax, ay, bx, by, px, py):
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


def device_coordinates(points: np.ndarray, sx: float, sy: float, ox: float,
                       oy: float) -> tuple[np.ndarray, np.ndarray]:
    """(x', y') of every point, (n,) float64 each: the only place device coordinates are
    computed, so every triangle and edge sees the same numbers for a vertex."""
    return sx * points[:, 0] + ox, sy * points[:, 1] + oy


@njit(cache=True, inline="always")
def _inside(w, forward):
    """A pixel centre with edge value w (ends in vertex-id order) is on the triangle's
    side: strictly, or on the edge when the triangle runs along it in that order."""
    return w >= 0.0 if forward else w < 0.0


@njit(cache=True, nogil=True)
def fill_triangles(image, xs, ys, triangles, colour_index, palette, x0, y0, x1, y1):
    """Fill each triangle t with ``palette[colour_index[t]]`` (none where the index is
    negative), writing only pixels with x0 <= i < x1, y0 <= j < y1; ``xs``, ``ys`` the
    vertices' device coordinates (device_coordinates). Returns the number of triangles
    that touched the clip rectangle."""
    height, width = image.shape[0], image.shape[1]
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, width), min(y1, height)
    if x0 >= x1 or y0 >= y1:
        return 0
    pixels = _pixels(image)
    packed = np.empty(len(palette), np.uint32)
    for c in range(len(palette)):
        packed[c] = _packed(palette[c])
    touched = 0
    for t in range(len(triangles)):
        c = colour_index[t]
        if c < 0:
            continue
        va, vb, vc = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        ax, ay, bx, by, cx, cy = xs[va], ys[va], xs[vb], ys[vb], xs[vc], ys[vc]
        lo_x = min(ax, min(bx, cx))
        hi_x = max(ax, max(bx, cx))
        lo_y = min(ay, min(by, cy))
        hi_y = max(ay, max(by, cy))
        # Pixel centres i + 0.5 in [lo, hi]; compared as floats first (no int overflow far
        # off screen, NaN falls out).
        if not (hi_x - 0.5 >= x0 and lo_x - 0.5 < x1 and hi_y - 0.5 >= y0
                and lo_y - 0.5 < y1):
            continue
        i_lo = max(x0, int(math.ceil(lo_x - 0.5)))
        i_hi = min(x1 - 1, int(math.floor(hi_x - 0.5)))
        j_lo = max(y0, int(math.ceil(lo_y - 0.5)))
        j_hi = min(y1 - 1, int(math.floor(hi_y - 0.5)))
        if i_lo > i_hi or j_lo > j_hi:
            continue
        area = _edge_value(ax, ay, bx, by, cx, cy)
        if not area != 0.0:
            continue
        if area < 0.0:
            # Mirror the order so the interior lies where every edge function is positive.
            bx, by, cx, cy = cx, cy, bx, by
            vb, vc = vc, vb
        touched += 1
        colour = packed[c]
        alpha = palette[c, 3]
        # Per edge: its ends in vertex-id order, and whether this triangle runs that way.
        f0, f1, f2 = va < vb, vb < vc, vc < va
        p0x, p0y, q0x, q0y = (ax, ay, bx, by) if f0 else (bx, by, ax, ay)
        p1x, p1y, q1x, q1y = (bx, by, cx, cy) if f1 else (cx, cy, bx, by)
        p2x, p2y, q2x, q2y = (cx, cy, ax, ay) if f2 else (ax, ay, cx, cy)
        for j in range(j_lo, j_hi + 1):
            py = j + 0.5
            for i in range(i_lo, i_hi + 1):
                px = i + 0.5
                if (_inside(_edge_value(p0x, p0y, q0x, q0y, px, py), f0)
                        and _inside(_edge_value(p1x, p1y, q1x, q1y, px, py), f1)
                        and _inside(_edge_value(p2x, p2y, q2x, q2y, px, py), f2)):
                    _blend(pixels, j, i, colour, alpha)
    return touched


@njit(cache=True, inline="always")
def _line(pixels, ax, ay, bx, by, colour, alpha, x0, y0, x1, y1):
    """One-pixel line from (ax, ay) to (bx, by), clipped to [x0, x1) x [y0, y1)."""
    dx = bx - ax
    dy = by - ay
    if abs(dx) >= abs(dy):
        lo, hi = min(ax, bx), max(ax, bx)
        i_lo = max(x0, int(math.floor(lo)))
        i_hi = min(x1 - 1, int(math.floor(hi)))
        for i in range(i_lo, i_hi + 1):
            xc = min(max(i + 0.5, lo), hi)
            y = ay + (xc - ax) * dy / dx if dx != 0.0 else ay
            j = int(math.floor(y))
            if y0 <= j < y1:
                _blend(pixels, j, i, colour, alpha)
    else:
        lo, hi = min(ay, by), max(ay, by)
        j_lo = max(y0, int(math.floor(lo)))
        j_hi = min(y1 - 1, int(math.floor(hi)))
        for j in range(j_lo, j_hi + 1):
            yc = min(max(j + 0.5, lo), hi)
            x = ax + (yc - ay) * dx / dy
            i = int(math.floor(x))
            if x0 <= i < x1:
                _blend(pixels, j, i, colour, alpha)


@njit(cache=True, inline="always")
def _triangle_edges(pixels, xs, ys, triangles, twins, t, mask, rim_only, colour, alpha, x0, y0,
                    x1, y1):
    """The edges of triangle t that draw_edges draws (each from its lower vertex, so a line's
    pixels do not depend on which side drew it); returns how many (clip or not)."""
    drawn = 0
    for k in range(3):
        e = 3 * t + k
        twin = twins[e]
        if rim_only:
            if twin >= 0 and mask[twin // 3]:
                continue
        elif twin >= 0 and twin < e:
            continue
        u = triangles[t, k]
        v = triangles[t, k + 1 if k < 2 else 0]
        if v < u:
            u, v = v, u
        ax, ay, bx, by = xs[u], ys[u], xs[v], ys[v]
        drawn += 1
        if not (max(ax, bx) >= x0 and min(ax, bx) < x1 and max(ay, by) >= y0
                and min(ay, by) < y1):
            continue
        _line(pixels, ax, ay, bx, by, colour, alpha, x0, y0, x1, y1)
    return drawn


@njit(cache=True, nogil=True)
def draw_edges(image, xs, ys, triangles, twins, mask, rim_only, colour, x0, y0, x1, y1):
    """One-pixel lines along mesh edges, clipped to [x0, x1) x [y0, y1); ``xs``, ``ys`` the
    vertices' device coordinates.

    ``rim_only`` False: every edge once (half-edge e draws when it has no twin or e < twin).
    True: the rim of the set of triangles ``mask`` selects (its edges whose other side is
    outside the set or the mesh). Returns the number of edges drawn (clip or not)."""
    height, width = image.shape[0], image.shape[1]
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, width), min(y1, height)
    drawn = 0
    if x0 >= x1 or y0 >= y1:
        return 0
    pixels = _pixels(image)
    packed, alpha = _packed(colour), colour[3]
    if not rim_only:
        # Every edge once: one flat pass over the half-edges, in the order (triangle, then
        # corner) of _triangle_edges, so the lines blend in the same order (a fifth faster
        # than a call per triangle at 1e5 triangles).
        for e in range(len(twins)):
            twin = twins[e]
            if twin >= 0 and twin < e:
                continue
            t = e // 3
            k = e - 3 * t
            u = triangles[t, k]
            v = triangles[t, k + 1 if k < 2 else 0]
            if v < u:
                u, v = v, u
            ax, ay, bx, by = xs[u], ys[u], xs[v], ys[v]
            drawn += 1
            if not (max(ax, bx) >= x0 and min(ax, bx) < x1 and max(ay, by) >= y0
                    and min(ay, by) < y1):
                continue
            _line(pixels, ax, ay, bx, by, packed, alpha, x0, y0, x1, y1)
        return drawn
    for t in range(len(triangles)):
        if not mask[t]:
            continue
        drawn += _triangle_edges(pixels, xs, ys, triangles, twins, t, mask, rim_only, packed,
                                 alpha, x0, y0, x1, y1)
    return drawn


@njit(cache=True, nogil=True)
def triangle_angles(points, triangles, ids, dot, cross, lengths, angles):
    """For the triangles ``ids``: per corner k the dot product and |cross product| of the two
    edge vectors leaving it, the length of edge k (corner k to k + 1), and the angle in
    degrees, written into rows ``ids`` of the (n, 3) outputs. The arithmetic is numpy's in
    app.model.mesh_data (and meshcore.quality's), operation for operation."""
    for r in range(len(ids)):
        t = ids[r]
        a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        x0, x1, x2 = points[a, 0], points[b, 0], points[c, 0]
        y0, y1, y2 = points[a, 1], points[b, 1], points[c, 1]
        dxs = (x1 - x0, x2 - x1, x0 - x2)
        dys = (y1 - y0, y2 - y1, y0 - y2)
        for k in range(3):
            bx = -dxs[(k + 2) % 3]
            by = -dys[(k + 2) % 3]
            d = dxs[k] * bx + dys[k] * by
            x = abs(dxs[k] * by - dys[k] * bx)
            dot[t, k] = d
            cross[t, k] = x
            lengths[t, k] = math.hypot(dxs[k], dys[k])
            angles[t, k] = np.degrees(np.arctan2(x, d))


@njit(cache=True, nogil=True)
def set_sums(left_alone, smallest, largest):
    """Per set (improvable, left alone): count, min of the smallest angles, their sum, max of
    the largest angles, their sum; (2, 5) float64. Accumulated in triangle order, as
    meshcore._quality_kernel.row_sums does, so the sums are the same to the last bit."""
    out = np.zeros((2, 5))
    out[0, 1] = np.inf
    out[1, 1] = np.inf
    out[0, 3] = -np.inf
    out[1, 3] = -np.inf
    for t in range(len(left_alone)):
        row = 1 if left_alone[t] else 0
        out[row, 0] += 1
        out[row, 1] = min(out[row, 1], smallest[t])
        out[row, 2] += smallest[t]
        out[row, 3] = max(out[row, 3], largest[t])
        out[row, 4] += largest[t]
    return out


@njit(cache=True, inline="always")
def _surely_below(dots, crosses, i, j):
    """(is the angle at corner i below that at j, is that sure), from (dot, |cross|) alone:
    meshcore._quality_kernel's test (see there why a sure answer orders the computed angles
    too)."""
    d = dots[i] * crosses[j] - crosses[i] * dots[j]
    margin = 1e-12 * (abs(dots[i]) + crosses[i]) * (abs(dots[j]) + crosses[j])
    return d > margin, abs(d) > margin


@njit(cache=True, inline="always")
def _corner_products(points, triangles, t, dots, crosses):
    """(dxs, dys) of triangle t's edges; dots[k], crosses[k] (|cross|) of the two edge
    vectors leaving corner k (the arithmetic of app.model.mesh_data and meshcore.quality)."""
    a, b, c = triangles[t, 0], triangles[t, 1], triangles[t, 2]
    x0, x1, x2 = points[a, 0], points[b, 0], points[c, 0]
    y0, y1, y2 = points[a, 1], points[b, 1], points[c, 1]
    dxs = (x1 - x0, x2 - x1, x0 - x2)
    dys = (y1 - y0, y2 - y1, y0 - y2)
    for k in range(3):
        bx = -dxs[(k + 2) % 3]
        by = -dys[(k + 2) % 3]
        dots[k] = dxs[k] * bx + dys[k] * by
        crosses[k] = abs(dxs[k] * by - dys[k] * bx)
    return dxs, dys


@njit(cache=True, inline="always")
def _obtuse_flags(dxs, dys, dots, opposite, t, obtuse_tolerance):
    """opposite[t, k]: the angle opposite edge k is obtuse beyond rounding."""
    for k in range(3):
        # Corner k's edges are edge k and edge k - 1; the edge opposite it is k + 1.
        # With dot >= 0 the test (dot < -tol |u| |w| <= 0) is false: no lengths needed.
        obtuse = False
        if dots[k] < 0.0:
            p = (k + 2) % 3
            obtuse = dots[k] < -obtuse_tolerance * (math.hypot(dxs[k], dys[k])
                                                    * math.hypot(dxs[p], dys[p]))
        opposite[t, (k + 1) % 3] = obtuse


@njit(cache=True, nogil=True)
def triangle_extremes(points, triangles, smallest, largest, opposite, obtuse_tolerance):
    """Per triangle its smallest and largest angle (degrees) and, per edge k, whether the
    angle opposite it is obtuse beyond rounding: the values app.model.mesh_data computes from all
    three angles (min, max; ``dot < -tol * |u| |w|``), to the last bit, but with atan2 only
    for the smallest and largest corner where their order is sure (as
    meshcore._quality_kernel.row_sums does)."""
    dots = np.empty(3)
    crosses = np.empty(3)
    for t in range(len(triangles)):
        dxs, dys = _corner_products(points, triangles, t, dots, crosses)
        _obtuse_flags(dxs, dys, dots, opposite, t, obtuse_tolerance)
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
            smallest[t] = np.degrees(np.arctan2(crosses[lo], dots[lo]))
            largest[t] = np.degrees(np.arctan2(crosses[hi], dots[hi]))
        else:
            g0 = np.degrees(np.arctan2(crosses[0], dots[0]))
            g1 = np.degrees(np.arctan2(crosses[1], dots[1]))
            g2 = np.degrees(np.arctan2(crosses[2], dots[2]))
            smallest[t] = min(min(g0, g1), g2)
            largest[t] = max(max(g0, g1), g2)


@njit(cache=True, nogil=True)
def triangles_touching(xs, ys, triangles, x0, y0, x1, y1):
    """The ids of the triangles whose device-space bounds touch [x0, x1) x [y0, y1) (the
    test draw_edges applies to an edge, so every edge and pixel a clipped draw writes belongs
    to one of them): a clipped redraw of a few pixels then visits these only."""
    out = np.empty(len(triangles), np.int64)
    k = 0
    for t in range(len(triangles)):
        va, vb, vc = triangles[t, 0], triangles[t, 1], triangles[t, 2]
        lo_x = min(xs[va], min(xs[vb], xs[vc]))
        hi_x = max(xs[va], max(xs[vb], xs[vc]))
        lo_y = min(ys[va], min(ys[vb], ys[vc]))
        hi_y = max(ys[va], max(ys[vb], ys[vc]))
        if hi_x >= x0 and lo_x < x1 and hi_y >= y0 and lo_y < y1:
            out[k] = t
            k += 1
    return out[:k]


@njit(cache=True, nogil=True)
def draw_edges_of(image, xs, ys, triangles, twins, ids, mask, rim_only, colour, x0, y0, x1,
                  y1):
    """draw_edges over the triangles ``ids`` only (from triangles_touching for the same clip:
    both triangles beside an edge that reaches the clip are among them, so each edge is
    drawn once, by the half-edge draw_edges draws it by)."""
    height, width = image.shape[0], image.shape[1]
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, width), min(y1, height)
    drawn = 0
    if x0 >= x1 or y0 >= y1:
        return 0
    pixels = _pixels(image)
    packed, alpha = _packed(colour), colour[3]
    for r in range(len(ids)):
        t = ids[r]
        if rim_only and not mask[t]:
            continue
        drawn += _triangle_edges(pixels, xs, ys, triangles, twins, t, mask, rim_only, packed,
                                 alpha, x0, y0, x1, y1)
    return drawn


# How near (relative to |dot| + |cross|) the sure test of triangle_flags lets a corner's
# angle come to the threshold before it computes the angle itself: far above the rounding
# of the test (a few units in the last place) and of the angle (atan2, degrees).
FLAG_MARGIN = 1e-9


@njit(cache=True, nogil=True)
def triangle_flags(points, triangles, threshold, small, opposite, obtuse_tolerance):
    """Per triangle whether its smallest angle is below ``threshold`` degrees and (as
    triangle_extremes) per edge whether the angle opposite it is obtuse: to the last bit what
    app.model.mesh_data makes of the angles (``min_angles < threshold``), but without atan2 where
    the answer is sure. For corner angle a and threshold h (both in [0, 180]),
    cross cos h - dot sin h = r sin(a - h) is negative exactly when a < h; within a margin of
    rounding of zero the angle is computed as triangle_extremes computes it and compared."""
    h = math.radians(threshold)
    cos_h, sin_h = math.cos(h), math.sin(h)
    dots = np.empty(3)
    crosses = np.empty(3)
    for t in range(len(triangles)):
        dxs, dys = _corner_products(points, triangles, t, dots, crosses)
        _obtuse_flags(dxs, dys, dots, opposite, t, obtuse_tolerance)
        below = False
        for k in range(3):
            s = crosses[k] * cos_h - dots[k] * sin_h
            margin = FLAG_MARGIN * (abs(dots[k]) + crosses[k])
            if s < -margin:
                below = True
            elif s <= margin and np.degrees(np.arctan2(crosses[k], dots[k])) < threshold:
                below = True
        small[t] = below


@njit(cache=True, nogil=True)
def marked_rows(edge_markers, neighbors):
    """(rows with a constrained edge, rows with a constrained edge or one on the rim):
    the triangles meshcore.voronoi's boundary centres and constrained edges look at."""
    n = len(edge_markers)
    marked = np.empty(n, np.int64)
    either = np.empty(n, np.int64)
    m = 0
    e = 0
    for t in range(n):
        has_marker = (edge_markers[t, 0] != 0) | (edge_markers[t, 1] != 0) | (
            edge_markers[t, 2] != 0)
        on_rim = (neighbors[t, 0] < 0) | (neighbors[t, 1] < 0) | (neighbors[t, 2] < 0)
        if has_marker:
            marked[m] = t
            m += 1
        if has_marker or on_rim:
            either[e] = t
            e += 1
    return marked[:m], either[:e]
