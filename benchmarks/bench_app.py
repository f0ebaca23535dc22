"""The app's speed, offscreen: redrawing a large mesh, and stepping with a redraw per step.

Prints markdown tables:

1. Redraw of a mesh of about 1e5 triangles (best of 5): the display arrays (MeshData: angles,
   highlights, edges, constrained edges, the Voronoi points of boundary triangles), the layer
   paths (LayerStack.set_mesh), the statistics (the paper's row and the histogram), and one
   paint of the canvas; the total is what a new mesh costs before it is on screen.
2. Stepping on a mesh of about 1e4 triangles (the circles example refined to that size):
   Stepper.step() (refiner.step, peek, redraw of every visible layer, statistics) followed by
   processing the paint events, repeated; steps per second, and the time per step split up.
3. A long run in the worker thread (Run to end, about 1e6 triangles): the longest pause of the
   GUI thread's event loop while it runs, and the cost of Back afterwards.

Run: QT_QPA_PLATFORM=offscreen .venv/bin/python benchmarks/bench_app.py [n_triangles]
The 1e5 test mesh comes from the `triangle` package (a benchmark-only dependency).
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


def best(f, reps=5):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def redraw(app, window, n_target: int) -> list[str]:
    from app.mesh_data import MeshData
    from meshcore import quality

    mesh = disc_mesh(n_target)
    small = disc_mesh(2000)
    window.set_mesh(small)  # warm up the compiled kernels
    window.canvas.fit((-1.05, -1.05, 1.05, 1.05))
    app.processEvents()
    holder = {}

    def arrays():
        data = MeshData(mesh)
        _ = (data.small_angle_mask, data.boundary_obtuse_mask, data.interface_obtuse_mask,
             data.edges, data.constrained, data.boundary_centres, data.region_ids)
        holder["data"] = data

    def layers():
        window.layers.set_mesh(holder["data"], window.document.state)

    def stats():
        data = holder["data"]
        window.stats_panel.set_stages([("Final", quality.stage_row(mesh, 30.0))])
        window.stats_panel.set_angles(data.min_angles, data.max_angles, 30.0)

    def render():
        window.canvas.viewport().repaint()

    t_arrays = best(arrays)
    t_layers = best(layers)
    t_stats = best(stats)
    t_render = best(render)
    t_whole = best(lambda: (window.set_mesh(mesh), window.canvas.viewport().repaint()))
    total = t_arrays + t_layers + t_stats + t_render
    return [
        "| triangles | display arrays (ms) | layer paths (ms) | statistics (ms) | "
        "paint (ms) | sum (ms) | window.set_mesh + paint (ms) |",
        "|---:|---:|---:|---:|---:|---:|---:|",
        f"| {mesh.n_triangles} | {1e3 * t_arrays:.1f} | {1e3 * t_layers:.1f} | "
        f"{1e3 * t_stats:.1f} | {1e3 * t_render:.1f} | {1e3 * total:.1f} | "
        f"{1e3 * t_whole:.1f} |",
    ]


class PaintCounter:
    def __init__(self, widget):
        from PySide6 import QtCore

        class Filter(QtCore.QObject):
            def eventFilter(inner, obj, event):  # noqa: N805 - Qt's signature
                if event.type() == QtCore.QEvent.Type.Paint:
                    self.count += 1
                return False

        self.count = 0
        self.filter = Filter()
        widget.installEventFilter(self.filter)


def stepping(app, window, n_steps: int = 200) -> list[str]:
    from meshcore.cdt import build_cdt
    from meshcore.refine import Refiner

    window.min_angle_box.setValue(30.0)
    window.max_area_box.setValue(0.03)
    window.open_example("circles")
    stepper = window.stepper
    # Advance (at batch speed) to about 1e4 triangles, then step with a redraw each time.
    probe = Refiner(build_cdt(window.document.state.to_geometry()), max_area=0.03)
    while probe.mesh.n_triangles < 10_000 and probe.peek() is not None:
        probe.run_steps(200)
    stepper.advance(probe.n_inserted)
    app.processEvents()
    painted = PaintCounter(window.canvas.viewport())
    n_triangles = stepper.refiner.mesh.n_triangles
    parts = {"refiner": 0.0, "window": 0.0, "paint": 0.0}
    r = stepper.refiner
    original_step, original_peek = r.step, r.peek

    def timed(f, key):
        def g(*a, **k):
            t0 = time.perf_counter()
            out = f(*a, **k)
            parts[key] += time.perf_counter() - t0
            return out
        return g

    r.step, r.peek = timed(original_step, "refiner"), timed(original_peek, "refiner")
    t0 = time.perf_counter()
    taken = 0
    for _ in range(n_steps):
        t1 = time.perf_counter()
        if stepper.step() is None:
            break
        taken += 1
        t2 = time.perf_counter()
        parts["window"] += t2 - t1
        app.processEvents()
        parts["paint"] += time.perf_counter() - t2
    elapsed = time.perf_counter() - t0
    r.step, r.peek = original_step, original_peek
    parts["window"] -= parts["refiner"]
    per = {k: 1e3 * v / max(taken, 1) for k, v in parts.items()}
    return [
        "| triangles | steps | steps/s | refiner step+peek (ms) | redraw and statistics (ms) "
        "| paint (ms) | canvas paints |",
        "|---:|---:|---:|---:|---:|---:|---:|",
        f"| {n_triangles} | {taken} | {taken / elapsed:.0f} | {per['refiner']:.2f} | "
        f"{per['window']:.1f} | {per['paint']:.1f} | {painted.count} |",
    ]


def long_run(app, window) -> list[str]:
    from PySide6 import QtCore

    window.min_angle_box.setValue(30.0)
    window.max_area_box.setValue(0.0005)
    window.open_example("circles")
    stepper = window.stepper
    ticks = []
    timer = QtCore.QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    idle, done = [], []
    stepper.busyChanged.connect(lambda busy: None if busy else idle.append(time.perf_counter()))
    stepper.runFinished.connect(lambda: done.append(time.perf_counter()))
    timer.start()
    t0 = time.perf_counter()
    stepper.run_to_end()
    while not done:
        app.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 5)
    timer.stop()
    # Pauses of the GUI thread while the worker runs (up to the moment the result arrives);
    # the redraw of the result that follows is counted on its own.
    during = [t for t in ticks if t <= idle[0]]
    gaps = np.diff([t0, *during, idle[0]])
    n_triangles = stepper.refiner.mesh.n_triangles
    t1 = time.perf_counter()
    stepper.back()
    while stepper.busy:
        app.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 5)
    back = time.perf_counter() - t1
    window.max_area_box.setValue(0.0)
    return [
        "| triangles | run to end in the worker (s) | longest GUI pause meanwhile (ms) "
        "| median tick gap (ms) | redraw of the result (s) | Back after it (s) |",
        "|---:|---:|---:|---:|---:|---:|",
        f"| {n_triangles} | {idle[0] - t0:.2f} | {1e3 * gaps.max():.0f} | "
        f"{1e3 * np.median(gaps):.1f} | {done[0] - idle[0]:.2f} | {back:.2f} |",
    ]


def main(argv: list[str]) -> int:
    n_target = int(argv[1]) if len(argv) > 1 else 100_000
    from PySide6 import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from app.main_window import MainWindow

    window = MainWindow(autosave_seconds=0)
    window.resize(1280, 800)
    window.show()
    app.processEvents()
    lines = ["Redraw of a new mesh (best of 5):", "", *redraw(app, window, n_target), ""]
    lines += ["Stepping with a redraw after each step:", "", *stepping(app, window), ""]
    if n_target >= 100_000:
        lines += ["A long run in the worker thread:", "", *long_run(app, window)]
    print("\n".join(lines))
    window.stepper.shutdown()
    window.document.undo_stack.setClean()
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
