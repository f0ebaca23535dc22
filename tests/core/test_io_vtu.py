"""The .vtu writer: what the file holds, as three independent readers see it.

- :func:`parse_vtu`, here, reads the layout byte by byte (the XML, then each array's VTK
  compression header and zlib blocks) and checks every size and offset on the way;
- meshio, which wrote our .vtu files before: the same arrays must come out of our file as out
  of the file meshio writes for the same mesh;
- VTK's own XMLUnstructuredGridReader (what ParaView uses), when the ``vtk`` wheel is there.

Each compares exactly, dtypes included, with :func:`expected_arrays`, built from the mesh's
public arrays without the writer's code.
"""

from __future__ import annotations

import functools
import os
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest
from test_io_roundtrip import _triangulated, _two_squares

import meshcore
from meshcore.control_volumes import control_volumes
from meshcore.geometry import Geometry
from meshcore.io import read_mesh_with_data, vtu, write_mesh
from meshcore.mesh import Mesh

TAIL = b"\n  </AppendedData>\n</VTKFile>\n"


@functools.cache
def _refined() -> Mesh:
    """About 30000 triangles, two regions, an interface and a dangling segment: every array
    spans several 32 KiB blocks, and the triangles' part of each cell array ends inside one.
    Made once (no test changes it)."""
    angles = 2 * np.pi * np.arange(24) / 24
    circle = 0.5 + 0.3 * np.stack([np.cos(angles), np.sin(angles)], 1)
    vertices = np.concatenate([[[0, 0], [1, 0], [1, 1], [0, 1]], circle,
                               [[0.05, 0.1], [0.15, 0.05]]])
    segments = ([(i, (i + 1) % 4) for i in range(4)]
                + [(4 + i, 4 + (i + 1) % 24) for i in range(24)] + [(28, 29)])
    geometry = Geometry(vertices=vertices, segments=segments,
                        segment_markers=[1] * 4 + [2] * 24 + [3],
                        region_points=[[0.05, 0.5], [0.5, 0.5]], region_ids=[1, 2])
    return meshcore.mesh_geometry(geometry, min_angle=30, max_area=5e-5, stats=False).mesh


def _one_triangle() -> Mesh:
    """No segments at all: the line cells' pieces are empty."""
    return Mesh.from_arrays([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], [7])


MESHES = {"two squares": _two_squares, "triangulated": _triangulated, "refined": _refined,
          "one triangle": _one_triangle}


def point_data(mesh: Mesh) -> dict[str, np.ndarray]:
    """The command line's control volumes, an integer array with negatives, and random
    doubles (which deflate does not shrink: they are stored)."""
    boxes = control_volumes(mesh)
    data = {"control_volume": boxes.volume}
    for column, region_id in enumerate(boxes.region_ids.tolist()):
        data[f"control_volume_region_{region_id}"] = boxes.volume_by_region[:, column]
    data["n_neighbours"] = np.arange(mesh.n_vertices, dtype=np.int64) * 3 - 5
    data["noise"] = np.random.default_rng(3).random(mesh.n_vertices)
    return data


def expected_arrays(mesh: Mesh, data: dict) -> dict[str, np.ndarray]:
    """What the file must hold, by name: cells are the triangles, then the segments."""
    triangles, segments = mesh.triangles, mesh.segments
    n_t, n_s = len(triangles), len(segments)
    return {
        "Points": np.column_stack([mesh.points, np.zeros(mesh.n_vertices)]),
        "connectivity": np.concatenate([triangles.reshape(-1), segments.reshape(-1)]
                                       ).astype(np.int32),
        "offsets": np.cumsum([3] * n_t + [2] * n_s).astype(np.int32),
        "types": np.array([5] * n_t + [3] * n_s, np.uint8),
        "region": np.concatenate([mesh.regions, np.zeros(n_s)]).astype(np.int32),
        "marker": np.concatenate([np.zeros(n_t), mesh.segment_markers]).astype(np.int32),
        "vertex_marker": mesh.vertex_markers.astype(np.int32),
        **{name: np.asarray(values) for name, values in data.items()},
    }


