"""Every mesh format, written and read back: region ids, segment and vertex markers survive.

One helper, :func:`roundtrip`, serves every format (meshio's style); each format is also read
by an independent reader (meshio itself, Triangle's loader, the json module) where one exists.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from meshcheck import check_mesh

import meshcore
from meshcore.errors import InputError
from meshcore.geometry import Geometry
from meshcore.io import MESH_FORMATS, read_mesh, read_mesh_with_data, write_mesh
from meshcore.io._atomic import atomic_paths
from meshcore.mesh import Mesh


def _two_squares() -> Mesh:
    """Two unit squares side by side, regions 3 and 4, an interface (marker 9) between them.

    ::

        5 ----- 4 ----- 3
        |  \\ 3  |  \\ 4  |
        | 3  \\  | 4  \\  |
        0 ----- 1 ----- 2
    """
    points = [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]]
    triangles = [[0, 1, 4], [0, 4, 5], [1, 2, 3], [1, 3, 4]]
    segments = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]]
    return Mesh.from_arrays(points, triangles, [3, 3, 4, 4], segments=segments,
                            segment_markers=[1, 1, 2, 7, 7, 8, 9],
                            vertex_markers=[1, 1, 2, 2, 7, 8])


def _triangulated() -> Mesh:
    """A CDT with two materials, an interface, a hole and many markers."""
    geometry = Geometry(
        vertices=[[0, 0], [4, 0], [4, 2], [0, 2], [2, 0], [2, 2],
                  [0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5], [3, 1.3]],
        segments=[[0, 4], [4, 1], [1, 2], [2, 5], [5, 3], [3, 0], [4, 5],
                  [6, 7], [7, 8], [8, 9], [9, 6]],
        segment_markers=[1, 1, 2, 3, 3, 4, 5, 6, 6, 6, 6],
        holes=[[1, 1]],
        region_points=[[0.2, 0.2], [3, 1]],
        region_ids=[11, 12],
        vertex_markers=[1, 1, 2, 3, 5, 5, 6, 6, 6, 6, 0],
    )
    return meshcore.triangulate(geometry, min_angle=0)


MESHES = {"two squares": _two_squares, "triangulated": _triangulated}


def roundtrip(mesh: Mesh, path) -> Mesh:
    """Write ``mesh`` to ``path`` and read it back with our own reader. A .msh keeps the
    vertex markers in a $NodeData view, written only when asked since issue 14 (DEVSIM
    refuses the section)."""
    write_mesh(mesh, path, **({"msh_data": True} if str(path).endswith(".msh") else {}))
    return read_mesh(path)


def _segment_set(points, segments, markers) -> set:
    """Segments as {(sorted end coordinates), marker}: independent of numbering and order."""
    p = np.asarray(points)
    return {(tuple(sorted((tuple(p[a]), tuple(p[b])))), int(m))
            for (a, b), m in zip(np.asarray(segments), np.asarray(markers), strict=True)}


def assert_same(got: Mesh, expected: Mesh) -> None:
    np.testing.assert_array_equal(got.points, expected.points)
    np.testing.assert_array_equal(got.triangles, expected.triangles)
    np.testing.assert_array_equal(got.regions, expected.regions)
    np.testing.assert_array_equal(got.vertex_markers, expected.vertex_markers)
    assert _segment_set(got.points, got.segments, got.segment_markers) == _segment_set(
        expected.points, expected.segments, expected.segment_markers)
    np.testing.assert_array_equal(got.triangle_edge_markers(), expected.triangle_edge_markers())


@pytest.mark.parametrize("extension", MESH_FORMATS)
@pytest.mark.parametrize("name", MESHES)
def test_roundtrip_keeps_regions_and_markers(tmp_path, name, extension):
    mesh = MESHES[name]()
    check_mesh(mesh)
    got = roundtrip(mesh, tmp_path / f"out{extension}")
    check_mesh(got)
    assert_same(got, mesh)
    # Only the output itself (or Triangle's set) is left behind: no temporaries.
    left = sorted(os.listdir(tmp_path))
    assert left == (["out.ele", "out.node", "out.poly"] if extension == ".ele"
                    else [f"out{extension}"])


def test_roundtrip_keeps_coordinates_exactly(tmp_path):
    mesh = _two_squares()
    mesh.points[4] = [1 + 1e-15, 1 / 3]
    for extension in MESH_FORMATS:
        np.testing.assert_array_equal(roundtrip(mesh, tmp_path / f"x{extension}").points,
                                      mesh.points)


# -- each format as other programs read it ------------------------------------------------

def test_vtu_as_meshio_reads_it(tmp_path):
    import meshio

    mesh = _two_squares()
    write_mesh(mesh, tmp_path / "m.vtu")
    data = meshio.read(tmp_path / "m.vtu")
    assert [block.type for block in data.cells] == ["triangle", "line"]
    np.testing.assert_array_equal(data.cell_data["region"][0], mesh.regions)
    np.testing.assert_array_equal(data.cell_data["region"][1], 0)
    np.testing.assert_array_equal(data.cell_data["marker"][0], 0)
    np.testing.assert_array_equal(data.cell_data["marker"][1], mesh.segment_markers)
    np.testing.assert_array_equal(data.point_data["vertex_marker"], mesh.vertex_markers)
    np.testing.assert_array_equal(data.points[:, 2], 0)


# The .msh flavours: (msh_version, msh_binary); the first is the default.
MSH_FLAVOURS = {"2.2 ASCII": ("2.2", False), "2.2 binary": ("2.2", True),
                "4.1 ASCII": ("4.1", False), "4.1 binary": ("4.1", True)}


def _named_two_squares():
    mesh = _two_squares()
    geometry = Geometry(vertices=mesh.points, region_points=[[0.5, 0.5], [1.5, 0.5]],
                        region_ids=[3, 4], region_names=["silicon", "oxide"],
                        marker_names={9: "interface", 2: "drain"})
    return mesh, geometry


NAMED_GROUPS = (b'$PhysicalNames\n7\n2 3 "silicon"\n2 4 "oxide"\n1 1 "boundary_1"\n'
                b'1 2 "drain"\n1 7 "boundary_7"\n1 8 "boundary_8"\n1 9 "interface"\n'
                b"$EndPhysicalNames\n")


def test_msh_is_gmsh_22_ascii_with_every_group_named(tmp_path):
    """The default: Gmsh 2.2 ASCII (changed from binary by issue 14: DEVSIM and FiPy read
    ASCII only), every region and segment group named."""
    import meshio

    mesh, geometry = _named_two_squares()
    write_mesh(mesh, tmp_path / "m.msh", geometry=geometry)
    raw = (tmp_path / "m.msh").read_bytes()
    assert raw.startswith(b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n" + NAMED_GROUPS
                          + b"$Nodes\n6\n1 0 0 0\n2 1 0 0\n")
    # Each element: number, type, 2 tags (physical, elementary), nodes.
    assert b"$Elements\n11\n1 2 2 3 3 1 2 5\n" in raw and b"\n6 1 2 9 9 2 5\n" in raw
    raw.decode("ascii")
    data = meshio.read(tmp_path / "m.msh")
    types = [block.type for block in data.cells]
    assert types == ["triangle", "line"]
    for key in ("gmsh:physical", "gmsh:geometrical"):
        np.testing.assert_array_equal(data.cell_data[key][0], mesh.regions)
        np.testing.assert_array_equal(data.cell_data[key][1], mesh.segment_markers)
    assert data.field_data["silicon"].tolist() == [3, 2]
    assert data.field_data["boundary_7"].tolist() == [7, 1]
    assert data.field_data["interface"].tolist() == [9, 1]


def test_msh_binary_is_gmsh_22_binary_with_physical_tags(tmp_path):
    import meshio

    mesh, geometry = _named_two_squares()
    write_mesh(mesh, tmp_path / "m.msh", geometry=geometry, msh_binary=True)
    raw = (tmp_path / "m.msh").read_bytes()
    assert raw.startswith(b"$MeshFormat\n2.2 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n"
                          + NAMED_GROUPS)
    data = meshio.read(tmp_path / "m.msh")
    assert [block.type for block in data.cells] == ["triangle", "line"]
    for key in ("gmsh:physical", "gmsh:geometrical"):
        np.testing.assert_array_equal(data.cell_data[key][0], mesh.regions)
        np.testing.assert_array_equal(data.cell_data[key][1], mesh.segment_markers)
    assert data.field_data["drain"].tolist() == [2, 1]


@pytest.mark.parametrize("binary", [False, True], ids=["ASCII", "binary"])
def test_msh_41_puts_the_physical_tags_on_entities(tmp_path, binary):
    import meshio

    mesh, geometry = _named_two_squares()
    write_mesh(mesh, tmp_path / "m.msh", geometry=geometry, msh_version="4.1",
               msh_binary=binary)
    raw = (tmp_path / "m.msh").read_bytes()
    assert raw.startswith(f"$MeshFormat\n4.1 {int(binary)} 8\n".encode())
    assert NAMED_GROUPS in raw
    if not binary:
        # No points, 5 curves (one per marker), 2 surfaces (one per region), each carrying
        # its physical tag and a bounding box.
        assert (b"$Entities\n0 5 2 0\n1 0.0 0.0 0.0 2.0 0.0 0.0 1 1 0\n" in raw
                and b"\n1 0.0 0.0 0.0 1.0 1.0 0.0 1 3 0\n2 1.0 0.0 0.0 2.0 1.0 0.0 1 4 0\n"
                in raw)
    data = meshio.read(tmp_path / "m.msh")
    regions = np.concatenate([data.cell_data["gmsh:physical"][k]
                              for k, b in enumerate(data.cells) if b.type == "triangle"])
    markers = np.concatenate([data.cell_data["gmsh:physical"][k]
                              for k, b in enumerate(data.cells) if b.type == "line"])
    assert sorted(regions.tolist()) == sorted(mesh.regions.tolist())
    assert sorted(markers.tolist()) == sorted(mesh.segment_markers.tolist())
    assert data.field_data["oxide"].tolist() == [4, 2]


@pytest.mark.parametrize("flavour", MSH_FLAVOURS)
@pytest.mark.parametrize("name", MESHES)
def test_every_msh_flavour_round_trips(tmp_path, name, flavour):
    version, binary = MSH_FLAVOURS[flavour]
    mesh = MESHES[name]()
    point_data = _point_data(mesh)
    path = tmp_path / "m.msh"
    write_mesh(mesh, path, point_data=point_data, msh_version=version, msh_binary=binary)
    got, data = read_mesh_with_data(path)
    check_mesh(got)
    np.testing.assert_array_equal(got.points, mesh.points)
    np.testing.assert_array_equal(got.vertex_markers, mesh.vertex_markers)
    # 4.1 groups the triangles by region: compare them as sets.
    assert _triangle_set(got) == _triangle_set(mesh)
    assert _segment_set(got.points, got.segments, got.segment_markers) == _segment_set(
        mesh.points, mesh.segments, mesh.segment_markers)
    for key, values in point_data.items():
        np.testing.assert_array_equal(data[key], values)
    assert got.region_names == {r: f"region_{r}" for r in set(mesh.regions.tolist())}
    assert got.marker_names == {m: f"boundary_{m}" for m in set(mesh.segment_markers.tolist())}


def _triangle_set(mesh) -> set:
    return {(tuple(sorted(map(tuple, mesh.points[t].tolist()))), int(r))
            for t, r in zip(mesh.triangles, mesh.regions, strict=True)}


@pytest.mark.parametrize("flavour", MSH_FLAVOURS)
def test_msh_coordinates_read_back_bit_for_bit(tmp_path, flavour):
    """Every double our ASCII writer prints reads back as itself: awkward values (subnormals,
    the largest double, minus zero, values next to powers of two and ten, 17-digit ones)."""
    version, binary = MSH_FLAVOURS[flavour]
    rng = np.random.default_rng(3)
    bits = rng.integers(0, 2**64 - 1, 3000, dtype=np.uint64, endpoint=True)
    awkward = bits.view(np.float64)
    awkward = awkward[np.isfinite(awkward)]
    special = np.array([0.0, -0.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                        0.1, 1 / 3, 1e16, 9.999999999999999e22, 1e23, 1e-5, 9.99999e-6,
                        2.0**-1022, 2.0**52, 2.0**53 + 2, 123456789.125])
    with np.errstate(over="ignore"):  # past the largest double: inf, dropped below
        values = np.concatenate([awkward, special, np.nextafter(special, np.inf),
                                 np.nextafter(special, -np.inf), rng.random(3000)])
    values = values[np.isfinite(values)]
    mesh = _two_squares()
    path = tmp_path / "m.msh"
    point_data = {f"v{k}": values[k::6][:6] for k in range(6)
                  if len(values[k::6]) >= 6}
    write_mesh(mesh, path, point_data=point_data, msh_version=version, msh_binary=binary)
    _, data = read_mesh_with_data(path)
    for key, expected in point_data.items():
        assert data[key].tobytes() == expected.tobytes(), key
    import meshio

    read = meshio.read(path)
    for key, expected in point_data.items():
        assert np.asarray(read.point_data[key]).reshape(-1).tobytes() == expected.tobytes()


def test_ascii_doubles_read_back_bit_for_bit_in_bulk():
    """The formatter itself, on 200,000 doubles of every exponent, as Python reads them."""
    from meshcore.io.gmsh import text_rows

    rng = np.random.default_rng(11)
    values = rng.integers(0, 2**64 - 1, 200_000, dtype=np.uint64, endpoint=True).view(
        np.float64)
    values = values[np.isfinite(values)]
    values = np.concatenate([values, np.nextafter(values, 0), rng.random(50_000),
                             np.round(rng.random(1000), 3), np.arange(-500, 500) * 0.25])
    tokens = bytes(text_rows([values])).split()
    back = np.array([float(token) for token in tokens])
    assert back.tobytes() == values.tobytes()
    # Short where a short decimal is exact: as Python's repr, but integers without ".0".
    assert bytes(text_rows([np.array([0.1, 0.25, 3.0, -2.5e-7, 1e22, 1.5e300])])) == (
        b"0.1\n0.25\n3\n-2.5e-07\n1e+22\n1.5e+300\n")


def test_ele_as_triangles_own_loader_reads_it(tmp_path):
    triangle = pytest.importorskip("triangle")
    mesh = _triangulated()
    write_mesh(mesh, tmp_path / "m.ele")
    data = triangle.load(str(tmp_path), "m")
    np.testing.assert_array_equal(data["vertices"], mesh.points)
    np.testing.assert_array_equal(data["vertex_markers"][:, 0], mesh.vertex_markers)
    np.testing.assert_array_equal(data["triangles"], mesh.triangles)
    np.testing.assert_array_equal(data["triangle_attributes"][:, 0], mesh.regions)
    np.testing.assert_array_equal(data["segments"], mesh.segments)
    np.testing.assert_array_equal(data["segment_markers"][:, 0], mesh.segment_markers)
    assert "holes" not in data


def test_json_mesh_with_its_geometry_and_stats(tmp_path):
    mesh = _two_squares()
    geometry = Geometry(vertices=mesh.points, segments=[[0, 1]], name="squares")
    write_mesh(mesh, tmp_path / "m.json", geometry=geometry, stats={"stages": {"x": 1.5}})
    document = json.loads((tmp_path / "m.json").read_text())
    assert document["name"] == "squares"
    assert document["stats"] == {"stages": {"x": 1.5}}
    assert document["mesh"]["regions"] == [3, 3, 4, 4]
    assert meshcore.io.read_geometry(tmp_path / "m.json").n_segments == 1


# -- errors and atomicity ------------------------------------------------------------------

def test_an_unknown_extension_lists_the_supported_ones(tmp_path):
    with pytest.raises(InputError, match=r"\.vtu, \.msh, \.ele, \.json") as caught:
        write_mesh(_two_squares(), tmp_path / "mesh.stl")
    assert caught.value.path.endswith("mesh.stl")
    assert not os.listdir(tmp_path)


@pytest.mark.parametrize("failure", [RuntimeError, KeyboardInterrupt])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, failure):
    target = tmp_path / "mesh.vtu"
    target.write_text("the previous mesh")
    with pytest.raises(failure):
        with atomic_paths(target) as (temporary,):
            with open(temporary, "w") as handle:
                handle.write("half a mesh")
            raise failure()
    assert target.read_text() == "the previous mesh"
    assert os.listdir(tmp_path) == ["mesh.vtu"]


def test_a_failing_msh_write_leaves_nothing(tmp_path, monkeypatch):
    """Our Gmsh writer, failing half-way through the file (.vtu: see test_io_vtu.py). It
    replaced meshio's (issue 14), whose failure this test faked before."""
    from meshcore.io import gmsh as gmsh_writer

    class Full:
        def __init__(self, path, mode):
            self.handle = open(path, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def writelines(self, pieces):
            self.handle.write(b"$MeshFormat partial")
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(gmsh_writer, "open", Full, raising=False)
    with pytest.raises(OSError):
        write_mesh(_two_squares(), tmp_path / "mesh.msh")
    assert not os.listdir(tmp_path)


def test_triangle_files_are_all_replaced_or_none(tmp_path, monkeypatch):
    for name in ("m.node", "m.ele", "m.poly"):
        (tmp_path / name).write_text("old")
    real_replace = os.replace
    calls = []

    def failing_replace(source, destination):
        calls.append(destination)
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError):
        write_mesh(_two_squares(), tmp_path / "m.ele")
    monkeypatch.setattr(os, "replace", real_replace)
    assert len(calls) == 1
    assert sorted(os.listdir(tmp_path)) == ["m.ele", "m.node", "m.poly"]
    assert all((tmp_path / n).read_text() == "old" for n in ("m.node", "m.ele", "m.poly"))


