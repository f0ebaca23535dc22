"""The leppmesh project format: a geometry, and optionally its mesh, in one JSON file.

Format version 2 (``.json``, UTF-8; version 1 files, which have no names of segment markers,
are read as well). Indices are 0-based; every key except ``format_version`` is optional unless
said otherwise::

    {
      "format_version": 2,                      required; readers refuse versions after 2
      "name": "spiral",                         display name (default: the file's stem)
      "vertices": [[x, y], ...],                required for a geometry; finite numbers
      "vertex_markers": [m, ...],               one integer per vertex (default 0)
      "vertex_attributes": [[a, ...], ...],     the same number of numbers per vertex
      "segments": [[i, j], ...],                vertex indices
      "segment_markers": [m, ...],              one integer per segment (default 1)
      "marker_names": {"2": "gate", ...},       a name per segment marker: contacts,
                                                interfaces (version 2; default: none)
      "holes": [[x, y], ...],                   seed points of holes
      "regions": [                              seed points of material regions
        {"x": 0.5, "y": 0.5,                    required
         "id": 1,                               material id, an integer (default: its
                                                position in the list, from 1)
         "max_area": 0.0,                       maximum triangle area, 0 = none (default 0)
         "name": "oxide", "color": "#4477aa"}   for display (default "")
      ],
      "mesh": {                                 written by the mesh writer
        "points": [[x, y], ...],                required in a mesh block
        "triangles": [[a, b, c], ...],          required; counter-clockwise
        "regions": [id, ...],                   one per triangle (default 0)
        "segments": [[i, j], ...],              the constrained edges
        "segment_markers": [m, ...],            one per segment (default 1)
        "vertex_markers": [m, ...],             one per point (default 0)
        "region_names": {"3": "silicon", ...},  the name of every region and segment group
        "marker_names": {"2": "gate", ...},     (:mod:`.names`; version 2)
        "point_data": {"name": [v, ...], ...}   named arrays, one number per point; all
                                                integers (1, not 1.0) read back as int64,
                                                otherwise float64
      },
      "stats": {...}                            quality statistics (free form; not read back)
    }

Unknown keys are errors (they are usually misspellings). A file with a ``"mesh"`` block but no
``"vertices"`` is a mesh only: :func:`read_mesh_json` reads it, :func:`read_geometry_json`
refuses it. The writer puts one vertex, segment or triangle per line, so an error message's
line number leads straight to the item.

Errors are :class:`~meshcore.errors.InputError` naming the file and line: JSON syntax errors
at the place the parser stopped, wrong values at the line where the offending item starts.
The line of an item is found only when an error needs it (see :class:`JsonSourceMap`), so
reading a valid file costs one ``json.loads``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence

import numpy as np

from ..errors import GeometryError, InputError
from ..geometry import Geometry, SourceMap
from ._atomic import atomic_paths
from ._repairs import drop_zero_length_segments
from ._text import read_text

FORMAT_VERSION = 2
# Version 1 is version 2 without any names of segment markers.
READ_VERSIONS = (1, 2)

_TOP_KEYS = ("format_version", "name", "vertices", "vertex_markers", "vertex_attributes",
             "segments", "segment_markers", "marker_names", "holes", "regions", "mesh",
             "stats")
_REGION_KEYS = ("x", "y", "id", "max_area", "name", "color")
_MESH_KEYS = ("points", "triangles", "regions", "segments", "segment_markers", "vertex_markers",
              "region_names", "marker_names", "point_data")

_decoder = json.JSONDecoder()
_WHITESPACE = " \t\n\r"


# -- locating items in the text ------------------------------------------------------------

def _skip(text: str, i: int) -> int:
    while i < len(text) and text[i] in _WHITESPACE:
        i += 1
    return i


def locate(text: str, keys: Sequence[str | int]) -> int | None:
    """Character offset where the value at ``keys`` (object keys and list indices) starts.

    Walks the (already validated) JSON text, decoding only the values it must skip.
    """
    i = _skip(text, 0)
    for key in keys:
        if i >= len(text):
            return None
        if isinstance(key, str):
            if text[i] != "{":
                return None
            i = _skip(text, i + 1)
            found = False
            while i < len(text) and text[i] != "}":
                name, i = _decoder.raw_decode(text, i)
                i = _skip(text, i)
                i = _skip(text, i + 1)  # the colon
                if name == key:
                    found = True
                    break
                _, i = _decoder.raw_decode(text, i)
                i = _skip(text, i)
                if i < len(text) and text[i] == ",":
                    i = _skip(text, i + 1)
            if not found:
                return None
        else:
            if text[i] != "[":
                return None
            i = _skip(text, i + 1)
            for _ in range(key):
                if i >= len(text) or text[i] == "]":
                    return None
                _, i = _decoder.raw_decode(text, i)
                i = _skip(text, i)
                if i < len(text) and text[i] == ",":
                    i = _skip(text, i + 1)
            if i >= len(text) or text[i] == "]":
                return None
    return i


def line_of(text: str, keys: Sequence[str | int]) -> int | None:
    try:
        offset = locate(text, keys)
    except (json.JSONDecodeError, IndexError):
        return None
    return None if offset is None else text.count("\n", 0, offset) + 1


class JsonSourceMap(SourceMap):
    """A :class:`SourceMap` over a JSON text that finds an item's line only when asked."""

    def __init__(self, path: str, text: str):
        super().__init__(path=path)
        self._text = text
        self._segment_origin: np.ndarray | None = None   # the file's index of each segment

    def line(self, kind: str, index: int) -> int | None:
        key = {"vertex": "vertices", "segment": "segments", "hole": "holes",
               "region": "regions"}.get(kind)
        if kind == "segment" and self._segment_origin is not None:
            if not 0 <= index < len(self._segment_origin):
                return None
            index = int(self._segment_origin[index])
        return None if key is None else line_of(self._text, (key, index))

    def keep_segments(self, keep: np.ndarray) -> None:
        origin = np.arange(len(keep)) if self._segment_origin is None else self._segment_origin
        self._segment_origin = origin[keep]


