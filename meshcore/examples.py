"""The bundled example geometries (resources/examples): the paper's four test problems and more."""

from __future__ import annotations

import pathlib

from .errors import InputError

# In a source tree, resources/examples; in an installed wheel, the copy its build made
# (setup.py) inside the package.
EXAMPLES_DIR = pathlib.Path(__file__).resolve().parent.parent / "resources" / "examples"
if not EXAMPLES_DIR.is_dir():
    EXAMPLES_DIR = pathlib.Path(__file__).resolve().parent / "examples_data"
_SUFFIXES = (".json", ".poly")


def example_names() -> list[str]:
    if not EXAMPLES_DIR.is_dir():
        return []
    return sorted({p.stem for p in EXAMPLES_DIR.iterdir() if p.suffix in _SUFFIXES})


def example_path(name: str) -> pathlib.Path:
    for suffix in _SUFFIXES:
        path = EXAMPLES_DIR / f"{name}{suffix}"
        if path.is_file():
            return path
    known = ", ".join(example_names()) or "none"
    raise InputError(f"no example named {name!r} (examples: {known})")
