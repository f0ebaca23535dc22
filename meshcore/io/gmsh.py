"""Gmsh meshes (.msh), written by leppmesh itself: version 2.2 ASCII (the default), 2.2 binary,
and 4.1 (ASCII or binary).

What every file holds:

- the points (z = 0), tagged 1..n in the mesh's order;
- the triangles (element type 2), then the constrained segments as lines (type 1);
- a physical group per region (dimension 2, tag: the material id) and per segment marker
  (dimension 1, tag: the marker), each named in ``$PhysicalNames`` (:mod:`.names`: every group
  has a name, unique across dimensions, which is how DEVSIM and FiPy find them);
- with ``node_data``, ``$NodeData "vertex_marker"`` (the vertex markers) and one
  ``$NodeData`` view per entry of ``point_data``: Gmsh's node data are doubles, so every
  array, integer or not, reads back as float64 (integers up to 2**53 exactly). Without it the
  file holds the mesh's own sections only: DEVSIM's reader refuses any other (a syntax error
  at the first line of ``$NodeData``).

Version 2.2 gives each element two tags, the physical and the elementary one, both the group's
id. Version 4.1 puts the elements in entities (``$Entities``): a surface per region and a curve
per segment marker, numbered from 1 in each dimension, each carrying its physical tag, which is
how Gmsh 4 itself reads physical groups back; the nodes are one block on the first surface, and
the elements come in one block per entity (a region's triangles together, in the mesh's order
within the region, so the order of the triangles read back is by region).

The ASCII text is made by one compiled pass over the rows (:mod:`meshcore._text_kernel`):
integers as their digits, doubles exactly, with the fewest of 15, 16 or 17 significant digits
that read back as the same double, laid out as Python's ``repr`` lays them out. meshio's ASCII
writer takes 5 to 7 s of CPU for 1e6 triangles (formatting row by row), and is wrong with node
data under numpy 2; this one about 0.3 s (benchmarks/bench_io.py). Tests read every
coordinate back bit for bit.
"""

from __future__ import annotations

import os

import numpy as np

from ._atomic import atomic_paths

VERSIONS = ("2.2", "4.1")
GMSH_TRIANGLE = 2
GMSH_LINE = 1
_SIZE_T = np.dtype(np.uintp)
_INT = np.dtype(np.int32)


def write_gmsh(mesh, path: str | os.PathLike, groups, point_data: dict | None = None, *,
               version: str = "2.2", binary: bool = False, node_data: bool = True) -> None:
    """Write ``mesh`` to ``path`` as Gmsh ``version`` ("2.2" or "4.1"), ASCII or ``binary``.

    ``groups``: the checked :class:`~meshcore.io.names.PhysicalGroups` of the mesh;
    ``point_data``: checked arrays (:func:`._point_data.check_point_data`), written with the
    vertex markers as ``$NodeData`` when ``node_data``.
    """
    if version not in VERSIONS:
        raise ValueError(f"Gmsh version {version!r} is not one of {', '.join(VERSIONS)}")
    points = np.asarray(mesh.points, np.float64).reshape(-1, 2)
    triangles = np.asarray(mesh.triangles, np.int64).reshape(-1, 3)
    segments, markers = _segments(mesh)
    regions = np.asarray(mesh.regions, np.int64)
    data = {"vertex_marker": np.asarray(mesh.vertex_markers, np.int64), **(point_data or {})}
    pieces = [b"$MeshFormat\n", f"{version} {int(binary)} 8\n".encode()]
    if binary:
        pieces += [np.array([1], _INT).tobytes(), b"\n"]
    pieces.append(b"$EndMeshFormat\n")
    pieces.append(_physical_names(groups))
    if version == "2.2":
        pieces += _body_22(points, triangles, regions, segments, markers, binary)
    else:
        pieces += _body_41(points, triangles, regions, segments, markers, groups, binary)
    for name, values in data.items() if node_data else ():
        pieces += _node_data(name, values, binary, version)
    with atomic_paths(path) as (temporary,):
        with open(temporary, "wb") as handle:
            handle.writelines(pieces)


def _segments(mesh) -> tuple[np.ndarray, np.ndarray]:
    """(segments (k, 2), markers (k,)) as int64, from one scan of the half-edges where the
    mesh offers it."""
    both = getattr(mesh, "segments_with_markers", None)
    segments, markers = both() if both else (mesh.segments, mesh.segment_markers)
    return (np.asarray(segments, np.int64).reshape(-1, 2), np.asarray(markers, np.int64))


def _physical_names(groups) -> bytes:
    rows = [f'{dimension} {tag} "{name}"'
            for dimension, named in ((2, groups.regions), (1, groups.markers))
            for tag, name in named]
    return (f"$PhysicalNames\n{len(rows)}\n" + "".join(row + "\n" for row in rows)
            + "$EndPhysicalNames\n").encode("utf-8")


