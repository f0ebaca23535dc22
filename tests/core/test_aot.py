"""The ahead-of-time kernels (meshcore._compile): the same meshes as numba's JIT, no numba in a
command's process, the JIT whenever the module is stale or cannot serve a call, every export
declared at its kernel, and under ``--debug`` a warning whenever a process runs slower."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from meshcore import _compile
from meshcore._compile import aot, signatures, sources

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "resources" / "examples"
JOB_AREA = 4e-5  # about 34,000 triangles of the benchmark job (benchmarks/bench_pipeline.py)

# Meshes every case with the API and saves its arrays; prints the kernel mode it ran in and
# whether numba was loaded. argv: output directory, then "stale" to fake a stale module.
MESH_CASES = textwrap.dedent("""
    import json, math, sys
    from pathlib import Path
    import numpy as np
    import meshcore._compile
    if sys.argv[2:] == ["stale"]:
        meshcore._compile.sources.source_digest = lambda files, root=None: "edited"
    sys.path.insert(0, str(Path(%(root)r) / "benchmarks"))
    from bench_pipeline import job_geometry
    from meshcore import Geometry, mesh_geometry
    from meshcore.io import read_geometry
    cases = {p.name: read_geometry(p) for p in sorted(Path(%(examples)r).iterdir())
             if p.suffix in (".poly", ".dxf", ".svg")}
    # A 30-60-90 triangle: its angles sit on the threshold, so the exact (interpreted)
    # fallbacks of the angle and obtuseness tests run.
    cases["30-60-90"] = Geometry(vertices=[[0, 0], [math.sqrt(3), 0], [0, 1]],
                                 segments=[[0, 1], [1, 2], [2, 0]])
    out = Path(sys.argv[1])
    for name, geometry in cases.items():
        mesh = mesh_geometry(geometry, min_angle=30, max_area=0.05 if name == "30-60-90"
                             else None).mesh
        np.savez(out / (name + ".npz"), points=mesh.points, triangles=mesh.triangles,
                 markers=mesh.triangle_edge_markers(), regions=mesh.regions)
    mesh = mesh_geometry(job_geometry(), min_angle=30, max_area=%(area)r).mesh
    np.savez(out / "job.npz", points=mesh.points, triangles=mesh.triangles,
             markers=mesh.triangle_edge_markers(), regions=mesh.regions)
    print(json.dumps({"mode": meshcore._compile.mode(), "numba": "numba" in sys.modules}))
