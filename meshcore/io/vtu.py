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
- point data ``vertex_marker`` (Int32), then each ``point_data`` array (Int64 or Float64).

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
our files with VTK's own XML reader), meshio, and :func:`meshcore.io.read_mesh`.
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


def write_vtu(mesh, path: str | os.PathLike, point_data: dict | None = None) -> None:
    """Write ``mesh`` to ``path`` as a .vtu (see the module docstring for the contents).

    ``point_data``: checked arrays (:func:`._point_data.check_point_data`), one value per
    vertex.
    """
    arrays, n_points, n_cells = _arrays(mesh, point_data or {})
    encoded = _encode(arrays)
    # The appended data hold the arrays last to first (see _xml_head for why).
    sizes = [len(header) + sum(map(len, blocks)) for header, blocks in encoded]
    offsets = np.concatenate([[0], np.cumsum(sizes[::-1])])[-2::-1].tolist()
    head = _xml_head(arrays, offsets, n_points, n_cells)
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


def _xml_head(arrays: list[_Array], offsets: list[int], n_points: int, n_cells: int) -> bytes:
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
             "  <UnstructuredGrid>",
             f'    <Piece NumberOfPoints="{n_points}" NumberOfCells="{n_cells}">']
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
