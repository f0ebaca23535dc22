"""Make the screenshots of docs/: ``python -m app.screenshots [DIR]`` (default docs/).

Each is the whole window at 1280x800, rendered offscreen (QT_QPA_PLATFORM=offscreen):

- screenshot-drawing.png: a geometry being drawn (boundary, a hole, interfaces, two material
  seeds, a hole half drawn, one problem marked);
- screenshot-lepp.png: the circles example (a ring) in the middle of the Lepp stage, after 33
  steps, with the next step's Lepp path (6 triangles, across the ring), terminal edge and
  point drawn;
- screenshot-final.png: the final mesh of the circles example at 30 degrees, with the Voronoi
  points (circumcentres) of its boundary triangles;
- screenshot-obtuse.png: the spiral example at the first step of the obtuse postprocess
  (step 112): the triangles obtuse opposite a boundary edge hatched, their Voronoi points
  outside their region in red;
- screenshot-control-volumes.png: the final mesh of the MOSFET drawing, zoomed on the
  interface between the silicon and an n+ well, with every box drawn and the box of an
  interface vertex under the cursor, its two region parts and its volume per region;
- record-circles.png: an animated PNG of steps 10 to 16 of the circles example (app.record).
"""

from __future__ import annotations

import os
import pathlib
import sys

SIZE = (1280, 800)


def _window():
    from PySide6 import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    from .main_window import MainWindow

    window = MainWindow(autosave_seconds=0)
    window.resize(*SIZE)
    window.show()
    app.processEvents()
    return app, window


def _close(app, window) -> None:
    window.stepper.shutdown()
    window.document.set_clean()
    window.close()
    window.deleteLater()
    app.processEvents()


def drawing(path) -> None:
    from PySide6 import QtCore

    from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY

    from .model import geometry as doc_ops

    app, window = _window()
    doc = window.document
    # The interfaces end on vertices of the boundary (as drawing with snapping does).
    outer = [(0, 0), (10, 0), (10, 4.2), (10, 6), (6, 6), (6, 8), (0, 8), (0, 5)]
    doc.push("Draw outer boundary", doc_ops.add_polyline(doc.state, outer, OUTER_BOUNDARY,
                                                          True))
    doc.push("Draw hole", doc_ops.add_polyline(doc.state, [(1.5, 1.5), (3.5, 1.5), (3.5, 3.5),
                                                           (1.5, 3.5)], HOLE_BOUNDARY, True))
    doc.push("Draw interface", doc_ops.add_polyline(doc.state, [(0, 5), (4, 5.6), (6, 4.2),
                                                                (10, 4.2)], INTERFACE, False))
    # A second interface that crosses the first: the problem the checks mark.
    doc.push("Draw interface", doc_ops.add_polyline(doc.state, [(5.2, 6.6), (7.5, 2.5)],
                                                    INTERFACE, False))
    for x, y, rid, name in ((2.5, 6.8, 1, "oxide"), (8, 1.5, 2, "silicon")):
        doc.push("Place region", doc_ops.add_region(doc.state, x, y, rid, name, "", 0.0))
    window.canvas.fit((0, 0, 10, 8))
    window.set_tool("hole")
    tool = window.editing.tools["hole"]
    left = QtCore.Qt.MouseButton.LeftButton
    no_mod = QtCore.Qt.KeyboardModifier.NoModifier
    for x, y in ((7, 1), (9, 1), (9, 3)):
        tool.click(x, y, left, no_mod, False)
    tool.hover(7.6, 3.4)
    window.exporting.save_screenshot(path, SIZE)
    _close(app, window)


def lepp(path, example: str = "circles", steps: int = 33) -> None:
    app, window = _window()
    window.files.open_example(example)
    window.stepper.advance(steps)
    # The Voronoi points matter after the refinement; here they would hide the path.
    window.layers_panel.checkboxes["boundary-centres"].setChecked(False)
    window.exporting.save_screenshot(path, SIZE)
    _close(app, window)


def final(path, example: str = "circles") -> None:
    app, window = _window()
    window.files.open_example(example, step=False)
    window.meshing.mesh_now(synchronous=True)
    window.exporting.save_screenshot(path, SIZE)
    _close(app, window)


def obtuse(path, example: str = "spiral", steps: int = 112) -> None:
    """The first step of the obtuse postprocess (the Lepp stage takes 112 steps on the
    spiral at 30 degrees)."""
    app, window = _window()
    window.files.open_example(example)
    window.stepper.advance(steps)
    window.exporting.save_screenshot(path, SIZE)
    _close(app, window)


def control_volumes(path, drawing: str = "mosfet.dxf", vertex=(2.875, 2.9175),
                    half_width: float = 1.2) -> None:
    """A vertex on an interface between two regions (the bundled examples have one region
    each: the MOSFET drawing has four)."""
    from meshcore.examples import EXAMPLES_DIR

    from .main import set_up_view, view_options

    app, window = _window()
    window.files.open_path(EXAMPLES_DIR / drawing, ask=False)
    window.meshing.mesh_now(synchronous=True)
    x, y = vertex
    w, h = half_width, 0.8 * half_width
    set_up_view(window, *view_options("-boundary-centres,cv-all,cv-cursor",
                                      f"{x - w},{y - h},{x + w},{y + h}",
                                      f"{x + 0.02},{y + 0.02}",
                                      tuple(window.layers_panel.checkboxes)))
    window.exporting.save_screenshot(path, SIZE)
    _close(app, window)


def recording(path, example: str = "circles", steps=(10, 16)) -> None:
    """The animated PNG of the README: steps 10 to 16 of the example at 480x360, 2 frames per
    second (the same as ``leppmesh gui --example circles --record PATH --steps 10:16 --size
    480x360 --fps 2``)."""
    from .record import RecordOptions, record

    app, window = _window()
    window.files.open_example(example)
    window.stepper.advance(steps[0])
    record(window, RecordOptions(str(path), steps[1], (480, 360), 2.0))
    _close(app, window)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    out = pathlib.Path(argv[0] if argv else "docs")
    out.mkdir(parents=True, exist_ok=True)
    drawing(out / "screenshot-drawing.png")
    lepp(out / "screenshot-lepp.png")
    final(out / "screenshot-final.png")
    obtuse(out / "screenshot-obtuse.png")
    control_volumes(out / "screenshot-control-volumes.png")
    recording(out / "record-circles.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
