"""Everything the views draw about one mesh, computed once, in bulk, from numpy arrays.

Angles, the edge list, the triangles below the angle threshold, the triangles obtuse opposite a
boundary or interface edge, the circumcentres and where they fall. Views take their arrays
from here; nothing loops over triangles in Python.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from meshcore import quality, voronoi


class MeshData:
    """Display arrays of a mesh (the meshcore.mesh.Mesh read-only API)."""

    def __init__(self, mesh, angle_threshold: float = 30.0):
        self.mesh = mesh
        self.angle_threshold = float(angle_threshold)
        self.points = np.asarray(mesh.points, dtype=np.float64)
        self.triangles = np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)
        self.regions = np.asarray(mesh.regions).reshape(-1)
        self.neighbors = np.asarray(mesh.neighbors(), dtype=np.int64).reshape(-1, 3)
        self.edge_markers = np.asarray(mesh.triangle_edge_markers()).reshape(-1, 3)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    @cached_property
    def angles(self) -> np.ndarray:
        return quality.triangle_angles(self.points, self.triangles)

    @cached_property
    def min_angles(self) -> np.ndarray:
        return self.angles.min(axis=1) if self.n_triangles else np.zeros(0)

    @cached_property
    def max_angles(self) -> np.ndarray:
        return self.angles.max(axis=1) if self.n_triangles else np.zeros(0)

    @cached_property
    def edges(self) -> np.ndarray:
        """(n_edges, 2) vertex pairs, each edge once."""
        t = np.arange(self.n_triangles)[:, None]
        once = (self.neighbors < 0) | (t < self.neighbors)
        t_once, k_once = np.nonzero(once)
        return np.stack([self.triangles[t_once, k_once],
                         self.triangles[t_once, (k_once + 1) % 3]], axis=1)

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
    def _obtuse_opposite(self) -> np.ndarray:
        """(n_triangles, 3) bool: the angle opposite edge k (at vertex k + 2) is obtuse."""
        return quality.obtuse_corners(self.points, self.triangles)[:, [2, 0, 1]]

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

    @cached_property
    def centres(self) -> np.ndarray:
        return voronoi.circumcentres(self.points, self.triangles)

    @cached_property
    def locator(self) -> voronoi.TriangleLocator:
        return voronoi.TriangleLocator(self.points, self.triangles)

    @cached_property
    def boundary_centres(self) -> voronoi.BoundaryCentres:
        return voronoi.boundary_centres_of(self.points, self.triangles, self.regions,
                                           self.edge_markers, self.locator)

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