""") % {"root": str(ROOT), "examples": str(EXAMPLES), "area": JOB_AREA}


def _python(*args, env=None, **kwargs):
    environment = dict(os.environ, **(env or {}))
    environment.pop("NUMBA_DISABLE_JIT", None)
    return subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          env=environment, timeout=900, **kwargs)


@pytest.fixture(scope="module")
def fresh_aot():
    if _compile.load_aot() is None:
        pytest.skip("meshcore._aot is missing or stale (make builds it; it needs a C "
                    "compiler): the AOT-specific tests need it")


def _mesh_cases(directory: Path, *extra, env=None) -> dict:
    directory.mkdir()
    result = _python("-c", MESH_CASES, str(directory), *extra, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def jit_meshes(tmp_path_factory):
    directory = tmp_path_factory.mktemp("meshes") / "jit"
    run = _mesh_cases(directory, env={"LEPPMESH_AOT": "0"})
    assert run == {"mode": "jit", "numba": True}
    return directory


def _assert_same_meshes(left: Path, right: Path) -> None:
    names = sorted(p.name for p in left.glob("*.npz"))
    assert len(names) >= 8 and names == sorted(p.name for p in right.glob("*.npz"))
    for name in names:
        with np.load(left / name) as a, np.load(right / name) as b:
            for key in ("points", "triangles", "markers", "regions"):
                assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, (name, key)
                # Bit for bit: the bytes, so that -0.0 and 0.0 differ too.
                assert a[key].tobytes() == b[key].tobytes(), (name, key)


def test_aot_and_jit_give_bit_identical_meshes(fresh_aot, jit_meshes, tmp_path):
    run = _mesh_cases(tmp_path / "aot", env={"LEPPMESH_AOT_MISSES": str(tmp_path / "misses")})
    assert run == {"mode": "aot", "numba": False}
    assert not (tmp_path / "misses").exists(), (tmp_path / "misses").read_text()
    _assert_same_meshes(jit_meshes, tmp_path / "aot")


def test_a_stale_module_falls_back_to_the_jit_with_the_same_meshes(fresh_aot, jit_meshes,
                                                                   tmp_path):
    run = _mesh_cases(tmp_path / "stale", "stale")
    assert run == {"mode": "jit", "numba": True}
    _assert_same_meshes(jit_meshes, tmp_path / "stale")


@pytest.mark.parametrize("stop", [[], ["--stop-after", "50"]], ids=["whole", "stopped"])
def test_the_mesh_command_does_not_import_numba(fresh_aot, tmp_path, stop):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from bench_pipeline import job_geometry
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    from meshcore.io import write_geometry

    write_geometry(job_geometry(), tmp_path / "job.poly")
    command = Path(sys.executable).with_name("leppmesh")
    entry = [str(command)] if command.exists() else [sys.executable, "-m", "meshcore"]
    environment = dict(os.environ, PYTHONPROFILEIMPORTTIME="1",
                       LEPPMESH_AOT_MISSES=str(tmp_path / "misses"))
    environment.pop("NUMBA_DISABLE_JIT", None)
    result = subprocess.run(
        [*entry, "mesh", str(tmp_path / "job.poly"), "-o", str(tmp_path / "job.vtu"),
         "--min-angle", "30", "--max-area", str(JOB_AREA), "--stats", str(tmp_path / "s.json"),
         "--edges", str(tmp_path / "edges.csv"), *stop],
        capture_output=True, text=True, env=environment, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    # -X importtime lists every module imported, one per line ("import time: ... | name").
    imported = {line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines()
                if line.startswith("import time:")}
    assert "meshcore.refinement.loop" in imported and "numba" not in imported
    assert not (tmp_path / "misses").exists(), (tmp_path / "misses").read_text()
    assert "Final" in result.stdout and (tmp_path / "job.vtu").is_file()


def test_numba_code_calling_a_kernel_switches_the_process_to_the_jit(fresh_aot, tmp_path):
    # An empty numba cache, so that the switch also compiles: orient2d has an explicit
    # signature (compiled as its dispatcher is made) and angle_below at the threshold calls
    # its interpreted exact test.
    script = textwrap.dedent("""
        import math, sys
        from meshcore import _compile, topology
        from meshcore.predicates import orient2d
        from meshcore.refinement import lepp, loop
        before = (_compile.mode(), type(loop.advance).__name__, "numba" in sys.modules)
        import numba

        @numba.njit
        def area_next_and_angle(e):
            return (orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0), topology.next_edge(e),
                    lepp.angle_below(math.sqrt(3), 0.0, 0.0, 0.0, 0.0, 1.0, 0.75))

        exact = lepp._angle_below_exact(math.sqrt(3), 0.0, 0.0, 0.0, 0.0, 1.0, 0.75)
        print(before, area_next_and_angle(2), exact, _compile.mode(),
              type(loop.advance).__name__,
              type(sys.modules["meshcore.refinement.insertion"].lawson_flips_inline).__name__,
              type(orient2d).__name__)
    """)
    result = _python("-c", script, env={"NUMBA_CACHE_DIR": str(tmp_path)})
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["('aot',", "'Kernel',", "False)", "(1.0,", "0,", "False)",
                                     "False", "jit", "CPUDispatcher", "CPUDispatcher",
                                     "CPUDispatcher"]


def test_require_jit_first_makes_the_kernels_dispatchers(fresh_aot):
    script = textwrap.dedent("""
        from meshcore import _compile
        _compile.require_jit()
        from meshcore.refinement.loop import advance
        print(_compile.mode(), type(advance).__name__)
    """)
    result = _python("-c", script)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["jit", "CPUDispatcher"]


def test_a_call_from_another_thread_during_the_switch_loads_the_declared_signature(fresh_aot):
    # The app switches in its warm-up thread while the GUI thread calls kernels. A call of a
    # kernel with a declared signature (predicates.orient2d, which meshcore.geometry calls
    # from Python) made before that signature is compiled must neither compile the kernel for
    # its argument types (a cache key the build never stored) nor fail (its compilation is
    # disabled once the declared signature is in); and no other thread compiles during the
    # switch. The switch is caught at its first signature compile.
    script = textwrap.dedent("""
        import threading
        from numba.core.compiler_lock import global_compiler_lock
        from meshcore import _compile, predicates
        from meshcore._compile.dispatch import Kernel
        assert _compile.mode() == "aot"
        free, results, callers = [], [], []
        compile_signatures = Kernel._compile_signatures

        def probe():
            got = global_compiler_lock._lock.acquire(blocking=False)
            if got:
                global_compiler_lock._lock.release()
            free.append(got)

        def caught(kernel):
            if not callers:
                thread = threading.Thread(target=probe)
                thread.start()
                thread.join()
                call = threading.Thread(target=lambda: results.append(
                    predicates.orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0)))
                call.start()
                callers.append(call)
            compile_signatures(kernel)

        Kernel._compile_signatures = caught
        _compile.require_jit()
        callers[0].join()
        keys = predicates.orient2d.stats.cache_misses
        print(free, results, sorted(type(key).__name__ for key in keys))
    """)
    result = _python("-c", script)
    assert result.returncode == 0, result.stderr[-3000:]
    # No compile keyed by argument types (a tuple); the declared one may compile (an empty
    # cache) and is keyed by its text.
    assert result.stdout.split()[:2] == ["[False]", "[1.0]"], result.stdout
    assert "tuple" not in result.stdout, result.stdout


def test_a_call_no_export_matches_runs_on_the_jit(fresh_aot):
    script = textwrap.dedent("""
        import sys
        import numpy as np
        from meshcore import _compile
        from meshcore.kernels import grown_to
        from meshcore.predicates import orient2d
        exported = orient2d(0.0, 0.0, 1.0, 0.0, 0.0, 1.0)
        assert _compile.mode() == "aot" and "numba" not in sys.modules
        # grown_to is called from compiled code only: it is not exported.
        longer = grown_to(np.array([-1, 1], np.int32), 3)
        print(exported, longer[:2].tolist(), _compile.mode(), "numba" in sys.modules)
    """)
    result = _python("-c", script, env={"LEPPMESH_AOT_MISSES": os.devnull})
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["1.0", "[-1,", "1]", "jit", "True"]


def test_the_interpreted_fallbacks_run_compiled_ahead_of_time(fresh_aot):
    script = textwrap.dedent("""
        import sys
        from meshcore import _compile
        from meshcore.predicates import _orient2d_rational, orient2d
        # Coordinates spread too wide for the expansions: the rational fallback decides.
        wide = (5e-324, 1e300, -1.0, 2.5, 2.0, 2.0)
        print(orient2d(*wide) == _orient2d_rational(*wide), _compile.mode(),
              "numba" in sys.modules)
        try:
            orient2d(5e-324, float("inf"), 1.0, 1.0, 2.0, 2.0)
        except OverflowError:
            print("raised")
    """)
    result = _python("-c", script)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["True", "aot", "False", "raised"]


def test_numba_disable_jit_keeps_plain_python_kernels():
    script = ("from meshcore import _compile; from meshcore.refinement import lepp, loop; "
              "print(_compile.mode(), type(loop.advance).__name__, "
              "type(lepp.angle_below).__name__)")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            env=dict(os.environ, NUMBA_DISABLE_JIT="1"), timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split() == ["jit", "function", "function"]


def test_the_digest_changes_when_a_kernel_source_does(tmp_path):
    files = ["refinement/lepp.py", "kernels.py", "_compile/dispatch.py"]
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(sources.PACKAGE_DIR / name, tmp_path / name)
    assert sources.source_digest(files, tmp_path) == sources.source_digest(files)
    recorded = sources.file_digests(files)
    with open(tmp_path / "refinement" / "lepp.py", "a") as source:
        source.write("\n# edited\n")
    assert sources.source_digest(files, tmp_path) != sources.source_digest(files)
    assert sources.changed_sources(recorded, tmp_path) == ["refinement/lepp.py"]


def test_a_module_that_fails_to_load_means_the_jit(monkeypatch):
    monkeypatch.setitem(sys.modules, "meshcore._aot", None)  # importing it raises ImportError
    assert _compile.load_aot() is None
    assert "ahead-of-time module" in _compile.aot_status()[1]  # the reason --debug gives


def test_the_argument_checks_follow_numbas_types():
    check, accepts = signatures.parse_argument_type, signatures.accepts
    assert accepts(check("int64"), 3) and accepts(check("int64"), np.int64(3))
    assert not accepts(check("int64"), True)
    assert not accepts(check("int64"), np.int32(3))
    assert not accepts(check("int64"), 2**63)
    assert accepts(check("float64"), 0.5) and not accepts(check("float64"), 1)
    assert accepts(check("boolean"), False) and not accepts(check("boolean"), 0)
    rows = check("int32[:, ::1]")
    a = np.zeros((4, 5), np.int32)
    assert accepts(rows, a)
    assert not accepts(rows, a[:, ::2])                     # not contiguous
    assert not accepts(rows, a.astype(np.int64))             # another dtype
    assert not accepts(rows, a[0])                           # another ndim
    frozen = a.copy()
    frozen.flags.writeable = False
    assert not accepts(rows, frozen)                         # read-only
    assert not accepts(check("boolean[::1]"), np.zeros(3, np.int8))
    assert accepts(check("boolean[::1]"), np.zeros(3, bool))


def test_every_export_names_a_kernel_with_as_many_parameters():
    import importlib
    import inspect

    exports = aot.planned_exports()
    assert len(exports) >= 20
    for (module, name), declared in exports.items():
        kernel = getattr(importlib.import_module(module), name)
        n_parameters = len(inspect.signature(kernel.py_func).parameters)
        for argument_types in declared:
            assert len(argument_types) == n_parameters, (module, name)
            for text in argument_types:
                signatures.parse_argument_type(text)


def test_reading_mesh_files_does_not_import_numba(fresh_aot, tmp_path):
    from meshcore import mesh_geometry
    from meshcore.examples import example_path
    from meshcore.io import read_geometry, write_mesh

    mesh = mesh_geometry(read_geometry(example_path("circles")), stats=False).mesh
    paths = [tmp_path / f"circles{ext}" for ext in (".vtu", ".msh", ".ele", ".json")]
    for path in paths:
        write_mesh(mesh, path)
    script = ("import sys, json\nfrom meshcore.io import read_mesh\n"
              "meshes = [read_mesh(p) for p in sys.argv[1:]]\n"
              "print(json.dumps([m.n_triangles for m in meshes] + ['numba' in sys.modules]))")
    result = _python("-c", script, *map(str, paths),
                     env={"LEPPMESH_AOT_MISSES": str(tmp_path / "misses")})
    assert result.returncode == 0, result.stderr[-3000:]
    assert json.loads(result.stdout) == [mesh.n_triangles] * len(paths) + [False]
    assert not (tmp_path / "misses").exists(), (tmp_path / "misses").read_text()


def test_numba_cache_is_emptied_when_a_kernel_source_changes(tmp_path, monkeypatch):
    # numba keys a cached function on its own file, but its code holds what it inlined from
    # other files: any kernel edit must empty the cache.
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    (tmp_path / "kernels.py").write_text(
        "from ._compile import njit\n\n@njit\ndef f():\n    pass\n")
    (tmp_path / "cli.py").write_text("print('no kernels here')\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()

    def fill():
        for name in ("loop.advance-1.py311.nbi", "loop.advance-1.py311.1.nbc"):
            (cache / name).write_bytes(b"machine code")

    assert sources.kernel_sources(tmp_path) == ["kernels.py"]
    fill()
    assert sources.freshen_numba_cache(tmp_path)  # no stamp yet: unknown sources
    assert not list(cache.glob("*.nb?"))
    fill()
    assert not sources.freshen_numba_cache(tmp_path)
    (tmp_path / "cli.py").write_text("print('still none')\n")
    assert not sources.freshen_numba_cache(tmp_path) and len(list(cache.glob("*.nb?"))) == 2
    (tmp_path / "kernels.py").write_text(
        "from ._compile import njit\n\n@njit\ndef f():\n    return 1\n")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert not sources.freshen_numba_cache(tmp_path)
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert sources.freshen_numba_cache(tmp_path) == ["kernels.py"]
    assert not list(cache.glob("*.nb?"))


def test_numba_cache_is_emptied_when_the_named_state_or_a_subpackage_kernel_changes(
        tmp_path, monkeypatch):
    # The kernels compile the refinement's named state (refinement/state.py, no kernel of its
    # own) in as constants, and a subpackage keeps its cache files in its own __pycache__.
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    (tmp_path / "refinement").mkdir()
    state = tmp_path / "refinement" / "state.py"
    state.write_text("HEAD = 0\n")
    (tmp_path / "refinement" / "loop.py").write_text(
        "from .._compile import njit\n\n@njit\ndef f():\n    pass\n")
    cache = tmp_path / "refinement" / "__pycache__"
    cache.mkdir()
    assert sources.kernel_sources(tmp_path) == ["refinement/loop.py", "refinement/state.py"]
    sources.freshen_numba_cache(tmp_path)
    (cache / "loop.f-1.py311.nbi").write_bytes(b"machine code")
    assert not sources.freshen_numba_cache(tmp_path)
    state.write_text("HEAD = 1\n")
    assert sources.freshen_numba_cache(tmp_path) == ["refinement/state.py"]
    assert not list(cache.glob("*.nb?"))


# Compiles one kernel of its own (cache=True, in the directory given), then prints how many
# functions numba compiled in this process.
COMPILE_ONE = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    from meshcore import _compile
    import tiny_kernel
    print(tiny_kernel.twice(21), _compile.compile_counts()[0])
""")


