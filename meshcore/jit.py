"""Compiled kernels without numba's start-up: the ahead-of-time module when it is fresh, numba's
JIT otherwise. The kernel modules decorate with :func:`njit` from here, not from numba.

Loading numba and its cached kernels costs a whole command about 0.7 s. :mod:`meshcore.aot`
compiles the kernels that Python code calls (its ``EXPORTS``) with ``numba.pycc`` into the
extension module ``meshcore._aot``, from the very same source, and records a digest of the
files it was built from. At the first kernel import this module decides, once per process:

- **AOT**: ``meshcore._aot`` loads and its digest matches the current sources (so an edited
  kernel never runs stale code). :func:`njit` then returns a :class:`Kernel`, a plain Python
  object that calls the module's export when the arguments have exactly the types it was
  compiled for, and numba is never imported;
- **JIT** otherwise (no module, a stale or broken one, ``LEPPMESH_AOT=0``, or
  ``NUMBA_DISABLE_JIT=1``): :func:`njit` is numba's own, with its options (``cache=True``,
  ``inline="always"``, explicit signatures) as written.

An AOT process switches to the JIT for good, by :func:`require_jit`, the first time

- a kernel is called from Python with arguments no export matches (a kernel that is not
  exported, other dtypes, a non-contiguous or read-only array);
- numba types a :class:`Kernel` (numba code calls one: ``_numba_type_`` below);
- any code calls :func:`require_jit` itself.

The switch imports numba, makes each kernel's dispatcher, and rebinds every module global
that holds a :class:`Kernel` (``from .kernels import legalize`` included) to its dispatcher:
numba resolves a callee through its caller's globals when it compiles the caller, and inlines
it (``inline="always"``) only when it finds a real dispatcher there. From then on the
kernels are numba's dispatchers, exactly as in a JIT process.

**Numba code of your own that calls meshcore's kernels** (a module that defines a structref,
say, and calls ``loop.advance`` from an ``@njit`` function) should call :func:`require_jit`
before importing them::

    from meshcore import jit
    jit.require_jit()
    from meshcore.refinement.loop import advance   # now numba's dispatcher

Without it, it still works (typing a :class:`Kernel` switches to the JIT and hands numba the
dispatcher), but the kernels it references directly are not inlined.

A :class:`Kernel` kept elsewhere (``from meshcore.refinement.loop import advance`` in a module
loaded before the switch, a reference in a list) still works after it: called from Python it calls
the dispatcher, and numba typing it gets the dispatcher.

Compiled code that must call back into the interpreter (the exact rational fallbacks of the
predicates, say) uses :func:`interpreted` instead of numba's ``objmode``: pycc refuses an
``objmode`` block in an exported function, and one in a function it calls crashes the module
when it runs (its numba environment is missing there).
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import importlib.util
import os
import sys
import threading
from pathlib import Path

import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parent

# Set by _decide(): "aot" or "jit".
_mode: str | None = None
# Every Kernel made so far, in definition order, and every interpreted function.
_kernels: list[Kernel] = []
_interpreted: list[tuple] = []
# The loaded meshcore._aot in AOT mode.
_aot_module = None
# Held while the process decides or switches (the app calls kernels from a worker thread);
# _switching is true while require_jit() runs.
_lock = threading.RLock()
_switching = False


def _env_flag(name: str, default: int) -> int:
    """An integer environment setting, read the way numba reads its own (``int(value)``)."""
    value = os.environ.get(name, "").strip()
    try:
        return int(value) if value else default
    except ValueError:
        return default


def numba_identity() -> bytes:
    """Bytes that change with the installed numba (its version file), found without importing
    it; empty when numba is not installed."""
    spec = importlib.util.find_spec("numba")
    if spec is None or not spec.submodule_search_locations:
        return b""
    version_file = Path(list(spec.submodule_search_locations)[0]) / "_version.py"
    try:
        return version_file.read_bytes()
    except OSError:
        return b""


def source_digest(files: list[str], root: Path = PACKAGE_DIR) -> str:
    """SHA-256 over the named package files (paths relative to ``root``, the package) and
    numba's identity: what the AOT module's machine code was made from."""
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode() + b"\0")
        try:
            digest.update((root / name).read_bytes())
        except OSError:
            digest.update(b"<missing>")
        digest.update(b"\0")
    digest.update(numba_identity())
    return digest.hexdigest()


def load_aot():
    """The ``meshcore._aot`` module if it loads and was built from the current sources, else
    None (never raises: any failure means the JIT)."""
    try:
        _aot = importlib.import_module(f"{__package__}._aot")
    except Exception:
        return None
    try:
        files = _aot.source_files().split(",")
        if _aot.source_digest() != source_digest(files):
            return None
    except Exception:
        return None
    return _aot


# Beside numba's cache files: the digest of the kernel sources they were compiled from.
CACHE_STAMP = "numba-sources.sha256"


# Modules that define no kernel but whose values the kernels compile in as constants (the
# refinement's named state): an edit there changes the machine code as much as a kernel's.
CONSTANT_SOURCES = ("refinement/state.py",)


def kernel_sources(root: Path = PACKAGE_DIR) -> list[str]:
    """The package's modules, subpackages included (paths relative to ``root``), that define
    kernels (a line starting ``@njit``) or constants they compile in (CONSTANT_SOURCES),
    and this one."""
    names = []
    for path in sorted(root.rglob("*.py")):
        name = path.relative_to(root).as_posix()
        text = path.read_text(encoding="utf-8", errors="replace")
        if name == "jit.py" or name in CONSTANT_SOURCES or "\n@njit" in text:
            names.append(name)
    return names


def kernel_modules(root: Path = PACKAGE_DIR) -> list[str]:
    """The modules of :func:`kernel_sources` that define kernels, by import name."""
    return [f"{__package__}.{name[:-3].replace('/', '.')}" for name in kernel_sources(root)
            if name != "jit.py" and name not in CONSTANT_SOURCES]


def freshen_numba_cache(root: Path = PACKAGE_DIR) -> bool:
    """Empty numba's cache of the package when a kernel source changed since it was filled;
    returns whether it did.

    numba keys a cached function on its own file only, but a kernel's machine code holds the
    kernels it inlines or calls from other files (the refinement loop holds kernels.py's flips,
    the stepping call holds the loop): editing one of those would leave stale code in the
    cache, run without a word. So the whole cache goes when any kernel source changes; a
    cache numba keeps elsewhere (``NUMBA_CACHE_DIR``, or a read-only package) is left alone.
    """
    cache = root / "__pycache__"
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    try:
        # Stamped before numba fills it, so that the next process does not empty it again.
        cache.mkdir(exist_ok=True)
    except OSError:
        return False
    digest = source_digest(kernel_sources(root), root)
    stamp = cache / CACHE_STAMP
    try:
        if stamp.read_text().strip() == digest:
            return False
    except OSError:
        pass
    try:
        # Subpackages keep their kernels' cache files in their own __pycache__.
        directories = {cache} | {(root / name).parent / "__pycache__"
                                 for name in kernel_sources(root)}
        for directory in sorted(directories):
            for path in [*directory.glob("*.nbi"), *directory.glob("*.nbc")]:
                path.unlink(missing_ok=True)
        temporary = cache / f"{CACHE_STAMP}.{os.getpid()}"
        temporary.write_text(digest + "\n")
        os.replace(temporary, stamp)
    except OSError:
        return False
    return True


def _decide() -> str:
    global _mode, _aot_module
    if _mode is None:
        with _lock:
            if _mode is None:
                if _env_flag("NUMBA_DISABLE_JIT", 0):
                    _mode = "jit"
                elif not _env_flag("LEPPMESH_AOT", 1):
                    freshen_numba_cache()
                    _mode = "jit"
                else:
                    _aot_module = load_aot()
                    if _aot_module is None:
                        freshen_numba_cache()
                    _mode = "jit" if _aot_module is None else "aot"
    return _mode


def mode() -> str:
    """``"aot"`` while the kernels run from ``meshcore._aot``, ``"jit"`` once (or when) they
    are numba's dispatchers."""
    return _decide()


