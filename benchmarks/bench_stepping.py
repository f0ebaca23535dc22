"""Stepping against batch: the same refinement, one call per insertion or all at once.

The app and ``--trace`` drive :class:`meshcore.refine.Refiner` through ``step()`` (one
insertion and its event record per call); batch runs call ``run_to_end()``. Both run the same
compiled loop, so the results are checked equal, bit for bit. A step calls the loop with its
state packed in one struct (meshcore.packed), so the call costs well under the insertion; the
issue's bar is a stepped run within 3x the batch run. Prints markdown.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from meshcore import Geometry, triangulate
from meshcore.refine import Refiner


def square_with_circle(n_circle: int = 64) -> Geometry:
    v = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    s = [(0, 1), (1, 2), (2, 3), (3, 0)]
    for i in range(n_circle):
        a = 2 * np.pi * i / n_circle
        v.append((0.5 + 0.3 * np.cos(a), 0.5 + 0.3 * np.sin(a)))
        s.append((4 + i, 4 + (i + 1) % n_circle))
    return Geometry(v, s, region_points=[(0.05, 0.05), (0.5, 0.5)], region_ids=[1, 2])


def run(max_area: float, reps: int) -> dict:
    cdt = triangulate(square_with_circle())
    # Load both paths' kernels before timing.
    Refiner(cdt, min_angle=30, max_area=max_area).run_to_end()
    warm = Refiner(cdt, min_angle=30, max_area=max_area)
    while warm.step() is not None:
        pass
    batch_times, step_times = [], []
    for _ in range(reps):
        batch = Refiner(cdt, min_angle=30, max_area=max_area)
        started = time.perf_counter()
        batch.run_to_end()
        batch_times.append(time.perf_counter() - started)
        stepped = Refiner(cdt, min_angle=30, max_area=max_area)
        started = time.perf_counter()
        while stepped.step() is not None:
            pass
        step_times.append(time.perf_counter() - started)
        assert np.array_equal(batch.mesh.points, stepped.mesh.points)
        assert np.array_equal(batch.mesh.triangles, stepped.mesh.triangles)
    return {"triangles": batch.mesh.n_triangles, "steps": batch.n_inserted,
            "batch": min(batch_times), "stepped": min(step_times)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    args, _ = parser.parse_known_args(argv)
    areas = [1.5e-4] if args.quick else [1.5e-4, 1.5e-5]
    print("| triangles | insertions | batch run_to_end (s) | stepped, one call each (s) "
          "| per step (µs) | stepped / batch | same mesh |")
    print("|---:|---:|---:|---:|---:|---:|:---:|")
    for area in areas:
        r = run(area, args.reps)
        print(f"| {r['triangles']:,} | {r['steps']:,} | {r['batch']:.4f} | {r['stepped']:.3f} "
              f"| {1e6 * r['stepped'] / r['steps']:.1f} | {r['stepped'] / r['batch']:.1f} "
              f"| yes |")


if __name__ == "__main__":
    main()
