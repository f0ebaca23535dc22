"""The file formats, one entry each: what reads and writes them, and what they are called.

Every place that needs to know the formats asks this table: the dispatch of
:func:`meshcore.io.read_geometry` and the others, the command line's help, the app's file
dialogs. A format is one module of this package (meshio's layout); its entry here names
the module and adapts its functions to one signature per role, so that adding a format is
adding a module and a line below. Modules are imported when a file of theirs is read or
written, so that the command line never pays for ezdxf or meshio it does not use.

The roles and their signatures:

- ``read_geometry(path, *, check, strict) -> Geometry``
- ``write_geometry(geometry, path)``
- ``read_mesh(path) -> (Mesh, point_data)``
- ``write_mesh(mesh, path, *, geometry, stats, point_data, groups, msh)``, where ``msh``
  holds the Gmsh options (``version``, ``binary``, ``node_data``) and the other writers
  ignore it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

ROLES = ("read_geometry", "write_geometry", "read_mesh", "write_mesh")


def _module(name: str):
    return importlib.import_module(f"{__package__}.{name}")


# -- adapters: each module's functions, to the role's signature --------------------------------


def _read_poly(path, *, check, strict):
    return _module("poly").read_poly(path, check=check, strict=strict)


def _read_node(path, *, check, strict):
    # A .node holds points only: nothing to take strictly or not.
    return _module("poly").read_node(path, check=check)


def _read_json_geometry(path, *, check, strict):
    return _module("project_json").read_geometry_json(path, check=check, strict=strict)


def _read_dxf(path, *, check, strict):
    return _module("dxf").read_dxf(path, check=check, strict=strict)


def _read_svg(path, *, check, strict):
    return _module("svg").read_svg(path, check=check, strict=strict)


def _write_poly(geometry, path):
    _module("poly").write_poly(geometry, path)


def _write_json_geometry(geometry, path):
    _module("project_json").write_project(path, geometry=geometry)


def _read_json_mesh(path):
    return _module("project_json").read_mesh_json_with_data(path)


def _read_ele(path):
    return _module("poly").read_triangle_mesh_with_data(path)


def _read_vtu(path):
    return _module("vtu").read_vtu_with_data(path)


def _read_msh(path):
    return _module("meshio_bridge").read_msh_with_data(path)


def _write_json_mesh(mesh, path, *, geometry, stats, point_data, groups, msh):
    _module("project_json").write_project(path, geometry=geometry, mesh=mesh, stats=stats,
                                          point_data=point_data, groups=groups)


def _write_vtu(mesh, path, *, geometry, stats, point_data, groups, msh):
    _module("vtu").write_vtu(mesh, path, point_data=point_data, groups=groups)


def _write_msh(mesh, path, *, geometry, stats, point_data, groups, msh):
    _module("gmsh").write_gmsh(mesh, path, groups, point_data, **msh)


def _write_ele(mesh, path, *, geometry, stats, point_data, groups, msh):
    _module("poly").write_triangle_mesh(mesh, path, point_data=point_data, groups=groups)


@dataclass(frozen=True)
class Format:
    """One file format: its extension, the name a file dialog shows, the module that
    implements it, what it holds (``geometry`` and ``mesh``: a sentence for the table, or
    ""), and its functions by role (None where it has none)."""

    extension: str
    name: str
    module: str
    geometry: str = ""
    mesh: str = ""
    functions: dict = field(default_factory=dict)

    def can(self, role: str) -> bool:
        return self.functions.get(role) is not None

    def function(self, role: str):
        return self.functions[role]


# Readers are listed in the order the command line and the Open dialog name them.
FORMATS = (
    Format(".poly", "Triangle poly", "poly",
           geometry="read, write (Triangle's .poly)", mesh="(written as part of .ele)",
           functions={"read_geometry": _read_poly, "write_geometry": _write_poly}),
    Format(".node", "Triangle node", "poly",
           geometry="read (points only)", mesh="(written as part of .ele)",
           functions={"read_geometry": _read_node}),
    Format(".json", "Project", "project_json",
           geometry="read, write (the project format)",
           mesh="read, write (the project format's \"mesh\")",
           functions={"read_geometry": _read_json_geometry,
                      "write_geometry": _write_json_geometry,
                      "read_mesh": _read_json_mesh, "write_mesh": _write_json_mesh}),
    Format(".dxf", "DXF drawing", "dxf", geometry="read (a drawing, through ezdxf)",
           functions={"read_geometry": _read_dxf}),
    Format(".svg", "SVG drawing", "svg", geometry="read (a drawing)",
           functions={"read_geometry": _read_svg}),
    Format(".vtu", "VTK XML", "vtu", mesh="read, write (VTK XML, binary)",
           functions={"read_mesh": _read_vtu, "write_mesh": _write_vtu}),
    Format(".msh", "Gmsh 2.2", "gmsh", mesh="read, write (Gmsh 2.2 ASCII; binary, 4.1)",
           functions={"read_mesh": _read_msh, "write_mesh": _write_msh}),
    Format(".ele", "Triangle .node/.ele", "poly",
           mesh="read, write (Triangle's .node/.ele/.poly)",
           functions={"read_mesh": _read_ele, "write_mesh": _write_ele}),
)

BY_EXTENSION = {f.extension: f for f in FORMATS}

# The order in which the mesh writers are offered (the export dialog, the help text).
MESH_ORDER = (".vtu", ".msh", ".ele", ".json")
# And the geometry writers (the Save dialog: the project format first).
GEOMETRY_WRITE_ORDER = (".json", ".poly")


def extensions(role: str) -> tuple[str, ...]:
    """The extensions of the formats that have ``role``, in their offered order."""
    if role not in ROLES:
        raise ValueError(f"unknown role {role!r}; the roles are {', '.join(ROLES)}")
    order = {"read_geometry": [f.extension for f in FORMATS],
             "write_geometry": GEOMETRY_WRITE_ORDER}.get(role, MESH_ORDER)
    return tuple(e for e in order if BY_EXTENSION[e].can(role))


def names_sentence(role: str) -> str:
    """The extensions of ``role`` as a sentence: ".poly, .node, .json, .dxf or .svg"."""
    found = extensions(role)
    return ", ".join(found[:-1]) + (" or " if len(found) > 1 else "") + found[-1]


def table() -> str:
    """The reStructuredText table of the formats (in :mod:`meshcore.io`'s docstring)."""
    rows = [(f"``{f.extension}``", f.geometry, f.mesh) for f in FORMATS]
    widths = [max(len(r[k]) for r in rows + [("extension", "geometry", "mesh")])
              for k in range(3)]
    rule = "  ".join("=" * w for w in widths)

    def line(cells):
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()

    return "\n".join([rule, line(("extension", "geometry", "mesh")), rule,
                      *(line(r) for r in rows), rule])
