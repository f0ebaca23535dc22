"""Argument types of the exported kernels, in numba's notation, and the checks that match a
Python call to them without importing numba.

A kernel declares the calls Python makes of it where it is defined, in its decorator
(``@njit(cache=True, export=(POINTS, INT32S, INT64))``); the names below are the types those
declarations use. ``numba.pycc`` can export only such flat signatures (arrays and scalars,
no structs). A leaf module.
"""

from __future__ import annotations

import numpy as np

POINTS = "float64[:, ::1]"    # (n, 2) float64
FLOAT_ROWS = POINTS
FLOATS = "float64[::1]"
INT8S = "int8[::1]"
INT32S = "int32[::1]"
INT32_ROWS = "int32[:, ::1]"
INT64S = "int64[::1]"
INT64_ROWS = "int64[:, ::1]"
BOOLS = "boolean[::1]"
BOOL_ROWS = "boolean[:, ::1]"
BYTES = "uint8[::1]"
INT64 = "int64"
FLOAT64 = "float64"
BOOLEAN = "boolean"

# The Python and numpy types numba's typeof calls int64, float64 and boolean.
_SCALARS = {"int64": (int, np.int64), "float64": (float, np.float64), "boolean": (bool, np.bool_)}
# numpy's flag bits: C-contiguous, aligned, writeable (what numba's typeof calls "C", mutable,
# aligned: anything else is another numba type, hence another compiled function).
_C_ALIGNED_WRITEABLE = 0x0001 | 0x0100 | 0x0400


def normalized(export) -> list[tuple[str, ...]]:
    """A decorator's ``export``: one signature (a tuple of argument types) or a list of them,
    as a list of tuples; each type checked (:func:`parse_argument_type`)."""
    if export is None:
        return []
    signatures = [export] if isinstance(export, tuple) else list(export)
    for signature in signatures:
        if not isinstance(signature, tuple):
            raise TypeError(f"an export is a tuple of argument types, not {signature!r}")
        for text in signature:
            parse_argument_type(text)
    return [tuple(signature) for signature in signatures]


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


def accepts(check, value) -> bool:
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


def describe(value) -> str:
    """A value's type in the notation above, as near as it can be told without numba (what a
    warning shows of a call no export matched)."""
    if isinstance(value, np.ndarray):
        dtype = "boolean" if value.dtype == np.bool_ else str(value.dtype)
        layout = "C" if value.flags.c_contiguous else "not contiguous"
        flags = "" if value.flags.writeable else " read-only"
        dims = ", ".join([":"] * (value.ndim - 1) + ["::1" if layout == "C" else ":"])
        return f"{dtype}[{dims}]{flags}" if value.ndim else f"{dtype}[]"
    for name, (python_type, numpy_type) in _SCALARS.items():
        if type(value) in (python_type, numpy_type):
            return name
    if isinstance(value, np.generic):
        return str(value.dtype)
    return type(value).__name__


def export_name(module: str, name: str, index: int) -> str:
    """The symbol of a kernel's ``index``-th export in the extension module."""
    return f"{module.rsplit('.', 1)[-1]}__{name}__{index}"
