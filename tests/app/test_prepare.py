"""A new mesh's layers are prepared off the GUI thread (app.prepare, issue 15): the picture is
the one a synchronous draw makes, pixel for pixel; the per-triangle work runs in the worker
threads, not the GUI thread (counted by thread, not timed); a newer mesh discards a pending
preparation, a step shows its picture first and carries its statistics over; the
statistics say "computing..." until the angles are in; and the Examples menu waits for the
compiled kernels instead of freezing on them."""

import threading

import numpy as np
import pytest
from PySide6 import QtCore

from app import raster
from app.model.mesh_data import MeshChange, MeshData
from app.panels.statistics import COMPUTING, histogram_counts
from meshcore import quality, voronoi
from meshcore.cdt import build_cdt
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.mesh import Mesh
from meshcore.refine import Refiner

RASTER_LAYERS = ("fill-region", "fill-quality", "small-angles", "mesh")
KERNELS = ("draw_edges", "draw_edges_of", "fill_triangles", "triangle_flags",
           "triangle_extremes", "triangle_angles", "marked_rows", "triangles_touching")


def refined(name="circles", max_area=0.01):
    refiner = Refiner(build_cdt(read_geometry(example_path(name))), min_angle=20.0,
                      max_area=max_area)
    refiner.run_to_end()
    return refiner.mesh.copy()


def grid_mesh(n=12):
    """Right isosceles triangles: every angle exactly 45 or 90 degrees, the case where a sure
    test of the threshold must hand over to the angle itself."""
    xs = np.linspace(0.0, 1.0, n + 1)
    points = np.array([(x, y) for y in xs for x in xs])
    tri = []
    for j in range(n):
        for i in range(n):
            a, b = j * (n + 1) + i, j * (n + 1) + i + 1
            c, d = a + n + 1, b + n + 1
            tri += [(a, b, d), (a, d, c)]
    tri = np.array(tri)
    rim = [(k, k + 1) for k in range(n)]
    rim += [(k * (n + 1) + n, (k + 1) * (n + 1) + n) for k in range(n)]
    rim += [((n + 1) * n + k + 1, (n + 1) * n + k) for k in range(n)]
    rim += [((k + 1) * (n + 1), k * (n + 1)) for k in range(n)]
    segments = np.array(rim)
    return Mesh.from_arrays(points, tri, np.ones(len(tri), np.int32), segments,
                            np.ones(len(segments), np.int32))


def show_whole(window, mesh):
    x0, y0, x1, y1 = MeshData(mesh).bounds
    window.canvas.fit((x0, y0, x1, y1))
    QtCore.QCoreApplication.processEvents()


def wait_prepared(qtbot, window):
    qtbot.waitUntil(lambda: not window.meshing.preparer.is_pending(), timeout=60000)


def repaint(window):
    QtCore.QCoreApplication.processEvents()
    window.canvas.viewport().repaint()


def layer_images(window):
    layers = window.layers
    items = {"fill-region": layers.region_item_raster, "fill-quality": layers.quality_item,
             "small-angles": layers.small_item, "mesh": layers.mesh_item}
    return {key: item.image().copy() for key, item in items.items()}


def canvas_pixels(window):
    image = window.canvas.viewport().grab().toImage()
    return np.array(image.constBits()).reshape(image.height(), image.bytesPerLine())


@pytest.fixture
def off_thread(window):
    window.meshing.off_thread_triangles = 0  # every new mesh is prepared in the worker threads
    for key in RASTER_LAYERS:
        window.layers_panel.checkboxes[key].setChecked(True)
    window.canvas.fit((-0.1, -0.1, 1.1, 1.1))
    return window


