r"""Voronoi control volumes (boxes) of a mesh, for box-method and finite-volume solvers.

The box method gives each vertex ``v`` a control volume, its Voronoi cell clipped to the
domain, and couples the two ends of each mesh edge ``ij`` with the coefficient
``face(ij) / |ij|``, where ``face(ij)`` is the length of the Voronoi face (the piece of the
perpendicular bisector of ``ij``) between the two cells. Material interfaces split both: a box
and a face have one part per region they lie in.

The construction, triangle by triangle (``C`` the circumcentre of triangle ``t``, ``M_ij`` the
midpoint of its edge ``ij``, ``k`` the vertex opposite that edge)::

                     k
                    / \
                   /   \
                  /     \
          M_ik   x       x   M_jk      C: the circumcentre; the box of i within t is
                / `.   .' \               the quadrilateral i, M_ij, C, M_ik
               /    `C'    \
              /      |      \          h_t(ij): signed distance from C to the line ij,
             /       | h     \                  > 0 when C is on t's side of ij
            i--------x--------j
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
``mesh_geometry`` makes by default) every face is non-negative (each side's part on a
constrained edge, both sides together on a free one), so every box is positive, and the
boxes tile the domain and each region. They are then the vertices' Voronoi cells clipped to
each region, with one exception that is the box method's choice: where a vertex across a
narrow slit of the outside (or across an interface) lies inside the diametral circle of a
constrained edge, the plain Voronoi cell of that vertex reaches over into the other side,
while its box stays on its own side of the edge. On other meshes (``--no-nonobtuse``, a bare
triangulation) the same sums are still defined but signed: a face or a per-region box can
come out negative.

Two passes of a numba kernel do it: over the triangles (boxes, and each edge's own side),
then over the edges (the other side's part of the face): about 0.15 s for 1.4 million
triangles, most of it waiting on memory; :func:`corner_quads` gives the quadrilaterals for
drawing. :func:`box_volumes` gives the boxes alone (and counts the negative faces) in one
pass with no per-edge arrays, for the command line without ``--edges``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._compile import BOOL_ROWS, FLOAT64, FLOATS, INT32_ROWS, INT32S, INT64, INT64S, POINTS, njit

__all__ = ["BoxVolumes", "ControlVolumes", "box_volumes", "control_volumes", "corner_quads"]


@dataclass(frozen=True, eq=False)
class ControlVolumes:
    """The boxes and Voronoi faces of a mesh, in total and split by region.

    region_ids: (k,) int64, the sorted region ids present in the mesh; every ``*_by_region``
    array has one column per id, in this order.
    volume: (n_vertices,) float64, the box area of each vertex over all regions.
    volume_by_region: (n_vertices, k) float64.
    edges: (n_edges, 2) int (the dtype of the mesh's triangles, int32 for a
    :class:`~meshcore.mesh.Mesh`), each mesh edge once as its vertex pair, i < j; edges are
    numbered in the order of their first half-edge.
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
        """One row per (edge, region it borders), sorted by i, then j, then region id.

        Returns (edges (r, 2) int, edge_length (r,), face (r,) that region's part of the
        Voronoi face, region (r,) int64 id). An edge's parts sum to its total face.
        """
        e, column = np.nonzero(self.edge_region_mask)
        order = np.lexsort((column, self.edges[e, 1], self.edges[e, 0]))
        e, column = e[order], column[order]
        return (self.edges[e], self.edge_length[e], self.face_by_region[e, column],
                self.region_ids[column])

    def negative_face_mask(self, rtol: float = 1e-9) -> np.ndarray:
        """(n_edges,) bool: edges with a region's part of the face below ``-rtol * length``.

        ``rtol`` absorbs rounding: at a right angle ``h`` is zero only to about 1e-16 of the
        edge length.
        """
        limit = -rtol * self.edge_length
        negative = np.zeros(len(limit), np.bool_)
        # A column at a time: numpy's any(axis=1) over a row of a few is slow.
        for column in range(self.face_by_region.shape[1]):
            negative |= self.edge_region_mask[:, column] & (self.face_by_region[:, column]
                                                            < limit)
        return negative


