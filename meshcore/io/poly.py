"""Triangle's file formats: .poly and .node geometries, .node/.ele/.poly meshes.

The formats are those of Shewchuk's Triangle (https://www.cs.cmu.edu/~quake/triangle.poly.html):

``.poly``::

    <vertex count> <dimension (2)> <attribute count> <boundary marker count (0 or 1)>
    <index> <x> <y> [attributes...] [boundary marker]        one line per vertex
    <segment count> <boundary marker count (0 or 1)>
    <index> <first endpoint> <second endpoint> [boundary marker]
    <hole count>
    <index> <x> <y>
    [<region count>                                          optional section
    <index> <x> <y> <attribute> <maximum area>]

``#`` starts a comment anywhere on a line; blank lines are ignored. As in Triangle:

- the numbering is 0- or 1-based, decided by the index of the first vertex; segment endpoints
  use the same numbering;
- a vertex count of 0 means the vertices are in the ``.node`` file of the same base name
  (whose first index then decides the numbering);
- missing trailing fields of a header line take Triangle's defaults (dimension 2, no
  attributes, no markers);
- a region line with a single value after the coordinates (``<index> <x> <y> <value>``, as in
  Triangle's own ``la.poly``) gives that value as the maximum area; the region then has
  material id 0. Triangle writes such a region back with the value in both fields
  (``la.1.poly``): a fractional attribute equal to the maximum area is read the same way.

Where Triangle is silent, this reader is strict, so that a count that does not match the lines
is caught at the line where the two part ways: every data line must have exactly the fields
its header announces; vertex indices must be distinct and within the numbering (they are
honoured: a file listing its vertices out of order is read in index order); region attributes
are material ids and must be integers; a maximum area that is not positive means none; data
after the last section is an error. Every error is an :class:`~meshcore.errors.InputError`
naming the file and line.

``.node`` alone is the vertex section by itself: points, no segments.

A mesh is written as Triangle writes its output: ``base.node`` (vertices with boundary
markers), ``base.ele`` (triangles, the region id as the one triangle attribute) and
``base.poly`` (vertex count 0, referring to ``base.node``; the constrained segments with their
markers; no holes), all numbered from 1.

Point data (named arrays, one value per vertex) are the vertex attributes of ``base.node``,
in order. Triangle's attributes have no names, so a comment line names them; Triangle and
other readers skip it as any comment, and :func:`read_triangle_mesh_with_data` reads it::

    # point data: control_volume n_neighbours:int
    4 2 2 1
    1 0.0 0.0 0.25 2 1
    ...

An integer array is marked ``:int`` (its values are written as integers); a name alone is a
float array. A ``.node`` without this comment (Triangle's own output with attributes) gives
its attributes the names ``attribute_1``, ``attribute_2``, ... as floats.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError, InputError
from ..geometry import Geometry, SourceMap
from ._atomic import atomic_paths
from ._repairs import drop_zero_length_segments
from ._text import TextSource, read_text, require_finite, require_integers

VERTEX_HEADER = ("vertex count", "dimension", "attribute count", "boundary marker count")
VERTEX_DEFAULTS = (None, 2, 0, 0)


@dataclass
class VertexSection:
    """The vertex section of a .poly or .node file, in index order."""

    path: str
    header_line: int
    first_number: int
    points: np.ndarray          # (n, 2) float64
    attributes: np.ndarray      # (n, k) float64
    markers: np.ndarray         # (n,) int64
    lines: np.ndarray           # (n,) int64, 1-based


def read_vertex_section(source: TextSource) -> VertexSection:
    (count, dimension, n_attributes, n_markers), header_line = source.header(
        "vertex count", VERTEX_HEADER, VERTEX_DEFAULTS)
    path = source.path
    if count and dimension != 2:
        raise InputError(f"only 2-D files can be read, this one has dimension {dimension}",
                         path, header_line)
    if n_markers > 1:
        raise InputError(f"the boundary marker count must be 0 or 1, found {n_markers}",
                         path, header_line)
    if count == 0:
        return VertexSection(path, header_line, 1, np.zeros((0, 2)), np.zeros((0, 0)),
                             np.zeros(0, np.int64), np.zeros(0, np.int64))
    fields = ("index", "x", "y", *(f"attribute {a + 1}" for a in range(n_attributes)),
              *(("boundary marker",) * n_markers))
    values, lines = source.block(count, fields, "vertex", header_line)
    index = require_integers(values[:, 0], lines, path, "vertex", "index", int32=False)
    first_number = 0 if index[0] == 0 else 1
    position = index - first_number
    outside = (position < 0) | (position >= count)
    if outside.any():
        r = int(np.argmax(outside))
        raise InputError(
            f"vertex index {index[r]} is out of range: the {count} vertices are numbered "
            f"{first_number} to {first_number + count - 1} (the first vertex's index decides "
            "whether numbering starts at 0 or 1)", path, int(lines[r]))
    if not np.array_equal(position, np.arange(count)):
        order = np.argsort(position, kind="stable")
        repeated = np.flatnonzero(position[order[1:]] == position[order[:-1]])
        if len(repeated):
            later = order[repeated + 1]
            r = int(later.min())
            earlier = int(np.flatnonzero(position == position[r])[0])
            raise InputError(f"duplicate vertex index {index[r]} (already used on line "
                             f"{lines[earlier]})", path, int(lines[r]))
        values, lines = values[order], lines[order]
    points = np.ascontiguousarray(values[:, 1:3])
    require_finite(points, lines, path, "vertex")
    attributes = np.ascontiguousarray(values[:, 3:3 + n_attributes])
    if n_attributes:
        require_finite(attributes, lines, path, "vertex attribute")
    markers = (require_integers(values[:, 3 + n_attributes], lines, path, "vertex",
                                "boundary marker")
               if n_markers else np.zeros(count, np.int64))
    return VertexSection(path, header_line, first_number, points, attributes, markers, lines)


def read_node(path: str | os.PathLike, *, check: bool = True) -> Geometry:
    """A geometry of points only, from a Triangle ``.node`` file."""
    path = os.fspath(path)
    source = TextSource(path)
    vertices = read_vertex_section(source)
    source.expect_end("vertices")
    geometry = Geometry(
        vertices.points, vertex_markers=vertices.markers, vertex_attributes=vertices.attributes,
        name=_stem(path),
        source=SourceMap(path=path, vertex_lines=vertices.lines.tolist()),
    )
    if check:
        check_geometry(geometry, vertices.path, vertices.header_line)
    return geometry


# The names of regions and segment groups, one comment line each at the end (Triangle skips
# comments): "# region 3: silicon" (a material id) in a geometry's .poly and a mesh's .ele,
# "# segment marker 2: gate" in either .poly.
_REGION_NAME_LINE = re.compile(r"^[ \t]*#[ \t]*region (-?\d+): (.*\S)[ \t]*$", re.M)
_MARKER_NAME_LINE = re.compile(r"^[ \t]*#[ \t]*segment marker (-?\d+): (.*\S)[ \t]*$", re.M)


def _group_names(text: str, pattern: re.Pattern, word: str) -> dict[int, str]:
    """{id: name} from the comment lines of a file written by leppmesh (``word`` starts
    them: a substring test first spares a large file without them the regular expression)."""
    if word not in text:
        return {}
    return {int(match.group(1)): match.group(2) for match in pattern.finditer(text)}


def _name_comments(regions, markers) -> str:
    return ("".join(f"# region {rid}: {label}\n" for rid, label in regions)
            + "".join(f"# segment marker {marker}: {label}\n" for marker, label in markers))


def read_poly(path: str | os.PathLike, *, check: bool = True,
              strict: bool = False) -> Geometry:
    """A geometry from a Triangle ``.poly`` file (and its ``.node`` when it has no vertices);
    the names of its regions and segment markers from leppmesh's comment lines.

    With ``check``, a segment whose two ends are one point (the same vertex, or two at the
    same coordinates) is dropped with a :class:`~meshcore.errors.RepairWarning` naming its
    line, unless ``strict`` (then it is an error, as :meth:`Geometry.check` says)."""
    path = os.fspath(path)
    text = read_text(path)
    source = TextSource(path, text)
    vertices = read_vertex_section(source)
    vertex_lines: list[int] | None = vertices.lines.tolist()
    if len(vertices.points) == 0:
        node_path = os.path.splitext(path)[0] + ".node"
        if not os.path.exists(node_path):
            raise InputError(
                f"the vertex count is 0, which means the vertices are in "
                f"{os.path.basename(node_path)}, but there is no such file",
                path, vertices.header_line)
        vertices = read_vertex_section(node_source := TextSource(node_path))
        node_source.expect_end("vertices")
        if len(vertices.points) == 0:
            raise InputError("no vertices: the .node file has none either",
                             node_path, vertices.header_line)
        # The SourceMap has one path; the lines of these vertices are in another file.
        vertex_lines = None
    n_vertices = len(vertices.points)
    first = vertices.first_number

    (n_segments, n_markers), header_line = source.header(
        "segment count", ("segment count", "boundary marker count"), (None, 0))
    if n_markers > 1:
        raise InputError(f"the boundary marker count must be 0 or 1, found {n_markers}",
                         path, header_line)
    fields = ("index", "first endpoint", "second endpoint", *(("boundary marker",) * n_markers))
    values, segment_lines = source.block(n_segments, fields, "segment", header_line)
    require_integers(values[:, 0], segment_lines, path, "segment", "index", int32=False)
    ends = np.empty((n_segments, 2), np.int64)
    for c, name in ((0, "first endpoint"), (1, "second endpoint")):
        ends[:, c] = require_integers(values[:, 1 + c], segment_lines, path, "segment", name,
                                      int32=False)
    outside = (ends < first) | (ends >= first + n_vertices)
    if outside.any():
        r, c = np.unravel_index(int(np.argmax(outside)), outside.shape)
        raise InputError(
            f"segment refers to vertex {ends[r, c]}, which does not exist (the vertices are "
            f"numbered {first} to {first + n_vertices - 1})", path, int(segment_lines[r]))
    segment_markers = (require_integers(values[:, 3], segment_lines, path, "segment",
                                        "boundary marker")
                       if n_markers else None)

    (n_holes,), header_line = source.header("hole count", ("hole count",), (None,))
    values, hole_lines = source.block(n_holes, ("index", "x", "y"), "hole", header_line)
    require_integers(values[:, 0], hole_lines, path, "hole", "index", int32=False)
    holes = np.ascontiguousarray(values[:, 1:3])
    require_finite(holes, hole_lines, path, "hole")

    region_points = np.zeros((0, 2))
    region_ids = np.zeros(0, np.int64)
    region_max_areas = np.zeros(0)
    region_lines = np.zeros(0, np.int64)
    if source.remaining:
        (n_regions,), header_line = source.header("region count", ("region count",), (None,))
        values, region_lines = source.block(
            n_regions, ("index", "x", "y", "attribute", "maximum area"), "region",
            header_line, n_optional=1)
        require_integers(values[:, 0], region_lines, path, "region", "index", int32=False)
        region_points = np.ascontiguousarray(values[:, 1:3])
        require_finite(region_points, region_lines, path, "region")
        area_only = source.last_field_counts == 4
        # Triangle copies the one value of an area-only line into both fields when it writes
        # its output (la.1.poly); a material id is an integer, so a fractional attribute equal
        # to the area is that copy.
        with np.errstate(invalid="ignore"):
            area_only |= (values[:, 3] == values[:, 4]) & (values[:, 3] != np.floor(values[:, 3]))
        region_max_areas = np.where(area_only, values[:, 3], values[:, 4])
        attributes = np.where(area_only, 0.0, values[:, 3])
        region_ids = require_integers(attributes, region_lines, path, "region",
                                      "attribute (the material id)", int32=False)
        with np.errstate(invalid="ignore"):
            no_limit = ~np.isfinite(region_max_areas) | (region_max_areas <= 0)
        region_max_areas = np.where(no_limit, 0.0, region_max_areas)
        source.expect_end("regions")

    region_names = _group_names(text, _REGION_NAME_LINE, "region ")
    geometry = Geometry(
        vertices.points,
        segments=ends - first,
        segment_markers=segment_markers,
        holes=holes,
        region_points=region_points,
        region_ids=region_ids,
        region_max_areas=region_max_areas,
        vertex_markers=vertices.markers,
        vertex_attributes=vertices.attributes,
        region_names=[region_names.get(rid, "") for rid in region_ids.tolist()],
        marker_names=_group_names(text, _MARKER_NAME_LINE, "segment marker "),
        name=_stem(path),
        source=SourceMap(path=path, vertex_lines=vertex_lines,
                         segment_lines=segment_lines.tolist(), hole_lines=hole_lines.tolist(),
                         region_lines=region_lines.tolist()),
    )
    if check:
        if not strict:
            drop_zero_length_segments(geometry, path)
        check_geometry(geometry, vertices.path, vertices.header_line)
    return geometry


def check_geometry(geometry: Geometry, vertex_path: str, vertex_header_line: int) -> None:
    """:meth:`Geometry.check`, with errors about the vertex set as a whole placed at its header."""
    try:
        geometry.check()
    except GeometryError as error:
        if error.line is not None:
            raise
        raise GeometryError(error.message, vertex_path, vertex_header_line,
                            error.location) from None


# -- writing ------------------------------------------------------------------------------

def _rows(*columns) -> str:
    """Lines of space-separated columns; floats in their shortest exact (round-trip) form."""
    texts = []
    for column in columns:
        column = np.asarray(column)
        if column.ndim == 2:
            texts.extend(_column_text(column[:, j]) for j in range(column.shape[1]))
        else:
            texts.append(_column_text(column))
    if not texts or not len(texts[0]):
        return ""
    return "\n".join(map(" ".join, zip(*texts, strict=True))) + "\n"


def _column_text(column: np.ndarray) -> list[str]:
    if column.dtype.kind == "f":
        return list(map(repr, column.tolist()))
    return list(map(str, column.tolist()))


def poly_text(geometry: Geometry) -> str:
    """A complete .poly file (vertices included, numbered from 1) for ``geometry``."""
    n, m = geometry.n_vertices, geometry.n_segments
    k = geometry.vertex_attributes.shape[1]
    parts = [f"# {geometry.name or 'geometry'}, written by leppmesh\n",
             f"{n} 2 {k} 1\n",
             _rows(np.arange(1, n + 1), geometry.vertices, geometry.vertex_attributes,
                   geometry.vertex_markers),
             f"{m} 1\n",
             _rows(np.arange(1, m + 1), geometry.segments + 1, geometry.segment_markers),
             f"{len(geometry.holes)}\n",
             _rows(np.arange(1, len(geometry.holes) + 1), geometry.holes)]
    r = len(geometry.region_points)
    if r:
        # Triangle reads a maximum area that is not positive as "no constraint".
        areas = np.where(geometry.region_max_areas > 0, geometry.region_max_areas, -1.0)
        parts += [f"{r}\n", _rows(np.arange(1, r + 1), geometry.region_points,
                                  geometry.region_ids, areas)]
    # The names last, so that a line number of the file is what it always was.
    named = {}
    for rid, label in zip(geometry.region_ids.tolist(), geometry.region_names):
        if label:
            named.setdefault(rid, label)
    parts.append(_name_comments(sorted(named.items()), sorted(geometry.marker_names.items())))
    return "".join(parts)


def write_poly(geometry: Geometry, path: str | os.PathLike) -> None:
    _require_finite_output(geometry.vertices, "vertex")
    with atomic_paths(path) as (temporary,):
        with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(poly_text(geometry))


def triangle_paths(path: str | os.PathLike) -> tuple[str, str, str]:
    base = os.path.splitext(os.fspath(path))[0]
    return base + ".node", base + ".ele", base + ".poly"


POINT_DATA_COMMENT = "point data:"
_POINT_DATA_LINE = re.compile(r"\s*#\s*point data:(.*)")




def write_triangle_mesh(mesh, path: str | os.PathLike, point_data: dict | None = None,
                        groups=None) -> None:
    """``base.node``, ``base.ele`` and ``base.poly`` for ``path`` = ``base.ele``.

    ``point_data``: checked arrays (:func:`._point_data.check_point_data`), written as the
    vertex attributes of ``base.node`` and named in a comment line. ``groups``: the checked
    :class:`~meshcore.io.names.PhysicalGroups`, each named in a comment line of the .ele
    (regions) or the .poly (segment markers); the mesh's own when None.
    """
    if groups is None:
        from .names import physical_groups

        groups = physical_groups(mesh, path=os.fspath(path))
    points = np.asarray(mesh.points, np.float64)
    _require_finite_output(points, "mesh point")
    triangles = np.asarray(mesh.triangles, np.int64)
    segments = np.asarray(mesh.segments, np.int64).reshape(-1, 2)
    n, t, s = len(points), len(triangles), len(segments)
    name = os.path.basename(os.path.splitext(os.fspath(path))[0])
    point_data = point_data or {}
    names = " ".join(key + (":int" if values.dtype.kind in "iu" else "")
                     for key, values in point_data.items())
    node_text = (f"# {name}.node, written by leppmesh\n"
                 + (f"# {POINT_DATA_COMMENT} {names}\n" if point_data else "")
                 + f"{n} 2 {len(point_data)} 1\n"
                 + _rows(np.arange(1, n + 1), points, *point_data.values(),
                         np.asarray(mesh.vertex_markers)))
    # The names come last, so that a line number of the file is what it always was.
    ele_text = (f"# {name}.ele, written by leppmesh; the attribute is the region id\n"
                f"{t} 3 1\n"
                + _rows(np.arange(1, t + 1), triangles + 1, np.asarray(mesh.regions))
                + _name_comments(groups.regions, ()))
    poly_text_ = (f"# {name}.poly, written by leppmesh; the vertices are in {name}.node\n"
                  f"0 2 0 1\n{s} 1\n"
                  + _rows(np.arange(1, s + 1), segments + 1, np.asarray(mesh.segment_markers))
                  + "0\n"
                  + _name_comments((), groups.markers))
    with atomic_paths(*triangle_paths(path)) as temporaries:
        for temporary, text in zip(temporaries, (node_text, ele_text, poly_text_), strict=True):
            with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
                handle.write(text)


def read_triangle_mesh(path: str | os.PathLike):
    """A :class:`~meshcore.mesh.Mesh` from ``base.node``, ``base.ele`` and ``base.poly``.

    ``base.poly`` (segments with markers) is optional; without it the mesh has no segments.
    The first triangle attribute, if any, is the region id.
    """
    return read_triangle_mesh_with_data(path)[0]


def _point_data_names(text: str, path: str, n_attributes: int,
                      header_line: int) -> tuple[list[str], list[bool]]:
    """The names of the vertex attributes, and whether each is an integer array."""
    for number, line in enumerate(text.split("\n"), start=1):
        match = _POINT_DATA_LINE.match(line)
        if match is None:
            continue
        tokens = match.group(1).split()
        names = [token.partition(":")[0] for token in tokens]
        kinds = [token.partition(":")[2] for token in tokens]
        for token, kind in zip(tokens, kinds, strict=True):
            if kind not in ("", "int", "float"):
                raise InputError(f"point data {token!r}: the type after ':' must be int or "
                                 "float", path, number)
        if len(names) != n_attributes:
            raise InputError(f"the point data comment names {len(names)} arrays, but the "
                             f"vertices have {n_attributes} attributes (line {header_line})",
                             path, number)
        if len(set(names)) != len(names):
            raise InputError("the point data comment names an array twice", path, number)
        return names, [kind == "int" for kind in kinds]
    return [f"attribute_{a + 1}" for a in range(n_attributes)], [False] * n_attributes


def read_triangle_mesh_with_data(path: str | os.PathLike):
    """:func:`read_triangle_mesh`, and the vertex attributes as point data (by name)."""
    from ..mesh import Mesh

    node_path, ele_path, poly_path = triangle_paths(path)
    node_text = read_text(node_path)
    node_source = TextSource(node_path, node_text)
    vertices = read_vertex_section(node_source)
    node_source.expect_end("vertices")
    n, first = len(vertices.points), vertices.first_number
    names, integer = _point_data_names(node_text, node_path, vertices.attributes.shape[1],
                                          vertices.header_line)
    point_data = {}
    for a, (name, is_integer) in enumerate(zip(names, integer, strict=True)):
        column = vertices.attributes[:, a]
        point_data[name] = (require_integers(column, vertices.lines, node_path, "vertex",
                                             f"attribute {a + 1} ({name}, an integer array)",
                                             int32=False)
                            if is_integer else column.copy())

    ele_text = read_text(ele_path)
    source = TextSource(ele_path, ele_text)
    region_names = _group_names(ele_text, _REGION_NAME_LINE, "region ")
    (count, per_triangle, n_attributes), header_line = source.header(
        "triangle count", ("triangle count", "nodes per triangle", "attribute count"),
        (None, 3, 0))
    if per_triangle not in (3, 6):
        raise InputError(f"triangles must have 3 (or 6) nodes, found {per_triangle}",
                         ele_path, header_line)
    fields = ("index", *(f"node {c + 1}" for c in range(per_triangle)),
              *(f"attribute {a + 1}" for a in range(n_attributes)))
    values, lines = source.block(count, fields, "triangle", header_line)
    source.expect_end("triangles")
    # A 6-node triangle lists its corners first (Triangle's -o2).
    triangles = np.empty((count, 3), np.int64)
    for c in range(3):
        triangles[:, c] = require_integers(values[:, 1 + c], lines, ele_path, "triangle",
                                           f"node {c + 1}", int32=False)
    _require_vertices_exist(triangles, lines, ele_path, "triangle", first, n)
    regions = (require_integers(values[:, 1 + per_triangle], lines, ele_path, "triangle",
                                "attribute (the region id)")
               if n_attributes else np.zeros(count, np.int64))

    segments = np.zeros((0, 2), np.int64)
    segment_markers = np.zeros(0, np.int64)
    marker_names = {}
    if os.path.exists(poly_path):
        poly_text = read_text(poly_path)
        poly_source = TextSource(poly_path, poly_text)
        marker_names = _group_names(poly_text, _MARKER_NAME_LINE, "segment marker ")
        (poly_vertices, *_), header = poly_source.header("vertex count", VERTEX_HEADER,
                                                         VERTEX_DEFAULTS)
        if poly_vertices:
            raise InputError("a mesh's .poly must have vertex count 0 (its vertices are in "
                             "the .node file)", poly_path, header)
        (s, n_markers), header = poly_source.header(
            "segment count", ("segment count", "boundary marker count"), (None, 0))
        fields = ("index", "first endpoint", "second endpoint",
                  *(("boundary marker",) * min(n_markers, 1)))
        values, segment_lines = poly_source.block(s, fields, "segment", header)
        segments = np.empty((s, 2), np.int64)
        for c in range(2):
            segments[:, c] = require_integers(values[:, 1 + c], segment_lines, poly_path,
                                              "segment", "endpoint", int32=False)
        _require_vertices_exist(segments, segment_lines, poly_path, "segment", first, n)
        segment_markers = (require_integers(values[:, 3], segment_lines, poly_path, "segment",
                                            "boundary marker")
                           if n_markers else np.ones(s, np.int64))
    mesh = Mesh.from_arrays(
        vertices.points, (triangles - first).astype(np.int32), regions.astype(np.int32),
        segments=(segments - first).astype(np.int32),
        segment_markers=segment_markers.astype(np.int32),
        vertex_markers=vertices.markers.astype(np.int32),
    )
    mesh.region_names, mesh.marker_names = region_names, marker_names
    return mesh, point_data


def _require_vertices_exist(indices, lines, path, what, first, n) -> None:
    outside = (indices < first) | (indices >= first + n)
    if outside.any():
        r, c = np.unravel_index(int(np.argmax(outside)), outside.shape)
        raise InputError(f"{what} refers to vertex {indices[r, c]}, which does not exist (the "
                         f"vertices are numbered {first} to {first + n - 1})", path,
                         int(lines[r]))


def _require_finite_output(points: np.ndarray, what: str) -> None:
    bad = ~np.isfinite(points).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"cannot write {what} {i}: its coordinates {tuple(points[i])} are not "
                         "finite")


def _stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]
