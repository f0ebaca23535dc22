"""The build hook of ``pip install .`` and ``pip wheel .``: the wheel carries compiled kernels.

Without it a fresh installation compiles every numba kernel at its first command (about two
minutes on two cores). So, after setuptools has copied the packages into the build directory,
this hook runs there, in subprocesses of the build's own Python (numba and numpy are
build requirements, pinned like the run-time ones):

1. ``python -m meshcore._compile.warmup``: numba's JIT compiles every kernel path the command
   line and the API take into ``meshcore/__pycache__`` (numba's in-tree cache); then
   ``python -m app.warmup`` the app's drawing kernels (``app/raster.py``, ``app/loops.py``)
   into ``app/__pycache__``, and the kernel calls the app's steps and snapshots make
   (``app/model/mesh_data.py``), none of which imports Qt (the build has none). numba keys a
   cached kernel on the content of its source file, numba's version and the CPU, not on the
   file's path or time, so the installed copy finds it, whatever the working directory: the
   app's first step and any call the ahead-of-time module does not serve load machine code
   instead of compiling it.
2. ``python -m meshcore._compile.aot``: the ahead-of-time module ``meshcore/_aot`` (needs a C
   compiler; without one this step says so and the JIT, with the cache above, serves).

The bundled examples (``resources/examples``, for ``leppmesh gui --example``) are copied into
the package too. The machine code is compiled for the building machine's CPU and this
Python, so the wheel is tagged for this platform and interpreter (``cp311-cp311-linux_x86_64``),
never ``py3-none-any``. On another CPU the kernels miss numba's cache and the AOT module's
code could be wrong for it: set ``LEPPMESH_AOT_CPU=generic`` to build a wheel for other
machines (the cache then misses there, and leppmesh compiles once, saying so).

``LEPPMESH_BUILD_AOT=0`` skips step 2 (a build minutes shorter; each command then loads numba
and its cached kernels, 1.5 to 2.5 s more: benchmarks/bench_startup.py).
``LEPPMESH_BUILD_KERNELS=0`` skips both steps (a quick build: the first command compiles,
saying so). Editable installs (``pip install -e .``,
what ``make`` does) skip them too: ``make`` builds the AOT module and warms the cache in the
source tree itself.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = Path(__file__).resolve().parent
EXAMPLE_SUFFIXES = (".poly", ".json", ".dxf", ".svg")


class BinaryDistribution(Distribution):
    """A distribution with machine code in it: the wheel gets this platform's tag."""

    def has_ext_modules(self):
        return True


class BuildPyWithKernels(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        package = Path(self.build_lib) / "meshcore"
        self._copy_examples(package / "examples_data")
        if os.environ.get("LEPPMESH_BUILD_KERNELS", "1").strip() == "0":
            self.announce("LEPPMESH_BUILD_KERNELS=0: no compiled kernels in this build", 2)
            return
        # The build directory first, then pip's build environment (numba, numpy), which pip
        # hands its build through PYTHONPATH.
        path = [str(Path(self.build_lib).resolve()), os.environ.get("PYTHONPATH", "")]
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, path)),
                           PYTHONDONTWRITEBYTECODE="1")
        # The build's kernels go where the package goes, and are compiled, not interpreted.
        for name in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT", "LEPPMESH_AOT"):
            environment.pop(name, None)
        started = time.perf_counter()
        # Quiet: this runs under pip, which shows a build's output only with -v.
        subprocess.run([sys.executable, "-m", "meshcore._compile.warmup"], env=environment,
                       cwd=self.build_lib, check=True)
        # The app's own kernels (drawing) and the kernel calls its steps make, without Qt,
        # which the build lacks.
        subprocess.run([sys.executable, "-m", "app.warmup"], env=environment,
                       cwd=self.build_lib, check=True)
        warmed = time.perf_counter()
        built = (os.environ.get("LEPPMESH_BUILD_AOT", "1").strip() != "0" and subprocess.run(
            [sys.executable, "-m", "meshcore._compile.aot"], env=environment, cwd=self.build_lib
        ).returncode == 0)
        print(f"leppmesh build: numba cache filled in {warmed - started:.0f} s, AOT module "
              f"{'built' if built else 'not built'} in {time.perf_counter() - warmed:.0f} s",
              file=sys.stderr)

    def _copy_examples(self, target: Path) -> None:
        source = ROOT / "resources" / "examples"
        if not source.is_dir():
            return
        target.mkdir(parents=True, exist_ok=True)
        for path in sorted(source.iterdir()):
            if path.suffix in EXAMPLE_SUFFIXES:
                shutil.copy2(path, target / path.name)


setup(distclass=BinaryDistribution, cmdclass={"build_py": BuildPyWithKernels})
