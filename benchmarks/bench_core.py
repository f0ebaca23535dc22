"""The meshing core against Shewchuk's Triangle, side by side in one process.

Each case runs ours and Triangle alternately (ours first on even repetitions, Triangle first on
odd ones), ``--reps`` times (3 by default), and keeps the best time of each. Runs are warm: every
numba kernel is loaded (compiled on the first run ever, from numba's cache after that) and each
path of ours is run once on a small input before any timing. No thresholds anywhere: this prints
numbers, it does not judge them.

Cases (see benchmarks/README.md for what each one measures):

- ``delaunay``: Delaunay triangulation of n uniform random points in the unit square,
  ``meshcore.delaunay(points)`` against ``triangle.triangulate({'vertices': p}, '')``.
- ``cdt-circles``: CDT of a square holding a grid of circular interface loops with a fine outer
  boundary; ``meshcore.triangulate(g)`` (min angle 0) against Triangle ``p``.
- ``cdt-chords``: CDT of random points cut by long horizontal interface segments, each
  crossing hundreds of Delaunay edges (segment recovery by flips is the work here).
- ``quality``: quality mesh of the unit square with a circular interface (radius 0.3, 64
  segments, two seeded regions): ``mesh_geometry(g, min_angle=30, max_area=A)`` against
  Triangle ``pq30a<A>``, with ``pq30Da<A>`` (conforming Delaunay, the peer of the nonobtuse
  postprocess to come) alongside.
- ``examples``: the paper's four examples at 30 degrees, vertex counts only.

Peak memory: each timed case is run once more in a fresh subprocess per side, which resets
the kernel's peak-RSS mark after imports, warm-up and input construction, and reports the
peak resident set size during the run over the RSS just before it. Python-side tools such as
tracemalloc miss numba's allocations.

Run: ``.venv/bin/python benchmarks/bench_core.py [--reps 3] [--quick] [--no-memory]
[--json FILE] [--examples-only]``; it prints markdown. ``benchmarks/run.py`` runs it and writes
RESULTS.md.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import resource
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

EXAMPLES = ROOT / "resources" / "examples"
EXAMPLE_NAMES = ("spiral", "strip", "circles", "angles")

# Area limits of the quality case: Triangle pq30a<A> gives 99,027 and 988,348 triangles.
QUALITY_AREAS = {"1e5": 1.6e-5, "1e6": 1.6e-6}


# -- inputs ------------------------------------------------------------------------------------

def random_points(n: int, seed: int = 0) -> np.ndarray:
    """(n, 2) float64 uniform random points in the unit square."""
    return np.random.default_rng(seed).random((n, 2))


@dataclass
class Pslg:
    """A planar straight-line graph in both tools' terms."""

    vertices: np.ndarray
    segments: np.ndarray
    segment_markers: np.ndarray
    region_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    holes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def geometry(self):
        from meshcore import Geometry

        return Geometry(vertices=self.vertices, segments=self.segments,
                        segment_markers=self.segment_markers, region_points=self.region_points,
                        region_ids=self.region_ids, holes=self.holes)

    def triangle_input(self) -> dict:
        d = {"vertices": self.vertices, "segments": self.segments,
             "segment_markers": self.segment_markers.reshape(-1, 1)}
        if len(self.region_points):
            d["regions"] = np.column_stack([self.region_points, self.region_ids,
                                            np.zeros(len(self.region_ids))])
        if len(self.holes):
            d["holes"] = self.holes
        return d


def _loop(first: int, count: int) -> np.ndarray:
    i = np.arange(count)
    return np.stack([first + i, first + (i + 1) % count], axis=1)


def _square_boundary(n_side: int) -> np.ndarray:
    """Counter-clockwise points on the unit square's boundary, ``n_side`` per side."""
    t = np.arange(n_side) / n_side
    zero, one = np.zeros(n_side), np.ones(n_side)
    return np.concatenate([np.stack([t, zero], 1), np.stack([one, t], 1),
                           np.stack([1 - t, one], 1), np.stack([zero, 1 - t], 1)])


