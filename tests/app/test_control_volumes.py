"""The control-volume overlay: every box ("cv-all") and the box under the cursor ("cv-cursor").

The boxes come from meshcore.control_volumes; these tests check what the layers draw against
the mesh itself (midpoints, circumcentres, angles computed here) and the readout against the
core's volumes, through real mouse moves on the canvas.
"""

import numpy as np
import pyqtgraph as pg
import pytest
from conftest import SQUARE, draw
from PySide6 import QtCore, QtGui

from app.model import geometry as doc_ops
from meshcore import quality, voronoi
from meshcore.control_volumes import control_volumes
from meshcore.voronoi import INTERFACE, OUTER_BOUNDARY

LEFT = QtCore.Qt.MouseButton.LeftButton


def hover(qtbot, window, x, y):
    """A real mouse move over the canvas to data point (x, y). pyqtgraph's scene drops moves
    closer together than its rate limit allows, so this one waits that long first; and a
    move to where the pointer already is (an earlier test left it there) is no move."""
    canvas = window.canvas
    rate = pg.getConfigOption("mouseRateLimit")
    pause = int(1000 / rate) + 5 if rate > 0 else 0
    target = canvas.data_to_viewport(x, y)
    if QtGui.QCursor.pos() == canvas.viewport().mapToGlobal(target):
        qtbot.mouseMove(canvas.viewport(), target + QtCore.QPoint(3, 3))
    qtbot.wait(pause)
    reported = []
    canvas.mouseMoved.connect(lambda *xy: reported.append(xy))
    qtbot.mouseMove(canvas.viewport(), target)
    pixel = canvas.pixel_size()
    assert reported and np.hypot(reported[-1][0] - x, reported[-1][1] - y) < 2 * pixel


