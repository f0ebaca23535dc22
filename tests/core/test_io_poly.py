"""Triangle's .poly and .node files: every feature of the format, and every malformed input."""

from __future__ import annotations

import os
import textwrap
import tracemalloc

import numpy as np
import pytest
from pywork import python_calls

from meshcore.errors import GeometryError, InputError
from meshcore.io import read_geometry, write_geometry

triangle = pytest.importorskip("triangle")  # the oracle: a test-only dependency
DATA = os.path.join(os.path.dirname(triangle.__file__), "data")


def _write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return str(path)


# -- against Triangle's own examples and its loader ------------------------------------------

def _examples():
    names = sorted(os.listdir(DATA))
    polys = [n for n in names if n.endswith(".poly")]
    nodes = [n for n in names if n.endswith(".node")
             and n[:-5] + ".poly" not in names and ".v." not in n]
    return polys + nodes


@pytest.mark.parametrize("filename", _examples())
def test_reads_every_triangle_example_like_triangles_loader(filename):
    geometry = read_geometry(os.path.join(DATA, filename))
    expected = triangle.get_data(filename.rsplit(".", 1)[0])
    np.testing.assert_array_equal(geometry.vertices, expected["vertices"])
    if "vertex_markers" in expected:
        np.testing.assert_array_equal(geometry.vertex_markers, expected["vertex_markers"][:, 0])
    if "vertex_attributes" in expected:
        np.testing.assert_array_equal(geometry.vertex_attributes, expected["vertex_attributes"])
    if filename.endswith(".node"):
        assert geometry.n_segments == 0
        return
    np.testing.assert_array_equal(geometry.segments, expected.get("segments", np.zeros((0, 2))))
    if "segment_markers" in expected:
        np.testing.assert_array_equal(geometry.segment_markers,
                                      expected["segment_markers"][:, 0])
    np.testing.assert_array_equal(geometry.holes, expected.get("holes", np.zeros((0, 2))))
    if filename == "la.1.poly":
        # Triangle wrote la.poly's area-only regions back with the area in both fields, which
        # the package's token-counting loader misreads. A fractional attribute equal to the
        # area is read as that copy; the last region's area, 3, could be a material id and is
        # read as one.
        regions = triangle.get_data("la")["regions"]
        np.testing.assert_array_equal(geometry.region_points, regions[:, :2])
        np.testing.assert_array_equal(geometry.region_ids, [0, 0, 0, 0, 0, 3])
        np.testing.assert_array_equal(geometry.region_max_areas, regions[:, 3])
    elif "regions" in expected:
        regions = expected["regions"]  # x, y, attribute, maximum area
        np.testing.assert_array_equal(geometry.region_points, regions[:, :2])
        np.testing.assert_array_equal(geometry.region_ids, regions[:, 2])
        np.testing.assert_array_equal(geometry.region_max_areas, regions[:, 3])
    else:
        assert len(geometry.region_points) == 0


def test_the_source_map_names_the_lines_of_box_poly():
    geometry = read_geometry(os.path.join(DATA, "box.poly"))
    lines = open(os.path.join(DATA, "box.poly")).read().split("\n")
    for v, line in enumerate(geometry.source.vertex_lines):
        assert lines[line - 1].split()[0] == str(v + 1)
    assert lines[geometry.source.segment_lines[0] - 1].split("#")[0].split() == ["1", "1", "2",
                                                                                "5"]
    assert lines[geometry.source.hole_lines[0] - 1].split() == ["1", "1.5", "1.5"]


# -- the features of the format ---------------------------------------------------------------

FULL = """
    # a square with an interface, a hole and two materials
    4 2 1 1   # vertices, dimension, attributes, markers

    1  0 0  0.5  7
    2  2 0  0.5  7   # trailing comment
    3  2 1  0.5  8
    4  0 1  0.5  8
    # the segments
    5 1
    1  1 2  3
    2  2 3  3
    3  3 4  4
    4  4 1  4
    5  1 3  9   # an interface
    1
    1  1.9 0.1
    2
    1  0.5 0.8  1  0.25
    2  1.5 0.2  2  -1
"""


