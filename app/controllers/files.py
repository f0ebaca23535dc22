"""Files: New, Open (files, recent files, the bundled examples), Save, autosave and the
recovery of unsaved work after a crash."""

from __future__ import annotations

import pathlib
import time
import warnings
from collections.abc import Callable

from PySide6 import QtCore

from meshcore.errors import InputError, RepairWarning

from .. import config
from ..dialogs import SAVE_FILTER
from ..document import Document
from ..model import geometry as edits
from ..model.geometry import GeometryState

AUTOSAVE_SECONDS = 60
# The formats Save writes in place (others go through Save As).
SAVED_IN_PLACE = (".json", ".poly")


# The drawings among the bundled examples (meshcore.examples lists the geometries): named
# with their extension, the MOSFET being both a DXF and an SVG drawing.
DRAWING_SUFFIXES = (".dxf", ".svg")


def _drawings() -> list:
    try:
        from meshcore.examples import EXAMPLES_DIR
    except ImportError:
        return []
    if not EXAMPLES_DIR.is_dir():
        return []
    return sorted(p for p in EXAMPLES_DIR.iterdir() if p.suffix in DRAWING_SUFFIXES)


def example_path(name: str):
    drawing = next((p for p in _drawings() if p.name == name), None)
    if drawing is not None:
        return drawing
    try:
        from meshcore.examples import example_path as path_of
    except ImportError:
        return None
    try:
        return path_of(name)
    except Exception:  # noqa: BLE001 - a missing example is reported by the caller
        return None


def example_names() -> list[str]:
    """The bundled geometries by name, then the drawings by file name (mosfet.dxf)."""
    try:
        from meshcore.examples import example_names as names
    except ImportError:
        return []
    return [*names(), *(p.name for p in _drawings())]


