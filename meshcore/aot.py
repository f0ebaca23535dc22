"""``python -m meshcore.aot``: compile the kernels that Python calls into ``meshcore._aot``, ahead
of time, so that a command or script never loads numba (see :mod:`meshcore.jit`).

``numba.pycc`` compiles each export below from the kernel's own source, with numba, into one
extension module; the kernels they call are compiled into it too. The module also carries a
digest of the package files the kernels were compiled from (every ``meshcore`` module loaded
to build it) and of numba's version: :func:`meshcore.jit.load_aot` uses it only while that
digest still matches. Building takes a minute or two and needs a C compiler (for numba's
runtime helpers); without one, leppmesh runs on numba's JIT as before.

``EXPORTS`` lists, per kernel, the argument types of every call that the command line and
the API make from Python (``mesh_geometry``, statistics, control volumes), in numba's
notation. It was found by instrumentation, and is kept complete the same way: with
``LEPPMESH_AOT_MISSES=FILE``, an AOT process appends to FILE each kernel call no export
served, with its numba types (tests/core/test_aot.py runs the batch path so and expects none).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

MODULE_NAME = "_aot"

POINTS = "float64[:, ::1]"    # (n, 2) float64
FLOATS = "float64[::1]"
INT8S = "int8[::1]"
INT32S = "int32[::1]"
INT32_ROWS = "int32[:, ::1]"
INT64S = "int64[::1]"
INT64_ROWS = "int64[:, ::1]"
BOOLS = "boolean[::1]"
BOOL_ROWS = "boolean[:, ::1]"

EXPORTS: dict[tuple[str, str], list[tuple[str, ...]]] = {
    ("meshcore.predicates", "orient2d"): [("float64",) * 6],
    ("meshcore.predicates", "_orient2d_many"): [(POINTS, POINTS, POINTS)],
    ("meshcore.kernels", "half_edges_by_origin"): [(INT32S, "int64")],
    ("meshcore.kernels", "match_twins"): [(INT32S, INT64S, INT64S)],
    ("meshcore.kernels", "mark_segments"): [
        (INT32S, INT64S, INT64S, INT64_ROWS, INT32S, INT32S)],
    ("meshcore.kernels", "locate"): [
        (POINTS, INT32S, INT32S, "float64", "float64", "int64", "int64")],
    ("meshcore.cdt", "_hilbert_keys"): [(POINTS, "int64")],
    ("meshcore.cdt", "_hull_candidates"): [(POINTS,)],
    ("meshcore.cdt", "convex_hull"): [(POINTS, INT64S)],
    ("meshcore.cdt", "build_delaunay"): [
        (POINTS, INT64S, INT32S, INT32S, INT32S, INT32S, INT64S, "int64")],
    ("meshcore.cdt", "insert_segments"): [
        (POINTS, "int64", INT32S, INT32S, INT32S, INT32S, "int64", INT64_ROWS, "int64", POINTS,
         "int64", INT32S, "float64")],
    ("meshcore.cdt", "_cluster_close"): [(POINTS, INT64S, FLOATS, "float64")],
    ("meshcore.cdt", "label_components"): [(INT32S, INT32S, INT32S, "int64")],
    ("meshcore.cdt", "_compact_kernel"): [
        (INT32S, INT32S, INT32S, POINTS, INT32S, "int64", "int64", BOOLS, INT32S)],
    ("meshcore.lepp", "small_angle_apexes"): [
        (POINTS, INT32S, INT32S, INT32S, "int64", INT32S, "float64", "float64")],
    ("meshcore.lepp", "seed_queue"): [
        (POINTS, INT32S, INT32S, INT32S, INT64S, INT32_ROWS, FLOATS, FLOATS, INT32S)],
    ("meshcore.lepp", "advance"): [
        (POINTS, INT32S, INT32S, INT32S, INT32S, INT32S, INT32S, INT64S, INT32_ROWS, INT32_ROWS,
         FLOATS, FLOATS, INT8S, INT32S, "int64", "boolean", INT64S, FLOATS, INT32S, INT32S,
         INT32S)],
    ("meshcore.lepp", "write_record"): [(INT64S, INT64S, FLOATS, INT32S, INT32S, INT64S)],
    ("meshcore._quality_kernel", "row_sums"): [
        (POINTS, INT64S, INT64S, INT64S, "int64", "float64", "float64")],
    ("meshcore.control_volumes", "_present"): [(INT32S, "int64", "int64")],
    ("meshcore.control_volumes", "_count_edges"): [(INT32S,)],
    ("meshcore.control_volumes", "_boxes"): [
        (POINTS, INT32_ROWS, INT32S, INT32S, INT64S, "int64", POINTS, POINTS, INT32_ROWS,
         FLOATS, POINTS, BOOL_ROWS)],
    ("meshcore.control_volumes", "_faces_across"): [(INT32S, POINTS, POINTS, BOOL_ROWS)],
    # The text of Gmsh ASCII files (meshcore.io.gmsh.text_rows).
    ("meshcore._text_kernel", "format_rows"): [
        (INT64_ROWS, "float64[:, ::1]", INT64_ROWS, "uint8[::1]", "uint8[::1]")],
}


def exports_of(module: str, name: str) -> list[tuple[str, ...]]:
    """The exported argument types of one kernel (empty when it is not exported)."""
    return EXPORTS.get((module, name), [])


def export_name(module: str, name: str, index: int) -> str:
    """The symbol of a kernel's ``index``-th export in the extension module."""
    return f"{module.rsplit('.', 1)[-1]}__{name}__{index}"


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


