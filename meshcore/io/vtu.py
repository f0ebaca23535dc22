"""VTU meshes (VTK XML UnstructuredGrid), written by leppmesh itself.

What the file holds (the names and types meshio wrote for us before, so readers see the same
arrays):

- ``Points``: Float64, 3 components, z = 0;
- the cells: the triangles (VTK type 5), then the constrained segments as lines (type 3);
  ``connectivity`` and ``offsets`` Int32 (``offsets`` Int64 past 2**31 entries), ``types``
  UInt8 as VTK itself writes them (meshio wrote Int64: eight times the bytes for one value in
  256);
- cell data ``region`` (Int32): the material id of each triangle, 0 on the lines; ``marker``
  (Int32): each segment's marker, 0 on the triangles (a cell data array covers every cell);
- point data ``vertex_marker`` (Int32), then each ``point_data`` array (Int64 or Float64);
- field data naming every physical group (:mod:`.names`), meshio's layout: one Int32 array
  of two values ``[id, dimension]`` per group, named by the group's name (``silicon``:
  ``[3, 2]``, region 3; ``gate``: ``[2, 1]``, segment marker 2), inline ASCII.

The layout, chosen for speed (meshio took 0.64 s to write 4e5 triangles, most of it in zlib
at level 6; this writer takes about 0.05 s on 2 cores):

- every array is binary, in one ``<AppendedData encoding="raw">`` section after the XML: no
  base64, which costs time and a third more bytes. The arrays' data are appended last to
  first (:func:`_xml_head` says why);
- ``compressor="vtkZLibDataCompressor"``, VTK's blocked layout: each array is cut into blocks
  of :data:`BLOCK_SIZE` bytes, each block a zlib stream of its own, after a header of UInt32s
  ``[n_blocks, BLOCK_SIZE, size of the last block if partial (else 0), compressed size of
  each block...]``; 32 KiB blocks (VTK's own default): zlib compresses them faster than
  larger ones, which spill out of the cache, and ISA-L as fast;
- the streams come from ISA-L (the ``isal`` package) at level 1 where it is installed: on
  4e5 triangles 40 ms of CPU for 9.5 MB, where zlib takes 190 ms at level 1 for 8.7 MB and
  590 ms at level 6 for 8.7 MB; without it, from zlib at level 1. Any zlib reads both;
- blocks are compressed in threads, one per core (both libraries release the GIL);
- an array whose first block deflates by less than 1/8 (a control volume per vertex: doubles
  whose low bytes are noise, about 10%) is stored (zlib level 0, still a zlib stream), which
  costs a copy instead of a compression.

The file is written atomically (:mod:`._atomic`). Readers: ParaView and VTK (the tests read
our files with VTK's own XML reader), meshio, and :func:`read_vtu_with_data` here (what
:func:`meshcore.io.read_mesh` uses), which reads this layout and other binary ones without
meshio and builds the same mesh as meshio's path: on 1e6 triangles about 1.4 s instead of 2.3 s,
most of it now in :meth:`Mesh.from_arrays <meshcore.mesh.Mesh.from_arrays>` (matching the
twins), the file itself taking about 0.15 s (2 cores).
"""

from __future__ import annotations

import os
import sys
import threading
import zlib

import numpy as np

from ._atomic import atomic_paths

try:
    from isal.isal_zlib import compress as _compress
except ImportError:  # a platform without its wheel: the standard library's, 4 times slower
    from zlib import compress as _compress

BLOCK_SIZE = 1 << 15
LEVEL = 1
# An array is stored rather than compressed when its first block keeps more than this
# fraction of its size.
STORE_ABOVE = 7 / 8
MAX_THREADS = 8

VTK_TRIANGLE = 5
VTK_LINE = 3

_VTK_TYPES = {np.dtype(t): name for t, name in (
    (np.int8, "Int8"), (np.uint8, "UInt8"), (np.int16, "Int16"), (np.uint16, "UInt16"),
    (np.int32, "Int32"), (np.uint32, "UInt32"), (np.int64, "Int64"), (np.uint64, "UInt64"),
    (np.float32, "Float32"), (np.float64, "Float64"))}


