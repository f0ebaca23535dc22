"""Rebuild the paper's four test problems as Triangle .poly files (run from anywhere).

The paper (Hitschfeld and Rivara, section 6) shows its examples as figures only, and our copy of
it has the captions of Figures 19-22 but not the drawings; these are rebuilt from the text and
from its tables (vertex and triangle counts, minimum angles, constrained angles).
docs/paper-comparison.md compares our statistics on them with the paper's.

**What the counts say (Euler's formula).** A triangulation of a polygon with h holes, B
vertices on its boundary (outer and hole boundaries) and I vertices off it has
T = 2 I + B - 2 + 2 h triangles, so I + 2 h = T + 2 - V. From the paper's Tables 1-4, stage by
stage (Delaunay, Lepp-Delaunay, final):

- example 1, the spiral: 16/18, 130/128, 158/156 vertices/triangles give I + 2h = 4, 0, 0;
- example 2, the strip: 6/6, 99/128, 116/149 give 2, 31, 35;
- example 3, the circles: 100/104, 272/434, 291/463 give 6, 164, 174;
- example 4, the angles: 19/18, 65/80, 77/94 give 1, 17, 19.

I + 2h cannot fall as points are inserted (holes stay; vertices off the boundary stay off it), so
the spiral's rows contradict each other: its Lepp and final rows (T = V - 2) say a simple
polygon with every vertex on its boundary, which its Delaunay row (16 vertices, 18 triangles)
cannot be. One of those two numbers is misprinted; see :func:`spiral` for the one we keep. The
other examples are consistent, and our rebuilds have the paper's V and T at the Delaunay stage.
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


SPIRAL_LEGS = (19, 19, 15, 15, 11, 11, 7, 7, 3)


def spiral(legs=SPIRAL_LEGS):
    """A right-angled spiral corridor (paper example 1): 20 vertices, all on the boundary, at
    angles of 90 or 270 degrees; its CDT has the paper's 18 triangles.

    The paper's Table 1 gives 16 vertices and 18 triangles at the Delaunay stage, which no
    corridor has (see the module docstring: a simple polygon of V vertices has V - 2 triangles),
    and 130/128 and 158/156 after the Lepp stage and the postprocess, which only a polygon with
    every vertex on its boundary has. Every triangle of the paper's spiral thus has its three
    vertices on the boundary, as in a corridor one triangle wide; we keep the paper's 18 CDT
    triangles and take its vertex count (16) as the misprint: 18 triangles make 20 vertices, a
    corridor with eight left turns (each turn adds an outer and an inner corner to the four of
    the two ends).

    The centre line has legs 19, 19, 15, 15, 11, 11, 7, 7 and 3 units; the corridor is 1 unit
    wide, and its parallel legs are 4 units apart (gaps of 3). Among the leg sets we tried
    (starting at 18, 19, 20 or 22, each pair 4 shorter than the last), this one comes nearest
    Table 1: its CDT has a minimum angle of 3.01 degrees (paper 2.59), mean minimum 6.91 (6.62),
    mean maximum 126.55 (126.00) and 9 boundary-obtuse triangles (8), and the Lepp stage reaches
    132 vertices (130).
    """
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
    """A long thin strip with a dangling interior interface edge: 6 vertices (paper example 2).

    Checked against Table 2: 6 vertices and 6 CDT triangles (I + 2h = 2: the two ends of the
    interface off the boundary, no hole), as here; the later rows (31 and 35) fit too.
    """
    vertices = [(0, 0), (30, 0), (30, 1), (0, 1), (1.5, 0.5), (28.5, 0.5)]
    segments = loop(0, 4) + [(4, 5)]
    write_poly("strip", "a strip with an interior interface edge (paper example 2, Figure 20)",
               vertices, segments, markers=[1, 1, 1, 1, 2])


CIRCLES_OUTER, CIRCLES_INNER = 56, 40
CIRCLES_RADII = (10.0, 4.0)
CIRCLES_INTERFACE_LENGTH = 1.5
CIRCLES_CONSTRAINED_DEGREES = 15.0


def circles():
    """Two circles, a ring, with four short interior interface edges: 100 vertices, 104 CDT
    triangles (paper example 3, "the two circle polygon with additional interior interface
    edges").

    The counts decide the topology. Table 3's Delaunay row, 100 vertices and 104 triangles,
    gives I + 2h = 6 (module docstring): almost every vertex is on a boundary. Were the inner
    circle an interface inside a disc, its vertices would be off the boundary (I at least their
    number, against 6), so both circles are boundaries: a disc with a circular hole (h = 1).
    That leaves I = 4 vertices off the boundary, for the "interior interface edges". The
    constrained angles say where these go: the paper's Lepp-stage constrained triangles have a
    smallest angle of 14.99 degrees and its final ones a largest of 82.50 = (180 - 15) / 2, the
    isosceles triangle at a 15-degree apex; Table 5 counts 4 isolated 2-edge boundary-obtuse
    triangles (N_2b) and the text 4 triangles with a boundary-constrained angle. Four
    interfaces, each leaving a vertex of the outer circle at 15 degrees to the boundary edge
    after it and ending inside the ring, give exactly that: four boundary-constrained angles of
    15 degrees and four vertices off the boundary. The interfaces are dangling (the ring stays
    one region): nothing in the paper says they separate materials, and Table 5 has no 1-edge
    interface-obtuse triangle.

    The sizes are ours (the figure is not in our copy): the outer circle of radius 10 with 56
    vertices, the hole of radius 4 with 40, interfaces 1.5 long at the outer vertices 0, 14, 28
    and 42. Among the rings we meshed with ``--variant paper`` (the paper's algorithm: 56 outer
    vertices, inner radius 4 or 5, interfaces 1.5, 2 or 2.5 long), this one comes nearest Table
    3's Lepp-stage constrained triangles: four, each with its 15-degree angle and obtuse
    (largest angle 130.15 against the paper's 129.32), at 286 Lepp-stage and 298 final vertices
    (paper 272 and 291). Its CDT is less extreme than the paper's (smallest angle 5.94 against
    0.84).
    """
    n_out, n_in = CIRCLES_OUTER, CIRCLES_INNER
    outer, inner = CIRCLES_RADII
    vertices = []
    for radius, count in ((outer, n_out), (inner, n_in)):
        vertices += [(radius * math.cos(2 * math.pi * i / count),
                      radius * math.sin(2 * math.pi * i / count)) for i in range(count)]
    segments = loop(0, n_out) + loop(n_out, n_in)
    markers = [1] * n_out + [2] * n_in
    turn = math.radians(CIRCLES_CONSTRAINED_DEGREES)
    for i in range(0, n_out, n_out // 4):
        (x0, y0), (x1, y1) = vertices[i], vertices[(i + 1) % n_out]
        length = math.hypot(x1 - x0, y1 - y0)
        dx, dy = (x1 - x0) / length, (y1 - y0) / length
        # The boundary runs counter-clockwise, the ring on its left: turning the edge's
        # direction counter-clockwise by 15 degrees points into the ring.
        ex = dx * math.cos(turn) - dy * math.sin(turn)
        ey = dx * math.sin(turn) + dy * math.cos(turn)
        vertices.append((x0 + CIRCLES_INTERFACE_LENGTH * ex, y0 + CIRCLES_INTERFACE_LENGTH * ey))
        segments.append((i, len(vertices) - 1))
        markers.append(3)
    write_poly("circles", "a ring with four short interior interface edges (paper example 3, "
               "Figure 21)", vertices, segments, markers=markers, holes=[(0.0, 0.0)],
               regions=[(0.0, 7.0, 1, 0)])


def angles():
    """A polygon with several constrained angles: 19 vertices (paper example 4).

    Eighteen boundary vertices: a base with four spikes whose tip angles are 10.3, 16, 22 and
    27 degrees (the paper's smallest constrained angle is 10.30), a notch on the left, and one
    isolated interior vertex, which gives the paper's 18 CDT triangles (Table 4: 19 vertices
    and 18 triangles, I + 2h = 1: one vertex off the boundary, no hole; the later rows, 17 and
    19, fit too). The smallest tip angle is Table 4's smallest constrained angle, 10.30.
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
