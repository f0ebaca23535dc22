"""The .msh writer against meshio's, side by side in one process.

One mesh of about 1e6 triangles (a jittered grid in the unit square cut by an interface, two
regions, four segment markers, every group named), written by ``write_mesh(mesh, path,
msh_version=..., msh_binary=...)`` and by ``meshio.write(path, mesh, file_format=...,
binary=...)`` with the same content (points, triangles and lines, physical and elementary
tags, physical names), in each of Gmsh 2.2 ASCII (our default), 2.2 binary, 4.1 ASCII and 4.1
binary. The runs alternate (ours first on even repetitions, meshio's on odd ones) and each
keeps its best of k; the files are written to a temporary directory on the same disk, and the
time includes writing them. Every file is read back with meshio, and the coordinates of the
ASCII files must come back bit for bit (ours) to count.

No thresholds: this prints numbers. Run: ``.venv/bin/python benchmarks/bench_io.py
[--triangles 1000000] [--reps 3]``; it prints markdown.
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

FLAVOURS = {"2.2 ASCII": ("2.2", False, "gmsh22"), "2.2 binary": ("2.2", True, "gmsh22"),
            "4.1 ASCII": ("4.1", False, "gmsh"), "4.1 binary": ("4.1", True, "gmsh")}


def grid_mesh(n_triangles: int, seed: int = 0):
    """A jittered m x m grid of the unit square (2 m**2 triangles), regions 1 (y < 1/2) and
    2, the boundary in three named markers and the interface y = 1/2 in a fourth."""
    from meshcore.mesh import Mesh

    m = max(2, int(round((n_triangles / 2) ** 0.5)) // 2 * 2)
    x = np.linspace(0.0, 1.0, m + 1)
    X, Y = np.meshgrid(x, x)
    points = np.column_stack([X.ravel(), Y.ravel()])
    inner = (points > 0).all(axis=1) & (points < 1).all(axis=1) & (points[:, 1] != 0.5)
    rng = np.random.default_rng(seed)
    points[inner] += (rng.random((inner.sum(), 2)) - 0.5) * (0.4 / m)
    corner = (np.arange(m)[:, None] * (m + 1) + np.arange(m)[None, :]).ravel()
    triangles = np.concatenate([np.column_stack([corner, corner + 1, corner + m + 2]),
                                np.column_stack([corner, corner + m + 2, corner + m + 1])])
    regions = np.where(points[triangles].mean(axis=1)[:, 1] < 0.5, 1, 2)
    k = np.arange(m)
    bottom = np.column_stack([k, k + 1])
    top = bottom + m * (m + 1)
    left = np.column_stack([k * (m + 1), (k + 1) * (m + 1)])
    right = left + m
    middle = bottom + (m // 2) * (m + 1)
    segments = np.concatenate([bottom, top, left, right, middle])
    markers = np.repeat([2, 3, 1, 1, 4], m)
    mesh = Mesh.from_arrays(points, triangles, regions, segments=segments,
                            segment_markers=markers)
    mesh.region_names = {1: "oxide", 2: "nitride"}
    mesh.marker_names = {2: "substrate", 3: "gate", 4: "interface"}
    return mesh


def meshio_mesh(mesh, version: str):
    import meshio

    from meshcore.io.names import physical_groups

    groups = physical_groups(mesh)
    points = np.column_stack([mesh.points, np.zeros(mesh.n_vertices)])
    regions = np.asarray(mesh.regions, np.int32)
    markers = np.asarray(mesh.segment_markers, np.int32)
    # meshio's 4.1 writer needs each node's entity, (dimension, tag): ours puts them all on
    # the first surface.
    point_data = ({"gmsh:dim_tags": np.tile([2, 1], (mesh.n_vertices, 1))}
                  if version == "4.1" else {})
    return meshio.Mesh(
        points, [("triangle", np.asarray(mesh.triangles, np.int32)),
                 ("line", np.asarray(mesh.segments, np.int32))],
        cell_data={"gmsh:physical": [regions, markers],
                   "gmsh:geometrical": [regions, markers]},
        point_data=point_data,
        field_data={name: np.array(value) for name, value in groups.field_data().items()})


def _meshio_write(path, mesh, file_format: str, binary: bool) -> None:
    import meshio

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its notes on missing tags, which it fills in
        meshio.write(path, mesh, file_format=file_format, binary=binary)


def bench(n_triangles: int, reps: int, directory: Path) -> list[dict]:
    import meshio

    from meshcore.io import write_mesh

    mesh = grid_mesh(n_triangles)
    small = grid_mesh(200)
    write_mesh(small, directory / "warm.msh")  # loads the formatter's compiled code
    rows = []
    for label, (version, binary, file_format) in FLAVOURS.items():
        ours_path, theirs_path = directory / "ours.msh", directory / "theirs.msh"
        theirs_mesh = meshio_mesh(mesh, version)
        times = {"ours": [], "meshio": []}
        cpu = {"ours": [], "meshio": []}

        ours = functools.partial(write_mesh, mesh, ours_path, msh_version=version,
                                 msh_binary=binary)
        theirs = functools.partial(_meshio_write, theirs_path, theirs_mesh, file_format, binary)

        for rep in range(reps):
            order = [("ours", ours), ("meshio", theirs)]
            for name, run in order if rep % 2 == 0 else order[::-1]:
                started, started_cpu = time.perf_counter(), time.process_time()
                run()
                times[name].append(time.perf_counter() - started)
                cpu[name].append(time.process_time() - started_cpu)
        read = meshio.read(ours_path)
        exact = read.points[:, :2].tobytes() == np.asarray(mesh.points).tobytes()
        n_read = sum(len(block.data) for block in read.cells if block.type == "triangle")
        rows.append({"flavour": label, "triangles": mesh.n_triangles,
                     "vertices": mesh.n_vertices, "ours": min(times["ours"]),
                     "meshio": min(times["meshio"]), "ours_cpu": min(cpu["ours"]),
                     "meshio_cpu": min(cpu["meshio"]), "exact": exact,
                     "read_triangles": n_read, "ours_bytes": ours_path.stat().st_size,
                     "meshio_bytes": theirs_path.stat().st_size})
    return rows


def format_rows(rows: list[dict]) -> str:
    lines = ["| .msh | triangles | ours (s) | meshio (s) | meshio / ours | ours, CPU (s) | "
             "meshio, CPU (s) | ours (MB) | meshio (MB) | read back |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for row in rows:
        back = ("bit for bit" if row["exact"] else "NOT exact") + (
            "" if row["read_triangles"] == row["triangles"] else ", triangles missing")
        lines.append(f"| {row['flavour']} | {row['triangles']:,} | {row['ours']:.3f} | "
                     f"{row['meshio']:.3f} | {row['meshio'] / row['ours']:.1f} | "
                     f"{row['ours_cpu']:.3f} | {row['meshio_cpu']:.3f} | "
                     f"{row['ours_bytes'] / 1e6:.1f} | {row['meshio_bytes'] / 1e6:.1f} | "
                     f"{back} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--triangles", type=int, default=1_000_000)
    parser.add_argument("--reps", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(dir=ROOT / "benchmarks") as directory:
        rows = bench(args.triangles, args.reps, Path(directory))
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"Best of {args.reps}, alternating; wall-clock time, and the process's CPU time "
          f"(less sensitive to the other work on a shared machine: load average {load} "
          f"at the end), including writing the file ({rows[0]['vertices']:,} vertices). "
          "Read back: meshio reads each of our files, the coordinates compared bit for "
          "bit.\n")
    print(format_rows(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