class _Array:
    """One DataArray: its section, name, VTK type, components, and its bytes as pieces
    (contiguous arrays of one dtype, written one after the other)."""

    def __init__(self, section: str, name: str, pieces: list, components: int = 1):
        self.section = section
        self.name = name
        self.components = components
        self.pieces = [np.ascontiguousarray(piece).reshape(-1) for piece in pieces]
        dtypes = {piece.dtype for piece in self.pieces}
        if len(dtypes) != 1 or next(iter(dtypes)) not in _VTK_TYPES:
            raise ValueError(f"array {name!r} must be of one numeric dtype, found {dtypes}")
        self.vtk_type = _VTK_TYPES[dtypes.pop()]
        self.n_bytes = sum(piece.nbytes for piece in self.pieces)


def write_vtu(mesh, path: str | os.PathLike, point_data: dict | None = None,
              groups=None) -> None:
    """Write ``mesh`` to ``path`` as a .vtu (see the module docstring for the contents).

    ``point_data``: checked arrays (:func:`._point_data.check_point_data`), one value per
    vertex. ``groups``: the checked :class:`~meshcore.io.names.PhysicalGroups` (the mesh's
    own when None).
    """
    if groups is None:
        from .names import physical_groups

        groups = physical_groups(mesh, path=os.fspath(path))
    arrays, n_points, n_cells = _arrays(mesh, point_data or {})
    encoded = _encode(arrays)
    # The appended data hold the arrays last to first (see _xml_head for why).
    sizes = [len(header) + sum(map(len, blocks)) for header, blocks in encoded]
    offsets = np.concatenate([[0], np.cumsum(sizes[::-1])])[-2::-1].tolist()
    head = _xml_head(arrays, offsets, n_points, n_cells, groups.field_data())
    with atomic_paths(path) as (temporary,):
        with open(temporary, "wb") as handle:
            handle.write(head)
            for header, blocks in reversed(encoded):
                handle.write(header)
                handle.writelines(blocks)
            # The newline before the closing tag ends the raw data for readers that look
            # for it (meshio cuts the data at the last one).
            handle.write(b"\n  </AppendedData>\n</VTKFile>\n")


def _arrays(mesh, point_data: dict) -> tuple[list[_Array], int, int]:
    """(the file's arrays in the order they are written, number of points, of cells)."""
    points = np.asarray(mesh.points, np.float64).reshape(-1, 2)
    xyz = np.zeros((len(points), 3))
    xyz[:, :2] = points
    triangles = np.asarray(mesh.triangles, np.int32).reshape(-1, 3)
    segments = np.asarray(mesh.segments, np.int32).reshape(-1, 2)
    n_t, n_s = len(triangles), len(segments)
    offset_type = np.int32 if 3 * n_t + 2 * n_s < 2**31 else np.int64
    arrays = [
        _Array("Points", "Points", [xyz], components=3),
        _Array("Cells", "connectivity", [triangles, segments]),
        _Array("Cells", "types", [np.full(n_t, VTK_TRIANGLE, np.uint8),
                                  np.full(n_s, VTK_LINE, np.uint8)]),
        _Array("Cells", "offsets", [np.arange(3, 3 * n_t + 1, 3, dtype=offset_type),
                                    np.arange(3 * n_t + 2, 3 * n_t + 2 * n_s + 1, 2,
                                              dtype=offset_type)]),
        _Array("CellData", "region", [np.asarray(mesh.regions, np.int32),
                                      np.zeros(n_s, np.int32)]),
        _Array("CellData", "marker", [np.zeros(n_t, np.int32),
                                      np.asarray(mesh.segment_markers, np.int32)]),
        _Array("PointData", "vertex_marker", [np.asarray(mesh.vertex_markers, np.int32)]),
        *(_Array("PointData", name, [values]) for name, values in point_data.items()),
    ]
    return arrays, len(points), n_t + n_s


def _blocks(array: _Array) -> list:
    """The array's bytes cut into blocks of BLOCK_SIZE (the last one shorter): views into the
    pieces, except a block that straddles two pieces, which is joined."""
    blocks, carry, carried = [], [], 0
    for piece in array.pieces:
        view = memoryview(piece).cast("B")
        start = 0
        if carried:
            start = min(BLOCK_SIZE - carried, len(view))
            carry.append(view[:start])
            carried += start
            if carried == BLOCK_SIZE:
                blocks.append(b"".join(carry))
                carry, carried = [], 0
        end = start + (len(view) - start) // BLOCK_SIZE * BLOCK_SIZE
        blocks.extend(view[k:k + BLOCK_SIZE] for k in range(start, end, BLOCK_SIZE))
        if end < len(view):
            carry.append(view[end:])
            carried += len(view) - end
    if carried:
        blocks.append(b"".join(carry))
    return blocks


