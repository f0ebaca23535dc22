"""The whole job against Triangle -pq30DAa: in process, and as a whole command.

The job (issue #8): the unit square holding a circular interface of 64 segments (radius 0.3)
and one dangling interface segment, with two material regions; constrained Delaunay
triangulation, Lepp-Delaunay refinement at 30 degrees with an area limit A, the nonobtuse
postprocess, and a .vtu written. Triangle's peer is ``-pq30DAa<A>`` (conforming Delaunay, so
no obtuse angle opposite a boundary or interface edge; regional attributes): the same
guarantees.

Two figures, each side measured alternately (ours first on even repetitions), best of k:

- **in process**: the meshing alone, warm: ``mesh_geometry(g, min_angle=30, max_area=A,
  stats=False)`` against ``triangle.triangulate(pslg, "pq30DAa<A>")``;
- **whole process**: wall time of ``leppmesh mesh job.poly -o out.vtu --min-angle 30
  --max-area A`` (which prints its statistics table, here to /dev/null) against ``python
  triangle_job.py job.poly out.vtu A``, a script that reads the same .poly (a few lines of
  Python: Triangle's own ``triangle.load`` garbles the regions section), runs Triangle and
  writes the VTU with meshio (ours has its own writer, :mod:`meshcore.io.vtu`), region ids
  as cell data. Both start cold, as a user's command does, but with what ``make`` sets up:
  the ahead-of-time kernels built (``meshcore/_aot``, so no numba is loaded) and numba's
  kernel cache filled (for the JIT, where no C compiler built those).

Peak memory is each whole process's maximum resident set size (``wait4``), imports included,
measured through a small launcher process (Linux carries a parent's peak across fork and exec).
No thresholds: this prints numbers, it does not judge them.

Run: ``.venv/bin/python benchmarks/bench_pipeline.py [--reps 3] [--quick]``; prints markdown.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

# Area limits: Triangle -pq30DAa<A> gives about 1e5, 4e5 and 1e6 triangles on the job.
AREAS = {"1e5": 1.6e-5, "4e5": 4e-6, "1e6": 1.6e-6}

TRIANGLE_JOB = '''\
"""Read a .poly, run Triangle -pq30DAa<A>, write a .vtu with meshio (region ids as cell data).

The .poly is read here, not with triangle.load, whose reader garbles the regions section."""
import sys

import meshio
import numpy as np
import triangle

poly, out, area = sys.argv[1], sys.argv[2], sys.argv[3]
with open(poly) as f:
    rows = [line.split("#")[0].split() for line in f]
rows = iter([r for r in rows if r])
n_vertices, _, n_attributes, n_markers = map(int, next(rows))
vertex_rows = [next(rows) for _ in range(n_vertices)]
first = int(vertex_rows[0][0])  # numbering from 0 or 1, as the file's first vertex says
vertices = np.array([r[1:3] for r in vertex_rows], float)
n_segments, has_markers = map(int, next(rows))
segments = [next(rows) for _ in range(n_segments)]
pslg = {"vertices": vertices,
        "segments": np.array([s[1:3] for s in segments], int) - first,
        "segment_markers": np.array([s[3:4] or [0] for s in segments], int)}
for _ in range(int(next(rows)[0])):
    next(rows)  # holes: the job has none
regions = [next(rows)[1:5] for _ in range(int(next(rows)[0]))]
if regions:
    pslg["regions"] = np.array(regions, float)
mesh = triangle.triangulate(pslg, "pq30DAa" + area)
points = np.column_stack([mesh["vertices"], np.zeros(len(mesh["vertices"]))])
regions = mesh["triangle_attributes"].reshape(-1).astype(np.int32)
meshio.write(out, meshio.Mesh(points, [("triangle", mesh["triangles"])],
                              cell_data={"region": [regions]}), file_format="vtu")
'''


def job_geometry():
    """The job's geometry: square (marker 1), circle (marker 2), dangling segment (marker 3);
    material 1 outside the circle, 2 inside."""
    from meshcore import Geometry

    n = 64
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    angle = 2 * np.pi * np.arange(n) / n
    circle = 0.5 + 0.3 * np.stack([np.cos(angle), np.sin(angle)], 1)
    dangling = np.array([[0.05, 0.1], [0.15, 0.05]])
    vertices = np.concatenate([square, circle, dangling])
    segments = ([(i, (i + 1) % 4) for i in range(4)]
                + [(4 + i, 4 + (i + 1) % n) for i in range(n)] + [(4 + n, 5 + n)])
    markers = [1] * 4 + [2] * n + [3]
    return Geometry(vertices=vertices, segments=segments, segment_markers=markers,
                    region_points=[[0.05, 0.5], [0.5, 0.5]], region_ids=[1, 2])


def triangle_input(g) -> dict:
    regions = np.column_stack([g.region_points, g.region_ids, np.zeros(len(g.region_ids))])
    return {"vertices": g.vertices, "segments": g.segments,
            "segment_markers": np.asarray(g.segment_markers).reshape(-1, 1),
            "regions": regions}


def area_switch(area: float) -> str:
    """Positional digits: Triangle's switch parser reads no exponent."""
    return np.format_float_positional(area, trim="-")