def njit(*args, **options):
    """numba's ``njit``, with the same arguments; in an AOT process, a :class:`Kernel`."""
    if _decide() == "jit":
        import numba

        watch_compiles()
        return numba.njit(*args, **options)
    if args and callable(args[0]):
        return Kernel(args[0], args[1:], options)
    return lambda function: Kernel(function, args, options)


class Kernel:
    """A kernel in an AOT process: calls the matching export of ``meshcore._aot``, or switches
    the process to numba (see the module docstring) and calls the dispatcher."""

    def __init__(self, py_func, numba_args, numba_options):
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self._numba_args = numba_args
        self._numba_options = numba_options
        self._exports = None      # [(argument checks, compiled function)], bound on first call
        self.dispatcher = None    # numba's, once the process has switched
        _kernels.append(self)

    def __call__(self, *args, **kwargs):
        if _mode != "jit":
            if self._exports is None:
                self._exports = _bound_exports(self.py_func)
            if not kwargs:
                for checks, compiled in self._exports:
                    if len(args) == len(checks) and all(map(_accepts, checks, args)):
                        return compiled(*args)
            _record_miss(self.py_func, args)
            require_jit()
        return self.dispatcher(*args, **kwargs)

    @property
    def _numba_type_(self):
        # numba asks for this when it types a Kernel: some numba code calls it.
        require_jit()
        from numba.core import types

        return types.Dispatcher(self.dispatcher)

    def _make_dispatcher(self, numba):
        # Without the signatures, which numba would compile at once (see require_jit).
        self.dispatcher = numba.njit(**self._numba_options)(self.py_func)

    def _compile_signatures(self):
        """What ``numba.njit(signatures)`` does after making the dispatcher."""
        if not self._numba_args:
            return
        from numba.core import typeinfer

        signatures = self._numba_args[0]
        with typeinfer.register_dispatcher(self.dispatcher):
            for signature in [signatures] if isinstance(signatures, str) else signatures:
                self.dispatcher.compile(signature)
        self.dispatcher.disable_compile()

    def __repr__(self):
        return f"<meshcore kernel {self.py_func.__module__}.{self.py_func.__qualname__}>"


