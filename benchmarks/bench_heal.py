"""Healing a damaged drawing of 1e5 segments: ours (meshcore.arrangement) against GEOS.

Two drawings, each a soup of LINEs. *map*: an n x n grid of cells with jittered corners,
every border a separate LINE in random order and direction, with the damage real drawings
have: one border in 200 drawn twice, one in 500 missing its end by a gap of 1e-5 of the size,
one in 1000 drawn again as a zero-length LINE, and one corner in 200 drawn off by a hair
(1e-9 of the size) in some of the borders that end there (merged back, as rounding).
*map + coast*: the same map at half the borders, and a coast of as many short LINEs winding
across a tenth of it: a dense detail in a sparse drawing, which a spatial hash sized for
the map would crowd into a few cells (quadratic work; the arrangement hands such boxes to an
STRtree).

Ours: ``arrange(entities)``, everything that makes the geometry (merging, gap closing,
noding, faces by a constrained Delaunay triangulation, materials, markers), warm (every kernel
run once first); the entities (one per LINE, as a reader makes them) are made before the
clock starts. The peer: GEOS through shapely 2, ``node`` then ``polygonize`` of the same
lines (what a GIS does to assemble cells; it closes no gaps and assigns nothing). Best of
``--reps``, alternating. No thresholds: this prints numbers.

Run: ``.venv/bin/python benchmarks/bench_heal.py [--reps 3] [--sizes 1e4,1e5]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def damaged_map(n_segments: int, seed: int = 0):
    """LINE endpoints (m, 2, 2) of a damaged map with about ``n_segments`` borders."""
    rng = np.random.default_rng(seed)
    n = max(2, int(round((n_segments / 2) ** 0.5)))
    corners = np.stack(np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij"),
                       axis=-1)
    corners[1:-1, 1:-1] += rng.uniform(-0.3, 0.3, (n - 1, n - 1, 2))
    size = n * np.sqrt(2)
    hair = rng.random((n + 1, n + 1)) < 1 / 200
    hair[[0, -1], :] = hair[:, [0, -1]] = False
    shifted = corners.copy()
    shifted[hair] += 1e-9 * size
    lines = []
    for i in range(n + 1):
        for j in range(n + 1):
            if i < n:
                lines.append((corners[i, j], shifted[i + 1, j]))
            if j < n:
                lines.append((shifted[i, j], corners[i, j + 1]))
    lines = np.array(lines)
    k = len(lines)
    extra = [lines[rng.random(k) < 1 / 200]]                      # drawn twice
    gap = rng.random(k) < 1 / 500
    lines[gap, 1] += (lines[gap, 0] - lines[gap, 1]) * (1e-5 * size
                                                      / np.linalg.norm(lines[gap, 1]
                                                                       - lines[gap, 0],
                                                                       axis=1))[:, None]
    zero = lines[rng.random(k) < 1 / 1000][:, [0, 0]]
    extra.append(zero)
    lines = np.concatenate([lines, *extra])
    flip = rng.random(len(lines)) < 0.5
    lines[flip] = lines[flip][:, ::-1]
    return lines[rng.permutation(len(lines))]


def with_coast(n_segments: int, seed: int = 0):
    """LINE endpoints of the map at half the borders and a coast of as many short LINEs:
    a closed wavy curve around the middle of the map, a tenth of it across."""
    lines = damaged_map(n_segments // 2, seed)
    middle = lines.reshape(-1, 2).max(axis=0) / 2
    t = np.linspace(0.0, 2.0 * np.pi, max(3, n_segments - len(lines)) + 1)[:-1]
    side = middle[0] * 2
    radius = side * (0.06 + 0.01 * np.sin(40.0 * t))   # edges well above the tolerance
    points = middle + np.stack([radius * np.cos(t), radius * np.sin(t)], axis=1)
    coast = np.stack([points, np.roll(points, -1, axis=0)], axis=1)
    return np.concatenate([lines, coast])


DRAWINGS = {"map": damaged_map, "map + coast": with_coast}


def entities_of(lines):
    from meshcore.arrangement import Entity

    return [Entity(line, False, "map", f"LINE {k}") for k, line in enumerate(lines)]


def ours(lines, entities=None):
    from meshcore.arrangement import arrange

    return arrange(entities if entities is not None else entities_of(lines))


def geos(lines):
    import shapely

    noded = shapely.node(shapely.multilinestrings(shapely.linestrings(lines)))
    return shapely.polygonize(list(shapely.get_parts(noded)))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--sizes", default="1e4,1e5")
    args = parser.parse_args(argv)
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    ours(damaged_map(200))   # warm: load every kernel
    rows = []
    for size in sizes:
        for drawing, make in DRAWINGS.items():
            lines = make(size)
            entities = entities_of(lines)
            best = {"ours": [np.inf, np.inf], "geos": [np.inf, np.inf]}   # wall, CPU
            result = cells = None
            for rep in range(args.reps):
                for who in (("ours", "geos") if rep % 2 == 0 else ("geos", "ours")):
                    started, cpu = time.perf_counter(), time.process_time()
                    if who == "ours":
                        result = ours(lines, entities)
                    else:
                        cells = geos(lines)
                    best[who] = [min(best[who][0], time.perf_counter() - started),
                                 min(best[who][1], time.process_time() - cpu)]
            kinds: dict[str, int] = {}
            for repair in result.repairs:
                if not repair.message.startswith("... and "):
                    kinds[repair.kind] = kinds.get(repair.kind, 0) + 1
            rows.append((drawing, size, len(lines), *best["ours"], *best["geos"],
                         len(result.geometry.region_points), len(result.geometry.segments),
                         len(cells.geoms), kinds))
    print("### Healing a damaged LINE soup (bench_heal.py)\n")
    print("Ours: `meshcore.arrangement.arrange` (merge, close gaps, node, faces, materials, "
          "markers) of the entities, made before the clock starts; GEOS: shapely `node` + "
          f"`polygonize` of the same lines. Best of {args.reps}, warm, alternating in one "
          "process; wall-clock time, and the process's CPU time (less sensitive to the other "
          "work on a shared machine). Ratio (of the wall-clock times) below 1: we are "
          "faster.\n")
    print("| drawing | size | LINEs | ours (s) | GEOS node+polygonize (s) | ratio | "
          "ours, CPU (s) | GEOS, CPU (s) | regions ours | segments ours | cells GEOS | "
          "repairs reported (first 50 of a kind) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for (drawing, size, n_lines, t_ours, cpu_ours, t_geos, cpu_geos, regions, segments,
         n_cells, kinds) in rows:
        listed = ", ".join(f"{k} {v}" for k, v in sorted(kinds.items()))
        print(f"| {drawing} | {size:,} | {n_lines:,} | {t_ours:.3f} | {t_geos:.3f} | "
              f"**{t_ours / t_geos:.2f}** | {cpu_ours:.3f} | {cpu_geos:.3f} | {regions:,} | "
              f"{segments:,} | {n_cells:,} | {listed} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
