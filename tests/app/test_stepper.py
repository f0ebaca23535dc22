"""Stepping through the real refinement (meshcore.refine.Refiner) with the toolbar's buttons:
assertions on the refiner and on the arrays the layers hold."""

import time

import numpy as np
import pytest
from conftest import draw
from PySide6 import QtCore

from app.stepper import UNAVAILABLE, Stepper, describe
from meshcore import mesh_geometry, quality
from meshcore.cdt import build_cdt

LEFT = QtCore.Qt.MouseButton.LeftButton


def press(qtbot, window, action):
    """A real click on the toolbar button of an action."""
    button = window.meshing_toolbar.widgetForAction(action)
    assert button is not None and button.isEnabled(), action.text()
    qtbot.mouseClick(button, LEFT)


def arrays(mesh):
    return mesh.points.copy(), mesh.triangles.copy()


def assert_same_mesh(mesh, points, triangles):
    assert np.array_equal(mesh.points, points)
    assert np.array_equal(mesh.triangles, triangles)


def assert_layers_show(window, peek):
    """The canvas shows the refiner's mesh and, from peek(), the next step."""
    mesh = window.stepper.session.refiner.mesh
    data = window.layers.layers
    assert data["mesh"].data["n_triangles"] == mesh.n_triangles
    assert len(window.session.mesh_data.points) == mesh.n_vertices
    step = data["step"].data
    if peek is None:
        assert step == {}
        return
    if peek["phase"] == "coarsen":
        # No target, Lepp nor point: the status line says what it does.
        assert step["lepp"] == [] and step["point"] is None and len(step["terminal_xy"]) == 0
        assert len(window.layers.step_point_item.getData()[0]) == 0
        assert window.layers.step_target_item.path().elementCount() == 0
        return
    assert step["lepp"] == list(peek["lepp"])
    assert step["target"] == peek["target"]
    np.testing.assert_array_equal(step["lepp_corners"],
                                  mesh.points[mesh.triangles[peek["lepp"]]])
    np.testing.assert_array_equal(step["terminal_xy"],
                                  mesh.points[list(peek["terminal_edge"])])
    x, y = window.layers.step_point_item.getData()
    assert (float(x[0]), float(y[0])) == tuple(peek["point"])
    # The Lepp path's item holds one closed triangle (4 points) per Lepp triangle.
    assert window.layers.step_lepp_item.path().elementCount() == 4 * len(peek["lepp"])
    assert window.layers.step_target_item.path().elementCount() == 4


def assert_highlights(window):
    """Highlights and statistics follow the current mesh."""
    mesh = window.stepper.session.refiner.mesh
    layers = window.layers.layers
    angles = quality.triangle_angles(mesh.points, mesh.triangles)
    small = np.flatnonzero(angles.min(axis=1) < window.stepper.session.min_angle)
    np.testing.assert_array_equal(layers["small-angles"].data["triangles"], small)
    obtuse = quality.boundary_obtuse_mask(mesh)
    shown = np.zeros(mesh.n_triangles, bool)
    shown[layers["boundary-obtuse"].data["triangles"]] = True
    shown[layers["interface-obtuse"].data["triangles"]] = True
    np.testing.assert_array_equal(shown, obtuse)
    assert window.stats_panel.histogram_data["min"].sum() == mesh.n_triangles
    panel = window.stats_panel
    # The current mesh is the Lepp column during the Lepp stage, the final one after it.
    current = 1 if window.stepper.session.lepp_row is None else 2
    assert panel.value(current, "triangles").split()[0] == str(mesh.n_triangles)
    # The insertions (the steps but the coarsening's).
    assert panel.case_counts["total"] == sum(window.stepper.session.refiner.inserted().values())


@pytest.fixture
def spiral(window):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("spiral")
    return window


def test_actions_disabled_without_refiner(qtbot):
    stepper = Stepper(refiner_factory=None)
    stepper.session.factory = None
    stepper.update_enabled()
    assert not any(a.isEnabled() for a in stepper.actions)
    assert all(a.toolTip() == UNAVAILABLE for a in stepper.actions)


def test_describe():
    assert "finished" in describe(None)
    text = describe({"step": 3, "phase": "lepp", "reason": "triangle 4 has an angle below 30",
                     "point": (1, 2)})
    assert text == "Next step 3 (Lepp-Delaunay): triangle 4 has an angle below 30, at (1, 2)"


def test_example_opens_ready_to_step(qtbot, spiral):
    stepper = spiral.stepper
    r = stepper.session.refiner
    assert r is not None and r.n_inserted == 0
    cdt = build_cdt(spiral.document.state.to_geometry())
    assert_same_mesh(r.mesh, cdt.points, cdt.triangles)
    peek = r.peek()
    assert peek is not None and peek["step"] == 1
    assert_layers_show(spiral, peek)
    assert peek["reason"] in spiral.message_label.text()
    assert spiral.stats_panel.value(0, "triangles") == str(cdt.n_triangles)


