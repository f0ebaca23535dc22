"""Which machine code serves the kernels in this process: the ahead-of-time module or numba's
JIT, decided once, and the switch from the first to the second (see the package docstring).
"""

from __future__ import annotations

import functools
import importlib
import json
import os
import sys
import threading

from . import debug, notice, signatures, sources
from .notice import env_flag

AOT_MODULE = "meshcore._aot"

# Set by _decide(): "aot" or "jit".
_mode: str | None = None
# Every Kernel made so far, in definition order.
_kernels: list[Kernel] = []
# The exports each kernel declared in its decorator, by (module, name), in definition order:
# what the ahead-of-time build compiles and what an AOT process binds.
_declared: dict[tuple[str, str], list[tuple[str, ...]]] = {}
# Called once the kernels are numba's (at once, for those registered in a JIT process).
_when_jit: list = []
# The loaded meshcore._aot in AOT mode.
_aot_module = None
# Held while the process decides or switches (the app calls kernels from a worker thread);
# _switching is true while require_jit() runs.
_lock = threading.RLock()
_switching = False


def aot_status():
    """(the ``meshcore._aot`` module, None) if it loads and was built from the current
    sources, else (None, why not). Never raises: any failure means the JIT."""
    try:
        module = importlib.import_module(AOT_MODULE)
    except ModuleNotFoundError as error:
        if error.name == AOT_MODULE:
            return None, ("there is no ahead-of-time module (python -m meshcore._compile.aot "
                          "builds it; it needs a C compiler)")
        return None, f"the ahead-of-time module fails to load ({error})"
    except Exception as error:  # a broken or foreign build
        return None, f"the ahead-of-time module fails to load ({type(error).__name__}: {error})"
    try:
        files = module.source_files().split(",")
        if module.source_digest() == sources.source_digest(files):
            return module, None
        recorded = json.loads(module.source_digests())
    except Exception as error:
        return None, (f"the ahead-of-time module is stale (built by another leppmesh: "
                      f"{type(error).__name__})")
    changed = sources.changed_sources(recorded)
    what = "another numba" if changed == ["numba"] else (
        "sources changed since it was built: " + ", ".join(changed) if changed else
        "built from other sources")
    return None, f"the ahead-of-time module is stale ({what})"


def load_aot():
    """The ``meshcore._aot`` module if it loads and was built from the current sources, else
    None."""
    return aot_status()[0]


def _freshen_numba_cache() -> None:
    elsewhere = sources.cache_elsewhere()
    if elsewhere:
        debug.warn("cache-elsewhere", f"numba's cache is kept in {elsewhere} (NUMBA_CACHE_DIR), "
                   "which leppmesh cannot check against its kernel sources: after an edit, "
                   "kernels inlined from another file may run as they were compiled before it")
    changed = sources.freshen_numba_cache()
    if changed:
        notice.cache_emptied(changed)


def _fall_back(why: str) -> None:
    debug.warn("jit", f"the kernels run on numba's JIT, not the ahead-of-time module: {why}")


def _decide() -> str:
    global _mode, _aot_module
    if _mode is None:
        with _lock:
            if _mode is None:
                if env_flag("NUMBA_DISABLE_JIT", 0):
                    debug.warn("jit", "the kernels run as plain Python (NUMBA_DISABLE_JIT=1)")
                    _mode = "jit"
                elif not env_flag("LEPPMESH_AOT", 1):
                    _fall_back("LEPPMESH_AOT=0")
                    _freshen_numba_cache()
                    _mode = "jit"
                else:
                    _aot_module, why = aot_status()
                    if _aot_module is None:
                        _fall_back(why)
                        _freshen_numba_cache()
                    _mode = "jit" if _aot_module is None else "aot"
    return _mode


def mode() -> str:
    """``"aot"`` while the kernels run from ``meshcore._aot``, ``"jit"`` once (or when) they
    are numba's dispatchers."""
    return _decide()


def declared_exports() -> dict[tuple[str, str], list[tuple[str, ...]]]:
    """The exports declared so far (by the decorators of the kernel modules imported), by
    (module, kernel name)."""
    return {key: list(value) for key, value in _declared.items()}


