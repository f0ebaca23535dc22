"""The redraw after a step covers only what the step changed (issue 15): it must give the same
data and the same pixels as drawing the whole mesh afresh, after steps, Play and Back."""

import re
import time

import numpy as np
import pytest
from PySide6 import QtCore

from app.model.mesh_data import MeshChange, MeshData
from meshcore import quality
from meshcore.cdt import build_cdt
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner

ROW_ARRAYS = ("points", "triangles", "twins", "regions", "edge_markers", "neighbors",
              "angles", "min_angles", "max_angles", "small_angle_mask",
              "boundary_obtuse_mask", "interface_obtuse_mask", "_obtuse_opposite",
              "_triangles32", "_rim")
RASTER_LAYERS = ("fill-region", "fill-quality", "small-angles", "mesh")


def full_data(mesh, threshold=30.0):
    data = MeshData(mesh.copy(), threshold)
    for name in ("small_angle_mask", "boundary_obtuse_mask", "interface_obtuse_mask",
                 "constrained", "boundary_centres", "region_ids", "max_angles",
                 "_triangles32", "_rim"):
        getattr(data, name)
    return data


def assert_same_data(derived, fresh):
    for name in ROW_ARRAYS:
        a, b = getattr(derived, name), getattr(fresh, name)
        assert a.shape == b.shape and a.dtype == b.dtype, name
        np.testing.assert_array_equal(a, b, err_msg=name)
    for a, b in zip(derived.constrained, fresh.constrained, strict=True):
        np.testing.assert_array_equal(a, b)
    for name in ("triangles", "centres", "inside_triangle_mask", "inside_region_mask",
                 "classes"):
        np.testing.assert_array_equal(getattr(derived.boundary_centres, name),
                                      getattr(fresh.boundary_centres, name), err_msg=name)
    np.testing.assert_array_equal(derived.region_ids, fresh.region_ids)
    np.testing.assert_array_equal(derived.edges, fresh.edges)


@pytest.mark.parametrize("name", ["circles", "spiral"])
def test_mesh_data_after_steps_and_backs_equals_a_fresh_one(name):
    refiner = Refiner(build_cdt(read_geometry(example_path(name))), max_area=0.05)
    refiner.run_steps(20)
    data = full_data(refiner.mesh)
    data.key = refiner.n_inserted
    undo = []
    for i in range(250):
        event = refiner.step()
        if event is None:
            break
        undo.append(np.asarray(event["new_triangles"]))
        data = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
            refiner.n_inserted - 1, refiner.n_inserted, undo[-1]))
        assert data.changed_from is not None  # patched, not rebuilt
        if i % 50 == 0:
            assert_same_data(data, full_data(refiner.mesh))
            for angle in (30.0, 20.0):
                assert data.stage_row(angle) == quality.stage_row(refiner.mesh, angle)
    assert_same_data(data, full_data(refiner.mesh))
    for _ in range(30):
        refiner.back()
        data = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
            refiner.n_inserted + 1, refiner.n_inserted, undo.pop()))
        assert data.changed_from is not None
        assert_same_data(data, full_data(refiner.mesh))
        assert data.stage_row(30.0) == quality.stage_row(refiner.mesh, 30.0)


def test_change_from_another_state_builds_afresh():
    refiner = Refiner(build_cdt(read_geometry(example_path("circles"))), max_area=0.05)
    data = full_data(refiner.mesh)
    data.key = "somewhere else"
    event = refiner.step()
    derived = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
        0, 1, np.asarray(event["new_triangles"])))
    assert derived.changed_from is None and derived.key == 1
    assert_same_data(derived, full_data(refiner.mesh))


def repaint(window):
    window.canvas.viewport().repaint()
    QtCore.QCoreApplication.processEvents()


def layer_images(window):
    layers = window.layers
    items = {"fill-region": layers.region_item_raster, "fill-quality": layers.quality_item,
             "small-angles": layers.small_item, "mesh": layers.mesh_item}
    return {key: item.image().copy() for key, item in items.items()}