def _encode(arrays: list[_Array]) -> list[tuple[bytes, list[bytes]]]:
    """Each array as (its VTK compression header, its zlib blocks)."""
    blocks = [_blocks(array) for array in arrays]
    # First blocks first: how much each one shrinks decides how the rest of its array goes.
    probed = [k for k, array_blocks in enumerate(blocks) if array_blocks]
    firsts = _map_in_threads(_deflate, [(blocks[k][0], False) for k in probed])
    tasks, places = [], []
    for k, first in zip(probed, firsts, strict=True):
        store = len(first) > STORE_ABOVE * len(blocks[k][0])
        tasks += [(block, store) for block in blocks[k][1:]]
        places += [(k, b) for b in range(1, len(blocks[k]))]
        blocks[k][0] = first
    for (k, b), block in zip(places, _map_in_threads(_deflate, tasks), strict=True):
        blocks[k][b] = block
    encoded = []
    for array, array_blocks in zip(arrays, blocks, strict=True):
        header = np.array([len(array_blocks), BLOCK_SIZE, array.n_bytes % BLOCK_SIZE,
                           *map(len, array_blocks)], np.uint32)
        encoded.append((header.tobytes(), array_blocks))
    return encoded


def _deflate(task: tuple) -> bytes:
    """One block as a zlib stream: stored (``task[1]``) or compressed at LEVEL."""
    block, store = task
    return zlib.compress(block, 0) if store else _compress(block, LEVEL)


def _map_in_threads(function, items: list) -> list:
    """``[function(item) for item in items]``, spread over the cores: ``function`` must
    release the GIL for the threads to help (zlib and ISA-L do)."""
    n_threads = min(_n_cores(), MAX_THREADS, len(items))
    if n_threads <= 1:
        return [function(item) for item in items]
    results = [None] * len(items)
    lock = threading.Lock()
    position = [0]
    failures: list[BaseException] = []

    def work():
        try:
            while not failures:
                with lock:
                    i = position[0]
                    position[0] += 1
                if i >= len(items):
                    return
                results[i] = function(items[i])
        except BaseException as error:  # re-raised below, in the calling thread
            failures.append(error)

    helpers = [threading.Thread(target=work, daemon=True) for _ in range(n_threads - 1)]
    for helper in helpers:
        helper.start()
    work()
    for helper in helpers:
        helper.join()
    if failures:
        raise failures[0]
    return results


def _n_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _xml_head(arrays: list[_Array], offsets: list[int], n_points: int, n_cells: int,
              field_data: dict | None = None) -> bytes:
    """The XML up to the raw data; ``offsets[k]``: where array k starts in the appended data.

    The arrays are listed in the usual order (points, cells, cell data, point data) and their
    data appended in the reverse order. Readers go by the offsets, so the order is free, and
    this one keeps meshio (5.3) right: it turns raw data to base64 array by array, looking
    each array up by its raw offset with ``find(".//DataArray[@offset='...']")`` and
    rewriting that offset; in file order, the base64 offset of an array already done can
    equal the raw offset of the next, and ``find`` (first in document order) picks the wrong
    array. In reverse order, the arrays already done all come after the one looked up.
    """
    byte_order = "LittleEndian" if sys.byteorder == "little" else "BigEndian"
    lines = ['<?xml version="1.0"?>',
             f'<VTKFile type="UnstructuredGrid" version="0.1" byte_order="{byte_order}" '
             'header_type="UInt32" compressor="vtkZLibDataCompressor">',
             "  <UnstructuredGrid>"]
    if field_data:
        lines.append("    <FieldData>")
        lines += [f'      <DataArray type="Int32" Name="{_attribute(name)}" NumberOfTuples="2" '
                  f'format="ascii">{group_id} {dimension}</DataArray>'
                  for name, (group_id, dimension) in field_data.items()]
        lines.append("    </FieldData>")
    lines.append(f'    <Piece NumberOfPoints="{n_points}" NumberOfCells="{n_cells}">')
    section = None
    for array, offset in zip(arrays, offsets, strict=True):
        if array.section != section:
            if section is not None:
                lines.append(f"      </{section}>")
            section = array.section
            lines.append(f"      <{section}>")
        components = (f' NumberOfComponents="{array.components}"' if array.components != 1
                      else "")
        lines.append(f'        <DataArray type="{array.vtk_type}" Name="{_attribute(array.name)}"'
                     f'{components} format="appended" offset="{offset}"/>')
    lines += [f"      </{section}>", "    </Piece>", "  </UnstructuredGrid>",
              '  <AppendedData encoding="raw">', "   _"]
    return "\n".join(lines).encode("utf-8")