def require_jit() -> None:
    """Make every kernel numba's dispatcher from now on (a no-op in a JIT process): imports
    numba, makes the dispatchers, registers the interpreted functions and rebinds the
    globals of every loaded module that hold a :class:`Kernel`. Called before any kernel
    module is imported, it just keeps the process on the JIT (the AOT module is not loaded)."""
    global _mode, _switching
    if _mode == "jit":
        return
    with _lock:
        if _mode is None:
            if not _env_flag("NUMBA_DISABLE_JIT", 0):
                freshen_numba_cache()
            _mode = "jit"
        if _mode == "jit" or _switching:
            # _switching: numba, compiling a kernel below, typed a Kernel held somewhere the
            # rebinding does not reach; its dispatcher exists already.
            return
    import numba
    from numba.core.compiler_lock import global_compiler_lock

    # numba's compiler lock is held throughout, taken before ours (the order in which numba,
    # typing a Kernel while it compiles, takes them): no other thread compiles while the
    # kernels change hands.
    with global_compiler_lock, _lock:
        if _mode == "jit" or _switching:
            return
        _switching = True
        try:
            freshen_numba_cache()
            watch_compiles()

            # Every dispatcher and every global first, compilation last: a kernel with an
            # explicit signature compiles at once, and its callees must be dispatchers then
            # (numba inlines a callee only when it finds its dispatcher). Except the globals
            # that hold a kernel with an explicit signature, rebound once it is compiled
            # (its callers type it through Kernel._numba_type_ meanwhile): another thread
            # (the app's GUI thread, while its warm-up thread switches) calling it from
            # Python before would have it compiled for its argument types, a cache key the
            # build did not store (numba keys a compile by the signature as given, here the
            # declared one), or, waiting for the lock, find its compilation disabled.
            for kernel in _kernels:
                kernel._make_dispatcher(numba)
            for entry in _interpreted:
                _register_interpreted(*entry)
            declared = _rebind_globals(lambda kernel: not kernel._numba_args)
            for kernel in _kernels:
                kernel._compile_signatures()
            _rebind_globals(declared.__contains__)
            _mode = "jit"
        finally:
            _switching = False


