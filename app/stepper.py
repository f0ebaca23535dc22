"""Watch the refinement one step at a time: Step, Back, Play/Pause, Run to end (of phase), Reset.

Drives the core's resumable refinement, the same loop batch runs use
(``meshcore.refine.Refiner``)::

    r = Refiner(cdt_mesh, min_angle=30.0, max_area=None)
    r.peek()  -> dict | None   # what the next step will do (target, lepp, terminal_edge,
                               # split_edge, point, reason, ...); None when done
    r.step()  -> dict | None   # peek's keys + "flips", "new_triangles"
    r.back()  -> bool          # exact undo of the last step
    r.run_steps(n), r.run_to_end(progress, cancel), r.run_to_phase_end(progress, cancel)
    r.mesh, r.inserted(), r.stats(), r.n_inserted

The refinement has two stages, the Lepp-Delaunay stage and the obtuse-angle postprocess
(phase "obtuse" in the records); the core calls ``on_lepp_done`` between them, where the
stepper keeps the Lepp stage's table row for the statistics.

A session starts from a constrained Delaunay triangulation (:meth:`Stepper.start`). After a
batch "Mesh" the session starts *at the end* (``pending_end``): the final mesh is on screen
and no refiner exists yet; the first Back replays all but the last step in the worker thread
(same input, same steps, same mesh), which is where one step back from the end lies.

Long runs (to the end, to the end of the phase, the replay) go to a worker thread; while one
runs, nothing else touches the refiner (every action is disabled) and the views keep drawing
their last snapshot. Signals: ``meshChanged(mesh)`` after every change, then
``peeked(dict | None)`` with the next step, then ``statsChanged(dict)`` ("inserted" per case,
"n_inserted", "done", "phase" of the next step, "lepp_row": the Lepp stage's table row once
the refinement is past it); ``message(str)``; ``busyChanged(bool)``;
``progressed(n_inserted, n_vertices)`` during a run; ``runFinished()`` after a job.

Refiner calls whose budget the core can overrun (see run_steps_exactly) go through the
``*_exactly`` helpers below, so Step, Back and the replays stay exact.
"""

from __future__ import annotations

import inspect
import time

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from .mesh_data import MeshChange

STEP_API = ("peek", "step", "back", "reset", "run_steps", "run_to_phase_end", "run_to_end",
            "stats", "inserted")
UNAVAILABLE = "Stepping needs meshcore.refine.Refiner with peek/step/back (not found)"
PHASE_NAMES = {"lepp": "Lepp-Delaunay", "obtuse": "obtuse-angle postprocess"}


def default_refiner_factory():
    """``meshcore.refine.Refiner``, or None when it lacks the stepping API."""
    try:
        from meshcore.refine import Refiner
    except ImportError:
        return None
    if not all(callable(getattr(Refiner, name, None)) for name in STEP_API):
        return None
    return Refiner


def describe(event: dict | None) -> str:
    """The status line for a peek record: what the next step will do."""
    if not event:
        return "Refinement finished: no step left"
    phase = PHASE_NAMES.get(event.get("phase"), str(event.get("phase", "")))
    head = f"Next step {event['step']} ({phase})" if "step" in event else f"Next ({phase})"
    reason = event.get("reason") or (f"case {event.get('case', '?')}, target triangle "
                                     f"{event.get('target', '?')}")
    point = event.get("point")
    where = f", at ({point[0]:.4g}, {point[1]:.4g})" if point is not None else ""
    return f"{head}: {reason}{where}"


# Back replays from the refiner's last checkpoint, and a long run leaves none behind it: past
# this many steps Back goes to the worker thread too.
BACK_IN_THREAD_AFTER = 20_000
# Insertions between two progress reports of a run in the worker. The compiled loop holds the
# GIL, so this bounds how long the GUI thread waits (about 10 ms at 8000).
RUN_CHUNK = 8000
# After each chunk the worker sleeps this long (seconds), so that the GUI thread surely gets
# the GIL: a bare release is often won back by the worker before the GUI thread wakes.
GUI_TURN = 0.001
# Steps whose changed triangles are kept, so that Back can redraw only what it undoes.
UNDO_RECORDS = 10_000
# Play catches up with the rate set by taking at most this many steps in one tick (then one
# redraw): a late timer tick, or a slow redraw, does not slow the refinement down.
PLAY_CATCH_UP = 4


def _accepts(function, name: str) -> bool:
    try:
        return name in inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False


