"""numba's one-time compile is said in the app's status bar (app/compile_notice.py)."""

from __future__ import annotations

from app.compile_notice import show_compiles_in
from meshcore._compile import notice


def test_the_status_bar_says_when_numba_compiles(window):
    before = list(notice._listeners)
    stop = show_compiles_in(window)
    (listener,) = [f for f in notice._listeners if f not in before]
    listener(notice.CompileProgress(0, 70, 0.0, 120.0, first=True))
    assert window.message_label.text() == (
        "Compiling the numba kernels, once for this installation (about 2 minutes; later runs "
        "load them from numba's cache)")
    listener(notice.CompileProgress(12, 70, 31.4, 120.0, first=False))
    assert window.message_label.text() == (
        "Compiling the numba kernels (once): 12 of about 70 functions, 31 s")
    stop()
    assert notice._listeners == before


def test_the_progress_drops_the_estimate_once_it_is_passed():
    progress = notice.CompileProgress(200, 190, 95.0, 180.0, first=False)
    assert progress.notice() == "compiling the numba kernels (once): 200 functions, 95 s"


def test_a_deleted_window_does_not_break_a_later_compile(qtbot):
    # run_gui registers the listener for its window; tests (and the app) delete windows, and
    # numba compiling later in the same process must not call into a deleted one.
    from PySide6 import QtWidgets

    from app.main_window import MainWindow

    before = list(notice._listeners)
    window = MainWindow(autosave_seconds=0)
    show_compiles_in(window)
    assert len(notice._listeners) == len(before) + 1
    window.deleteLater()
    QtWidgets.QApplication.sendPostedEvents(None, 0)  # QEvent.DeferredDelete: deletes it
    qtbot.waitUntil(lambda: notice._listeners == before, timeout=5000)


def test_a_failing_listener_is_dropped_and_the_compile_goes_on():
    # What a deleted window's relay did in a fresh-clone make test ("Signal source has been
    # deleted", raised inside numba's compile: 15 tests failed).
    import numba

    def broken(progress):
        raise RuntimeError("Signal source has been deleted")

    notice.watch_compiles()
    stop = notice.on_compile(broken)
    try:
        assert numba.njit(lambda x: x + 1)(1) == 2
        assert broken not in notice._listeners
    finally:
        stop()
