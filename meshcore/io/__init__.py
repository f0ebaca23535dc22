"""Reading and writing geometries and meshes; the file's extension picks the format.

=========  =======================================  ============================================
extension  geometry                                 mesh
=========  =======================================  ============================================
``.poly``  read, write (Triangle's .poly)           (written as part of ``.ele``)
``.node``  read (points only)                       (written as part of ``.ele``)
``.json``  read, write (the project format)         read, write (the project format's "mesh")
``.vtu``                                            read, write (VTK XML, through meshio)
``.msh``                                            read, write (Gmsh 2.2 binary, meshio)
``.ele``                                            read, write (Triangle's .node/.ele/.poly)
=========  =======================================  ============================================

Each format lives in its own module: :mod:`.poly`, :mod:`.project_json`,
:mod:`.meshio_bridge`. Every writer is atomic (:mod:`._atomic`): a file is written whole, or
the destination keeps what it held. Every reader raises :class:`~meshcore.errors.InputError`
on bad input, naming the file and, for the text formats, the line.
"""

from __future__ import annotations

import os

from ..errors import InputError
from ..geometry import Geometry

GEOMETRY_READERS = (".poly", ".node", ".json")
GEOMETRY_WRITERS = (".json", ".poly")
MESH_FORMATS = (".vtu", ".msh", ".ele", ".json")

__all__ = [
    "read_geometry",
    "write_geometry",
    "read_mesh",
    "write_mesh",
    "mesh_format",
    "GEOMETRY_READERS",
    "GEOMETRY_WRITERS",
    "MESH_FORMATS",
]


def _extension(path: str | os.PathLike, supported: tuple[str, ...], what: str) -> str:
    extension = os.path.splitext(os.fspath(path))[1].lower()
    if extension not in supported:
        shown = f"'{extension}'" if extension else "no extension"
        raise InputError(f"cannot {what} a file with {shown}; supported: "
                         + ", ".join(supported), os.fspath(path))
    return extension


def mesh_format(path: str | os.PathLike) -> str:
    """The mesh format (extension) of ``path``, or an :class:`InputError` listing the known."""
    return _extension(path, MESH_FORMATS, "write a mesh to")


def read_geometry(path: str | os.PathLike, *, check: bool = True) -> Geometry:
    """The geometry in ``path`` (.poly, .node or .json).

    With ``check`` (the default) the geometry is also checked (:meth:`Geometry.check`), so a
    geometry no mesher can accept fails here, naming its line. The app passes
    ``check=False`` to open a broken file and let the user fix it.
    """
    extension = _extension(path, GEOMETRY_READERS, "read a geometry from")
    if extension == ".json":
        from .project_json import read_geometry_json

        return read_geometry_json(path, check=check)
    from .poly import read_node, read_poly

    return (read_poly if extension == ".poly" else read_node)(path, check=check)


def write_geometry(geometry: Geometry, path: str | os.PathLike) -> None:
    """Save ``geometry`` to ``path`` (.json, the project format, or Triangle's .poly)."""
    extension = _extension(path, GEOMETRY_WRITERS, "write a geometry to")
    if extension == ".json":
        from .project_json import write_project

        write_project(path, geometry=geometry)
    else:
        from .poly import write_poly

        write_poly(geometry, path)


def write_mesh(mesh, path: str | os.PathLike, *, geometry: Geometry | None = None,
               stats: dict | None = None) -> None:
    """Write ``mesh`` to ``path``; the extension decides the format (see the module's table).

    ``geometry`` is stored with the mesh in .json, and gives Gmsh its region names in .msh.
    ``stats`` (a JSON-able dict) is stored in .json only.
    """
    extension = mesh_format(path)
    if extension == ".json":
        from .project_json import write_project

        write_project(path, geometry=geometry, mesh=mesh, stats=stats)
    elif extension == ".vtu":
        from .meshio_bridge import write_vtu

        write_vtu(mesh, path)
    elif extension == ".msh":
        from .meshio_bridge import write_msh

        write_msh(mesh, path, geometry=geometry)
    else:
        from .poly import write_triangle_mesh

        write_triangle_mesh(mesh, path)


def read_mesh(path: str | os.PathLike):
    """The :class:`~meshcore.mesh.Mesh` in ``path`` (.vtu, .msh, .ele or .json).

    Region ids, segment markers and vertex markers come back as they were written.
    """
    extension = _extension(path, MESH_FORMATS, "read a mesh from")
    if extension == ".json":
        from .project_json import read_mesh_json

        return read_mesh_json(path)
    if extension == ".ele":
        from .poly import read_triangle_mesh

        return read_triangle_mesh(path)
    from .meshio_bridge import read_msh, read_vtu

    return (read_vtu if extension == ".vtu" else read_msh)(path)
