"""Voronoi control volumes (boxes) of a mesh, for box-method and finite-volume solvers.

The box method gives each vertex ``v`` a control volume, its Voronoi cell clipped to the
domain, and couples the two ends of each mesh edge ``ij`` with the coefficient
``face(ij) / |ij|``, where ``face(ij)`` is the length of the Voronoi face (the piece of the
perpendicular bisector of ``ij``) between the two cells. Material interfaces split both: a box
and a face have one part per region they lie in.

The construction, triangle by triangle (``C`` the circumcentre of triangle ``t``, ``M_ij`` the
midpoint of its edge ``ij``, ``k`` the vertex opposite that edge)::

                      k
                     / \\
                    /   \\
            M_ik   x     \\
                  / \\     \\
                 /   C-----x M_jk       h_t(ij): signed distance from C to the line ij,
                /    |     \\                     > 0 when C is on t's side of ij
               /     | h    \\
              i------x-------j
                    M_ij

    h_t(ij) = |ij| / 2 * cot(angle at k)      (the central angle over ij is twice that at k)
    cot(angle at k) = (u . w) / (u x w),   u = p_i - p_k,  w = p_j - p_k,  u x w = 2 area(t)

- **Face** of edge ``ij`` in region ``R``: the sum of ``h_t(ij)`` over the triangles ``t`` of
  ``R`` beside ``ij`` (one or two); the total face is the sum over both sides.
- **Box** of vertex ``i`` within ``t``: the quadrilateral ``i, M_ij, C, M_ik``, that is the two
  right triangles ``i M_ij C`` and ``i C M_ik``, of signed area
  ``|ij|/2 * h_t(ij)/2 + |ik|/2 * h_t(ik)/2``. So each edge of ``t`` gives ``|ij|^2 cot / 8``
  to each of its two ends, and the three corners of ``t`` sum to ``area(t)`` (exactly so in
  real arithmetic, for any triangle). The box of ``i`` in region ``R`` sums its corners in
  the triangles of ``R``.

No circumcentre is computed: ``h`` comes from a dot and a cross product of edge vectors,
which is stable for large coordinates and gives ``h = 0`` (to rounding) at a right angle.

On a Delaunay mesh with no obtuse angle opposite a boundary or interface edge (the meshes
``mesh_geometry`` makes by default) the corners of a vertex piece together its true Voronoi
cell clipped to each region: every box is positive, every face non-negative, and the boxes
tile the domain. On other meshes (``--no-nonobtuse``, a bare triangulation) the same sums are
still defined but signed: a face or a per-region box can come out negative.

Everything is one pass of a numba kernel over the triangles (about 10 ms per million
triangles); :func:`corner_quads` gives the quadrilaterals for drawing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["ControlVolumes", "control_volumes", "corner_quads"]


@dataclass(frozen=True, eq=False)
class ControlVolumes:
    """The boxes and Voronoi faces of a mesh, in total and split by region.

    region_ids: (k,) int64, the sorted region ids present in the mesh; every ``*_by_region``
    array has one column per id, in this order.
    volume: (n_vertices,) float64, the box area of each vertex over all regions.
    volume_by_region: (n_vertices, k) float64.
    edges: (n_edges, 2) int64, each mesh edge once as its vertex pair, i < j.
    edge_length: (n_edges,) float64.
    voronoi_face: (n_edges,) float64, the face length over both sides of the edge.
    face_by_region: (n_edges, k) float64.
    edge_region_mask: (n_edges, k) bool, True where a triangle of that region borders the edge
    (an interface edge has two, any other edge one).
    """

    region_ids: np.ndarray
    volume: np.ndarray
    volume_by_region: np.ndarray
    edges: np.ndarray
    edge_length: np.ndarray
    voronoi_face: np.ndarray
    face_by_region: np.ndarray
    edge_region_mask: np.ndarray

    def edge_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One row per (edge, region it borders), ordered by edge then region id.

        Returns (edges (r, 2) int64, edge_length (r,), face (r,) that region's part of the
        Voronoi face, region (r,) int64 id). An edge's parts sum to its total face.
        """
        e, column = np.nonzero(self.edge_region_mask)
        return (self.edges[e], self.edge_length[e], self.face_by_region[e, column],
                self.region_ids[column])

    def negative_face_mask(self, rtol: float = 1e-9) -> np.ndarray:
        """(n_edges,) bool: edges with a region's part of the face below ``-rtol * length``.

        ``rtol`` absorbs rounding: at a right angle ``h`` is zero only to about 1e-16 of the
        edge length.
        """
        limit = -rtol * self.edge_length[:, None]
        return (self.edge_region_mask & (self.face_by_region < limit)).any(axis=1)


def control_volumes(mesh) -> ControlVolumes:
    """The Voronoi boxes of every vertex and the faces of every edge of ``mesh`` (see module).

    ``mesh`` needs ``points``, ``triangles`` (counter-clockwise), ``regions`` and
    ``neighbors()`` (:class:`meshcore.mesh.Mesh` has them). A vertex in no triangle gets
    volume 0. A degenerate (zero-area) triangle makes its values infinite or NaN.
    """
    points = np.ascontiguousarray(mesh.points, dtype=np.float64).reshape(-1, 2)
    triangles = np.ascontiguousarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)
    neighbors = np.ascontiguousarray(mesh.neighbors(), dtype=np.int64).reshape(-1, 3)
    region_ids, columns = _region_columns(np.asarray(mesh.regions).reshape(-1))
    volume_by_region, edges, edge_length, face_by_region, edge_region_mask = _boxes(
        points, triangles, neighbors, columns, len(region_ids))
    return ControlVolumes(
        region_ids=region_ids,
        volume=volume_by_region.sum(axis=1),
        volume_by_region=volume_by_region,
        edges=edges,
        edge_length=edge_length,
        voronoi_face=face_by_region.sum(axis=1),
        face_by_region=face_by_region,
        edge_region_mask=edge_region_mask,
    )


