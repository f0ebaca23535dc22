"""Watch the refinement one step at a time: Step, Back, Play/Pause, Run to end (of phase), Reset.

Drives the core's resumable refinement, the same loop batch runs use
(``meshcore.refine.Refiner``)::

    r = Refiner(cdt_mesh, min_angle=30.0, max_area=None)
    r.peek()  -> dict | None   # what the next step will do (target, lepp, terminal_edge,
                               # split_edge, point, reason, ...); None when done
    r.step()  -> dict | None   # peek's keys + "flips", "new_triangles"
    r.back(progress, chunk)    # exact undo of the last step
    r.run_steps(n), r.run_to_end(progress, cancel, chunk), r.run_to_phase_end(...)
    r.mesh, r.inserted(), r.n_inserted, r.on_lepp_done

The session itself (the refiner, its settings, the Lepp stage's row, the steps' records) is
:class:`app.model.stepping.SteppingSession`, with no Qt; this module adds the actions, Play's
timer and the worker thread.

Long runs (to the end, to the end of the phase, the replay after a batch Mesh, a far Back) go
to a worker thread; while one runs, nothing else touches the refiner (every action is
disabled) and the views keep drawing their last snapshot. Signals: ``meshChanged(mesh)``
after every change, then ``peeked(dict | None)`` with the next step, then
``statsChanged(dict)`` (SteppingSession.report: "inserted" per case, "n_inserted", "done",
"phase" of the next step, "lepp_row": the Lepp stage's table row once the refinement is past
it); ``message(str)``; ``busyChanged(bool)``; ``progressed(n_inserted, n_vertices)`` during a
run; ``runFinished()`` after a job.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from meshcore.options import DEFAULT_VARIANT

from .model.mesh_data import MeshChange
from .model.stepping import SteppingSession, describe, prepare_back

UNAVAILABLE = "Stepping needs meshcore.refine.Refiner (not found)"

# Back replays from the refiner's last checkpoint, and a long run leaves none behind it: past
# this many steps Back goes to the worker thread too, but from the end of a run to the end
# (app.model.stepping.prepare_back kept a checkpoint one step before it).
BACK_IN_THREAD_AFTER = 20_000
# Insertions between two progress reports of a run in the worker. The compiled loop holds the
# GIL, so this bounds how long the GUI thread waits (about 10 ms at 8000).
RUN_CHUNK = 8000
# After each chunk the worker sleeps this long (seconds), so that the GUI thread surely gets
# the GIL: a bare release is often won back by the worker before the GUI thread wakes.
GUI_TURN = 0.001
# Play catches up with the rate set by taking at most this many steps in one tick (then one
# redraw): a late timer tick, or a slow redraw, does not slow the refinement down.
PLAY_CATCH_UP = 4


def default_refiner_factory():
    """``meshcore.refine.Refiner`` (None where meshcore is not importable)."""
    try:
        from meshcore.refine import Refiner
    except ImportError:
        return None
    return Refiner


def _hand_over(_n_replayed: int, _n_vertices: int) -> None:
    """Between chunks of a replay in the worker: let the GUI thread have the GIL."""
    time.sleep(GUI_TURN)


def _never() -> bool:
    return False


class RunJob(QtCore.QThread):
    """One long refinement job in a thread; the GUI leaves the refiner alone meanwhile.

    ``how``: "end", "phase" (cancellable between chunks, with progress), "steps" (run ``n``
    steps: the replay after a batch Mesh) or "back". Emits ``progressed(n_inserted,
    n_vertices)`` and, at the end, ``done(dict)`` with "job", "how", "inserted" (points this
    job), "cancelled" and "error" (or None).
    """

    progressed = QtCore.Signal(int, int)
    done = QtCore.Signal(object)

    def __init__(self, refiner, how: str, n: int = 0, parent=None):
        super().__init__(parent)
        self.refiner = refiner
        self.how = how
        self.n = n
        self._cancel = False
        # (n_inserted, triangles) of the last step, after a run to the end (prepare_back).
        self.last_step = None

    def cancel(self) -> None:
        self._cancel = True

    def _progress(self, n_inserted: int, n_vertices: int) -> None:
        self.progressed.emit(int(n_inserted), int(n_vertices))
        # The compiled chunks hold the GIL; handing it over here, between chunks, is what
        # lets the GUI thread run (and see Cancel) while the worker refines.
        time.sleep(GUI_TURN)

    def run(self) -> None:
        r = self.refiner
        start = r.n_inserted
        error = None
        try:
            if self.how in ("end", "phase"):
                run = r.run_to_phase_end if self.how == "phase" else r.run_to_end
                run(progress=self._progress, cancel=lambda: self._cancel, chunk=RUN_CHUNK)
                if self.how == "end" and not self._cancel and r.n_inserted > start:
                    self.last_step = prepare_back(r, _hand_over, RUN_CHUNK)
            elif self.how == "steps":
                r.run_steps(self.n)
            else:
                r.back(progress=_hand_over, chunk=RUN_CHUNK)
        except Exception as exc:  # noqa: BLE001 - reported in the status bar, never a crash
            error = exc
        self.done.emit({"job": self, "how": self.how, "inserted": r.n_inserted - start,
                        "cancelled": self._cancel, "error": error})


class Stepper(QtCore.QObject):
    """The step controls and the session they drive (``session``, see the module docstring).

    Given by the window: ``start_session()`` starts a session from the document (True when
    one started), ``can_start()`` says whether one could, ``settings()`` gives the settings a
    restarted session uses ((min angle, max area, variant), or None when refused: the window
    says why), and ``is_outdated()`` whether the session belongs to a geometry since edited (then
    Step, Play, the runs and Reset start a new session from the edited geometry)."""

    meshChanged = QtCore.Signal(object)
    peeked = QtCore.Signal(object)
    message = QtCore.Signal(str)
    statsChanged = QtCore.Signal(object)
    busyChanged = QtCore.Signal(bool)
    progressed = QtCore.Signal(int, int)
    runFinished = QtCore.Signal()

    def __init__(self, parent=None, refiner_factory=None, *,
                 start_session: Callable[[], bool] = _never,
                 can_start: Callable[[], bool] = _never,
                 settings: Callable[[], tuple[float, float | None, str] | None] | None = None,
                 is_outdated: Callable[[], bool] = _never):
        super().__init__(parent)
        self.session = SteppingSession(refiner_factory if refiner_factory is not None
                                       else default_refiner_factory())
        self.job: RunJob | None = None
        self._start_session = start_session
        self._can_start = can_start
        self._settings = settings
        self._is_outdated = is_outdated
        self._orphans: list[RunJob] = []
        self._pending_back = None
        self._play_start = None
        self._play_taken = 0
        self.timer = QtCore.QTimer(self)
        self.timer.setTimerType(QtCore.Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self._tick)
        self._build_actions()
        self.update_enabled()
        if self.session.available:
            # The kernels the first session calls, loaded while the window is idle.
            from . import warmup

            warmup.start()

    def _build_actions(self) -> None:
        icons = QtWidgets.QStyle.StandardPixmap
        style = QtWidgets.QApplication.style()

        def action(text, icon, slot, tip, shortcut=None, checkable=False):
            a = QtGui.QAction(style.standardIcon(icon), text, self)
            a.setCheckable(checkable)
            a.setStatusTip(tip)
            if shortcut:
                a.setShortcut(QtGui.QKeySequence(shortcut))
            a.triggered.connect(lambda _checked=False: slot())
            return a

        self.step_action = action("Step", icons.SP_MediaSeekForward, self.step,
                                  "Insert the next point (F10)", "F10")
        self.back_action = action("Back", icons.SP_MediaSeekBackward, self.back,
                                  "Undo the last step exactly (Shift+F10)", "Shift+F10")
        self.play_action = action("Play", icons.SP_MediaPlay, self.toggle_play,
                                  "Step continuously at the speed set; press again to pause "
                                  "(F5)", "F5", checkable=True)
        self.phase_action = action("Run to end of phase", icons.SP_MediaSkipForward,
                                   self.run_to_phase_end,
                                   "Finish the current phase in the background (F9)", "F9")
        self.end_action = action("Run to end", icons.SP_ArrowForward, self.run_to_end,
                                 "Finish the refinement in the background (Shift+F9)",
                                 "Shift+F9")
        self.reset_action = action("Reset", icons.SP_MediaStop, self.reset,
                                   "Back to the constrained Delaunay triangulation, with the "
                                   "settings shown (Ctrl+R)", "Ctrl+R")
        self.phase_action.setIconText("End of phase")
        self.end_action.setIconText("To end")
        self.actions = [self.back_action, self.step_action, self.play_action,
                        self.phase_action, self.end_action, self.reset_action]
        self.speed = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
        self.speed.setRange(1, 120)
        self.speed.setValue(10)
        self.speed.setFixedWidth(64)
        self.speed.setToolTip("Play speed: steps per second")
        self.speed_label = QtWidgets.QLabel()
        self.speed_label.setMinimumWidth(40)
        self.speed.valueChanged.connect(self._speed_changed)
        self._speed_changed(self.speed.value())

    # -- state ------------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        return self.job is not None

    def update_enabled(self) -> None:
        available = self.session.available
        ready = available and not self.busy and (self.session.has_session
                                                 or self._can_start())
        for a in self.actions:
            a.setEnabled(ready)
            a.setToolTip(a.statusTip() if available else UNAVAILABLE)
        self.speed.setEnabled(available)

    def start(self, cdt=None, min_angle: float = 30.0, max_area=None, geometry=None,
              end_steps: int | None = None, variant: str = DEFAULT_VARIANT) -> None:
        """A session (SteppingSession.start); its first step is shown at once unless it
        starts at the end of a batch Mesh (``end_steps``)."""
        self.clear()
        self.session.start(cdt, min_angle, max_area, geometry, end_steps, variant)
        if self.session.refiner is not None:
            self._after()
        self.update_enabled()

    def clear(self) -> None:
        """End the session (a job in progress is cancelled and its result ignored)."""
        self.stop()
        if self.job is not None:
            job, self.job = self.job, None
            job.cancel()
            self._orphans.append(job)
            job.finished.connect(lambda j=job: self._forget(j))
            if job.isFinished():
                self._forget(job)
            self.busyChanged.emit(False)
        self.session.clear()
        self.update_enabled()

    def _forget(self, job) -> None:
        if job in self._orphans:
            self._orphans.remove(job)
        job.deleteLater()

    def shutdown(self, msecs: int = 10000) -> None:
        """Cancel and wait for every job (before the window goes away)."""
        jobs = [*self._orphans, *([self.job] if self.job is not None else [])]
        self.clear()
        for job in jobs:
            job.cancel()
            job.wait(msecs)

    def _ensure(self) -> str:
        """Get a refiner to work with: "ready" (one was there), "started" (a session or a
        refiner just started: its first step is now shown) or "" (none: busy, no geometry,
        or the session is at the end of a batch Mesh)."""
        session = self.session
        if self.busy or not session.available:
            return ""
        if session.has_session and self._is_outdated():
            self.clear()
        if session.refiner is not None:
            return "ready"
        if session.pending_end:
            return ""
        if not session.has_session:
            if not self._start_session():
                return ""
            return "started" if session.refiner is not None else ""
        session.new_refiner()
        self._after()
        return "started"

    def _after(self) -> None:
        session = self.session
        r = session.refiner
        peek = r.peek()
        key = session.state_key()
        if session.last_change is None or session.last_change.to_key != key:
            session.last_change = MeshChange(None, key, None)
        self.meshChanged.emit(r.mesh)
        session.last_change = None
        self.peeked.emit(peek)
        self.statsChanged.emit(session.report(peek))
        self.message.emit(describe(peek))
        if peek is None:
            self.stop()

    def _finished_message(self) -> None:
        self.stop()
        self.message.emit(describe(None))

    def _step_failed(self, error) -> None:
        self.stop()
        self.message.emit(f"Step failed: {error}")

    # -- the actions -------------------------------------------------------------------------
    def step(self) -> dict | None:
        """Insert the next point; returns its record (None when none was inserted: done, or
        this press started the session and shows its first step)."""
        got = self._ensure()
        session = self.session
        if got != "ready":
            if not got and session.pending_end:
                self._finished_message()
            return None
        before = session.state_key()
        try:
            event = session.refiner.step()
        except Exception as error:  # noqa: BLE001 - PointLimitError and the like: reported
            self._step_failed(error)
            return None
        if event is None:
            self._finished_message()
            return None
        session.record_step(before, event)
        self._after()
        return event

    def _steps(self, n: int) -> int:
        """Take up to ``n`` steps with one redraw at the end (Play catching up); returns how
        many were taken. The redraw covers the triangles any of them changed."""
        if self._ensure() != "ready":
            return 0
        session = self.session
        before = session.state_key()
        changed = []
        taken = 0
        try:
            for _ in range(n):
                key = session.state_key()
                event = session.refiner.step()
                if event is None:
                    break
                session.record_step(key, event)
                changed.append(session.undo_records[-1][1])
                taken += 1
        except Exception as error:  # noqa: BLE001 - PointLimitError and the like: reported
            self._step_failed(error)
        if taken:
            # One redraw of what they changed; of everything after the coarsening's step.
            session.last_change = (None if any(c is None for c in changed) else MeshChange(
                before, session.state_key(), np.unique(np.concatenate(changed))))
            self._after()
        return taken

    def advance(self, n: int) -> int:
        """Take ``n`` steps through the same loop at batch speed, then redraw once (for
        scripted runs); returns the number taken."""
        if not self._ensure() or n <= 0:
            return 0
        taken = self.session.refiner.run_steps(int(n))
        self.session.changed_wholesale()
        self._after()
        return taken

    def back(self) -> bool:
        session = self.session
        if self.busy or not session.available:
            return False
        self.stop()
        if session.has_session and self._is_outdated():
            self.message.emit("The refinement on screen is of the geometry before the edit: "
                              "Undo or Redo brings it back, Step or Reset starts again from the "
                              "edited geometry")
            return False
        if session.refiner is None and session.pending_end:
            if session.end_steps <= 0:
                self.message.emit("At the constrained Delaunay triangulation: no step to undo")
                return False
            session.new_refiner()
            self._start_job("steps", f"Replaying {session.end_steps - 1} steps to go back one "
                                     "from the end", session.end_steps - 1)
            return True
        if session.refiner is None:
            return False
        n = session.refiner.n_inserted
        if n == 0:
            self.message.emit("At the constrained Delaunay triangulation: no step to undo")
            return False
        undone = session.take_undo_record()
        before = session.state_key()
        quick = session.starting_back()
        if n > BACK_IN_THREAD_AFTER and not quick:
            self._pending_back = (before, undone)
            self._start_job("back", f"Stepping back (replaying up to {n - 1} steps)")
            return True
        session.refiner.back()
        if undone is not None:
            session.last_change = MeshChange(before, session.state_key(), undone)
        self._after()
        return True

    def reset(self) -> None:
        """A new refiner from the triangulation, with the settings shown now."""
        session = self.session
        if self.busy or not session.available:
            return
        self.stop()
        if not session.has_session or self._is_outdated():
            self._ensure()
            return
        if self._settings is not None:
            settings = self._settings()
            if settings is None:  # refused (the window says why)
                return
            session.min_angle, session.max_area, session.variant = settings
        session.pending_end = False
        session.new_refiner()
        self._after()

    def run_to_end(self) -> None:
        self._run("end")

    def run_to_phase_end(self) -> None:
        self._run("phase")

    def _run(self, how: str) -> None:
        self.stop()
        if not self._ensure():
            if self.session.pending_end and not self.busy:
                self._finished_message()
            return
        if self.session.refiner.peek() is None:
            self._finished_message()
            return
        text = {"end": "Refining to the end", "phase": "Refining to the end of the phase"}
        self._start_job(how, text[how])

    def _start_job(self, how: str, text: str, n: int = 0) -> None:
        self.job = RunJob(self.session.refiner, how, n, self)
        self.job.progressed.connect(self.progressed)
        self.job.done.connect(self._job_done)
        self.message.emit(f"{text}...")
        self.update_enabled()
        self.busyChanged.emit(True)
        self.job.start()

    def cancel(self) -> None:
        if self.job is not None:
            self.job.cancel()
            self.message.emit("Cancelling...")

    def _job_done(self, outcome: dict) -> None:
        job = outcome["job"]
        if job is not self.job:
            return  # a job of a session that has ended
        self.job = None
        job.wait()
        job.deleteLater()
        self.busyChanged.emit(False)
        self.update_enabled()
        session = self.session
        how = outcome["how"]
        pending, self._pending_back = self._pending_back, None
        if how == "back" and outcome["error"] is None and pending is not None and (
                pending[1] is not None):
            session.last_change = MeshChange(pending[0], session.state_key(), pending[1])
        elif how != "back" or outcome["error"] is not None:
            session.changed_wholesale()
        if how == "end" and job.last_step is not None and session.refiner is not None and (
                job.last_step[0] == session.refiner.n_inserted):
            session.prepared_back(job.last_step)
        if how == "steps" and outcome["cancelled"]:
            session.refiner = None  # the replay is dropped: the final mesh is still on screen
            self.message.emit("Cancelled: still at the end of the refinement")
        else:
            session.pending_end = False
            self._after()
            if outcome["error"] is not None:
                self.message.emit(f"Refinement stopped: {outcome['error']}")
            elif outcome["cancelled"]:
                self.message.emit(f"Cancelled after {outcome['inserted']} steps. "
                                  f"{describe(session.refiner.peek())}")
            elif how in ("end", "phase") and session.refiner.peek() is None:
                self.message.emit(f"Ran {outcome['inserted']} steps: refinement finished, "
                                  f"{session.refiner.n_inserted} points inserted in all")
        self.runFinished.emit()

    # -- play --------------------------------------------------------------------------------
    def toggle_play(self, playing: bool | None = None) -> None:
        if playing is None:
            playing = not self.timer.isActive()
        if not playing:
            self.stop()
            return
        if not self._ensure():
            self.stop()
            if self.session.pending_end and not self.busy:
                self._finished_message()
            return
        self._play_start = time.perf_counter()
        self._play_taken = 0
        self.timer.start()
        self.play_action.setChecked(True)
        self.play_action.setText("Pause")
        self.play_action.setIcon(QtWidgets.QApplication.style().standardIcon(
            QtWidgets.QStyle.StandardPixmap.SP_MediaPause))

    @property
    def playing(self) -> bool:
        return self.timer.isActive()

    def stop(self) -> None:
        self.timer.stop()
        self.play_action.setChecked(False)
        self.play_action.setText("Play")
        self.play_action.setIcon(QtWidgets.QApplication.style().standardIcon(
            QtWidgets.QStyle.StandardPixmap.SP_MediaPlay))

    def _speed_changed(self, steps_per_second: int) -> None:
        self.timer.setInterval(max(1, int(1000 / max(1, steps_per_second))))
        self.speed_label.setText(f" {steps_per_second}/s")
        self._play_start = time.perf_counter()
        self._play_taken = 0

    def _tick(self) -> None:
        """Take the steps due by now at the rate set (none yet, one, or a few at most when
        behind), then redraw once."""
        rate = max(1, self.speed.value())
        if self._play_start is None:
            self._play_start, self._play_taken = time.perf_counter(), 0
        due = int((time.perf_counter() - self._play_start) * rate) - self._play_taken
        if due <= 0:
            return
        if due > PLAY_CATCH_UP:
            # Far behind (a long redraw): do not try to make it all up.
            self._play_start = time.perf_counter() - (self._play_taken + PLAY_CATCH_UP) / rate
            due = PLAY_CATCH_UP
        taken = int(self.step() is not None) if due == 1 else self._steps(due)
        self._play_taken += taken
        if not taken:
            self.stop()