def assert_same_as_full_redraw(window):
    """The window's raster layers and layer data against a whole redraw of the same mesh."""
    repaint(window)
    shown = layer_images(window)
    data = {key: dict(window.layers.layers[key].data) for key in
            ("small-angles", "fill-quality", "boundary-obtuse", "interface-obtuse",
             "constrained", "boundary-centres")}
    edges = window.layers.layers["mesh"].data["edges"]
    fresh = MeshData(window.session.mesh.copy(), window.session.mesh_data.angle_threshold)
    window.layers.set_mesh(fresh, window.document.state)
    repaint(window)
    again = layer_images(window)
    for key in RASTER_LAYERS:
        assert shown[key].any(), key
        np.testing.assert_array_equal(shown[key], again[key], err_msg=key)
    for key, values in data.items():
        now = window.layers.layers[key].data
        assert set(now) == set(values), key
        for name, value in values.items():
            np.testing.assert_array_equal(np.asarray(value), np.asarray(now[name]),
                                          err_msg=f"{key}: {name}")
    np.testing.assert_array_equal(edges, window.layers.layers["mesh"].data["edges"])


@pytest.fixture
def stepping(window):
    window.max_area_box.setValue(0.05)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    for key in RASTER_LAYERS:
        window.layers_panel.checkboxes[key].setChecked(True)
    window.canvas.fit()
    repaint(window)
    return window


def test_incremental_redraw_after_steps_and_back_is_the_full_redraw(stepping):
    window = stepping
    stepper = window.stepper
    mesh_item = window.layers.mesh_item
    for _ in range(5):
        stepper.step()
        repaint(window)
    whole, partial = mesh_item.frames, mesh_item.partial_frames
    for _ in range(40):
        assert stepper.step() is not None
        repaint(window)
    # The steps redrew parts of the image, never the whole of it.
    assert mesh_item.frames == whole and mesh_item.partial_frames >= partial + 40
    assert window.session.mesh_data.changed_from is not None
    assert_same_as_full_redraw(window)
    for _ in range(3):
        stepper.step()
        repaint(window)
    for _ in range(5):
        assert stepper.back()
        repaint(window)
        assert window.session.mesh_data.changed_from is not None
    assert mesh_item.partial_frames > partial + 40
    assert_same_as_full_redraw(window)


def test_zoom_redraws_whole_and_stays_exact(stepping):
    window = stepping
    stepper = window.stepper
    for _ in range(10):
        stepper.step()
        repaint(window)
    window.canvas.view_box.scaleBy((0.5, 0.5))
    repaint(window)
    frames = window.layers.mesh_item.frames
    for _ in range(10):
        stepper.step()
        repaint(window)
    assert window.layers.mesh_item.frames == frames
    assert_same_as_full_redraw(window)


def test_play_takes_several_steps_per_redraw_exactly(qtbot, stepping):
    """Play catches up with its rate by taking a few steps before one redraw; that redraw
    covers all their triangles."""
    window = stepper_window = stepping
    stepper = stepper_window.stepper
    stepper.step()
    start = stepper.session.refiner.n_inserted
    assert stepper._steps(3) == 3
    repaint(window)
    assert stepper.session.refiner.n_inserted == start + 3
    assert window.session.mesh_data.changed_from is not None
    assert_same_as_full_redraw(window)
    # Back undoes them one at a time, each redrawn from its own record.
    for _ in range(3):
        assert stepper.back()
        repaint(window)
        assert window.session.mesh_data.changed_from is not None
    assert stepper.session.refiner.n_inserted == start
    assert_same_as_full_redraw(window)


def test_back_after_run_to_end_redraws_what_the_last_step_changed(qtbot, stepping):
    window = stepping
    stepper = window.stepper
    stepper.run_to_end()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    repaint(window)
    end = stepper.session.refiner.n_inserted
    assert end > 0 and stepper.session.refiner.peek() is None
    assert stepper.back()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    assert stepper.session.refiner.n_inserted == end - 1
    assert window.session.mesh_data.changed_from is not None
    assert_same_as_full_redraw(window)
    # The same mesh as a refiner stepped there directly.
    direct = Refiner(build_cdt(window.document.state.to_geometry()), min_angle=30.0,
                     max_area=0.05)
    direct.run_steps(end - 1)
    np.testing.assert_array_equal(direct.mesh.triangles, stepper.session.refiner.mesh.triangles)
    np.testing.assert_array_equal(direct.mesh.points, stepper.session.refiner.mesh.points)