def _region_columns(regions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sorted unique region ids (k,) int64, column of each triangle's region (m,) int64).

    Region ids are a few small integers in practice: a bincount over their range is linear,
    where np.unique would sort a million entries.
    """
    regions = regions.astype(np.int64, copy=False)
    if len(regions) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo, hi = int(regions.min()), int(regions.max())
    if hi - lo > 4 * len(regions) + 1024:
        ids, columns = np.unique(regions, return_inverse=True)
        return ids.astype(np.int64), columns.astype(np.int64).reshape(-1)
    present = np.bincount(regions - lo, minlength=hi - lo + 1) > 0
    ids = np.flatnonzero(present).astype(np.int64) + lo
    column_of = np.cumsum(present) - 1
    return ids, column_of[regions - lo].astype(np.int64)


@njit(cache=True)
def _boxes(points, triangles, neighbors, columns, n_regions):
    """The kernel of :func:`control_volumes`: one pass over the triangles.

    An edge is numbered when first met from the side with no neighbour or the lower triangle
    id; its other side (a higher triangle id) finds that number on the neighbour's half-edge
    running the other way.
    """
    n_triangles = triangles.shape[0]
    n_vertices = points.shape[0]
    edge_of = np.empty((n_triangles, 3), np.int64)
    edges = np.empty((3 * n_triangles, 2), np.int64)
    edge_length = np.empty(3 * n_triangles)
    face = np.zeros((3 * n_triangles, n_regions))
    mask = np.zeros((3 * n_triangles, n_regions), np.bool_)
    volume = np.zeros((n_vertices, n_regions))
    n_edges = 0
    for t in range(n_triangles):
        column = columns[t]
        for k in range(3):
            i = triangles[t, k]
            j = triangles[t, (k + 1) % 3]
            o = triangles[t, (k + 2) % 3]
            nb = neighbors[t, k]
            if nb < 0 or t < nb:
                e = n_edges
                n_edges += 1
                edges[e, 0] = min(i, j)
                edges[e, 1] = max(i, j)
                dx = points[j, 0] - points[i, 0]
                dy = points[j, 1] - points[i, 1]
                edge_length[e] = np.sqrt(dx * dx + dy * dy)
            else:
                e = -1
                for kk in range(3):
                    if triangles[nb, kk] == j and triangles[nb, (kk + 1) % 3] == i:
                        e = edge_of[nb, kk]
                if e < 0:
                    raise ValueError("neighbors do not match the triangles")
            edge_of[t, k] = e
            ux = points[i, 0] - points[o, 0]
            uy = points[i, 1] - points[o, 1]
            wx = points[j, 0] - points[o, 0]
            wy = points[j, 1] - points[o, 1]
            cot = (ux * wx + uy * wy) / (ux * wy - uy * wx)
            length = edge_length[e]
            face[e, column] += 0.5 * length * cot
            mask[e, column] = True
            half = 0.125 * length * length * cot
            volume[i, column] += half
            volume[j, column] += half
    return (volume, edges[:n_edges].copy(), edge_length[:n_edges].copy(),
            face[:n_edges].copy(), mask[:n_edges].copy())


def corner_quads(mesh, vertices=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The box pieces of triangle corners, for drawing.

    For every corner (t, k) whose vertex ``v = triangles[t, k]`` is in ``vertices`` (all
    corners when None): the quadrilateral (v, midpoint of the edge to the next vertex,
    circumcentre of t, midpoint of the edge to the previous vertex). Returns (quads (q, 4, 2)
    float64, owner vertex (q,) int64, region id (q,) int64). The union of a vertex's quads is
    its box; where the circumcentre lies outside t (an obtuse triangle) the quad folds over and
    its signed area is that corner's (signed) share.
    """
    from .voronoi import circumcentres

    points = np.asarray(mesh.points, dtype=np.float64).reshape(-1, 2)
    triangles = np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)
    regions = np.asarray(mesh.regions, dtype=np.int64).reshape(-1)
    if vertices is None:
        t, k = np.divmod(np.arange(3 * len(triangles)), 3)
    else:
        wanted_mask = np.zeros(len(points), bool)
        wanted_mask[np.asarray(vertices, dtype=np.int64).reshape(-1)] = True
        t, k = np.nonzero(wanted_mask[triangles])
    owner = triangles[t, k]
    after = triangles[t, (k + 1) % 3]
    before = triangles[t, (k + 2) % 3]
    quads = np.empty((len(t), 4, 2))
    quads[:, 0] = points[owner]
    quads[:, 1] = 0.5 * (points[owner] + points[after])
    quads[:, 2] = circumcentres(points, triangles[t]) if len(t) else np.zeros((0, 2))
    quads[:, 3] = 0.5 * (points[owner] + points[before])
    return quads, owner.astype(np.int64), regions[t]