def test_numba_compiling_says_so_and_a_cache_load_does_not(tmp_path):
    (tmp_path / "tiny_kernel.py").write_text(
        "from meshcore._compile import njit\n\n"
        "@njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    environment = {"LEPPMESH_AOT": "0", "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
                   "LEPPMESH_COMPILE_NOTICE": "1"}
    first = _python("-c", COMPILE_ONE, str(tmp_path), env=environment)
    assert first.returncode == 0, first.stderr[-3000:]
    assert first.stdout.split()[0] == "42" and int(first.stdout.split()[1]) >= 1
    assert first.stderr.startswith("leppmesh: compiling the numba kernels, once for this "
                                   "installation (about "), first.stderr
    again = _python("-c", COMPILE_ONE, str(tmp_path), env=environment)
    assert again.returncode == 0, again.stderr[-3000:]
    assert again.stdout.split() == ["42", "0"] and again.stderr == ""


def _exports_at_the_defs() -> dict:
    """(module, kernel) -> the signatures its decorator's ``export=`` declares, read from each
    kernel module's source: the ``@njit(..., export=...)`` line at the ``def``."""
    import ast
    import importlib

    found = {}
    for name in sources.kernel_modules():
        module = importlib.import_module(name)
        tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
        for node in tree.body:
            if not isinstance(node, ast.FunctionDef):
                continue
            for decorator in node.decorator_list:
                if not (isinstance(decorator, ast.Call)
                        and getattr(decorator.func, "id", None) == "njit"):
                    continue
                for keyword in decorator.keywords:
                    if keyword.arg == "export":
                        expression = compile(ast.Expression(keyword.value), name, "eval")
                        found[(name, node.name)] = signatures.normalized(
                            eval(expression, vars(module)))
    return found