def test_written_files_get_ordinary_permissions(tmp_path):
    write_mesh(_two_squares(), tmp_path / "m.json")
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(tmp_path / "m.json").st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.parametrize("extension", [".vtu", ".msh"])
def test_corrupt_binary_mesh_files_are_input_errors(tmp_path, extension):
    path = tmp_path / f"junk{extension}"
    path.write_bytes(b"\x00\x01 certainly not a mesh")
    with pytest.raises(InputError) as caught:
        read_mesh(path)
    assert caught.value.path == str(path)


def test_a_broken_ele_file_names_its_line(tmp_path):
    write_mesh(_two_squares(), tmp_path / "m.ele")
    lines = (tmp_path / "m.ele").read_text().split("\n")
    lines[3] = "2 1 5 99 3"
    (tmp_path / "m.ele").write_text("\n".join(lines))
    with pytest.raises(InputError) as caught:
        read_mesh(tmp_path / "m.ele")
    assert caught.value.line == 4 and "vertex 99" in str(caught.value)


# -- point data ----------------------------------------------------------------------------

def _point_data(mesh: Mesh) -> dict:
    """A float array whose values need all 17 digits, and an integer one with negatives."""
    n = mesh.n_vertices
    rng = np.random.default_rng(7)
    return {"control_volume": rng.random(n) / 3, "n_neighbours": np.arange(n) * 3 - 5}