# -- the arrays made without the angles equal those made from them ---------------------------
@pytest.mark.parametrize("threshold", [45.0, 30.0, 60.0, 90.0, 20.0])
def test_flags_without_angles_equal_the_masks_from_the_angles(threshold):
    for mesh in (grid_mesh(), refined("circles", 0.05), refined("spiral", 0.05)):
        flags = MeshData(mesh, threshold)
        angles = MeshData(mesh, threshold)
        _ = angles.min_angles
        np.testing.assert_array_equal(flags.small_angle_mask, angles.small_angle_mask)
        np.testing.assert_array_equal(flags._obtuse_opposite, angles._obtuse_opposite)
        np.testing.assert_array_equal(flags.boundary_obtuse_mask, angles.boundary_obtuse_mask)
        assert "min_angles" not in flags.__dict__  # no angle was needed for the flags
    grid = MeshData(grid_mesh(), 45.0)
    if threshold == 45.0:
        # Every smallest angle of the grid is 45 degrees up to rounding, which puts some
        # just below the threshold and some not: the flags agree with the angles on each.
        assert np.all(np.abs(grid.min_angles - 45.0) < 1e-9)
        assert 0 < np.count_nonzero(MeshData(grid_mesh(), 45.0).small_angle_mask) < (
            grid.n_triangles)


@pytest.mark.parametrize("name", ["circles", "spiral"])
def test_constrained_edges_centres_and_region_ids_equal_the_cores(name):
    mesh = refined(name, 0.02)
    data = MeshData(mesh)
    edges, markers, kinds = voronoi.constrained_edges_of(data.points, data.triangles,
                                                         data.neighbors, data.edge_markers)
    got_edges, got_kinds = data.constrained
    np.testing.assert_array_equal(got_edges, edges)
    np.testing.assert_array_equal(got_kinds, kinds)
    assert got_edges.dtype == edges.dtype and got_kinds.dtype == kinds.dtype
    assert set(kinds.tolist()) >= {voronoi.OUTER_BOUNDARY}
    core = voronoi.boundary_centres_of(data.points, data.triangles, data.regions,
                                       data.edge_markers)
    for field in ("triangles", "centres", "inside_triangle_mask", "inside_region_mask",
                  "classes"):
        np.testing.assert_array_equal(getattr(data.boundary_centres, field),
                                      getattr(core, field))
    np.testing.assert_array_equal(data.region_ids, np.unique(data.regions))
    assert data.region_ids.dtype == data.regions.dtype


def test_steps_from_a_snapshot_with_flags_only_patch_them_exactly():
    refiner = Refiner(build_cdt(read_geometry(example_path("circles"))), max_area=0.05)
    refiner.run_steps(10)
    data = MeshData(refiner.mesh.copy())
    _ = data.small_angle_mask, data.boundary_obtuse_mask, data.constrained
    data.key = refiner.n_inserted
    for _ in range(40):
        event = refiner.step()
        data = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
            refiner.n_inserted - 1, refiner.n_inserted, np.asarray(event["new_triangles"])))
        assert data.changed_from is not None
    fresh = MeshData(refiner.mesh.copy())
    _ = fresh.min_angles
    for name in ("small_angle_mask", "_obtuse_opposite", "boundary_obtuse_mask"):
        np.testing.assert_array_equal(getattr(data, name), getattr(fresh, name), err_msg=name)
    np.testing.assert_array_equal(data.constrained[0], fresh.constrained[0])


# -- off the GUI thread ------------------------------------------------------------------------
def test_prepared_picture_is_the_synchronous_one(qtbot, off_thread):
    window = off_thread
    mesh = refined()
    show_whole(window, mesh)
    window.meshing.set_mesh(mesh)
    assert window.meshing.preparer.is_pending(window.session.mesh_data)
    assert window.layers.mesh_data is None  # the mesh before is not shown meanwhile
    wait_prepared(qtbot, window)
    frames = {key: item.frames for key, item in (
        ("mesh", window.layers.mesh_item), ("small-angles", window.layers.small_item))}
    repaint(window)
    assert window.layers.mesh_data is window.session.mesh_data
    # The paint showed the pictures made in the workers; it drew none itself.
    for key, item in (("mesh", window.layers.mesh_item),
                      ("small-angles", window.layers.small_item),
                      ("fill-region", window.layers.region_item_raster),
                      ("fill-quality", window.layers.quality_item)):
        assert item.prepared_frames >= 1, key
    assert window.layers.mesh_item.frames == frames["mesh"]
    prepared, prepared_canvas = layer_images(window), canvas_pixels(window)
    drawn = window.layers.mesh_item.drawn
    window.meshing.off_thread_triangles = float("inf")
    window.meshing.set_mesh(mesh)
    assert not window.meshing.preparer.is_pending()
    repaint(window)
    synchronous = layer_images(window)
    for key in RASTER_LAYERS:
        assert prepared[key].any(), key
        np.testing.assert_array_equal(prepared[key], synchronous[key], err_msg=key)
    np.testing.assert_array_equal(prepared_canvas, canvas_pixels(window))
    assert drawn == window.layers.mesh_item.drawn == len(window.session.mesh_data.edges)