class FilesController(QtCore.QObject):
    """``show_message(text)``; ``fit_view()`` after a new geometry; ``drop_drawings()`` drops
    half-drawn outlines; ``clear_mesh()`` drops the mesh and the stepping session;
    ``start_stepping()`` starts a session on the geometry (an example opens ready to step);
    ``mark_read_repairs(messages)`` marks the repairs made in reading a file;
    ``problems_found()`` whether the geometry has problem marks (then they are said again);
    ``set_tool(key)`` switches the canvas's tool (File > New starts with the outer boundary's);
    ``recheck()`` recomputes the marks; ``recent_changed(files)`` after the recent files
    changed."""

    def __init__(self, document: Document, dialogs, *, show_message: Callable[[str], None],
                 fit_view: Callable[[], None], drop_drawings: Callable[[], None],
                 clear_mesh: Callable[[], None], start_stepping: Callable[[], bool],
                 mark_read_repairs: Callable[[list], None],
                 problems_found: Callable[[], bool], recheck: Callable[[], None],
                 recent_changed: Callable[[list[str]], None],
                 set_tool: Callable[[str], None] | None = None,
                 autosave_seconds: float | None = None, parent=None):
        super().__init__(parent)
        self.document = document
        self.dialogs = dialogs
        self._show_message = show_message
        self._fit_view = fit_view
        self._drop_drawings = drop_drawings
        self._clear_mesh = clear_mesh
        self._start_stepping = start_stepping
        self._mark_read_repairs = mark_read_repairs
        self._problems_found = problems_found
        self._recheck = recheck
        self._recent_changed = recent_changed
        self._set_tool = set_tool or (lambda _key: None)
        # The example or file asked for while the compiled kernels load (_when_kernels_loaded).
        self._open_wanted = None
        self.autosave_timer = QtCore.QTimer(self)
        self.autosave_timer.timeout.connect(self.autosave)
        seconds = AUTOSAVE_SECONDS if autosave_seconds is None else autosave_seconds
        if seconds and seconds > 0:
            self.autosave_timer.start(int(seconds * 1000))

    def maybe_save(self) -> bool:
        """Ask about unsaved changes; False when the user cancels."""
        if not self.document.dirty:
            return True
        name = self.document.path.name if self.document.path else "untitled"
        answer = self.dialogs.ask_save_changes(name)
        if answer == "save":
            return self.save()
        return answer == "discard"

    def new_document(self) -> None:
        if not self.maybe_save():
            return
        self._open_wanted = None
        self._drop_drawings()
        self._clear_mesh()  # another document's mesh: nothing to keep
        self.document.reset(GeometryState())
        self._fit_view()
        # What there is to do first: not the tool the last document was left with.
        self._set_tool("outer")
        self._show_message("New geometry: draw the outer boundary (B; its tool is on)")

    def open_dialog(self) -> None:
        if not self.maybe_save():
            return
        path = self.dialogs.open_path()
        if path:
            self.open_path_when_ready(path, ask=False)

    def open_example(self, name: str, step: bool = True) -> bool:
        """Open a bundled example; with ``step``, ready to step (its triangulation shown with
        the first step planned)."""
        path = example_path(name)
        if path is None:
            self._show_message(f"No example named {name!r}")
            return False
        if not self.open_path(path):
            return False
        if step:
            self._start_stepping()
        return True

    def open_example_when_ready(self, name: str) -> None:
        """Open an example as the Examples menu does: at once when the compiled kernels are
        loaded (app.warmup), otherwise as soon as they are, the window answering meanwhile
        (opening it at once would wait for them in the GUI thread: a freeze of a second in
        a fresh process). Opening something else first drops the wish."""
        self._when_kernels_loaded(name, lambda: self.open_example(name))

    def open_path_when_ready(self, path, ask: bool = True) -> None:
        """Open a file as File > Open and the recent files do: as :meth:`open_example_when_ready`
        opens an example (reading a drawing calls kernels: in a fresh process, before the
        warm-up is done, they would wait for it in the GUI thread). The unsaved-changes
        question comes first, at once."""
        if ask and not self.maybe_save():
            return
        self._when_kernels_loaded(pathlib.Path(path).name,
                                  lambda: self.open_path(path, ask=False))

    def _when_kernels_loaded(self, name: str, open_it) -> None:
        from .. import warmup

        if warmup.done():
            open_it()
            return
        self._open_wanted = token = object()
        state = self.document.state
        self._show_message(f"Opening {name} as soon as the compiled kernels are loaded...")

        def open_now():
            # Not over what the user did meanwhile (an edit, another file opened).
            if self._open_wanted is token and self.document.state is state:
                self._open_wanted = None
                open_it()

        warmup.when_ready(open_now)

    def open_path(self, path, ask: bool = True) -> bool:
        """Open a geometry file; False (with a message) when it cannot be read."""
        if ask and not self.maybe_save():
            return False
        self._open_wanted = None
        path = pathlib.Path(path)
        try:
            from meshcore.io import read_geometry

            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", RepairWarning)
                geometry = read_geometry(path, check=False)
        except (InputError, OSError, ImportError) as error:
            self._show_message(f"Cannot open {path.name}: {error}")
            self.dialogs.error("Cannot open file", str(error))
            return False
        state = edits.state_from_geometry(geometry)
        self._drop_drawings()
        self._clear_mesh()
        self.document.reset(state, path)
        self._fit_view()
        self._recent_changed(config.add_recent_file(str(path)))
        # A drawing healed while it was read: each repair marked where it was made.
        healed = [w.message for w in caught if issubclass(w.category, RepairWarning)]
        self._mark_read_repairs(healed)
        self._show_message(f"Opened {path.name}: {state.n_vertices} vertices, "
                           f"{state.n_segments} segments"
                           + (f"; {len(healed)} repairs made in reading it (marked)"
                              if healed else ""))
        if self._problems_found():
            self._recheck()
        return True

    def save(self) -> bool:
        path = self.document.path
        if path is None or path.suffix.lower() not in SAVED_IN_PLACE:
            return self.save_as()
        return self.save_to(path)

    def save_as(self) -> bool:
        suggested = str(self.document.path.with_suffix(".json")) if self.document.path else ""
        path = self.dialogs.save_path("Save geometry", SAVE_FILTER, suggested)
        if not path:
            return False
        if not pathlib.Path(path).suffix:
            path += ".json"
        return self.save_to(path)

    def save_to(self, path) -> bool:
        path = pathlib.Path(path)
        try:
            from meshcore.io import write_geometry

            write_geometry(self.document.state.to_geometry(), path)
        except (InputError, OSError, ImportError) as error:
            self._show_message(f"Cannot save {path.name}: {error}")
            self.dialogs.error("Cannot save file", str(error))
            return False
        self.document.set_path(path)
        self._recent_changed(config.add_recent_file(str(path)))
        self._show_message(f"Saved {path}")
        return True

    def clear_recent(self) -> None:
        config.clear_recent_files()
        self._recent_changed([])

    # -- autosave and recovery ----------------------------------------------------------------
    def autosave(self) -> None:
        if self.document.dirty:
            try:
                self.document.write_recovery(config.recovery_path())
            except OSError as error:
                self._show_message(f"Autosave failed: {error}")

    def offer_recovery(self) -> bool:
        """At start: if the last session crashed with unsaved work, offer it back."""
        path = config.recovery_path()
        if not path.exists():
            return False
        try:
            state, original = Document.read_recovery(path)
        except (OSError, ValueError, KeyError) as error:
            self._show_message(f"The recovery file is unreadable ({error}); removed it")
            path.unlink(missing_ok=True)
            return False
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(path.stat().st_mtime))
        description = f"{original or 'untitled'}, autosaved {when}"
        if self.dialogs.ask_recover(description):
            self.document.reset(state, pathlib.Path(original) if original else None,
                                dirty=True)
            self._fit_view()
            self._show_message(f"Recovered unsaved work ({description})")
            return True
        path.unlink(missing_ok=True)
        return False

    def close(self) -> bool:
        """The window is closing: False when the user keeps it (unsaved changes); otherwise
        autosave stops and the recovery file goes."""
        if not self.maybe_save():
            return False
        self.autosave_timer.stop()
        config.recovery_path().unlink(missing_ok=True)
        return True