def parse_vtu(path) -> tuple[ET.Element, dict[str, np.ndarray], dict[str, list[tuple]]]:
    """(the XML root, the arrays by name, each array's blocks as (compressed, raw) sizes).

    Reads the layout the module docstring of :mod:`meshcore.io.vtu` describes, and fails on
    anything out of place: an offset that is not where the previous array ended, a block of
    the wrong size, bytes left over.
    """
    raw = open(path, "rb").read()
    start = raw.index(b'<AppendedData encoding="raw">')
    root = ET.fromstring(raw[:start] + b"</VTKFile>")
    assert root.tag == "VTKFile" and root.get("type") == "UnstructuredGrid"
    assert root.get("compressor") == "vtkZLibDataCompressor"
    assert root.get("header_type") == "UInt32"
    order = "<" if root.get("byte_order") == "LittleEndian" else ">"
    underscore = raw.index(b"_", start)
    assert raw[start:underscore].endswith(b'">\n   ')
    assert raw.endswith(TAIL)
    data = raw[underscore + 1:len(raw) - len(TAIL)]
    arrays, blocks = {}, {}
    position = 0
    # The arrays follow one another in the appended data, in any order (ours: last first).
    # The field data (the names of the groups, issue 14) are inline, not appended.
    elements = list(root.find("UnstructuredGrid/Piece").iter("DataArray"))
    for element in sorted(elements, key=lambda e: int(e.get("offset"))):
        assert element.get("format") == "appended"
        assert int(element.get("offset")) == position, element.get("Name")
        n_blocks, block_size, partial = np.frombuffer(data, order + "u4", 3, position)
        sizes = np.frombuffer(data, order + "u4", n_blocks, position + 12)
        position += 12 + 4 * int(n_blocks)
        pieces = []
        for k, size in enumerate(sizes.tolist()):
            piece = zlib.decompress(data[position:position + size])
            last = k == n_blocks - 1
            assert len(piece) == (partial if last and partial else block_size)
            pieces.append(piece)
            position += size
        blocks[element.get("Name")] = [(int(s), len(p)) for s, p in zip(sizes, pieces)]
        dtype = np.dtype(order + {"Int32": "i4", "Int64": "i8", "UInt8": "u1",
                                  "Float64": "f8"}[element.get("type")])
        values = np.frombuffer(b"".join(pieces), dtype).astype(dtype.newbyteorder("="))
        components = int(element.get("NumberOfComponents", 1))
        arrays[element.get("Name")] = values.reshape(-1, components) if components > 1 \
            else values
    assert position == len(data)
    in_order = [element.get("Name") for element in elements]
    return root, {name: arrays[name] for name in in_order}, blocks


def _assert_equal_arrays(got: dict, expected: dict) -> None:
    assert list(got) == list(expected)
    for name, values in expected.items():
        assert got[name].dtype == values.dtype, name
        np.testing.assert_array_equal(got[name], values, err_msg=name)


@pytest.fixture(params=[None, 100], ids=["32 KiB blocks", "100-byte blocks"])
def block_size(request, monkeypatch):
    """Tiny blocks put block edges inside values and across every pair of pieces."""
    if request.param is not None:
        monkeypatch.setattr(vtu, "BLOCK_SIZE", request.param)
    return vtu.BLOCK_SIZE


@pytest.fixture(params=["isal", "zlib"])
def compressor(request, monkeypatch):
    """ISA-L where installed, the standard library's zlib otherwise: test both."""
    if request.param == "zlib":
        monkeypatch.setattr(vtu, "_compress", zlib.compress)
    else:
        isal_zlib = pytest.importorskip("isal.isal_zlib")
        monkeypatch.setattr(vtu, "_compress", isal_zlib.compress)
    return request.param


