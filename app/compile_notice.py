"""numba's one-time compile, said in the app: its notice and progress in the status bar.

An installation built by ``pip install .`` or ``make`` carries the compiled kernels, so the
app's first step loads them in about a second. Where numba must compile them (the cache
missed: another CPU, another numba, an edited kernel), the first step would freeze the window
for a minute or two without a word; instead the status bar says what is going on, how far it
got and about how long it takes, repainted as it goes (input waits).
"""

from __future__ import annotations

from PySide6 import QtCore, QtWidgets

from meshcore import _compile


class _Relay(QtCore.QObject):
    # Queued into the GUI thread when numba compiles in a worker.
    text = QtCore.Signal(str)


def show_compiles_in(window):
    """Show numba's compiles of this process in ``window``'s status bar (``show_message``);
    returns a function that stops it."""
    relay = _Relay(window)
    relay.text.connect(window.show_message)

    def listener(progress: _compile.CompileProgress) -> None:
        notice = progress.notice()
        text = notice[0].upper() + notice[1:]
        app = QtWidgets.QApplication.instance()
        if app is not None and QtCore.QThread.currentThread() is app.thread():
            # Compiling in the GUI thread, which cannot run its event loop meanwhile: paint
            # the status bar's label at once. No processEvents: a timer or click handled in
            # the middle of a compile could start more work there.
            window.show_message(text)
            window.message_label.repaint()
        else:
            relay.text.emit(text)  # queued into the GUI thread

    stop = _compile.on_compile(listener)
    # A window closed and deleted says nothing more (its relay goes with it).
    window.destroyed.connect(lambda *_: stop())
    relay.destroyed.connect(lambda *_: stop())
    return stop
