"""The mesh in arrays: points, half-edge triangles with twins, markers and regions.

See :mod:`meshcore.topology` for the half-edge conventions. Arrays are allocated with spare
capacity that doubles when full, so refinement inserts points without reallocating each time;
the public properties are views of the live part only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MeshingError


@dataclass(frozen=True)
class Repair:
    """A fix the mesher made to the input, reported to the user."""

    # "duplicate-vertex", "crossing-segments", "vertex-on-segment", "unused-seed", "open-boundary"
    kind: str
    message: str
    x: float
    y: float


class Mesh:
    """A triangulation held in capacity arrays.

    Attributes (raw, with capacity; kernels use these directly):

    - ``_points`` (cap_v, 2) float64, ``_vertex_marker`` (cap_v,) int32,
      ``_vedge`` (cap_v,) int32;
    - ``_tri``, ``_twin``, ``_marker`` (3 * cap_t,) int32; ``_component`` (cap_t,) int32.

    ``_component[t]`` is the triangle's *component*: a connected part of the domain that
    constrained edges bound, numbered from 0. ``region_table[c]`` is component c's material id
    (what :attr:`regions` shows) and ``component_max_area[c]`` its area limit (inf: none), so
    two seeds with the same material id can still ask for different sizes.

    ``region_names`` (material id -> name) and ``marker_names`` (segment marker -> name) hold
    the names given to them, by the geometry it was meshed from or the file it was read
    from; the writers name the rest (:mod:`meshcore.io.names`).
    """

    def __init__(self, points, tri, twin, marker, component, vedge, vertex_marker,
                 n_vertices: int, n_triangles: int, repairs=None, region_table=None,
                 component_max_area=None, vertex_apex=None):
        self._points = points
        self._tri = tri
        self._twin = twin
        self._marker = marker
        self._component = component
        self._vedge = vedge
        self._vertex_marker = vertex_marker
        self.n_vertices = int(n_vertices)
        self.n_triangles = int(n_triangles)
        self.repairs: list[Repair] = list(repairs or [])
        # For a vertex at a narrow input angle (below the refinement's threshold): itself; for
        # a vertex the refinement put on a segment from one: that apex; otherwise -1.
        self._vertex_apex = (np.full(len(points), -1, np.int32) if vertex_apex is None
                             else vertex_apex)
        if region_table is None:
            # Without a table, the values given are material ids: make them components.
            table, inverse = np.unique(component[:n_triangles], return_inverse=True)
            self._component[:n_triangles] = inverse
            region_table = table
        self.region_table = np.asarray(region_table, np.int32)
        if component_max_area is None:
            component_max_area = np.full(len(self.region_table), np.inf)
        self.component_max_area = np.asarray(component_max_area, np.float64)
        self.region_names: dict[int, str] = {}
        self.marker_names: dict[int, str] = {}

    @property
    def region_max_area(self) -> dict[int, float]:
        """The area limit per material id (the smallest of its components'), where one is set."""
        out: dict[int, float] = {}
        ids, areas = self.region_table.tolist(), self.component_max_area.tolist()
        for rid, area in zip(ids, areas):
            if area < np.inf:
                out[rid] = min(area, out.get(rid, np.inf))
        return out

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def empty(cls, cap_v: int, cap_t: int) -> Mesh:
        return cls(
            np.zeros((cap_v, 2)), np.full(3 * cap_t, -1, np.int32),
            np.full(3 * cap_t, -1, np.int32), np.zeros(3 * cap_t, np.int32),
            np.zeros(cap_t, np.int32), np.full(cap_v, -1, np.int32),
            np.zeros(cap_v, np.int32), 0, 0,
        )

    @classmethod
    def from_arrays(cls, points, triangles, regions=None, segments=None, segment_markers=None,
                    vertex_markers=None) -> Mesh:
        """Build a mesh from plain arrays (as read from a mesh file).

        ``triangles`` (n, 3) are reoriented counter-clockwise where needed; ``segments``
        (k, 2) mark constrained edges with ``segment_markers`` (default 1).
        """
        from .kernels import half_edges_by_origin, mark_segments, match_twins
        from .predicates import orient2d_many

        points = np.ascontiguousarray(np.asarray(points, np.float64).reshape(-1, 2))
        triangles = np.array(triangles, np.int32).reshape(-1, 3)
        n_v, n_t = len(points), len(triangles)
        if n_t and (triangles.min() < 0 or triangles.max() >= n_v):
            raise MeshingError("triangle refers to a vertex that does not exist")
        p = points[triangles]
        clockwise = orient2d_many(p[:, 0], p[:, 1], p[:, 2]) < 0
        triangles[clockwise] = triangles[clockwise][:, ::-1]
        tri = triangles.reshape(-1).copy()
        # Counting sorts by vertex, compiled: sorting edge keys took a second per 1e6
        # triangles.
        start, order = half_edges_by_origin(tri, n_v)
        twin = match_twins(tri, start, order)
        marker = np.zeros(3 * n_t, np.int32)
        if segments is not None and len(segments):
            segments = np.ascontiguousarray(np.asarray(segments, np.int64).reshape(-1, 2))
            markers = (np.ones(len(segments), np.int32) if segment_markers is None
                       else np.asarray(segment_markers, np.int32).reshape(-1))
            markers = np.ascontiguousarray(np.where(markers == 0, 1, markers), np.int32)
            if len(segments) and (segments.min() < 0 or segments.max() >= n_v):
                raise MeshingError("segment refers to a vertex that does not exist")
            mark_segments(tri, start, order, segments, markers, marker)
        region = (np.zeros(n_t, np.int32) if regions is None
                  else np.asarray(regions, np.int32).reshape(-1).copy())
        vedge = np.full(n_v, -1, np.int32)
        vedge[tri[::-1]] = np.arange(3 * n_t - 1, -1, -1, dtype=np.int32)
        vm = (np.zeros(n_v, np.int32) if vertex_markers is None
              else np.asarray(vertex_markers, np.int32).reshape(-1).copy())
        return cls(points.copy(), tri, twin, marker, region, vedge, vm, n_v, n_t)

    def copy(self) -> Mesh:
        out = Mesh(self._points.copy(), self._tri.copy(), self._twin.copy(),
                   self._marker.copy(), self._component.copy(), self._vedge.copy(),
                   self._vertex_marker.copy(), self.n_vertices, self.n_triangles, self.repairs,
                   self.region_table.copy(), self.component_max_area.copy(),
                   self._vertex_apex.copy())
        out.region_names = dict(self.region_names)
        out.marker_names = dict(self.marker_names)
        return out

    def take_names(self, geometry) -> None:
        """Name the regions and segment markers as ``geometry`` names them (the first name
        given to a material id, where its seeds name it more than once)."""
        self.region_names = {}
        for region_id, name in zip(geometry.region_ids.tolist(), geometry.region_names):
            if name:
                self.region_names.setdefault(int(region_id), name)
        self.marker_names = dict(geometry.marker_names)

    def reserve(self, n_vertices: int, n_triangles: int) -> None:
        """Make room for at least this many vertices and triangles (capacity doubles)."""
        cap_v = len(self._points)
        if n_vertices > cap_v:
            new = max(n_vertices, 2 * cap_v)
            self._points = _grown(self._points, new, 0.0)
            self._vedge = _grown(self._vedge, new, -1)
            self._vertex_marker = _grown(self._vertex_marker, new, 0)
            self._vertex_apex = _grown(self._vertex_apex, new, -1)
        cap_t = len(self._component)
        if n_triangles > cap_t:
            new = max(n_triangles, 2 * cap_t)
            self._tri = _grown(self._tri, 3 * new, -1)
            self._twin = _grown(self._twin, 3 * new, -1)
            self._marker = _grown(self._marker, 3 * new, 0)
            self._component = _grown(self._component, new, 0)

    # -- public views ---------------------------------------------------------------------
    @property
    def points(self) -> np.ndarray:
        return self._points[: self.n_vertices]

    @property
    def triangles(self) -> np.ndarray:
        return self._tri[: 3 * self.n_triangles].reshape(-1, 3)

    @property
    def regions(self) -> np.ndarray:
        """(n_triangles,) int32 material id per triangle."""
        return self.region_table[self._component[: self.n_triangles]]

    @property
    def components(self) -> np.ndarray:
        """(n_triangles,) int32 component (connected region between constraints) per triangle."""
        return self._component[: self.n_triangles]

    @property
    def vertex_apex(self) -> np.ndarray:
        """(n_vertices,) int32: the narrow input angle's apex a vertex belongs to, or -1."""
        return self._vertex_apex[: self.n_vertices]

    @property
    def vertex_markers(self) -> np.ndarray:
        return self._vertex_marker[: self.n_vertices]

    @property
    def twins(self) -> np.ndarray:
        return self._twin[: 3 * self.n_triangles]

    @property
    def markers(self) -> np.ndarray:
        """(3 * n_triangles,) int32 marker per half-edge."""
        return self._marker[: 3 * self.n_triangles]

    def triangle_edge_markers(self) -> np.ndarray:
        return self.markers.reshape(-1, 3)

    def neighbors(self) -> np.ndarray:
        twin = self.twins
        return np.where(twin >= 0, twin // 3, -1).reshape(-1, 3).astype(np.int32)

    def _segment_half_edges(self) -> np.ndarray:
        """One half-edge per constrained edge: the one with no twin or the lower-numbered."""
        e = np.arange(3 * self.n_triangles)
        twin = self.twins
        return np.flatnonzero((self.markers != 0) & ((twin < 0) | (e < twin)))

    @property
    def segments(self) -> np.ndarray:
        e = self._segment_half_edges()
        tri = self._tri
        nxt = np.where(e % 3 == 2, e - 2, e + 1)
        return np.stack([tri[e], tri[nxt]], axis=1).astype(np.int32)

    def segments_with_markers(self) -> tuple[np.ndarray, np.ndarray]:
        """(:attr:`segments`, :attr:`segment_markers`) from one scan of the half-edges."""
        e = self._segment_half_edges()
        tri = self._tri
        nxt = np.where(e % 3 == 2, e - 2, e + 1)
        return (np.stack([tri[e], tri[nxt]], axis=1).astype(np.int32),
                self.markers[e].astype(np.int32))

    @property
    def segment_markers(self) -> np.ndarray:
        return self.markers[self._segment_half_edges()].astype(np.int32)

    @property
    def n_segments(self) -> int:
        return len(self._segment_half_edges())

    def area(self) -> float:
        p = self.points[self.triangles]
        d1 = p[:, 1] - p[:, 0]
        d2 = p[:, 2] - p[:, 0]
        return float(0.5 * np.sum(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))

    # -- checks ---------------------------------------------------------------------------
    def validate(self) -> None:
        """Check every structural invariant; raise :class:`MeshingError` on the first broken.

        Orientation is tested with the exact predicate. Delaunay properties are not checked
        here (tests check them exactly, see tests/meshcheck.py).
        """
        from .predicates import orient2d_many

        n_v, n_t = self.n_vertices, self.n_triangles
        tri, twin, marker = self._tri[: 3 * n_t], self.twins, self.markers
        if n_t == 0:
            return
        if tri.min() < 0 or tri.max() >= n_v:
            raise MeshingError("a triangle refers to a vertex out of range")
        t3 = tri.reshape(-1, 3)
        if ((t3[:, 0] == t3[:, 1]) | (t3[:, 1] == t3[:, 2]) | (t3[:, 0] == t3[:, 2])).any():
            raise MeshingError("a triangle repeats a vertex")
        p = self.points[t3]
        bad = np.flatnonzero(orient2d_many(p[:, 0], p[:, 1], p[:, 2]) <= 0)
        if len(bad):
            raise MeshingError(f"triangle {bad[0]} is not counter-clockwise")
        e = np.arange(3 * n_t)
        nxt = np.where(e % 3 == 2, e - 2, e + 1)
        has = twin >= 0
        if (twin[has] >= 3 * n_t).any():
            raise MeshingError("a twin index is out of range")
        if (twin[twin[has]] != e[has]).any():
            raise MeshingError("twins are not symmetric")
        if (tri[twin[has]] != tri[nxt[has]]).any() or (tri[nxt[twin[has]]] != tri[e[has]]).any():
            raise MeshingError("twin half-edges do not join the same two vertices")
        if (marker[twin[has]] != marker[has]).any():
            raise MeshingError("markers differ on the two sides of an edge")
        if (marker[~has] == 0).any():
            raise MeshingError("an edge on the boundary is not constrained")
        free = has & (marker == 0)
        reg = self.components
        if (reg[e[free] // 3] != reg[twin[free] // 3]).any():
            raise MeshingError("a free edge separates two regions")
        keys = _edge_keys(tri, n_v)
        _, counts = np.unique(keys, return_counts=True)
        if (counts > 2).any():
            raise MeshingError("an edge belongs to more than two triangles")
        if (counts == 2).sum() != has.sum() // 2:
            raise MeshingError("an interior edge is missing its twin")
        used = np.zeros(n_v, bool)
        used[tri] = True
        if not used.all():
            raise MeshingError(f"vertex {np.flatnonzero(~used)[0]} is in no triangle")
        ve = self._vedge[:n_v]
        if ((ve < 0).any() or (ve >= 3 * n_t).any()
                or (tri[np.maximum(ve, 0)] != np.arange(n_v)).any()):
            raise MeshingError("the vertex-to-half-edge map is stale")
        pts = self.points
        order = np.lexsort((pts[:, 1], pts[:, 0]))
        sp = pts[order]
        if len(sp) > 1 and ((sp[1:] == sp[:-1]).all(axis=1)).any():
            raise MeshingError("two vertices coincide")


def _grown(a: np.ndarray, n: int, fill) -> np.ndarray:
    b = np.full((n, *a.shape[1:]), fill, dtype=a.dtype)
    b[: len(a)] = a
    return b


def _edge_keys(tri: np.ndarray, n_v: int) -> np.ndarray:
    e = np.arange(len(tri))
    nxt = np.where(e % 3 == 2, e - 2, e + 1)
    u = tri.astype(np.int64)
    w = tri[nxt].astype(np.int64)
    return np.minimum(u, w) * n_v + np.maximum(u, w)