def test_every_export_the_build_compiles_is_declared_at_its_kernel():
    planned = aot.planned_exports()
    assert len(planned) >= 20
    assert planned == _exports_at_the_defs()


def test_the_built_module_holds_exactly_the_declared_exports(fresh_aot):
    import re

    built = {name for name in dir(_compile.load_aot()) if re.fullmatch(r"\w+__\w+__\d+", name)}
    assert built == {signatures.export_name(module, kernel, index)
                     for (module, kernel), declared in aot.planned_exports().items()
                     for index in range(len(declared))}


# Runs the command line in a process whose ahead-of-time module looks built from another
# kernels.py (its recorded digests say so), as after an edit without a rebuild.
STALE_COMMAND = textwrap.dedent("""
    import json, sys
    import meshcore._aot as built
    digests = json.loads(built.source_digests())
    digests["kernels.py"] = "0" * 64
    built.source_digests = lambda: json.dumps(digests)
    built.source_digest = lambda: "built from another kernels.py"
    from meshcore.cli import main
    sys.exit(main(sys.argv[1:]))
""")


def _warnings(stream: str) -> list[str]:
    return [line for line in stream.splitlines() if line.startswith("leppmesh: warning: ")]


def test_debug_says_why_a_command_runs_on_the_jit(fresh_aot, tmp_path):
    command = ["mesh", str(EXAMPLES / "spiral.poly"), "-o", str(tmp_path / "spiral.vtu")]
    stale = _python("-c", STALE_COMMAND, *command, "--debug")
    assert stale.returncode == 0, stale.stderr[-3000:]
    assert _warnings(stale.stderr) == [
        "leppmesh: warning: the kernels run on numba's JIT, not the ahead-of-time module: the "
        "ahead-of-time module is stale (sources changed since it was built: kernels.py)"]
    quiet = _python("-c", STALE_COMMAND, *command)
    assert quiet.returncode == 0 and _warnings(quiet.stderr) == [], quiet.stderr[-3000:]
    fresh = _python("-m", "meshcore", *command, "--debug")
    assert fresh.returncode == 0 and _warnings(fresh.stderr) == [], fresh.stderr[-3000:]