def circles_pslg(n_grid: int = 40, n_segments: int = 56, n_side: int = 2600) -> Pslg:
    """A unit square with an ``n_grid`` x ``n_grid`` grid of circular interface loops of
    ``n_segments`` segments each, and ``n_side`` boundary vertices per side. The default has
    1600 x 56 + 4 x 2600 = 100,000 vertices, all on segments."""
    outer = _square_boundary(n_side)
    spacing = 1.0 / n_grid
    radius = 0.4 * spacing
    angle = 2 * np.pi * np.arange(n_segments) / n_segments
    ring = radius * np.stack([np.cos(angle), np.sin(angle)], 1)
    centres = (np.stack(np.meshgrid(np.arange(n_grid), np.arange(n_grid)), -1).reshape(-1, 2)
               + 0.5) * spacing
    circles = (centres[:, None, :] + ring[None, :, :]).reshape(-1, 2)
    vertices = np.concatenate([outer, circles])
    segments = [_loop(0, len(outer))]
    segments += [_loop(len(outer) + k * n_segments, n_segments) for k in range(len(centres))]
    segments = np.concatenate(segments)
    markers = np.full(len(segments), 2, np.int32)
    markers[: len(outer)] = 1
    return Pslg(vertices, segments, markers)


def chords_pslg(n_points: int = 100_000, n_lines: int = 200, seed: int = 0) -> Pslg:
    """``n_points`` random points in the unit square cut by ``n_lines`` horizontal interface
    segments from side to side, each a single segment crossing ~sqrt(n_points) edges."""
    y = (np.arange(n_lines) + 0.5) / n_lines
    left = np.stack([np.zeros(n_lines), y], 1)
    right = np.stack([np.ones(n_lines), y], 1)
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inner = 1e-3 + (1 - 2e-3) * random_points(n_points, seed)
    vertices = np.concatenate([corners, left, right, inner])
    il = 4 + np.arange(n_lines)
    ir = 4 + n_lines + np.arange(n_lines)
    # Boundary: bottom, right side upwards, top, left side downwards.
    right_chain = np.concatenate([[1], ir, [2]])
    left_chain = np.concatenate([[3], il[::-1], [0]])
    boundary = [[0, 1]]
    boundary += list(zip(right_chain[:-1], right_chain[1:], strict=True))
    boundary += [[2, 3]]
    boundary += list(zip(left_chain[:-1], left_chain[1:], strict=True))
    boundary = np.array(boundary, np.int64)
    lines = np.stack([il, ir], 1)
    segments = np.concatenate([boundary, lines])
    markers = np.concatenate([np.ones(len(boundary), np.int32), np.full(n_lines, 2, np.int32)])
    return Pslg(vertices, segments, markers)


def disc_square_pslg(n_segments: int = 64) -> Pslg:
    """The unit square with a centred circular interface of radius 0.3, and two region
    seeds (material 1 outside the circle, 2 inside)."""
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    angle = 2 * np.pi * np.arange(n_segments) / n_segments
    circle = 0.5 + 0.3 * np.stack([np.cos(angle), np.sin(angle)], 1)
    vertices = np.concatenate([square, circle])
    segments = np.concatenate([_loop(0, 4), _loop(4, n_segments)])
    markers = np.concatenate([np.ones(4, np.int32), np.full(n_segments, 2, np.int32)])
    return Pslg(vertices, segments, markers, np.array([[0.05, 0.05], [0.5, 0.5]]),
                np.array([1, 2], np.int64))


def example_pslg(name: str) -> Pslg:
    from meshcore.io import read_geometry

    g = read_geometry(EXAMPLES / f"{name}.poly")
    return Pslg(g.vertices, g.segments, g.segment_markers, g.region_points, g.region_ids,
                g.holes)


# -- cases -------------------------------------------------------------------------------------

@dataclass
class Case:
    """A benchmark input and the runs to time on it (``runs[name](inputs) -> output``)."""

    kind: str
    size: str
    inputs: object
    runs: dict
    label: str = ""