def build(output_dir: Path | None = None, verbose: bool = False) -> Path:
    """Compile ``EXPORTS`` into ``meshcore/_aot.<abi>.so`` (or into ``output_dir``); returns
    its path. The file is replaced whole, so a running process never sees half of it.
    Raises :class:`BuildError`."""
    from . import jit

    try:
        from numba.pycc import CC
        from numba.pycc.platform import external_compiler_works
    except ImportError as error:  # numba.pycc needs setuptools on Python 3.12+
        raise BuildError(f"numba.pycc is unavailable ({error})") from error
    if not external_compiler_works():
        raise BuildError("no working C compiler (numba.pycc needs one for its runtime helpers)")
    from numba.core import sigutils

    jit.require_jit()
    target = Path(output_dir) if output_dir is not None else jit.PACKAGE_DIR
    scratch = Path(tempfile.mkdtemp(prefix=".aot-build-", dir=target))
    try:
        cc = CC(MODULE_NAME, source_module=__name__)
        cc.output_dir = str(scratch)
        # Built on the machine that runs it, unless a wheel for others is wanted (setup.py).
        cc.target_cpu = os.environ.get("LEPPMESH_AOT_CPU", "").strip() or "host"
        if cc.target_cpu == "generic":
            cc.target_cpu = ""  # pycc's own default: no CPU-specific instructions
        cc.verbose = verbose
        for (module, name), signatures in EXPORTS.items():
            dispatcher = getattr(importlib.import_module(module), name)
            for index, argument_types in enumerate(signatures):
                args, _ = sigutils.normalize_signature(f"({', '.join(argument_types)},)")
                if args not in dispatcher.overloads:
                    dispatcher.compile(args)
                return_type = dispatcher.overloads[args].signature.return_type
                cc.export(export_name(module, name, index), return_type(*args))(
                    dispatcher.py_func)
        # The sources numba read: every meshcore module loaded now (a kernel's globals can
        # only come from those), and this file, whose EXPORTS fix the compiled signatures.
        files = {"aot.py"}
        for module_name, module in list(sys.modules.items()):
            path = getattr(module, "__file__", None)
            if (module_name.split(".")[0] == "meshcore" and path and path.endswith(".py")
                    and Path(path).resolve().is_relative_to(jit.PACKAGE_DIR)):
                files.add(str(Path(path).resolve().relative_to(jit.PACKAGE_DIR)))
        files = sorted(files)
        cc.export("source_files", "unicode_type()")(_constant(",".join(files)))
        cc.export("source_digest", "unicode_type()")(_constant(jit.source_digest(files)))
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


def is_fresh() -> bool:
    """Whether ``meshcore._aot`` exists, loads, and matches the current sources."""
    from . import jit

    return jit.load_aot() is not None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m meshcore.aot", description=__doc__.split(
        "\n\n")[0])
    parser.add_argument("--if-stale", action="store_true",
                        help="build only when the module is missing or stale")
    parser.add_argument("--verbose", action="store_true", help="show the compiler commands")
    args = parser.parse_args(argv)
    if args.if_stale and is_fresh():
        print("AOT kernels are up to date")
        return 0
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
