"""Everything the views draw about one mesh, computed once, in bulk, from numpy arrays.

Angles, the edge list, the triangles below the angle threshold, the triangles obtuse opposite a
boundary or interface edge, the circumcentres and where they fall, the control volumes (boxes)
of the vertices. Views take their arrays from here; nothing loops over triangles in Python.

A MeshData is a snapshot: it copies the arrays it reads, so the mesh it came from may go on
changing (a refinement running in a worker thread) while the views still draw this one.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from meshcore import voronoi
from meshcore.control_volumes import ControlVolumes, control_volumes, corner_quads
from meshcore.quality import OBTUSE_TOLERANCE

# Above this many (queries x rim edges) the point-in-domain test hands over to the grid locator.
RAY_CAST_LIMIT = 4_000_000


class _MeshView:
    """The read-only mesh API that meshcore.control_volumes reads, over a MeshData's own
    copies (the mesh it came from may have moved on)."""

    def __init__(self, points, triangles, regions, neighbors):
        self.points, self.triangles, self.regions = points, triangles, regions
        self._neighbors = neighbors

    def neighbors(self) -> np.ndarray:
        return self._neighbors


class MeshData:
    """Display arrays of a mesh (the meshcore.mesh.Mesh read-only API).

    points (n_v, 2) float64; triangles (n_t, 3) int64; twins (3 n_t,) int32 (-1 on the rim);
    neighbors, edge_markers (n_t, 3); regions (n_t,) material id per triangle.
    """

    def __init__(self, mesh, angle_threshold: float = 30.0):
        self.angle_threshold = float(angle_threshold)
        self.points = np.array(mesh.points, dtype=np.float64, order="C")
        self.triangles = np.array(mesh.triangles, dtype=np.int64).reshape(-1, 3)
        self.twins = np.array(mesh.twins, dtype=np.int32)
        self.regions = np.array(mesh.regions).reshape(-1)
        self.edge_markers = np.array(mesh.triangle_edge_markers()).reshape(-1, 3)
        self.neighbors = np.where(self.twins >= 0, self.twins // 3, -1).reshape(-1, 3)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    @property
    def n_vertices(self) -> int:
        return len(self.points)

    # -- angles, all from one pass over the corners ------------------------------------------
    # The arithmetic is meshcore.quality's, operation for operation (a difference negated is
    # the reversed difference, exactly), so angles and obtuse tests agree to the last bit.
    @cached_property
    def _corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dot, cross, lengths), each (n_triangles, 3): dot[t, k] and |cross[t, k]| of the
        two edge vectors leaving corner k; lengths[t, k] of edge k (corner k to k + 1).
        Column by column on contiguous arrays, which numpy does fastest."""
        px = np.ascontiguousarray(self.points[:, 0])
        py = np.ascontiguousarray(self.points[:, 1])
        x = [px[self.triangles[:, k]] for k in range(3)]
        y = [py[self.triangles[:, k]] for k in range(3)]
        dx = [x[1] - x[0], x[2] - x[1], x[0] - x[2]]    # edge k: corner k -> corner k + 1
        dy = [y[1] - y[0], y[2] - y[1], y[0] - y[2]]
        n = self.n_triangles
        dot, cross, lengths = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        for k in range(3):
            bx, by = -dx[k - 1], -dy[k - 1]             # corner k -> corner k - 1
            dot[:, k] = dx[k] * bx + dy[k] * by
            cross[:, k] = np.abs(dx[k] * by - dy[k] * bx)
            lengths[:, k] = np.hypot(dx[k], dy[k])
        return dot, cross, lengths

    @cached_property
    def angles(self) -> np.ndarray:
        """(n_triangles, 3) degrees; column k is the angle at triangles[:, k]."""
        dot, cross, _ = self._corners
        return np.degrees(np.arctan2(cross, dot))

    @cached_property
    def min_angles(self) -> np.ndarray:
        a = self.angles
        return np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])

    @cached_property
    def max_angles(self) -> np.ndarray:
        a = self.angles
        return np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])

    @cached_property
    def _obtuse_opposite(self) -> np.ndarray:
        """(n_triangles, 3) bool: the angle opposite edge k (at corner k + 2) is obtuse, beyond
        rounding (the test of meshcore.quality.obtuse_corners)."""
        dot, _, lengths = self._corners
        obtuse = dot < -OBTUSE_TOLERANCE * (lengths * lengths[:, [2, 0, 1]])
        return obtuse[:, [2, 0, 1]]

    @cached_property
    def boundary_obtuse_mask(self) -> np.ndarray:
        """Triangles with an obtuse angle opposite an edge of the outer or a hole boundary."""
        rim = (self.edge_markers != 0) & (self.neighbors < 0)
        return (self._obtuse_opposite & rim).any(axis=1)

    @cached_property
    def interface_obtuse_mask(self) -> np.ndarray:
        """Triangles with an obtuse angle opposite an interface edge."""
        inner = (self.edge_markers != 0) & (self.neighbors >= 0)
        return (self._obtuse_opposite & inner).any(axis=1)

    @cached_property
    def small_angle_mask(self) -> np.ndarray:
        return self.min_angles < self.angle_threshold

    # -- edges ---------------------------------------------------------------------------------
    @cached_property
    def edges(self) -> np.ndarray:
        """(n_edges, 2) vertex pairs, each edge once."""
        e = np.arange(len(self.twins))
        once = np.flatnonzero((self.twins < 0) | (e < self.twins))
        flat = self.triangles.reshape(-1)
        nxt = np.where(once % 3 == 2, once - 2, once + 1)
        return np.stack([flat[once], flat[nxt]], axis=1)

    @cached_property
    def edge_kinds(self) -> np.ndarray:
        """(n_triangles, 3) int8 kind of each triangle edge, -1 when free."""
        return voronoi.triangle_edge_kinds_of(self.points, self.triangles, self.neighbors,
                                              self.edge_markers)

    @cached_property
    def constrained(self) -> tuple[np.ndarray, np.ndarray]:
        """(edges (k, 2) vertex pairs, kinds (k,) int8) of the constrained edges, once each."""
        edges, _, kinds = voronoi.constrained_edges_of(self.points, self.triangles,
                                                       self.neighbors, self.edge_markers)
        return edges, kinds

    @cached_property
    def region_ids(self) -> np.ndarray:
        return np.unique(self.regions)

    # -- circumcentres ---------------------------------------------------------------------------
    @cached_property
    def centres(self) -> np.ndarray:
        return voronoi.circumcentres(self.points, self.triangles)

    @cached_property
    def locator(self) -> voronoi.TriangleLocator:
        return voronoi.TriangleLocator(self.points, self.triangles)

    @cached_property
    def boundary_centres(self) -> voronoi.BoundaryCentres:
        """What meshcore.voronoi.boundary_centres_of computes, located by walking.

        A circumcentre lies near its triangle, so a walk from the triangle finds where it
        falls in a few steps; the core's grid locator is built (for the whole mesh) only for
        the rare centre a walk cannot settle.
        """
        ids = np.flatnonzero((self.edge_markers != 0).any(axis=1))
        tri = self.triangles[ids]
        centres = voronoi.circumcentres(self.points, tri)
        inside_triangle = voronoi.nonobtuse_mask(self.points, tri)
        inside_region = inside_triangle.copy()
        rest = np.flatnonzero(~inside_triangle)
        if len(rest):
            inside_region[rest] = self._in_own_region(ids[rest], centres[rest])
        classes = np.full(len(ids), voronoi.OUTSIDE_REGION, np.int8)
        classes[inside_region] = voronoi.INSIDE_REGION
        classes[inside_triangle] = voronoi.INSIDE_TRIANGLE
        return voronoi.BoundaryCentres(ids.astype(np.int64), centres, inside_triangle,
                                       inside_region, classes)

    def _in_own_region(self, start: np.ndarray, queries: np.ndarray) -> np.ndarray:
        """(q,) bool: query point q lies in a triangle of the region of triangle start[q]."""
        from meshcore import kernels

        tri = self.triangles.reshape(-1).astype(np.int32)
        tw = self.twins
        regions = self.regions
        result = np.zeros(len(start), bool)
        left_mesh, unsure = [], []
        seed = 12345
        for q in range(len(start)):
            own = regions[start[q]]
            kind, t, e, seed = kernels.locate(self.points, tri, tw, float(queries[q, 0]),
                                              float(queries[q, 1]), int(start[q]), seed)
            if kind == kernels.IN_TRIANGLE:
                result[q] = regions[t] == own
            elif kind == kernels.ON_EDGE:
                result[q] = regions[t] == own or (tw[e] >= 0 and regions[tw[e] // 3] == own)
            elif kind == kernels.LOCATE_FAILED and t < 0:
                left_mesh.append(q)
            else:
                unsure.append(q)
        if left_mesh:
            # The walk crossed the rim: outside the domain, unless the domain folds back
            # (a hole or a notch between the triangle and the point).
            left_mesh = np.array(left_mesh)
            inside = self._inside_domain(queries[left_mesh])
            unsure.extend(left_mesh[inside].tolist())
        if unsure:
            unsure = np.array(unsure)
            own = regions[start[unsure]]
            where = self.locator.locate(queries[unsure], regions, own)
            hit = where >= 0
            result[unsure[hit]] = regions[where[hit]] == own[hit]
        return result

    def _inside_domain(self, queries: np.ndarray) -> np.ndarray:
        """(q,) bool by ray casting against the rim of the mesh (outer and hole boundaries);
        True also where the test would be too costly (the caller then locates exactly)."""
        rim = np.flatnonzero(self.twins < 0)
        if len(queries) * len(rim) > RAY_CAST_LIMIT:
            return np.ones(len(queries), bool)
        flat = self.triangles.reshape(-1)
        a = self.points[flat[rim]]
        b = self.points[flat[np.where(rim % 3 == 2, rim - 2, rim + 1)]]
        qx, qy = queries[:, :1], queries[:, 1:]
        straddles = (a[:, 1] > qy) != (b[:, 1] > qy)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = a[:, 0] + (qy - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        crossings = np.count_nonzero(straddles & (qx < x_at), axis=1)
        return crossings % 2 == 1

    # -- control volumes (meshcore.control_volumes) ---------------------------------------------
    def _mesh_view(self) -> _MeshView:
        return _MeshView(self.points, self.triangles, self.regions, self.neighbors)

    @cached_property
    def control_volumes(self) -> ControlVolumes:
        """Every vertex's box (total and per region) and every edge's Voronoi face."""
        return control_volumes(self._mesh_view())

    @cached_property
    def all_corner_quads(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(quads (3 n_triangles, 4, 2), owner (q,), region (q,)): meshcore's corner_quads of
        every corner; corner k of triangle t is row 3 t + k."""
        return corner_quads(self._mesh_view())

    def corner_quads(self, vertices) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The corner quads of the given vertices only (see all_corner_quads)."""
        return corner_quads(self._mesh_view(), vertices)

    @cached_property
    def _vertices_in_triangles(self) -> np.ndarray:
        """(n_in,) ids of the vertices that are corners of a triangle (a vertex left in a
        hole has no box)."""
        return np.flatnonzero(np.bincount(self.triangles.reshape(-1),
                                          minlength=self.n_vertices) > 0)

    def nearest_vertex(self, x: float, y: float) -> int:
        """The vertex of the mesh nearest (x, y), among those with a box; -1 when none."""
        ids = self._vertices_in_triangles
        if not len(ids) or not (np.isfinite(x) and np.isfinite(y)):
            return -1
        p = self.points[ids]
        d2 = (p[:, 0] - x) ** 2 + (p[:, 1] - y) ** 2
        return int(ids[int(np.argmin(d2))])

    @cached_property
    def voronoi_edges(self) -> np.ndarray:
        return voronoi.voronoi_edges_of(self.points, self.triangles, self.neighbors,
                                        self.edge_markers, self.centres)

    def summary(self) -> dict:
        """Counts and extremes for the status bar and the statistics panel."""
        if not self.n_triangles:
            return {"vertices": len(self.points), "triangles": 0}
        return {
            "vertices": len(self.points),
            "triangles": self.n_triangles,
            "min_angle": float(self.min_angles.min()),
            "mean_min_angle": float(self.min_angles.mean()),
            "max_angle": float(self.max_angles.max()),
            "mean_max_angle": float(self.max_angles.mean()),
            "small_angle": int(np.count_nonzero(self.small_angle_mask)),
            "boundary_obtuse": int(np.count_nonzero(self.boundary_obtuse_mask)),
            "interface_obtuse": int(np.count_nonzero(self.interface_obtuse_mask)),
        }