@pytest.mark.parametrize("extension", MESH_FORMATS)
@pytest.mark.parametrize("name", MESHES)
def test_point_data_survive_every_format(tmp_path, name, extension):
    mesh = MESHES[name]()
    point_data = _point_data(mesh)
    path = tmp_path / f"out{extension}"
    write_mesh(mesh, path, point_data=point_data)
    got, data = read_mesh_with_data(path)
    assert_same(got, mesh)
    assert list(data) == list(point_data)
    for key, values in point_data.items():
        np.testing.assert_array_equal(data[key], values)
    # Gmsh's node data are doubles: there integer arrays read back as floats.
    assert data["n_neighbours"].dtype == (np.float64 if extension == ".msh" else np.int64)
    assert data["control_volume"].dtype == np.float64
    assert read_mesh_with_data(tmp_path / f"out{extension}")[0].n_vertices == mesh.n_vertices


@pytest.mark.parametrize("extension", MESH_FORMATS)
def test_no_point_data_reads_back_as_none(tmp_path, extension):
    write_mesh(_two_squares(), tmp_path / f"m{extension}")
    assert read_mesh_with_data(tmp_path / f"m{extension}")[1] == {}


@pytest.mark.parametrize("extension", [".vtu", ".msh"])
def test_point_data_as_meshio_reads_them(tmp_path, extension):
    import meshio

    mesh = _triangulated()
    point_data = _point_data(mesh)
    write_mesh(mesh, tmp_path / f"m{extension}", point_data=point_data)
    data = meshio.read(tmp_path / f"m{extension}")
    for key, values in point_data.items():
        np.testing.assert_array_equal(np.asarray(data.point_data[key]).reshape(-1), values)
    np.testing.assert_array_equal(np.asarray(data.point_data["vertex_marker"]).reshape(-1),
                                  mesh.vertex_markers)