def test_per_triangle_work_runs_in_the_workers(qtbot, off_thread, monkeypatch):
    """Every pass over the triangles (the rasteriser, the flags, the angles) of a new mesh
    runs in a worker thread: the GUI thread's turn costs it the copy of the arrays only."""
    window = off_thread
    mesh = refined()
    calls = []
    for name in KERNELS:
        kernel = getattr(raster, name)

        def counted(*args, _kernel=kernel, _name=name):
            calls.append((_name, threading.current_thread() is threading.main_thread()))
            return _kernel(*args)

        monkeypatch.setattr(raster, name, counted)
    window.meshing.set_mesh(mesh)
    wait_prepared(qtbot, window)
    repaint(window)
    in_gui = [name for name, main in calls if main]
    in_workers = {name for name, main in calls if not main}
    assert in_gui == []
    assert {"draw_edges", "fill_triangles", "triangle_flags", "triangle_extremes"} <= in_workers
    assert window.meshing.preparer.pending is None and window.meshing.preparer.delivered == 1


def test_statistics_start_after_the_canvas_painted_the_new_mesh(qtbot, off_thread,
                                                                monkeypatch):
    """The angles (the statistics' pass over the triangles) are computed once the canvas has
    painted the new mesh, not beside that paint: counted by the paints before the pass."""
    window = off_thread
    # (The quality fill needs the smallest angles themselves: it is drawn from them.)
    window.layers_panel.checkboxes["fill-quality"].setChecked(False)
    mesh = refined()
    paints, at_angles = [], []

    class PaintCounter(QtCore.QObject):
        def eventFilter(self, obj, event):  # noqa: N802 - Qt's name
            if event.type() == QtCore.QEvent.Type.Paint and window.layers.mesh_data is (
                    window.session.mesh_data) and window.layers.mesh_data is not None:
                paints.append(event.type())
            return False

    counter = PaintCounter()
    window.canvas.viewport().installEventFilter(counter)
    kernel = raster.triangle_extremes

    def counted(*args):
        if len(args[1]) == mesh.n_triangles:  # (not the app's warm-up of the kernels)
            at_angles.append(len(paints))
        return kernel(*args)

    monkeypatch.setattr(raster, "triangle_extremes", counted)
    install = window.layers.install_prepared
    at_install = []

    def installed(*args):
        at_install.append(list(at_angles))
        return install(*args)

    monkeypatch.setattr(window.layers, "install_prepared", installed)
    window.meshing.set_mesh(mesh)
    wait_prepared(qtbot, window)
    window.canvas.viewport().removeEventFilter(counter)
    assert at_install == [[]]  # when the picture was installed, the angles had not started
    assert len(at_angles) == 1 and at_angles[0] >= 1  # they did after its paint
    assert not window.stats_panel.computing


def test_statistics_of_a_hidden_canvas_do_not_wait_for_a_paint(qtbot, off_thread):
    """A canvas that is not shown never paints: the statistics start at once."""
    window = off_thread
    window.hide()
    window.meshing.set_mesh(refined())
    wait_prepared(qtbot, window)
    assert not window.stats_panel.computing
    assert window.session.stage_rows["final"]["min_angle"] is not None