# -- reading -------------------------------------------------------------------------------

class _Reader:
    """Validates the decoded document, naming the line of whatever is wrong."""

    def __init__(self, path: str):
        self.path = path
        self.text = read_text(path)
        if not self.text.strip():
            raise InputError("the file is empty: expected a JSON object", path, 1)
        try:
            self.document = json.loads(self.text)
        except json.JSONDecodeError as error:
            raise InputError(f"invalid JSON: {error.msg} (column {error.colno})", path,
                             error.lineno) from None
        except RecursionError:
            raise InputError("invalid JSON: nested too deeply", path, 1) from None
        if not isinstance(self.document, dict):
            raise self.error("a leppmesh project file holds a JSON object ({...}), found "
                             f"{_kind(self.document)}", ())
        self._check_version()
        self._check_keys(self.document, _TOP_KEYS, ())

    def error(self, message: str, keys: Sequence[str | int]) -> InputError:
        return InputError(message, self.path, line_of(self.text, keys) or 1)

    def _check_version(self) -> None:
        version = self.document.get("format_version")
        if version is None:
            raise self.error('not a leppmesh project file: there is no "format_version" '
                             f'(this leppmesh writes version {FORMAT_VERSION})', ())
        if not isinstance(version, int) or isinstance(version, bool):
            raise self.error(f'"format_version" must be an integer, found {version!r}',
                             ("format_version",))
        if version not in READ_VERSIONS:
            newer = version > FORMAT_VERSION
            raise self.error(
                f"format_version {version} is {'newer than' if newer else 'not'} what this "
                f"leppmesh reads (versions {READ_VERSIONS[0]} to {FORMAT_VERSION})"
                + ("; upgrade leppmesh to read it" if newer else ""), ("format_version",))

    def _check_keys(self, obj: dict, known: Sequence[str], where: tuple) -> None:
        for key in obj:
            if key not in known:
                raise self.error(f"unknown key {key!r}" + (f" in {_where(where)}" if where
                                                              else "")
                                 + f" (known keys: {', '.join(known)})", (*where, key))

    # -- typed getters ---------------------------------------------------------------
    def array(self, where: tuple, columns: int | None, dtype, what: str,
              required: bool = False, size: int | None = None) -> np.ndarray | None:
        """The list at ``where`` as an array of shape (n, columns) or (n,) (columns None)."""
        container = self.document
        for key in where[:-1]:
            container = container[key]
        key = where[-1]
        if key not in container or container[key] is None:
            if required:
                raise self.error(f'"{key}" is missing' + (f" in {_where(where[:-1])}"
                                                          if where[:-1] else ""), where[:-1])
            return None
        value = container[key]
        if not isinstance(value, list):
            raise self.error(f'"{key}" must be a list, found {_kind(value)}', where)
        integer = np.issubdtype(dtype, np.integer)
        # Without a dtype numpy keeps what JSON gave: numbers become an int or float array,
        # while strings, nulls, nested or ragged lists do not (numpy would happily turn "1.5"
        # into 1.5 if asked for float64 directly).
        try:
            array = np.array(value)
            valid = len(value) == 0 or (
                array.dtype.kind in "iuf"
                and array.ndim == (1 if columns is None else 2)
                and (columns is None or array.shape[1] == columns))
        except (ValueError, TypeError, OverflowError):
            valid = False
        if not valid:
            self._find_bad_item(value, where, columns, what, integer)
            # Every item is well formed: numbers too large for int64 made numpy give up.
            array = np.array(value, dtype=np.float64)
        array = array.astype(np.float64)
        if len(value) == 0:
            array = np.zeros((0, columns) if columns is not None else 0)
        if integer:
            with np.errstate(invalid="ignore"):
                bad = ~np.isfinite(array) | (array != np.floor(array)) | (
                    np.abs(array) > np.iinfo(np.int32).max)
            if bad.any():
                r = int(np.argmax(bad.any(axis=1) if bad.ndim == 2 else bad))
                raise self.error(f"{what} {r} must hold 32-bit integers, found {value[r]!r}",
                                 (*where, r))
            array = array.astype(dtype)
        else:
            bad = ~np.isfinite(array)
            if bad.any():
                r = int(np.argmax(bad.any(axis=1) if bad.ndim == 2 else bad))
                raise self.error(f"{what} {r} has a non-finite value {value[r]!r}; coordinates "
                                 "must be finite numbers", (*where, r))
        if size is not None and len(array) != size:
            raise self.error(f'"{key}" has {len(array)} entries, expected {size} (one per '
                             f"{_owner(key)})", where)
        return array

    def _find_bad_item(self, value: list, where: tuple, columns, what, integer) -> None:
        for r, item in enumerate(value):
            if columns is None:
                if not _is_number(item):
                    raise self.error(f"{what} {r} must be a number, found {_short(item)}",
                                     (*where, r))
            else:
                if not (isinstance(item, list) and len(item) == columns
                        and all(_is_number(x) for x in item)):
                    raise self.error(
                        f"{what} {r} must be a list of {columns} numbers, found {_short(item)}",
                        (*where, r))

    # -- the geometry ------------------------------------------------------------------
    def geometry(self) -> Geometry:
        d = self.document
        if "vertices" not in d:
            if "mesh" in d:
                raise self.error('this file holds a mesh but no geometry ("vertices" is '
                                 "missing); read it as a mesh instead", ())
            raise self.error('"vertices" is missing', ())
        vertices = self.array(("vertices",), 2, np.float64, "vertex", required=True)
        n = len(vertices)
        segments = self.array(("segments",), 2, np.int64, "segment")
        if segments is not None:
            bad = (segments < 0) | (segments >= n)
            if bad.any():
                r = int(np.argmax(bad.any(axis=1)))
                index = int(segments[r][bad[r]][0])
                raise self.error(f"segment {r} refers to vertex {index}, which does not exist "
                                 f"(there are {n} vertices, numbered from 0)", ("segments", r))
        m = 0 if segments is None else len(segments)
        vertex_markers = self.array(("vertex_markers",), None, np.int32, "vertex marker",
                                    size=n)
        attributes = None
        if d.get("vertex_attributes") is not None:
            raw = d["vertex_attributes"]
            width = len(raw[0]) if isinstance(raw, list) and raw and isinstance(raw[0], list) \
                else 0
            attributes = self.array(("vertex_attributes",), width, np.float64,
                                    "vertex attribute", size=n)
        segment_markers = self.array(("segment_markers",), None, np.int32, "segment marker",
                                     size=m)
        holes = self.array(("holes",), 2, np.float64, "hole")
        region_points, ids, areas, names, colors = self._regions()
        marker_names = self.names(("marker_names",), "segment marker")
        name = d.get("name", None)
        if name is not None and not isinstance(name, str):
            raise self.error(f'"name" must be a string, found {_kind(name)}', ("name",))
        try:
            return Geometry(
                vertices, segments=segments, segment_markers=segment_markers, holes=holes,
                region_points=region_points, region_ids=ids, region_max_areas=areas,
                vertex_markers=vertex_markers, vertex_attributes=attributes,
                region_names=names, region_colors=colors, marker_names=marker_names,
                name=name or os.path.splitext(os.path.basename(self.path))[0],
                source=JsonSourceMap(self.path, self.text),
            )
        except GeometryError as error:
            raise error.with_path(self.path) from None

    def names(self, where: tuple, what: str) -> dict[int, str]:
        """A ``{"<id>": "name"}`` object as {id: name}."""
        obj = self.document
        for key in where:
            obj = obj.get(key) if isinstance(obj, dict) else None
        if obj is None:
            return {}
        if not isinstance(obj, dict):
            raise self.error(f"{_where(where)} must be an object like {{\"2\": \"gate\"}}, "
                             f"found {_kind(obj)}", where)
        out = {}
        for key, value in obj.items():
            try:
                group_id = int(key)
            except ValueError:
                raise self.error(f"{_where(where)}: {key!r} is not a {what} (an integer)",
                                 (*where, key)) from None
            if not isinstance(value, str):
                raise self.error(f"{_where(where)}: the name of {what} {key} must be a "
                                 f"string, found {_kind(value)}", (*where, key))
            out[group_id] = value
        return out

    def _regions(self):
        raw = self.document.get("regions")
        if raw is None:
            return None, None, None, None, None
        if not isinstance(raw, list):
            raise self.error(f'"regions" must be a list, found {_kind(raw)}', ("regions",))
        points, ids, areas, names, colors = [], [], [], [], []
        for r, region in enumerate(raw):
            where = ("regions", r)
            if not isinstance(region, dict):
                raise self.error(f"region {r} must be an object like "
                                 '{"x": 0.5, "y": 0.5, "id": 1}, found ' + _short(region), where)
            self._check_keys(region, _REGION_KEYS, where)
            for key in ("x", "y"):
                if key not in region:
                    raise self.error(f'region {r} has no "{key}"', where)
                if not _is_number(region[key]) or not math.isfinite(region[key]):
                    raise self.error(f'region {r}: "{key}" must be a finite number, found '
                                     f"{_short(region[key])}", (*where, key))
            region_id = region.get("id", r + 1)
            if not (_is_number(region_id) and float(region_id).is_integer()):
                raise self.error(f'region {r}: "id" (the material id) must be an integer, '
                                 f"found {_short(region_id)}", (*where, "id"))
            area = region.get("max_area", 0.0)
            if area is None:
                area = 0.0
            if not _is_number(area) or math.isnan(area) or area < 0:
                raise self.error(f'region {r}: "max_area" must be a number >= 0 (0: no '
                                 f"limit), found {_short(area)}", (*where, "max_area"))
            for key in ("name", "color"):
                if not isinstance(region.get(key, ""), str):
                    raise self.error(f'region {r}: "{key}" must be a string',
                                     (*where, key))
            points.append((float(region["x"]), float(region["y"])))
            ids.append(int(region_id))
            areas.append(float(area) if math.isfinite(area) else 0.0)
            names.append(region.get("name", ""))
            colors.append(region.get("color", ""))
        return (np.array(points, np.float64).reshape(-1, 2), np.array(ids, np.int64),
                np.array(areas, np.float64), names, colors)

    # -- the mesh ----------------------------------------------------------------------
    def mesh(self):
        return self.mesh_with_data()[0]

    def mesh_with_data(self):
        from ..mesh import Mesh

        block = self.document.get("mesh")
        if block is None:
            raise self.error('this file holds no mesh (there is no "mesh" block)', ())
        if not isinstance(block, dict):
            raise self.error(f'"mesh" must be an object, found {_kind(block)}', ("mesh",))
        self._check_keys(block, _MESH_KEYS, ("mesh",))
        points = self.array(("mesh", "points"), 2, np.float64, "point", required=True)
        triangles = self.array(("mesh", "triangles"), 3, np.int64, "triangle", required=True)
        n, t = len(points), len(triangles)
        self._require_indices(triangles, n, ("mesh", "triangles"), "triangle")
        regions = self.array(("mesh", "regions"), None, np.int32, "region", size=t)
        segments = self.array(("mesh", "segments"), 2, np.int64, "segment")
        if segments is not None:
            self._require_indices(segments, n, ("mesh", "segments"), "segment")
        m = 0 if segments is None else len(segments)
        segment_markers = self.array(("mesh", "segment_markers"), None, np.int32,
                                     "segment marker", size=m)
        vertex_markers = self.array(("mesh", "vertex_markers"), None, np.int32,
                                    "vertex marker", size=n)
        mesh = Mesh.from_arrays(points, triangles.astype(np.int32), regions,
                                segments=segments, segment_markers=segment_markers,
                                vertex_markers=vertex_markers)
        mesh.region_names = self.names(("mesh", "region_names"), "region")
        mesh.marker_names = self.names(("mesh", "marker_names"), "segment marker")
        return mesh, self._point_data(n)

    def _point_data(self, n: int) -> dict[str, np.ndarray]:
        raw = self.document["mesh"].get("point_data")
        if raw is None:
            return {}
        where = ("mesh", "point_data")
        if not isinstance(raw, dict):
            raise self.error(f'"point_data" must be an object of named lists, found '
                             f"{_kind(raw)}", where)
        out = {}
        for name, values in raw.items():
            array = self.array((*where, name), None, np.float64, f"point data {name!r} value")
            if array is None:
                raise self.error(f"point data {name!r} must be a list, found null",
                                 (*where, name))
            if len(array) != n:
                raise self.error(f"point data {name!r} has {len(array)} values, expected {n} "
                                 "(one per point)", (*where, name))
            integer = all(isinstance(v, int) and not isinstance(v, bool) for v in values)
            if integer and values and np.all(np.abs(array) <= 2.0**53):
                array = np.array(values, np.int64)
            out[name] = array
        return out

    def _require_indices(self, indices: np.ndarray, n: int, where: tuple, what: str) -> None:
        bad = (indices < 0) | (indices >= n)
        if bad.any():
            r = int(np.argmax(bad.any(axis=1)))
            raise self.error(f"{what} {r} refers to point {int(indices[r][bad[r]][0])}, which "
                             f"does not exist (there are {n} points, numbered from 0)",
                             (*where, r))