def test_point_data_as_triangles_own_loader_reads_them(tmp_path):
    triangle = pytest.importorskip("triangle")
    mesh = _triangulated()
    point_data = _point_data(mesh)
    write_mesh(mesh, tmp_path / "m.ele", point_data=point_data)
    data = triangle.load(str(tmp_path), "m")
    np.testing.assert_array_equal(data["vertices"], mesh.points)
    np.testing.assert_array_equal(data["vertex_attributes"],
                                  np.column_stack(list(point_data.values())))
    np.testing.assert_array_equal(data["vertex_markers"][:, 0], mesh.vertex_markers)
    np.testing.assert_array_equal(data["triangle_attributes"][:, 0], mesh.regions)
    # The names are in a comment, which Triangle skips.
    assert "# point data: control_volume n_neighbours:int\n" in (tmp_path / "m.node").read_text()


def test_point_data_as_the_json_module_reads_them(tmp_path):
    mesh = _two_squares()
    point_data = _point_data(mesh)
    write_mesh(mesh, tmp_path / "m.json", point_data=point_data)
    block = json.loads((tmp_path / "m.json").read_text())["mesh"]["point_data"]
    assert block == {key: values.tolist() for key, values in point_data.items()}
    assert all(isinstance(v, int) for v in block["n_neighbours"])