def control_volumes(mesh) -> ControlVolumes:
    """The Voronoi boxes of every vertex and the faces of every edge of ``mesh`` (see module).

    ``mesh`` needs ``points``, ``triangles`` (counter-clockwise), ``regions`` and either
    ``twins`` (half-edge twins, as :class:`meshcore.mesh.Mesh` has) or ``neighbors()``. A
    vertex in no triangle gets volume 0, and so does a triangle whose area is 0 in floating
    point (degenerate, or too thin to tell) add nothing to any box or face.
    """
    points, triangles, twins, region_ids, keys, lookup, lowest = _inputs(mesh)
    n_regions = len(region_ids)
    n_edges = _count_edges(twins)
    # Allocated here rather than in the kernel: numpy asks for huge pages on large arrays,
    # and first-touch page faults would otherwise cost as much as the arithmetic.
    parts = np.empty((len(triangles), 4))
    volume_by_region = np.zeros((len(points), n_regions))
    edges = np.empty((n_edges, 2), triangles.dtype)
    edge_length = np.empty(n_edges)
    face_by_region = np.zeros((n_edges, n_regions))
    edge_region_mask = np.zeros((n_edges, n_regions), np.bool_)
    _boxes(points, triangles, twins, keys, lookup, lowest, parts, volume_by_region, edges,
           edge_length, face_by_region, edge_region_mask)
    _faces_across(twins, parts, face_by_region, edge_region_mask)
    if n_regions == 1:
        volume, voronoi_face = volume_by_region[:, 0], face_by_region[:, 0]
    else:
        volume, voronoi_face = _sum_rows(volume_by_region), _sum_rows(face_by_region)
    return ControlVolumes(
        region_ids=region_ids,
        volume=volume,
        volume_by_region=volume_by_region,
        edges=edges,
        edge_length=edge_length,
        voronoi_face=voronoi_face,
        face_by_region=face_by_region,
        edge_region_mask=edge_region_mask,
    )


@dataclass(frozen=True, eq=False)
class BoxVolumes:
    """The boxes of a mesh without its faces (see :func:`box_volumes`): ``region_ids``,
    ``volume`` and ``volume_by_region`` as in :class:`ControlVolumes`, the number of edges,
    and of edges with a negative Voronoi face (``ControlVolumes.negative_face_mask()``)."""

    region_ids: np.ndarray
    volume: np.ndarray
    volume_by_region: np.ndarray
    n_edges: int
    n_negative_faces: int


def box_volumes(mesh, rtol: float = 1e-9) -> BoxVolumes:
    """The boxes of :func:`control_volumes`, the same values to the bit, and how many edges
    have a negative face (as ``negative_face_mask(rtol)`` counts them), without the per-edge
    arrays: one pass, and a fifth of the memory (the command line writes the boxes and
    warns of negative faces; only ``--edges`` needs the faces themselves)."""
    points, triangles, twins, region_ids, keys, lookup, lowest = _inputs(mesh)
    volume_by_region = np.zeros((len(points), len(region_ids)))
    n_edges, n_negative = _box_volumes(points, triangles, twins, keys, lookup, lowest,
                                       volume_by_region, float(rtol))
    volume = (volume_by_region[:, 0] if len(region_ids) == 1
              else _sum_rows(volume_by_region))
    return BoxVolumes(region_ids=region_ids, volume=volume, volume_by_region=volume_by_region,
                      n_edges=int(n_edges), n_negative_faces=int(n_negative))


def _inputs(mesh):
    """(points, triangles, twins, region_ids, keys, lookup, lowest) for the kernels."""
    points = np.ascontiguousarray(mesh.points, dtype=np.float64).reshape(-1, 2)
    triangles = np.asarray(mesh.triangles).reshape(-1, 3)
    if triangles.dtype not in (np.int32, np.int64):
        triangles = triangles.astype(np.int64)
    triangles = np.ascontiguousarray(triangles)
    twins = getattr(mesh, "twins", None)
    if twins is None:
        twins = _twins_from_neighbors(
            triangles, np.ascontiguousarray(mesh.neighbors(), dtype=np.int64).reshape(-1, 3))
    twins = np.ascontiguousarray(twins, dtype=triangles.dtype).reshape(-1)
    regions = np.ascontiguousarray(mesh.regions).reshape(-1)
    region_ids, keys, lookup, lowest = _region_lookup(regions)
    return points, triangles, twins, region_ids, keys, lookup, lowest


def _sum_rows(by_region: np.ndarray) -> np.ndarray:
    """``by_region.sum(axis=1)``, bit for bit, a column at a time: numpy's reduction over
    rows of a few values is 20 times slower. Below 8 columns numpy adds a row's values in
    order, starting from 0.0 (which the tests check); from 8 on it pairs them, and that
    is left to numpy."""
    if not 0 < by_region.shape[1] < 8:
        return by_region.sum(axis=1)
    total = by_region[:, 0] + 0.0
    for column in range(1, by_region.shape[1]):
        total += by_region[:, column]
    return total