def area_switch(area: float) -> str:
    """``area`` for Triangle's ``a`` switch: positional digits, since Triangle's switch parser
    reads no exponent (``a1.6e-05`` would be area 1.6, then the switches ``e``, ``-``, ...)."""
    return np.format_float_positional(area, trim="-")


def make_case(kind: str, size: str) -> Case:
    """The case ``kind`` at ``size``: a point count for delaunay and cdt-chords, the grid
    side for cdt-circles (``"40"`` is the 1e5-vertex default), an area key of QUALITY_AREAS or
    a number for quality."""
    import triangle as tr

    from meshcore import delaunay, mesh_geometry, triangulate

    if kind == "delaunay":
        p = random_points(int(float(size)))
        return Case(kind, size, p, {
            "ours": lambda p: delaunay(p),
            "triangle": lambda p: tr.triangulate({"vertices": p}, ""),
        })
    if kind in ("cdt-circles", "cdt-chords"):
        if kind == "cdt-circles":
            n_grid = int(size)
            pslg = circles_pslg(n_grid, 56 if n_grid >= 10 else 16,
                                2600 if n_grid >= 10 else 10 * n_grid)
            label = f"{n_grid * n_grid:,} circles, {len(pslg.vertices):,} vertices"
        else:
            n = int(float(size))
            n_lines = max(4, int(round(200 * math.sqrt(n / 1e5))))
            pslg = chords_pslg(n, n_lines)
            label = f"{n:,} points, {n_lines} chords"
        inputs = (pslg.geometry(), pslg.triangle_input())
        return Case(kind, size, inputs, {
            "ours": lambda i: triangulate(i[0]),
            "triangle": lambda i: tr.triangulate(i[1], "p"),
        }, label)
    if kind == "quality":
        area = QUALITY_AREAS.get(size) or float(size)
        pslg = disc_square_pslg()
        inputs = (pslg.geometry(), pslg.triangle_input())
        a = area_switch(area)
        return Case(kind, size, inputs, {
            "ours": lambda i: mesh_geometry(i[0], min_angle=30, max_area=area),
            "triangle": lambda i: tr.triangulate(i[1], f"pq30a{a}"),
            "triangle D": lambda i: tr.triangulate(i[1], f"pq30Da{a}"),
        }, f"A = {area:g}")
    raise ValueError(f"unknown case {kind!r}")


_WARM = False


def warm_up() -> None:
    """Load every kernel and run each path of ours (and Triangle) once on a small input."""
    global _WARM
    if _WARM:
        return
    for kind, size in (("delaunay", "2000"), ("cdt-circles", "3"), ("cdt-chords", "2000"),
                       ("quality", "1e-3")):
        case = make_case(kind, size)
        for run in case.runs.values():
            run(case.inputs)
    _WARM = True


def time_case(case: Case, reps: int) -> tuple[dict, dict, dict]:
    """Best-of-``reps`` seconds per run name, alternating the order of the runs.

    Returns ``(best seconds, output of the best run, seconds of each repetition)``.
    """
    names = list(case.runs)
    best = dict.fromkeys(names, math.inf)
    output = {}
    every = {name: [] for name in names}
    for rep in range(reps):
        for name in (names if rep % 2 == 0 else names[::-1]):
            gc.collect()
            started = time.perf_counter()
            out = case.runs[name](case.inputs)
            seconds = time.perf_counter() - started
            every[name].append(seconds)
            if seconds < best[name]:
                best[name] = seconds
                output[name] = out
            del out
    return best, output, every


# -- peak memory, one subprocess per case and side --------------------------------------------