def _attribute(text: str) -> str:
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


# -- reading -------------------------------------------------------------------------------

try:
    from isal.isal_zlib import decompress as _decompress
    from isal.isal_zlib import error as _InflateError
except ImportError:  # inflating is slower without it, but not by much
    from zlib import decompress as _decompress
    from zlib import error as _InflateError

_NUMPY_TYPES = {name: dtype for dtype, name in _VTK_TYPES.items()}
_HEADER_TYPES = {"UInt32": np.dtype(np.uint32), "UInt64": np.dtype(np.uint64)}
# Points per cell of the cell types the mesh is made of; any other type goes to meshio.
_CELL_SIZES = {VTK_TRIANGLE: 3, VTK_LINE: 2}


class _NotOurs(Exception):
    """A layout the fast reader does not read (it leaves the file to meshio)."""


class _Corrupt(Exception):
    """A file in a layout the fast reader reads, whose data do not add up."""


def read_vtu_with_data(path: str | os.PathLike):
    """The mesh in the .vtu ``path`` and its point data, as
    :func:`.meshio_bridge.read_vtu_with_data` gives them, read faster.

    Reads binary data, raw appended or inline base64, uncompressed or in VTK's blocked
    zlib layout (vtkZLibDataCompressor), with UInt32 or UInt64 headers, of one piece of
    triangles and lines; the blocks are inflated in threads. Anything else (ASCII, other
    compressors, other cell types) goes to meshio, as before. A file whose data do not add
    up raises :class:`~meshcore.errors.InputError`.
    """
    from ..errors import InputError
    from . import meshio_bridge

    path = os.fspath(path)
    try:
        with open(path, "rb") as handle:
            raw = handle.read()
    except OSError:  # meshio's path names the problem as it always has
        return meshio_bridge.read_vtu_with_data(path)
    try:
        arrays, n_points, n_cells = _read_arrays(raw)
        cells = _cells(arrays, n_cells)
        point_data = {key[1]: array.shaped() for key, array in arrays.items()
                      if isinstance(key, tuple) and key[0] == "PointData"}
    except _NotOurs:
        return meshio_bridge.read_vtu_with_data(path)
    except _Corrupt as error:
        raise InputError(f"cannot read as VTU: {error}", path) from None
    points = arrays["Points"]
    if len(points.values) != 3 * n_points or points.components != 3:
        raise InputError(f"cannot read as VTU: the points hold {len(points.values)} values "
                         f"for {n_points} points", path)
    triangles, regions, segments, markers = cells
    vertex_markers = arrays.get(("PointData", "vertex_marker"))
    mesh = meshio_bridge.mesh_from_cells(
        points.values.reshape(-1, 3), triangles, regions, segments, markers,
        None if vertex_markers is None else vertex_markers.values, path)
    meshio_bridge.take_group_names(mesh, arrays["FieldData"])
    return mesh, meshio_bridge.point_data_from(point_data, mesh.n_vertices, path)


class _ReadArray:
    """A DataArray as read: its values (flat, in the file's dtype and byte order) and
    components (None where the file gives none)."""

    def __init__(self, values: np.ndarray, components: int | None):
        self.values = values
        self.components = components

    def shaped(self) -> np.ndarray:
        """As meshio gives it: (n, components) where the file gives the components."""
        if self.components is None:
            return self.values
        if self.components < 1 or len(self.values) % self.components:
            raise _NotOurs  # meshio warns and skips such an array
        return self.values.reshape(-1, self.components)


