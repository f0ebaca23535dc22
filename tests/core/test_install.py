"""``pip install .`` as a new user does it: a fresh virtual environment, the project installed
from a copy of this tree (pip's cache and index, as configured), then the first commands.

The build (setup.py) compiles the kernels into the wheel, so the first ``leppmesh mesh`` and
the app's first step load them instead of compiling; where numba does compile (here: an empty
cache forced), the command says so. Several minutes (the build compiles every kernel), hence
slow; ``make test`` runs it. The build's warm-up of the app's kernels runs where Qt is not
installed: that is checked in this tree too, without a build.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTICE = "compiling the numba kernels, once for this installation"
# What a source tree holds that is not source: built, cached or local state.
NOT_SOURCE = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info",
                                    "__pycache__", ".hypothesis", ".pytest_cache", "_aot.*",
                                    ".aot-build-*", "*.nbi", "*.nbc")


def _environment(**extra) -> dict:
    environment = {k: v for k, v in os.environ.items()
                   if not k.startswith(("NUMBA_", "LEPPMESH_", "PYTHON"))}
    environment.pop("VIRTUAL_ENV", None)
    environment.update(QT_QPA_PLATFORM="offscreen", **extra)
    return environment


def _run(command, cwd, timeout=600, **extra):
    result = subprocess.run([str(part) for part in command], cwd=cwd, capture_output=True,
                            text=True, timeout=timeout, env=_environment(**extra))
    assert result.returncode == 0, (command, result.stdout[-3000:], result.stderr[-3000:])
    return result


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the venv's bin directory, a working directory outside the source tree)."""
    base = tmp_path_factory.mktemp("install")
    source = base / "leppmesh"
    shutil.copytree(ROOT, source, ignore=NOT_SOURCE)
    subprocess.run([sys.executable, "-m", "venv", str(base / "venv")], check=True, timeout=300)
    bin_dir = base / "venv" / "bin"
    _run([bin_dir / "python", "-m", "pip", "install", "--quiet", str(source)], base,
         timeout=3600)
    work = base / "work"
    work.mkdir()
    return bin_dir, work


def _site_packages(bin_dir: Path) -> Path:
    result = _run([bin_dir / "python", "-c",
                   "import sysconfig; print(sysconfig.get_paths()['platlib'])"], bin_dir)
    return Path(result.stdout.strip())


def test_the_builds_warm_up_of_the_apps_kernels_needs_no_qt():
    # The build (setup.py) runs `python -m app.warmup` where Qt is not installed (pip's build
    # environment holds only the build requirements): Qt's modules are made unimportable.
    code = ("import runpy, sys\n"
            "sys.modules.update(dict.fromkeys(('PySide6', 'shiboken6', 'pyqtgraph')))\n"
            "runpy.run_module('app.warmup', run_name='__main__')\n"
            "print(sorted(m for m in sys.modules if m.startswith('app.')))\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, timeout=900,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert result.returncode == 0, result.stderr[-3000:]
    loaded = result.stdout.strip().splitlines()[-1]
    assert "'app.raster'" in loaded and "'app.model.mesh_data'" in loaded, loaded


@pytest.mark.slow
def test_the_wheel_is_tagged_for_this_platform_and_carries_the_kernels(installed):
    bin_dir, work = installed
    site = _site_packages(bin_dir)
    (wheel_file,) = site.glob("leppmesh-*.dist-info/WHEEL")
    text = wheel_file.read_text()
    assert "Root-Is-Purelib: false" in text
    tag = next(line.split(": ", 1)[1] for line in text.splitlines() if line.startswith("Tag:"))
    python = f"cp{sys.version_info.major}{sys.version_info.minor}"
    assert tag.startswith(f"{python}-{python}-") and not tag.endswith("-any"), tag
    package = site / "meshcore"
    assert len(list((package / "__pycache__").glob("*.nbc"))) > 20
    # The app's drawing kernels too, beside the installed app (numba's in-tree cache).
    app_cache = site / "app" / "__pycache__"
    for kernel in ("fill_triangles", "draw_edges", "triangle_extremes", "_chain_loops"):
        assert list(app_cache.glob(f"*.{kernel}-*.nbc")), kernel
    assert (package / "examples_data" / "spiral.poly").is_file()
    mode = _run([bin_dir / "python", "-c", "from meshcore import _compile; print(_compile.mode())"],
                work)
    # The AOT module needs a C compiler at build time; without one the JIT (cached) serves.
    assert mode.stdout.strip() == ("aot" if shutil.which("cc") else "jit")


@pytest.mark.slow
def test_the_first_mesh_command_loads_the_compiled_kernels(installed):
    bin_dir, work = installed
    result = _run([bin_dir / "leppmesh", "mesh", ROOT / "resources" / "examples" / "angles.poly",
                   "-o", "angles.vtu", "--stats", "angles.json"], work)
    assert "Final" in result.stdout and (work / "angles.vtu").is_file()
    assert NOTICE not in result.stderr, result.stderr


@pytest.mark.slow
def test_the_apps_first_step_loads_the_compiled_kernels(installed):
    bin_dir, work = installed
    result = _run([bin_dir / "leppmesh", "gui", "--example", "spiral", "--steps", "1",
                   "--screenshot", "first-step.png"], work)
    assert (work / "first-step.png").stat().st_size > 0
    assert NOTICE not in result.stderr, result.stderr


@pytest.mark.slow
def test_a_command_that_must_compile_says_so(installed, tmp_path):
    # An empty numba cache and no AOT module: the kernels this command runs are compiled.
    bin_dir, work = installed
    result = _run([bin_dir / "leppmesh", "mesh", ROOT / "resources" / "examples" / "strip.poly",
                   "-o", "strip.vtu", "--min-angle", "0"], work, timeout=900,
                  NUMBA_CACHE_DIR=str(tmp_path / "cache"), LEPPMESH_AOT="0")
    assert NOTICE in result.stderr, result.stderr
    assert (work / "strip.vtu").is_file()
    quiet = _run([bin_dir / "leppmesh", "mesh", ROOT / "resources" / "examples" / "strip.poly",
                  "-o", "strip2.vtu", "--min-angle", "0", "--quiet"], work, timeout=900,
                 NUMBA_CACHE_DIR=str(tmp_path / "cache2"), LEPPMESH_AOT="0")
    assert quiet.stderr == ""
