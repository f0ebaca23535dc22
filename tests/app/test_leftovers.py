"""Small things left from the last walk through the app (issue 15): the MOSFET drawings in
the Examples menu, File > New's tool, where the file dialogs start."""

import pathlib

from PySide6 import QtWidgets

from app.dialogs import Dialogs
from meshcore.examples import EXAMPLES_DIR


def test_the_examples_menu_lists_the_bundled_drawings_and_opens_them(qtbot, window):
    titles = [a.text() for a in window.examples_menu.actions()]
    drawings = sorted(p.name for p in EXAMPLES_DIR.iterdir() if p.suffix in (".dxf", ".svg"))
    assert drawings == ["mosfet.dxf", "mosfet.svg"]
    assert all(name in titles for name in drawings)
    assert {"circles", "spiral"} <= set(titles)
    for name in drawings:
        action = next(a for a in window.examples_menu.actions() if a.text() == name)
        action.trigger()
        qtbot.waitUntil(lambda n=name: window.document.path is not None
                        and window.document.path.name == n, timeout=60000)
        assert window.document.state.n_vertices > 0
        # Five seeds of four materials: silicon, n+ (twice), oxide, poly.
        assert sorted(window.document.state.region_ids) == [1, 2, 2, 3, 4]
        assert window.stepper.session.refiner is not None  # ready to step, as the others


def test_file_new_starts_with_the_outer_boundary_tool(qtbot, window):
    window.set_tool("region")
    assert window.files.open_example("spiral")
    window.new_action.trigger()
    assert window.document.state.n_vertices == 0
    assert window.canvas.tool is window.editing.tools["outer"]
    assert window.tool_actions["outer"].isChecked()
    assert "outer boundary" in window.message_label.text()


def test_file_dialogs_start_in_the_last_folder_else_the_documents(qtbot, tmp_path, monkeypatch):
    asked = []

    def open_name(parent, caption, directory, file_filter):
        asked.append(("open", directory))
        return answer[0], ""

    def save_name(parent, caption, directory, file_filter):
        asked.append(("save", directory))
        return answer[0], ""

    monkeypatch.setattr(QtWidgets.QFileDialog, "getOpenFileName", open_name)
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", save_name)
    document = [None]
    dialogs = Dialogs(None, document_path=lambda: document[0])
    answer = [""]
    assert dialogs.open_path() is None
    assert asked[-1] == ("open", "")  # no document, nothing chosen yet: the working directory
    document[0] = tmp_path / "a" / "drawing.json"
    dialogs.open_path()
    assert asked[-1] == ("open", str(tmp_path / "a"))
    dialogs.save_path("Export mesh", "VTK (*.vtu)", "mesh.vtu")
    assert asked[-1] == ("save", str(tmp_path / "a" / "mesh.vtu"))
    answer[0] = str(tmp_path / "b" / "other.poly")
    assert dialogs.open_path() == answer[0]
    dialogs.open_path()
    assert asked[-1] == ("open", str(tmp_path / "b"))  # the folder last chosen
    # A suggestion with its own folder is kept.
    kept = str(tmp_path / "c" / "x.json")
    dialogs.save_path("Save geometry", "Geometry (*.json)", kept)
    assert asked[-1] == ("save", kept)
    assert pathlib.Path(dialogs.last_directory) == tmp_path / "b"
