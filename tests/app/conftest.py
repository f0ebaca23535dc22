"""App tests run offscreen, with settings and recovery files in a temporary directory, and
with scripted dialogs so nothing ever waits for a user."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PySide6 import QtCore  # noqa: E402


class ScriptedDialogs:
    """Answers every question from attributes a test sets; records what was asked."""

    def __init__(self):
        self.save_answer = "discard"
        self.open_answer = None
        self.save_path_answer = None
        self.region_answer = None  # None: accept the proposed values
        self.recover_answer = True
        self.record_answer = None  # an app.record.RecordOptions, or None: cancelled
        self.asked: list[str] = []
        self.errors: list[tuple[str, str]] = []

    def ask_save_changes(self, name):
        self.asked.append("save-changes")
        return self.save_answer

    def open_path(self):
        self.asked.append("open")
        return self.open_answer

    def save_path(self, caption, file_filter, suggested=""):
        self.asked.append("save-path")
        return self.save_path_answer

    def region_properties(self, region_id, name, color, max_area):
        self.asked.append("region")
        return self.region_answer or (region_id, name, color, max_area)

    def record_options(self, at_step):
        self.asked.append("record")
        return self.record_answer

    def record_progress(self):
        return None

    def ask_recover(self, description):
        self.asked.append("recover")
        return self.recover_answer

    def error(self, title, text):
        self.errors.append((title, text))


@pytest.fixture(autouse=True)
def config_dir(tmp_path, monkeypatch):
    path = tmp_path / "config"
    monkeypatch.setenv("LEPPMESH_CONFIG_DIR", str(path))
    return path


@pytest.fixture
def dialogs():
    return ScriptedDialogs()


@pytest.fixture
def window(qtbot, dialogs):
    from app.main_window import MainWindow

    w = MainWindow(dialogs=dialogs, autosave_seconds=0)
    qtbot.addWidget(w)
    w.show()
    qtbot.waitExposed(w)
    w.canvas.fit((0, 0, 10, 10))
    # The plain constrained Delaunay triangulation works whether or not refinement exists.
    w.min_angle_box.setValue(0.0)
    QtCore.QCoreApplication.processEvents()
    yield w
    w.document.set_clean()


def click(qtbot, window, x, y, button=QtCore.Qt.MouseButton.LeftButton,
          modifiers=QtCore.Qt.KeyboardModifier.NoModifier):
    """A real mouse click on the plot's viewport at data coordinates (x, y)."""
    canvas = window.canvas
    qtbot.mouseClick(canvas.viewport(), button, modifiers, canvas.data_to_viewport(x, y))


def draw(qtbot, window, tool, points, close=True):
    """Draw with a polyline tool: click each point, then close on the first or press Enter."""
    window.set_tool(tool)
    for x, y in points:
        click(qtbot, window, x, y)
    if close:
        click(qtbot, window, *points[0])
    else:
        qtbot.keyClick(window.canvas, QtCore.Qt.Key.Key_Return)


SQUARE = [(1, 1), (9, 1), (9, 9), (1, 9)]
HOLE = [(4, 4), (6, 4), (6, 6), (4, 6)]


def assert_points(actual, expected, tol=0.05):
    np.testing.assert_allclose(np.asarray(actual, float), np.asarray(expected, float), atol=tol)