@pytest.mark.parametrize("name", MESHES)
def test_the_file_holds_what_was_meant(tmp_path, name, block_size, compressor):
    mesh = MESHES[name]()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "m.vtu", point_data=data)
    root, arrays, blocks = parse_vtu(tmp_path / "m.vtu")
    piece = root.find("UnstructuredGrid/Piece")
    assert int(piece.get("NumberOfPoints")) == mesh.n_vertices
    assert int(piece.get("NumberOfCells")) == mesh.n_triangles + mesh.n_segments
    sections = {element.get("Name"): section.tag for section in piece
                for element in section}
    assert sections["Points"] == "Points" and sections["types"] == "Cells"
    assert sections["region"] == "CellData" and sections["noise"] == "PointData"
    expected = expected_arrays(mesh, data)
    # The file's order: points, cells, cell data, point data.
    order = ["Points", "connectivity", "types", "offsets", "region", "marker",
             "vertex_marker", *data]
    _assert_equal_arrays(arrays, {key: expected[key] for key in order})
    assert all(len(b) == -(-expected[key].nbytes // block_size) for key, b in blocks.items())
    assert os.listdir(tmp_path) == ["m.vtu"]


def test_incompressible_arrays_are_stored_and_the_rest_compressed(tmp_path, compressor):
    mesh = _refined()
    write_mesh(mesh, tmp_path / "m.vtu", point_data=point_data(mesh))
    _, _, blocks = parse_vtu(tmp_path / "m.vtu")
    # After a first block that deflate barely shrinks, the noise is stored (level 0: a few
    # bytes more than the data); index arrays shrink to well under their size.
    assert len(blocks["noise"]) > 2
    assert all(compressed > size for compressed, size in blocks["noise"][1:])
    for name in ("connectivity", "offsets", "types", "region", "control_volume_region_1"):
        assert sum(c for c, _ in blocks[name]) < 0.7 * sum(s for _, s in blocks[name]), name


def test_the_bytes_do_not_depend_on_the_number_of_threads(tmp_path, monkeypatch):
    mesh = _refined()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "threads.vtu", point_data=data)
    monkeypatch.setattr(vtu, "_n_cores", lambda: 1)
    write_mesh(mesh, tmp_path / "one.vtu", point_data=data)
    monkeypatch.setattr(vtu, "_n_cores", lambda: 5)
    write_mesh(mesh, tmp_path / "five.vtu", point_data=data)
    one = (tmp_path / "one.vtu").read_bytes()
    assert (tmp_path / "threads.vtu").read_bytes() == one
    assert (tmp_path / "five.vtu").read_bytes() == one


def test_an_empty_mesh_is_a_valid_file(tmp_path):
    """meshio could not write it (nor read it: it fails on a grid without cells); VTK can."""
    mesh = Mesh.from_arrays(np.zeros((0, 2)), np.zeros((0, 3), int))
    write_mesh(mesh, tmp_path / "m.vtu")
    root, arrays, blocks = parse_vtu(tmp_path / "m.vtu")
    assert root.find("UnstructuredGrid/Piece").get("NumberOfCells") == "0"
    assert all(len(values) == 0 for values in arrays.values())
    assert all(b == [] for b in blocks.values())
    _vtk_matches(tmp_path / "m.vtu", expected_arrays(mesh, {}))


# -- meshio --------------------------------------------------------------------------------

def _meshio_arrays(data) -> dict[str, np.ndarray]:
    """A meshio mesh's arrays under our names: meshio splits the cells into one block per type."""
    types = [block.type for block in data.cells]
    assert types == ["triangle", "line"] or (types == ["triangle"]
                                             and data.cells[0].data.shape[1] == 3)
    arrays = {"Points": data.points,
              "triangles": data.cells[0].data,
              "lines": data.cells[1].data if len(types) > 1 else np.zeros((0, 2), np.int32)}
    for name, values in data.cell_data.items():
        arrays[name] = np.concatenate(values)
    arrays.update(data.point_data)
    return arrays


def _as_meshio_sees(expected: dict, n_triangles: int) -> dict[str, np.ndarray]:
    connectivity = expected["connectivity"]
    out = {"Points": expected["Points"],
           "triangles": connectivity[:3 * n_triangles].reshape(-1, 3),
           "lines": connectivity[3 * n_triangles:].reshape(-1, 2),
           "region": expected["region"], "marker": expected["marker"]}
    out.update({k: v for k, v in expected.items() if k not in
                ("Points", "connectivity", "offsets", "types", "region", "marker")})
    return out


def _write_as_meshio_did(mesh: Mesh, path, data: dict) -> None:
    """The .vtu writer of leppmesh before it had its own: meshio's, with these arrays."""
    import meshio

    segments = mesh.segments
    out = meshio.Mesh(
        np.column_stack([mesh.points, np.zeros(mesh.n_vertices)]),
        [("triangle", mesh.triangles.astype(np.int32)), ("line", segments)],
        cell_data={"region": [mesh.regions, np.zeros(len(segments), np.int32)],
                   "marker": [np.zeros(mesh.n_triangles, np.int32), mesh.segment_markers]},
        point_data={"vertex_marker": mesh.vertex_markers, **data})
    meshio.write(path, out, file_format="vtu")


@pytest.mark.parametrize("name", MESHES)
def test_meshio_reads_what_was_meant(tmp_path, name, block_size, compressor):
    import meshio

    mesh = MESHES[name]()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "m.vtu", point_data=data)
    got = _meshio_arrays(meshio.read(tmp_path / "m.vtu"))
    expected = _as_meshio_sees(expected_arrays(mesh, data), mesh.n_triangles)
    assert sorted(got) == sorted(expected)
    for key, values in expected.items():
        if key not in ("triangles", "lines"):  # meshio makes every cell block int64
            assert got[key].dtype == values.dtype, key
        np.testing.assert_array_equal(got[key], values, err_msg=key)


