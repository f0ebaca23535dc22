"""Saying so while numba compiles: the notice a user sees (``leppmesh: compiling the numba
kernels, once ...`` on stderr, the app's status bar), its progress, and under ``--debug`` the
warning that names the first kernel numba did not find in its cache and why.

numba fires its compile event only when it compiles: loading a cached kernel says nothing.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time

from . import debug
from .sources import PACKAGE_DIR

# Beside numba's cache: how many functions the last full warm-up compiled, and in how long
# (meshcore._compile.warmup writes it), for the estimate of the notice below.
COMPILE_RECORD = "numba-compile.json"
# The estimate before any warm-up ran here: the whole set (numba's compile events, its own
# helpers included), measured on this project's 2-core machine under load.
_DEFAULT_RECORD = {"functions": 190, "seconds": 180.0}

_lock = threading.Lock()
# Why numba's cache may miss in this process (set by whoever empties or bypasses it): the
# clause the cache-miss warning ends with.
_cache_state = {"why": None}


def env_flag(name: str, default: int) -> int:
    """An integer environment setting, read the way numba reads its own (``int(value)``)."""
    value = os.environ.get(name, "").strip()
    try:
        return int(value) if value else default
    except ValueError:
        return default


def cache_emptied(changed: list[str]) -> None:
    """Say, in the cache-miss warning, that the cache was emptied for these changed sources."""
    shown = ", ".join(changed[:4]) + (f" and {len(changed) - 4} more" if len(changed) > 4 else "")
    _cache_state["why"] = f"the cache was emptied, kernel sources changed: {shown}"


class CompileProgress:
    """What a listener of :func:`on_compile` is told, once when numba starts compiling a
    kernel in this process (``first``) and after each function it compiled: the number
    compiled so far, the number a full compile makes (``expected``), the seconds since the
    first, and the estimated seconds of a full compile (``estimate``)."""

    __slots__ = ("compiled", "expected", "seconds", "estimate", "first")

    def __init__(self, compiled, expected, seconds, estimate, first):
        self.compiled, self.expected, self.seconds = compiled, expected, seconds
        self.estimate, self.first = estimate, first

    def notice(self) -> str:
        """The line to show the user."""
        if self.first:
            return (f"compiling the numba kernels, once for this installation (about "
                    f"{_duration(self.estimate)}; later runs load them from numba's cache)")
        of = f" of about {self.expected}" if self.compiled < self.expected else ""
        return (f"compiling the numba kernels (once): {self.compiled}{of} functions, "
                f"{self.seconds:.0f} s")


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.0f} minutes"


def compile_record(root=PACKAGE_DIR) -> dict:
    """The last warm-up's count and time of a full compile here, or the default estimate."""
    try:
        record = json.loads((root / "__pycache__" / COMPILE_RECORD).read_text())
        return {"functions": int(record["functions"]), "seconds": float(record["seconds"])}
    except (OSError, ValueError, KeyError, TypeError):
        return dict(_DEFAULT_RECORD)


class _Notice:
    """The default listener: the notice and a progress line every few seconds on stderr."""

    INTERVAL = 5.0

    def __init__(self):
        self.stream = sys.stderr
        self.last = None

    def __call__(self, progress: CompileProgress) -> None:
        stream = self.stream
        # LEPPMESH_COMPILE_NOTICE=0: never (the test suite, whose checks of a command's output
        # must not depend on whether numba's cache is warm).
        if stream is None or not env_flag("LEPPMESH_COMPILE_NOTICE", 1):
            return
        if not progress.first and self.last is not None and (
                progress.seconds - self.last < self.INTERVAL):
            return
        self.last = progress.seconds
        # On a terminal, over a progress line the command may have left open (its \\r).
        start = "\r" if getattr(stream, "isatty", lambda: False)() else ""
        try:
            stream.write(f"{start}leppmesh: {progress.notice()}\n")
            stream.flush()
        except (OSError, ValueError):  # a closed stream: the notice is not worth an error
            pass


_notice = _Notice()
_listeners: list = [_notice]
_watch = None  # the numba event listener, once registered


def set_compile_notice(stream) -> None:
    """Where the default notice goes (``None``: nowhere; the CLI's ``--quiet``)."""
    _notice.stream = stream


def on_compile(listener):
    """Call ``listener(progress)`` (a :class:`CompileProgress`) when numba compiles kernels in
    this process, from the compiling thread; returns a function that removes it."""
    _listeners.append(listener)
    return lambda: _listeners.remove(listener) if listener in _listeners else None


def compile_counts() -> tuple[int, float]:
    """Functions numba compiled in this process (cache loads are not counted) and the seconds
    from the first compile to the last."""
    if _watch is None:
        return 0, 0.0
    return _watch.compiled, _watch.span


def _kernel_call(data) -> str:
    """``module.kernel(argument types)`` of a numba compile event."""
    dispatcher = data.get("dispatcher") if isinstance(data, dict) else None
    function = getattr(dispatcher, "py_func", None)
    name = (f"{function.__module__}.{function.__qualname__}" if function is not None
            else "a function")
    args = data.get("args") if isinstance(data, dict) else None
    return f"{name}({', '.join(map(str, args))})" if args is not None else name


def watch_compiles() -> None:
    """Register, once, the numba listener that tells :func:`on_compile`'s listeners (and the
    debug warning, at the first compile)."""
    global _watch
    if _watch is not None:
        return
    with _lock:
        if _watch is not None:
            return
        from numba.core import event

        class Watch(event.Listener):
            # One function can take numba half a minute: while any compile is under way, a
            # ticker thread tells the listeners too, every TICK seconds.
            TICK = 5.0

            def __init__(self):
                self.compiled = 0
                self.depth = 0
                self.started = None
                self.span = 0.0
                self.record = None
                self.wake = threading.Event()

            def _tell(self, first):
                if self.record is None:
                    self.record = compile_record()
                progress = CompileProgress(self.compiled, self.record["functions"],
                                           self.span, self.record["seconds"], first)
                for listener in list(_listeners):
                    try:
                        listener(progress)
                    except Exception:  # noqa: BLE001 - a notice must never fail a compile
                        # (an app listener whose window is gone, say): drop it.
                        if listener in _listeners:
                            _listeners.remove(listener)

            def _tick(self):
                while True:
                    self.wake.wait()
                    time.sleep(self.TICK)
                    if self.depth > 0:
                        self.span = time.perf_counter() - self.started
                        self._tell(first=False)
                    else:
                        self.wake.clear()

            def on_start(self, ev):
                self.depth += 1
                if self.started is None:
                    self.started = time.perf_counter()
                    why = _cache_state["why"] or (
                        "not in numba's cache (a first run here, another CPU or numba, or "
                        "argument types never compiled before)")
                    debug.warn("compile", f"numba compiles kernels, starting with "
                               f"{_kernel_call(ev.data)}: {why}")
                    self._tell(first=True)
                    threading.Thread(target=self._tick, name="leppmesh-compile-notice",
                                     daemon=True).start()
                self.wake.set()

            def on_end(self, ev):
                self.depth -= 1
                self.compiled += 1
                self.span = time.perf_counter() - self.started
                self._tell(first=False)

        _watch = Watch()
        event.register("numba:compile", _watch)
