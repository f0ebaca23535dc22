"""Points for the same guarantees: ours against Triangle -pq30D over a varied geometry set.

Issue 18's goal row: the vertices of our mesh (``mesh_geometry(g, min_angle=30)`` with the
nonobtuse postprocess, as ``leppmesh mesh`` runs by default) against Triangle's ``-pq30D``
(quality conforming Delaunay: min angle 30 degrees, no obtuse angle opposite a segment),
summed over the set. Both meshes are measured with our own statistics
(:func:`meshcore.quality.stage_row`): vertices, boundary-obtuse triangles, the smallest angle
away from the input's own small angles. For ours the table also says where the points went:
the Lepp stage's vertices, the postprocess's points (all points after the Lepp stage,
including its Lepp re-entry), and the boundary-obtuse triangles the Lepp stage left.

The set (every case deterministic, random ones seeded):

- the paper's four examples (resources/examples);
- Triangle's shipped polygons with segments (``triangle.get_data``);
- random star polygons holding a random star interface (seeded);
- thin strips: a long strip, and a thin ring, of many short boundary edges;
- inputs with acute corners (a fan of wedges, a saw, a narrow triangle);
- with ``--large``: a square holding a circular interface under an area limit for about
  1e6 triangles (slow; not in the summed ratio of the set).

No thresholds: this prints numbers, it does not judge them.

Run: ``.venv/bin/python benchmarks/bench_points.py [--large] [--only NAME ...] [--json FILE]``;
it prints markdown. ``benchmarks/run.py`` runs it (without ``--large``) into RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HERE = Path(__file__).resolve().parent
for path in (ROOT, HERE):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))

import numpy as np  # noqa: E402
from bench_core import (  # noqa: E402
    EXAMPLE_NAMES,
    Pslg,
    _loop,
    area_switch,
    disc_square_pslg,
    example_pslg,
    triangle_mesh,
)

# Triangle's shipped inputs that are polygons with segments (the others are point sets or
# meshes; "box" is left out: its segments enclose no area, so Triangle meshes nothing).
TRIANGLE_DATA = ("A", "face", "la", "double_hex", "double_hex2", "double_hex3")
# The switches of Triangle's peer run.
TRIANGLE_SWITCHES = "pq30D"
# The area limit of the large case: about 1e6 triangles of the unit square (Triangle
# pq30Da1.6e-06 gives about 1e6).
LARGE_AREA = 1.6e-6


# -- the geometries ----------------------------------------------------------------------------

def triangle_data_pslg(name: str) -> Pslg:
    """One of Triangle's shipped examples as a Pslg (its holes and region points kept)."""
    import triangle as tr

    d = tr.get_data(name)
    segments = np.asarray(d["segments"], np.int64)
    markers = d.get("segment_markers")
    markers = (np.ones(len(segments), np.int32) if markers is None
               else np.maximum(np.asarray(markers, np.int32).ravel(), 1))
    holes = np.asarray(d.get("holes", np.zeros((0, 2))), np.float64).reshape(-1, 2)
    regions = np.asarray(d.get("regions", np.zeros((0, 4))), np.float64).reshape(-1, 4)
    return Pslg(np.asarray(d["vertices"], np.float64), segments, markers,
                regions[:, :2].copy(), np.arange(1, len(regions) + 1, dtype=np.int64), holes)


def _star(rng, n: int, r_min: float, r_max: float, centre=(0.0, 0.0)) -> np.ndarray:
    """A star-shaped polygon: ``n`` vertices at sorted random angles and random radii."""
    angle = np.sort(rng.uniform(0, 2 * np.pi, n))
    # Keep the angles apart so that no two vertices nearly coincide.
    angle = np.unique(np.round(angle, 3))
    radius = rng.uniform(r_min, r_max, len(angle))
    return np.asarray(centre) + radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], 1)


def random_interface_pslg(seed: int, n_outer: int = 40, n_inner: int = 24) -> Pslg:
    """A random star polygon holding a smaller random star interface, two materials."""
    rng = np.random.default_rng(seed)
    outer = _star(rng, n_outer, 0.7, 1.0)
    inner = _star(rng, n_inner, 0.25, 0.45, centre=rng.uniform(-0.1, 0.1, 2))
    vertices = np.concatenate([outer, inner])
    segments = np.concatenate([_loop(0, len(outer)), _loop(len(outer), len(inner))])
    markers = np.concatenate([np.ones(len(outer), np.int32), np.full(len(inner), 2, np.int32)])
    centre = inner.mean(axis=0)
    return Pslg(vertices, segments, markers, np.array([outer[0] * 0.95 + 0.05 * centre,
                                                       centre]),
                np.array([1, 2], np.int64))