def _buffer(array: np.ndarray) -> memoryview:
    """The bytes of a contiguous array, for the file, without copying them."""
    return memoryview(np.ascontiguousarray(array)).cast("B")


def _xyz(points: np.ndarray) -> np.ndarray:
    xyz = np.zeros((len(points), 3))
    xyz[:, :2] = points
    return xyz


def _body_22(points, triangles, regions, segments, markers, binary: bool) -> list:
    n_v, n_t, n_s = len(points), len(triangles), len(segments)
    node_ids = np.arange(1, n_v + 1)
    pieces = [b"$Nodes\n", f"{n_v}\n".encode()]
    if binary:
        nodes = np.empty(n_v, [("id", _INT), ("xyz", np.float64, 3)])
        nodes["id"] = node_ids
        nodes["xyz"] = _xyz(points)
        pieces += [_buffer(nodes), b"\n"]
    else:
        pieces.append(text_rows([node_ids, points[:, 0], points[:, 1], b"0"]))
    pieces += [b"$EndNodes\n", b"$Elements\n", f"{n_t + n_s}\n".encode()]
    blocks = [(GMSH_TRIANGLE, triangles, regions, 1), (GMSH_LINE, segments, markers, 1 + n_t)]
    for element_type, cells, tags, first in blocks:
        if not len(cells):
            continue
        ids = np.arange(first, first + len(cells))
        if binary:
            rows = np.empty((len(cells), 3 + cells.shape[1]), _INT)
            rows[:, 0], rows[:, 1], rows[:, 2] = ids, tags, tags
            rows[:, 3:] = cells
            rows[:, 3:] += 1
            pieces += [np.array([element_type, len(cells), 2], _INT).tobytes(), _buffer(rows)]
        else:
            pieces.append(text_rows([ids, f"{element_type} 2".encode(), tags, tags,
                                     *(cells + 1).T]))
    if binary:
        pieces.append(b"\n")
    pieces.append(b"$EndElements\n")
    return pieces


def _by_entity(cells: np.ndarray, entity: np.ndarray, n_entities: int) -> list[np.ndarray]:
    """The cells of each entity, in the mesh's order within it."""
    order = np.argsort(entity, kind="stable")
    starts = np.concatenate([[0], np.cumsum(np.bincount(entity, minlength=n_entities))])
    return [cells[order[starts[k]:starts[k + 1]]] for k in range(n_entities)]


