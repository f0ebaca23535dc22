"""The kernels :mod:`meshcore.aot` compiles ahead of time, and their argument types.

``EXPORTS`` lists, per kernel, the argument types of every call that the command line and
the API make from Python (``mesh_geometry``, statistics, control volumes), in numba's
notation. It was found by instrumentation, and is kept complete the same way: with
``LEPPMESH_AOT_MISSES=FILE``, an AOT process appends to FILE each kernel call no export
served, with its numba types (tests/core/test_aot.py runs the batch path so and expects none).

A leaf module (it imports nothing): :mod:`meshcore.jit` reads it to bind the exports of a
loaded ``meshcore._aot``, :mod:`meshcore.aot` to build them.
"""

from __future__ import annotations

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
    ("meshcore.refinement.lepp", "small_angle_apexes"): [
        (POINTS, INT32S, INT32S, INT32S, "int64", INT32S, "float64", "float64")],
    ("meshcore.refinement.queue", "seed_queue"): [
        (POINTS, INT32S, INT32S, INT32S, INT64S, INT32_ROWS, FLOATS, FLOATS, INT32S)],
    ("meshcore.refinement.loop", "advance"): [
        (POINTS, INT32S, INT32S, INT32S, INT32S, INT32S, INT32S, INT64S, FLOATS, INT32_ROWS,
         INT32_ROWS, FLOATS, FLOATS, INT8S, INT32S, "int64", "boolean", INT64S, FLOATS, INT32S,
         INT32S, INT32S)],
    ("meshcore.refinement.event", "write_record"): [(INT64S, INT64S, INT32S, INT32S, INT64S)],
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