def strip_pslg(length: float = 40.0, width: float = 1.0, n_long: int = 400,
               jitter: float = 0.0, seed: int = 0) -> Pslg:
    """A long rectangle whose long sides have ``n_long`` boundary edges each (edges of
    length/n_long), their inner vertices moved along the side by up to ``jitter`` times the
    spacing (seeded), so that the edges' lengths vary."""
    rng = np.random.default_rng(seed)
    sides = []
    for _ in range(2):
        x = np.linspace(0.0, length, n_long + 1)
        x[1:-1] += rng.uniform(-jitter, jitter, n_long - 1) * length / n_long
        sides.append(x)
    bottom = np.stack([sides[0], np.zeros(n_long + 1)], 1)
    top = np.stack([sides[1][::-1], np.full(n_long + 1, width)], 1)
    vertices = np.concatenate([bottom, top])
    return Pslg(vertices, _loop(0, len(vertices)), np.ones(len(vertices), np.int32))


def interface_strip_pslg(length: float = 40.0, width: float = 1.0, n_edges: int = 400,
                         jitter: float = 0.4, seed: int = 0) -> Pslg:
    """A long rectangle cut along its middle by an interface of ``n_edges`` edges (their
    inner vertices moved by up to ``jitter`` times the spacing, seeded); its own sides are
    single segments. Two materials."""
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, length, n_edges + 1)
    x[1:-1] += rng.uniform(-jitter, jitter, n_edges - 1) * length / n_edges
    half = width / 2
    frame = np.array([(0.0, 0.0), (length, 0.0), (length, half), (length, width),
                      (0.0, width), (0.0, half)])
    inner = np.stack([x[1:-1], np.full(n_edges - 1, half)], 1)
    vertices = np.concatenate([frame, inner])
    chain = np.concatenate([[5], 6 + np.arange(n_edges - 1), [2]])
    segments = np.concatenate([_loop(0, 6), np.stack([chain[:-1], chain[1:]], 1)])
    markers = np.concatenate([np.ones(6, np.int32), np.full(n_edges, 2, np.int32)])
    return Pslg(vertices, segments, markers,
                np.array([(length / 2, width / 4), (length / 2, 3 * width / 4)]),
                np.array([1, 2], np.int64))


def thin_ring_pslg(radius: float = 10.0, width: float = 0.5, n: int = 500) -> Pslg:
    """A ring of ``radius`` and ``width`` whose two circles have ``n`` segments each."""
    angle = 2 * np.pi * np.arange(n) / n
    unit = np.stack([np.cos(angle), np.sin(angle)], 1)
    outer = (radius + width / 2) * unit
    inner = (radius - width / 2) * unit
    vertices = np.concatenate([outer, inner])
    segments = np.concatenate([_loop(0, n), _loop(n, n)])
    return Pslg(vertices, segments, np.ones(2 * n, np.int32), holes=np.zeros((1, 2)))


def acute_fan_pslg(degrees=(5.0, 10.0, 20.0, 25.0)) -> Pslg:
    """A square whose bottom edge holds wedges of the given input angles at their apex (a
    comb of acute corners, one per angle, on the square's bottom side)."""
    points = [(0.0, 0.0)]
    spacing = 1.0 / len(degrees)
    for i, deg in enumerate(degrees):
        apex = (spacing * (i + 0.5), 0.6)
        half = 0.6 * np.tan(np.radians(deg) / 2)
        points += [(apex[0] - half, 0.0), apex, (apex[0] + half, 0.0)]
    points += [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    vertices = np.array(points)
    return Pslg(vertices, _loop(0, len(vertices)), np.ones(len(vertices), np.int32))


def saw_pslg(n_teeth: int = 8, height: float = 0.3, degrees: float = 20.0) -> Pslg:
    """A strip whose top edge is a saw of ``n_teeth`` acute teeth of ``degrees`` at the tip."""
    half = height * np.tan(np.radians(degrees) / 2)
    points = [(0.0, 0.0), (n_teeth * 2 * half + 0.2, 0.0)]
    x = n_teeth * 2 * half + 0.1
    points.append((x + 0.1, 0.5))
    for _ in range(n_teeth):
        points += [(x, 0.5), (x - half, 0.5 + height)]
        x -= 2 * half
    points += [(x, 0.5), (0.0, 0.5)]
    vertices = np.array(points)
    return Pslg(vertices, _loop(0, len(vertices)), np.ones(len(vertices), np.int32))


def narrow_triangle_pslg(degrees: float = 12.0) -> Pslg:
    """A triangle with one input angle of ``degrees`` and an interface across it."""
    h = np.tan(np.radians(degrees))
    vertices = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, h), (0.5, 0.0), (0.5, 0.5 * h)])
    segments = np.array([(0, 3), (3, 1), (1, 2), (2, 4), (4, 0), (3, 4)])
    markers = np.array([1, 1, 1, 1, 1, 2], np.int32)
    return Pslg(vertices, segments, markers)