def _room(mesh) -> int:
    """Insertions the mesh arrays have room for (a vertex and two triangles each)."""
    try:
        return min(len(mesh._points) - mesh.n_vertices - 1,
                   (len(mesh._component) - mesh.n_triangles) // 2 - 1)
    except (AttributeError, TypeError):
        return 1


def _known(boundary):
    return boundary() if callable(boundary) else boundary


def run_steps_exactly(refiner, n: int, boundary=None) -> int:
    """Insert exactly ``n`` more points (fewer only at the end) at batch speed; returns how
    many went in.

    ``Refiner.run_steps(k)`` inserts more than k points when the kernel stops inside the call
    and Refiner._run starts it again with the whole budget: when the mesh arrays grow, and at
    the end of the Lepp stage (a core bug, reported). So no call asks for more insertions than
    the arrays have room for, nor runs across the end of the Lepp stage once that is known
    (``boundary``: its step number, or a callable giving it, or None). A call that crossed it
    before it was known is undone: back to the start and again, now split there.
    """
    start = refiner.n_inserted
    goal = start + n
    while refiner.n_inserted < goal:
        here = refiner.n_inserted
        k = max(1, min(goal - here, _room(refiner.mesh)))
        end_of_lepp = _known(boundary)
        if end_of_lepp is not None and here < end_of_lepp:
            k = min(k, end_of_lepp - here)
        got = refiner.run_steps(k)
        if got <= 0:
            break
        if got > k:
            if _known(boundary) is None:
                raise RuntimeError(f"Refiner.run_steps({k}) inserted {got} points")
            refiner.reset()
            run_steps_exactly(refiner, goal, boundary)
            break
    return refiner.n_inserted - start


def back_exactly(refiner, boundary=None, progress=None) -> bool:
    """``Refiner.back()``, checked: its replay runs across the end of the Lepp stage with the
    same overshoot (see run_steps_exactly); when it lands elsewhere than one step back, the
    state is replayed from the start exactly. ``progress``: called between chunks of the
    replay, where the core's back() takes it (a worker thread hands over the GIL there)."""
    target = refiner.n_inserted - 1
    if target < 0:
        return False
    if progress is not None and _accepts(refiner.back, "progress"):
        refiner.back(progress=progress, chunk=RUN_CHUNK)
    else:
        refiner.back()
    if refiner.n_inserted != target:
        refiner.reset()
        run_steps_exactly(refiner, target, boundary)
    return True


def run_to_phase_end_exactly(refiner, boundary=None, **kwargs) -> None:
    """``Refiner.run_to_phase_end``, ending where the Lepp stage ends (the core's takes one
    step of the next stage too: reported)."""
    refiner.run_to_phase_end(**kwargs)
    end_of_lepp = _known(boundary)
    while end_of_lepp is not None and refiner.n_inserted > end_of_lepp:
        back_exactly(refiner, boundary)


def _hand_over(_n_replayed: int, _n_vertices: int) -> None:
    """Between chunks of a replay in the worker: let the GUI thread have the GIL."""
    time.sleep(GUI_TURN)


def prepare_back(refiner, boundary=None):
    """After a run to the end: step back once and forward again, in the worker thread, so
    that the refiner keeps a checkpoint one step before the end (its back() replays from the
    nearest checkpoint, which after a long run lies up to an eighth of the mesh behind) and
    the last step's record is known. Back from the end then restores that checkpoint at once
    and redraws only what the last step changed. Returns (n_inserted, the triangles the last
    step made or changed), or None when it could not be done (the refiner is left as it
    was: at the end)."""
    end = refiner.n_inserted
    if end <= 0 or not back_exactly(refiner, boundary, _hand_over):
        return None
    event = refiner.step()
    if event is None or refiner.n_inserted != end:
        # Not the same last step: get back to the end exactly.
        refiner.reset()
        run_steps_exactly(refiner, end, boundary)
        return None
    return end, np.asarray(event["new_triangles"], np.int64)


class RunJob(QtCore.QThread):
    """One long refinement job in a thread; the GUI leaves the refiner alone meanwhile.

    ``how``: "end", "phase" (cancellable between chunks, with progress), "steps" (run ``n``
    steps: the replay after a batch Mesh) or "back". Emits ``progressed(n_inserted,
    n_vertices)`` and, at the end, ``done(dict)`` with "job", "how", "inserted" (points this
    job), "cancelled" and "error" (or None).
    """

    progressed = QtCore.Signal(int, int)
    done = QtCore.Signal(object)

    def __init__(self, refiner, how: str, n: int = 0, boundary=None, parent=None):
        super().__init__(parent)
        self.refiner = refiner
        self.how = how
        self.n = n
        self.boundary = boundary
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
                kwargs = {"chunk": RUN_CHUNK} if _accepts(r.run_to_end, "chunk") else {}
                kwargs.update(progress=self._progress, cancel=lambda: self._cancel)
                if self.how == "phase":
                    run_to_phase_end_exactly(r, self.boundary, **kwargs)
                else:
                    r.run_to_end(**kwargs)
                    if not self._cancel and r.n_inserted > start:
                        self.last_step = prepare_back(r, self.boundary)
            elif self.how == "steps":
                run_steps_exactly(r, self.n, self.boundary)
            else:
                back_exactly(r, self.boundary, _hand_over)
        except Exception as exc:  # noqa: BLE001 - reported in the status bar, never a crash
            error = exc
        self.done.emit({"job": self, "how": self.how, "inserted": r.n_inserted - start,
                        "cancelled": self._cancel, "error": error})


class Stepper(QtCore.QObject):
    """The step controls and the refiner they drive (see the module docstring)."""

    meshChanged = QtCore.Signal(object)
    peeked = QtCore.Signal(object)
    message = QtCore.Signal(str)
    statsChanged = QtCore.Signal(object)
    busyChanged = QtCore.Signal(bool)
    progressed = QtCore.Signal(int, int)
    runFinished = QtCore.Signal()

    def __init__(self, parent=None, refiner_factory=None):
        super().__init__(parent)
        self.factory = refiner_factory if refiner_factory is not None else (
            default_refiner_factory())
        self.geometry = None
        self.cdt = None
        self.min_angle = 30.0
        self.max_area = None
        self.refiner = None
        self.lepp_end = None
        self.pending_end = False
        self.end_steps = 0
        self.job: RunJob | None = None
        # Set by the window: start a session from the document (True when one started),
        # whether one could start, and the settings the next session uses.
        self.start_callback = None
        self.can_start = lambda: False
        self.settings = None
        # Set by the window: whether the session belongs to a geometry since edited (then
        # Step, Play, the runs and Reset start a new session from the edited geometry).
        self.outdated = lambda: False
        self._orphans: list[RunJob] = []
        # Names of refinement states (state_key), what the last change was (last_change, a
        # MeshChange, read by the window when meshChanged arrives), and the triangles each
        # recent step changed (for Back).
        self._generation = 0
        self.last_change: MeshChange | None = None
        self._undo: list[tuple[int, np.ndarray]] = []
        self._pending_back = None
        self._play_start = None
        self._play_taken = 0
        self.timer = QtCore.QTimer(self)
        self.timer.setTimerType(QtCore.Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self._tick)
        self._build_actions()
        self.update_enabled()
        if self.available:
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
        self.speed.setFixedWidth(90)
        self.speed.setToolTip("Play speed: steps per second")
        self.speed_label = QtWidgets.QLabel()
        self.speed_label.setMinimumWidth(40)
        self.speed.valueChanged.connect(self._speed_changed)
        self._speed_changed(self.speed.value())

    # -- state ------------------------------------------------------------------------------
    @property
    def available(self) -> bool:
        return self.factory is not None

    @property
    def busy(self) -> bool:
        return self.job is not None

    @property
    def has_session(self) -> bool:
        return self.cdt is not None or self.geometry is not None

    def update_enabled(self) -> None:
        ready = self.available and not self.busy and (self.has_session or self.can_start())
        for a in self.actions:
            a.setEnabled(ready)
            a.setToolTip(a.statusTip() if self.available else UNAVAILABLE)
        self.speed.setEnabled(self.available)

    def start(self, cdt=None, min_angle: float = 30.0, max_area=None, geometry=None,
              end_steps: int | None = None) -> None:
        """A session from this constrained Delaunay triangulation (or, lazily, from the
        geometry's). With ``end_steps`` the refinement has already been run to its end by a
        batch Mesh (that many insertions) and its final mesh is on screen."""
        self.clear()
        self.cdt, self.geometry = cdt, geometry
        self.min_angle, self.max_area = float(min_angle), max_area
        self.pending_end = end_steps is not None
        self.end_steps = int(end_steps or 0)
        if not self.pending_end and self.available:
            self.refiner = self._new_refiner()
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
        self.refiner = None
        self.cdt = self.geometry = None
        self.pending_end = False
        self.end_steps = 0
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

    def _base(self):
        if self.cdt is None and self.geometry is not None:
            from meshcore.cdt import build_cdt

            self.cdt = build_cdt(self.geometry)
        return self.cdt

    def state_key(self):
        """A name for the refinement state now (None without a refiner): equal keys, equal
        meshes. A MeshData made of the mesh carries it (see MeshData.after_change)."""
        if self.refiner is None:
            return None
        return (id(self), self._generation, self.refiner.n_inserted)

    def _wholesale(self) -> None:
        """The mesh changed by more than recorded steps (a new refiner, a run, a replay)."""
        self._generation += 1
        self._undo = []
        self.last_change = None

    def _record_step(self, before, event) -> None:
        triangles = np.asarray(event["new_triangles"], np.int64)
        self._undo.append((self.refiner.n_inserted, triangles))
        del self._undo[:-UNDO_RECORDS]
        self.last_change = MeshChange(before, self.state_key(), triangles)

    def _new_refiner(self):
        self._wholesale()
        refiner = self.factory(self._base(), min_angle=self.min_angle, max_area=self.max_area)
        self.lepp_end = None
        if hasattr(refiner, "on_lepp_done"):
            refiner.on_lepp_done = self._lepp_done
        return refiner

    def _lepp_done(self, refiner) -> None:
        """The core's hook at the end of the Lepp stage (before the first step of the obtuse
        postprocess), in whichever thread runs the refiner: keep that stage's table row."""
        from meshcore.quality import stage_row

        self.lepp_end = (refiner.n_inserted, stage_row(refiner.mesh, refiner.min_angle))

    def _end_of_lepp(self) -> int | None:
        """The step number at which the Lepp stage ended, once a run has got there."""
        return self.lepp_end[0] if self.lepp_end is not None else None

    @property
    def lepp_row(self) -> dict | None:
        """The table row at the end of the Lepp stage, once the refinement is past it."""
        r = self.refiner
        if self.lepp_end is None or r is None or r.n_inserted < self.lepp_end[0]:
            return None
        return self.lepp_end[1]

    def _ensure(self) -> str:
        """Get a refiner to work with: "ready" (one was there), "started" (a session or a
        refiner just started: its first step is now shown) or "" (none: busy, no geometry,
        or the session is at the end of a batch Mesh)."""
        if self.busy or not self.available:
            return ""
        if self.has_session and self.outdated():
            self.clear()
        if self.refiner is not None:
            return "ready"
        if self.pending_end:
            return ""
        if not self.has_session:
            if self.start_callback is None or not self.start_callback():
                return ""
            return "started" if self.refiner is not None else ""
        self.refiner = self._new_refiner()
        self._after()
        return "started"

    def _after(self) -> None:
        r = self.refiner
        peek = r.peek()
        key = self.state_key()
        if self.last_change is None or self.last_change.to_key != key:
            self.last_change = MeshChange(None, key, None)
        self.meshChanged.emit(r.mesh)
        self.last_change = None
        self.peeked.emit(peek)
        self.statsChanged.emit({"inserted": r.inserted(), "n_inserted": r.n_inserted,
                                "done": peek is None, "lepp_row": self.lepp_row,
                                "phase": peek["phase"] if peek is not None else None})
        self.message.emit(describe(peek))
        if peek is None:
            self.stop()

    def _finished_message(self) -> None:
        self.stop()
        self.message.emit(describe(None))

    # -- the actions -------------------------------------------------------------------------
    def step(self) -> dict | None:
        """Insert the next point; returns its record (None when none was inserted: done, or
        this press started the session and shows its first step)."""
        got = self._ensure()
        if got != "ready":
            if not got and self.pending_end:
                self._finished_message()
            return None
        before = self.state_key()
        try:
            event = self.refiner.step()
        except Exception as error:  # noqa: BLE001 - PointLimitError and the like: reported
            self.stop()
            self.message.emit(f"Step failed: {error}")
            return None
        if event is None:
            self._finished_message()
            return None
        self._record_step(before, event)
        self._after()
        return event

    def _steps(self, n: int) -> int:
        """Take up to ``n`` steps with one redraw at the end (Play catching up); returns how
        many were taken. The redraw covers the triangles any of them changed."""
        if self._ensure() != "ready":
            return 0
        before = self.state_key()
        changed = []
        taken = 0
        try:
            for _ in range(n):
                key = self.state_key()
                event = self.refiner.step()
                if event is None:
                    break
                self._record_step(key, event)
                changed.append(self._undo[-1][1])
                taken += 1
        except Exception as error:  # noqa: BLE001 - PointLimitError and the like: reported
            self.stop()
            self.message.emit(f"Step failed: {error}")
        if taken:
            self.last_change = MeshChange(before, self.state_key(), np.unique(
                np.concatenate(changed)))
            self._after()
        return taken

    def advance(self, n: int) -> int:
        """Take ``n`` steps through the same loop at batch speed, then redraw once (for
        scripted runs); returns the number taken."""
        if not self._ensure() or n <= 0:
            return 0
        taken = run_steps_exactly(self.refiner, int(n), self._end_of_lepp)
        self._wholesale()
        self._after()
        return taken

    def back(self) -> bool:
        if self.busy or not self.available:
            return False
        self.stop()
        if self.has_session and self.outdated():
            self.message.emit("The refinement on screen is of the geometry before the edit: "
                              "Undo or Redo brings it back, Step or Reset starts again from the "
                              "edited geometry")
            return False
        if self.refiner is None and self.pending_end:
            if self.end_steps <= 0:
                self.message.emit("At the constrained Delaunay triangulation: no step to undo")
                return False
            self.refiner = self._new_refiner()
            self._start_job("steps", f"Replaying {self.end_steps - 1} steps to go back one "
                                     "from the end", self.end_steps - 1)
            return True
        if self.refiner is None:
            return False
        if self.refiner.n_inserted == 0:
            self.message.emit("At the constrained Delaunay triangulation: no step to undo")
            return False
        n = self.refiner.n_inserted
        undone = self._undo.pop()[1] if self._undo and self._undo[-1][0] == n else None
        if undone is None:
            self._undo = []
        before = self.state_key()
        if n > BACK_IN_THREAD_AFTER:
            self._pending_back = (before, undone)
            self._start_job("back", f"Stepping back (replaying up to {n - 1} steps)")
            return True
        back_exactly(self.refiner, self._end_of_lepp)
        if undone is not None:
            self.last_change = MeshChange(before, self.state_key(), undone)
        self._after()
        return True

    def reset(self) -> None:
        """A new refiner from the triangulation, with the settings shown now."""
        if self.busy or not self.available:
            return
        self.stop()
        if not self.has_session or self.outdated():
            self._ensure()
            return
        if callable(self.settings):
            settings = self.settings()
            if settings is None:  # refused (the window says why)
                return
            self.min_angle, self.max_area = settings
        self.pending_end = False
        self.refiner = self._new_refiner()
        self._after()

    def run_to_end(self) -> None:
        self._run("end")

    def run_to_phase_end(self) -> None:
        self._run("phase")

    def _run(self, how: str) -> None:
        self.stop()
        if not self._ensure():
            if self.pending_end and not self.busy:
                self._finished_message()
            return
        if self.refiner.peek() is None:
            self._finished_message()
            return
        text = {"end": "Refining to the end", "phase": "Refining to the end of the phase"}
        self._start_job(how, text[how])

    def _start_job(self, how: str, text: str, n: int = 0) -> None:
        self.job = RunJob(self.refiner, how, n, self._end_of_lepp, self)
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
        how = outcome["how"]
        pending, self._pending_back = self._pending_back, None
        if how == "back" and outcome["error"] is None and pending is not None and (
                pending[1] is not None):
            self.last_change = MeshChange(pending[0], self.state_key(), pending[1])
        elif how != "back" or outcome["error"] is not None:
            self._wholesale()
        if how == "end" and job.last_step is not None and self.refiner is not None and (
                job.last_step[0] == self.refiner.n_inserted):
            self._undo = [job.last_step]
        if how == "steps" and outcome["cancelled"]:
            self.refiner = None  # the replay is dropped: the final mesh is still on screen
            self.message.emit("Cancelled: still at the end of the refinement")
        else:
            self.pending_end = False
            self._after()
            if outcome["error"] is not None:
                self.message.emit(f"Refinement stopped: {outcome['error']}")
            elif outcome["cancelled"]:
                self.message.emit(f"Cancelled after {outcome['inserted']} steps. "
                                  f"{describe(self.refiner.peek())}")
            elif how in ("end", "phase") and self.refiner.peek() is None:
                self.message.emit(f"Ran {outcome['inserted']} steps: refinement finished, "
                                  f"{self.refiner.n_inserted} points inserted in all")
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
            if self.pending_end and not self.busy:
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
