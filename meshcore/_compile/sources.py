"""What compiled machine code was made from: the kernel sources, their digests, and numba's
cache kept in step with them.

Both stores of machine code go stale when a source changes: the ahead-of-time module (its
digest, recorded at build time, is checked against :func:`source_digest` at load time) and
numba's cache, which keys a function on its own file only although its code holds what it
inlined from other files (:func:`freshen_numba_cache`). A leaf module: it imports nothing of
the package.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
from pathlib import Path

# The meshcore package (this subpackage's parent): the root of every path named here.
PACKAGE_DIR = Path(__file__).resolve().parents[1]
COMPILE_DIR = "_compile"
# The modules of this subpackage that shape machine code: the lowering of interpreted calls,
# the records' constructors and the build's compiler settings. The others (which store
# serves a call, the notices) do not, and editing them leaves both stores fresh.
COMPILER_SOURCES = (f"{COMPILE_DIR}/interpreted.py", f"{COMPILE_DIR}/records.py",
                    f"{COMPILE_DIR}/record_types.py", f"{COMPILE_DIR}/stack.py",
                    f"{COMPILE_DIR}/aot.py")

# Modules that define no kernel but whose values the kernels compile in as constants (the
# refinement's named state): an edit there changes the machine code as much as a kernel's.
CONSTANT_SOURCES = ("refinement/state.py",)

# Beside numba's cache files: the digest of each kernel source they were compiled from.
CACHE_STAMP = "numba-sources.json"


def numba_identity() -> bytes:
    """Bytes that change with the installed numba (its version file), found without importing
    it; empty when numba is not installed."""
    spec = importlib.util.find_spec("numba")
    if spec is None or not spec.submodule_search_locations:
        return b""
    version_file = Path(list(spec.submodule_search_locations)[0]) / "_version.py"
    try:
        return version_file.read_bytes()
    except OSError:
        return b""


def file_digests(files: list[str], root: Path = PACKAGE_DIR) -> dict[str, str]:
    """SHA-256 of each named package file (paths relative to ``root``), and of numba's
    identity under the key ``"numba"``."""
    digests = {}
    for name in sorted(files):
        try:
            digests[name] = hashlib.sha256((root / name).read_bytes()).hexdigest()
        except OSError:
            digests[name] = "<missing>"
    digests["numba"] = hashlib.sha256(numba_identity()).hexdigest()
    return digests


def source_digest(files: list[str], root: Path = PACKAGE_DIR) -> str:
    """One SHA-256 over :func:`file_digests`: what a store of machine code was made from."""
    text = json.dumps(file_digests(files, root), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def changed_sources(recorded: dict[str, str], root: Path = PACKAGE_DIR) -> list[str]:
    """The names in ``recorded`` (a :func:`file_digests` of earlier) whose digest differs now,
    ``"numba"`` for another numba."""
    now = file_digests([name for name in recorded if name != "numba"], root)
    return sorted(name for name, digest in now.items() if recorded.get(name) != digest)


def kernel_sources(root: Path = PACKAGE_DIR) -> list[str]:
    """The package's modules, subpackages included (paths relative to ``root``), that define
    kernels (a line starting ``@njit``), the constants they compile in (CONSTANT_SOURCES),
    and the compiler's own (COMPILER_SOURCES)."""
    names = []
    for path in sorted(root.rglob("*.py")):
        name = path.relative_to(root).as_posix()
        if name.startswith(f"{COMPILE_DIR}/"):
            if name in COMPILER_SOURCES:
                names.append(name)
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        if name in CONSTANT_SOURCES or "\n@njit" in text:
            names.append(name)
    return names


def kernel_modules(root: Path = PACKAGE_DIR) -> list[str]:
    """The modules of :func:`kernel_sources` that define kernels, by import name."""
    package = root.name
    return [f"{package}.{name[:-3].replace('/', '.')}" for name in kernel_sources(root)
            if name not in COMPILER_SOURCES and name not in CONSTANT_SOURCES]


def cache_elsewhere() -> str | None:
    """Where numba keeps its cache when not beside the package (``NUMBA_CACHE_DIR``), or
    None: a cache there is one :func:`freshen_numba_cache` cannot check."""
    return os.environ.get("NUMBA_CACHE_DIR") or None


def freshen_numba_cache(root: Path = PACKAGE_DIR) -> list[str] | None:
    """Empty numba's cache of the package when a kernel source changed since it was filled;
    returns the sources that changed (all of them when the cache was never stamped), or
    None when it left the cache alone.

    numba keys a cached function on its own file only, but a kernel's machine code holds the
    kernels it inlines or calls from other files (the refinement loop holds kernels.py's flips,
    the stepping call holds the loop): editing one of those would leave stale code in the
    cache, run without a word. So the whole cache goes when any kernel source changes; a
    cache numba keeps elsewhere (``NUMBA_CACHE_DIR``, or a read-only package) is left alone.
    """
    cache = root / "__pycache__"
    if cache_elsewhere():
        return None
    try:
        # Stamped before numba fills it, so that the next process does not empty it again.
        cache.mkdir(exist_ok=True)
    except OSError:
        return None
    sources = kernel_sources(root)
    digests = file_digests(sources, root)
    stamp = cache / CACHE_STAMP
    try:
        recorded = json.loads(stamp.read_text())
    except (OSError, ValueError):
        recorded = {}
    if recorded == digests:
        return None
    changed = sorted(name for name in set(digests) | set(recorded)
                     if recorded.get(name) != digests.get(name))
    try:
        # Subpackages keep their kernels' cache files in their own __pycache__.
        directories = {cache} | {(root / name).parent / "__pycache__" for name in sources}
        for directory in sorted(directories):
            for path in [*directory.glob("*.nbi"), *directory.glob("*.nbc")]:
                path.unlink(missing_ok=True)
        temporary = cache / f"{CACHE_STAMP}.{os.getpid()}"
        temporary.write_text(json.dumps(digests, sort_keys=True, indent=0) + "\n")
        os.replace(temporary, stamp)
    except OSError:
        return None
    return changed
