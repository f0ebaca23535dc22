"""Start the app: ``run_gui(args)``, used by ``leppmesh gui``.

Interactive: the geometry given (an example, by default the spiral, or a file) opens ready to
step: its constrained Delaunay triangulation shown with the first step planned.

With ``args.screenshot`` the app runs as a script and returns without entering the event loop
(works under QT_QPA_PLATFORM=offscreen): it loads the geometry, then either meshes it
(``args.steps`` None: the final mesh) or takes ``args.steps`` real refinement steps from the
triangulation (the plan of the next step drawn), renders the window at 1280x800 into the PNG
and returns 0.
"""

from __future__ import annotations

import argparse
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
    from .main_window import _example_path

    if getattr(args, "open", None):
        return window.open_path(args.open, ask=False)
    name = getattr(args, "example", None) or "spiral"
    path = _example_path(name)
    if path is None:
        if getattr(args, "example", None):
            window.show_message(f"No example named {name!r}: starting with an empty geometry")
        return False
    return window.open_path(path, ask=False)


def run_gui(args) -> int:
    """Open the main window (scripted when ``args.screenshot`` is set); returns an exit code."""
    app = _application()
    from .main_window import MainWindow

    screenshot = getattr(args, "screenshot", None)
    window = MainWindow(autosave_seconds=0 if screenshot else None)
    if screenshot:
        return _scripted(app, window, args, screenshot)
    window.show()
    window.offer_recovery()
    if window.document.state.is_empty and _load(window, args):
        window.start_stepping()  # ready to step: the triangulation and the first step shown
    return app.exec()


def _scripted(app, window, args, screenshot) -> int:
    window.resize(*SCREENSHOT_SIZE)
    window.show()
    _load(window, args)
    app.processEvents()
    if not window.document.state.is_empty:
        steps = getattr(args, "steps", None)
        if steps is None:
            window.mesh_now(synchronous=True)
        elif window.start_stepping():
            # N real steps of the refinement, then the plan of step N + 1 is drawn.
            window.stepper.advance(int(steps))
    ok = window.save_screenshot(screenshot, SCREENSHOT_SIZE)
    # Nothing was edited: close without prompting and leave no timers or threads behind.
    window.document.undo_stack.setClean()
    window.close()
    window.deleteLater()
    app.processEvents()
    if not ok:
        print(f"leppmesh: cannot write the screenshot {screenshot}", file=sys.stderr)
        return 1
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="leppmesh-gui")
    parser.add_argument("--example")
    parser.add_argument("--open")
    parser.add_argument("--steps", type=int)
    parser.add_argument("--screenshot")
    return run_gui(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