def _status_mb(field_name: str) -> float | None:
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith(field_name + ":"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def _reset_peak() -> bool:
    """Reset the kernel's peak-RSS mark to the current RSS (Linux 4.0+: clear_refs 5)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def rss_child(kind: str, size: str, side: str) -> dict:
    """In a fresh process: warm up, build the inputs, reset the peak-RSS mark, run once.

    The baseline is the RSS just before the run (imports, numba, inputs); the peak is the
    high-water mark during it. Where the mark cannot be reset, ``getrusage``'s lifetime peak
    is used, which hides a run that stays below the warm-up's peak (``"method"`` says which).
    """
    warm_up()
    case = make_case(kind, size)
    gc.collect()
    if _reset_peak() and _status_mb("VmHWM") is not None:
        base = _status_mb("VmRSS")
        case.runs[side](case.inputs)
        peak = _status_mb("VmHWM")
        method = "VmHWM"
    else:
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux
        case.runs[side](case.inputs)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        method = "ru_maxrss"
    return {"baseline_mb": base, "peak_mb": peak, "delta_mb": peak - base, "method": method}


def measure_rss(kind: str, size: str, side: str) -> dict | None:
    """Peak RSS of one run of ``side`` in a subprocess; None if the subprocess failed."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--rss", kind, size, side]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=900)
    if done.returncode != 0:
        sys.stderr.write(done.stderr)
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


# -- checks outside the timing ---------------------------------------------------------------

def _edge_keys(triangles: np.ndarray) -> np.ndarray:
    t = np.asarray(triangles, np.int64).reshape(-1, 3)
    u = t.reshape(-1)
    w = np.roll(t, -1, axis=1).reshape(-1)
    return np.unique(np.minimum(u, w) << 32 | np.maximum(u, w))


def same_edges(ours_triangles, theirs_triangles) -> bool:
    """Whether two triangulations of the same vertex numbering have the same edges."""
    a = _edge_keys(ours_triangles)
    b = _edge_keys(theirs_triangles)
    return len(a) == len(b) and bool((a == b).all())


def triangle_mesh(out: dict):
    """Triangle's output as our Mesh (constrained edges marked), for our statistics."""
    from meshcore.mesh import Mesh

    segments = out.get("segments")
    markers = out.get("segment_markers")
    return Mesh.from_arrays(out["vertices"], out["triangles"], segments=segments,
                            segment_markers=None if markers is None else markers.ravel())


def mesh_quality(mesh, min_angle: float = 30.0) -> dict:
    from meshcore.quality import stage_row

    row = stage_row(mesh, min_angle)
    return {"min_angle": row["min_angle"], "boundary_obtuse": row["boundary_obtuse"],
            "constrained": row.get("constrained", {}).get("triangles", 0),
            "constrained_min_angle": row.get("constrained", {}).get("min_angle")}


# -- the benchmarks ----------------------------------------------------------------------------

def _rss(kind, size, sides, memory) -> dict:
    return {side: (measure_rss(kind, size, side) if memory else None) for side in sides}


def bench_delaunay(n: int, reps: int = 3, memory: bool = False) -> dict:
    """Delaunay of ``n`` random points: best times, triangle counts, edge agreement."""
    warm_up()
    case = make_case("delaunay", str(n))
    best, out, every = time_case(case, reps)
    ours, theirs = out["ours"], out["triangle"]
    return {"case": "Delaunay, random points", "size": f"{n:,} points", "reps": reps,
            "ours_s": best["ours"], "triangle_s": best["triangle"],
            "ratio": best["ours"] / best["triangle"],
            "ours_triangles": ours.n_triangles, "triangle_triangles": len(theirs["triangles"]),
            "same_count": ours.n_triangles == len(theirs["triangles"]),
            "same_edges": same_edges(ours.triangles, theirs["triangles"]),
            "every": every, "memory": _rss("delaunay", str(n), ("ours", "triangle"), memory)}


def bench_cdt(kind: str = "cdt-circles", size: str = "40", reps: int = 3,
              memory: bool = False) -> dict:
    """CDT (no refinement) of ``cdt-circles`` (grid side ``size``) or ``cdt-chords``
    (``size`` random points): best times, triangle counts, edge agreement."""
    warm_up()
    case = make_case(kind, size)
    best, out, every = time_case(case, reps)
    ours, theirs = out["ours"], out["triangle"]
    geometry = case.inputs[0]
    title = ("CDT, circular interfaces" if kind == "cdt-circles"
             else "CDT, long interface chords")
    # Both keep the input numbering when no vertex is added (no crossings, no duplicates).
    comparable = ours.n_vertices == len(theirs["vertices"]) == geometry.n_vertices
    return {"case": title, "size": case.label, "reps": reps,
            "ours_s": best["ours"], "triangle_s": best["triangle"],
            "ratio": best["ours"] / best["triangle"],
            "ours_triangles": ours.n_triangles, "triangle_triangles": len(theirs["triangles"]),
            "same_count": ours.n_triangles == len(theirs["triangles"]),
            "same_edges": (same_edges(ours.triangles, theirs["triangles"]) if comparable
                           else None),
            "every": every, "memory": _rss(kind, size, ("ours", "triangle"), memory)}