def read_geometry_json(path: str | os.PathLike, *, check: bool = True,
                       strict: bool = False) -> Geometry:
    """The geometry of a project file. With ``check``, a segment whose two ends are one
    point is dropped with a :class:`~meshcore.errors.RepairWarning` naming its line, unless
    ``strict`` (then it is an error), and the rest is checked (:meth:`Geometry.check`)."""
    path = os.fspath(path)
    reader = _Reader(path)
    geometry = reader.geometry()
    if check:
        if not strict:
            drop_zero_length_segments(geometry, path)
        try:
            geometry.check()
        except GeometryError as error:
            if error.line is not None:
                raise
            # A problem of the vertex set as a whole: point at the vertex list.
            raise GeometryError(error.message, path, line_of(reader.text, ("vertices",)),
                                error.location) from None
    return geometry


def read_mesh_json(path: str | os.PathLike):
    return _Reader(os.fspath(path)).mesh()


def read_mesh_json_with_data(path: str | os.PathLike):
    return _Reader(os.fspath(path)).mesh_with_data()


# -- writing -------------------------------------------------------------------------------

def _numbers(values) -> str:
    return ", ".join(map(_number, values))


def _number(value) -> str:
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"cannot write the non-finite number {value} to JSON")
        return repr(value)
    return str(value)