def _read_arrays(raw: bytes) -> tuple[dict, int, int]:
    """({"Points": ..., "connectivity": ..., ..., (section, name): ...}, number of points,
    of cells): the points and cell arrays by name, the cell and point data by (section,
    name)."""
    import xml.etree.ElementTree as ET

    appended = raw.find(b"<AppendedData")
    try:
        # The raw bytes are no XML: parse what comes before them.
        root = ET.fromstring(raw[:appended] + b"</VTKFile>" if appended >= 0 else raw)
    except ET.ParseError:
        raise _NotOurs from None
    if root.tag != "VTKFile" or root.get("type") != "UnstructuredGrid":
        raise _NotOurs
    compressor = root.get("compressor")
    header_type = _HEADER_TYPES.get(root.get("header_type", "UInt32"))
    byte_order = {"LittleEndian": "<", "BigEndian": ">"}.get(root.get("byte_order"))
    if (compressor not in (None, "vtkZLibDataCompressor") or header_type is None
            or byte_order is None or root.get("version", "0.1") not in ("0.1", "1.0")):
        raise _NotOurs
    header_type = header_type.newbyteorder(byte_order)
    grid = root.find("UnstructuredGrid")
    pieces = [] if grid is None else [e for e in grid if e.tag != "FieldData"]
    if len(pieces) != 1 or pieces[0].tag != "Piece":
        raise _NotOurs
    field_data = _field_data(grid)
    piece = pieces[0]
    data = _appended_data(raw, appended) if appended >= 0 else None
    jobs, elements = [], []
    for section in piece:
        if section.tag not in ("Points", "Cells", "PointData", "CellData"):
            raise _NotOurs
        for element in section:
            if element.tag != "DataArray" or element.get("type") not in _NUMPY_TYPES:
                raise _NotOurs
            fmt = element.get("format")
            if fmt == "appended" and data is not None:
                payload = _at_offset(data, element.get("offset"))
            elif fmt == "binary":
                payload = _Base64(element.text or "")
            else:
                raise _NotOurs
            jobs.append(_split(payload, compressor is not None, header_type))
            elements.append((section.tag, element))
    # Every block of every array, inflated in threads.
    blocks = [block for job in jobs if job[0] for block in job[1]]
    inflated = iter(_map_in_threads(_inflate, blocks))
    arrays = {}
    for (section, element), (compressed, parts, sizes) in zip(elements, jobs, strict=True):
        parts = [next(inflated) for _ in parts] if compressed else parts
        if [len(part) for part in parts] != sizes:
            raise _Corrupt(f"array {element.get('Name')!r} does not inflate to the sizes "
                           "its header gives")
        dtype = _NUMPY_TYPES[element.get("type")].newbyteorder(byte_order)
        joined = parts[0] if len(parts) == 1 else b"".join(parts)
        if len(joined) % dtype.itemsize:
            raise _Corrupt(f"array {element.get('Name')!r} holds a part of a value")
        components = element.get("NumberOfComponents")
        try:
            components = int(components) if components else None
        except ValueError:
            raise _NotOurs from None
        array = _ReadArray(np.frombuffer(joined, dtype), components)
        key = {"Points": "Points", "Cells": element.get("Name")}.get(
            section, (section, element.get("Name")))
        if key in arrays:  # meshio's error
            raise _NotOurs
        arrays[key] = array
    try:
        n_points = int(piece.get("NumberOfPoints"))
        n_cells = int(piece.get("NumberOfCells"))
    except (TypeError, ValueError):
        raise _NotOurs from None
    arrays["FieldData"] = field_data
    return arrays, n_points, n_cells


def _field_data(grid) -> dict[str, list[int]]:
    """The grid's field data arrays that hold integers in ASCII, ``{name: values}`` (the
    names of the physical groups are among them; see the module)."""
    out = {}
    for block in grid.findall("FieldData"):
        for element in block.findall("DataArray"):
            if element.get("format") != "ascii" or not element.get("type", "").startswith(
                    ("Int", "UInt")):
                continue
            try:
                out[element.get("Name")] = [int(v) for v in (element.text or "").split()]
            except ValueError:
                continue
    return out


def _appended_data(raw: bytes, appended: int) -> memoryview:
    """The bytes after the ``_`` of a raw ``<AppendedData>``, up to the end of the file."""
    tag_end = raw.find(b">", appended)
    tag = raw[appended:tag_end]
    if tag_end < 0 or b'encoding="raw"' not in tag:
        raise _NotOurs
    underscore = raw.find(b"_", tag_end)
    if underscore < 0 or raw[tag_end + 1:underscore].strip():
        raise _NotOurs
    if not raw.rstrip().endswith(b"</VTKFile>"):
        raise _Corrupt("the file is truncated (it does not end with </VTKFile>)")
    return memoryview(raw)[underscore + 1:]


def _at_offset(data: memoryview, offset) -> memoryview:
    try:
        offset = int(offset)
    except (TypeError, ValueError):
        raise _NotOurs from None
    if not 0 <= offset <= len(data):
        raise _Corrupt(f"an array's offset {offset} is past the end of the data")
    return data[offset:]


class _Base64:
    """Inline base64 data, decoded piece by piece (VTK encodes the header on its own)."""

    def __init__(self, text: str):
        self.text = "".join(text.split())