def in_process(area: float, reps: int) -> dict:
    import triangle as tr

    from meshcore import mesh_geometry

    g = job_geometry()
    pslg = triangle_input(g)
    switches = "pq30DAa" + area_switch(area)
    mesh_geometry(g, min_angle=30, max_area=1e-2, stats=False)  # kernels loaded
    ours, theirs = [], []
    for rep in range(reps):
        for side in (("ours", "triangle") if rep % 2 == 0 else ("triangle", "ours")):
            started = time.perf_counter()
            if side == "ours":
                result = mesh_geometry(g, min_angle=30, max_area=area, stats=False)
                ours.append(time.perf_counter() - started)
            else:
                out = tr.triangulate(pslg, switches)
                theirs.append(time.perf_counter() - started)
    return {"ours": min(ours), "triangle": min(theirs),
            "triangles ours": result.mesh.n_triangles, "triangles triangle": len(out["triangles"]),
            "vertices ours": result.mesh.n_vertices, "vertices triangle": len(out["vertices"])}


# Linux keeps a process's peak RSS across fork and exec, so a command started straight from this
# (large) benchmark process would report this process's peak as its own. A small launcher
# process starts it instead and reports its child's peak on its own stdout.
_LAUNCHER = """
import os, sys
pid = os.fork()
if pid == 0:
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
    os.execv(sys.argv[1], sys.argv[1:])
_, status, usage = os.wait4(pid, 0)
print(usage.ru_maxrss)
sys.exit(os.waitstatus_to_exitcode(status))
"""


def _run_measured(command: list[str]) -> tuple[float, float]:
    """(wall seconds, peak RSS in MB) of one process, measured in its own process."""
    started = time.perf_counter()
    process = subprocess.run([sys.executable, "-S", "-c", _LAUNCHER, *command],
                             stdin=subprocess.DEVNULL, capture_output=True)
    seconds = time.perf_counter() - started
    if process.returncode != 0:
        stderr = process.stderr.decode(errors="replace")
        raise RuntimeError(f"{command[0]} failed: {stderr.strip()[-400:]}")
    return seconds, int(process.stdout.split()[-1]) / 1024


def whole_process(area: float, reps: int, directory: Path) -> dict:
    from meshcore.io import write_geometry

    poly = directory / "job.poly"
    write_geometry(job_geometry(), poly)
    script = directory / "triangle_job.py"
    script.write_text(TRIANGLE_JOB)
    leppmesh = str(Path(sys.executable).with_name("leppmesh"))
    ours_cmd = [leppmesh, "mesh", str(poly), "-o", str(directory / "ours.vtu"),
                "--min-angle", "30", "--max-area", repr(area)]
    theirs_cmd = [sys.executable, str(script), str(poly), str(directory / "triangle.vtu"),
                  area_switch(area)]
    _run_measured(ours_cmd)  # the kernel cache is filled, the files are in the page cache
    _run_measured(theirs_cmd)
    ours, theirs = [], []
    for rep in range(reps):
        order = (ours_cmd, theirs_cmd) if rep % 2 == 0 else (theirs_cmd, ours_cmd)
        for command in order:
            (ours if command is ours_cmd else theirs).append(_run_measured(command))
    return {"ours": min(s for s, _ in ours), "triangle": min(s for s, _ in theirs),
            "mb ours": max(m for _, m in ours), "mb triangle": max(m for _, m in theirs)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="the 1e5 size only, 2 reps")
    args, _ = parser.parse_known_args(argv)
    sizes = ["1e5"] if args.quick else list(AREAS)
    reps = 2 if args.quick else args.reps
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print("The job: unit square, circular interface (64 segments), one dangling interface "
          "segment, two materials; 30 degrees, area limit A, obtuse angles opposite boundary "
          "and interface edges removed, .vtu written. Peer: Triangle `-pq30DAa<A>`. "
          f"Best of {reps}, alternating. Ratio below 1: we are faster. Peak MB: each "
          "command's own peak RSS, measured in its own process (imports included). Load "
          f"average at the start: {load}.\n")
    print("| size | A | triangles ours / Triangle | in process ours (s) | Triangle (s) | "
          "**ratio** | whole process ours (s) | Triangle (s) | **ratio** | "
          "peak MB ours / Triangle |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory(prefix="leppmesh-bench-") as directory:
        for size in sizes:
            area = AREAS[size]
            inside = in_process(area, reps)
            whole = whole_process(area, reps, Path(directory))
            print(f"| {size} | {area:g} | {inside['triangles ours']:,} / "
                  f"{inside['triangles triangle']:,} | {inside['ours']:.3f} | "
                  f"{inside['triangle']:.3f} | **{inside['ours'] / inside['triangle']:.2f}** | "
                  f"{whole['ours']:.2f} | {whole['triangle']:.2f} | "
                  f"**{whole['ours'] / whole['triangle']:.2f}** | "
                  f"{whole['mb ours']:.0f} / {whole['mb triangle']:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
