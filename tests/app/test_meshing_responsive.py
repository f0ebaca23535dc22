"""The meshing worker leaves the GUI thread free and can be cancelled during a long run.

A timer on the GUI thread ticks every 5 ms while the worker refines a unit square with a tiny
area limit (millions of points, as long as a runaway); the longest gap between ticks is how
long the GUI thread had to wait. It is printed (the machine is shared, so no threshold is
asserted; `pytest -s` shows it), and the run is cancelled part-way: the cancel must take
effect and stop the run. The progress reported keeps moving (it used to sit at 95%).
"""

from __future__ import annotations

import time

from PySide6 import QtCore

from app.meshing import MeshJob
from meshcore import Geometry, mesh_geometry

SQUARE = Geometry([(0, 0), (1, 0), (1, 1), (0, 1)], [(0, 1), (1, 2), (2, 3), (3, 0)])


def test_a_long_run_leaves_the_gui_thread_free_and_cancels(qtbot):
    # Kernels load (from numba's cache, holding the GIL) at their first call in a process:
    # the app does that at its start, not at each run; so does this test.
    mesh_geometry(SQUARE, max_area=1e-3)
    ticks = []
    timer = QtCore.QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    # Millions of triangles: far more than the run is given before it is cancelled.
    job = MeshJob(SQUARE, 30.0, 2e-7)
    progress = []
    job.progressed.connect(lambda fraction, message: progress.append(fraction))
    outcome = []
    job.cancelled.connect(lambda: outcome.append("cancelled"))
    job.succeeded.connect(lambda result: outcome.append("succeeded"))
    job.failed.connect(lambda error: outcome.append(f"failed: {error}"))
    timer.start()
    job.start()
    # Let it refine for a while (past the triangulation and into the Lepp loop).
    qtbot.waitUntil(lambda: any(f > 0.2 for f in progress), timeout=120000)
    qtbot.wait(1500)
    cancel_at = time.perf_counter()
    job.cancel()
    with qtbot.waitSignal(job.finished, timeout=120000):
        pass
    stopped_after = time.perf_counter() - cancel_at
    timer.stop()
    assert outcome == ["cancelled"], outcome
    assert len(set(progress)) > 10 and max(progress) < 0.95
    gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False)]
    print(f"\nGUI timer: {len(ticks)} ticks, longest gap {1000 * max(gaps):.1f} ms; "
          f"cancel took effect after {1000 * stopped_after:.1f} ms")
    assert len(ticks) > 100