@pytest.mark.parametrize("call, reason", [
    ("orient2d(0, 0, 1, 0, 0, 1)",
     "meshcore.predicates.orient2d(int64, int64, int64, int64, int64, int64) matches no export"),
    ("grown_to(np.array([-1, 1], np.int32), 3)",
     "meshcore.kernels.grown_to(int32[::1], int64) is not exported (compiled code calls it, "
     "Python should not)"),
], ids=["other-types", "not-exported"])
def test_debug_names_the_kernel_whose_call_switched_to_the_jit(fresh_aot, call, reason):
    script = textwrap.dedent(f"""
        import sys
        import numpy as np
        from meshcore import _compile
        from meshcore.kernels import grown_to
        from meshcore.predicates import orient2d
        _compile.set_debug(sys.stdout)
        {call}
        print(_compile.mode())
    """)
    result = _python("-c", script)
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stdout.splitlines()
    assert lines[-1] == "jit"
    assert _warnings(result.stdout)[0] == ("leppmesh: warning: the kernels switch from the "
                                           f"ahead-of-time module to numba's JIT: {reason}")


DEBUG_COMPILE_ONE = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    from meshcore import _compile
    _compile.set_debug(sys.stdout)
    import tiny_kernel
    print(tiny_kernel.twice(21))
