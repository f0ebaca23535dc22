"""The format registry (meshcore/io/formats.py): one table that the dispatch, the docs, the
command line and the app's dialogs all read."""

from __future__ import annotations

import inspect
import pathlib

import pytest

import meshcore.io as io
from meshcore.cli import build_parser
from meshcore.errors import InputError
from meshcore.io import formats

IO = pathlib.Path(io.__file__).parent


def test_every_format_names_a_module_of_the_package_that_exists():
    for entry in formats.FORMATS:
        assert (IO / f"{entry.module}.py").exists(), entry
        assert entry.extension.startswith(".") and entry.name
        assert set(entry.functions) <= set(formats.ROLES)
        # Whatever the table says a format holds, it can do.
        assert bool(entry.geometry.startswith("read")) == entry.can("read_geometry")
        assert bool(entry.mesh.startswith("read")) == entry.can("read_mesh")


def test_each_role_has_one_signature():
    expected = {"read_geometry": ["path", "check", "strict"],
                "write_geometry": ["geometry", "path"],
                "read_mesh": ["path"],
                "write_mesh": ["mesh", "path", "geometry", "stats", "point_data", "groups",
                               "msh"]}
    for entry in formats.FORMATS:
        for role, function in entry.functions.items():
            assert list(inspect.signature(function).parameters) == expected[role], (
                entry.extension, role)


def test_the_module_docstring_shows_the_registry_table():
    assert formats.table() in io.__doc__


def test_the_public_tuples_and_the_help_come_from_the_registry():
    assert io.GEOMETRY_READERS == (".poly", ".node", ".json", ".dxf", ".svg")
    assert io.GEOMETRY_WRITERS == (".json", ".poly")
    assert io.MESH_FORMATS == io.MESH_READERS == (".vtu", ".msh", ".ele", ".json")
    parser = build_parser()
    mesh = next(a for a in parser._actions if a.dest == "command").choices["mesh"]
    assert "INPUT (.poly, .node, .json, .dxf or .svg)" in mesh.description
    assert "OUTPUT (.vtu, .msh, .ele or .json;" in mesh.description


def test_an_unknown_role_and_an_unknown_extension_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown role"):
        formats.extensions("read_mind")
    with pytest.raises(InputError, match="supported: .vtu, .msh, .ele, .json"):
        io.read_mesh(tmp_path / "mesh.stl")


def test_a_format_added_to_the_registry_is_dispatched(tmp_path, monkeypatch):
    # A new importer is one module and one entry: read_geometry finds it by its extension.
    from meshcore import Geometry

    seen = []

    def read_xyz(path, *, check, strict):
        seen.append((path, check, strict))
        return Geometry([(0, 0), (1, 0), (0, 1)], [(0, 1), (1, 2), (2, 0)])

    entry = formats.Format(".xyz", "XYZ points", "poly", geometry="read (test)",
                           functions={"read_geometry": read_xyz})
    monkeypatch.setitem(formats.BY_EXTENSION, ".xyz", entry)
    monkeypatch.setattr(io, "GEOMETRY_READERS", io.GEOMETRY_READERS + (".xyz",))
    geometry = io.read_geometry(tmp_path / "p.xyz", strict=True)
    assert len(geometry.vertices) == 3 and seen == [(tmp_path / "p.xyz", True, True)]