@pytest.mark.parametrize("name", MESHES)
def test_the_same_arrays_as_the_file_meshio_writes(tmp_path, name):
    import meshio

    mesh = MESHES[name]()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "ours.vtu", point_data=data)
    _write_as_meshio_did(mesh, str(tmp_path / "meshio.vtu"), {k: v.copy() for k, v in
                                                               data.items()})
    ours = _meshio_arrays(meshio.read(tmp_path / "ours.vtu"))
    theirs = _meshio_arrays(meshio.read(tmp_path / "meshio.vtu"))
    assert list(ours) == list(theirs)
    for key in theirs:
        assert ours[key].dtype == theirs[key].dtype, key
        np.testing.assert_array_equal(ours[key], theirs[key], err_msg=key)
    # And, where the data outweigh the XML, smaller: no base64, one byte per cell type.
    if name == "refined":
        sizes = [os.path.getsize(tmp_path / f) for f in ("ours.vtu", "meshio.vtu")]
        assert 1.2 * sizes[0] < sizes[1]


def test_our_reader_reads_it_back(tmp_path):
    mesh = _refined()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "m.vtu", point_data=data)
    got, got_data = read_mesh_with_data(tmp_path / "m.vtu")
    np.testing.assert_array_equal(got.points, mesh.points)
    np.testing.assert_array_equal(got.triangles, mesh.triangles)
    np.testing.assert_array_equal(got.regions, mesh.regions)
    np.testing.assert_array_equal(got.segments, mesh.segments)
    np.testing.assert_array_equal(got.segment_markers, mesh.segment_markers)
    assert list(got_data) == list(data)
    for key, values in data.items():
        np.testing.assert_array_equal(got_data[key], values)


def test_names_are_escaped_in_the_xml(tmp_path):
    """write_mesh allows no such names (see _point_data); the writer escapes them anyway."""
    import meshio

    mesh = _two_squares()
    name = 'a&b<"c">'
    vtu.write_vtu(mesh, tmp_path / "m.vtu", point_data={name: np.arange(6.0)})
    np.testing.assert_array_equal(meshio.read(tmp_path / "m.vtu").point_data[name],
                                  np.arange(6.0))


# -- VTK's own reader ----------------------------------------------------------------------

def _vtk_matches(path, expected: dict) -> None:
    """VTK's XML reader (ParaView's) reads ``path`` without an error or warning, and finds
    ``expected``."""
    xml = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = xml.vtkXMLUnstructuredGridReader()
    complaints = []
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda caller, what: complaints.append(what))
    reader.SetFileName(str(path))
    reader.Update()
    assert not complaints and reader.GetErrorCode() == 0
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() == len(expected["Points"])
    assert grid.GetNumberOfCells() == len(expected["types"])
    cells = grid.GetCells()
    got = {"Points": vtk_to_numpy(grid.GetPoints().GetData()).reshape(-1, 3)
           if grid.GetNumberOfPoints() else np.zeros((0, 3)),
           "connectivity": vtk_to_numpy(cells.GetConnectivityArray()),
           # VTK keeps a leading 0 before the offsets the file gives.
           "offsets": vtk_to_numpy(cells.GetOffsetsArray())[1:],
           "types": vtk_to_numpy(grid.GetCellTypes())}
    for data in (grid.GetCellData(), grid.GetPointData()):
        for k in range(data.GetNumberOfArrays()):
            got[data.GetArrayName(k)] = vtk_to_numpy(data.GetArray(k))
    assert sorted(got) == sorted(expected)
    for key, values in expected.items():
        if key not in ("connectivity", "offsets", "Points"):
            # VTK turns connectivity and offsets into its own index type (Int64).
            assert got[key].dtype == values.dtype, key
        np.testing.assert_array_equal(got[key], values, err_msg=key)


