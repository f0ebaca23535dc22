"""The layers are declared once (app.layers.LAYERS): the stack builds them from the registry,
and the layers panel lists them from it."""

from app.layers import LAYERS, MESH_LAYERS, Z


def test_the_stack_and_the_panel_follow_the_registry(window):
    stack = window.layers
    assert list(stack.layers) == [spec.key for spec in LAYERS]
    for spec in LAYERS:
        layer = stack.layers[spec.key]
        assert (layer.title, layer.visible) == (spec.title, spec.visible)
        # Each item at its layer's depth, or just above it (the cursor box's marks).
        assert all(spec.z <= item.zValue() < spec.z + 1 or spec.key == "cv-cursor"
                   for item in layer.items), spec.key
    boxes = window.layers_panel.checkboxes
    assert list(boxes) == [spec.key for spec in sorted(LAYERS, key=lambda s: s.panel_order)]
    assert [box.text() for box in boxes.values()] == [
        stack.layers[key].title for key in boxes]
    assert Z == {spec.key: spec.z for spec in LAYERS}
    assert set(MESH_LAYERS) == {spec.key for spec in LAYERS if spec.draw is not None}


def test_every_mesh_layer_draws_through_its_spec(qtbot, window):
    # Each mesh layer's drawer fills its layer's data once it is shown.
    for key in MESH_LAYERS:
        window.layers.show_layer(key, True)
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("spiral")
    window.layers.hover(*window.session.mesh.points[0])  # the cursor's box needs a cursor
    for key in MESH_LAYERS:
        assert window.layers.layers[key].data, key


def test_the_panel_shows_each_legend_as_its_layer_has_it(qtbot, window):
    """The panel updates only the legends that changed (Back after a run to the end gives
    the step layer its marks again: rebuilding every row for that took 60 to 90 ms), and
    shows what a panel built afresh shows."""
    from app.panels.layers_panel import LayersPanel

    panel = window.layers_panel
    stack = window.layers

    def shown(p):
        p.checkboxes  # noqa: B018 - the pending update, done
        return {key: (p.legend_labels(key), box.isChecked())
                for key, box in p.checkboxes.items()}

    window.max_area_box.setValue(0.05)
    assert window.files.open_example("circles")
    assert shown(panel)["step"][0] == [e.label for e in stack.layers["step"].legend]
    fresh = LayersPanel(stack)
    assert shown(panel) == shown(fresh)
    stepper = window.stepper
    stepper.run_to_end()
    qtbot.waitUntil(lambda: not stepper.busy, timeout=60000)
    assert shown(panel)["step"][0] == []  # nothing left to mark
    kept = {key: panel._legends[key][1] for key in ("fill-region", "small-angles")}
    assert stepper.back()
    assert shown(panel)["step"][0] == [e.label for e in stack.layers["step"].legend]
    assert {key: panel._legends[key][1] for key in kept} == kept  # not rebuilt
    box = panel.checkboxes["fill-quality"]
    box.setChecked(not box.isChecked())
    assert stack.layers["fill-quality"].visible == box.isChecked()
    assert shown(panel) == shown(LayersPanel(stack))
    window.files.new_document()
    assert shown(panel)["fill-region"][0] == [] and shown(panel)["step"][0] == []
    assert shown(panel) == shown(LayersPanel(stack))


def test_the_step_layers_legend_names_each_mark_as_it_is_drawn(window):
    """Every mark of the next step has a legend entry drawn as the mark is: the Lepp path's
    white dashed line (over the Lepp's fill, else it is white on white), the split edge
    dotted, the point a star."""
    import numpy as np
    from PySide6 import QtCore

    from app.panels.layers_panel import swatch

    stack = window.layers
    styles = {e.label: (e.color, e.style) for e in stack.layers["step"].legend}
    assert styles["the path, target to terminal edge"] == ("#ffffff", "path")
    assert stack.step_path_item.pen().style() == QtCore.Qt.PenStyle.DashLine
    assert stack.step_path_item.pen().color().name() == "#ffffff"
    assert styles["edge split instead (when another)"][1] == "dot"
    assert stack.step_split_item.pen().style() == QtCore.Qt.PenStyle.DotLine
    assert styles["point inserted next"] == ("#ffd60a", "star")

    def pixels(style, colour):
        image = swatch(colour, style).toImage()
        bits = np.array(image.constBits()).reshape(image.height(), image.bytesPerLine())
        return bits[:, :4 * image.width()].reshape(image.height(), image.width(), 4)

    path = pixels("path", "#ffffff")
    # White dashes (ARGB32: B, G, R, A) on the blue fill, not on nothing.
    white = (path[..., :3] >= 250).all(axis=-1) & (path[..., 3] == 255)
    assert white.any() and (path[..., 3] > 0).mean() > 0.75
    dot, line = pixels("dot", "#ff006e"), pixels("line", "#ff006e")
    assert 0 < (dot[..., 3] > 0).sum() < (line[..., 3] > 0).sum()
    star = pixels("star", "#ffd60a")
    assert 0 < (star[..., 3] > 0).sum() < (pixels("point", "#ffd60a")[..., 3] > 0).sum() * 3