def _box(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """(min x, y, z, max x, y, z) of the cells' points."""
    if not len(cells):
        return np.zeros(6)
    corners = cells.reshape(-1)
    # One coordinate at a time: a reduction along the rows of (n, 2) is many times slower.
    x, y = points[:, 0][corners], points[:, 1][corners]
    return np.array([x.min(), y.min(), 0.0, x.max(), y.max(), 0.0])


def _body_41(points, triangles, regions, segments, markers, groups, binary: bool) -> list:
    n_v, n_t, n_s = len(points), len(triangles), len(segments)
    region_ids = np.array([tag for tag, _ in groups.regions], np.int64)
    marker_ids = np.array([tag for tag, _ in groups.markers], np.int64)
    # Entity k (from 1) of each dimension is the k-th group of that dimension.
    surfaces = _by_entity(triangles, np.searchsorted(region_ids, regions), len(region_ids))
    curves = _by_entity(segments, np.searchsorted(marker_ids, markers), len(marker_ids))
    entities = [(marker_ids, [_box(points, cells) for cells in curves]),
                (region_ids, [_box(points, cells) for cells in surfaces])]
    pieces = [b"$Entities\n"]
    if binary:
        pieces.append(np.array([0, len(marker_ids), len(region_ids), 0], _SIZE_T).tobytes())
        for ids, boxes in entities:
            for k, (tag, box) in enumerate(zip(ids.tolist(), boxes, strict=True)):
                pieces += [np.array([k + 1], _INT).tobytes(), box.tobytes(),
                           np.array([1], _SIZE_T).tobytes(), np.array([tag], _INT).tobytes(),
                           np.array([0], _SIZE_T).tobytes()]
        pieces.append(b"\n")
    else:
        pieces.append(f"0 {len(marker_ids)} {len(region_ids)} 0\n".encode())
        for ids, boxes in entities:
            for k, (tag, box) in enumerate(zip(ids.tolist(), boxes, strict=True)):
                pieces.append((f"{k + 1} " + " ".join(map(repr, box.tolist()))
                               + f" 1 {tag} 0\n").encode())
    pieces.append(b"$EndEntities\n")

    node_ids = np.arange(1, n_v + 1)
    pieces.append(b"$Nodes\n")
    if binary:
        pieces += [np.array([1, n_v, 1, n_v], _SIZE_T).tobytes(),
                   np.array([2, 1, 0], _INT).tobytes(), np.array([n_v], _SIZE_T).tobytes(),
                   _buffer(node_ids.astype(_SIZE_T)), _buffer(_xyz(points)), b"\n"]
    else:
        pieces += [f"1 {n_v} 1 {n_v}\n2 1 0 {n_v}\n".encode(), text_rows([node_ids]),
                   text_rows([points[:, 0], points[:, 1], b"0"])]
    pieces.append(b"$EndNodes\n")

    # One block per entity: the triangles of each region, then the lines of each marker.
    blocks = [(2, k + 1, GMSH_TRIANGLE, cells) for k, cells in enumerate(surfaces)]
    blocks += [(1, k + 1, GMSH_LINE, cells) for k, cells in enumerate(curves)]
    n_elements = n_t + n_s
    pieces.append(b"$Elements\n")
    if binary:
        pieces.append(np.array([len(blocks), n_elements, 1, n_elements], _SIZE_T).tobytes())
    else:
        pieces.append(f"{len(blocks)} {n_elements} 1 {n_elements}\n".encode())
    first = 1
    for dimension, entity_tag, element_type, cells in blocks:
        ids = np.arange(first, first + len(cells))
        first += len(cells)
        if binary:
            rows = np.empty((len(cells), 1 + cells.shape[1]), _SIZE_T)
            rows[:, 0] = ids
            rows[:, 1:] = cells
            rows[:, 1:] += 1
            pieces += [np.array([dimension, entity_tag, element_type], _INT).tobytes(),
                       np.array([len(cells)], _SIZE_T).tobytes(), _buffer(rows)]
        else:
            pieces.append(f"{dimension} {entity_tag} {element_type} {len(cells)}\n".encode())
            if len(cells):
                pieces.append(text_rows([ids, *(cells + 1).T]))
    if binary:
        pieces.append(b"\n")
    pieces.append(b"$EndElements\n")
    return pieces


def _node_data(name: str, values: np.ndarray, binary: bool, version: str) -> list:
    n = len(values)
    head = f'$NodeData\n1\n"{name}"\n1\n0.0\n3\n0\n1\n{n}\n'.encode()
    if binary:
        rows = np.empty(n, [("id", _INT), ("value", np.float64)])
        rows["id"] = np.arange(1, n + 1)
        rows["value"] = values
        body = [_buffer(rows), b"\n"]
    else:
        body = [text_rows([np.arange(1, n + 1), values])] if n else []
    return [head, *body, b"$EndNodeData\n"]


# -- text ------------------------------------------------------------------------------------

# The longest double: "-1.2345678901234567e-308" or "-0.000012345678901234567".
DOUBLE_WIDTH = 24


def text_rows(columns: list) -> memoryview:
    """Rows of text (bytes, as a memoryview), one per entry of the columns, fields joined by a
    space, each row ending in a newline. A column is an array of integers, an array of
    doubles (written exactly: see :mod:`meshcore._text_kernel`), or bytes written on every
    row; the arrays have one length."""
    from .._text_kernel import CONSTANT, DOUBLE, INTEGER, format_rows

    lengths = {len(column) for column in columns if not isinstance(column, bytes)}
    if len(lengths) != 1:
        raise ValueError("the columns must hold one value per row")
    (n_rows,) = lengths
    if not n_rows:
        return memoryview(b"")
    integers, doubles, constants, fields = [], [], [], []
    width, constant_size = 0, 0
    for column in columns:
        if isinstance(column, bytes):
            fields.append((CONSTANT, constant_size, len(column)))
            constants.append(column)
            constant_size += len(column)
            width += len(column) + 1
            continue
        column = np.asarray(column).reshape(-1)
        if column.dtype.kind in "iub":
            fields.append((INTEGER, len(integers), 0))
            integers.append(column)
            largest = max(-int(column.min()), int(column.max()))
            width += len(str(largest)) + 2
        else:
            if not np.isfinite(column).all():
                raise ValueError("only finite doubles can be written as text")
            fields.append((DOUBLE, len(doubles), 0))
            doubles.append(column)
            width += DOUBLE_WIDTH + 1
    # One row per column: each column is copied once (a (rows, columns) table would be a
    # transpose, three times slower).
    integer_table = np.empty((len(integers), n_rows), np.int64)
    for k, column in enumerate(integers):
        integer_table[k] = column
    double_table = np.empty((len(doubles), n_rows), np.float64)
    for k, column in enumerate(doubles):
        double_table[k] = column
    out = np.empty(n_rows * width, np.uint8)
    size = format_rows(integer_table, double_table, np.array(fields, np.int64).reshape(-1, 3),
                       np.frombuffer(b"".join(constants) or b" ", np.uint8).copy(), out)
    # A view, not a copy: file writes take any buffer.
    return memoryview(out[:size])