def test_back_from_the_end_of_a_long_run_is_done_at_once(qtbot, stepping, monkeypatch):
    """Past BACK_IN_THREAD_AFTER steps Back replays in the worker thread (copying the mesh
    shown first), but not from the end of a run to the end: the checkpoint prepare_back kept
    is restored here. The next Back, from elsewhere, replays in the worker again."""
    from app import stepper as stepper_module

    window = stepping
    stepper = window.stepper
    monkeypatch.setattr(stepper_module, "BACK_IN_THREAD_AFTER", 0)
    stepper.run_to_end()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    end = stepper.session.refiner.n_inserted
    shown = window.session.mesh
    assert stepper.back()
    assert not stepper.busy and stepper.session.refiner.n_inserted == end - 1
    assert window.session.mesh is stepper.session.refiner.mesh and shown is window.session.mesh
    assert window.session.mesh_data.changed_from is not None
    assert_same_as_full_redraw(window)
    assert stepper.step() is not None  # at the end again: Back is as quick as before
    assert stepper.back() and not stepper.busy
    assert stepper.back() and stepper.busy  # from one step before: replayed in the worker
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    assert stepper.session.refiner.n_inserted == end - 2
    assert stepper.back() and stepper.busy
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    direct = Refiner(build_cdt(window.document.state.to_geometry()), min_angle=30.0,
                     max_area=0.05)
    direct.run_steps(end - 3)
    np.testing.assert_array_equal(direct.mesh.triangles, stepper.session.refiner.mesh.triangles)
    assert_same_as_full_redraw(window)


def test_vector_export_draws_the_dense_layers_as_paths(stepping, tmp_path):
    """An SVG export gets the rasterised layers as vector paths, not as an image."""
    window = stepping
    window.stepper.step()
    path = tmp_path / "view.svg"
    assert window.exporting.export_view(path)
    text = path.read_text()
    # Images only for the markers (sprites a few pixels wide), none the size of the view.
    widths = [float(w) for w in re.findall(r'<image[^>]* width="([0-9.]+)"', text)]
    assert all(w <= 64 for w in widths), widths
    assert text.count("<path") > 10


def test_gui_start_opens_the_example_once_the_kernels_are_loaded(qapp, monkeypatch):
    """leppmesh gui: the window comes up at once and the example opens when app.warmup is
    done (not before: the kernels would load in the GUI thread), ready to step."""
    from types import SimpleNamespace

    from app import main, warmup

    seen = {}
    earlier = {id(w) for w in qapp.topLevelWidgets()}

    def event_loop():
        window = next(w for w in qapp.topLevelWidgets()
                      if type(w).__name__ == "MainWindow" and id(w) not in earlier)
        seen["before"] = window.document.state.is_empty or warmup.done()
        deadline = time.perf_counter() + 120
        while window.stepper.session.refiner is None and time.perf_counter() < deadline:
            qapp.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 20)
        seen["done"] = warmup.done()
        seen["vertices"] = window.document.state.n_vertices
        seen["stepping"] = window.stepper.session.refiner is not None
        window.stepper.shutdown()
        window.document.set_clean()
        window.close()
        return 0

    monkeypatch.setattr(qapp, "exec", event_loop)
    assert main.run_gui(SimpleNamespace(example="spiral", open=None, steps=None,
                                        screenshot=None, record=None, layers=None, view=None,
                                        hover=None)) == 0
    assert seen["before"] and seen["done"] and seen["stepping"] and seen["vertices"] > 0