def test_a_node_file_without_names_gives_numbered_attributes(tmp_path):
    write_mesh(_two_squares(), tmp_path / "m.ele", point_data={"a": np.arange(6) / 7})
    node = tmp_path / "m.node"
    node.write_text("".join(line for line in node.read_text().splitlines(True)
                            if "point data" not in line))
    _, data = read_mesh_with_data(tmp_path / "m.ele")
    assert list(data) == ["attribute_1"]
    np.testing.assert_array_equal(data["attribute_1"], np.arange(6) / 7)


@pytest.mark.parametrize("comment, message", [
    ("# point data: a b", "names 2 arrays, but the vertices have 1 attributes"),
    ("# point data: a:complex", "must be int or float"),
])
def test_a_wrong_point_data_comment_names_its_line(tmp_path, comment, message):
    write_mesh(_two_squares(), tmp_path / "m.ele", point_data={"a": np.arange(6) / 7})
    node = tmp_path / "m.node"
    lines = node.read_text().split("\n")
    assert lines[1].startswith("# point data:")
    lines[1] = comment
    node.write_text("\n".join(lines))
    with pytest.raises(InputError, match=message) as caught:
        read_mesh_with_data(tmp_path / "m.ele")
    assert caught.value.path == str(node) and caught.value.line == 2


