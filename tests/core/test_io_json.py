"""The project JSON format: round trips, and errors that name the line."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from meshcore.errors import GeometryError, InputError
from meshcore.geometry import Geometry
from meshcore.io import read_geometry, read_mesh, write_geometry
from meshcore.io.project_json import FORMAT_VERSION, line_of


def _write(tmp_path, text: str, name: str = "project.json") -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return str(path)


def _two_materials() -> Geometry:
    return Geometry(
        vertices=[[0, 0], [2, 0], [2, 1], [0, 1], [1, 0], [1, 1], [0.25, 0.25], [0.75, 0.75]],
        segments=[[0, 4], [4, 1], [1, 2], [2, 5], [5, 3], [3, 0], [4, 5], [6, 7]],
        segment_markers=[1, 1, 2, 2, 2, 1, 5, 7],
        holes=[[0.1, 0.9]],
        region_points=[[0.5, 0.5], [1.5, 0.5]],
        region_ids=[3, 4],
        region_max_areas=[0.0, 0.01],
        vertex_markers=[1, 1, 2, 2, 1, 2, 0, 0],
        region_names=["silicon", "oxide"],
        region_colors=["#777777", "#4477aa"],
        name="two materials",
    )


FIELDS = ("vertices", "segments", "segment_markers", "holes", "region_points", "region_ids",
          "region_max_areas", "vertex_markers", "vertex_attributes")


def test_a_geometry_survives_writing_and_reading(tmp_path):
    geometry = _two_materials()
    geometry.vertices[6] = [0.1 + 0.2, 1 / 3]  # floats whose exact value needs 17 digits
    path = str(tmp_path / "saved.json")
    write_geometry(geometry, path)
    again = read_geometry(path)
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(again, field), getattr(geometry, field), field)
    assert again.region_names == geometry.region_names
    assert again.region_colors == geometry.region_colors
    assert again.name == "two materials"
    # Plain JSON, one item per line.
    document = json.loads(open(path).read())
    assert document["format_version"] == FORMAT_VERSION
    assert document["regions"][1] == {"x": 1.5, "y": 0.5, "id": 4, "max_area": 0.01,
                                      "name": "oxide", "color": "#4477aa"}
    assert again.source.line("vertex", 6) == line_of(open(path).read(), ("vertices", 6))
    assert open(path).read().split("\n")[again.source.line("vertex", 6) - 1].strip() == (
        "[0.30000000000000004, 0.3333333333333333],")


def test_vertex_attributes_survive(tmp_path):
    geometry = Geometry(vertices=[[0, 0], [1, 0], [0, 1]], vertex_attributes=[[1, 2], [3, 4],
                                                                                [5, 6]])
    write_geometry(geometry, tmp_path / "a.json")
    np.testing.assert_array_equal(read_geometry(tmp_path / "a.json").vertex_attributes,
                                  [[1, 2], [3, 4], [5, 6]])


def test_a_minimal_file_takes_the_defaults(tmp_path):
    path = _write(tmp_path, """
        {"format_version": 1,
         "vertices": [[0, 0], [1, 0], [0, 1]],
         "segments": [[0, 1], [1, 2], [2, 0]],
         "regions": [{"x": 0.2, "y": 0.2}]}
    """, name="tri.json")
    geometry = read_geometry(path)
    assert geometry.name == "tri"
    np.testing.assert_array_equal(geometry.segment_markers, [1, 1, 1])
    np.testing.assert_array_equal(geometry.vertex_markers, [0, 0, 0])
    np.testing.assert_array_equal(geometry.region_ids, [1])
    np.testing.assert_array_equal(geometry.region_max_areas, [0])
    assert geometry.region_names == [""]


def test_a_mesh_only_file_is_read_as_a_mesh_not_as_a_geometry(tmp_path):
    path = _write(tmp_path, """
        {"format_version": 1,
         "mesh": {"points": [[0, 0], [1, 0], [0, 1]], "triangles": [[0, 1, 2]],
                  "regions": [5], "segments": [[0, 1], [1, 2], [2, 0]],
                  "segment_markers": [1, 2, 3], "vertex_markers": [4, 5, 6]}}
    """)
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.regions, [5])
    np.testing.assert_array_equal(mesh.vertex_markers, [4, 5, 6])
    with pytest.raises(InputError, match="holds a mesh but no geometry"):
        read_geometry(path)


V = '{"format_version": 1,\n "vertices": [\n  [0, 0],\n  [1, 0],\n  [0, 1]\n ],\n'
BAD = [
    # (what, file text, line, words the message must contain)
    ("empty file", "", 1, "empty"),
    ("syntax error", '{"format_version": 1,\n "vertices": [[0, 0],\n [1, 0]\n [0, 1]]}', 4,
     "invalid JSON"),
    ("truncated", '{"format_version": 1,\n "vertices": [[0, 0],\n', 3, "invalid JSON"),
    ("not an object", "[1, 2, 3]", 1, "JSON object"),
    ("no version", '{"vertices": []}', 1, "format_version"),
    ("future version", '{\n"format_version": 3, "vertices": []}', 2, "newer"),
    ("version not a number", '{\n"format_version": "1"}', 2, "must be an integer"),
    ("unknown key", V + ' "segmnets": []}', 7, "unknown key 'segmnets'"),
    ("vertex not a pair", V.replace("[1, 0]", "[1, 0, 2]") + ' "holes": []}', 4,
     "vertex 1 must be a list of 2 numbers"),
    ("vertex as strings", V.replace("[0, 1]", '["0", "1"]') + ' "holes": []}', 5, "vertex 2"),
    ("vertex null", V.replace("[1, 0]", "[1, null]") + ' "holes": []}', 4, "vertex 1"),
    ("NaN coordinate", V.replace("[1, 0]", "[1, NaN]") + ' "holes": []}', 4, "non-finite"),
    ("infinite coordinate", V.replace("[0, 1]", "[Infinity, 1]") + ' "holes": []}', 5,
     "non-finite"),
    ("segment to a vertex that does not exist",
     V + ' "segments": [\n  [0, 1],\n  [1, 99]\n ]}', 9, "vertex 99"),
    ("fractional segment index", V + ' "segments": [\n  [0, 1.5]\n ]}', 8, "integers"),
    ("wrong number of markers", V + ' "segments": [[0, 1]],\n "segment_markers": [1, 2]}', 8,
     "expected 1"),
    ("fractional region id", V + ' "regions": [\n  {"x": 0.1, "y": 0.1, "id": 1.5}\n ]}', 8,
     "must be an integer"),
    ("region without y", V + ' "regions": [\n  {"x": 0.1}\n ]}', 8, 'no "y"'),
    ("unknown region key", V + ' "regions": [\n  {"x": 0.1, "y": 0.2, "colour": "red"}\n ]}', 8,
     "colour"),
    ("collinear vertices", '{"format_version": 1,\n "vertices": [[0, 0], [1, 1], [2, 2]]}', 2,
     "non-collinear"),
]


def test_a_zero_length_segment_is_dropped_and_its_line_named(tmp_path):
    """As from a .poly: a segment whose ends are one point is dropped, a repair naming its
    line; with strict it is refused there."""
    from meshcore.errors import RepairWarning

    path = tmp_path / "zero.json"
    path.write_text(V + ' "segments": [\n  [0, 1],\n  [2, 2],\n  [1, 2]\n ]}')
    with pytest.warns(RepairWarning) as caught:
        geometry = read_geometry(str(path))
    (warning,) = [w.message for w in caught if isinstance(w.message, RepairWarning)]
    assert (warning.line, warning.kind) == (9, "zero-length-segment")
    assert str(warning).startswith(f"{path}:9: segment 1 has zero length")
    assert geometry.segments.tolist() == [[0, 1], [1, 2]]
    assert geometry.source.line("segment", 1) == 10
    with pytest.raises(InputError) as refused:
        read_geometry(str(path), strict=True)
    assert refused.value.line == 9 and "zero length" in str(refused.value)


@pytest.mark.parametrize("what, text, line, words", BAD, ids=[case[0] for case in BAD])
def test_malformed_json_names_file_and_line(tmp_path, what, text, line, words):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        read_geometry(str(path))
    error = caught.value
    assert error.path == str(path)
    assert error.line == line, str(error)
    assert words in str(error), str(error)
    assert "\n" not in str(error)


def test_geometry_errors_from_json_are_geometry_errors(tmp_path):
    path = _write(tmp_path, '{"format_version": 1, "vertices": [[0, 0], [1, 1], [2, 2]]}')
    with pytest.raises(GeometryError):
        read_geometry(path)


def test_a_file_without_a_mesh_block_is_not_a_mesh(tmp_path):
    path = tmp_path / "g.json"
    write_geometry(_two_materials(), path)
    with pytest.raises(InputError, match="no mesh"):
        read_mesh(path)


def test_mesh_block_errors_name_the_line(tmp_path):
    path = _write(tmp_path, """
        {"format_version": 1,
         "mesh": {
          "points": [[0, 0], [1, 0], [0, 1]],
          "triangles": [
           [0, 1, 2],
           [0, 1, 7]
          ]}}
    """)
    with pytest.raises(InputError) as caught:
        read_mesh(path)
    assert caught.value.line == 6 and "point 7" in str(caught.value)


def test_line_of_finds_nested_items():
    text = '{"a": 1,\n "b": {"c": [\n 10,\n {"d": [1,\n 2]}]}}'
    assert line_of(text, ("b", "c", 0)) == 3
    assert line_of(text, ("b", "c", 1, "d", 1)) == 5
    assert line_of(text, ("b", "missing")) is None
    assert line_of(text, ("b", "c", 9)) is None