def on_screen(window) -> np.ndarray:
    """The canvas's pixels as last painted into the window (the offscreen platform's
    backing store: what the screen shows, nothing painted afresh)."""
    from PySide6 import QtGui

    viewport = window.canvas.viewport()
    corner = viewport.mapTo(window, QtCore.QPoint(0, 0))
    image = QtGui.QGuiApplication.primaryScreen().grabWindow(window.winId()).toImage()
    image = image.convertToFormat(QtGui.QImage.Format.Format_ARGB32)
    pixels = np.array(image.constBits(), np.uint8).reshape(image.height(),
                                                            image.bytesPerLine() // 4, 4)
    ratio = image.devicePixelRatio()
    y0, x0 = int(corner.y() * ratio), int(corner.x() * ratio)
    return pixels[y0: y0 + int(viewport.height() * ratio),
                  x0: x0 + int(viewport.width() * ratio)].copy()


class PaintedArea(QtCore.QObject):
    """The pixels of the canvas repainted, summed over paint events."""

    def __init__(self, widget):
        super().__init__()
        self.pixels = 0
        widget.installEventFilter(self)

    def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
        if event.type() == QtCore.QEvent.Type.Paint:
            self.pixels += sum(r.width() * r.height() for r in event.region())
        return False


def test_a_step_repaints_a_small_part_of_the_view_and_the_screen_is_a_full_repaint(
        stepping):
    """After each step the event loop repaints only what changed (the raster layers' patch,
    the obtuse sets, the constrained edges, the markers and the step marks that differ), and
    what the screen then shows equals a repaint of the whole view, after steps, Play's
    batches and Back."""
    window = stepping
    window.layers_panel.checkboxes["fill-quality"].setChecked(False)
    window.layers_panel.checkboxes["all-centres"].setChecked(True)
    stepper = window.stepper
    viewport = window.canvas.viewport()
    # Past the first, view-sized triangles: until no triangle is above a thousandth of the
    # domain (the order of work decides when; worst first, the large ones go last).
    mesh = None
    for _ in range(40):
        stepper.advance(100)
        mesh = stepper.session.refiner.mesh
        p = mesh.points
        t = mesh.triangles
        u = p[t[:, 1]] - p[t[:, 0]]
        w = p[t[:, 2]] - p[t[:, 0]]
        areas = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
        if areas.max() < areas.sum() / 1000:
            break
    assert areas.max() < areas.sum() / 1000
    stepper.step()
    repaint(window)
    painted = PaintedArea(viewport)
    whole = viewport.width() * viewport.height()
    n_steps = 0
    for action in [stepper.step] * 30 + [lambda: stepper._steps(3)] * 4 + [stepper.back] * 6:
        assert action()
        n_steps += 1
        QtCore.QCoreApplication.processEvents()
        shown = on_screen(window)
        viewport.repaint()
        np.testing.assert_array_equal(on_screen(window), shown)
        QtCore.QCoreApplication.processEvents()
    # Less than a tenth of the view per step on average (the forced repaints not counted).
    painted.pixels -= n_steps * whole
    assert 0 < painted.pixels < n_steps * whole / 10


def test_the_python_work_of_a_step_and_its_repaint_does_not_grow_with_the_mesh(window):
    """Counted, not timed (tests/pywork.py): a step with its redraw and repaint makes as many
    Python calls on a mesh of about 1e4 triangles as on one of about 5e2 (no loop over the
    mesh's triangles, edges or markers in Python)."""
    from pywork import python_calls

    window.max_area_box.setValue(0.002)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    window.canvas.fit()
    stepper = window.stepper

    def one_step():
        assert stepper.step() is not None
        QtCore.QCoreApplication.processEvents()

    medians = []
    for target in (200, 5000):
        stepper.advance(target - stepper.session.refiner.n_inserted)
        for _ in range(3):
            one_step()
        medians.append((window.session.mesh.n_triangles,
                        np.median([python_calls(one_step)[1] for _ in range(9)])))
    (small, at_small), (large, at_large) = medians
    assert large > 15 * small
    assert at_large < 1.5 * at_small


def test_the_coarsening_step_and_its_back_redraw_the_whole_mesh(qtbot, window):
    """Circles without an area limit: the last step removes 20 vertices, moving vertices and
    triangles all over the mesh; the picture after it, and after Back over it, is the whole
    redraw's, and the last insertion is planned again after a second Back."""
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    for key in RASTER_LAYERS:
        window.layers_panel.checkboxes[key].setChecked(True)
    window.canvas.fit()
    stepper = window.stepper
    while True:
        peek = stepper.session.refiner.peek() if stepper.session.refiner else None
        if peek is not None and peek["phase"] == "coarsen":
            break
        assert stepper.step() is not None or stepper.session.refiner is not None
    before = window.session.mesh.n_vertices
    assert "coarsening" in window.message_label.text()
    assert stepper.step() is not None
    r = stepper.session.refiner
    assert r.removed > 0 and window.session.mesh.n_vertices == before - r.removed
    assert window.session.mesh_data.changed_from is None  # a whole redraw
    assert_same_as_full_redraw(window)
    assert window.stats_panel.case_counts["removed"] == r.removed
    assert stepper.back()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    assert window.session.mesh.n_vertices == before and r.removed == 0
    assert_same_as_full_redraw(window)
    assert stepper.back()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    assert stepper.session.refiner.peek()["phase"] != "coarsen"
    assert_same_as_full_redraw(window)
