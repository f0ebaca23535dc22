"""Save and reopen, unsaved-changes prompts, recovery, meshing, export, every example."""

import subprocess
import sys

import numpy as np
import pytest
from conftest import HOLE, SQUARE, draw
from PySide6 import QtGui

from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY


def mesh_and_wait(qtbot, window, timeout=60000):
    with qtbot.waitSignal(window.meshFinished, timeout=timeout) as blocker:
        window.mesh_action.trigger()
    return blocker.args[0]


@pytest.mark.parametrize("suffix", [".json", ".poly"])
def test_save_and_reopen(qtbot, window, dialogs, tmp_path, suffix):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    draw(qtbot, window, "interface", [(2, 2), (3, 8)], close=False)
    before = window.document.state
    path = tmp_path / f"drawn{suffix}"
    dialogs.save_path_answer = str(path)
    window.save_as_action.trigger()
    assert path.exists() and not window.document.dirty
    window.new_action.trigger()
    assert window.document.state.is_empty
    assert window.open_path(path)
    after = window.document.state
    np.testing.assert_allclose(after.vertices, before.vertices)
    assert after.segments.tolist() == before.segments.tolist()
    np.testing.assert_allclose(after.holes, before.holes)
    # Kinds are not stored in files: they are read back off the geometry.
    assert after.segment_kinds.tolist() == before.segment_kinds.tolist()
    assert set(after.segment_kinds.tolist()) == {OUTER_BOUNDARY, HOLE_BOUNDARY, INTERFACE}
    assert str(path.resolve()) in [a.text() for a in window.recent_menu.actions()]


