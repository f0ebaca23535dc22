"""Start the app: ``run_gui(args)``, used by ``leppmesh gui``.

Interactive: the geometry given (an example, by default the spiral, or a file) opens ready to
step: its constrained Delaunay triangulation shown with the first step planned.

With ``args.screenshot`` the app runs as a script and returns without entering the event loop
(works under QT_QPA_PLATFORM=offscreen): it loads the geometry, then either meshes it
(``args.steps`` None: the final mesh) or takes ``args.steps`` real refinement steps from the
triangulation (the plan of the next step drawn), renders the window at 1280x800 into the PNG
and returns 0. Three more options set up the view first: ``args.layers`` ("cv-all,cv-cursor,
-boundary-centres": layer keys to switch on, or off with a leading minus), ``args.view``
("x0,y0,x1,y1": the area to show) and ``args.hover`` ("x,y": where the cursor is, for the layers
that follow it); a bad one returns 2 with a message on stderr.

With ``args.record`` (a .gif, .png or .mp4 file) and ``args.steps`` "A:B" it runs the same way
(offscreen when there is no display): A steps at batch speed, the view set up, then the steps
to B (a step number, "phase" or "end") recorded by :mod:`app.record` at ``args.size`` ("WxH"),
``args.fps`` frames per second, ``args.every`` steps per frame.
"""

from __future__ import annotations

import argparse
import os
import sys

from PySide6 import QtWidgets

SCREENSHOT_SIZE = (1280, 800)


def _application() -> QtWidgets.QApplication:
    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
        app.setApplicationName("leppmesh")
        app.setOrganizationName("leppmesh")
    return app


def _load(window, args) -> bool:
    from .controllers.files import example_path

    if getattr(args, "open", None):
        return window.files.open_path(args.open, ask=False)
    name = getattr(args, "example", None) or "spiral"
    path = example_path(name)
    if path is None:
        if getattr(args, "example", None):
            window.show_message(f"No example named {name!r} ({_examples()}): starting with an "
                                "empty geometry")
        return False
    return window.files.open_path(path, ask=False)


def _examples() -> str:
    from .controllers.files import example_names

    return "examples: " + ", ".join(example_names())


def _script_dialogs():
    from .dialogs import Dialogs

    class ScriptDialogs(Dialogs):
        """A scripted run's dialogs: nobody is there to answer, so an error is not a message box
        (one waited forever, offscreen, for a file that could not be opened); the status bar
        has it, and the run says it on stderr."""

        def error(self, title: str, text: str) -> None:
            pass

        def ask_save_changes(self, name: str) -> str:
            return "discard"

    return ScriptDialogs()


def _not_loaded(window, args) -> str:
    """Why the geometry asked for is not there (after _load returned False)."""
    if getattr(args, "open", None):
        return window.message_label.fullText()
    name = getattr(args, "example", None) or "spiral"
    return f"no example named {name!r} ({_examples()})"


def _headless_unless_shown() -> None:
    """A scripted run needs no screen: offscreen when there is none (and none was chosen)."""
    if not (os.environ.get("QT_QPA_PLATFORM") or os.environ.get("DISPLAY")
            or os.environ.get("WAYLAND_DISPLAY")) and QtWidgets.QApplication.instance() is None:
        os.environ["QT_QPA_PLATFORM"] = "offscreen"


def run_gui(args) -> int:
    """Open the main window (scripted when ``args.screenshot`` or ``args.record`` is set);
    returns an exit code."""
    screenshot = getattr(args, "screenshot", None)
    recording = getattr(args, "record", None)
    if screenshot and recording:
        print("leppmesh: --screenshot and --record: one at a time", file=sys.stderr)
        return 2
    steps = getattr(args, "steps", None)
    if isinstance(steps, str) and not recording:
        print(f"leppmesh: --steps {steps}: a range A:B is for --record; give a number of "
              "steps", file=sys.stderr)
        return 2
    if screenshot or recording:
        _headless_unless_shown()
    app = _application()
    from .compile_notice import show_compiles_in
    from .main_window import MainWindow

    scripted = bool(screenshot or recording)
    window = MainWindow(dialogs=_script_dialogs() if scripted else None,
                        autosave_seconds=0 if scripted else None)
    show_compiles_in(window)
    if recording:
        return _scripted(app, window, args, None, recording)
    if screenshot:
        return _scripted(app, window, args, screenshot)
    window.show()
    window.files.offer_recovery()
    if window.document.state.is_empty:
        # The compiled kernels load in a background thread (app.warmup): the example opens
        # once they are in, so the window answers meanwhile instead of freezing on them.
        from . import warmup

        window.show_message("Loading the compiled kernels...")
        warmup.when_ready(lambda: _open_at_start(window, args))
    return app.exec()


def _open_at_start(window, args) -> None:
    """Open the example (or file) asked for, ready to step, unless the user began drawing."""
    if window.document.state.is_empty and _load(window, args):
        window.meshing.start_stepping()  # ready to step: the triangulation and the first step shown


def _numbers(text, n: int, what: str) -> tuple[float, ...]:
    try:
        values = tuple(float(part) for part in str(text).split(","))
    except ValueError:
        values = ()
    if len(values) != n:
        raise ValueError(f"{what} needs {n} numbers separated by commas, got {text!r}")
    return values