@pytest.mark.parametrize("name", MESHES)
def test_vtk_reads_what_was_meant(tmp_path, name, block_size, compressor):
    mesh = MESHES[name]()
    data = point_data(mesh)
    write_mesh(mesh, tmp_path / "m.vtu", point_data=data)
    _vtk_matches(tmp_path / "m.vtu", expected_arrays(mesh, data))


# -- failures ------------------------------------------------------------------------------

@pytest.mark.parametrize("failure", [MemoryError, KeyboardInterrupt])
def test_a_failure_while_compressing_leaves_the_old_file(tmp_path, monkeypatch, failure):
    """A failure in any thread (the fifth block goes to whichever is free) reaches the
    caller; the old file stays, and no temporary is left."""
    (tmp_path / "m.vtu").write_text("the previous mesh")
    real = vtu._deflate
    calls = []

    def failing(task):
        calls.append(1)
        if len(calls) == 5:
            raise failure()
        return real(task)

    monkeypatch.setattr(vtu, "_deflate", failing)
    with pytest.raises(failure):
        write_mesh(_refined(), tmp_path / "m.vtu")
    assert (tmp_path / "m.vtu").read_text() == "the previous mesh"
    assert os.listdir(tmp_path) == ["m.vtu"]


def test_a_full_disk_leaves_nothing(tmp_path, monkeypatch):
    """The disk fills up half-way through the appended data."""

    class FullDisk:
        def __init__(self, path, mode):
            self.handle = open(path, mode)
            self.written = 0

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, data):
            if self.written > 20000:
                raise OSError(28, "No space left on device")
            self.written += len(data)
            return self.handle.write(data)

        def writelines(self, lines):
            for line in lines:
                self.write(line)

    monkeypatch.setattr(vtu, "open", FullDisk, raising=False)
    with pytest.raises(OSError, match="No space left"):
        write_mesh(_refined(), tmp_path / "m.vtu")
    assert not os.listdir(tmp_path)


# -- the fast reader -----------------------------------------------------------------------

def _read_both(path) -> tuple[tuple, tuple]:
    """(the fast reader's mesh and point data, meshio's path's)."""
    from meshcore.io import meshio_bridge

    return vtu.read_vtu_with_data(path), meshio_bridge.read_vtu_with_data(path)


def _assert_same_read(got: tuple, expected: tuple) -> None:
    (mesh, data), (expected_mesh, expected_data) = got, expected
    for name in ("points", "triangles", "regions", "segments", "segment_markers",
                 "vertex_markers"):
        values, expected_values = getattr(mesh, name), getattr(expected_mesh, name)
        assert values.dtype == expected_values.dtype, name
        np.testing.assert_array_equal(values, expected_values, err_msg=name)
    assert list(data) == list(expected_data)
    for name, values in expected_data.items():
        assert data[name].dtype == values.dtype, name
        np.testing.assert_array_equal(data[name], values, err_msg=name)


def _no_meshio(monkeypatch) -> None:
    """The fast reader must not fall back (to meshio) on this file."""
    from meshcore.io import meshio_bridge

    def refuse(path):
        raise AssertionError("fell back to meshio")

    monkeypatch.setattr(meshio_bridge, "read_vtu_with_data", refuse)