def _list_block(rows: np.ndarray, indent: str) -> str:
    """A JSON list with one item (a number or a small list) per line."""
    values = np.asarray(rows).tolist()
    if not values:
        return "[]"
    if isinstance(values[0], list):
        items = [f"[{_numbers(v)}]" for v in values]
    else:
        items = [_number(v) for v in values]
    return "[\n" + ",\n".join(indent + "  " + item for item in items) + "\n" + indent + "]"


def _object(members: list[tuple[str, str]], indent: str) -> str:
    inner = indent + "  "
    return "{\n" + ",\n".join(f"{inner}{json.dumps(k)}: {v}" for k, v in members) + \
        "\n" + indent + "}"


def geometry_members(geometry: Geometry) -> list[tuple[str, str]]:
    members = [("name", json.dumps(geometry.name or "")),
               ("vertices", _list_block(geometry.vertices, "  ")),
               ("vertex_markers", _list_block(geometry.vertex_markers, "  "))]
    if geometry.vertex_attributes.shape[1]:
        members.append(("vertex_attributes", _list_block(geometry.vertex_attributes, "  ")))
    members += [("segments", _list_block(geometry.segments, "  ")),
                ("segment_markers", _list_block(geometry.segment_markers, "  "))]
    if geometry.marker_names:
        members.append(("marker_names", _names(geometry.marker_names)))
    members.append(("holes", _list_block(geometry.holes, "  ")))
    regions = []
    for r in range(len(geometry.region_points)):
        region = {"x": float(geometry.region_points[r, 0]),
                  "y": float(geometry.region_points[r, 1]),
                  "id": int(geometry.region_ids[r]),
                  "max_area": float(geometry.region_max_areas[r])
                  if math.isfinite(geometry.region_max_areas[r]) else 0.0,
                  "name": geometry.region_names[r], "color": geometry.region_colors[r]}
        regions.append("    " + json.dumps(region, allow_nan=False))
    members.append(("regions", "[\n" + ",\n".join(regions) + "\n  ]" if regions else "[]"))
    return members


