"""Python's cycle collector, run in the GUI thread only.

The app meshes, prepares pictures and steps in worker threads. Python's automatic cycle
collector runs in whichever thread happens to allocate when a threshold is crossed: in a
worker it may collect a Qt wrapper left in a reference cycle (a closed dialog, a dropped
window), and a QObject destroyed there takes a Qt lock, then waits for the GIL, which the GUI
thread holds while it waits for that lock to destroy another: the window froze so, in
tests/app/test_files_and_mesh.py, with a Mesh job in its worker (the worker in ~QObject under
gc_collect_main, the GUI thread in ~QObject under shiboken's runDeletionInMainThread).

So the automatic collector is switched off, and a timer in the GUI thread collects with the
same thresholds (gc.get_threshold(): a generation is collected once its count passes its
threshold), at most every TICK_MS. Reference counting, which frees all but cycles, is not
affected.
"""

from __future__ import annotations

import gc

from PySide6 import QtCore

TICK_MS = 200


def collect_due() -> int:
    """Collect the oldest generation whose count is past its threshold, as the automatic
    collector would; returns that generation, or -1 when none is due."""
    counts = gc.get_count()
    thresholds = gc.get_threshold()
    for generation in (2, 1, 0):
        if thresholds[generation] and counts[generation] > thresholds[generation]:
            gc.collect(generation)
            return generation
    return -1


def collect_in_gui_thread(parent: QtCore.QObject) -> QtCore.QTimer:
    """Switch the automatic collector off and collect from a timer of ``parent``'s thread
    (the GUI thread) instead. Returns the timer."""
    gc.disable()
    timer = QtCore.QTimer(parent)
    timer.setInterval(TICK_MS)
    timer.timeout.connect(collect_due)
    timer.start()
    return timer
