"""Gmsh meshes read through meshio, and VTU meshes read through meshio.

.msh files are written by :mod:`.gmsh` (Gmsh 2.2 ASCII by default, 2.2 binary, 4.1) and read
here, every version and flavour meshio reads. .vtu files are written and read by :mod:`.vtu`
(faster, and without meshio's import); a .vtu that reader leaves alone (ASCII, other
compressors, other cell types) is read here.

A mesh read back has the region ids and segment markers as its triangles' and lines'
physical tags (``gmsh:physical``; the .vtu's ``region`` and ``marker``), the vertex markers
from the ``vertex_marker`` node data, the other node data as point data (float64: Gmsh stores
doubles), and the names of its groups from the physical names (the .vtu's field data) as
:attr:`Mesh.region_names <meshcore.mesh.Mesh.region_names>` and ``marker_names``.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import InputError


def _meshio():
    import meshio  # loaded on first use: it is slow to import

    return meshio


def _read(path: str, file_format: str, label: str):
    meshio = _meshio()
    if not os.path.exists(path):
        raise InputError("cannot read the file: No such file or directory", path)
    # The format's own reader, not meshio.read: on a malformed file that one prints to stdout
    # and calls sys.exit, which a library must never do.
    reader = {"vtu": meshio.vtu.read, "gmsh": meshio.gmsh.read}[file_format]
    try:
        return reader(path)
    except Exception as error:  # meshio raises anything from ReadError to struct.error
        text = str(error).strip()
        detail = text.splitlines()[0] if text else "the file is malformed"
        raise InputError(f"cannot read as {label}: {detail}", path) from None


def _to_mesh(data, path: str, region_key: str, marker_key: str, vertex_key: str):
    triangles, regions, segments, markers = [], [], [], []
    for k, block in enumerate(data.cells):
        cell_data = {key: np.asarray(values[k]).reshape(-1)
                     for key, values in data.cell_data.items()}
        if block.type == "triangle":
            triangles.append(block.data)
            regions.append(cell_data.get(region_key, np.zeros(len(block.data))))
        elif block.type == "line":
            segments.append(block.data)
            markers.append(cell_data.get(marker_key, np.ones(len(block.data))))
    mesh = mesh_from_cells(data.points, triangles, regions, segments, markers,
                           data.point_data.get(vertex_key), path)
    take_group_names(mesh, data.field_data)
    return mesh


def take_group_names(mesh, field_data: dict) -> None:
    """Name the mesh's regions and segment markers from meshio-style field data,
    ``{name: [id, dimension]}`` (Gmsh's physical names, the .vtu's field data)."""
    for name, value in field_data.items():
        value = np.asarray(value).reshape(-1)
        if len(value) != 2 or value.dtype.kind not in "iu":
            continue
        group_id, dimension = int(value[0]), int(value[1])
        if dimension == 2:
            mesh.region_names[group_id] = str(name)
        elif dimension == 1:
            mesh.marker_names[group_id] = str(name)


def mesh_from_cells(points, triangles: list, regions: list, segments: list, markers: list,
                    vertex_markers, path: str):
    """The mesh a file holds, from its cells as read: ``triangles`` and ``segments`` lists
    of (k, 3) and (k, 2) blocks, ``regions`` and ``markers`` one array per block;
    ``vertex_markers`` None where the file has none. Shared by every reader of cell-based
    files (meshio's, and the .vtu reader of :mod:`.vtu`), so they build the same mesh."""
    from ..mesh import Mesh

    points = np.asarray(points, np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise InputError("the points are not 2- or 3-D", path)
    if points.shape[1] == 3 and np.any(points[:, 2] != 0):
        raise InputError("the mesh is not planar (some points have z != 0); leppmesh reads "
                         "2-D meshes in the plane z = 0", path)
    if not triangles:
        raise InputError("the file holds no triangles", path)
    triangles = np.concatenate(triangles).astype(np.int64)
    n = len(points)
    if len(triangles) and (triangles.min() < 0 or triangles.max() >= n):
        raise InputError("a triangle refers to a point that does not exist", path)
    segments = (np.concatenate(segments).astype(np.int64) if segments
                else np.zeros((0, 2), np.int64))
    if len(segments) and (segments.min() < 0 or segments.max() >= n):
        raise InputError("a segment refers to a point that does not exist", path)
    vertex_markers = (np.zeros(n, np.int32) if vertex_markers is None
                      else np.asarray(vertex_markers).reshape(-1).astype(np.int32))
    return Mesh.from_arrays(
        points[:, :2], triangles.astype(np.int32), np.concatenate(regions).astype(np.int32),
        segments=segments.astype(np.int32),
        segment_markers=(np.concatenate(markers).astype(np.int32) if markers
                         else np.zeros(0, np.int32)),
        vertex_markers=vertex_markers,
    )


def point_data_from(point_data: dict, n_vertices: int, path: str) -> dict[str, np.ndarray]:
    """The file's point data (``{name: array}`` as read) except the vertex markers and
    meshio's own ``gmsh:`` entries.

    A one-component array comes back as (n,); arrays of more components (from other
    programs) as they are.
    """
    out = {}
    for name, values in point_data.items():
        if name == "vertex_marker" or name.startswith("gmsh:"):
            continue
        values = np.asarray(values)
        if values.ndim == 0 or len(values) != n_vertices:
            raise InputError(f"point data {name!r} has {values.size} values for "
                             f"{n_vertices} points", path)
        if values.ndim == 2 and values.shape[1] == 1:
            values = values[:, 0]
        if values.dtype.kind in "iub":
            values = values.astype(np.int64)
        elif values.dtype.kind == "f":
            values = values.astype(np.float64)
        out[name] = values
    return out


def read_vtu_with_data(path: str | os.PathLike):
    path = os.fspath(path)
    data = _read(path, "vtu", "VTU")
    mesh = _to_mesh(data, path, "region", "marker", "vertex_marker")
    return mesh, point_data_from(data.point_data, mesh.n_vertices, path)


def read_msh_with_data(path: str | os.PathLike):
    path = os.fspath(path)
    data = _read(path, "gmsh", "a Gmsh mesh")
    mesh = _to_mesh(data, path, "gmsh:physical", "gmsh:physical", "vertex_marker")
    return mesh, point_data_from(data.point_data, mesh.n_vertices, path)


def read_vtu(path: str | os.PathLike):
    return read_vtu_with_data(path)[0]


def read_msh(path: str | os.PathLike):
    return read_msh_with_data(path)[0]
