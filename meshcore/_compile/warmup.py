"""``python -m meshcore._compile.warmup``: compile every kernel into numba's cache, once, at set-up.

numba compiles a kernel the first time it is called and keeps the machine code in its cache
(``__pycache__`` beside the sources). Compiling all of them takes a minute or more; loading
them from the cache takes a fraction of a second. ``make`` runs this after installing, so the
first ``leppmesh mesh`` and the first app session start at full speed. It runs the paths the
command line, the API and the app take, on a small bundled example, in a temporary directory.
It runs them on numba's JIT even where the ahead-of-time kernels (:mod:`meshcore._compile.aot`) are
fresh: the JIT serves whenever those do not (numba code calling the kernels, other argument
types, a kernel edited since the last build), and the app runs on it.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path


def warm_up() -> float:
    """Run every compiled path once; returns the seconds it took."""
    from . import dispatch

    dispatch.require_jit("the warm-up fills numba's cache")
    from .. import Geometry, delaunay, triangulate
    from ..cli import main
    from ..control_volumes import control_volumes, corner_quads
    from ..examples import example_path
    from ..quality import angle_histogram, stage_row
    from ..refine import Refiner
    from ..voronoi import TriangleLocator, boundary_centres, triangle_edge_kinds, voronoi_edges

    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="leppmesh-warmup-") as directory:
        out = Path(directory)
        for name in ("circles", "angles"):
            code = main(["mesh", str(example_path(name)), "-o", str(out / f"{name}.vtu"),
                         "--stats", str(out / f"{name}.json"),
                         "--edges", str(out / f"{name}.csv"), "--quiet"])
            if code != 0:
                raise RuntimeError(f"warm-up meshing of {name} failed with exit code {code}")
    mesh = triangulate(Geometry(vertices=[[0, 0], [1, 0], [1, 1], [0, 1]],
                                segments=[[0, 1], [1, 2], [2, 3], [3, 0]]), min_angle=0)
    refiner = Refiner(mesh, min_angle=30, max_area=0.01)
    for _ in range(3):
        refiner.peek()
        refiner.step()
    refiner.back()
    refiner.run_to_phase_end()
    refiner.run_to_end()
    # Stepping to the end passes the growth of the work arrays and the phase change: the rare
    # paths of stepping.
    stepper = Refiner(mesh, min_angle=30, max_area=0.001)
    while stepper.step() is not None:
        pass
    final = refiner.mesh
    stage_row(final, 30)
    angle_histogram(final)
    control_volumes(final)
    corner_quads(final)
    corner_quads(final, [0, 1])
    voronoi_edges(final)
    boundary_centres(final)
    # What the app's document runs on every geometry it opens, to tell boundary segments
    # from interfaces (app/document.py): without these, its first step compiled them.
    triangle_edge_kinds(final)
    TriangleLocator(final.points, final.triangles).locate(final.points[:4] + 1e-3)
    delaunay([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.3, 0.3]])
    return time.perf_counter() - started


def record_compile() -> None:
    """Keep the count and time of a full compile beside numba's cache, for the estimate of
    the compile notice (:func:`meshcore._compile.notice.compile_record`); only a warm-up that
    compiled most kernels (not one that found them cached) measures that."""
    import json
    import os

    from . import notice
    from .sources import PACKAGE_DIR

    compiled, seconds = notice.compile_counts()
    if (os.environ.get("NUMBA_CACHE_DIR")
            or compiled < notice.compile_record()["functions"] // 2):
        return
    path = PACKAGE_DIR / "__pycache__" / notice.COMPILE_RECORD
    try:
        temporary = path.with_name(f"{path.name}.{os.getpid()}")
        temporary.write_text(json.dumps({"functions": compiled, "seconds": round(seconds, 1)}))
        os.replace(temporary, path)
    except OSError:
        pass


if __name__ == "__main__":
    seconds = warm_up()
    record_compile()
    print(f"compiled kernels are in numba's cache ({seconds:.1f} s)")
