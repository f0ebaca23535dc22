"""Gmsh 2.2 (binary) meshes through meshio, and VTU meshes read through meshio.

.vtu files are written and read by :mod:`.vtu` (faster, and without meshio's import); a
.vtu that reader leaves alone (ASCII, other compressors, other cell types) is read here.

``.msh`` holds two cell blocks: the triangles, and the constrained segments as ``line`` cells
(Gmsh 2.2, binary, the version Gmsh and most solvers still read):

- each triangle's physical tag *and* elementary (geometrical) tag is its region id, each
  line's is its segment marker: Gmsh shows them as physical groups of dimension 2 and 1;
- ``$PhysicalNames`` gives each named region (from the geometry's region names);
- ``$NodeData "vertex_marker"`` holds the vertex markers (a post-processing view in Gmsh),
  and one more ``$NodeData`` per entry of ``point_data``. Gmsh's node data are doubles, so
  every array, integer or not, reads back as float64 (integers up to 2**53 exactly).

meshio's binary Gmsh 2.2 writer is correct under numpy 2 (its ASCII writer with extra data is
not, hence binary only); the tests round-trip both formats.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import InputError
from ._atomic import atomic_paths


def _meshio():
    import meshio  # loaded on first use: it is slow to import

    return meshio


def _points3(mesh) -> np.ndarray:
    points = np.asarray(mesh.points, np.float64)
    return np.column_stack([points, np.zeros(len(points))])


def write_msh(mesh, path: str | os.PathLike, geometry=None,
              point_data: dict | None = None) -> None:
    meshio = _meshio()
    triangles = np.asarray(mesh.triangles, np.int32)
    segments = np.asarray(mesh.segments, np.int32).reshape(-1, 2)
    regions = np.asarray(mesh.regions, np.int32)
    markers = np.asarray(mesh.segment_markers, np.int32)
    field_data = {}
    if geometry is not None:
        for region_id, name in zip(geometry.region_ids, geometry.region_names, strict=True):
            name = name.replace('"', "'").strip()
            if name and name not in field_data:
                field_data[name] = np.array([int(region_id), 2])
    out = meshio.Mesh(
        _points3(mesh),
        [("triangle", triangles), ("line", segments)],
        cell_data={"gmsh:physical": [regions, markers], "gmsh:geometrical": [regions, markers]},
        point_data={"vertex_marker": np.asarray(mesh.vertex_markers, np.float64),
                    **{name: values.astype(np.float64)
                       for name, values in (point_data or {}).items()}},
        field_data=field_data,
    )
    with atomic_paths(path) as (temporary,):
        meshio.write(temporary, out, file_format="gmsh22", binary=True)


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
    return mesh_from_cells(data.points, triangles, regions, segments, markers,
                           data.point_data.get(vertex_key), path)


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