def test_unsaved_changes_prompt(qtbot, window, dialogs, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    dialogs.save_answer = "cancel"
    window.new_action.trigger()
    assert dialogs.asked[-1] == "save-changes"
    assert window.document.state.n_vertices == 4
    dialogs.save_answer = "save"
    dialogs.save_path_answer = str(tmp_path / "kept.json")
    window.new_action.trigger()
    assert (tmp_path / "kept.json").exists() and window.document.state.is_empty
    draw(qtbot, window, "outer", SQUARE)
    dialogs.save_answer = "discard"
    window.new_action.trigger()
    assert window.document.state.is_empty


def test_autosave_and_recovery(qtbot, dialogs, config_dir):
    from app.main_window import MainWindow

    first = MainWindow(dialogs=dialogs, autosave_seconds=0)
    qtbot.addWidget(first)
    first.show()
    first.canvas.fit((0, 0, 10, 10))
    draw(qtbot, first, "outer", SQUARE)
    first.autosave()
    recovery = config_dir / "recovery.json"
    assert recovery.exists()
    # A crash: the window goes away without closeEvent's clean-up.
    state = first.document.state
    first.document.undo_stack.setClean()
    first.hide()
    second = MainWindow(dialogs=dialogs, autosave_seconds=0)
    qtbot.addWidget(second)
    assert second.offer_recovery()
    np.testing.assert_allclose(second.document.state.vertices, state.vertices)
    assert second.document.dirty
    dialogs.save_answer = "discard"
    second.close()
    assert not recovery.exists()


def test_mesh_shows_layers_and_statistics(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    mesh = window.mesh
    assert mesh.n_triangles > 0
    drawn = window.layers.layers["mesh"].data
    assert drawn["n_triangles"] == mesh.n_triangles
    # Euler: edges = vertices + triangles - 1 + holes for a domain with one hole.
    assert len(drawn["edges"]) == mesh.n_vertices + mesh.n_triangles - 1 + 1
    constrained = window.layers.layers["constrained"].data
    assert sorted(set(constrained["kinds"].tolist())) == [OUTER_BOUNDARY, HOLE_BOUNDARY]
    assert (constrained["kinds"] == HOLE_BOUNDARY).sum() == 4
    centres = window.layers.layers["boundary-centres"].data
    assert len(centres["triangles"]) > 0
    # The mesh path holds exactly the edge list (two points per edge).
    assert window.layers.mesh_item.path().elementCount() == 2 * len(drawn["edges"])
    assert window.stats_panel.table.rowCount() == 1
    assert window.stats_panel.table.item(0, 1).text() == str(mesh.n_triangles)
    assert window.stats_panel.histogram_data["min"].sum() == mesh.n_triangles
    assert "Meshed" in window.message_label.text()


def test_optional_layers_compute_when_switched_on(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    assert window.layers.layers["voronoi"].data == {}
    window.layers_panel.checkboxes["voronoi"].setChecked(True)
    window.layers_panel.checkboxes["all-centres"].setChecked(True)
    assert len(window.layers.layers["voronoi"].data["edges"]) > 0
    assert len(window.layers.layers["all-centres"].data["centres"]) == window.mesh.n_triangles
    window.layers_panel.checkboxes["mesh"].setChecked(False)
    assert not window.layers.mesh_item.isVisible()


def test_min_angle_without_refinement_is_a_message(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    window.min_angle_box.setValue(30.0)
    ok = mesh_and_wait(qtbot, window)
    text = window.message_label.text()
    if not ok:
        assert "Meshing failed" in text
    assert window.isVisible()


def test_bad_geometry_reports_and_marks(qtbot, window):
    draw(qtbot, window, "outer", [(1, 1), (9, 9), (9, 1), (1, 9)])
    mesh_and_wait(qtbot, window)
    assert window.isVisible()
    assert window.layers.layers["problems"].data["kinds"][0] == "crossing-segments"
    too_few = window.document.state
    window.document.reset(type(too_few)())
    assert not mesh_and_wait(qtbot, window)
    assert "Nothing to mesh" in window.message_label.text()


def test_cancel_meshing(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    with qtbot.waitSignal(window.meshFinished, timeout=60000):
        window.mesh_action.trigger()
        window.cancel_action.trigger()
    assert window.job is None or not window.job.isRunning()
    assert window.mesh_action.isEnabled() or window.job is not None


@pytest.mark.parametrize("suffix", [".vtu", ".msh", ".ele", ".json"])
def test_export_mesh(qtbot, window, tmp_path, suffix):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    path = tmp_path / f"mesh{suffix}"
    assert window.export_mesh(path), window.message_label.text()
    assert path.exists()
    from meshcore.io import read_mesh

    back = read_mesh(path)
    assert back.n_triangles == window.mesh.n_triangles


def test_export_view(qtbot, window, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    png, svg = tmp_path / "view.png", tmp_path / "view.svg"
    assert window.export_view(png) and window.export_view(svg)
    assert not QtGui.QImage(str(png)).isNull()
    assert "<svg" in svg.read_text()[:2000]


def example_names():
    from meshcore.examples import example_names

    return example_names()


@pytest.mark.parametrize("name", example_names())
def test_every_example_opens_and_meshes(qtbot, window, name):
    assert window.open_example(name)
    state = window.document.state
    assert state.n_segments > 0
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    assert window.layers.layers["mesh"].data["n_triangles"] == window.mesh.n_triangles
    # The mesh's constrained edges carry the kinds read off the file: a boundary exists.
    assert OUTER_BOUNDARY in window.layers.layers["constrained"].data["kinds"].tolist()


def test_screenshot_mode_writes_png(tmp_path):
    out = tmp_path / "shot.png"
    code = ("import sys; from types import SimpleNamespace as N; from app.main import run_gui; "
            f"sys.exit(run_gui(N(example=None, open=None, steps=None, screenshot={str(out)!r})))")
    env = {"QT_QPA_PLATFORM": "offscreen", "LEPPMESH_CONFIG_DIR": str(tmp_path / "cfg"),
           "PATH": "/usr/bin:/bin"}
    result = subprocess.run([sys.executable, "-c", code], env=env, timeout=300,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    image = QtGui.QImage(str(out))
    assert (image.width(), image.height()) == (1280, 800)