def view_options(layers=None, view=None, hover=None, known=()) -> tuple[list, tuple | None,
                                                                        tuple | None]:
    """Read the view options: ``layers`` "key,-key" (on, or off with a minus) among the
    ``known`` keys, ``view`` "x0,y0,x1,y1", ``hover`` "x,y". Returns ([(key, on)], bounds or
    None, cursor or None); raises ValueError with a message for the user."""
    switches = []
    for item in (str(layers).split(",") if layers else []):
        item = item.strip()
        key = item.lstrip("+-")
        if key not in known:
            raise ValueError(f"no layer {key!r}; layers: " + ", ".join(sorted(known)))
        switches.append((key, not item.startswith("-")))
    return (switches, _numbers(view, 4, "--view") if view else None,
            _numbers(hover, 2, "--hover") if hover else None)


def set_up_view(window, switches, bounds=None, cursor=None) -> None:
    """Switch layers [(key, on)], show the area (x0, y0, x1, y1) and put the cursor at (x, y)
    (see view_options); None leaves that alone."""
    panel = window.layers_panel
    for key, on in switches:
        panel.checkboxes[key].setChecked(on)
    if bounds is not None:
        window.canvas.fit(bounds)
    QtWidgets.QApplication.processEvents()
    if cursor is not None:
        window.layers.hover(*cursor)
    shown = [panel.checkboxes[key].y() for key, on in switches if on]
    if shown:
        # The panel scrolls to the topmost layer switched on, so its legend is in the picture.
        panel.verticalScrollBar().setValue(min(shown) - 4)


def _record_options(args, path):
    from .record import RecordOptions, parse_size, parse_steps

    steps = getattr(args, "steps", None)
    if steps is None:
        raise ValueError("--record needs --steps A:B (steps A to B; B may be 'phase' or "
                         "'end')")
    start, stop = parse_steps(str(steps))
    return start, RecordOptions(str(path), stop, parse_size(getattr(args, "size", "640x480")),
                                float(getattr(args, "fps", 10.0)),
                                int(getattr(args, "every", 1)))


def _scripted(app, window, args, screenshot, recording=None) -> int:
    from .record import RecordError

    ok = False
    try:
        try:
            options = view_options(getattr(args, "layers", None), getattr(args, "view", None),
                                   getattr(args, "hover", None),
                                   tuple(window.layers_panel.checkboxes))
            if recording:
                start, record_options = _record_options(args, recording)
                record_options.check()
        except (ValueError, RecordError) as error:
            print(f"leppmesh: {error}", file=sys.stderr)
            return 2
        window.resize(*SCREENSHOT_SIZE)
        window.show()
        if not _load(window, args):
            # Not a picture of an empty window with exit code 0.
            print(f"leppmesh: {_not_loaded(window, args)}", file=sys.stderr)
            return 2
        app.processEvents()
        if recording:
            if window.document.state.is_empty:
                print("leppmesh: nothing to record: no geometry", file=sys.stderr)
                return 2
            return _record(window, start, record_options, options)
        if not window.document.state.is_empty:
            steps = getattr(args, "steps", None)
            if steps is None:
                window.meshing.mesh_now(synchronous=True)
            elif window.meshing.start_stepping():
                # N real steps of the refinement, then the plan of step N + 1 is drawn.
                window.stepper.advance(int(steps))
        set_up_view(window, *options)
        ok = window.exporting.save_screenshot(screenshot, SCREENSHOT_SIZE)
    finally:
        # Nothing was edited: close without prompting and leave no timers or threads behind.
        window.document.set_clean()
        window.close()
        window.deleteLater()
        app.processEvents()
    if not ok:
        print(f"leppmesh: cannot write the screenshot {screenshot}", file=sys.stderr)
        return 1
    return 0


def _record(window, start: int, record_options, view) -> int:
    """Step to ``start`` at batch speed, set up the view, record (app/record.py)."""
    from .record import RecordError, record

    if not window.meshing.start_stepping():
        print(f"leppmesh: cannot step: {window.message_label.fullText()}", file=sys.stderr)
        return 2
    if start:
        window.stepper.advance(start)
    set_up_view(window, *view)
    try:
        result = record(window, record_options)
    except (RecordError, OSError) as error:
        print(f"leppmesh: cannot record {record_options.path}: {error}", file=sys.stderr)
        return 2
    print(f"recorded steps {result.first_step} to {result.last_step}: {result.frames} frames, "
          f"{record_options.size[0]}x{record_options.size[1]}, {record_options.fps:g}/s, to "
          f"{result.path}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="leppmesh-gui")
    parser.add_argument("--example")
    parser.add_argument("--open")
    parser.add_argument("--steps", type=lambda t: t if ":" in t else int(t))
    parser.add_argument("--screenshot")
    parser.add_argument("--record", help="record --steps A:B as an animation (.gif, .png, "
                        ".mp4)")
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--fps", type=float, default=10.0)
    parser.add_argument("--every", type=int, default=1)
    parser.add_argument("--layers", help="layers to switch on (key,key) or off (-key)")
    parser.add_argument("--view", help="area to show: x0,y0,x1,y1")
    parser.add_argument("--hover", help="cursor position: x,y")
    return run_gui(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
