"""A new mesh's display arrays and pictures, prepared off the GUI thread.

A new mesh (a Mesh result, a run's end, an opened file's triangulation) needs, before it is on
screen, a pass or more over every triangle per visible layer: the flags of the small-angle
and obtuse layers, the constrained edges, the boundary triangles' circumcentres, and the
pictures of the dense layers (app.raster). At 1e6 triangles that is a few hundred
milliseconds: done in the GUI thread, a freeze. Here they run in a small pool of worker
threads (the kernels release the GIL: app.raster's are ``nogil``), two at a time on a
two-core machine, while the event loop goes on; when they are done the GUI thread hands the
layers the arrays and the pictures (LayerStack.install_prepared), which then cost it little.
The smallest and largest angles (atan2 per triangle), which only the statistics need, come
after, as a second part: the statistics say "computing..." until then. They start once the
canvas has painted the new mesh (the window's ``after_paint`` hook), not as soon as the
picture's tasks are done: on two shared cores they would otherwise compete with that paint
and hold the GIL in its way (at 1e5 triangles the layers' hand-over took 8 ms instead of 2
with them running, as measured by benchmarks/bench_app.py's timeline).

A preparation reads only its own MeshData, a snapshot (the mesh may go on changing), and
writes only that snapshot's cached arrays and its own results. Its outcome is delivered in
the GUI thread, through a queued signal, only while it is the current one: a newer mesh
discards it (:meth:`Preparer.discard`; a generation counter names the current one, and a
discarded one's tasks that have not started are skipped). A refinement step or Back derives
the next snapshot from this one in place (MeshData.after_change): the picture's tasks, which
read the snapshot, are waited for first; the statistics are not (at 1e6 triangles they take
a quarter of a second, which Back after a run to the end used to wait for): their tasks read
a private copy of the snapshot (MeshData.statistics_copy; a step does not wait for it), and
the preparation is carried over to the derived snapshot (:meth:`Preparer.derive`) with the
triangle slots changed since the copy began, which the window recomputes when the results
come in (MeshData.adopt_statistics).
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
from PySide6 import QtCore

# Meshes from this many triangles on are prepared off the GUI thread; below, a whole redraw
# costs the GUI thread less than the hand-over (a few milliseconds).
OFF_THREAD_TRIANGLES = 20_000

_pool: ThreadPoolExecutor | None = None
_pool_lock = threading.Lock()


def pool() -> ThreadPoolExecutor:
    """The worker threads (one per core, two at most: the GUI thread needs little meanwhile,
    and the machines this runs on share their cores)."""
    global _pool
    with _pool_lock:
        if _pool is None:
            workers = max(1, min(2, os.cpu_count() or 1))
            _pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="leppmesh-prep")
        return _pool


class Preparation:
    """One mesh's preparation: ``display`` tasks (what the visible layers need: each a
    callable, reading ``data``) and ``statistics`` tasks (the angles: each a callable given
    a statistics_copy of the snapshot), run in the pool; their results are kept by name in
    ``results``. ``target``: the snapshot the results are for now (``data``, or one derived
    from it since, see Preparer.derive); ``source``: the snapshot the statistics' copy was
    made of (None before), ``changed_since`` the triangle slots changed between it and
    ``target``."""

    def __init__(self, generation: int, data, display: dict, statistics: dict):
        self.generation = generation
        self.data = data
        self.target = data
        self.source = None
        self._copy = None
        self._changed: list = []
        # Held while the statistics' source is chosen, and while a step patches the target.
        self.guard = threading.Lock()
        self._copy_lock = threading.Lock()
        self.results: dict = {}
        self.cancelled = False
        self.tasks_run = 0
        self.tasks_skipped = 0
        self._lock = threading.Lock()
        self._futures: dict[str, dict[str, Future]] = {"display": {}, "statistics": {}}
        self._tasks = {"display": display, "statistics": statistics}
        self._submitted = {"display": threading.Event(), "statistics": threading.Event()}
        self._queued: set[str] = set()
        self.delivered: set[str] = set()
        # Whether the statistics wait for Preparer.start_statistics (after the paint).
        self.statistics_later = False

    def _run(self, name: str, task, part: str = "display"):
        # (A deferred MeshData's copies are made even when cancelled: reading it would wait
        # for them otherwise, forever.)
        if self.cancelled and name != "build":
            with self._lock:
                self.tasks_skipped += 1
            return None
        value = task(self.statistics_copy()) if part == "statistics" else task()
        with self._lock:
            self.tasks_run += 1
        return value

    def submit(self, part: str, done) -> None:
        """Queue the tasks of ``part``; ``done(self, part)`` is called (in a worker thread)
        when the last of them has finished. Queued once (a second call does nothing)."""
        with self._lock:
            if part in self._queued:
                return
            self._queued.add(part)
        tasks = self._tasks[part]
        futures = self._futures[part]
        if not tasks:
            self._submitted[part].set()
            done(self, part)
            return
        remaining = [len(tasks)]
        lock = threading.Lock()

        def finished(_future):
            with lock:
                remaining[0] -= 1
                last = remaining[0] == 0
            if last:
                done(self, part)

        submitted = {name: pool().submit(self._run, name, task, part)
                     for name, task in tasks.items()}
        with self._lock:
            futures.update(submitted)
        self._submitted[part].set()
        for future in submitted.values():
            future.add_done_callback(finished)

    def statistics_copy(self):
        """The copy of the target the statistics' tasks read (made once, by the first).
        It is made without holding ``guard``: a step may patch the snapshot meanwhile
        (waiting for the copy cost Back tens of milliseconds at 1e6 triangles, most of it
        the new memory's page faults); the rows it tears are among the slots that step
        changed, which are recorded from the moment ``source`` is set and recomputed when
        the results are adopted (MeshData.statistics_copy keeps a torn copy readable)."""
        with self._copy_lock:
            if self._copy is None:
                with self.guard:
                    self.source = self.target
                    self._changed = []
                self._copy = self.source.statistics_copy()
            return self._copy

    def retarget(self, data, changed) -> None:
        """``data``, derived from the target by changing the triangle slots ``changed``,
        is the target now (under ``guard``, held by the caller since before the change)."""
        self.target = data
        if self.source is not None:
            self._changed.append(np.asarray(changed, np.int64))

    def changed_since(self) -> np.ndarray:
        """The triangle slots changed between ``source`` and ``target``."""
        return (np.unique(np.concatenate(self._changed)) if self._changed
                else np.zeros(0, np.int64))

    def done(self, part: str) -> bool:
        with self._lock:
            futures = dict(self._futures[part])
        return len(futures) == len(self._tasks[part]) and all(f.done() for f in
                                                              futures.values())

    def collect(self, part: str) -> dict:
        """The results of ``part`` by task name (waits for them, and for them to be queued;
        a task's error is raised here, in the caller's thread)."""
        self._submitted[part].wait()
        for name, future in self._futures[part].items():
            self.results[name] = future.result()
        return {name: self.results[name] for name in self._futures[part]}


class Preparer(QtCore.QObject):
    """Runs one preparation at a time for a window: ``start`` (a newer one discards the one
    before), ``finish`` (complete it now, in the GUI thread), ``discard``. The window's
    callbacks ``on_display(prep, results)`` and ``on_statistics(prep, results)`` are called
    in the GUI thread, display first, and only for the current preparation.
    ``after_paint(callback)``, when given, calls ``callback()`` once the display part is on
    screen (the canvas painted it): the statistics' tasks start then; without it they start
    when the display's tasks are done."""

    _finished = QtCore.Signal(object, str)

    def __init__(self, on_display, on_statistics, on_error, parent=None, after_paint=None):
        super().__init__(parent)
        self.on_display, self.on_statistics, self.on_error = on_display, on_statistics, on_error
        self.after_paint = after_paint
        self.generation = 0
        self.pending: Preparation | None = None
        # What happened, for tests: preparations delivered, discarded, finished early,
        # carried over to a derived snapshot.
        self.delivered = 0
        self.discarded = 0
        self.finished_early = 0
        self.carried = 0
        self._finished.connect(self._deliver, QtCore.Qt.ConnectionType.QueuedConnection)

    def start(self, data, display: dict, statistics: dict) -> Preparation:
        self.discard()
        self.generation += 1
        prep = Preparation(self.generation, data, display, statistics)
        prep.statistics_later = self.after_paint is not None
        self.pending = prep
        prep.submit("display", self._report)
        return prep

    def start_statistics(self, prep: Preparation) -> None:
        """Queue the statistics' tasks of ``prep`` (once; nothing when it is not the
        current preparation any more)."""
        if prep is self.pending and not prep.cancelled:
            prep.submit("statistics", self._report)

    def _report(self, prep: Preparation, part: str) -> None:
        # In a worker thread: hand over to the GUI thread (queued). The statistics are
        # queued once the picture's tasks are done (so that those have the cores first), or
        # once it is painted (start_statistics, from after_paint).
        if part == "display" and not prep.cancelled and not prep.statistics_later:
            prep.submit("statistics", self._report)
        try:
            self._finished.emit(prep, part)
        except RuntimeError:
            pass  # the window went away meanwhile: nobody waits for it

    def is_pending(self, data=None) -> bool:
        """Whether a preparation (of ``data``, when given) is not yet wholly delivered."""
        prep = self.pending
        return prep is not None and (data is None or prep.target is data)

    def derive(self, previous, make):
        """``make()``: the next snapshot, derived from ``previous`` in place (a step or Back,
        MeshData.after_change). When ``previous`` is the pending preparation's target, the
        picture's tasks (which read it) are completed and delivered first, and the
        statistics are carried over to the new snapshot when it was derived (its
        ``changed_from``), discarded when it was built afresh. Returns the new snapshot."""
        prep = self.pending
        if prep is None or prep.target is not previous:
            return make()
        self._deliver(prep, "display", wait=True)
        if prep is not self.pending:
            return make()
        with prep.guard:
            data = make()
            derived = getattr(data, "changed_from", None)
            if derived is not None and derived[0]() is previous:
                prep.retarget(data, derived[1])
                self.carried += 1
            else:
                self.discard()
        if prep is self.pending and prep.done("statistics"):
            self._deliver(prep, "statistics")
        return data

    def discard(self) -> None:
        """The pending preparation is not wanted any more (a newer mesh, or none): its
        tasks that have not started are skipped, and its results are never delivered."""
        prep, self.pending = self.pending, None
        if prep is not None:
            prep.cancelled = True
            self.discarded += 1

    def finish(self) -> None:
        """Complete the pending preparation now (waiting for its tasks), and deliver it:
        before its snapshot is patched in place by a step."""
        prep = self.pending
        if prep is None:
            return
        self.finished_early += 1
        self._deliver(prep, "display", wait=True)
        self.start_statistics(prep)
        self._deliver(prep, "statistics", wait=True)

    def _deliver(self, prep: Preparation, part: str, wait: bool = False) -> None:
        if prep is not self.pending or part in prep.delivered:
            return
        if not wait and not prep.done(part):
            return
        if part == "statistics" and "display" not in prep.delivered:
            if not wait:
                return  # delivered after the display part (its own signal comes)
            self._deliver(prep, "display", wait=True)
            if prep is not self.pending:
                return
        try:
            results = prep.collect(part)
        except Exception as error:  # noqa: BLE001 - reported; the window draws it itself
            self.pending = None
            self.on_error(prep, error)
            return
        prep.delivered.add(part)
        if part == "display":
            self.on_display(prep, results)
            if prep.statistics_later and prep is self.pending:
                self.after_paint(lambda: self.start_statistics(prep))
            # The statistics may have finished first: their signal was ignored above.
            if prep is self.pending and prep.done("statistics"):
                self._deliver(prep, "statistics")
        else:
            self.pending = None
            self.delivered += 1
            self.on_statistics(prep, results)
