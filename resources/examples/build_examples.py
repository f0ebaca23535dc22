"""Rebuild the paper's four test problems as Triangle .poly files (run from anywhere).

The paper (Hitschfeld and Rivara, section 6) shows its examples as figures only; these are
rebuilt from the text and from its tables (vertex counts, minimum angles, constrained angles).
docs/paper-comparison.md compares our statistics on them with the paper's.
"""

from __future__ import annotations

import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent


def write_poly(name, comment, vertices, segments, markers=None, holes=(), regions=()):
    lines = [f"# {name}: {comment}", "# Rebuilt by build_examples.py; see docs/paper-comparison.md"]
    lines.append(f"{len(vertices)} 2 0 1")
    for i, (x, y) in enumerate(vertices):
        lines.append(f"{i} {x:.17g} {y:.17g} 0")
    lines.append(f"{len(segments)} 1")
    markers = markers or [1] * len(segments)
    for i, ((a, b), m) in enumerate(zip(segments, markers, strict=False)):
        lines.append(f"{i} {a} {b} {m}")
    lines.append(f"{len(holes)}")
    for i, (x, y) in enumerate(holes):
        lines.append(f"{i} {x:.17g} {y:.17g}")
    lines.append(f"{len(regions)}")
    for i, (x, y, rid, area) in enumerate(regions):
        lines.append(f"{i} {x:.17g} {y:.17g} {rid} {area}")
    (HERE / f"{name}.poly").write_text("\n".join(lines) + "\n")


def loop(first, count):
    return [(first + i, first + (i + 1) % count) for i in range(count)]


def spiral():
    """A right-angled spiral corridor: 16 vertices, all angles 90 or 270 degrees.

    The centre line turns left six times with legs 22, 22, 18, 18, 14, 14 and 10 units; the
    corridor is 1 unit wide with gaps of 1 between turns, so its CDT has slivers near 2.6
    degrees like the paper's (min angle 2.59).
    """
    legs = [22, 22, 18, 18, 14, 14, 10]
    half = 0.5
    directions = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    centre = [(0.0, 0.0)]
    for i, length in enumerate(legs):
        dx, dy = directions[i % 4]
        x, y = centre[-1]
        centre.append((x + dx * length, y + dy * length))
    # Offset the centre line to both sides; at each left turn the outer corner is on the right.
    right, left = [], []
    for i, (x, y) in enumerate(centre):
        d_in = directions[(i - 1) % 4] if i > 0 else directions[0]
        d_out = directions[i % 4] if i < len(legs) else d_in
        n_in = (d_in[1], -d_in[0])   # right-hand normal
        n_out = (d_out[1], -d_out[0])
        nx, ny = n_in[0] + n_out[0], n_in[1] + n_out[1]
        if i == 0 or i == len(legs):
            nx, ny = (n_out if i == 0 else n_in)
            tx, ty = (-d_out[0], -d_out[1]) if i == 0 else d_in
            right.append((x + half * (nx + 0 * tx), y + half * (ny + 0 * ty)))
            left.append((x - half * nx, y - half * ny))
        else:
            right.append((x + half * nx, y + half * ny))
            left.append((x - half * nx, y - half * ny))
    vertices = right + left[::-1]
    write_poly("spiral", "the right-angled spiral (paper example 1, Figure 19)", vertices,
               loop(0, len(vertices)))


def strip():
    """A long thin strip with a dangling interior interface edge: 6 vertices (paper example 2)."""
    vertices = [(0, 0), (30, 0), (30, 1), (0, 1), (1.5, 0.5), (28.5, 0.5)]
    segments = loop(0, 4) + [(4, 5)]
    write_poly("strip", "a strip with an interior interface edge (paper example 2, Figure 20)",
               vertices, segments, markers=[1, 1, 1, 1, 2])


def circles():
    """Two circles with interior interface edges, about 100 vertices (paper example 3).

    A disc of radius 10 (56 vertices) holds a circle of radius 4 (32 vertices) as a material
    interface, two chords of the outer circle that meet it at angles below 30 degrees (the
    paper's four boundary-constrained angles) and a short dangling interface near the centre.
    """
    vertices = []
    n_out, n_in = 56, 32
    for i in range(n_out):
        a = 2 * math.pi * i / n_out
        vertices.append((10 * math.cos(a), 10 * math.sin(a)))
    for i in range(n_in):
        a = 2 * math.pi * i / n_in
        vertices.append((2.5 + 4 * math.cos(a), 4 * math.sin(a)))
    segments = loop(0, n_out) + loop(n_out, n_in)
    markers = [1] * n_out + [2] * n_in
    # Chords across arcs of 8 outer edges: they meet the circle at about 23 degrees.
    for first in (20, 32):
        segments.append((first, first + 8))
        markers.append(3)
    base = len(vertices)
    vertices += [(-1.5, 6.0), (-1.5, 3.5), (-5.0, -2.0), (-2.5, -4.5)]
    segments += [(base, base + 1), (base + 2, base + 3)]
    markers += [4, 4]
    write_poly("circles", "two circles with interior interface edges (paper example 3, "
               "Figure 21)", vertices, segments, markers=markers,
               regions=[(-6.0, 0.0, 1, 0), (2.5, 0.0, 2, 0), (-8.54, 4.16, 3, 0),
                        (-5.99, -7.50, 4, 0)])


def angles():
    """A polygon with several constrained angles: 19 vertices (paper example 4).

    Eighteen boundary vertices: a base with four spikes whose tip angles are 10.3, 16, 22 and
    27 degrees (the paper's smallest constrained angle is 10.30), a notch on the left, and one
    isolated interior vertex, which gives the paper's 18 CDT triangles.
    """
    vertices = [(0.0, 0.0), (14.0, 0.0), (14.0, 2.0)]
    for angle, height, centre_x in ((27.0, 6.0, 12.0), (22.0, 8.0, 8.5), (16.0, 7.0, 5.2),
                                    (10.3, 9.0, 2.6)):
        half_base = height * math.tan(math.radians(angle / 2))
        vertices += [(centre_x + half_base, 2.0), (centre_x, 2.0 + height),
                     (centre_x - half_base, 2.0)]
    vertices += [(1.2, 2.0), (1.2, 3.5), (0.0, 3.5)]
    boundary = len(vertices)
    vertices.append((8.0, 1.0))
    write_poly("angles", "a polygon with several constrained angles (paper example 4, "
               "Figure 22)", vertices, loop(0, boundary))


if __name__ == "__main__":
    spiral()
    strip()
    circles()
    angles()
