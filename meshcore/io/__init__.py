"""Reading and writing geometries and meshes; the file's extension picks the format.

=========  ================================  =========================================
extension  geometry                          mesh
=========  ================================  =========================================
``.poly``  read, write (Triangle's .poly)    (written as part of .ele)
``.node``  read (points only)                (written as part of .ele)
``.json``  read, write (the project format)  read, write (the project format's "mesh")
``.dxf``   read (a drawing, through ezdxf)
``.svg``   read (a drawing)
``.vtu``                                     read, write (VTK XML, binary)
``.msh``                                     read, write (Gmsh 2.2 ASCII; binary, 4.1)
``.ele``                                     read, write (Triangle's .node/.ele/.poly)
=========  ================================  =========================================

Every mesh format also keeps *point data*, named arrays with one value per vertex (see
:func:`write_mesh` and :func:`read_mesh_with_data`).

Every mesh format names every physical group, each region and each segment marker
(:mod:`.names`): Gmsh's ``$PhysicalNames``, the .vtu's field data, the comments of Triangle's
files, the .json mesh.

Each format lives in its own module: :mod:`.poly`, :mod:`.project_json`, :mod:`.vtu`,
:mod:`.gmsh` (written; read through :mod:`.meshio_bridge`), :mod:`.dxf` and :mod:`.svg`
(whose rules for turning a drawing into loops, regions, holes and interfaces are in
:mod:`.drawing`); :mod:`.formats` registers them (the table above is its
:func:`~.formats.table`), and the functions below, the command line's help and the app's
file dialogs all take the formats from it. Every writer is atomic
(:mod:`._atomic`): a file is written whole, or the destination keeps what it held. Every
reader raises :class:`~meshcore.errors.InputError` on bad input, naming the file and, for the
text formats, the line (for drawings, the entity).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

from ..errors import InputError
from ..geometry import Geometry

if TYPE_CHECKING:
    import numpy as np

    from ..mesh import Mesh

from .formats import BY_EXTENSION, extensions

GEOMETRY_READERS = extensions("read_geometry")
GEOMETRY_WRITERS = extensions("write_geometry")
MESH_FORMATS = extensions("write_mesh")
MESH_READERS = extensions("read_mesh")

__all__ = [
    "read_geometry",
    "write_geometry",
    "read_mesh",
    "read_mesh_with_data",
    "write_mesh",
    "mesh_format",
    "GEOMETRY_READERS",
    "GEOMETRY_WRITERS",
    "MESH_FORMATS",
    "MESH_READERS",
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


def read_geometry(path: str | os.PathLike, *, check: bool = True,
                  strict: bool = False) -> Geometry:
    """The geometry in ``path`` (.poly, .node, .json, or a .dxf or .svg drawing).

    With ``check`` (the default) the geometry is also checked (:meth:`Geometry.check`), so a
    geometry no mesher can accept fails here, naming its line. The app passes
    ``check=False`` to open a broken file and let the user fix it. Drawings (.dxf, .svg)
    are healed, each repair issued as a :class:`~meshcore.errors.RepairWarning`, unless
    ``strict`` (then what cannot be taken as drawn is an error); from a .poly or .json, a
    segment of zero length is dropped (a repair too) unless ``strict``.
    """
    extension = _extension(path, GEOMETRY_READERS, "read a geometry from")
    return BY_EXTENSION[extension].function("read_geometry")(path, check=check, strict=strict)


def write_geometry(geometry: Geometry, path: str | os.PathLike) -> None:
    """Save ``geometry`` to ``path`` (.json, the project format, or Triangle's .poly)."""
    extension = _extension(path, GEOMETRY_WRITERS, "write a geometry to")
    BY_EXTENSION[extension].function("write_geometry")(geometry, path)


def write_mesh(mesh, path: str | os.PathLike, *, geometry: Geometry | None = None,
               stats: dict | None = None, point_data: Mapping | None = None,
               msh_version: str = "2.2", msh_binary: bool = False,
               msh_data: bool | None = None) -> None:
    """Write ``mesh`` to ``path``; the extension decides the format (see the module's table).

    ``geometry`` is stored with the mesh in .json, and names the regions and segment groups
    (otherwise the mesh's own names do: :mod:`.names`). ``stats`` (a JSON-able dict) is
    stored in .json only. ``msh_version`` ("2.2" or "4.1") and ``msh_binary`` choose the
    Gmsh flavour of a .msh (default: 2.2 ASCII, which DEVSIM and FiPy read). ``msh_data``:
    whether a .msh holds ``$NodeData`` views, the vertex markers and the point data (default:
    when point data are given). DEVSIM's reader refuses any section but the mesh's own, so a
    .msh for DEVSIM has none.

    ``point_data`` maps a name to an ``(n_vertices,)`` array of integers or floats, written
    by every format: .vtu point data, .msh ``$NodeData`` views, the ``"point_data"`` object
    of the .json mesh, the vertex attributes of the .node file (named in a comment). Names
    are a letter or ``_`` then letters, digits, ``_``, ``-``, ``.``; values finite. Wrong
    point data raise :class:`ValueError` before anything is written; a group name no file
    can carry (shared by two groups, empty, with a quote or a line break) raises
    :class:`~meshcore.errors.GroupNameError`, also before anything is written.
    """
    extension = mesh_format(path)
    from ._point_data import check_point_data
    from .names import physical_groups

    point_data = check_point_data(point_data, mesh.n_vertices)
    groups = physical_groups(mesh, geometry, os.fspath(path))
    msh = {"version": msh_version, "binary": msh_binary,
           "node_data": bool(point_data) if msh_data is None else msh_data}
    BY_EXTENSION[extension].function("write_mesh")(
        mesh, path, geometry=geometry, stats=stats, point_data=point_data, groups=groups,
        msh=msh)


def read_mesh(path: str | os.PathLike):
    """The :class:`~meshcore.mesh.Mesh` in ``path`` (.vtu, .msh, .ele or .json).

    Region ids, segment markers and vertex markers come back as they were written.
    """
    return read_mesh_with_data(path)[0]


def read_mesh_with_data(path: str | os.PathLike) -> tuple[Mesh, dict[str, np.ndarray]]:
    """The mesh in ``path`` and its point data, ``{name: (n_vertices,) array}``.

    Arrays come back int64 or float64 as written, except from .msh, where Gmsh stores doubles:
    there every array is float64 (integers up to 2**53 exactly). A Triangle .node with
    attributes but no leppmesh names gives ``attribute_1``, ``attribute_2``, ... (floats).
    """
    extension = _extension(path, MESH_READERS, "read a mesh from")
    return BY_EXTENSION[extension].function("read_mesh")(path)