def switch(qtbot, window, key, on=True):
    """Click the layer's checkbox in the layers panel (when it is not already as wanted)."""
    box = window.layers_panel.checkboxes[key]
    if box.isChecked() != on:
        qtbot.mouseClick(box, LEFT, pos=QtCore.QPoint(8, box.height() // 2))
    assert box.isChecked() == on
    assert window.layers.layers[key].visible == on


def two_materials(window, min_angle=0.0):
    """A rectangle split by an interface into two materials, meshed (the triangulation at 0
    degrees: obtuse triangles left in; refined at 30)."""
    doc = window.document
    doc.push("Draw outer boundary", doc_ops.add_polyline(
        doc.state, [(1, 1), (9, 1), (9, 5), (9, 9), (1, 9), (1, 5)], OUTER_BOUNDARY, True))
    doc.push("Draw interface", doc_ops.add_polyline(doc.state, [(1, 5), (4, 5.6), (9, 5)],
                                                    INTERFACE, False))
    for x, y, rid in ((5, 3, 1), (5, 7, 2)):
        doc.push("Place region", doc_ops.add_region(doc.state, x, y, rid, f"m{rid}", "", 0.0))
    window.min_angle_box.setValue(min_angle)
    window.max_area_box.setValue(2.0 if min_angle else 0.0)
    window.meshing.mesh_now(synchronous=True)
    assert window.session.mesh is not None and len(np.unique(window.session.mesh.regions)) == 2
    return window.session.mesh


def signed_area(polygons):
    """(n,) shoelace areas of polygons (n, k, 2)."""
    x, y = polygons[..., 0], polygons[..., 1]
    return 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)


def expected_negative_halves(mesh):
    """2 per (triangle, edge) whose opposite angle is obtuse: the circumcentre lies beyond
    that edge, so both corner halves at its ends are negative."""
    angles = quality.triangle_angles(mesh.points, mesh.triangles)
    return 2 * int(np.count_nonzero(angles > 90 + 1e-6))


def test_off_by_default_and_built_only_when_switched_on(qtbot, window):
    two_materials(window)
    layers = window.layers.layers
    for key in ("cv-all", "cv-cursor"):
        assert not layers[key].visible and layers[key].data == {}
        assert not any(item.isVisible() for item in layers[key].items)
    # Nothing computed for a layer that is off, hovering included.
    hover(qtbot, window, 5, 5)
    assert "control_volumes" not in window.session.mesh_data.__dict__
    switch(qtbot, window, "cv-all")
    assert len(layers["cv-all"].data["segments"]) > 0
    assert window.layers.cv_all_item.isVisible()
    switch(qtbot, window, "cv-all", False)
    assert not window.layers.cv_all_item.isVisible()
    # The panel lists the layers' legends, with the other mesh layers.
    labels = [e.label for e in layers["cv-all"].legend]
    assert any("midpoint to circumcentre" in label for label in labels)


def test_all_boxes_draw_one_segment_per_triangle_edge(qtbot, window):
    mesh = two_materials(window)
    switch(qtbot, window, "cv-all")
    data = window.layers.layers["cv-all"].data
    n_triangles = mesh.n_triangles
    segments = data["segments"]
    assert segments.shape == (3 * n_triangles, 2, 2)
    # One path: a move and a line per segment.
    assert window.layers.cv_all_item.path().elementCount() == 2 * 3 * n_triangles
    # Each segment runs from the midpoint of a triangle's edge to that triangle's
    # circumcentre (computed here, from the mesh).
    p, tri = mesh.points, mesh.triangles
    midpoints = 0.5 * (p[tri] + p[np.roll(tri, -1, axis=1)])
    centres = np.repeat(voronoi.circumcentres(p, tri), 3, axis=0)
    want = np.stack([midpoints.reshape(-1, 2), centres], axis=1)

    def rows(a):
        a = np.round(a.reshape(len(a), -1), 9)
        return a[np.lexsort(a.T[::-1])]

    np.testing.assert_allclose(rows(segments), rows(want), atol=1e-9)
    assert len(data["negative_halves"]) == expected_negative_halves(mesh) > 0


def test_negative_faces_are_the_edges_a_box_solver_cannot_take(qtbot, window):
    """On the bare triangulation: the edges whose Voronoi face is negative within a region
    (the cotangents of the angles opposite it, on that region's side, sum below zero)."""
    mesh = two_materials(window)
    switch(qtbot, window, "cv-all")
    shown = {tuple(e) for e in window.layers.layers["cv-all"].data["negative_faces"]}
    angles = np.radians(quality.triangle_angles(mesh.points, mesh.triangles))
    tri, regions = mesh.triangles, mesh.regions
    faces = {}
    for t in range(mesh.n_triangles):
        for k in range(3):
            edge = tuple(sorted((int(tri[t, k]), int(tri[t, (k + 1) % 3]))))
            key = (edge, int(regions[t]))
            faces[key] = faces.get(key, 0.0) + 1 / np.tan(angles[t, (k + 2) % 3])
    want = {edge for (edge, _), cot in faces.items() if cot < -1e-6}
    assert shown == want and want, "the triangulation has boundary-obtuse triangles"
    # The final mesh (30 degrees, nonobtuse boundary) has none.
    window.min_angle_box.setValue(30.0)
    window.meshing.mesh_now(synchronous=True)
    assert len(window.layers.layers["cv-all"].data["negative_faces"]) == 0


def test_hover_shows_the_box_and_volume_of_the_nearest_vertex(qtbot, window):
    mesh = two_materials(window, min_angle=30.0)
    switch(qtbot, window, "cv-cursor")
    layer = window.layers.layers["cv-cursor"]
    cv = control_volumes(mesh)
    p = mesh.points
    seen = set()
    # Near a corner, an input vertex on the boundary, and two vertices the refinement added.
    for target in (0, 2, mesh.n_vertices // 2, mesh.n_vertices - 1):
        others = np.delete(p, target, axis=0)
        gap = np.hypot(*(others - p[target]).T).min()
        x, y = p[target] + gap / 4 * np.array([0.6, -0.8])
        hover(qtbot, window, x, y)
        # The cursor lands on a pixel: the vertex nearest where it landed.
        gx, gy = window.canvas.scene_to_data(window.canvas.mapToScene(
            window.canvas.data_to_viewport(x, y)))
        v = int(np.argmin(np.hypot(p[:, 0] - gx, p[:, 1] - gy)))
        assert layer.data["vertex"] == v
        seen.add(v)
        assert layer.data["volume"] == pytest.approx(cv.volume[v], rel=1e-12)
        regions_here = np.flatnonzero(cv.volume_by_region[v] != 0)
        assert layer.data["volume_by_region"] == pytest.approx(
            {int(cv.region_ids[c]): cv.volume_by_region[v, c] for c in regions_here})
        assert f"{cv.volume[v]:.6g}" in layer.data["readout"]
        assert window.layers.cv_readout.toPlainText() == layer.data["readout"]
        # What is drawn is the box whose volume is read out.
        assert signed_area(layer.data["quads"]).sum() == pytest.approx(cv.volume[v])
        np.testing.assert_array_equal(window.layers.cv_vertex_item.getData()[0], [p[v, 0]])
    assert len(seen) == 4
    # An interface vertex: one part per region, each drawn in its own item.
    hover(qtbot, window, 4, 5.6)
    v = layer.data["vertex"]
    assert tuple(p[v]) == (4, 5.6)
    assert sorted(layer.data["volume_by_region"]) == [1, 2]
    for rid in (1, 2):
        assert not window.layers._cv_part_items[rid].path().isEmpty()
        assert f"region {rid} m{rid}:" in layer.data["readout"]
    # The outline closes the box along the interface: two pieces of interface edges.
    assert len(layer.data["outline"]) == 2 * len(layer.data["quads"]) + 2


def test_negative_parts_are_drawn_and_counted(qtbot, window):
    mesh = two_materials(window)  # the bare triangulation: obtuse triangles
    switch(qtbot, window, "cv-cursor")
    layer = window.layers.layers["cv-cursor"]
    angles = quality.triangle_angles(mesh.points, mesh.triangles)
    t, k = np.argwhere(angles > 90 + 1e-6)[0]
    # An end of the edge opposite the obtuse angle has a negative part in t.
    v = int(mesh.triangles[t, (k + 1) % 3])
    x, y = mesh.points[v]
    window.canvas.fit((x - 0.5, y - 0.5, x + 0.5, y + 0.5))
    hover(qtbot, window, x, y)
    assert layer.data["vertex"] == v
    assert len(layer.data["negative_halves"]) >= 1
    assert layer.data["negative_area"] < 0
    assert not window.layers.cv_negative_item.path().isEmpty()
    assert "negative" in layer.data["readout"]


def test_follows_the_stepping_and_back(qtbot, window):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("spiral")
    for key in ("cv-all", "cv-cursor"):
        switch(qtbot, window, key)
    stepper = window.stepper
    x, y = window.stepper.session.refiner.mesh.points[5]
    hover(qtbot, window, x, y)
    for action in [stepper.step_action] * 3 + [stepper.back_action]:
        button = window.meshing_toolbar.widgetForAction(action)
        qtbot.mouseClick(button, LEFT)
        mesh = stepper.session.refiner.mesh
        cv = control_volumes(mesh)
        assert len(window.layers.layers["cv-all"].data["segments"]) == 3 * mesh.n_triangles
        data = window.layers.layers["cv-cursor"].data
        assert data["volume"] == pytest.approx(cv.volume[data["vertex"]])
    assert stepper.session.refiner.n_inserted == 2


def test_no_crash_without_a_mesh_or_after_undo(qtbot, window):
    for key in ("cv-all", "cv-cursor"):
        switch(qtbot, window, key)
    hover(qtbot, window, 5, 5)  # no mesh at all
    assert window.layers.layers["cv-cursor"].data == {}
    draw(qtbot, window, "outer", SQUARE)
    window.meshing.mesh_now(synchronous=True)
    hover(qtbot, window, 1.2, 1.1)
    assert window.layers.layers["cv-cursor"].data["vertex"] == 0
    window.undo_action.trigger()  # the geometry changes: the mesh stays, out of date
    assert window.session.mesh is not None and window.outdated_mark.shown
    hover(qtbot, window, 5, 5)
    window.clear_mesh_action.trigger()  # now the mesh goes
    assert window.session.mesh is None
    for key in ("cv-all", "cv-cursor"):
        assert window.layers.layers[key].data == {}
    assert window.layers.cv_all_item.path().isEmpty()
    assert window.layers.cv_readout.toPlainText() == ""
    hover(qtbot, window, 5, 5)
    window.redo_action.trigger()
    window.meshing.mesh_now(synchronous=True)
    hover(qtbot, window, 8.9, 8.8)
    assert window.layers.layers["cv-cursor"].data["vertex"] == 2


def test_switched_on_later_shows_the_vertex_under_the_cursor(qtbot, window):
    mesh = two_materials(window, min_angle=30.0)
    hover(qtbot, window, 4, 5.6)
    switch(qtbot, window, "cv-cursor")
    v = window.layers.layers["cv-cursor"].data["vertex"]
    assert tuple(mesh.points[v]) == (4, 5.6)


def test_screenshot_options_set_up_the_overlay(qapp, tmp_path, monkeypatch, capsys):
    from types import SimpleNamespace

    from PySide6 import QtWidgets

    from app import main, main_window
    from app.controllers.exporting import ExportingController

    seen = {}

    def save(self, path, size):
        window = self.window
        seen.update(layers={k: layer.visible for k, layer in window.layers.layers.items()},
                    cursor=dict(window.layers.layers["cv-cursor"].data),
                    view=window.canvas.view_box.viewRange())
        return True

    monkeypatch.setattr(ExportingController, "save_screenshot", save)
    args = SimpleNamespace(example="circles", open=None, steps=None,
                           screenshot=str(tmp_path / "x.png"),
                           layers="cv-all,cv-cursor,-boundary-centres", view="0,2,5,6",
                           hover="2.5,4")
    assert main.run_gui(args) == 0
    assert seen["layers"]["cv-all"] and seen["layers"]["cv-cursor"]
    assert not seen["layers"]["boundary-centres"]
    assert seen["cursor"]["volume"] > 0
    (x0, x1), (y0, y1) = seen["view"]
    assert x0 <= 0 and x1 >= 5 and y0 <= 2 and y1 >= 6 and x1 - x0 < 10
    capsys.readouterr()
    for bad in ({"layers": "boxes"}, {"hover": "1"}, {"view": "0,0,a,1"}):
        assert main.run_gui(SimpleNamespace(**{**vars(args), **bad})) == 2
        message = capsys.readouterr().err
        assert message.startswith("leppmesh: ") and list(bad.values())[0] in message
    assert not [w for w in QtWidgets.QApplication.topLevelWidgets()
                if isinstance(w, main_window.MainWindow) and w.isVisible()]


def test_open_dialog_lists_every_geometry_reader(monkeypatch):
    from PySide6 import QtWidgets

    from app import dialogs
    from meshcore.io import GEOMETRY_READERS

    asked = {}
    monkeypatch.setattr(QtWidgets.QFileDialog, "getOpenFileName",
                        lambda parent, caption, folder, file_filter: (
                            asked.update(filter=file_filter) or ("", "")))
    assert dialogs.Dialogs().open_path() is None
    first = asked["filter"].split(";;")[0]
    for extension in GEOMETRY_READERS:
        assert f"*{extension}" in first
    # An importer added later shows up too, named or not.
    text = dialogs.geometry_filter((".poly", ".dxf", ".xyz"))
    assert text.split(";;") == ["Geometries (*.poly *.dxf *.xyz)", "Triangle poly (*.poly)",
                                "DXF drawing (*.dxf)", "XYZ file (*.xyz)"]


def test_a_core_failure_is_reported_not_raised(qtbot, window, monkeypatch):
    from app.model import mesh_data

    def broken(mesh):
        raise ValueError("neighbors do not match the triangles")

    monkeypatch.setattr(mesh_data, "control_volumes", broken)
    for key in ("cv-all", "cv-cursor"):
        switch(qtbot, window, key)
    mesh = two_materials(window)
    hover(qtbot, window, 4, 5.6)
    assert "Cannot draw the control volumes: neighbors do not match" in (
        window.message_label.text())
    layers = window.layers.layers
    assert layers["cv-all"].data == {} and layers["cv-cursor"].data == {}
    assert window.layers.cv_all_item.path().isEmpty()
    # The other layers are drawn all the same.
    assert layers["mesh"].data["n_triangles"] == mesh.n_triangles
    assert len(layers["boundary-centres"].data["triangles"]) > 0