def cases(large: bool = False) -> list[tuple[str, str, Pslg, float | None]]:
    """The geometry set: ``(name, family, pslg, max_area)``."""
    out = [(name, "paper example", example_pslg(name), None) for name in EXAMPLE_NAMES]
    out += [(f"triangle {name}", "Triangle's examples", triangle_data_pslg(name), None)
            for name in TRIANGLE_DATA]
    out += [(f"random interface {seed}", "random polygons with interfaces",
             random_interface_pslg(seed), None) for seed in (1, 2, 3)]
    out += [("strip 40 x 1, 400 edges a side", "thin strips", strip_pslg(), None),
            ("strip 40 x 0.04, 400 edges a side", "thin strips",
             strip_pslg(40.0, 0.04, 400), None),
            ("strip 40 x 1, 400 uneven edges a side", "thin strips",
             strip_pslg(40.0, 1.0, 400, jitter=0.45), None),
            ("strip 40 x 1 + interface of 400 uneven edges", "thin strips",
             interface_strip_pslg(), None),
            ("thin ring, 2 x 500 edges", "thin strips", thin_ring_pslg(), None)]
    out += [("acute fan 5/10/20/25 deg", "acute corners", acute_fan_pslg(), None),
            ("saw of 20 deg teeth", "acute corners", saw_pslg(), None),
            ("12 deg triangle + interface", "acute corners", narrow_triangle_pslg(), None)]
    if large:
        out.append(("square + circle, 1e6 triangles", "large", disc_square_pslg(),
                    LARGE_AREA))
    return out


# -- the runs ----------------------------------------------------------------------------------

def _quality(mesh) -> dict:
    from meshcore.quality import stage_row

    row = stage_row(mesh, 30.0)
    return {"vertices": row["vertices"], "triangles": row["triangles"],
            "b_obtuse": row["boundary_obtuse"], "min_angle": row["min_angle"]}


def _area(mesh) -> float:
    p = mesh.points
    t = mesh.triangles
    u = p[t[:, 1]] - p[t[:, 0]]
    w = p[t[:, 2]] - p[t[:, 0]]
    return float(0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]).sum())


def run_case(name: str, family: str, pslg: Pslg, max_area: float | None = None,
             **options) -> dict:
    """Mesh one case with both tools; ``options`` go to ``mesh_geometry`` (ours runs with
    the command line's defaults otherwise)."""
    import triangle as tr

    from meshcore import mesh_geometry

    started = time.perf_counter()
    result = mesh_geometry(pslg.geometry(), min_angle=30, max_area=max_area, **options)
    ours_s = time.perf_counter() - started
    switches = TRIANGLE_SWITCHES + (f"a{area_switch(max_area)}" if max_area else "")
    started = time.perf_counter()
    theirs = tr.triangulate(pslg.triangle_input(), switches)
    theirs_s = time.perf_counter() - started
    ours = _quality(result.mesh)
    mesh_t = triangle_mesh(theirs)
    tri = _quality(mesh_t)
    lepp = result.stages["lepp"]
    # The postprocess's own points (every case of section 5), and the Lepp re-entry's: the
    # points that fix the angles below 30 degrees its own points made.
    own = sum(count for label, count in result.inserted.items()
              if label not in ("bad-angle", "too-large"))
    return {"case": name, "family": family, "input_vertices": len(pslg.vertices),
            "ours": ours, "triangle": tri,
            "ratio": ours["vertices"] / tri["vertices"],
            "lepp_vertices": lepp["vertices"], "lepp_b_obtuse": lepp["boundary_obtuse"],
            # Inserted after the Lepp stage (the coarsening's removals apart).
            "post_points": ours["vertices"] + result.removed - lepp["vertices"], "post_own": own,
            "post_reentry": ours["vertices"] + result.removed - lepp["vertices"] - own,
            "removed": result.removed,
            "inserted": dict(result.inserted),
            # Both tools mesh the same domain (a check of the inputs, printed when it fails).
            "same_area": bool(np.isclose(_area(result.mesh), _area(mesh_t), rtol=1e-9)),
            "ours_s": ours_s, "triangle_s": theirs_s}


