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
    assert window.files.open_path(path)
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
    first.files.autosave()
    recovery = config_dir / "recovery.json"
    assert recovery.exists()
    # A crash: the window goes away without closeEvent's clean-up.
    state = first.document.state
    first.document.set_clean()
    first.hide()
    second = MainWindow(dialogs=dialogs, autosave_seconds=0)
    qtbot.addWidget(second)
    assert second.files.offer_recovery()
    np.testing.assert_allclose(second.document.state.vertices, state.vertices)
    assert second.document.dirty
    dialogs.save_answer = "discard"
    second.close()
    assert not recovery.exists()


def test_mesh_shows_layers_and_statistics(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    mesh = window.session.mesh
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
    # The mesh layer (rasterised, issue 15) draws exactly the edge list, each edge once.
    window.canvas.viewport().repaint()
    assert window.layers.mesh_item.drawn == len(drawn["edges"])
    # Three stages (at 0 degrees all three are the triangulation), inserted points per case.
    panel = window.stats_panel
    assert panel.table.columnCount() == 3
    assert [panel.value(c, "triangles") for c in range(3)] == [str(mesh.n_triangles)] * 3
    assert panel.case_counts["total"] == 0
    assert panel.histogram_data["min"].sum() == mesh.n_triangles
    assert "Meshed" in window.message_label.text()


def test_optional_layers_compute_when_switched_on(qtbot, window):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    assert window.layers.layers["voronoi"].data == {}
    window.layers_panel.checkboxes["voronoi"].setChecked(True)
    window.layers_panel.checkboxes["all-centres"].setChecked(True)
    assert len(window.layers.layers["voronoi"].data["edges"]) > 0
    assert (len(window.layers.layers["all-centres"].data["centres"])
            == window.session.mesh.n_triangles)
    window.layers_panel.checkboxes["mesh"].setChecked(False)
    assert not window.layers.mesh_item.isVisible()


def test_mesh_at_30_degrees(qtbot, window):
    from meshcore.cdt import build_cdt

    draw(qtbot, window, "outer", SQUARE)
    draw(qtbot, window, "hole", HOLE)
    window.min_angle_box.setValue(30.0)
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    rows = window.session.stage_rows
    assert set(rows) == {"delaunay", "lepp", "final"}
    assert rows["final"]["min_angle"] >= 30.0
    cdt = build_cdt(window.document.state.to_geometry())
    counts = dict(window.session.inserted)
    removed = counts.pop("removed", 0)
    assert sum(counts.values()) - removed == window.session.mesh.n_vertices - cdt.n_vertices > 0
    assert window.stats_panel.case_counts["bad-angle"] == window.session.inserted["bad-angle"]
    assert window.layers.layers["small-angles"].data["triangles"].size == 0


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
    assert window.meshing.job is None or not window.meshing.job.isRunning()
    assert window.mesh_action.isEnabled() or window.meshing.job is not None


@pytest.mark.parametrize("suffix", [".vtu", ".msh", ".ele", ".json"])
def test_export_mesh(qtbot, window, tmp_path, suffix):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    path = tmp_path / f"mesh{suffix}"
    assert window.exporting.export_mesh(path), window.message_label.text()
    assert path.exists()
    from meshcore.io import read_mesh

    back = read_mesh(path)
    assert back.n_triangles == window.session.mesh.n_triangles


def test_export_view(qtbot, window, tmp_path):
    draw(qtbot, window, "outer", SQUARE)
    assert mesh_and_wait(qtbot, window)
    png, svg = tmp_path / "view.png", tmp_path / "view.svg"
    assert window.exporting.export_view(png) and window.exporting.export_view(svg)
    assert not QtGui.QImage(str(png)).isNull()
    assert "<svg" in svg.read_text()[:2000]


def example_names():
    from meshcore.examples import example_names

    return example_names()


@pytest.mark.parametrize("name", example_names())
def test_every_example_opens_and_meshes_at_30_degrees(qtbot, window, name):
    from meshcore import mesh_geometry

    window.min_angle_box.setValue(30.0)
    assert window.files.open_example(name)
    state = window.document.state
    assert state.n_segments > 0
    assert mesh_and_wait(qtbot, window), window.message_label.text()
    mesh = window.session.mesh
    assert window.layers.layers["mesh"].data["n_triangles"] == mesh.n_triangles
    # The mesh's constrained edges carry the kinds read off the file: a boundary exists.
    assert OUTER_BOUNDARY in window.layers.layers["constrained"].data["kinds"].tolist()
    # The app's Mesh is the core's mesh_geometry: same mesh, same rows, same counts.
    batch = mesh_geometry(state.to_geometry(), min_angle=30)
    np.testing.assert_array_equal(mesh.points, batch.mesh.points)
    assert window.session.stage_rows == batch.stages
    # The insertions per case, and (after their total) what the coarsening removed.
    removed = {"removed": batch.removed} if batch.removed else {}
    assert window.session.inserted == {**batch.inserted, **removed}
    assert batch.stages["final"]["min_angle"] >= 30.0
    panel = window.stats_panel
    assert panel.value(2, "vertices") == str(mesh.n_vertices)
    assert panel.case_counts["total"] == sum(batch.inserted.values())
    assert panel.case_counts.get("removed", 0) == batch.removed
    # Small angles left in the final mesh are only the ones the input forces.
    small = window.layers.layers["small-angles"].data["triangles"]
    assert len(small) == (batch.stages["final"].get("constrained") or {}).get("triangles", 0)


def _screenshot(tmp_path, name, **args):
    out = tmp_path / name
    fields = {"example": None, "open": None, "steps": None, **args, "screenshot": str(out)}
    code = ("import sys; from types import SimpleNamespace as N; from app.main import run_gui; "
            f"sys.exit(run_gui(N(**{fields!r})))")
    env = {"QT_QPA_PLATFORM": "offscreen", "LEPPMESH_CONFIG_DIR": str(tmp_path / "cfg"),
           "PATH": "/usr/bin:/bin"}
    result = subprocess.run([sys.executable, "-c", code], env=env, timeout=300,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    image = QtGui.QImage(str(out))
    assert (image.width(), image.height()) == (1280, 800)
    return image


def test_screenshot_mode_writes_png(tmp_path):
    _screenshot(tmp_path, "shot.png")


def test_screenshot_after_steps(qapp, tmp_path, monkeypatch):
    """--steps N takes N real steps and draws step N + 1: the render differs from the
    triangulation's, and the window's state is what N steps of the Refiner give."""
    cdt = _screenshot(tmp_path, "cdt.png", example="spiral", steps=0)
    stepped = _screenshot(tmp_path, "steps.png", example="spiral", steps=40)
    assert cdt != stepped

    from app import main
    from app.controllers.exporting import ExportingController

    seen = {}
    monkeypatch.setattr(ExportingController, "save_screenshot", lambda self, path, size: (
        seen.update(refiner=self.window.stepper.session.refiner,
                    step=self.window.layers.layers["step"].data)
        or True))
    from types import SimpleNamespace

    assert main.run_gui(SimpleNamespace(example="spiral", open=None, steps=40,
                                        screenshot=str(tmp_path / "x.png"))) == 0
    assert seen["refiner"].n_inserted == 40
    assert seen["step"]["step"] == 41


def test_interactive_start_is_ready_to_step(qapp, monkeypatch):
    """`make run` (leppmesh gui --example spiral): the triangulation with the first step."""
    from types import SimpleNamespace

    from PySide6 import QtWidgets

    from app import main, main_window

    shown = []
    monkeypatch.setattr(QtWidgets.QApplication, "exec", lambda self: 0)
    from app.controllers.files import FilesController

    monkeypatch.setattr(FilesController, "offer_recovery", lambda self: False)
    original_show = main_window.MainWindow.show
    monkeypatch.setattr(main_window.MainWindow, "show",
                        lambda self: (shown.append(self), original_show(self)))
    assert main.run_gui(SimpleNamespace(example="spiral", open=None, steps=None,
                                        screenshot=None)) == 0
    window = shown[0]
    try:
        r = window.stepper.session.refiner
        assert r is not None and r.n_inserted == 0
        assert window.layers.layers["step"].data["lepp"] == r.peek()["lepp"]
        assert window.message_label.text().startswith("Next step 1")
    finally:
        window.document.set_clean()
        window.close()
