"""Point data: named arrays with one value per mesh vertex, checked before anything is written.

Every mesh writer takes ``point_data``, a mapping from a name to an ``(n_vertices,)`` array of
integers or floats (a control volume per vertex, a doping, a solution). The arrays are checked
here, once, before a file is opened, so that bad point data leaves nothing on disk:

- a name is a letter or ``_`` followed by letters, digits, ``_``, ``-`` or ``.`` (it must
  fit in a Triangle ``.node`` comment and a Gmsh ``$NodeData`` string), and is not
  ``vertex_marker``, which the .vtu and .msh files already use for the vertex markers;
- an array is one-dimensional, one value per vertex, of an integer or floating dtype;
- the values are finite (JSON has no NaN) and integers are at most 2**53 in magnitude (so
  that .msh, which stores doubles, keeps them exactly).

Wrong point data is a programming error of the caller, not bad user input: it raises
:class:`ValueError`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np

RESERVED_NAMES = ("vertex_marker",)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*\Z")
_EXACT_INTEGER = 2**53


def check_point_data(point_data: Mapping | None, n_vertices: int) -> dict[str, np.ndarray]:
    """``point_data`` as a dict of int64 or float64 arrays, or a :class:`ValueError`."""
    if point_data is None:
        return {}
    if not isinstance(point_data, Mapping):
        raise ValueError(f"point_data must be a mapping from a name to an array, "
                         f"found {type(point_data).__name__}")
    checked: dict[str, np.ndarray] = {}
    for name, values in point_data.items():
        if not isinstance(name, str) or not _NAME.match(name):
            raise ValueError(f"point data name {name!r} is not allowed: use a letter or '_' "
                             "followed by letters, digits, '_', '-' or '.'")
        if name in RESERVED_NAMES:
            raise ValueError(f"point data name {name!r} is reserved: the mesh files use it "
                             "for the vertex markers")
        array = np.asarray(values)
        if array.dtype.kind not in "iuf":
            raise ValueError(f"point data {name!r} must hold integers or floats, found dtype "
                             f"{array.dtype}")
        if array.shape != (n_vertices,):
            raise ValueError(f"point data {name!r} has shape {array.shape}, expected "
                             f"({n_vertices},): one value per mesh vertex")
        if array.dtype.kind == "f":
            bad = ~np.isfinite(array)
            if bad.any():
                v = int(np.argmax(bad))
                raise ValueError(f"point data {name!r} has the non-finite value {array[v]} at "
                                 f"vertex {v}; every value must be finite")
            checked[name] = array.astype(np.float64)
        else:
            bad = array > _EXACT_INTEGER
            if array.dtype.kind == "i":
                bad |= array < -_EXACT_INTEGER
            if bad.any():
                v = int(np.argmax(bad))
                raise ValueError(f"point data {name!r} has the integer {array[v]} at vertex "
                                 f"{v}, beyond 2**53: .msh (doubles) could not keep it")
            checked[name] = array.astype(np.int64)
    return checked