def test_reads_every_field_of_a_full_poly_file(tmp_path):
    geometry = read_geometry(_write(tmp_path, "full.poly", FULL))
    np.testing.assert_array_equal(geometry.vertices, [[0, 0], [2, 0], [2, 1], [0, 1]])
    np.testing.assert_array_equal(geometry.vertex_attributes, [[0.5]] * 4)
    np.testing.assert_array_equal(geometry.vertex_markers, [7, 7, 8, 8])
    np.testing.assert_array_equal(geometry.segments, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    np.testing.assert_array_equal(geometry.segment_markers, [3, 3, 4, 4, 9])
    np.testing.assert_array_equal(geometry.holes, [[1.9, 0.1]])
    np.testing.assert_array_equal(geometry.region_points, [[0.5, 0.8], [1.5, 0.2]])
    np.testing.assert_array_equal(geometry.region_ids, [1, 2])
    # A maximum area that is not positive means none.
    np.testing.assert_array_equal(geometry.region_max_areas, [0.25, 0.0])
    assert geometry.name == "full"
    assert geometry.source.vertex_lines == [4, 5, 6, 7]
    assert geometry.source.segment_lines == [10, 11, 12, 13, 14]
    assert geometry.source.hole_lines == [16]
    assert geometry.source.region_lines == [18, 19]


def test_zero_based_numbering_is_decided_by_the_first_vertex(tmp_path):
    geometry = read_geometry(_write(tmp_path, "zero.poly", """
        3 2 0 0
        0 0 0
        1 1 0
        2 0 1
        3 0
        0 0 1
        1 1 2
        2 2 0
        0
    """))
    np.testing.assert_array_equal(geometry.segments, [[0, 1], [1, 2], [2, 0]])


def test_vertices_listed_out_of_order_are_read_by_their_index(tmp_path):
    geometry = read_geometry(_write(tmp_path, "shuffled.poly", """
        3 2 0 1
        2 1 0 20
        3 0 1 30
        1 0 0 10
        1 1
        1 1 2 5
        0
    """))
    np.testing.assert_array_equal(geometry.vertices, [[0, 0], [1, 0], [0, 1]])
    np.testing.assert_array_equal(geometry.vertex_markers, [10, 20, 30])
    assert geometry.source.vertex_lines == [4, 2, 3]


def test_missing_trailing_header_fields_take_triangles_defaults(tmp_path):
    geometry = read_geometry(_write(tmp_path, "short.poly", """
        3
        1 0 0
        2 1 0
        3 0 1
        1
        1 1 2
        0
    """))
    assert geometry.n_vertices == 3 and geometry.n_segments == 1
    np.testing.assert_array_equal(geometry.segment_markers, [1])


def test_a_region_line_with_one_value_gives_the_maximum_area(tmp_path):
    geometry = read_geometry(_write(tmp_path, "area.poly", """
        3 2 0 0
        1 0 0
        2 1 0
        3 0 1
        0 0
        0
        1
        1 0.2 0.2 0.125
    """))
    np.testing.assert_array_equal(geometry.region_ids, [0])
    np.testing.assert_array_equal(geometry.region_max_areas, [0.125])


def test_a_poly_with_no_vertices_reads_them_from_its_node_file(tmp_path):
    _write(tmp_path, "split.node", """
        # the vertices
        3 2 0 1
        0 0 0 1
        1 1 0 2
        2 0 1 3
    """)
    geometry = read_geometry(_write(tmp_path, "split.poly", """
        0 2 0 1
        2 1
        0 0 1 4
        1 1 2 5
        0
    """))
    np.testing.assert_array_equal(geometry.vertices, [[0, 0], [1, 0], [0, 1]])
    np.testing.assert_array_equal(geometry.vertex_markers, [1, 2, 3])
    np.testing.assert_array_equal(geometry.segments, [[0, 1], [1, 2]])
    np.testing.assert_array_equal(geometry.segment_markers, [4, 5])


def test_a_node_file_alone_gives_points_only(tmp_path):
    geometry = read_geometry(_write(tmp_path, "points.node", """
        4 2 0 0
        1 0 0
        2 1 0
        3 1 1
        4 0 1
    """))
    assert geometry.n_vertices == 4 and geometry.n_segments == 0


def test_windows_line_endings_and_tabs_are_read(tmp_path):
    path = tmp_path / "crlf.poly"
    path.write_bytes(b"3\t2 0 0\r\n1 0 0\r\n2 1 0\r\n3 0 1\r\n0\r\n0\r\n")
    assert read_geometry(str(path)).n_vertices == 3


def test_written_poly_reads_back_identically(tmp_path):
    geometry = read_geometry(_write(tmp_path, "full.poly", FULL))
    geometry.vertices[1, 0] = 0.1 + 0.2  # a float whose shortest repr has 17 digits
    out = str(tmp_path / "again.poly")
    write_geometry(geometry, out)
    again = read_geometry(out)
    for field in ("vertices", "vertex_attributes", "vertex_markers", "segments",
                  "segment_markers", "holes", "region_points", "region_ids",
                  "region_max_areas"):
        np.testing.assert_array_equal(getattr(again, field), getattr(geometry, field), field)
    # And Triangle's own loader agrees with what we wrote.
    theirs = triangle.load(str(tmp_path), "again")
    np.testing.assert_array_equal(theirs["vertices"], geometry.vertices)
    np.testing.assert_array_equal(theirs["segments"], geometry.segments)


# -- malformed input: InputError naming the file and the line -----------------------------------

BAD = [
    # (what, file text, line, words the message must contain)
    ("empty file", "", 1, "empty"),
    ("comments only", "# nothing\n\n  # at all\n", 1, "empty"),
    ("truncated vertices", "4 2 0 0\n1 0 0\n2 1 0\n", 1, "promises 4 vertices but only 2"),
    ("no segment section", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n", 4, "end of file"),
    ("truncated segments", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n", 5,
     "promises 3 segments but only 1"),
    ("no hole section", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 2\n", 6, "hole count"),
    ("garbage token", "3 2 0 0\n1 0 0\n2 1 zero\n3 0 1\n0 0\n0\n", 3, "'zero'"),
    ("garbage header", "three 2 0 0\n", 1, "'three'"),
    ("binary junk", "\x89PNG\r\n\x1a\n\x00\x00", 1, "PNG"),
    ("fields do not match the header", "3 2 0 1\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n", 2,
     "expected 4"),
    ("more vertex lines than counted", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 1 1\n0 0\n0\n", 5,
     "segment count line has 3 fields"),
    ("segment to a vertex that does not exist",
     "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 99\n0\n", 6, "vertex 99"),
    ("segment to vertex 0 in 1-based file", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 0 1\n0\n", 6,
     "vertex 0"),
    ("NaN coordinate", "3 2 0 0\n1 0 0\n2 nan 0\n3 0 1\n0 0\n0\n", 3, "non-finite"),
    ("infinite coordinate", "3 2 0 0\n1 0 0\n2 1 0\n3 0 -inf\n0 0\n0\n", 4, "non-finite"),
    ("infinite hole", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n1\n1 inf 0\n", 7, "non-finite"),
    ("duplicate vertex index", "3 2 0 0\n1 0 0\n2 1 0\n2 0 1\n0 0\n0\n", 4,
     "duplicate vertex index 2"),
    ("vertex index out of range", "3 2 0 0\n1 0 0\n2 1 0\n7 0 1\n0 0\n0\n", 4, "out of range"),
    ("fractional vertex index", "3 2 0 0\n1 0 0\n2.5 1 0\n3 0 1\n0 0\n0\n", 3, "integer"),
    ("absurd vertex count", "1000000000000 2 0 0\n1 0 0\n2 1 0\n", 1,
     "promises 1000000000000 vertices"),
    ("absurd segment count", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n99999999999999 0\n0\n", 5,
     "promises 99999999999999 segments"),
    ("negative count", "-3 2 0 0\n", 1, "negative"),
    ("three dimensions", "3 3 0 0\n1 0 0 0\n", 1, "dimension 3"),
    ("two marker columns", "3 2 0 2\n", 1, "0 or 1"),
    ("fractional vertex marker", "3 2 0 1\n1 0 0 1\n2 1 0 2.5\n3 0 1 1\n0 0\n0\n", 3,
     "boundary marker must be an integer"),
    ("too few points", "2 2 0 0\n1 0 0\n2 1 0\n0 0\n0\n", 1, "non-collinear"),
    ("collinear points", "3 2 0 0\n1 0 0\n2 1 1\n3 2 2\n0 0\n0\n", 1, "non-collinear"),
    ("fractional region attribute",
     "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n1\n1 0.2 0.2 1.5 0.1\n", 8, "integer"),
    ("region line too short", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n1\n1 0.2 0.2\n", 8,
     "expected 4 to 5"),
    ("data after the last section",
     "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n0\n1 0.5 0.5\n", 8, "unexpected data"),
]


ZERO_LENGTH = [
    # (what, file text, line of the segment, its index, the segments left, their lines)
    ("one vertex twice", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 3 3\n3 3 1\n0\n", 7,
     1, [[0, 1], [2, 0]], [6, 8]),
    ("two vertices at one point", "4 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 1 0\n2 0\n1 2 4\n2 2 3\n0\n",
     7, 0, [[1, 2]], [8]),
]


@pytest.mark.parametrize("what, text, line, index, left, lines", ZERO_LENGTH,
                         ids=[case[0] for case in ZERO_LENGTH])
def test_a_zero_length_segment_is_dropped_and_its_line_named(tmp_path, what, text, line, index,
                                                             left, lines):
    """A segment whose ends are one point bounds nothing: dropped, a repair named by its
    line (the issue: segments that become zero-length vanish); --strict refuses it."""
    from meshcore.errors import RepairWarning

    path = tmp_path / "zero.poly"
    path.write_text(text)
    with pytest.warns(RepairWarning) as caught:
        geometry = read_geometry(str(path))
    (warning,) = [w.message for w in caught if isinstance(w.message, RepairWarning)]
    assert (warning.path, warning.line, warning.kind) == (str(path), line,
                                                          "zero-length-segment")
    assert str(warning).startswith(f"{path}:{line}: segment {index} has zero length")
    assert geometry.segments.tolist() == left
    # The lines of the segments left are still theirs.
    assert [geometry.source.line("segment", i) for i in range(len(left))] == lines
    with pytest.raises(InputError) as refused:
        read_geometry(str(path), strict=True)
    assert refused.value.line == line and "zero length" in str(refused.value)


@pytest.mark.parametrize("what, text, line, words", BAD, ids=[case[0] for case in BAD])
def test_malformed_poly_names_file_and_line(tmp_path, what, text, line, words):
    path = tmp_path / "bad.poly"
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(InputError) as caught:
        read_geometry(str(path))
    error = caught.value
    assert error.path == str(path)
    assert error.line == line, str(error)
    assert words in str(error)
    assert str(error).startswith(f"{path}:{line}: ")
    assert "\n" not in str(error)


def test_geometry_problems_are_geometry_errors(tmp_path):
    path = _write(tmp_path, "flat.poly", "3 2 0 0\n1 0 0\n2 1 1\n3 2 2\n0 0\n0\n")
    with pytest.raises(GeometryError):
        read_geometry(path)
    # The app opens broken files to fix them by hand.
    assert read_geometry(path, check=False).n_vertices == 3


def test_a_poly_without_vertices_or_node_file_says_which_file_is_missing(tmp_path):
    path = _write(tmp_path, "lonely.poly", "0 2 0 0\n0 0\n0\n")
    with pytest.raises(InputError, match=r"lonely\.poly:1: .*lonely\.node"):
        read_geometry(path)


def test_errors_in_the_node_file_name_the_node_file(tmp_path):
    _write(tmp_path, "two.node", "3 2 0 0\n1 0 0\n2 1 x\n3 0 1\n")
    path = _write(tmp_path, "two.poly", "0 2 0 0\n0 0\n0\n")
    with pytest.raises(InputError) as caught:
        read_geometry(path)
    assert caught.value.path.endswith("two.node") and caught.value.line == 3


def test_a_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_geometry(str(tmp_path / "nowhere.poly"))


def test_an_unknown_extension_lists_the_supported_ones(tmp_path):
    with pytest.raises(InputError, match=r"\.poly, \.node, \.json"):
        read_geometry(str(tmp_path / "shape.stl"))


def test_an_absurd_count_is_refused_before_anything_is_allocated(tmp_path):
    path = _write(tmp_path, "huge.poly", "1000000000000 2 0 0\n1 0 0\n2 1 0\n3 0 1\n")
    tracemalloc.start()
    try:
        with pytest.raises(InputError, match="promises"):
            read_geometry(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 1 << 20


def _big_poly(tmp_path, n: int) -> str:
    rng = np.random.default_rng(1)
    points = rng.random((n, 2)).tolist()
    path = tmp_path / "big.poly"
    with open(path, "w") as handle:
        handle.write(f"# {n} random points\n{n} 2 0 1\n")
        handle.write("".join(f"{i + 1} {x!r} {y!r} {i % 3}\n" for i, (x, y) in enumerate(points)))
        handle.write("2 1\n1 1 2 1\n2 2 3 1\n0\n")
    return str(path)


def test_a_large_file_reads_with_little_python_work_per_line(tmp_path):
    # Once a time bound (1.5 s), which a loaded machine broke: the work is counted instead.
    # The reader makes about 2 calls a line (the line's split and its conversion); a reader
    # doing several times the work per line fails here.
    path = _big_poly(tmp_path, 100_000)
    geometry, calls = python_calls(read_geometry, path, check=False)
    assert geometry.n_vertices == 100_000
    assert calls < 6 * 100_000, calls


@pytest.mark.slow
def test_a_million_vertices_read_exactly(tmp_path):
    # Once a time bound (4 s), which a loaded machine broke (5.4 s): see the test above for
    # the work per line; here, a million vertices come back exactly, markers included.
    path = _big_poly(tmp_path, 1_000_000)
    geometry = read_geometry(path, check=False)
    assert geometry.n_vertices == 1_000_000
    points = np.random.default_rng(1).random((1_000_000, 2))
    assert np.array_equal(geometry.vertices, points)
    assert np.array_equal(geometry.vertex_markers, np.arange(1_000_000) % 3)


def test_errors_in_a_large_file_still_name_the_line(tmp_path):
    path = _big_poly(tmp_path, 50_000)
    lines = open(path).read().split("\n")
    lines[30_001] = "30000 0.5 oops 1"
    with open(path, "w") as handle:
        handle.write("\n".join(lines))
    with pytest.raises(InputError) as caught:
        read_geometry(path)
    assert caught.value.line == 30_002 and "'oops'" in str(caught.value)
