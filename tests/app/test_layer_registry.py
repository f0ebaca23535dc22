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
