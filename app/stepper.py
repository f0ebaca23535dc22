"""Watch the refinement one step at a time: Step, Back, Play/Pause, Run to end of phase, Reset.

Drives the core's resumable refinement (``meshcore.refine.Refiner``)::

    r = Refiner(mesh, min_angle=30.0, max_area=None)
    r.peek()  -> dict | None   # phase ("lepp" | "obtuse"), case, target, lepp, terminal_edge,
                               # point, reason: what the next step will do; None when done
    r.step()  -> dict          # peek's keys + "flips", "new_triangles"
    r.back()                   # exact: restores the mesh before the last step
    r.run_to_phase_end(progress=None, cancel=None)
    r.run_to_end(progress=None, cancel=None)
    r.mesh                     # the current Mesh
    r.stats()                  # counters, among them inserted points per case

Until that module exists every action stays disabled, with a tooltip saying why. The
refiner factory is injectable so the controls can be tested against a stand-in.
"""

from __future__ import annotations

from PySide6 import QtCore, QtGui, QtWidgets

STEP_API = ("peek", "step", "back", "run_to_phase_end", "run_to_end", "stats")
UNAVAILABLE = "Stepping needs meshcore.refine (the Lepp refinement), which is not built yet"


def default_refiner_factory():
    """``meshcore.refine.Refiner``, or None while it lacks the stepping API."""
    try:
        from meshcore.refine import Refiner
    except ImportError:
        return None
    if not all(callable(getattr(Refiner, name, None)) for name in STEP_API):
        return None
    return Refiner


def describe(event: dict | None) -> str:
    """The status line for a peek or step record."""
    if not event:
        return "Refinement finished: no step left"
    phase = {"lepp": "Lepp-Delaunay", "obtuse": "obtuse-angle postprocess"}.get(
        event.get("phase"), str(event.get("phase", "")))
    parts = [f"Next: {phase}", f"case {event.get('case', '?')}",
             f"target triangle {event.get('target', '?')}"]
    lepp = event.get("lepp")
    if lepp:
        parts.append(f"Lepp of {len(lepp)} triangles")
    point = event.get("point")
    if point is not None:
        parts.append(f"insert ({point[0]:.4g}, {point[1]:.4g})")
    if event.get("reason"):
        parts.append(str(event["reason"]))
    return " \N{EM DASH} ".join(parts)


class Stepper(QtCore.QObject):
    """The step controls and the refiner they drive.

    Signals: ``meshChanged(mesh)`` after a step, back or reset; ``peeked(dict | None)`` with
    what the next step will do; ``message(str)`` for the status bar; ``statsChanged(dict)``.
    """

    meshChanged = QtCore.Signal(object)
    peeked = QtCore.Signal(object)
    message = QtCore.Signal(str)
    statsChanged = QtCore.Signal(object)

    def __init__(self, parent=None, refiner_factory=None):
        super().__init__(parent)
        self.factory = refiner_factory if refiner_factory is not None else (
            default_refiner_factory())
        self.base_mesh = None
        self.min_angle = 30.0
        self.max_area = None
        self.refiner = None
        self.timer = QtCore.QTimer(self)
        self.timer.timeout.connect(self._tick)
        icons = QtWidgets.QStyle.StandardPixmap
        style = QtWidgets.QApplication.style()

        def action(text, icon, slot, tip, shortcut=None, checkable=False):
            a = QtGui.QAction(style.standardIcon(icon), text, self)
            a.setCheckable(checkable)
            a.setStatusTip(tip)
            if shortcut:
                a.setShortcut(QtGui.QKeySequence(shortcut))
            a.triggered.connect(slot)
            return a

        self.step_action = action("Step", icons.SP_MediaSeekForward, self.step,
                                  "Insert the next point", "F10")
        self.back_action = action("Back", icons.SP_MediaSeekBackward, self.back,
                                  "Undo the last step exactly", "Shift+F10")
        self.play_action = action("Play", icons.SP_MediaPlay, self.toggle_play,
                                  "Step continuously (Pause stops)", "F5", checkable=True)
        self.phase_action = action("Run to end of phase", icons.SP_MediaSkipForward,
                                   self.run_to_phase_end, "Finish the current phase")
        self.reset_action = action("Reset", icons.SP_MediaStop, self.reset,
                                   "Back to the mesh before refinement")
        self.actions = [self.step_action, self.back_action, self.play_action,
                        self.phase_action, self.reset_action]
        self.speed = QtWidgets.QSlider(QtCore.Qt.Orientation.Horizontal)
        self.speed.setRange(1, 60)
        self.speed.setValue(5)
        self.speed.setFixedWidth(90)
        self.speed.setToolTip("Play speed: steps per second")
        self.speed.valueChanged.connect(self._speed_changed)
        self.update_enabled()

    @property
    def available(self) -> bool:
        return self.factory is not None

    def update_enabled(self) -> None:
        ready = self.available and self.base_mesh is not None
        for a in self.actions:
            a.setEnabled(ready)
            a.setToolTip(a.statusTip() if self.available else UNAVAILABLE)
        self.speed.setEnabled(ready)
        if not self.available:
            self.speed.setToolTip(UNAVAILABLE)

    def set_mesh(self, mesh, min_angle: float = 30.0, max_area=None) -> None:
        """Start from this mesh (the constrained Delaunay triangulation) next time."""
        self.stop()
        self.base_mesh = mesh
        self.min_angle = min_angle if min_angle > 0 else 30.0
        self.max_area = max_area
        self.refiner = None
        self.update_enabled()

    def _ensure(self):
        if self.refiner is None and self.available and self.base_mesh is not None:
            mesh = self.base_mesh.copy() if hasattr(self.base_mesh, "copy") else self.base_mesh
            self.refiner = self.factory(mesh, min_angle=self.min_angle, max_area=self.max_area)
        return self.refiner

    def _after(self, event=None) -> None:
        r = self.refiner
        self.meshChanged.emit(r.mesh)
        peek = r.peek()
        self.peeked.emit(peek)
        self.message.emit(describe(peek))
        try:
            self.statsChanged.emit(r.stats())
        except Exception:  # noqa: BLE001 - statistics are optional decoration
            pass
        if peek is None:
            self.stop()

    def peek(self):
        r = self._ensure()
        return r.peek() if r is not None else None

    def step(self) -> dict | None:
        r = self._ensure()
        if r is None:
            return None
        if r.peek() is None:
            self.stop()
            self.message.emit(describe(None))
            return None
        event = r.step()
        self._after(event)
        return event

    def back(self) -> None:
        r = self._ensure()
        if r is None:
            return
        r.back()
        self._after()

    def run_to_phase_end(self) -> None:
        r = self._ensure()
        if r is None:
            return
        r.run_to_phase_end()
        self._after()

    def reset(self) -> None:
        self.stop()
        self.refiner = None
        if self._ensure() is not None:
            self._after()

    def toggle_play(self, playing: bool | None = None) -> None:
        if playing is None:
            playing = not self.timer.isActive()
        if playing and self._ensure() is not None:
            self._speed_changed(self.speed.value())
            self.timer.start()
            self.play_action.setText("Pause")
        else:
            self.stop()

    def stop(self) -> None:
        self.timer.stop()
        self.play_action.setChecked(False)
        self.play_action.setText("Play")

    def _speed_changed(self, steps_per_second: int) -> None:
        self.timer.setInterval(max(1, int(1000 / max(1, steps_per_second))))

    def _tick(self) -> None:
        if self.step() is None:
            self.stop()