def njit(*args, export=None, **options):
    """numba's ``njit``, with the same arguments, plus ``export``: the argument types of the
    calls Python makes (one tuple of :mod:`~meshcore._compile.signatures` types, or a list of
    them), which the ahead-of-time build compiles. In an AOT process, a :class:`Kernel`."""
    exports = signatures.normalized(export)

    def declare(function):
        if exports:
            _declared[(function.__module__, function.__name__)] = exports
        if _decide() == "jit":
            import numba

            notice.watch_compiles()
            return numba.njit(*args, **options)(function)
        return Kernel(function, args, options, exports)

    if args and callable(args[0]):  # bare @njit
        return njit(*args[1:], export=export, **options)(args[0])
    return declare


def when_jit(callback) -> None:
    """Call ``callback()`` once the kernels are numba's: at once in a JIT process (not under
    ``NUMBA_DISABLE_JIT=1``), else when the process switches."""
    with _lock:
        _when_jit.append(callback)
        if _decide() == "jit" and not env_flag("NUMBA_DISABLE_JIT", 0):
            callback()


class Kernel:
    """A kernel in an AOT process: calls the matching export of ``meshcore._aot``, or switches
    the process to numba (see the package docstring) and calls the dispatcher."""

    def __init__(self, py_func, numba_args, numba_options, exports):
        functools.update_wrapper(self, py_func)
        self.py_func = py_func
        self.exports = exports
        self._numba_args = numba_args
        self._numba_options = numba_options
        self._bound = None        # [(argument checks, compiled function)], bound on first call
        self.dispatcher = None    # numba's, once the process has switched
        _kernels.append(self)

    def __call__(self, *args, **kwargs):
        if _mode != "jit":
            if self._bound is None:
                self._bound = self._bind_exports()
            if not kwargs:
                for checks, compiled in self._bound:
                    if len(args) == len(checks) and all(map(signatures.accepts, checks, args)):
                        return compiled(*args)
            call = self._describe(args, kwargs)
            _record_miss(self.py_func, args)
            require_jit(f"{call} matches no export" if self.exports else
                        f"{call} is not exported (compiled code calls it, Python should not)")
        return self.dispatcher(*args, **kwargs)

    def _bind_exports(self):
        module, name = self.py_func.__module__, self.py_func.__name__
        return [([signatures.parse_argument_type(t) for t in argument_types],
                 getattr(_aot_module, signatures.export_name(module, name, index)))
                for index, argument_types in enumerate(self.exports)]

    def _describe(self, args, kwargs) -> str:
        types = [signatures.describe(value) for value in args]
        types += [f"{key}={signatures.describe(value)}" for key, value in kwargs.items()]
        return f"{self.py_func.__module__}.{self.py_func.__name__}({', '.join(types)})"

    @property
    def _numba_type_(self):
        # numba asks for this when it types a Kernel: some numba code calls it.
        require_jit(f"numba code calls {self.py_func.__module__}.{self.py_func.__name__}")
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

        declared = self._numba_args[0]
        with typeinfer.register_dispatcher(self.dispatcher):
            for signature in [declared] if isinstance(declared, str) else declared:
                self.dispatcher.compile(signature)
        self.dispatcher.disable_compile()

    def __repr__(self):
        return f"<meshcore kernel {self.py_func.__module__}.{self.py_func.__qualname__}>"


def require_jit(why: str = "numba code of its own calls the kernels") -> None:
    """Make every kernel numba's dispatcher from now on (a no-op in a JIT process): imports
    numba, makes the dispatchers, runs the :func:`when_jit` callbacks and rebinds the globals
    of every loaded module that hold a :class:`Kernel`. Called before any kernel module is
    imported, it just keeps the process on the JIT (the AOT module is not loaded). ``why``
    is the reason the ``--debug`` warning gives."""
    global _mode, _switching
    if _mode == "jit":
        return
    with _lock:
        if _mode is None:
            if not env_flag("NUMBA_DISABLE_JIT", 0):
                _fall_back(why)
                _freshen_numba_cache()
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
            debug.warn("jit", f"the kernels switch from the ahead-of-time module to numba's "
                       f"JIT: {why}")
            _freshen_numba_cache()
            notice.watch_compiles()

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
            for callback in _when_jit:
                callback()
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


# Calls no export served, as "module.kernel(numba types)", when LEPPMESH_AOT_MISSES names a
# file to append them to (the instrumentation that keeps the declared exports complete).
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
