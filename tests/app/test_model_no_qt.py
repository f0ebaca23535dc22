"""The app's model (app/model/) never imports Qt: the geometry, its edits and undo history,
the mesh session and the stepping session work, and are tested, without a display library
(as tests/core/test_no_qt.py keeps meshcore)."""

from __future__ import annotations

import pathlib
import subprocess
import sys

MODEL = pathlib.Path(__file__).resolve().parents[2] / "app" / "model"
QT = ("PySide6", "PyQt5", "PyQt6", "pyqtgraph", "shiboken6")


def model_modules() -> list[str]:
    return sorted("app.model." + p.stem for p in MODEL.glob("*.py") if p.name != "__init__.py")


def test_the_model_modules_are_the_expected_ones():
    # A new model module is covered by the test below as soon as it exists; this pins the
    # ones the app's controllers rely on.
    assert {"app.model.geometry", "app.model.history", "app.model.document",
            "app.model.session", "app.model.stepping",
            "app.model.mesh_data"} <= set(model_modules())


def test_importing_and_using_the_model_loads_no_qt():
    # Imported, then used: an edit, its undo and redo, a stepping session's steps and Back,
    # the statistics rows of the session, and the drawing arrays of its mesh.
    code = f"""
import importlib, sys
for name in {model_modules()!r}:
    importlib.import_module(name)
from app.model.document import GeometryDocument
from app.model import geometry as edits
from app.model.mesh_data import MeshData
from app.model.session import MeshSession
from app.model.stepping import SteppingSession, describe
from meshcore.refine import Refiner
from meshcore.voronoi import OUTER_BOUNDARY

changes = []
doc = GeometryDocument(on_changed=lambda: changes.append(doc.state))
square = [(0, 0), (4, 0), (4, 1), (0, 1)]
doc.push("Draw outer boundary", edits.add_polyline(doc.state, square, OUTER_BOUNDARY, True))
drawn = doc.state
doc.undo()
assert doc.state.is_empty and doc.dirty is False
doc.redo()
assert doc.state is drawn and doc.dirty and len(changes) == 3

stepping = SteppingSession(Refiner)
stepping.start(geometry=drawn.geometry_to_mesh(), min_angle=30.0)
peek = stepping.refiner.peek()
assert describe(peek).startswith("Next step 1 (Lepp-Delaunay)")
before = stepping.state_key()
stepping.record_step(before, stepping.refiner.step())
assert stepping.refiner.n_inserted == 1 and stepping.last_change.from_key == before
assert stepping.refiner.back() and stepping.refiner.n_inserted == 0

session = MeshSession()
session.mesh, session.mesh_state = stepping.refiner.mesh, drawn
session.mesh_data = MeshData(session.mesh, 30.0)
session.stepping_report(stepping.report(stepping.refiner.peek()), stepping.cdt, 30.0,
                        session.mesh_data.stage_row(30.0))
assert [title for title, _ in session.stage_columns()] == ["Delaunay", "Lepp, step 0", "Final"]
assert not session.is_outdated(drawn, True) and session.is_outdated(doc.state.__class__(), True)
print(",".join(sorted(m for m in sys.modules if m.split(".")[0] in {QT!r})))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600, cwd=MODEL.parents[1])
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""


def test_no_model_source_mentions_a_qt_import():
    for path in MODEL.glob("*.py"):
        for line in path.read_text().splitlines():
            stripped = line.strip()
            if stripped.startswith(("import ", "from ")):
                assert not any(name in stripped for name in QT), (path, line)
