"""Every physical group named in every mesh file: regions and segment groups, from the
geometry, the mesh, or the defaults (region_<id>, boundary_<marker>); bad names refused
before anything is written."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import meshcore
from meshcore import cli
from meshcore.errors import GroupNameError, InputError
from meshcore.geometry import Geometry
from meshcore.io import MESH_FORMATS, read_geometry, read_mesh, write_geometry, write_mesh
from meshcore.io.names import physical_groups

MSH_FLAVOURS = [("2.2", False), ("2.2", True), ("4.1", False), ("4.1", True)]


def _stack(region_names=("oxide", "nitride"), marker_names=None) -> Geometry:
    """Two layers in a 2 x 1 rectangle: substrate (2) below, gate (3) above, interface (4)
    between them, sides marker 1."""
    return Geometry(
        vertices=[(0, 0), (2, 0), (2, 0.4), (2, 1), (0, 1), (0, 0.4)],
        segments=[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0), (5, 2)],
        segment_markers=[2, 1, 1, 3, 1, 1, 4],
        marker_names=({2: "substrate", 3: "gate", 4: "interface"} if marker_names is None
                      else marker_names),
        region_points=[(1, 0.2), (1, 0.7)], region_ids=[1, 2],
        region_names=list(region_names))


NAMED = {"regions": {1: "oxide", 2: "nitride"},
         "markers": {1: "boundary_1", 2: "substrate", 3: "gate", 4: "interface"}}


@pytest.fixture(scope="module")
def stack_mesh():
    return meshcore.triangulate(_stack(), min_angle=0)


def test_the_mesh_carries_the_geometrys_names(stack_mesh):
    assert stack_mesh.region_names == {1: "oxide", 2: "nitride"}
    assert stack_mesh.marker_names == {2: "substrate", 3: "gate", 4: "interface"}
    assert stack_mesh.copy().marker_names == stack_mesh.marker_names
    groups = physical_groups(stack_mesh)
    assert groups.region_names() == NAMED["regions"]
    assert groups.marker_names() == NAMED["markers"]


def test_unnamed_groups_get_the_default_names():
    mesh = meshcore.triangulate(_stack(region_names=("", ""), marker_names={}), min_angle=0)
    groups = physical_groups(mesh)
    assert groups.region_names() == {1: "region_1", 2: "region_2"}
    assert groups.marker_names() == {m: f"boundary_{m}" for m in (1, 2, 3, 4)}


@pytest.mark.parametrize("extension", MESH_FORMATS)
def test_every_format_names_every_group_and_reads_the_names_back(tmp_path, stack_mesh,
                                                                  extension):
    path = tmp_path / f"m{extension}"
    write_mesh(stack_mesh, path)
    got = read_mesh(path)
    assert got.region_names == NAMED["regions"]
    assert got.marker_names == NAMED["markers"]


@pytest.mark.parametrize("version, binary", MSH_FLAVOURS)
def test_every_msh_flavour_names_every_group(tmp_path, stack_mesh, version, binary):
    import meshio

    path = tmp_path / "m.msh"
    write_mesh(stack_mesh, path, msh_version=version, msh_binary=binary)
    assert read_mesh(path).marker_names == NAMED["markers"]
    field_data = meshio.read(path).field_data
    assert {name: value.tolist() for name, value in field_data.items()} == {
        "oxide": [1, 2], "nitride": [2, 2], "boundary_1": [1, 1], "substrate": [2, 1],
        "gate": [3, 1], "interface": [4, 1]}


@pytest.mark.parametrize("version, binary", MSH_FLAVOURS)
def test_gmsh_reads_every_name(tmp_path, stack_mesh, version, binary):
    gmsh = pytest.importorskip("gmsh")
    path = tmp_path / "m.msh"
    write_mesh(stack_mesh, path, msh_version=version, msh_binary=binary)
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        names = {(dim, tag): gmsh.model.getPhysicalName(dim, tag)
                 for dim, tag in gmsh.model.getPhysicalGroups()}
        # Each group holds exactly its elements.
        counts = {}
        for dim, tag in names:
            counts[dim, tag] = sum(
                len(tags[0]) for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
                for _, tags, _ in [gmsh.model.mesh.getElements(dim, entity)])
    finally:
        gmsh.finalize()
    assert names == {**{(2, r): n for r, n in NAMED["regions"].items()},
                     **{(1, m): n for m, n in NAMED["markers"].items()}}
    for (dim, tag), count in counts.items():
        ids = stack_mesh.regions if dim == 2 else stack_mesh.segment_markers
        assert count == (ids == tag).sum()


def test_vtk_reads_the_names_as_field_data(tmp_path, stack_mesh):
    xml = pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    write_mesh(stack_mesh, tmp_path / "m.vtu")
    reader = xml.vtkXMLUnstructuredGridReader()
    complaints = []
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda caller, what: complaints.append(what))
    reader.SetFileName(str(tmp_path / "m.vtu"))
    reader.Update()
    assert not complaints
    field_data = reader.GetOutput().GetFieldData()
    got = {field_data.GetArrayName(k): vtk_to_numpy(field_data.GetArray(k)).tolist()
           for k in range(field_data.GetNumberOfArrays())}
    assert got == {"oxide": [1, 2], "nitride": [2, 2], "boundary_1": [1, 1],
                   "substrate": [2, 1], "gate": [3, 1], "interface": [4, 1]}
    # meshio reads them too (the layout is meshio's).
    import meshio

    assert meshio.read(tmp_path / "m.vtu").field_data["gate"].tolist() == [3, 1]


def test_triangle_files_name_the_groups_in_comments(tmp_path, stack_mesh):
    write_mesh(stack_mesh, tmp_path / "m.ele")
    ele = (tmp_path / "m.ele").read_text()
    poly = (tmp_path / "m.poly").read_text()
    assert ele.endswith("# region 1: oxide\n# region 2: nitride\n")
    assert poly.endswith("# segment marker 1: boundary_1\n# segment marker 2: substrate\n"
                         "# segment marker 3: gate\n# segment marker 4: interface\n")
    triangle = pytest.importorskip("triangle")
    loaded = triangle.load(str(tmp_path), "m")  # Triangle's own loader skips the comments
    assert len(loaded["triangles"]) == stack_mesh.n_triangles


def test_json_mesh_names_every_group(tmp_path, stack_mesh):
    write_mesh(stack_mesh, tmp_path / "m.json", geometry=_stack())
    document = json.loads((tmp_path / "m.json").read_text())
    assert document["format_version"] == 2
    assert document["marker_names"] == {"2": "substrate", "3": "gate", "4": "interface"}
    assert document["mesh"]["region_names"] == {"1": "oxide", "2": "nitride"}
    assert document["mesh"]["marker_names"] == {"1": "boundary_1", "2": "substrate",
                                                "3": "gate", "4": "interface"}
    assert read_geometry(tmp_path / "m.json").marker_names == {2: "substrate", 3: "gate",
                                                               4: "interface"}


def test_project_json_keeps_the_marker_names_and_reads_version_1(tmp_path):
    write_geometry(_stack(), tmp_path / "g.json")
    assert read_geometry(tmp_path / "g.json").marker_names == {2: "substrate", 3: "gate",
                                                               4: "interface"}
    old = {"format_version": 1, "vertices": [[0, 0], [1, 0], [0, 1]],
           "segments": [[0, 1], [1, 2], [2, 0]]}
    (tmp_path / "old.json").write_text(json.dumps(old))
    geometry = read_geometry(tmp_path / "old.json")
    assert geometry.n_vertices == 3 and geometry.marker_names == {}


@pytest.mark.parametrize("names, message", [
    ('{"two": "gate"}', "'two' is not a segment marker"),
    ('{"2": 7}', "must be a string"),
    ('["gate"]', "must be an object"),
])
def test_bad_marker_names_in_json_name_the_line(tmp_path, names, message):
    text = ('{"format_version": 2,\n "vertices": [[0, 0], [1, 0], [0, 1]],\n'
            f' "marker_names": {names}\n}}')
    (tmp_path / "g.json").write_text(text)
    with pytest.raises(InputError, match=message) as caught:
        read_geometry(tmp_path / "g.json")
    assert caught.value.line == 3


BAD_NAMES = [
    ("shared across dimensions", ("gate", "nitride"), None,
     "region 1 and segment marker 3 are both named 'gate'"),
    ("shared by two segment groups", None, {2: "contact", 3: "contact"},
     "segment marker 2 and segment marker 3 are both named 'contact'"),
    ("shared with a default name", ("boundary_2", "nitride"), {3: "gate"},
     "region 1 and segment marker 2 are both named 'boundary_2'"),
    ("blank", ("   ", "nitride"), None, "the name of region 1 is empty"),
    ("a quote", ('ox"ide', "nitride"), None, "holds a quote"),
    ("a newline", None, {2: "sub\nstrate"}, "holds a line break"),
    ("a tab", None, {2: "sub\tstrate"}, "control character"),
    ("a space at the end", ("oxide ", "nitride"), None, "starts or ends with a space"),
]


@pytest.mark.parametrize("extension", MESH_FORMATS)
@pytest.mark.parametrize("what, regions, markers, message", BAD_NAMES,
                         ids=[case[0] for case in BAD_NAMES])
def test_bad_names_raise_before_anything_is_written(tmp_path, stack_mesh, extension, what,
                                                    regions, markers, message):
    geometry = _stack(regions or ("oxide", "nitride"), markers)
    path = tmp_path / f"m{extension}"
    with pytest.raises(GroupNameError, match=message) as caught:
        write_mesh(stack_mesh, path, geometry=geometry)
    assert caught.value.path == str(path)
    assert not os.listdir(tmp_path)


def test_two_names_for_one_region_are_refused(tmp_path, stack_mesh):
    geometry = Geometry(vertices=stack_mesh.points, region_points=[(1, 0.1), (1, 0.3)],
                        region_ids=[1, 1], region_names=["oxide", "silica"])
    with pytest.raises(GroupNameError, match="region 1 is named both 'oxide' and 'silica'"):
        write_mesh(stack_mesh, tmp_path / "m.msh", geometry=geometry)


@pytest.mark.parametrize("what, regions, markers, message", BAD_NAMES[:3] + BAD_NAMES[4:6],
                         ids=[case[0] for case in BAD_NAMES[:3] + BAD_NAMES[4:6]])
def test_the_cli_stops_on_a_bad_name_with_one_line_and_exit_2(tmp_path, capsys, what,
                                                              regions, markers, message):
    source = tmp_path / "stack.json"
    write_geometry(_stack(regions or ("oxide", "nitride"), markers), source)
    output = tmp_path / "stack.msh"
    code = cli.main(["mesh", str(source), "-o", str(output), "--min-angle", "0"])
    err = capsys.readouterr().err
    assert code == 2 and message.replace("\n", "\\n") in err and err.count("\n") == 1
    assert "Traceback" not in err and not output.exists()


@pytest.mark.parametrize("flags, head", [
    ([], b"$MeshFormat\n2.2 0 8\n"), (["--msh-binary"], b"$MeshFormat\n2.2 1 8\n"),
    (["--msh-version", "4.1"], b"$MeshFormat\n4.1 0 8\n"),
    (["--msh-version", "4.1", "--msh-binary"], b"$MeshFormat\n4.1 1 8\n"),
])
def test_the_cli_writes_each_msh_flavour(tmp_path, capsys, flags, head):
    source = tmp_path / "stack.json"
    write_geometry(_stack(), source)
    output = tmp_path / "stack.msh"
    assert cli.main(["mesh", str(source), "-o", str(output), "-q", *flags]) == 0
    raw = output.read_bytes()
    assert raw.startswith(head) and b'1 3 "gate"' in raw
    # The control volumes are point data: $NodeData only with --msh-data (DEVSIM refuses
    # the section).
    assert b"$NodeData" not in raw
    assert cli.main(["mesh", str(source), "-o", str(output), "-q", "--msh-data", *flags]) == 0
    assert b'"control_volume"' in output.read_bytes()
    np.testing.assert_array_equal(read_mesh(output).regions.min(), 1)


def test_writing_an_ascii_msh_does_not_import_numba(tmp_path, stack_mesh):
    """The ASCII formatter is exported ahead of time (meshcore._compile.aot), so a command that
    writes a .msh loads no numba (as tests/core/test_aot.py checks for meshing)."""
    import subprocess
    import sys

    from meshcore import _compile

    if _compile.load_aot() is None:
        pytest.skip("meshcore._aot is missing or stale (make builds it)")
    write_mesh(stack_mesh, tmp_path / "m.json")
    script = ("import sys\nfrom meshcore.io import read_mesh, write_mesh\n"
              "write_mesh(read_mesh(sys.argv[1]), sys.argv[2])\n"
              "print('numba' in sys.modules)")
    environment = dict(os.environ, LEPPMESH_AOT_MISSES=str(tmp_path / "misses"))
    environment.pop("NUMBA_DISABLE_JIT", None)
    result = subprocess.run([sys.executable, "-c", script, str(tmp_path / "m.json"),
                             str(tmp_path / "m.msh")], capture_output=True, text=True,
                            env=environment, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip() == "False"
    assert not (tmp_path / "misses").exists(), (tmp_path / "misses").read_text()
    assert read_mesh(tmp_path / "m.msh").n_triangles == stack_mesh.n_triangles


@pytest.mark.nojit
def test_the_ascii_formatter_reads_back_exactly_on_every_path():
    """Also run with NUMBA_DISABLE_JIT=1 (make test does): the kernel as plain Python."""
    from meshcore.io.gmsh import text_rows

    rng = np.random.default_rng(5)
    values = rng.integers(0, 2**64 - 1, 2000, dtype=np.uint64, endpoint=True).view(np.float64)
    values = np.concatenate([values[np.isfinite(values)],
                             [0.0, -0.0, 5e-324, 1.7976931348623157e308, 0.1, -2.5e-7]])
    integers = rng.integers(-10**12, 10**12, len(values))
    tokens = bytes(text_rows([integers, b"2 2", values])).split()
    assert [int(t) for t in tokens[0::4]] == integers.tolist()
    assert np.array([float(t) for t in tokens[3::4]]).tobytes() == values.tobytes()


def test_a_geometry_poly_keeps_the_names_in_comments(tmp_path):
    write_geometry(_stack(), tmp_path / "g.poly")
    text = (tmp_path / "g.poly").read_text()
    assert text.endswith("# region 1: oxide\n# region 2: nitride\n# segment marker 2: substrate\n"
                         "# segment marker 3: gate\n# segment marker 4: interface\n")
    geometry = read_geometry(tmp_path / "g.poly")
    assert geometry.region_names == ["oxide", "nitride"]
    assert geometry.marker_names == {2: "substrate", 3: "gate", 4: "interface"}
    triangle = pytest.importorskip("triangle")
    assert len(triangle.load(str(tmp_path), "g")["segments"]) == 7