def test_step_then_back_is_exact(qtbot, spiral):
    stepper = spiral.stepper
    r = stepper.session.refiner
    for _ in range(3):
        press(qtbot, spiral, stepper.step_action)
    before = arrays(r.mesh)
    drawn_before = spiral.layers.layers["mesh"].data["edges"].copy()
    plan = r.peek()
    assert_layers_show(spiral, plan)
    press(qtbot, spiral, stepper.step_action)
    assert r.n_inserted == 4
    # The point inserted is the one the plan showed, and the view moved on to the next plan.
    assert tuple(r.mesh.points[plan["vertex"]]) == tuple(plan["point"])
    assert len(r.mesh.points) == len(before[0]) + 1
    assert_layers_show(spiral, r.peek())
    assert_highlights(spiral)
    assert "Next step 5" in spiral.message_label.text()
    press(qtbot, spiral, stepper.back_action)
    assert r.n_inserted == 3
    assert_same_mesh(r.mesh, *before)
    np.testing.assert_array_equal(spiral.layers.layers["mesh"].data["edges"], drawn_before)
    assert r.peek() == plan
    assert_layers_show(spiral, plan)
    assert_highlights(spiral)


def test_keyboard_steps_and_back(qtbot, spiral):
    r = spiral.stepper.session.refiner
    spiral.activateWindow()
    qtbot.waitUntil(spiral.isActiveWindow, timeout=5000)
    qtbot.keyClick(spiral.canvas, QtCore.Qt.Key.Key_F10)
    qtbot.keyClick(spiral.canvas, QtCore.Qt.Key.Key_F10)
    assert r.n_inserted == 2
    qtbot.keyClick(spiral.canvas, QtCore.Qt.Key.Key_F10, QtCore.Qt.KeyboardModifier.ShiftModifier)
    assert r.n_inserted == 1


def test_play_and_pause(qtbot, spiral):
    stepper = spiral.stepper
    stepper.speed.setValue(120)
    press(qtbot, spiral, stepper.play_action)
    assert stepper.playing and stepper.play_action.text() == "Pause"
    qtbot.waitUntil(lambda: stepper.session.refiner.n_inserted >= 5, timeout=10000)
    press(qtbot, spiral, stepper.play_action)
    assert not stepper.playing and stepper.play_action.text() == "Play"
    n = stepper.session.refiner.n_inserted
    qtbot.wait(100)
    assert stepper.session.refiner.n_inserted == n
    assert_layers_show(spiral, stepper.session.refiner.peek())
    assert_highlights(spiral)


def test_play_stops_at_the_end(qtbot, window):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("strip")
    stepper = window.stepper
    stepper.speed.setValue(120)
    press(qtbot, window, stepper.play_action)
    qtbot.waitUntil(lambda: not stepper.playing, timeout=30000)
    assert stepper.session.refiner.peek() is None
    assert "finished" in window.message_label.text()


def run_and_wait(qtbot, window, action):
    stepper = window.stepper
    with qtbot.waitSignal(stepper.runFinished, timeout=60000):
        press(qtbot, window, action)
        assert stepper.busy and not stepper.step_action.isEnabled()
        assert window.progress.isVisible() and window.cancel_button.isVisible()
    assert not stepper.busy and not window.progress.isVisible()
    assert stepper.step_action.isEnabled()


def test_run_to_end_of_phase_then_to_end_then_back(qtbot, spiral):
    stepper = spiral.stepper
    batch = mesh_geometry(spiral.document.state.to_geometry(), min_angle=30)
    press(qtbot, spiral, stepper.step_action)
    run_and_wait(qtbot, spiral, stepper.phase_action)
    r = stepper.session.refiner
    peek = r.peek()
    # The Lepp stage is over: done, or the obtuse postprocess is next.
    assert peek is None or peek["phase"] != "lepp"
    assert r.mesh.n_vertices == batch.stages["lepp"]["vertices"]
    assert spiral.session.stage_rows["lepp"]["vertices"] == batch.stages["lepp"]["vertices"]
    assert_layers_show(spiral, peek)
    assert_highlights(spiral)
    if peek is not None:
        run_and_wait(qtbot, spiral, stepper.end_action)
    assert r.peek() is None
    assert r.inserted() == batch.inserted
    assert_same_mesh(r.mesh, batch.mesh.points, batch.mesh.triangles)
    assert_layers_show(spiral, None)
    assert_highlights(spiral)
    assert spiral.stats_panel.value(2, "vertices") == str(batch.mesh.n_vertices)
    assert spiral.stats_panel.value(2, "boundary_obtuse") == str(
        batch.stages["final"]["boundary_obtuse"])
    assert "finished" in spiral.message_label.text()
    # Back works after a run: one step before the end, with that step planned again: the
    # coarsening (which removes nothing here), then the last insertion.
    assert r.n_inserted == batch.steps == sum(batch.inserted.values()) + 1
    press(qtbot, spiral, stepper.back_action)
    peek = r.peek()
    assert r.n_inserted == batch.steps - 1 and peek["phase"] == "coarsen"
    assert_layers_show(spiral, peek)
    last = tuple(r.mesh.points[-1])
    press(qtbot, spiral, stepper.back_action)
    peek = r.peek()
    assert r.n_inserted == batch.steps - 2
    assert tuple(peek["point"]) == last
    assert_layers_show(spiral, peek)


