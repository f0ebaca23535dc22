"""``python -m meshcore._compile.aot``: compile the kernels' declared exports into
``meshcore._aot``, ahead of time, so that a command or script never loads numba.

``numba.pycc`` compiles each export (a kernel's ``export=`` argument types, declared in its
decorator) from the kernel's own source, with numba, into one extension module; the kernels
they call are compiled into it too. The module also carries a digest of each package file the
kernels were compiled from (every ``meshcore`` module loaded to build it) and of numba's
version: :func:`meshcore._compile.dispatch.aot_status` uses it only while those still match,
and names the files that changed when they do not. Building takes a few minutes and needs a C
compiler (for numba's runtime helpers); without one, leppmesh runs on numba's JIT.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from . import dispatch, sources
from .signatures import export_name

MODULE_NAME = "_aot"


class BuildError(RuntimeError):
    """The AOT module could not be built (no C compiler, or numba failed)."""


def _constant(value: str):
    def constant():
        return value

    return constant


@contextlib.contextmanager
def _fresh_flags_per_export():
    """Give each export its own copy of pycc's compiler flags.

    pycc compiles every export with one shared Flags object, and numba's inliner
    (``InlineWorker.run_untyped_passes``, for ``inline="always"`` callees) sets
    ``enable_ssa = False`` on the flags it is handed: every export after the first that
    inlines anything would then be typed without SSA, and fail where a name is rebound to
    another type (``_, stack, _, _ = legalize(...)``). The JIT makes fresh flags per compile.
    """
    from numba.pycc import compiler

    shared = compiler.compile_extra

    def compile_extra(typingctx, targetctx, func, args, return_type, flags, *rest, **options):
        return shared(typingctx, targetctx, func, args, return_type, flags.copy(), *rest,
                      **options)

    compiler.compile_extra = compile_extra
    try:
        yield
    finally:
        compiler.compile_extra = shared


def planned_exports() -> dict[tuple[str, str], list[tuple[str, ...]]]:
    """What a build compiles: every kernel module imported, the exports their decorators
    declare (and nothing else)."""
    for name in sources.kernel_modules():
        importlib.import_module(name)
    return dispatch.declared_exports()


def build(output_dir: Path | None = None, verbose: bool = False) -> Path:
    """Compile :func:`planned_exports` into ``meshcore/_aot.<abi>.so`` (or into
    ``output_dir``); returns its path. The file is replaced whole, so a running process never
    sees half of it. Raises :class:`BuildError`."""
    try:
        from numba.pycc import CC
        from numba.pycc.platform import external_compiler_works
    except ImportError as error:  # numba.pycc needs setuptools on Python 3.12+
        raise BuildError(f"numba.pycc is unavailable ({error})") from error
    if not external_compiler_works():
        raise BuildError("no working C compiler (numba.pycc needs one for its runtime helpers)")
    from numba.core import sigutils

    dispatch.require_jit("the ahead-of-time build compiles with numba")
    target = Path(output_dir) if output_dir is not None else sources.PACKAGE_DIR
    scratch = Path(tempfile.mkdtemp(prefix=".aot-build-", dir=target))
    try:
        cc = CC(MODULE_NAME, source_module=__name__)
        cc.output_dir = str(scratch)
        # Built on the machine that runs it, unless a wheel for others is wanted (setup.py).
        cc.target_cpu = os.environ.get("LEPPMESH_AOT_CPU", "").strip() or "host"
        if cc.target_cpu == "generic":
            cc.target_cpu = ""  # pycc's own default: no CPU-specific instructions
        cc.verbose = verbose
        for (module, name), signatures in planned_exports().items():
            dispatcher = getattr(importlib.import_module(module), name)
            for index, argument_types in enumerate(signatures):
                args, _ = sigutils.normalize_signature(f"({', '.join(argument_types)},)")
                if args not in dispatcher.overloads:
                    dispatcher.compile(args)
                return_type = dispatcher.overloads[args].signature.return_type
                cc.export(export_name(module, name, index), return_type(*args))(
                    dispatcher.py_func)
        # The sources numba read: every meshcore module loaded now (a kernel's globals, and
        # its declared exports, can only come from those), but of this subpackage only the
        # modules that shape machine code.
        files = set(sources.COMPILER_SOURCES)
        for module_name, module in list(sys.modules.items()):
            path = getattr(module, "__file__", None)
            if (module_name.split(".")[0] == "meshcore" and path and path.endswith(".py")
                    and Path(path).resolve().is_relative_to(sources.PACKAGE_DIR)):
                name = Path(path).resolve().relative_to(sources.PACKAGE_DIR).as_posix()
                if not name.startswith(f"{sources.COMPILE_DIR}/"):
                    files.add(name)
        files = sorted(files)
        cc.export("source_files", "unicode_type()")(_constant(",".join(files)))
        cc.export("source_digest", "unicode_type()")(_constant(sources.source_digest(files)))
        cc.export("source_digests", "unicode_type()")(
            _constant(json.dumps(sources.file_digests(files), sort_keys=True)))
        try:
            with _fresh_flags_per_export():
                cc.compile()
        except Exception as error:
            raise BuildError(f"numba.pycc failed: {type(error).__name__}: {error}") from error
        built = scratch / cc.output_file
        final = target / cc.output_file
        os.replace(built, final)
        return final
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m meshcore._compile.aot",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--if-stale", action="store_true",
                        help="build only when the module is missing or stale")
    parser.add_argument("--verbose", action="store_true", help="show the compiler commands")
    args = parser.parse_args(argv)
    if args.if_stale:
        module, why = dispatch.aot_status()
        if module is not None:
            print("AOT kernels are up to date")
            return 0
        print(f"AOT kernels rebuilt: {why}")
    started = time.perf_counter()
    try:
        path = build(verbose=args.verbose)
    except BuildError as error:
        print(f"AOT kernels not built: {error}; leppmesh will use numba's JIT "
              f"(slower start-up)", file=sys.stderr)
        return 1
    print(f"AOT kernels compiled into {path.name} ({time.perf_counter() - started:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