def _rebind_globals(chosen) -> set:
    """Replace each module global holding a :class:`Kernel` that ``chosen(kernel)`` accepts
    by its dispatcher; returns the kernels found and not chosen."""
    passed = set()
    for module in list(sys.modules.values()):
        namespace = getattr(module, "__dict__", None)
        if not isinstance(namespace, dict):
            continue
        for name, value in list(namespace.items()):
            if isinstance(value, Kernel):
                if chosen(value):
                    namespace[name] = value.dispatcher
                else:
                    passed.add(value)
    return passed


# -- matching arguments to the exports --------------------------------------------------------

# The Python and numpy types numba's typeof calls int64, float64 and boolean.
_SCALARS = {"int64": (int, np.int64), "float64": (float, np.float64), "boolean": (bool, np.bool_)}
# numpy's flag bits: C-contiguous, aligned, writeable (what numba's typeof calls "C", mutable,
# aligned: anything else is another numba type, hence another compiled function).
_C_ALIGNED_WRITEABLE = 0x0001 | 0x0100 | 0x0400


def parse_argument_type(text: str):
    """A check for one argument type in numba's notation, the subset the exports use:
    ``int64``, ``float64``, ``boolean`` or ``<dtype>[::1]`` / ``<dtype>[:, ::1]`` (C arrays)."""
    text = text.replace(" ", "")
    if "[" not in text:
        return ("scalar", _SCALARS[text])
    dtype, dims = text.split("[", 1)
    if not dims.endswith("::1]"):
        raise ValueError(f"only C-contiguous arrays are exported, not {text!r}")
    ndim = dims.count(":") - 1
    return ("array", (np.dtype("bool" if dtype == "boolean" else dtype), ndim))


def _accepts(check, value) -> bool:
    """Whether numba's typeof(value) is the type ``check`` stands for."""
    kind, spec = check
    if kind == "array":
        dtype, ndim = spec
        return (type(value) is np.ndarray and value.ndim == ndim and value.dtype == dtype
                and value.flags.num & _C_ALIGNED_WRITEABLE == _C_ALIGNED_WRITEABLE)
    python_type, numpy_type = spec
    kind_of_value = type(value)
    if kind_of_value is numpy_type:
        return True
    if kind_of_value is not python_type:
        return False
    # numba types a Python int outside int64 as uint64 (or not at all).
    return python_type is not int or -(2**63) <= value < 2**63


def _bound_exports(py_func):
    """[(argument checks, compiled function)] of the exports of ``py_func`` in the module."""
    from .aot_exports import export_name, exports_of

    bound = []
    for index, argument_types in enumerate(exports_of(py_func.__module__, py_func.__name__)):
        compiled = getattr(_aot_module, export_name(py_func.__module__, py_func.__name__, index))
        bound.append(([parse_argument_type(t) for t in argument_types], compiled))
    return bound