def test_a_newer_mesh_discards_the_pending_preparation(qtbot, off_thread):
    window = off_thread
    first, second = refined("circles", 0.01), refined("spiral", 0.02)
    window.meshing.set_mesh(first)
    pending = window.meshing.preparer.pending
    window.meshing.set_mesh(second)
    assert pending.cancelled and window.meshing.preparer.discarded == 1
    wait_prepared(qtbot, window)
    repaint(window)
    # Only the newer one was delivered: the canvas and the statistics show it.
    assert window.meshing.preparer.delivered == 1
    assert window.layers.mesh_data is window.session.mesh_data
    assert window.session.mesh_data.n_triangles == second.n_triangles
    assert window.stats_panel.value(0, "triangles") == str(second.n_triangles)
    # Clearing (a new document) discards one as well: nothing is drawn afterwards.
    window.meshing.set_mesh(first)
    window.files.new_document()
    wait_prepared(qtbot, window)
    qtbot.wait(50)
    repaint(window)
    assert window.meshing.preparer.discarded == 2 and window.meshing.preparer.delivered == 1
    assert window.layers.mesh_data is None and window.session.mesh_data is None


def test_statistics_say_computing_until_the_angles_are_in(qtbot, off_thread):
    window = off_thread
    mesh = refined()
    window.meshing.set_mesh(mesh)
    panel = window.stats_panel
    assert panel.value(0, "min_angle") == COMPUTING and panel.computing
    assert panel.value(0, "triangles") == str(mesh.n_triangles)
    wait_prepared(qtbot, window)
    row = quality.stage_row(mesh, 30.0)
    assert window.session.stage_rows["final"] == row
    assert panel.value(0, "min_angle").startswith(f"{row['min_angle']:.2f}")
    assert not panel.computing and panel.histogram_data["min"].sum() == mesh.n_triangles


def current_row(window):
    """The statistics column of the mesh being stepped (the Lepp stage's, or the final one
    in the postprocess)."""
    rows = window.session.stage_rows
    return rows["final"] if window.stepper.session.lepp_row is not None else rows["lepp"]


def assert_statistics_of_the_mesh(window):
    mesh = window.session.mesh
    fresh = MeshData(mesh.copy(), 30.0)
    data = window.session.mesh_data
    np.testing.assert_array_equal(data.min_angles, fresh.min_angles)
    np.testing.assert_array_equal(data.max_angles, fresh.max_angles)
    np.testing.assert_array_equal(data.left_alone_mask(30.0), fresh.left_alone_mask(30.0))
    assert current_row(window) == quality.stage_row(mesh, 30.0)
    shown = window.stats_panel.histogram_data
    h_min, h_max = histogram_counts(fresh.min_angles, fresh.max_angles)
    np.testing.assert_array_equal(shown["min"], h_min)
    np.testing.assert_array_equal(shown["max"], h_max)
    assert not window.stats_panel.computing


def assert_same_as_full_redraw(window):
    repaint(window)
    shown = layer_images(window)
    window.layers.set_mesh(MeshData(window.session.mesh.copy(), 30.0), window.document.state)
    repaint(window)
    again = layer_images(window)
    for key in RASTER_LAYERS:
        assert shown[key].any(), key
        np.testing.assert_array_equal(shown[key], again[key], err_msg=key)


@pytest.fixture
def held_statistics(monkeypatch):
    """The statistics' copy of a snapshot is made, then the pass over it waits until
    ``release`` is set (so that steps come between the copy and the results)."""
    copied, release = threading.Event(), threading.Event()
    original = MeshData.statistics_copy

    def held(self):
        copy = original(self)
        copied.set()
        release.wait(60)
        return copy

    monkeypatch.setattr(MeshData, "statistics_copy", held)
    yield copied, release
    release.set()