def test_an_integer_array_with_a_fraction_in_the_node_file_names_its_line(tmp_path):
    write_mesh(_two_squares(), tmp_path / "m.ele", point_data={"k": np.arange(6)})
    node = tmp_path / "m.node"
    lines = node.read_text().split("\n")
    lines[5] = lines[5].replace(" 2 ", " 2.5 ", 1)
    node.write_text("\n".join(lines))
    with pytest.raises(InputError, match="must be an integer") as caught:
        read_mesh_with_data(tmp_path / "m.ele")
    assert caught.value.line == 6


@pytest.mark.parametrize("point_data, message", [
    ({"cv": np.ones(5)}, r"shape \(5,\), expected \(6,\)"),
    ({"cv": np.ones((6, 1))}, r"shape \(6, 1\), expected \(6,\)"),
    ({"cv": np.array(["a"] * 6)}, "integers or floats"),
    ({"cv": np.ones(6, bool)}, "integers or floats"),
    ({"cv": np.r_[np.ones(5), np.nan]}, "non-finite value nan at vertex 5"),
    ({"cv": np.r_[np.zeros(5, np.int64), 2**53 + 1]}, "beyond 2"),
    ({"two words": np.ones(6)}, "not allowed"),
    ({"": np.ones(6)}, "not allowed"),
    ({"vertex_marker": np.ones(6)}, "reserved"),
    ([("cv", np.ones(6))], "mapping"),
])
@pytest.mark.parametrize("extension", MESH_FORMATS)
def test_wrong_point_data_write_nothing(tmp_path, extension, point_data, message):
    with pytest.raises(ValueError, match=message):
        write_mesh(_two_squares(), tmp_path / f"m{extension}", point_data=point_data)
    assert not os.listdir(tmp_path)