""")


def test_debug_says_when_numba_compiles_and_why(tmp_path):
    (tmp_path / "tiny_kernel.py").write_text(
        "from meshcore._compile import njit\n\n"
        "@njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    environment = {"LEPPMESH_AOT": "0", "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    jit_line = ("leppmesh: warning: the kernels run on numba's JIT, not the ahead-of-time "
                "module: LEPPMESH_AOT=0")
    # A cache kept elsewhere is one leppmesh cannot freshen after an edit: said too.
    elsewhere_line = (f"leppmesh: warning: numba's cache is kept in {tmp_path / 'cache'} "
                      "(NUMBA_CACHE_DIR), which leppmesh cannot check against its kernel "
                      "sources: after an edit, kernels inlined from another file may run as "
                      "they were compiled before it")
    first = _python("-c", DEBUG_COMPILE_ONE, str(tmp_path), env=environment)
    assert first.returncode == 0, first.stderr[-3000:]
    assert _warnings(first.stdout) == [
        jit_line, elsewhere_line,
        "leppmesh: warning: numba compiles kernels, starting with tiny_kernel.twice"
        "(int64): not in numba's cache (a first run here, another CPU or numba, or argument "
        "types never compiled before)"]
    again = _python("-c", DEBUG_COMPILE_ONE, str(tmp_path), env=environment)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (_warnings(again.stdout) == [jit_line, elsewhere_line]
            and again.stdout.split()[-1] == "42")


def test_the_compile_warning_says_the_cache_was_emptied_for_edited_sources(tmp_path):
    # What a process that emptied numba's cache (meshcore._compile.sources, on an edited
    # kernel) says when it then compiles.
    (tmp_path / "tiny_kernel.py").write_text(
        "from meshcore._compile import njit\n\n"
        "@njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    script = DEBUG_COMPILE_ONE.replace(
        "_compile.set_debug(sys.stdout)",
        "from meshcore._compile import notice\n"
        "notice.cache_emptied(['kernels.py', 'refinement/lepp.py'])\n"
        "_compile.set_debug(sys.stdout)")
    result = _python("-c", script, str(tmp_path),
                     env={"LEPPMESH_AOT": "0", "NUMBA_CACHE_DIR": str(tmp_path / "cache")})
    assert result.returncode == 0, result.stderr[-3000:]
    assert _warnings(result.stdout)[-1] == (
        "leppmesh: warning: numba compiles kernels, starting with tiny_kernel.twice(int64): "
        "the cache was emptied, kernel sources changed: kernels.py, refinement/lepp.py")