def test_a_step_carries_the_statistics_being_computed_over(qtbot, off_thread,
                                                           held_statistics):
    """Step and Back derive the next snapshot from the one being prepared (in place): its
    picture is shown first, its statistics are not waited for (a quarter of a second at 1e6
    triangles) but carried over; the triangles changed after their copy was made are
    computed when they come in. The numbers, the histogram and the picture are then those
    of the mesh itself."""
    copied, release = held_statistics
    window = off_thread
    window.max_area_box.setValue(0.01)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    release.set()
    wait_prepared(qtbot, window)
    release.clear()
    copied.clear()
    stepper = window.stepper
    preparer = window.meshing.preparer
    stepper.advance(300)  # a wholesale change: prepared off the thread again
    qtbot.waitUntil(lambda: "display" in preparer.pending.delivered, timeout=60000)
    repaint(window)  # the statistics start after the paint
    assert copied.wait(60)
    carried, early = preparer.carried, preparer.finished_early
    for _ in range(4):
        assert stepper.step() is not None
    assert stepper.back() and stepper.back()
    assert not window.stepper.busy
    assert preparer.carried == carried + 6 and preparer.finished_early == early
    data = window.session.mesh_data
    assert data.changed_from is not None  # patched, not rebuilt
    assert preparer.is_pending(data) and not data.angles_known
    assert window.stats_panel.computing and current_row(window).get("computing")
    release.set()
    wait_prepared(qtbot, window)
    assert_statistics_of_the_mesh(window)
    assert_same_as_full_redraw(window)


def test_a_step_before_the_statistics_started_gives_them_the_new_snapshot(qtbot, off_thread):
    """Steps before the statistics' pass began: it copies the snapshot shown then."""
    window = off_thread
    window.max_area_box.setValue(0.01)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    wait_prepared(qtbot, window)
    stepper = window.stepper
    preparer = window.meshing.preparer
    stepper.advance(300)
    # No paint yet: the statistics wait for one (Preparer.after_paint).
    assert stepper.step() is not None and stepper.back()
    assert preparer.is_pending(window.session.mesh_data)
    assert preparer.pending.source is None
    wait_prepared(qtbot, window)
    assert_statistics_of_the_mesh(window)
    assert_same_as_full_redraw(window)


def test_statistics_adopted_from_a_copy_torn_by_the_steps_are_the_meshs():
    """The worst a step can do to a copy being made: patch every changed slot before it is
    copied (a triangle naming a vertex the copy has not). The adopted arrays and the row
    are still the mesh's, array for array."""
    refiner = Refiner(build_cdt(read_geometry(example_path("circles"))), max_area=0.01)
    refiner.run_steps(200)
    data = MeshData(refiner.mesh.copy(), 30.0)
    data.compute("small_angle_mask", "_obtuse_opposite", "boundary_obtuse_mask",
                 "interface_obtuse_mask")
    data.key = 0
    source = data
    changed = []
    for i in range(5):
        event = refiner.step()
        data = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
            i, i + 1, np.asarray(event["new_triangles"])))
        assert data.changed_from is not None
        changed.append(data.changed_from[1])
    copy = source.statistics_copy()  # of arrays patched five times since
    assert len(copy.triangles) == source.n_triangles
    assert copy.triangles.max() < len(copy.points)
    copy.compute("_extremes", "min_angles", "max_angles")
    copy.stage_row(30.0)
    data.adopt_statistics(copy, np.concatenate(changed))
    fresh = MeshData(refiner.mesh.copy(), 30.0)
    np.testing.assert_array_equal(data.min_angles, fresh.min_angles)
    np.testing.assert_array_equal(data.max_angles, fresh.max_angles)
    assert data.stage_row(30.0) == quality.stage_row(refiner.mesh, 30.0)


def test_a_new_session_while_one_is_prepared_discards_it(qtbot, off_thread):
    window = off_thread
    window.max_area_box.setValue(0.01)
    assert window.files.open_example("circles")
    window.stepper.advance(200)
    assert window.meshing.preparer.is_pending(window.session.mesh_data)
    assert window.files.open_example("spiral")
    wait_prepared(qtbot, window)
    repaint(window)
    assert window.meshing.preparer.discarded >= 1
    assert window.layers.mesh_data is window.session.mesh_data
    assert window.session.mesh_data.n_triangles == window.stepper.session.refiner.mesh.n_triangles