def run(large: bool = False, only=None, **options) -> list[dict]:
    rows = []
    for name, family, pslg, max_area in cases(large):
        if only and not any(word in name for word in only):
            continue
        sys.stderr.write(f"{name}\n")
        rows.append(run_case(name, family, pslg, max_area, **options))
    return rows


def summary(rows: list[dict]) -> dict:
    """The summed ratio over the set (the large case apart), and the mean of the ratios."""
    set_rows = [r for r in rows if r["family"] != "large"]
    ours = sum(r["ours"]["vertices"] for r in set_rows)
    theirs = sum(r["triangle"]["vertices"] for r in set_rows)
    return {"cases": len(set_rows), "ours_vertices": ours, "triangle_vertices": theirs,
            "summed_ratio": ours / theirs if theirs else float("nan"),
            "mean_ratio": (float(np.mean([r["ratio"] for r in set_rows])) if set_rows
                           else float("nan")),
            "lepp_vertices": sum(r["lepp_vertices"] for r in set_rows),
            "post_points": sum(r["post_points"] for r in set_rows),
            "post_own": sum(r["post_own"] for r in set_rows),
            "post_reentry": sum(r["post_reentry"] for r in set_rows),
            "removed": sum(r["removed"] for r in set_rows),
            "lepp_b_obtuse": sum(r["lepp_b_obtuse"] for r in set_rows)}


# -- the report --------------------------------------------------------------------------------

def _deg(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def format_rows(rows: list[dict]) -> str:
    lines = ["| case | input vertices | vertices ours | Triangle -pq30D | ratio | "
             "ours: Lepp stage / postprocess points | postprocess: own / Lepp re-entry | "
             "removed by the coarsening | b-obtuse after our Lepp stage | "
             "b-obtuse ours / Triangle | min angle ours / Triangle |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        o, t = r["ours"], r["triangle"]
        note = "" if r["same_area"] else " (domains differ!)"
        lines.append(
            f"| {r['case']}{note} | {r['input_vertices']:,} | {o['vertices']:,} | "
            f"{t['vertices']:,} | {r['ratio']:.3f} | {r['lepp_vertices']:,} / "
            f"{r['post_points']:,} | {r['post_own']:,} / {r['post_reentry']:,} | "
            f"{r['removed']:,} | {r['lepp_b_obtuse']:,} | {o['b_obtuse']} / "
            f"{t['b_obtuse']} | {_deg(o['min_angle'])} / {_deg(t['min_angle'])} |")
    s = summary(rows)
    lines.append(
        f"| **sum over the {s['cases']} cases of the set** | | {s['ours_vertices']:,} | "
        f"{s['triangle_vertices']:,} | **{s['summed_ratio']:.3f}** | {s['lepp_vertices']:,} / "
        f"{s['post_points']:,} | {s['post_own']:,} / {s['post_reentry']:,} | "
        f"{s['removed']:,} | {s['lepp_b_obtuse']:,} | | |")
    lines.append("")
    lines.append(f"Summed ratio {s['summed_ratio']:.3f} (ours / Triangle -pq30D, below 1: "
                 f"fewer points); mean of the per-case ratios {s['mean_ratio']:.3f}.")
    return "\n".join(lines)


HEADING = ("Ours: `mesh_geometry(g, min_angle=30)`, the command line's defaults (variant "
           "improved, Lepp-centroid, the nonobtuse postprocess, the coarsening). Triangle: "
           "`-pq30D` "
           "(conforming Delaunay). Both meshes measured with our statistics: min angle over "
           "the triangles without a boundary-constrained angle below 30 (the input's own "
           "small angles), b-obtuse = triangles with an obtuse angle opposite a boundary or "
           "interface edge. Postprocess points: every vertex after the Lepp stage: its own "
           "(section 5's cases) and the Lepp re-entry's (the angles below 30 degrees its "
           "points made, fixed as it goes). Removed: the inserted vertices the coarsening "
           "took out at the end (the final count is after it).\n\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--large", action="store_true",
                        help="add the 1e6-triangle case (slow; outside the summed ratio)")
    parser.add_argument("--only", nargs="+", metavar="WORD",
                        help="only the cases whose name holds one of these words")
    parser.add_argument("--variant", help="our variant (improved, paper)")
    parser.add_argument("--lepp-point", help="our Lepp point (centroid, midpoint)")
    parser.add_argument("--json", metavar="FILE", help="also write the raw rows here")
    args = parser.parse_args(argv)
    options = {}
    if args.variant:
        options["variant"] = args.variant
    if args.lepp_point:
        options["lepp_point"] = args.lepp_point
    rows = run(args.large, args.only, **options)
    print(HEADING + format_rows(rows))
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "summary": summary(rows)},
                                              indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