def test_reset_goes_back_to_the_triangulation(qtbot, spiral):
    stepper = spiral.stepper
    first = stepper.session.refiner.peek()
    cdt = arrays(stepper.session.refiner.mesh)
    for _ in range(5):
        press(qtbot, spiral, stepper.step_action)
    press(qtbot, spiral, stepper.reset_action)
    r = stepper.session.refiner
    assert r.n_inserted == 0
    assert_same_mesh(r.mesh, *cdt)
    assert r.peek() == first
    assert_layers_show(spiral, first)
    assert spiral.stats_panel.case_counts["total"] == 0


def test_reset_uses_the_settings_shown(qtbot, spiral):
    stepper = spiral.stepper
    spiral.min_angle_box.setValue(20.0)
    press(qtbot, spiral, stepper.reset_action)
    assert stepper.session.refiner.min_angle == 20.0
    assert spiral.layers.layers["small-angles"].data["threshold"] == 20.0


def test_the_variant_box_chooses_the_paper_variant(qtbot, window):
    # On circles the two variants differ (centroids against midpoints): Mesh and Reset
    # both take the variant shown.
    from meshcore.refinement.state import Param

    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    index = window.variant_box.findData("paper")
    assert index >= 0
    window.variant_box.setCurrentIndex(index)
    assert window.mesh_settings()[2] == "paper"
    with qtbot.waitSignal(window.meshFinished, timeout=60000) as blocker:
        window.mesh_action.trigger()
    assert blocker.args == [True]
    paper = mesh_geometry(window.document.state.geometry_to_mesh(), variant="paper",
                          stats=False)
    assert window.stats_panel.value(2, "vertices") == str(paper.mesh.n_vertices)
    press(qtbot, window, window.stepper.reset_action)
    assert window.stepper.session.refiner.params[Param.PAPER] > 0
    ours = mesh_geometry(window.document.state.geometry_to_mesh(), stats=False)
    assert ours.mesh.n_vertices != paper.mesh.n_vertices


def test_mesh_then_back_replays_to_one_before_the_end(qtbot, spiral):
    stepper = spiral.stepper
    with qtbot.waitSignal(spiral.meshFinished, timeout=60000) as blocker:
        spiral.mesh_action.trigger()
    assert blocker.args == [True]
    final = spiral.session.mesh
    total = sum(spiral.session.inserted.values())
    assert stepper.session.pending_end and stepper.session.refiner is None
    assert [spiral.stats_panel.table.horizontalHeaderItem(c).text() for c in range(3)] == [
        "Delaunay", "Lepp-Delaunay", "Final"]
    assert spiral.stats_panel.value(2, "vertices") == str(final.n_vertices)
    assert spiral.stats_panel.case_counts["total"] == total > 0
    press(qtbot, spiral, stepper.step_action)  # nothing left to do
    assert "finished" in spiral.message_label.text()
    with qtbot.waitSignal(stepper.runFinished, timeout=60000):
        press(qtbot, spiral, stepper.back_action)
    r = stepper.session.refiner
    # One step before the end: the coarsening (it removes nothing on the spiral) is next.
    assert r.n_inserted == total
    peek = r.peek()
    assert peek["phase"] == "coarsen" and peek["point"] is None
    assert_layers_show(spiral, peek)
    press(qtbot, spiral, stepper.step_action)
    assert_same_mesh(r.mesh, final.points, final.triangles)