# -- the first example of a fresh process -------------------------------------------------------
def test_examples_menu_waits_for_the_kernels(window, monkeypatch):
    from app import warmup

    waiting = []
    monkeypatch.setattr(warmup, "done", lambda: False)
    monkeypatch.setattr(warmup, "when_ready", waiting.append)
    action = next(a for a in window.examples_menu.actions() if a.text() == "circles")
    action.trigger()
    assert window.document.state.is_empty and window.stepper.session.refiner is None
    assert "as soon as the compiled kernels are loaded" in window.message_label.toolTip()
    waiting.pop()()
    assert not window.document.state.is_empty and window.stepper.session.refiner is not None
    # An edit made meanwhile is not overwritten: the wish is dropped.
    window.files.new_document()
    action = next(a for a in window.examples_menu.actions() if a.text() == "spiral")
    action.trigger()
    window.editing.add_polyline(0, [(0, 0), (1, 0), (1, 1)], closed=True)
    waiting.pop()()
    assert window.document.state.n_vertices == 3


def test_file_open_and_recent_files_wait_for_the_kernels(window, dialogs, monkeypatch):
    """File > Open and a recent file, picked while the kernels load, open once they are in:
    reading a drawing calls kernels, which would wait for the switch in the GUI thread."""
    from pathlib import Path

    from app import warmup

    waiting = []
    monkeypatch.setattr(warmup, "done", lambda: False)
    monkeypatch.setattr(warmup, "when_ready", waiting.append)
    drawing = Path(__file__).resolve().parents[2] / "resources" / "examples" / "mosfet.dxf"
    dialogs.open_answer = str(drawing)
    window.files.open_dialog()
    assert window.document.state.is_empty
    assert "Opening mosfet.dxf as soon as" in window.message_label.toolTip()
    waiting.pop()()
    assert window.document.path.name == "mosfet.dxf" and not window.document.state.is_empty
    # The recent files: the unsaved-changes question at once, the opening once loaded.
    window.files.new_document()
    window.editing.add_polyline(0, [(0, 0), (1, 0), (1, 1)], closed=True)
    recent = next(a for a in window.recent_menu.actions() if a.text().endswith("mosfet.dxf"))
    dialogs.asked.clear()
    recent.trigger()
    assert dialogs.asked == ["save-changes"] and window.document.state.n_vertices == 3
    waiting.pop()()
    assert window.document.path.name == "mosfet.dxf"


def test_sparse_layers_prepared_equal_the_synchronous_ones(qtbot, off_thread):
    """The layers drawn from arrays made in the workers (constrained edges, boundary
    centres, Voronoi edges, circumcentres, every control volume) hold what a draw in the
    GUI thread makes."""
    window = off_thread
    for key in ("voronoi", "all-centres", "cv-all"):
        window.layers_panel.checkboxes[key].setChecked(True)
    mesh = refined("circles", 0.05)
    window.meshing.set_mesh(mesh)
    wait_prepared(qtbot, window)
    keys = ("constrained", "boundary-centres", "voronoi", "all-centres", "cv-all",
            "boundary-obtuse", "interface-obtuse", "small-angles")
    prepared = {key: dict(window.layers.layers[key].data) for key in keys}
    window.meshing.off_thread_triangles = float("inf")
    window.meshing.set_mesh(mesh)
    for key in keys:
        now = window.layers.layers[key].data
        assert set(now) == set(prepared[key]) and now, key
        for name, value in prepared[key].items():
            np.testing.assert_array_equal(np.asarray(value), np.asarray(now[name]),
                                          err_msg=f"{key}: {name}")


# -- zoom and pan: the picture moved at once, the new one drawn in a worker -----------------
def raster_items(window):
    layers = window.layers
    return {"fill-region": layers.region_item_raster, "fill-quality": layers.quality_item,
            "small-angles": layers.small_item, "mesh": layers.mesh_item}