def _region_lookup(regions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(sorted region ids (k,) int64, keys (m,), lookup, lowest): triangle t's column is
    ``lookup[keys[t] - lowest]``.

    Region ids are a few small integers in practice, so the keys are the ids themselves and
    the lookup spans their range; a pathological spread (ids 0 and 10**9) falls back to
    np.unique, whose inverse gives the columns directly.
    """
    if len(regions) == 0:
        return np.zeros(0, np.int64), regions, np.zeros(1, np.int64), 0
    lowest, highest = int(regions.min()), int(regions.max())
    if highest - lowest > 4 * len(regions) + 1024:
        ids, columns = np.unique(regions, return_inverse=True)
        return (ids.astype(np.int64), columns.astype(np.int64).reshape(-1),
                np.arange(len(ids), dtype=np.int64), 0)
    present = _present(regions, lowest, highest - lowest + 1)
    ids = np.flatnonzero(present).astype(np.int64) + lowest
    return ids, regions, np.cumsum(present) - 1, lowest


@njit(cache=True, export=(INT32S, INT64, INT64))
def _present(regions, lowest, span):
    present = np.zeros(span, np.bool_)
    for t in range(regions.shape[0]):
        present[regions[t] - lowest] = True
    return present


@njit(cache=True, export=(INT32S,))
def _count_edges(twins):
    """Edges are counted, and numbered, at their owner half-edge: the one without a twin or
    the lower-numbered of the two."""
    n_edges = 0
    for e in range(twins.shape[0]):
        twin_e = twins[e]
        n_edges += (twin_e < 0) | (twin_e > e)
    return n_edges


@njit(cache=True)
def _twins_from_neighbors(triangles, neighbors):
    twins = np.full(3 * triangles.shape[0], -1, np.int64)
    for t in range(triangles.shape[0]):
        for k in range(3):
            nb = neighbors[t, k]
            if nb < 0:
                continue
            i = triangles[t, k]
            j = triangles[t, (k + 1) % 3]
            for kk in range(3):
                if triangles[nb, kk] == j and triangles[nb, (kk + 1) % 3] == i:
                    twins[3 * t + k] = 3 * nb + kk
            if twins[3 * t + k] < 0:
                raise ValueError("the neighbours do not match the triangles")
    return twins


@njit(cache=True, inline="always")
def _own_edge(e, i, j, length, part, column, twins, edges, edge_length, face, mask, n_edges):
    """Record half-edge e's edge if e owns it (see _count_edges); the next edge number."""
    twin_e = twins[e]
    if 0 <= twin_e < e:
        return n_edges
    edges[n_edges, 0] = min(i, j)
    edges[n_edges, 1] = max(i, j)
    edge_length[n_edges] = length
    face[n_edges, column] = part
    mask[n_edges, column] = True
    return n_edges + 1


@njit(cache=True, inline="always")
def _edge_parts(points, a, b, c):
    """(|ab|, |bc|, |ca|, h(ab), h(bc), h(ca)) of the triangle a, b, c (see the module)."""
    abx = points[b, 0] - points[a, 0]
    aby = points[b, 1] - points[a, 1]
    bcx = points[c, 0] - points[b, 0]
    bcy = points[c, 1] - points[b, 1]
    cax = points[a, 0] - points[c, 0]
    cay = points[a, 1] - points[c, 1]
    # cot(angle at c) = (a - c).(b - c) / cross(a - c, b - c), and the cross product is
    # twice the area whichever corner it is taken at.
    cross = abx * bcy - aby * bcx
    # A triangle whose area is 0 in floating point (degenerate, or too thin to tell)
    # has no circumcentre to speak of: it adds nothing, rather than infinities.
    inverse = 1.0 / cross if cross != 0.0 else 0.0
    l0 = np.sqrt(abx * abx + aby * aby)
    l1 = np.sqrt(bcx * bcx + bcy * bcy)
    l2 = np.sqrt(cax * cax + cay * cay)
    h0 = -0.5 * l0 * (cax * bcx + cay * bcy) * inverse
    h1 = -0.5 * l1 * (abx * cax + aby * cay) * inverse
    h2 = -0.5 * l2 * (bcx * abx + bcy * aby) * inverse
    return l0, l1, l2, h0, h1, h2


@njit(cache=True, inline="always")
def _add_corners(volume, column, a, b, c, l0, l1, l2, h0, h1, h2):
    """|e|/2 * h/2 to each end of each edge: corner a gets edges ab and ca."""
    q0 = 0.25 * l0 * h0
    q1 = 0.25 * l1 * h1
    q2 = 0.25 * l2 * h2
    volume[a, column] += q0 + q2
    volume[b, column] += q0 + q1
    volume[c, column] += q1 + q2


@njit(cache=True,
      export=(POINTS, INT32_ROWS, INT32S, INT32S, INT64S, INT64, POINTS, FLOAT64))
def _box_volumes(points, triangles, twins, keys, lookup, lowest, volume, rtol):
    """_boxes's volumes, and instead of the faces the number of edges with a region's part
    of the face below ``-rtol * length`` (ControlVolumes.negative_face_mask), and of edges:
    in one pass, with no per-edge arrays. Each edge is seen at its owner half-edge, its twin
    side's part computed there from the twin's triangle, as _boxes computes it."""
    n_edges = 0
    n_negative = 0
    for t in range(triangles.shape[0]):
        column = lookup[keys[t] - lowest]
        a = triangles[t, 0]
        b = triangles[t, 1]
        c = triangles[t, 2]
        l0, l1, l2, h0, h1, h2 = _edge_parts(points, a, b, c)
        _add_corners(volume, column, a, b, c, l0, l1, l2, h0, h1, h2)
        for k in range(3):
            e = 3 * t + k
            twin_e = twins[e]
            if 0 <= twin_e < e:
                continue
            n_edges += 1
            length = l0 if k == 0 else (l1 if k == 1 else l2)
            part = h0 if k == 0 else (h1 if k == 1 else h2)
            limit = -rtol * length
            if twin_e < 0:
                n_negative += part < limit
                continue
            u = twin_e // 3
            other = lookup[keys[u] - lowest]
            m0, m1, m2, g0, g1, g2 = _edge_parts(points, triangles[u, 0], triangles[u, 1],
                                                 triangles[u, 2])
            k_twin = twin_e - 3 * u
            twin_part = g0 if k_twin == 0 else (g1 if k_twin == 1 else g2)
            if other == column:
                n_negative += part + twin_part < limit
            else:
                n_negative += (part < limit) | (0.0 + twin_part < limit)
    return n_edges, n_negative


@njit(cache=True,
      export=(POINTS, INT32_ROWS, INT32S, INT32S, INT64S, INT64, POINTS, POINTS, INT32_ROWS,
              FLOATS, POINTS, BOOL_ROWS))
def _boxes(points, triangles, twins, keys, lookup, lowest, parts, volume, edges, edge_length,
           face, mask):
    """First pass, over the triangles: each corner's box into ``volume``, each edge's face part
    into ``parts[t, k]`` (with the triangle's column in ``parts[t, 3]``), and each edge with
    its own side's part, at its owner half-edge."""
    n_edges = 0
    for t in range(triangles.shape[0]):
        column = lookup[keys[t] - lowest]
        a = triangles[t, 0]
        b = triangles[t, 1]
        c = triangles[t, 2]
        l0, l1, l2, h0, h1, h2 = _edge_parts(points, a, b, c)
        parts[t, 0] = h0
        parts[t, 1] = h1
        parts[t, 2] = h2
        parts[t, 3] = column
        _add_corners(volume, column, a, b, c, l0, l1, l2, h0, h1, h2)
        n_edges = _own_edge(3 * t, a, b, l0, h0, column, twins, edges, edge_length, face, mask,
                            n_edges)
        n_edges = _own_edge(3 * t + 1, b, c, l1, h1, column, twins, edges, edge_length, face,
                            mask, n_edges)
        n_edges = _own_edge(3 * t + 2, c, a, l2, h2, column, twins, edges, edge_length, face,
                            mask, n_edges)


@njit(cache=True, export=(INT32S, POINTS, POINTS, BOOL_ROWS))
def _faces_across(twins, parts, face, mask):
    """Second pass, over the owner half-edges in the same order: add the twin side's part."""
    n_edges = 0
    for e in range(twins.shape[0]):
        twin_e = twins[e]
        if 0 <= twin_e < e:
            continue
        if twin_e >= 0:
            t = twin_e // 3
            column = int(parts[t, 3])
            face[n_edges, column] += parts[t, twin_e - 3 * t]
            mask[n_edges, column] = True
        n_edges += 1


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