def bench_quality(size: str = "1e5", reps: int = 3, memory: bool = False) -> dict:
    """Quality mesh at 30 degrees with an area limit: vertices, times (with our stage
    breakdown: CDT, Lepp refinement and postprocess, statistics), min angles and
    boundary-obtuse counts."""
    warm_up()
    case = make_case("quality", size)
    area = QUALITY_AREAS.get(size) or float(size)
    best, out, every = time_case(case, reps)
    result, tri_q, tri_d = out["ours"], out["triangle"], out["triangle D"]
    cdt_s = result.seconds.get("delaunay", 0.0)
    # The refinement: the Lepp stage and the nonobtuse postprocess that follows it.
    lepp_s = result.seconds.get("lepp", 0.0) + result.seconds.get("obtuse", 0.0)
    ours_q = mesh_quality(result.mesh)
    q_q = mesh_quality(triangle_mesh(tri_q))
    d_q = mesh_quality(triangle_mesh(tri_d))
    return {"case": "Quality 30 deg, square + circle", "size": case.label, "area": area,
            "reps": reps,
            "ours_vertices": result.mesh.n_vertices, "ours_triangles": result.mesh.n_triangles,
            "triangle_vertices": len(tri_q["vertices"]),
            "triangle_triangles": len(tri_q["triangles"]),
            "triangle_d_vertices": len(tri_d["vertices"]),
            "triangle_d_triangles": len(tri_d["triangles"]),
            "vertex_ratio": result.mesh.n_vertices / len(tri_q["vertices"]),
            "vertex_ratio_d": result.mesh.n_vertices / len(tri_d["vertices"]),
            "ours_s": best["ours"], "ours_cdt_s": cdt_s, "ours_lepp_s": lepp_s,
            "ours_stats_s": best["ours"] - cdt_s - lepp_s,
            "triangle_s": best["triangle"], "triangle_d_s": best["triangle D"],
            "ratio": best["ours"] / best["triangle"],
            "ratio_no_stats": (cdt_s + lepp_s) / best["triangle"],
            "ratio_d_no_stats": (cdt_s + lepp_s) / best["triangle D"],
            "ours_min_angle": ours_q["min_angle"], "triangle_min_angle": q_q["min_angle"],
            "triangle_d_min_angle": d_q["min_angle"],
            "ours_b_obtuse": ours_q["boundary_obtuse"],
            "triangle_b_obtuse": q_q["boundary_obtuse"],
            "triangle_d_b_obtuse": d_q["boundary_obtuse"],
            "every": every,
            "memory": _rss("quality", size, ("ours", "triangle", "triangle D"), memory)}


def bench_examples(names=EXAMPLE_NAMES) -> list[dict]:
    """The paper's examples at 30 degrees: our Lepp-stage mesh against Triangle pq30 and
    pq30D (vertices, triangles, b-obtuse triangles, min angle over improvable triangles)."""
    import triangle as tr

    from meshcore import mesh_geometry

    rows = []
    for name in names:
        pslg = example_pslg(name)
        result = mesh_geometry(pslg.geometry(), min_angle=30)
        lepp = result.stages["lepp"]
        row = {"example": name, "input_vertices": len(pslg.vertices),
               "ours_vertices": lepp["vertices"], "ours_triangles": lepp["triangles"],
               "ours_b_obtuse": lepp["boundary_obtuse"], "ours_min_angle": lepp["min_angle"]}
        for key, switches in (("triangle", "pq30"), ("triangle_d", "pq30D")):
            theirs = tr.triangulate(pslg.triangle_input(), switches)
            quality = mesh_quality(triangle_mesh(theirs))
            row[f"{key}_vertices"] = len(theirs["vertices"])
            row[f"{key}_triangles"] = len(theirs["triangles"])
            row[f"{key}_b_obtuse"] = quality["boundary_obtuse"]
            row[f"{key}_min_angle"] = quality["min_angle"]
        rows.append(row)
    return rows