def _names(names: dict[int, str]) -> str:
    return json.dumps({str(k): v for k, v in sorted(names.items())}, ensure_ascii=False)


def mesh_member(mesh, point_data: dict | None = None, groups=None) -> tuple[str, str]:
    """The "mesh" block; ``point_data``: checked arrays (:mod:`._point_data`); ``groups``:
    the checked :class:`~meshcore.io.names.PhysicalGroups` (the mesh's own when None)."""
    if groups is None:
        from .names import physical_groups

        groups = physical_groups(mesh)
    members = [
        ("points", _list_block(np.asarray(mesh.points, np.float64), "    ")),
        ("triangles", _list_block(mesh.triangles, "    ")),
        ("regions", _list_block(mesh.regions, "    ")),
        ("segments", _list_block(mesh.segments, "    ")),
        ("segment_markers", _list_block(mesh.segment_markers, "    ")),
        ("vertex_markers", _list_block(mesh.vertex_markers, "    ")),
        ("region_names", _names(groups.region_names())),
        ("marker_names", _names(groups.marker_names())),
    ]
    if point_data:
        members.append(("point_data", _object(
            [(name, _list_block(values, "      ")) for name, values in point_data.items()],
            "    ")))
    return ("mesh", _object(members, "  "))


def project_text(geometry: Geometry | None = None, mesh=None, stats: dict | None = None,
                 point_data: dict | None = None, groups=None) -> str:
    members = [("format_version", str(FORMAT_VERSION))]
    if geometry is not None:
        members += geometry_members(geometry)
    if mesh is not None:
        members.append(mesh_member(mesh, point_data, groups))
    if stats is not None:
        members.append(("stats", json.dumps(_plain(stats), allow_nan=False)))
    return _object(members, "") + "\n"


def write_project(path: str | os.PathLike, geometry: Geometry | None = None, mesh=None,
                  stats: dict | None = None, point_data: dict | None = None,
                  groups=None) -> None:
    text = project_text(geometry, mesh, stats, point_data, groups)
    with atomic_paths(path) as (temporary,):
        with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)


def write_stats(stats: dict, path: str | os.PathLike) -> None:
    """Write a statistics dict as JSON, atomically (NaN becomes null)."""
    text = json.dumps(_plain(stats), indent=2, allow_nan=False) + "\n"
    with atomic_paths(path) as (temporary,):
        with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)


def _plain(value):
    """``value`` with numpy scalars turned into Python ones and NaN into None (JSON has none)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


# -- small helpers -------------------------------------------------------------------------

def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _kind(value) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null", int: "a number", float: "a number"}.get(type(value), "a value")


def _short(value, limit: int = 40) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) \
        else repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _where(keys: Sequence[str | int]) -> str:
    out = ""
    for key in keys:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else key)
    return out


def _owner(key: str) -> str:
    return {"vertex_markers": "vertex", "vertex_attributes": "vertex",
            "segment_markers": "segment", "regions": "triangle"}.get(key, "item")
