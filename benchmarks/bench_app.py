"""Redraw time of the app's layers for a mesh of about 1e5 triangles (offscreen).

Prints one table row: triangles, the time to compute the display arrays (MeshData and the
boundary Voronoi points), to build the layer paths, and to render the canvas once.
Run: QT_QPA_PLATFORM=offscreen .venv/bin/python benchmarks/bench_app.py [n_triangles]
The test mesh comes from the `triangle` package (a benchmark-only dependency).
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402


def disc_mesh(n_triangles: int):
    import triangle as tr

    from meshcore.mesh import Mesh

    n = 400
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.stack([np.cos(angle), np.sin(angle)], 1)
    s = np.stack([np.arange(n), (np.arange(n) + 1) % n], 1)
    area = np.pi / n_triangles * 1.5
    out = tr.triangulate({"vertices": v, "segments": s}, f"pq25a{area:.10f}")
    return Mesh.from_arrays(out["vertices"], out["triangles"],
                            np.ones(len(out["triangles"]), np.int32), out["segments"],
                            np.ones(len(out["segments"]), np.int32))


def main(argv: list[str]) -> int:
    n_target = int(argv[1]) if len(argv) > 1 else 100_000
    from PySide6 import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from app.main_window import MainWindow
    from app.mesh_data import MeshData

    mesh = disc_mesh(n_target)
    window = MainWindow(autosave_seconds=0)
    window.resize(1280, 800)
    window.show()
    app.processEvents()
    # Warm up the compiled kernels (numba) on a small mesh first.
    small = disc_mesh(2000)
    window.layers.set_mesh(MeshData(small), window.document.state)
    _ = MeshData(small).boundary_centres
    rows = []
    for _ in range(3):
        t0 = time.perf_counter()
        data = MeshData(mesh)
        _ = data.boundary_centres, data.small_angle_mask, data.constrained
        t1 = time.perf_counter()
        window.layers.set_mesh(data, window.document.state)
        t2 = time.perf_counter()
        window.canvas.fit((-1.05, -1.05, 1.05, 1.05))
        window.canvas.viewport().repaint()
        window.canvas.grab()
        t3 = time.perf_counter()
        rows.append((t1 - t0, t2 - t1, t3 - t2))
    arrays, paths, render = np.min(np.array(rows), axis=0)
    print("| triangles | display arrays (s) | layer paths (s) | render (s) | total (s) |")
    print("|---:|---:|---:|---:|---:|")
    print(f"| {mesh.n_triangles} | {arrays:.3f} | {paths:.3f} | {render:.3f} | "
          f"{arrays + paths + render:.3f} |")
    window.document.undo_stack.setClean()
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