def test_step_without_a_session_starts_one(qtbot, window):
    window.min_angle_box.setValue(30.0)
    draw(qtbot, window, "outer", [(1, 1), (9, 1), (9, 2), (1, 2)])
    stepper = window.stepper
    assert stepper.session.refiner is None and stepper.step_action.isEnabled()
    press(qtbot, window, stepper.step_action)
    r = stepper.session.refiner
    assert r is not None and r.n_inserted == 0  # the first press shows the plan
    assert_layers_show(window, r.peek())
    press(qtbot, window, stepper.step_action)
    assert r.n_inserted == 1
    # Editing the geometry keeps the session and its mesh, marked out of date (issue 15, 6);
    # the plan of its next step is not drawn meanwhile.
    window.document.undo()
    assert stepper.session.refiner is r and window.session.mesh is not None
    assert window.outdated_mark.shown
    assert window.layers.layers["step"].data == {}


def test_long_run_in_the_worker_keeps_the_window_responsive_and_cancels(qtbot, window):
    window.min_angle_box.setValue(30.0)
    # The circles example at about 2.5e6 triangles: a run long enough (seconds) to be
    # cancelled midway, however fast the compiled loop gets.
    window.max_area_box.setValue(0.0002)
    assert window.files.open_example("circles")
    stepper = window.stepper
    ticks = []
    timer = QtCore.QTimer()
    timer.setInterval(10)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    press(qtbot, window, stepper.end_action)
    assert stepper.busy and window.cancel_button.isVisible()
    mid_run = []

    def gui_ran_mid_run():
        # Read in the GUI thread: it sees the worker's thread still running, points inserted
        # and its own timer ticking, only if it runs between the worker's chunks. (Cancelling
        # at the first points inserted raced the timer: the run could end before two ticks.)
        n_inserted = stepper.session.refiner.n_inserted
        if (n_inserted > 0 and len(ticks) >= 2 and stepper.job is not None
                and stepper.job.isRunning()):
            mid_run.append(n_inserted)
        return bool(mid_run) or not stepper.busy

    qtbot.waitUntil(gui_ran_mid_run, timeout=30000)
    with qtbot.waitSignal(stepper.runFinished, timeout=60000):
        qtbot.mouseClick(window.cancel_button, LEFT)
    timer.stop()
    r = stepper.session.refiner
    assert r.peek() is not None, "the run was cancelled before its end"
    r.mesh.validate()
    assert "Cancelled" in window.message_label.text()
    # The result (a new mesh of millions of triangles) is drawn off the GUI thread.
    qtbot.waitUntil(lambda: not window.meshing.preparer.is_pending(), timeout=60000)
    assert window.layers.layers["mesh"].data["n_triangles"] == r.mesh.n_triangles
    assert len(ticks) >= 2
    # The GUI thread kept running: it saw the worker between two chunks of the compiled loop,
    # points inserted and more to come. (Once: its longest pause under 2 s, which a loaded
    # machine broke, 2.8 s, in a fresh-clone `make test`: a time, not the behaviour.)
    assert mid_run, "the GUI thread did not run while the worker refined"


def test_run_steps_inserts_n_points_across_array_growth():
    # What Stepper.advance relies on: the core's run_steps takes exactly the steps asked for.
    from meshcore.examples import example_path
    from meshcore.io import read_geometry
    from meshcore.refine import Refiner

    cdt = build_cdt(read_geometry(example_path("circles")))
    refiner = Refiner(cdt, max_area=0.03)
    assert refiner.run_steps(5174) == 5174 == refiner.n_inserted
    one_by_one = Refiner(cdt, max_area=0.03)
    for _ in range(5174):
        one_by_one.step()
    assert_same_mesh(refiner.mesh, one_by_one.mesh.points, one_by_one.mesh.triangles)


def test_step_and_back_across_the_end_of_the_lepp_stage(qtbot, spiral):
    stepper = spiral.stepper
    run_and_wait(qtbot, spiral, stepper.phase_action)
    r = stepper.session.refiner
    if r.peek() is None:
        pytest.skip("the core has no stage after the Lepp stage")
    end_of_lepp = r.n_inserted
    at_end = arrays(r.mesh)
    press(qtbot, spiral, stepper.step_action)
    after = arrays(r.mesh)
    assert r.n_inserted == end_of_lepp + 1
    press(qtbot, spiral, stepper.back_action)
    assert r.n_inserted == end_of_lepp
    assert_same_mesh(r.mesh, *at_end)
    assert spiral.stepper.session.lepp_row is not None
    press(qtbot, spiral, stepper.back_action)
    assert r.n_inserted == end_of_lepp - 1
    assert r.peek()["phase"] == "lepp" and spiral.stepper.session.lepp_row is None
    press(qtbot, spiral, stepper.step_action)
    press(qtbot, spiral, stepper.step_action)
    assert r.n_inserted == end_of_lepp + 1
    assert_same_mesh(r.mesh, *after)
    assert_layers_show(spiral, r.peek())
    assert_highlights(spiral)