@pytest.fixture
def view_in_worker(off_thread):
    for item in raster_items(off_thread).values():
        item.view_in_worker_triangles = 0  # every mesh (the app: from 2e5 triangles on)
    return off_thread


def synchronous_images(window):
    """Each raster layer's picture drawn whole, here, at the view the canvas shows."""
    out = {}
    for key, item in raster_items(window).items():
        view = item.view_key()
        _, image, _ = raster_whole(item.render, view)
        out[key] = image
    return out


def raster_whole(render, view):
    from app.layers import _render_whole

    return _render_whole(render, view)


def test_zoom_shows_the_picture_moved_then_the_new_one_drawn_in_a_worker(
        qtbot, view_in_worker, monkeypatch):
    window = view_in_worker
    mesh = refined()
    show_whole(window, mesh)
    window.meshing.set_mesh(mesh)
    wait_prepared(qtbot, window)
    repaint(window)
    items = raster_items(window)
    frames = {key: item.frames for key, item in items.items()}
    in_gui = []
    kernels = {name: getattr(raster, name) for name in ("draw_edges", "fill_triangles")}
    for name, kernel in kernels.items():
        def counted(*args, _kernel=kernel, _name=name):
            if threading.current_thread() is threading.main_thread():
                in_gui.append(_name)
            return _kernel(*args)

        monkeypatch.setattr(raster, name, counted)
    window.canvas.view_box.scaleBy((0.5, 0.5))
    repaint(window)
    # The paint after the zoom drew nothing: it showed the pictures moved and scaled.
    assert in_gui == []
    for key, item in items.items():
        assert item.moved_frames >= 1 and item.frames == frames[key], key
    qtbot.waitUntil(lambda: all(item.view_frames >= 1 and item._view_future is None
                                for item in items.values()), timeout=60000)
    repaint(window)
    assert in_gui == []
    shown = layer_images(window)
    for key, image in synchronous_images(window).items():
        assert image.any(), key
        np.testing.assert_array_equal(shown[key], image, err_msg=key)


def test_a_step_during_a_zoom_waits_for_the_worker_and_redraws_exactly(qtbot,
                                                                       view_in_worker):
    window = view_in_worker
    window.max_area_box.setValue(0.01)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    window.stepper.advance(200)
    wait_prepared(qtbot, window)
    repaint(window)
    window.canvas.view_box.scaleBy((0.7, 0.7))
    repaint(window)
    items = raster_items(window)
    assert any(item._view_future is not None for item in items.values())
    assert window.stepper.step() is not None  # settles the workers first (patched in place)
    assert all(item._view_future is None for item in items.values())
    assert window.session.mesh_data.changed_from is not None
    repaint(window)
    qtbot.wait(50)
    repaint(window)
    shown = layer_images(window)
    for key, image in synchronous_images(window).items():
        np.testing.assert_array_equal(shown[key], image, err_msg=key)


def test_a_screenshot_after_a_zoom_is_drawn_exactly(qtbot, view_in_worker, tmp_path):
    """A screenshot of the window right after a zoom shows the pictures drawn at the new
    view, not the old ones moved; an image export draws them exactly as well."""
    window = view_in_worker
    mesh = refined()
    show_whole(window, mesh)
    window.meshing.set_mesh(mesh)
    wait_prepared(qtbot, window)
    window.resize(900, 700)
    repaint(window)
    window.canvas.view_box.scaleBy((0.6, 0.6))
    repaint(window)
    items = raster_items(window)
    moved = {key: item.moved_frames for key, item in items.items()}
    assert all(n >= 1 for n in moved.values())
    window.exporting.save_screenshot(tmp_path / "shot.png", (900, 700))
    assert {key: item.moved_frames for key, item in items.items()} == moved
    shown = layer_images(window)
    for key, image in synchronous_images(window).items():
        np.testing.assert_array_equal(shown[key], image, err_msg=key)
