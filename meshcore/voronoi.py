"""Circumcentres (Voronoi points), where they fall, and the Voronoi diagram for display.

A control-volume solver needs each boundary triangle's circumcentre inside the triangle's own
region (paper, section 1): for a triangle with a constrained edge (boundary or interface) the
angle opposite that edge must not be obtuse. This module measures that on a finished mesh:

- :func:`circumcentres` of every triangle, vectorised;
- :class:`TriangleLocator`, a uniform grid over triangle bounding boxes (numba) that finds the
  triangle containing each of many points; 1e5 triangles build and answer in milliseconds;
- :func:`boundary_centres`: for each triangle with a constrained edge, its circumcentre and
  whether it lies inside the triangle itself (the triangle is not obtuse), else inside
  another triangle of the same region, else outside its region;
- :func:`voronoi_edges`: the dual edges (circumcentre to circumcentre across free edges,
  circumcentre to edge midpoint on constrained edges), for drawing;
- :func:`constrained_edges` and :func:`triangle_edge_kinds`: every constrained edge with its
  kind (outer boundary, hole boundary, interface), read off the mesh's topology.

Functions take a mesh (the :class:`meshcore.mesh.Mesh` read-only API: ``points``,
``triangles``, ``regions``, ``neighbors()``, ``triangle_edge_markers()``) or plain arrays.
Edge ``k`` of triangle ``t`` runs from ``triangles[t, k]`` to ``triangles[t, (k + 1) % 3]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._compile import njit

INSIDE_TRIANGLE = 0
INSIDE_REGION = 1
OUTSIDE_REGION = 2

OUTER_BOUNDARY = 0
HOLE_BOUNDARY = 1
INTERFACE = 2


def circumcentres(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(n_triangles, 2) float64 circumcentres of the triangles (n_triangles, 3) of points.

    Computed relative to each triangle's first vertex, which keeps the digits that matter
    when coordinates are large. A degenerate (zero-area) triangle gets NaN.
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    a = p[t[:, 0]]
    b = p[t[:, 1]] - a
    c = p[t[:, 2]] - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    bb = (b * b).sum(axis=1)
    cc = (c * c).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (c[:, 1] * bb - b[:, 1] * cc) / d
        uy = (b[:, 0] * cc - c[:, 0] * bb) / d
    out = np.empty((len(t), 2))
    out[:, 0] = a[:, 0] + ux
    out[:, 1] = a[:, 1] + uy
    out[d == 0] = np.nan
    return out


def nonobtuse_mask(points: np.ndarray, triangles: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    """(n_triangles,) bool: True where no angle exceeds 90 degrees.

    That is exactly when the circumcentre lies inside the triangle or on its boundary (a right
    triangle's circumcentre is the midpoint of its hypotenuse, which counts as inside).
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    ok = np.ones(len(t), dtype=bool)
    for k in range(3):
        o = p[t[:, k]]
        u = p[t[:, (k + 1) % 3]] - o
        w = p[t[:, (k + 2) % 3]] - o
        dot = (u * w).sum(axis=1)
        scale = np.sqrt((u * u).sum(axis=1) * (w * w).sum(axis=1))
        ok &= dot >= -rtol * scale
    return ok


@njit(cache=True)
def _build_grid(points, triangles, x0, y0, inv_cell, nx, ny):
    n_triangles = triangles.shape[0]
    start = np.zeros(nx * ny + 1, np.int64)
    for t in range(n_triangles):
        ix0, ix1, iy0, iy1 = _cell_range(points, triangles, t, x0, y0, inv_cell, nx, ny)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                start[iy * nx + ix + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    cell_triangles = np.empty(start[-1], np.int32)
    for t in range(n_triangles):
        ix0, ix1, iy0, iy1 = _cell_range(points, triangles, t, x0, y0, inv_cell, nx, ny)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                c = iy * nx + ix
                cell_triangles[fill[c]] = t
                fill[c] += 1
    return start, cell_triangles


@njit(cache=True, inline="always")
def _cell_range(points, triangles, t, x0, y0, inv_cell, nx, ny):
    xmin = ymin = np.inf
    xmax = ymax = -np.inf
    for k in range(3):
        x = points[triangles[t, k], 0]
        y = points[triangles[t, k], 1]
        xmin = min(xmin, x)
        xmax = max(xmax, x)
        ymin = min(ymin, y)
        ymax = max(ymax, y)
    ix0 = min(max(int((xmin - x0) * inv_cell), 0), nx - 1)
    ix1 = min(max(int((xmax - x0) * inv_cell), 0), nx - 1)
    iy0 = min(max(int((ymin - y0) * inv_cell), 0), ny - 1)
    iy1 = min(max(int((ymax - y0) * inv_cell), 0), ny - 1)
    return ix0, ix1, iy0, iy1


@njit(cache=True)
def _locate(points, triangles, start, cell_triangles, x0, y0, inv_cell, nx, ny, eps,
            queries, regions, wanted):
    """Triangle containing each query (-1 if none); among several (a query on a shared edge)
    prefer one whose region equals wanted[q] when wanted[q] >= 0."""
    n_queries = queries.shape[0]
    found = np.full(n_queries, -1, np.int32)
    for q in range(n_queries):
        px = queries[q, 0]
        py = queries[q, 1]
        if not (np.isfinite(px) and np.isfinite(py)):
            continue
        fx = (px - x0) * inv_cell
        fy = (py - y0) * inv_cell
        if fx < -1e-9 or fy < -1e-9 or fx > nx + 1e-9 or fy > ny + 1e-9:
            continue
        ix = min(max(int(fx), 0), nx - 1)
        iy = min(max(int(fy), 0), ny - 1)
        c = iy * nx + ix
        for i in range(start[c], start[c + 1]):
            t = cell_triangles[i]
            a = triangles[t, 0]
            b = triangles[t, 1]
            d = triangles[t, 2]
            ax = points[a, 0]
            ay = points[a, 1]
            bx = points[b, 0]
            by = points[b, 1]
            dx = points[d, 0]
            dy = points[d, 1]
            # Twice the signed areas of the three sub-triangles; all >= -eps means inside
            # (counter-clockwise triangles), with eps absorbing rounding on shared edges.
            area = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
            tol = eps * abs(area)
            if (bx - ax) * (py - ay) - (by - ay) * (px - ax) < -tol:
                continue
            if (dx - bx) * (py - by) - (dy - by) * (px - bx) < -tol:
                continue
            if (ax - dx) * (py - dy) - (ay - dy) * (px - dx) < -tol:
                continue
            if found[q] < 0:
                found[q] = t
            if wanted[q] < 0 or regions[t] == wanted[q]:
                found[q] = t
                break
    return found


class TriangleLocator:
    """Finds which triangle contains a point, for many points at once.

    points: (n, 2) float64; triangles: (n_triangles, 3) counter-clockwise vertex indices.
    The grid has about one cell per triangle; each triangle is listed in every cell its
    bounding box touches.
    """

    def __init__(self, points: np.ndarray, triangles: np.ndarray, eps: float = 1e-9):
        self.points = np.ascontiguousarray(points, dtype=np.float64)
        self.triangles = np.ascontiguousarray(triangles, dtype=np.int32).reshape(-1, 3)
        self.eps = eps
        n_triangles = len(self.triangles)
        if n_triangles == 0:
            self.x0 = self.y0 = 0.0
            self.inv_cell = 1.0
            self.nx = self.ny = 1
            self.start = np.zeros(2, np.int64)
            self.cell_triangles = np.zeros(0, np.int32)
            return
        used = self.points[self.triangles.ravel()]
        lo = used.min(axis=0)
        hi = used.max(axis=0)
        span = np.maximum(hi - lo, 1e-300)
        cell = float(np.sqrt(span[0] * span[1] / n_triangles)) or float(max(span))
        cell = max(cell, float(max(span)) / 4096.0)
        self.x0, self.y0 = float(lo[0]), float(lo[1])
        self.inv_cell = 1.0 / cell
        self.nx = int(span[0] / cell) + 1
        self.ny = int(span[1] / cell) + 1
        self.start, self.cell_triangles = _build_grid(
            self.points, self.triangles, self.x0, self.y0, self.inv_cell, self.nx, self.ny)

    def locate(self, queries: np.ndarray, regions: np.ndarray | None = None,
               wanted_regions: np.ndarray | None = None) -> np.ndarray:
        """(q,) int32: the triangle containing each query point (q, 2), -1 when none does.

        With ``regions`` (n_triangles,) and ``wanted_regions`` (q,), a query on an edge
        between regions reports the triangle of the wanted region.
        """
        queries = np.ascontiguousarray(queries, dtype=np.float64).reshape(-1, 2)
        if regions is None or wanted_regions is None:
            regions = np.zeros(len(self.triangles), np.int64)
            wanted_regions = np.full(len(queries), -1, np.int64)
        return _locate(self.points, self.triangles, self.start, self.cell_triangles,
                       self.x0, self.y0, self.inv_cell, self.nx, self.ny, self.eps, queries,
                       np.ascontiguousarray(regions, dtype=np.int64),
                       np.ascontiguousarray(wanted_regions, dtype=np.int64))


@dataclass
class BoundaryCentres:
    """Circumcentres of the triangles that have a constrained (boundary or interface) edge.

    triangles: (b,) int64 triangle ids; centres: (b, 2) float64;
    inside_triangle_mask, inside_region_mask: (b,) bool (inside the triangle implies inside
    the region); classes: (b,) int8, INSIDE_TRIANGLE, INSIDE_REGION or OUTSIDE_REGION.
    """

    triangles: np.ndarray
    centres: np.ndarray
    inside_triangle_mask: np.ndarray
    inside_region_mask: np.ndarray
    classes: np.ndarray

    def count(self, cls: int) -> int:
        return int(np.count_nonzero(self.classes == cls))


def boundary_centres(mesh, locator: TriangleLocator | None = None) -> BoundaryCentres:
    """Where the circumcentre of every triangle with a constrained edge falls (see module)."""
    return boundary_centres_of(mesh.points, mesh.triangles, mesh.regions,
                               mesh.triangle_edge_markers(), locator)


def boundary_centres_of(points, triangles, regions, edge_markers,
                        locator: TriangleLocator | None = None) -> BoundaryCentres:
    """:func:`boundary_centres` over plain arrays; edge_markers is (n_triangles, 3)."""
    triangles = np.asarray(triangles).reshape(-1, 3)
    regions = np.asarray(regions).reshape(-1)
    edge_markers = np.asarray(edge_markers).reshape(-1, 3)
    ids = np.flatnonzero((edge_markers != 0).any(axis=1))
    tri = triangles[ids]
    centres = circumcentres(points, tri)
    inside_triangle = nonobtuse_mask(points, tri)
    inside_region = inside_triangle.copy()
    rest = np.flatnonzero(~inside_triangle)
    if len(rest):
        if locator is None:
            locator = TriangleLocator(points, triangles)
        own = regions[ids[rest]]
        where = locator.locate(centres[rest], regions, own)
        hit = where >= 0
        inside_region[rest[hit]] = regions[where[hit]] == own[hit]
    classes = np.full(len(ids), OUTSIDE_REGION, np.int8)
    classes[inside_region] = INSIDE_REGION
    classes[inside_triangle] = INSIDE_TRIANGLE
    return BoundaryCentres(ids.astype(np.int64), centres, inside_triangle, inside_region, classes)


def voronoi_edges(mesh) -> np.ndarray:
    """(n_edges, 2, 2) float64 segments of the Voronoi diagram restricted to the mesh."""
    return voronoi_edges_of(mesh.points, mesh.triangles, mesh.neighbors(),
                            mesh.triangle_edge_markers())


def voronoi_edges_of(points, triangles, neighbors, edge_markers,
                     centres: np.ndarray | None = None) -> np.ndarray:
    """:func:`voronoi_edges` over plain arrays.

    Across a free edge the dual edge joins the two circumcentres (drawn once, from the lower
    triangle id). A constrained edge clips the cells: each side joins its circumcentre to the
    edge's midpoint, so boxes stop at boundaries and interfaces as a box-method solver sees.
    """
    p = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    neighbors = np.asarray(neighbors, dtype=np.int64).reshape(-1, 3)
    edge_markers = np.asarray(edge_markers).reshape(-1, 3)
    if centres is None:
        centres = circumcentres(p, triangles)
    t = np.arange(len(triangles))[:, None].repeat(3, axis=1)
    free = (neighbors >= 0) & (edge_markers == 0)
    across = free & (t < neighbors)
    cut = ~free
    t_across = t[across]
    n_across = neighbors[across]
    t_cut, k_cut = np.nonzero(cut)
    a = p[triangles[t_cut, k_cut]]
    b = p[triangles[t_cut, (k_cut + 1) % 3]]
    out = np.empty((len(t_across) + len(t_cut), 2, 2))
    out[: len(t_across), 0] = centres[t_across]
    out[: len(t_across), 1] = centres[n_across]
    out[len(t_across):, 0] = centres[t_cut]
    out[len(t_across):, 1] = 0.5 * (a + b)
    return out


def constrained_edges(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every constrained edge once, with its kind: (edges (k, 2) int64 vertex pairs,
    markers (k,) int32, kinds (k,) int8 OUTER_BOUNDARY, HOLE_BOUNDARY or INTERFACE)."""
    return constrained_edges_of(mesh.points, mesh.triangles, mesh.neighbors(),
                                mesh.triangle_edge_markers())


def constrained_edges_of(points, triangles, neighbors, edge_markers):
    """:func:`constrained_edges` over plain arrays."""
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    neighbors = np.asarray(neighbors, dtype=np.int64).reshape(-1, 3)
    edge_markers = np.asarray(edge_markers, dtype=np.int64).reshape(-1, 3)
    kinds = triangle_edge_kinds_of(points, triangles, neighbors, edge_markers)
    t = np.arange(len(triangles))[:, None]
    once = (kinds >= 0) & ((neighbors < 0) | (t < neighbors))
    t_once, k_once = np.nonzero(once)
    edges = np.stack([triangles[t_once, k_once], triangles[t_once, (k_once + 1) % 3]], axis=1)
    return (edges.astype(np.int64), edge_markers[t_once, k_once].astype(np.int32),
            kinds[t_once, k_once])


def triangle_edge_kinds(mesh) -> np.ndarray:
    """(n_triangles, 3) int8 kind of edge k of triangle t; -1 for a free edge."""
    return triangle_edge_kinds_of(mesh.points, mesh.triangles, mesh.neighbors(),
                                  mesh.triangle_edge_markers())


def triangle_edge_kinds_of(points, triangles, neighbors, edge_markers) -> np.ndarray:
    """:func:`triangle_edge_kinds` over plain arrays.

    A constrained edge with a triangle on both sides is an interface. The mesh's rim (edges
    with no neighbour) forms closed loops; since triangles run counter-clockwise the domain
    lies left of each rim edge, so an outer loop has positive signed area and a hole's rim
    negative.
    """
    p = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    neighbors = np.asarray(neighbors, dtype=np.int64).reshape(-1, 3)
    edge_markers = np.asarray(edge_markers).reshape(-1, 3)
    kinds = np.full(triangles.shape, -1, np.int8)
    kinds[(edge_markers != 0) & (neighbors >= 0)] = INTERFACE
    t_rim, k_rim = np.nonzero(neighbors < 0)
    if len(t_rim):
        rim_edges = np.stack([triangles[t_rim, k_rim], triangles[t_rim, (k_rim + 1) % 3]], 1)
        labels = _components(rim_edges, len(p))
        comp = labels[rim_edges[:, 0]]
        # Shoelace, relative to a point of the mesh to keep digits.
        origin = p[rim_edges[0, 0]]
        a, b = p[rim_edges[:, 0]] - origin, p[rim_edges[:, 1]] - origin
        twice_area = np.bincount(comp, weights=a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1],
                                 minlength=len(p))
        kinds[t_rim, k_rim] = np.where(twice_area[comp] < 0, HOLE_BOUNDARY, OUTER_BOUNDARY)
    return kinds


@njit(cache=True)
def _components(edges, n_vertices):
    """Connected-component label (a root vertex) of every vertex, by union-find."""
    parent = np.arange(n_vertices)
    for i in range(edges.shape[0]):
        a = edges[i, 0]
        b = edges[i, 1]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a != b:
            parent[max(a, b)] = min(a, b)
    for v in range(n_vertices):
        r = v
        while parent[r] != r:
            r = parent[r]
        parent[v] = r
    return parent