# -- Gmsh itself ---------------------------------------------------------------------------

@pytest.fixture
def gmsh():
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    yield gmsh
    gmsh.finalize()


def test_gmsh_opens_our_msh_and_sees_the_physical_groups(tmp_path, gmsh):
    mesh = _triangulated()
    geometry = Geometry(vertices=mesh.points, region_points=[[0.2, 0.2], [3, 1]],
                        region_ids=[11, 12], region_names=["silicon", "oxide"])
    point_data = _point_data(mesh)
    write_mesh(mesh, tmp_path / "m.msh", geometry=geometry, point_data=point_data)
    gmsh.open(str(tmp_path / "m.msh"))
    groups = gmsh.model.getPhysicalGroups()
    assert sorted(tag for dim, tag in groups if dim == 2) == sorted(set(mesh.regions.tolist()))
    assert sorted(tag for dim, tag in groups if dim == 1) == sorted(
        set(mesh.segment_markers.tolist()))
    assert gmsh.model.getPhysicalName(2, 11) == "silicon"
    assert gmsh.model.getPhysicalName(2, 12) == "oxide"
    node_tags, coordinates, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(node_tags)
    np.testing.assert_array_equal(coordinates.reshape(-1, 3)[order, :2], mesh.points)
    # Each physical group holds exactly the triangles (lines) of that region (marker).
    for dim, ids, cells in ((2, mesh.regions, mesh.triangles),
                            (1, mesh.segment_markers, mesh.segments)):
        for tag in set(ids.tolist()):
            expected = sorted(tuple(sorted(c)) for c in cells[ids == tag].tolist())
            got = []
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, _, nodes = gmsh.model.mesh.getElements(dim, entity)
                got += [tuple(sorted(c)) for c in (nodes[0].reshape(-1, dim + 1) - 1).tolist()]
            assert sorted(got) == expected
    # The point data are post-processing views, by name, with our values.
    views = {gmsh.option.getString(f"View[{i}].Name"): tag
             for i, tag in enumerate(gmsh.view.getTags())}
    assert set(views) == {"vertex_marker", *point_data}
    for key, values in point_data.items():
        _, tags, data, _, _ = gmsh.view.getModelData(views[key], 0)
        got = np.empty(mesh.n_vertices)
        got[np.asarray(tags) - 1] = np.asarray(data).reshape(-1)
        np.testing.assert_array_equal(got, values)


def test_mesh_from_arrays_rebuilds_the_refiners_twins_and_markers():
    # The refined mesh's own arrays are the oracle: same triangles, so the same half-edges.
    from meshcore import mesh_geometry
    from meshcore.examples import example_path
    from meshcore.io import read_geometry
    from meshcore.mesh import Mesh

    for name in ("circles", "angles", "spiral"):
        mesh = mesh_geometry(read_geometry(example_path(name)), stats=False).mesh
        rebuilt = Mesh.from_arrays(mesh.points, mesh.triangles, mesh.regions, mesh.segments,
                                   mesh.segment_markers, mesh.vertex_markers)
        assert np.array_equal(rebuilt.twins, mesh.twins)
        assert np.array_equal(rebuilt.markers, mesh.markers)
        assert np.array_equal(rebuilt.triangles, mesh.triangles)
        rebuilt.validate()
