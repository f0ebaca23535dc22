"""Compilation in one place: how leppmesh's kernels become machine code, and how a process says
when that costs it time. The kernel modules decorate with :func:`njit` from here, not from
numba, and declare at each ``def`` the calls Python makes of that kernel::

    from ._compile import INT32S, INT64, njit

    @njit(cache=True, export=(INT32S, INT64))
    def half_edges_by_origin(tri, n_vertices): ...

Two stores of machine code serve the kernels, both filled once per installation:

- **numba's cache** (``__pycache__`` beside the sources), filled by numba's JIT at a kernel's
  first call, or ahead by ``python -m meshcore._compile.warmup`` (``make``, the wheel build).
  :mod:`.sources` empties it whenever any kernel source changed (numba keys a function on
  its own file, but its code holds what it inlined from others).
- **the ahead-of-time module** ``meshcore._aot``, built by ``python -m meshcore._compile.aot``
  (:mod:`.aot`, with ``numba.pycc``) from the ``export=`` declarations, and nothing else. A
  process that uses it never imports numba.

:mod:`.dispatch` decides once per process, at the first kernel import:

- **AOT** when ``meshcore._aot`` loads and each file it was built from is unchanged (so an
  edited kernel never runs stale code): :func:`njit` returns a :class:`~.dispatch.Kernel`,
  a plain Python object that calls the export whose declared types the arguments have;
- **JIT** otherwise (no module, a stale or broken one, ``LEPPMESH_AOT=0``,
  ``NUMBA_DISABLE_JIT=1``): :func:`njit` is numba's own, with its options as written.

An AOT process switches to the JIT for good (:func:`require_jit`) the first time a kernel is
called with arguments no export declares, numba code calls a kernel (numba types a
:class:`~.dispatch.Kernel`), or code asks for it (the packed stepping call, the app, which
steps through numba code). The switch makes each kernel's dispatcher and rebinds every module
global that holds a :class:`~.dispatch.Kernel` to it: numba resolves a callee through its
caller's globals, and inlines it (``inline="always"``) only when it finds a dispatcher there.
Numba code of your own that calls meshcore's kernels should call :func:`require_jit` before
importing them, so that those it references are inlined.

**What the ahead-of-time module buys** (benchmarks/bench_startup.py, in
benchmarks/RESULTS.md): ``leppmesh mesh`` on a bundled example starts and finishes in about
0.6 s with it and 2.6 s on numba's cache alone (about 2 s of wall time and 1.3 to 1.5 s of CPU
per command, a factor 4: numba's import and its cached kernels' load). The app's first step
gains nothing (about 3 s either way): the app switches to the JIT at once. Kept for the
command line and the API, then, at the cost of this subpackage's :class:`~.dispatch.Kernel`,
the switch, the build (``numba.pycc``, pending deprecation since numba 0.57; numba is pinned,
``==0.68.1``, the version tested) and one ``export=`` per kernel that Python calls.

**Never silently slower.** Falling back from the AOT module to the JIT costs a command about
2 s (numba and its cached kernels load); a cache miss costs minutes of compiling. Each
cause is recorded once per process, with why (no module, a stale one naming the files that
changed, the kernel and argument types no export matched, the cache emptied for edited
sources, the kernel numba did not find in its cache), and the CLI's ``--debug`` prints it
as one ``leppmesh: warning:`` line (:func:`set_debug`). A compile is also announced without
``--debug``, by the notice of :mod:`.notice` (on stderr, and in the app's status bar).

Compiled code that must call back into the interpreter (the exact rational fallbacks of the
predicates) uses :func:`interpreted` instead of numba's ``objmode``, which pycc cannot build.
"""

from __future__ import annotations

from .debug import set_debug
from .dispatch import aot_status, declared_exports, load_aot, mode, njit, require_jit
from .interpreted import interpreted
from .notice import CompileProgress, compile_counts, on_compile, set_compile_notice
from .signatures import (
    BOOL_ROWS,
    BOOLEAN,
    BOOLS,
    BYTES,
    FLOAT64,
    FLOAT_ROWS,
    FLOATS,
    INT8S,
    INT32_ROWS,
    INT32S,
    INT64,
    INT64_ROWS,
    INT64S,
    POINTS,
)
from .sources import kernel_modules

__all__ = [
    "BOOLEAN", "BOOLS", "BOOL_ROWS", "BYTES", "FLOAT64", "FLOATS", "FLOAT_ROWS", "INT8S",
    "INT32S", "INT32_ROWS", "INT64", "INT64S", "INT64_ROWS", "POINTS", "CompileProgress",
    "aot_status", "compile_counts", "declared_exports", "interpreted", "kernel_modules",
    "load_aot", "mode", "njit", "on_compile", "require_jit", "set_compile_notice", "set_debug",
]