# Calls no export served, as "module.kernel(numba types)", when LEPPMESH_AOT_MISSES names a
# file to append them to (the instrumentation that keeps meshcore.aot_exports.EXPORTS complete).
def _record_miss(py_func, args) -> None:
    path = os.environ.get("LEPPMESH_AOT_MISSES")
    if not path:
        return
    import numba

    def numba_type(value) -> str:
        try:
            return str(numba.typeof(value))
        except Exception:  # a value numba has no type for: its Python type says enough
            return type(value).__name__

    types = ", ".join(map(numba_type, args))
    with open(path, "a") as out:
        out.write(f"{py_func.__module__}.{py_func.__name__}({types})\n")


# -- calling the interpreter from compiled code -----------------------------------------------


def interpreted(signature: str):
    """Declare a module-level Python function callable from compiled kernels, where it runs in
    the interpreter: numba's ``objmode`` for one call, in a form ``numba.pycc`` compiles too.

    ``signature`` is numba's, e.g. ``"boolean(float64, float64)"``; compiled callers convert
    their arguments to it. Python callers, and kernels under ``NUMBA_DISABLE_JIT=1``, just
    call the function. In compiled code the call holds the GIL, finds the function by module
    and name, and lets an exception it raises propagate out of the kernel.
    """

    def declare(function):
        if "." in function.__qualname__:
            raise TypeError(f"{function.__qualname__} must be a module-level function")
        entry = (function, signature)
        _interpreted.append(entry)
        if _decide() == "jit" and not _env_flag("NUMBA_DISABLE_JIT", 0):
            _register_interpreted(*entry)
        return function

    return declare


def _register_interpreted(function, signature: str) -> None:
    """Teach numba the type of ``function`` and how to call it through the Python C API."""
    from numba.core import cgutils, sigutils
    from numba.core.imputils import lower_builtin
    from numba.core.typing.templates import AbstractTemplate, infer_global

    argument_types, return_type = sigutils.normalize_signature(signature)
    typed = return_type(*argument_types)
    module_name, name = function.__module__, function.__qualname__

    # An explicit key: numba's default (the function itself) wants it bound in its module
    # already, and the decorator runs before that.
    key = f"meshcore.jit.interpreted:{module_name}.{name}"

    @infer_global(function, typing_key=key)
    class _Typing(AbstractTemplate):
        def generic(self, args, kws):
            return typed

    @lower_builtin(key, *argument_types)
    def _call(context, builder, sig, args):
        pyapi = context.get_python_api(builder)
        gil = pyapi.gil_ensure()
        module = pyapi.import_module(context.insert_const_string(builder.module, module_name))
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, module)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        callee = pyapi.object_getattr_string(module, name)
        pyapi.decref(module)
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, callee)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        boxed = [pyapi.from_native_value(t, v) for t, v in zip(argument_types, args)]
        result = pyapi.call_function_objargs(callee, boxed)
        for obj in boxed:
            pyapi.decref(obj)
        pyapi.decref(callee)
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, result)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        native = pyapi.to_native_value(return_type, result)
        pyapi.decref(result)
        with cgutils.if_unlikely(builder, native.is_error):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        pyapi.gil_release(gil)
        return native.value


# -- saying so while numba compiles -----------------------------------------------------------

# Beside numba's cache: how many functions the last full warm-up compiled, and in how long
# (meshcore.warmup writes it), for the estimate of the notice below.
COMPILE_RECORD = "numba-compile.json"
# The estimate before any warm-up ran here: the whole set (numba's compile events, its own
# helpers included), measured on this project's 2-core machine under load.
_DEFAULT_RECORD = {"functions": 190, "seconds": 180.0}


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


def compile_record(root: Path = PACKAGE_DIR) -> dict:
    """The last warm-up's count and time of a full compile here, or the default estimate."""
    import json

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
        if stream is None or not _env_flag("LEPPMESH_COMPILE_NOTICE", 1):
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


def watch_compiles() -> None:
    """Register, once, the numba listener that tells :func:`on_compile`'s listeners. numba
    fires its compile event only when it compiles: loading a cached kernel says nothing."""
    global _watch
    if _watch is not None:
        return
    with _lock:
        if _watch is not None:
            return
        import time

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
