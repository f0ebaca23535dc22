"""Hypothesis strategies shared by the core tests: random polygons with holes and interfaces."""

from __future__ import annotations

import math

from hypothesis import strategies as st
from meshcheck import polygon_area

from meshcore import Geometry


def loop(first, count):
    """Segments closing vertices first .. first + count - 1 into a loop."""
    return [(first + i, first + (i + 1) % count) for i in range(count)]


def sane_floats(lo, hi):
    """Floats in [lo, hi] that are 0 or at least 1e-30 in magnitude (Geometry.check refuses
    coordinates below 1e-40)."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).filter(
        lambda x: x == 0 or abs(x) >= 1e-30)


def star(draw, n, r_lo, r_hi):
    """A polygon star-shaped around the origin: angular gaps stay below pi/4, so the bands
    r_lo..r_hi of different stars never cross."""
    anchors = [i * math.pi / 4 for i in range(8)]
    extra = draw(st.lists(sane_floats(0, 6.28), max_size=n))
    angles = sorted(set(anchors + extra))
    angles = [a for i, a in enumerate(angles) if i == 0 or a - angles[i - 1] > 1e-3]
    radii = draw(st.lists(st.floats(r_lo, r_hi), min_size=len(angles), max_size=len(angles)))
    return [(r * math.cos(a), r * math.sin(a)) for a, r in zip(angles, radii, strict=False)]


@st.composite
def polygons(draw):
    """(geometry, area, number of regions, segments as coordinate pairs): a star-shaped outer
    boundary, maybe a hole, maybe a closed interface loop without a seed, maybe a dangling
    interface polyline."""
    outer = star(draw, draw(st.integers(3, 24)), 0.6, 1.0)
    vertices = list(outer)
    segments = loop(0, len(outer))
    holes = []
    area = polygon_area(outer)
    n_regions = 1
    seg_coords = [(outer[a], outer[b]) for a, b in segments]
    if draw(st.booleans()):
        hole = star(draw, draw(st.integers(3, 10)), 0.1, 0.2)
        base = len(vertices)
        vertices += hole
        segments += loop(base, len(hole))
        seg_coords += [(hole[i], hole[(i + 1) % len(hole)]) for i in range(len(hole))]
        holes.append((0.0, 0.0))
        area -= polygon_area(hole)
    if draw(st.booleans()):
        # A closed interface loop without a seed: it gets a region id of its own.
        ring = star(draw, draw(st.integers(3, 12)), 0.3, 0.5)
        base = len(vertices)
        vertices += ring
        segments += loop(base, len(ring))
        seg_coords += [(ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]
        n_regions += 1
    if draw(st.booleans()):
        # A dangling interface: an open polyline at radius 0.53, between the ring and the outside.
        k = draw(st.integers(2, 5))
        a0 = draw(sane_floats(0, 6.0))
        line = [(0.53 * math.cos(a0 + 0.2 * i), 0.53 * math.sin(a0 + 0.2 * i)) for i in range(k)]
        base = len(vertices)
        vertices += line
        segments += [(base + i, base + i + 1) for i in range(k - 1)]
        seg_coords += [(line[i], line[i + 1]) for i in range(k - 1)]
    return Geometry(vertices, segments, holes=holes), area, n_regions, seg_coords


