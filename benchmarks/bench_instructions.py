"""Instructions per meshing, counted by valgrind (callgrind), which no load on the machine
disturbs: for comparing two checkouts of leppmesh where wall-clock times would drown in noise.

For each checkout, meshes bench_pipeline's job (min angle 30, max area AREA) once and three
times in a fresh process under callgrind; (three - one) / 2 is the cost of one meshing, the
start-up (imports, loading the kernels) cancelled out. Run each checkout with a fresh
ahead-of-time module (``python -m meshcore._compile.aot`` in it): under valgrind numba's cache
does not serve (valgrind's CPU has other features, so numba compiles everything again), and
the script refuses a checkout where numba was imported (its module missing or stale).

Run: python benchmarks/bench_instructions.py CHECKOUT [CHECKOUT ...] [--area 1.6e-5]
(needs valgrind: ``apt-get install -y valgrind``)
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys

_CHILD = """
import sys
sys.path.insert(0, {bench!r})
import bench_pipeline
from meshcore.api import mesh_geometry
geometry = bench_pipeline.job_geometry()
for _ in range({runs}):
    result = mesh_geometry(geometry, min_angle=30, max_area={area!r}, stats=False)
print("triangles", result.mesh.n_triangles, "numba" in sys.modules)
"""


def count(checkout: str, runs: int, area: float) -> tuple[int, str]:
    code = _CHILD.format(bench=os.path.join(checkout, "benchmarks"), runs=runs, area=area)
    done = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
         "-c", code], cwd=checkout, env={**os.environ, "PYTHONPATH": checkout},
        capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{checkout}: {done.stdout.strip()} {done.stderr.strip()[-400:]}")
    collected = re.search(r"Collected : (\d+)", done.stderr)
    triangles = re.search(r"triangles (\d+) (\w+)", done.stdout)
    if triangles.group(2) != "False":
        raise SystemExit(f"{checkout}: numba was imported: the count would include compiling")
    return int(collected.group(1)), triangles.group(1)


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkouts", nargs="+")
    parser.add_argument("--area", type=float, default=1.6e-5)
    args = parser.parse_args(argv)
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install -y valgrind)")
    print(f"bench_pipeline's job at max area {args.area:g}, min angle 30, on the ahead-of-time "
          "module; instructions counted by callgrind.\n")
    print("| checkout | commit | triangles | instructions per meshing (M) |")
    print("|---|---|---:|---:|")
    for checkout in args.checkouts:
        commit = subprocess.run(["git", "-C", checkout, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
        one, triangles = count(checkout, 1, args.area)
        three, _ = count(checkout, 3, args.area)
        print(f"| {checkout} | {commit} | {triangles} | {(three - one) / 2 / 1e6:.1f} |",
              flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
