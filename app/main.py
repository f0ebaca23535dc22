"""Start the app: ``run_gui(args)``, used by ``leppmesh gui``.

With ``args.screenshot`` the app runs as a script: it loads the geometry, meshes it, takes
``args.steps`` refinement steps (when stepping exists), renders the window at 1280x800 into
the PNG and returns 0 without entering the event loop (works under QT_QPA_PLATFORM=offscreen).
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
    if window.document.state.is_empty:
        _load(window, args)
    return app.exec()


def _scripted(app, window, args, screenshot) -> int:
    window.resize(*SCREENSHOT_SIZE)
    window.show()
    _load(window, args)
    app.processEvents()
    if not window.document.state.is_empty:
        window.mesh_now(synchronous=True)
        steps = getattr(args, "steps", None) or 0
        if steps and window.stepper.available and window.stepper.base_mesh is not None:
            for _ in range(int(steps)):
                if window.stepper.step() is None:
                    break
            window._stepper_peek(window.stepper.peek())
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
