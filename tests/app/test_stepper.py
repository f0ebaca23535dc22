"""The step controls against a stand-in refiner (the real one lands later)."""

from conftest import SQUARE, draw

from app.main_window import MainWindow
from app.stepper import UNAVAILABLE, Stepper, describe


class FakeRefiner:
    """Two Lepp steps then done; back undoes exactly; the mesh never changes here."""

    def __init__(self, mesh, min_angle=30.0, max_area=None):
        self.mesh = mesh
        self.done = 0
        self.min_angle = min_angle

    def peek(self):
        if self.done >= 2:
            return None
        return {"phase": "lepp", "case": "terminal-edge", "target": 0, "lepp": [0, 1],
                "terminal_edge": (0, 1), "point": (5.0, 1.0), "reason": "angle 20 < 30"}

    def step(self):
        event = self.peek()
        self.done += 1
        return {**event, "flips": 0, "new_triangles": []}

    def back(self):
        self.done = max(0, self.done - 1)

    def run_to_phase_end(self, progress=None, cancel=None):
        self.done = 2

    def run_to_end(self, progress=None, cancel=None):
        self.done = 2

    def stats(self):
        return {"cases": {"terminal-edge": self.done}}


def test_actions_disabled_without_refiner(qtbot):
    stepper = Stepper(refiner_factory=None)
    stepper.factory = None
    stepper.update_enabled()
    assert not any(a.isEnabled() for a in stepper.actions)
    assert all(a.toolTip() == UNAVAILABLE for a in stepper.actions)


def test_describe():
    assert "finished" in describe(None)
    text = describe({"phase": "obtuse", "case": "1-edge", "target": 4, "point": (1, 2)})
    assert "obtuse" in text and "1-edge" in text and "(1, 2)" in text


def test_step_back_play_with_fake_refiner(qtbot, dialogs):
    window = MainWindow(dialogs=dialogs, autosave_seconds=0, refiner_factory=FakeRefiner)
    qtbot.addWidget(window)
    window.show()
    window.min_angle_box.setValue(0.0)
    window.canvas.fit((0, 0, 10, 10))
    stepper = window.stepper
    assert not stepper.step_action.isEnabled()
    draw(qtbot, window, "outer", SQUARE)
    with qtbot.waitSignal(window.meshFinished, timeout=60000):
        window.mesh_action.trigger()
    assert stepper.step_action.isEnabled()
    stepper.step_action.trigger()
    assert stepper.refiner.done == 1
    step = window.layers.layers["step"].data
    assert step["target"] == 0 and step["point"] == (5.0, 1.0)
    assert "Lepp-Delaunay" in window.message_label.text()
    assert window.stats_panel.cases.rowCount() == 1
    stepper.back_action.trigger()
    assert stepper.refiner.done == 0
    stepper.phase_action.trigger()
    assert stepper.refiner.done == 2
    assert "finished" in window.message_label.text()
    stepper.reset_action.trigger()
    assert stepper.refiner.done == 0
    stepper.speed.setValue(60)
    stepper.play_action.trigger()
    qtbot.waitUntil(lambda: stepper.refiner.done == 2, timeout=5000)
    qtbot.waitUntil(lambda: not stepper.timer.isActive(), timeout=5000)
    window.document.undo_stack.setClean()