# -- the report --------------------------------------------------------------------------------

def _mb(mem: dict | None) -> str:
    return "n/a" if mem is None else f"{mem['delta_mb']:.0f}"


def _yes(value) -> str:
    return "n/a" if value is None else ("yes" if value else "**no**")


def _deg(value) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def format_timing(rows: list[dict]) -> str:
    lines = ["| case | size | ours (s) | Triangle (s) | time ratio ours/Triangle | "
             "triangles ours | triangles Triangle | same count | same edges | "
             "peak MB ours / Triangle |",
             "|---|---|---:|---:|---:|---:|---:|:---:|:---:|---:|"]
    for r in rows:
        mem = r.get("memory") or {}
        lines.append(
            f"| {r['case']} | {r['size']} | {r['ours_s']:.3f} | {r['triangle_s']:.3f} | "
            f"**{r['ratio']:.2f}** | {r['ours_triangles']:,} | {r['triangle_triangles']:,} | "
            f"{_yes(r['same_count'])} | {_yes(r['same_edges'])} | "
            f"{_mb(mem.get('ours'))} / {_mb(mem.get('triangle'))} |")
    return "\n".join(lines)


def format_quality(rows: list[dict]) -> str:
    vert = ["| A | vertices ours | Triangle -pq30a | ratio | Triangle -pq30Da | ratio vs D | "
            "triangles ours / -pq30a | min angle ours / -pq30a / -pq30Da | "
            "b-obtuse ours / -pq30a / -pq30Da |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    times = ["| A | ours (s) | = CDT | + Lepp and postprocess | + statistics | "
             "Triangle -pq30a (s) | time ratio | ratio without statistics | Triangle -pq30Da (s) | "
             "ratio vs -pq30Da without statistics | peak MB ours / -pq30a / -pq30Da |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        mem = r.get("memory") or {}
        vert.append(
            f"| {r['area']:g} | {r['ours_vertices']:,} | {r['triangle_vertices']:,} | "
            f"**{r['vertex_ratio']:.3f}** | {r['triangle_d_vertices']:,} | "
            f"{r['vertex_ratio_d']:.3f} | "
            f"{r['ours_triangles']:,} / {r['triangle_triangles']:,} | "
            f"{_deg(r['ours_min_angle'])} / {_deg(r['triangle_min_angle'])} / "
            f"{_deg(r['triangle_d_min_angle'])} | {r['ours_b_obtuse']} / "
            f"{r['triangle_b_obtuse']} / {r['triangle_d_b_obtuse']} |")
        times.append(
            f"| {r['area']:g} | {r['ours_s']:.3f} | {r['ours_cdt_s']:.4f} | "
            f"{r['ours_lepp_s']:.3f} | {r['ours_stats_s']:.3f} | {r['triangle_s']:.3f} | "
            f"**{r['ratio']:.2f}** | {r['ratio_no_stats']:.2f} | {r['triangle_d_s']:.3f} | "
            f"{r['ratio_d_no_stats']:.2f} | {_mb(mem.get('ours'))} / {_mb(mem.get('triangle'))} / "
            f"{_mb(mem.get('triangle D'))} |")
    return "\n".join(vert) + "\n\n" + "\n".join(times)


def format_examples(rows: list[dict]) -> str:
    lines = ["| example | input vertices | vertices ours (Lepp) | Triangle -pq30 | ratio | "
             "Triangle -pq30D | ratio vs D | b-obtuse ours / -pq30 / -pq30D | "
             "min angle ours* / -pq30 / -pq30D |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| {r['example']} | {r['input_vertices']} | {r['ours_vertices']} | "
            f"{r['triangle_vertices']} | {r['ours_vertices'] / r['triangle_vertices']:.2f} | "
            f"{r['triangle_d_vertices']} | "
            f"{r['ours_vertices'] / r['triangle_d_vertices']:.2f} | "
            f"{r['ours_b_obtuse']} / {r['triangle_b_obtuse']} / {r['triangle_d_b_obtuse']} | "
            f"{_deg(r['ours_min_angle'])} / {_deg(r['triangle_min_angle'])} / "
            f"{_deg(r['triangle_d_min_angle'])} |")
    return "\n".join(lines)


EXAMPLES_HEADING = (
    "### The paper's four examples (min angle 30)\n\n"
    "Ours is the Lepp stage, before the nonobtuse postprocess (the final counts are in "
    "docs/paper-comparison.md). *Our min angle is over the Lepp-improvable triangles (the "
    "paper's convention); Triangle's is over all triangles, so it includes the input's own "
    "small angles.\n\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=3, help="repetitions per case (best kept)")
    parser.add_argument("--reps-1e6", type=int, default=None,
                        help="repetitions for the 1e6 cases (default: --reps)")
    parser.add_argument("--quick", action="store_true", help="the 1e5 cases only")
    parser.add_argument("--no-memory", action="store_true", help="skip peak-memory runs")
    parser.add_argument("--json", metavar="FILE", help="also write the raw results here")
    parser.add_argument("--examples-only", action="store_true",
                        help="only the paper's four examples (their section of the report)")
    parser.add_argument("--rss", nargs=3, metavar=("KIND", "SIZE", "SIDE"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.rss:
        print(json.dumps(rss_child(*args.rss)))
        return 0
    memory = not args.no_memory
    reps = args.reps
    reps_big = args.reps_1e6 or reps
    say = sys.stderr.write
    if args.examples_only:
        print(EXAMPLES_HEADING + format_examples(bench_examples()))
        return 0

    timing, quality = [], []
    for n in ((100_000,) if args.quick else (100_000, 1_000_000)):
        say(f"delaunay {n}\n")
        timing.append(bench_delaunay(n, reps if n < 1e6 else reps_big, memory))
    say("cdt-circles\n")
    timing.append(bench_cdt("cdt-circles", "40", reps, memory))
    say("cdt-chords\n")
    timing.append(bench_cdt("cdt-chords", "100000", reps, memory))
    for size in (("1e5",) if args.quick else ("1e5", "1e6")):
        say(f"quality {size}\n")
        quality.append(bench_quality(size, reps if size == "1e5" else reps_big, memory))
    say("examples\n")
    examples = bench_examples()

    reps_note = f"best of {reps}" + (f" ({reps_big} for the 1e6 cases)" if reps_big != reps
                                     else "")
    mem_note = ("peak MB: peak resident set size during one run in a fresh subprocess, over "
                "its RSS just before the run (imports, numba, inputs: baseline not counted)"
                if memory else "peak memory not measured (--no-memory)")
    print("### Triangulation (no refinement)\n")
    print(f"Times: {reps_note}, warm, ours and Triangle alternating in one process. "
          f"Ratio below 1: we are faster. {mem_note}.\n")
    print(format_timing(timing))
    print("\n### Quality meshes (min angle 30, area limit A)\n")
    print("Ours is `mesh_geometry(g, min_angle=30, max_area=A)` (statistics on, as the CLI "
          "and app run it); its time splits into the CDT, the Lepp refinement and the nonobtuse "
          "postprocess (including the Refiner's set-up and copy of the mesh) and the statistics "
          "(`stage_row` three times, and the postprocess's expected counts), "
          "which Triangle does not compute. Vertex ratio below 1: we use fewer points. Min "
          "angle is over all triangles; b-obtuse counts triangles with an obtuse angle "
          "opposite a boundary or interface edge (our statistics on both tools' meshes).\n")
    print(format_quality(quality))
    print("\n" + EXAMPLES_HEADING + format_examples(examples))
    if args.json:
        Path(args.json).write_text(json.dumps(
            {"timing": timing, "quality": quality, "examples": examples}, indent=1,
            default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