@pytest.mark.parametrize("name", MESHES)
def test_the_fast_reader_reads_what_meshio_reads(tmp_path, name, block_size, compressor,
                                                 monkeypatch):
    mesh = MESHES[name]()
    write_mesh(mesh, tmp_path / "m.vtu", point_data=point_data(mesh))
    expected = _read_both(tmp_path / "m.vtu")[1]
    _no_meshio(monkeypatch)
    if compressor == "zlib":  # and inflate with the standard library's zlib too
        monkeypatch.setattr(vtu, "_decompress", zlib.decompress)
    got = read_mesh_with_data(tmp_path / "m.vtu")
    _assert_same_read(got, expected)
    # Stored arrays (the noise) read like compressed ones, and every array is there.
    assert "noise" in got[1] and "control_volume" in got[1]


@pytest.mark.parametrize("options", [{"binary": True}, {"binary": True, "compression": None},
                                     {"binary": True, "header_type": "UInt64"}],
                         ids=["zlib", "uncompressed", "UInt64 header"])
def test_the_fast_reader_reads_meshio_binary_files(tmp_path, options, monkeypatch):
    """meshio writes inline base64 (zlib or not): the fast reader reads those too."""
    import meshio

    mesh = _refined()
    data = point_data(mesh)
    data["pairs"] = np.column_stack([np.arange(mesh.n_vertices)] * 2)  # two components
    out = meshio.Mesh(np.column_stack([mesh.points, np.zeros(mesh.n_vertices)]),
                      [("triangle", mesh.triangles), ("line", mesh.segments)],
                      cell_data={"region": [mesh.regions, np.zeros(mesh.n_segments, np.int32)],
                                 "marker": [np.zeros(mesh.n_triangles, np.int32),
                                            mesh.segment_markers]},
                      point_data={"vertex_marker": mesh.vertex_markers, **data})
    meshio.write(tmp_path / "m.vtu", out, file_format="vtu", **options)
    expected = _read_both(tmp_path / "m.vtu")[1]
    _no_meshio(monkeypatch)
    _assert_same_read(read_mesh_with_data(tmp_path / "m.vtu"), expected)


def test_other_layouts_fall_back_to_meshio(tmp_path, monkeypatch):
    """ASCII is meshio's to read; the result is as before."""
    from meshcore.io import meshio_bridge

    mesh = _refined()
    data = point_data(mesh)
    _write_as_meshio_did(mesh, str(tmp_path / "ascii.vtu"), data)
    import meshio

    meshio.write(tmp_path / "ascii.vtu", meshio.read(tmp_path / "ascii.vtu"), binary=False)
    assert b'format="ascii"' in (tmp_path / "ascii.vtu").read_bytes()
    expected = meshio_bridge.read_vtu_with_data(tmp_path / "ascii.vtu")
    calls = []
    real = meshio_bridge.read_vtu_with_data
    monkeypatch.setattr(meshio_bridge, "read_vtu_with_data",
                        lambda path: calls.append(path) or real(path))
    _assert_same_read(read_mesh_with_data(tmp_path / "ascii.vtu"), expected)
    assert calls == [str(tmp_path / "ascii.vtu")]
    np.testing.assert_array_equal(expected[0].triangles, mesh.triangles)


def _damaged(tmp_path, how: str):
    mesh = _refined()
    write_mesh(mesh, tmp_path / "m.vtu", point_data=point_data(mesh))
    raw = bytearray((tmp_path / "m.vtu").read_bytes())
    if how == "truncated":
        raw = raw[:len(raw) // 2]
    elif how == "truncated after the data":
        raw = raw[:-len(TAIL) + 1]
    elif how == "a corrupt block":
        middle = len(raw) // 2
        raw[middle:middle + 64] = bytes(64)
    elif how == "a block size":
        # The first array appended is the last listed: its header follows the underscore.
        start = raw.index(b'encoding="raw">\n   _') + len(b'encoding="raw">\n   _')
        raw[start + 12:start + 16] = np.uint32(5).tobytes()
    path = tmp_path / "bad.vtu"
    path.write_bytes(bytes(raw))
    return path


@pytest.mark.parametrize("how", ["truncated", "truncated after the data", "a corrupt block",
                                 "a block size"])
def test_a_damaged_file_is_an_input_error(tmp_path, how):
    from meshcore.errors import InputError

    path = _damaged(tmp_path, how)
    with pytest.raises(InputError) as caught:
        read_mesh_with_data(path)
    assert caught.value.path == str(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: cannot read as VTU: ") and "\n" not in message
