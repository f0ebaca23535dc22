"""The warnings of a process whose kernels run slower than they could: why the ahead-of-time
module does not serve, why numba compiles. One line per cause, kept from the start of the
process and written where :func:`set_debug` says (the CLI's ``--debug``: stderr), so that a
cold start never changes speed without a word. A leaf module."""

from __future__ import annotations

import sys
import threading

PREFIX = "leppmesh: warning: "

_lock = threading.Lock()
_said: dict[str, str] = {}  # cause -> its line, in the order they came
_stream = None


def warn(cause: str, text: str) -> None:
    """Record ``text`` for ``cause`` (only its first time), and write it when debugging."""
    with _lock:
        if cause in _said:
            return
        _said[cause] = text
        stream = _stream
    _write(stream, [text])


def set_debug(stream=sys.stderr) -> None:
    """Write the warnings to ``stream`` from now on (``None``: nowhere), those so far first."""
    global _stream
    with _lock:
        _stream = stream
        lines = list(_said.values())
    _write(stream, lines)


def _write(stream, lines) -> None:
    if stream is None:
        return
    try:
        for line in lines:
            stream.write(f"{PREFIX}{line}\n")
        stream.flush()
    except (OSError, ValueError):  # a closed stream: the warning is not worth an error
        pass
