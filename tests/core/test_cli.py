"""The ``leppmesh`` command: exit codes, one-line errors, no partial output, progress."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import types

import pytest

from meshcore import cli
from meshcore.io import read_mesh

SQUARE = "4 2 0 1\n1 0 0 1\n2 1 0 1\n3 1 1 2\n4 0 1 2\n4 1\n1 1 2 1\n2 2 3 1\n3 3 4 2\n4 4 1 2\n0\n"

# Every kind of bad input, each as (what, file name, text, line the error must name).
BAD_INPUTS = [
    ("empty file", "bad.poly", "", 1),
    ("truncated file", "bad.poly", "4 2 0 0\n1 0 0\n2 1 0\n", 1),
    ("truncated after the vertices", "bad.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n", 4),
    ("garbage token", "bad.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 0 @\n0 0\n0\n", 4),
    ("fields do not match the header", "bad.poly", "3 2 0 1\n1 0 0\n2 1 0 1\n3 0 1 1\n0 0\n0\n",
     2),
    ("more lines than the count", "bad.poly", "2 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n", 4),
    ("segment to vertex 99", "bad.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 99\n0\n", 6),
    ("NaN coordinate", "bad.poly", "3 2 0 0\n1 0 0\n2 NaN 0\n3 0 1\n0 0\n0\n", 3),
    ("infinite coordinate", "bad.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 0 inf\n0 0\n0\n", 4),
    ("duplicate vertex index", "bad.poly", "3 2 0 0\n1 0 0\n1 1 0\n3 0 1\n0 0\n0\n", 3),
    ("absurd count", "bad.poly", "1000000000000 2 0 0\n1 0 0\n", 1),
    ("too few points", "bad.poly", "2 2 0 0\n1 0 0\n2 1 0\n0 0\n0\n", 1),
    ("collinear points", "bad.poly", "3 2 0 0\n1 0 0\n2 1 0\n3 2 0\n0 0\n0\n", 1),
    ("fractional material id", "bad.poly",
     "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n0 0\n0\n1\n1 0.1 0.1 2.5 0\n", 8),
    ("garbage in a node file", "bad.node", "3 2 0 0\n1 0 0\n2 x 0\n3 0 1\n", 3),
    ("JSON syntax error", "bad.json", '{"format_version": 1,\n "vertices": [[0, 0],,]}', 2),
    ("JSON from the future", "bad.json", '{"format_version": 99}', 1),
    ("JSON vertex not a pair", "bad.json",
     '{"format_version": 1,\n "vertices": [\n  [0, 0],\n  [1],\n  [0, 1]]}', 4),
    ("JSON segment to vertex 99", "bad.json",
     '{"format_version": 1, "vertices": [[0, 0], [1, 0], [0, 1]],\n "segments": [[0, 99]]}', 2),
]


def _run(capsys, *args):
    code = cli.main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("output", ["out.vtu", "out.ele"])
@pytest.mark.parametrize("what, name, text, line", BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, capsys, what, name, text, line,
                                                       output):
    source = tmp_path / name
    source.write_text(text)
    code, out, err = _run(capsys, "mesh", str(source), "-o", str(tmp_path / output),
                          "--min-angle", "0")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"leppmesh: {source}:{line}: "), err
    assert "Traceback" not in err + out
    assert sorted(os.listdir(tmp_path)) == [name]


def test_a_zero_length_segment_is_dropped_with_a_warning_naming_its_line(tmp_path, capsys):
    """The issue's repair on the .poly path: one warning line naming the file and line, the
    mesh written, exit 0; --strict refuses the file there instead (exit 2, nothing
    written)."""
    source = tmp_path / "square.poly"
    source.write_text("4 2 0 0\n1 0 0\n2 1 0\n3 1 1\n4 0 1\n"
                      "5 0\n1 1 2\n2 2 3\n3 3 3\n4 3 4\n5 4 1\n0\n")
    output = tmp_path / "out.vtu"
    code, out, err = _run(capsys, "mesh", str(source), "-o", str(output))
    assert code == 0, err
    warned = [line for line in err.splitlines() if line.startswith("warning: ")]
    assert warned == [f"warning: {source}:9: segment 2 has zero length (both ends at (1, 1)): "
                      "dropped"]
    mesh = read_mesh(str(output))
    assert mesh.area() == pytest.approx(1.0)
    output.unlink()
    code, out, err = _run(capsys, "mesh", str(source), "-o", str(output), "--strict")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"leppmesh: {source}:9: "), err
    assert "zero length" in err and not output.exists()


@pytest.mark.parametrize("what, name, text, line", BAD_INPUTS[::4],
                         ids=[c[0] for c in BAD_INPUTS[::4]])
def test_bad_input_leaves_an_existing_output_untouched(tmp_path, capsys, what, name, text, line):
    source = tmp_path / name
    source.write_text(text)
    output = tmp_path / "out.json"
    output.write_text("the previous mesh")
    code, _, _ = _run(capsys, "mesh", str(source), "-o", str(output), "--min-angle", "0",
                      "--stats", str(tmp_path / "stats.json"))
    assert code == 2
    assert output.read_text() == "the previous mesh"
    assert sorted(os.listdir(tmp_path)) == sorted([name, "out.json"])


def test_a_missing_input_is_one_line_and_exit_2(tmp_path, capsys):
    code, _, err = _run(capsys, "mesh", str(tmp_path / "none.poly"), "-o",
                        str(tmp_path / "o.vtu"))
    assert code == 2 and err.count("\n") == 1 and "none.poly" in err and "cannot read" in err


def test_an_unknown_output_format_is_refused_before_reading(tmp_path, capsys):
    code, _, err = _run(capsys, "mesh", str(tmp_path / "none.poly"), "-o",
                        str(tmp_path / "o.stl"))
    assert code == 2 and ".vtu, .msh, .ele, .json" in err and err.count("\n") == 1


def test_an_output_directory_that_does_not_exist(tmp_path, capsys):
    (tmp_path / "s.poly").write_text(SQUARE)
    code, _, err = _run(capsys, "mesh", str(tmp_path / "s.poly"), "-o",
                        str(tmp_path / "no" / "o.vtu"), "--min-angle", "0")
    assert code == 2 and "does not exist" in err and err.count("\n") == 1


@pytest.mark.parametrize("argv", [["mesh"], ["mesh", "in.poly"], ["frobnicate"],
                                  ["mesh", "in.poly", "-o", "o.vtu", "--min-angle", "steep"],
                                  ["mesh", "in.poly", "-o", "o.vtu", "--max-points", "-4"]])
def test_bad_usage_exits_2(capsys, argv):
    code, _, err = _run(capsys, *argv)
    assert code == 2 and "usage:" in err and "Traceback" not in err


def test_help_exits_0(capsys):
    code, out, _ = _run(capsys, "mesh", "--help")
    assert code == 0 and "--min-angle" in out


# -- success ---------------------------------------------------------------------------------

@pytest.mark.parametrize("extension", [".vtu", ".msh", ".ele", ".json"])
def test_meshes_a_square_into_each_format(tmp_path, capsys, extension):
    (tmp_path / "s.poly").write_text(SQUARE)
    output = tmp_path / f"s{extension}"
    code, out, err = _run(capsys, "mesh", str(tmp_path / "s.poly"), "-o", str(output),
                          "--min-angle", "0")
    assert code == 0 and "vertices" in out  # the statistics table
    # Nothing on stderr but progress, should compiling the kernels make the run take a second.
    assert all(line.startswith("leppmesh: ") and line.endswith("%") for line in err.splitlines())
    mesh = read_mesh(output)
    assert mesh.n_triangles == 2
    assert sorted(set(mesh.segment_markers.tolist())) == [1, 2]


def test_stats_are_written_and_the_table_printed(tmp_path, capsys):
    (tmp_path / "s.poly").write_text(SQUARE)
    code, out, err = _run(capsys, "mesh", str(tmp_path / "s.poly"), "-o",
                          str(tmp_path / "s.vtu"), "--min-angle", "0", "--stats",
                          str(tmp_path / "stats.json"))
    assert code == 0 and "warning" not in err
    stats = json.loads((tmp_path / "stats.json").read_text())
    assert set(stats) == {"stages", "inserted", "removed", "seconds"}
    row = stats["stages"]["delaunay"]
    assert row["vertices"] == 4 and row["triangles"] == 2 and row["max_angle"] == 90.0
    assert set(stats["stages"]) == {"delaunay", "lepp", "final"}
    assert stats["inserted"] == {}
    assert {"read", "mesh", "write", "delaunay"} <= set(stats["seconds"])
    assert out.split("\n")[0].split() == ["Delaunay", "Lepp-Delaunay", "Final"]
    assert "b-obtuse triangles" in out


def test_quiet_prints_nothing(tmp_path, capsys):
    (tmp_path / "s.poly").write_text(SQUARE)
    code, out, err = _run(capsys, "mesh", str(tmp_path / "s.poly"), "-o",
                          str(tmp_path / "s.vtu"), "--min-angle", "0", "--stats",
                          str(tmp_path / "stats.json"), "--quiet")
    assert (code, out, err) == (0, "", "")


def test_repairs_are_warnings_on_stderr(tmp_path, capsys):
    # Vertex 5 repeats vertex 1.
    (tmp_path / "d.poly").write_text(SQUARE.replace("4 2 0 1", "5 2 0 1").replace(
        "4 0 1 2\n", "4 0 1 2\n5 0 0 1\n"))
    code, _, err = _run(capsys, "mesh", str(tmp_path / "d.poly"), "-o",
                        str(tmp_path / "d.vtu"), "--min-angle", "0")
    assert code == 0
    assert err and all(line.startswith("warning: ") for line in err.splitlines())
    code, _, err = _run(capsys, "mesh", str(tmp_path / "d.poly"), "-o",
                        str(tmp_path / "d.vtu"), "--min-angle", "0", "-q")
    assert code == 0 and err == ""


# -- failures that are not the input's fault ------------------------------------------------

def _square(tmp_path):
    (tmp_path / "s.poly").write_text(SQUARE)
    return ["mesh", str(tmp_path / "s.poly"), "-o", str(tmp_path / "s.vtu"), "--min-angle", "0"]


def test_an_internal_error_exits_1_briefly(tmp_path, capsys, monkeypatch):
    import meshcore.api

    def broken(*args, **kwargs):
        raise RuntimeError("the flux capacitor\nfailed")

    monkeypatch.setattr(meshcore.api, "mesh_geometry", broken)
    code, _, err = _run(capsys, *_square(tmp_path))
    assert code == 1 and err.count("\n") == 1
    assert err.startswith("leppmesh: internal error: RuntimeError: the flux capacitor")
    assert "Traceback" not in err
    code, _, err = _run(capsys, *_square(tmp_path), "--debug")
    assert code == 1 and "Traceback" in err
    assert sorted(os.listdir(tmp_path)) == ["s.poly"]


def test_interrupt_exits_130_without_output(tmp_path, capsys, monkeypatch):
    import meshcore.api

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(meshcore.api, "mesh_geometry", interrupted)
    code, _, _ = _run(capsys, *_square(tmp_path))
    assert code == 130 and sorted(os.listdir(tmp_path)) == ["s.poly"]


def test_the_point_cap_writes_the_mesh_so_far_and_exits_3(tmp_path, capsys):
    # The area limit asks for at least 500 vertices (1 / 0.001 triangles, about half as many
    # vertices), so the check up front lets the run start; it makes about 800.
    (tmp_path / "s.poly").write_text(SQUARE)
    output = tmp_path / "s.vtu"
    code, _, err = _run(capsys, "mesh", str(tmp_path / "s.poly"), "-o", str(output),
                        "--max-area", "0.001", "--max-points", "600", "-q")
    assert code == 3 and err.count("\n") == 1
    assert "point cap of 600" in err and "with work left" in err and str(output) in err
    assert read_mesh(output).n_vertices == 600


def test_a_write_failure_is_one_line_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    from meshcore.io import vtu

    class FullDisk:
        """A file on a disk that fills up after the XML."""

        def __init__(self, path, mode):
            self.handle = open(path, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, data):
            if self.handle.tell():
                raise OSError(28, "No space left on device")
            self.handle.write(data)

    monkeypatch.setattr(vtu, "open", FullDisk, raising=False)
    code, _, err = _run(capsys, *_square(tmp_path))
    assert code == 2 and err.count("\n") == 1
    assert err == (f"leppmesh: {tmp_path / 's.vtu'}: cannot write the mesh: "
                   "No space left on device\n")
    assert sorted(os.listdir(tmp_path)) == ["s.poly"]


# -- the app ------------------------------------------------------------------------------

def test_no_arguments_opens_the_app(monkeypatch):
    calls = []
    fake = types.ModuleType("app.main")

    def run_gui(args):
        calls.append(args)
        return 7 if args.example == "spiral" else 0

    fake.run_gui = run_gui
    monkeypatch.setitem(sys.modules, "app.main", fake)
    assert cli.main([]) == 0
    assert calls[-1].example is None and calls[-1].open is None
    assert cli.main(["gui", "--example", "spiral", "--steps", "5", "--screenshot", "s.png"]) == 7
    assert (calls[-1].steps, calls[-1].screenshot) == (5, "s.png")
    assert cli.main(["gui", "--layers", "cv-all,-mesh", "--view", "0,0,1,1",
                     "--hover", "0.5,0.5"]) == 0
    assert (calls[-1].layers, calls[-1].view, calls[-1].hover) == ("cv-all,-mesh", "0,0,1,1",
                                                                   "0.5,0.5")


def test_without_the_app_gui_says_so_and_exits_0(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "app.main", None)  # makes the import fail
    code, out, _ = _run(capsys, "gui")
    assert code == 0 and out.count("\n") == 1 and "not available" in out


# -- progress ------------------------------------------------------------------------------

class _Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


@pytest.mark.parametrize("tty", [False, True])
def test_progress_waits_a_second_then_reports_a_few_times_a_second(monkeypatch, tty):
    clock = _Clock()
    monkeypatch.setattr(cli.time, "perf_counter", clock)
    stream = io.StringIO()
    stream.isatty = lambda: tty
    progress = cli._Progress(enabled=True, stream=stream)
    for step in range(100):            # 0.5 s of updates every 5 ms: nothing
        clock.now += 0.005
        progress(step / 1000, "inserting")
    assert stream.getvalue() == ""
    for step in range(400):            # 2 s more: about 8 updates
        clock.now += 0.005
        progress(0.1 + step / 1000, "inserting")
    progress.done()
    text = stream.getvalue()
    updates = text.count("\r") if tty else text.count("\n")
    assert 5 <= updates <= 2 * 10
    if tty:
        assert "\n" not in text and text.endswith("\r")
    else:
        assert text.splitlines()[-1].startswith("leppmesh: inserting ")
        assert text.splitlines()[-1].endswith("%")


def test_progress_is_silent_when_quiet(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(cli.time, "perf_counter", clock)
    stream = io.StringIO()
    progress = cli._Progress(enabled=False, stream=stream)
    clock.now += 5
    progress(0.5, "x")
    assert stream.getvalue() == ""


# -- as a program ----------------------------------------------------------------------------

def _python(*args, **kwargs):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=120,
                          cwd=os.path.dirname(os.path.dirname(os.path.dirname(
                              os.path.abspath(__file__)))), **kwargs)


def test_python_m_meshcore_reports_bad_input_in_one_line(tmp_path):
    (tmp_path / "bad.poly").write_text("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 99\n0\n")
    result = _python("-m", "meshcore", "mesh", str(tmp_path / "bad.poly"), "-o",
                     str(tmp_path / "out.vtu"), "--min-angle", "0")
    assert result.returncode == 2
    assert result.stderr == (f"leppmesh: {tmp_path / 'bad.poly'}:6: segment refers to vertex "
                             "99, which does not exist (the vertices are numbered 1 to 3)\n")
    assert not (tmp_path / "out.vtu").exists()


def test_python_m_meshcore_meshes(tmp_path):
    (tmp_path / "s.poly").write_text(SQUARE)
    result = _python("-m", "meshcore", "mesh", str(tmp_path / "s.poly"), "-o",
                     str(tmp_path / "s.msh"), "--min-angle", "0")
    assert (result.returncode, result.stderr) == (0, "")
    assert read_mesh(tmp_path / "s.msh").n_triangles == 2


def test_importing_the_command_line_loads_neither_numba_nor_meshio():
    result = _python("-c", "import sys, meshcore.cli; "
                     "print(sorted(m for m in ('numba', 'meshio') if m in sys.modules))")
    assert result.stdout.strip() == "[]", result.stdout + result.stderr


def test_meshing_to_vtu_never_loads_meshio(tmp_path):
    """meshio takes about 0.1 s to import; the .vtu writer does not need it."""
    (tmp_path / "s.poly").write_text(SQUARE)
    result = _python("-c", "import sys; from meshcore.cli import main; "
                     f"code = main(['mesh', {str(tmp_path / 's.poly')!r}, '-o', "
                     f"{str(tmp_path / 's.vtu')!r}, '--max-area', '0.01']); "
                     "print(code, 'meshio' in sys.modules)")
    assert result.stdout.split()[-2:] == ["0", "False"], result.stdout + result.stderr


def test_a_file_size_limit_hit_mid_write_is_one_line_and_leaves_nothing(tmp_path):
    """A real failed write (the file-size limit, as a full disk): exit 2, one line, and
    neither the output nor a temporary left."""
    (tmp_path / "s.poly").write_text(SQUARE)
    output = tmp_path / "s.vtu"
    script = ("import resource, signal, sys; from meshcore.cli import main; "
              "signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
              "resource.setrlimit(resource.RLIMIT_FSIZE, (30000, 30000)); "
              f"sys.exit(main(['mesh', {str(tmp_path / 's.poly')!r}, '-o', {str(output)!r}, "
              "'--max-area', '0.0002', '-q']))")
    result = _python("-c", script)
    assert result.returncode == 2, result.stderr
    assert result.stderr == f"leppmesh: {output}: cannot write the mesh: File too large\n"
    assert sorted(os.listdir(tmp_path)) == ["s.poly"]

TRIANGLE_POLY_EXAMPLES = ["A", "box", "double_hex", "double_hex2", "double_hex3", "face", "la",
                          "square_circle_hole"]


@pytest.mark.parametrize("name", TRIANGLE_POLY_EXAMPLES)
def test_the_command_line_meshes_every_example_shipped_in_triangle(tmp_path, capsys, name):
    triangle = pytest.importorskip("triangle")
    source = os.path.join(os.path.dirname(triangle.__file__), "data", f"{name}.poly")
    output = tmp_path / f"{name}.vtu"
    code, out, _ = _run(capsys, "mesh", source, "-o", str(output), "--stats",
                        str(tmp_path / "s.json"))
    assert code == 0 and "Lepp-Delaunay" in out
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["stages"]["final"]["boundary_obtuse"] == 0
    assert read_mesh(output).n_triangles == stats["stages"]["final"]["triangles"]