def _split(payload, compressed: bool, header_type: np.dtype) -> tuple[bool, list, list]:
    """(compressed, the array's blocks, the size each one inflates to); uncompressed
    data come as one block, which needs no inflating."""
    import binascii

    word = header_type.itemsize
    if isinstance(payload, _Base64):
        text = payload.text
        try:
            if not compressed:
                # The size, then the data: encoded together, or the size on its own.
                decoded = binascii.a2b_base64(text)
                if len(decoded) == word:
                    decoded += binascii.a2b_base64(text[_base64_length(word):])
                payload = memoryview(decoded)
            else:
                n_blocks = _words(binascii.a2b_base64(text[:_base64_length(word)]), word,
                                  header_type, 1)[0]
                length = _base64_length((3 + n_blocks) * word)
                payload = memoryview(binascii.a2b_base64(text[:length])[:(3 + n_blocks) * word]
                                     + binascii.a2b_base64(text[length:]))
        except binascii.Error as error:
            raise _Corrupt(f"bad base64 data ({error})") from None
    if not compressed:
        (size,) = _words(payload, word, header_type, 1)
        if len(payload) < word + size:
            raise _Corrupt("the file is truncated")
        return False, [payload[word:word + size]], [size]
    n_blocks, block_size, last_size = _words(payload, word, header_type, 3)
    compressed_sizes = _words(payload[3 * word:], word, header_type, n_blocks)
    ends = np.cumsum([(3 + n_blocks) * word, *compressed_sizes]).tolist()
    if ends[-1] > len(payload):
        raise _Corrupt("the file is truncated")
    blocks = [payload[start:end] for start, end in zip(ends[:-1], ends[1:], strict=True)]
    sizes = [block_size] * n_blocks
    if n_blocks and last_size:
        sizes[-1] = last_size
    return True, blocks, sizes


def _base64_length(n_bytes: int) -> int:
    return -(-n_bytes // 3) * 4


def _words(data, word: int, header_type: np.dtype, count: int) -> list[int]:
    """The first ``count`` header words of ``data``, or _Corrupt if it is shorter."""
    if count < 0 or len(data) < count * word:
        raise _Corrupt("the file is truncated")
    return np.frombuffer(data, header_type, count).tolist()


def _inflate(block) -> bytes:
    try:
        return _decompress(block, 15, BLOCK_SIZE)
    except (_InflateError, zlib.error) as error:
        raise _Corrupt(f"a zlib block is corrupt ({error})") from None


def _cells(arrays: dict, n_cells: int) -> tuple[list, list, list, list]:
    """([triangles], [regions], [segments], [markers]) as meshio's path gathers them: the
    triangles (lines) in file order, with the ``region`` (``marker``) cell data."""
    try:
        connectivity = arrays["connectivity"].values
        offsets = arrays["offsets"].values
        types = arrays["types"].values
    except KeyError:
        raise _NotOurs from None
    if len(offsets) != n_cells or len(types) != n_cells:
        raise _NotOurs  # meshio's error
    triangle_mask = types == VTK_TRIANGLE
    line_mask = types == VTK_LINE
    if not (triangle_mask | line_mask).all():
        raise _NotOurs
    sizes = np.where(triangle_mask, 3, 2)
    ends = np.cumsum(sizes)
    if not np.array_equal(offsets, ends) or (len(ends) and ends[-1] != len(connectivity)):
        raise _NotOurs
    n_triangles = int(triangle_mask.sum())
    if triangle_mask[:n_triangles].all():  # triangles first, as we write them
        triangles = connectivity[:3 * n_triangles].reshape(-1, 3)
        segments = connectivity[3 * n_triangles:].reshape(-1, 2)
    else:
        starts = ends - sizes
        triangles = connectivity[starts[triangle_mask, None] + np.arange(3)]
        segments = connectivity[starts[line_mask, None] + np.arange(2)]

    def cell_values(name: str, mask: np.ndarray, default: int) -> np.ndarray:
        array = arrays.get(("CellData", name))
        if array is None:
            return np.full(int(mask.sum()), default)
        if array.components not in (None, 1) or len(array.values) != n_cells:
            raise _NotOurs
        return array.values[mask]

    regions = cell_values("region", triangle_mask, 0)
    markers = cell_values("marker", line_mask, 1)
    # meshio gives a block per run of one type; an empty file, no block at all.
    return ([triangles] if n_triangles else [], [regions] if n_triangles else [],
            [segments] if len(segments) else [], [markers] if len(segments) else [])
