"""The edited geometry: :class:`GeometryState` and the edits, with no Qt.

:class:`GeometryState` is an immutable snapshot of everything the user edits: vertices,
segments (each with a kind: outer boundary, hole boundary or interface, and a marker), hole
seeds and region seeds. Each edit is a pure function from one state to the next, so the undo
history (app.model.history) keeps states, and undo and redo are exact and cheap at editor
sizes.

:meth:`GeometryState.to_geometry` and :func:`state_from_geometry` convert to and from
:class:`meshcore.geometry.Geometry`, the type meshing and the file readers and writers use.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from meshcore.geometry import Geometry
from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY

from . import geom_ops

KIND_NAMES = {OUTER_BOUNDARY: "outer boundary", HOLE_BOUNDARY: "hole boundary",
              INTERFACE: "interface"}
KIND_BY_NAME = {"outer": OUTER_BOUNDARY, "hole": HOLE_BOUNDARY, "interface": INTERFACE}
# Markers given to newly drawn segments, by kind (Triangle's convention: 1 on the boundary).
DEFAULT_MARKERS = {OUTER_BOUNDARY: 1, HOLE_BOUNDARY: 2, INTERFACE: 3}
# Problems of the outlines (meshcore.checks kinds) that meshing heals: the planar
# arrangement splits crossings and overlaps, and merges points closer than its tolerance.
HEALED_PROBLEMS = frozenset({"crossing-segments", "overlapping-segments", "vertex-on-segment",
                             "duplicate-vertex", "zero-length-segment"})
# The problem kind (and so the short label on the canvas) of each repair of the outlines.
REPAIR_PROBLEM_KIND = {"crossing": "crossing-segments", "self-crossing": "crossing-segments",
                       "vertex-near-edge": "vertex-on-segment", "zero-length":
                       "zero-length-segment"}
# Region colours by material id (id modulo the length); none is close to the highlight
# colours (yellow: small angles, red: boundary-obtuse, purple: interface-obtuse).
REGION_PALETTE = ["#cdb4db", "#8ecae6", "#b5e48c", "#f4a3c0", "#a0c4ff", "#ffd6a5",
                  "#caffbf", "#bde0fe", "#e9c46a", "#d4a373"]


def _f(a, cols=2):
    return np.asarray(a, dtype=np.float64).reshape(-1, cols) if cols else np.asarray(
        a, dtype=np.float64).reshape(-1)


def _i(a, cols=2, dtype=np.int64):
    return np.asarray(a, dtype=dtype).reshape(-1, cols) if cols else np.asarray(
        a, dtype=dtype).reshape(-1)


@dataclass(frozen=True)
class GeometryState:
    """One snapshot of the edited geometry. Never mutate the arrays; build a new state.

    vertices (n, 2) float64; vertex_markers (n,) int32; vertex_attributes (n, k) float64;
    segments (m, 2) int64; segment_kinds (m,) int8; segment_markers (m,) int32;
    holes (h, 2) float64; region_points (r, 2) float64, region_ids (r,) int64,
    region_max_areas (r,) float64, region_names / region_colors tuples of str;
    marker_names ((marker, name), ...) sorted by marker: the names of segment groups
    (contacts, interfaces; see app/contacts.py).
    """

    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    segment_kinds: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int8))
    segment_markers: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    vertex_markers: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    vertex_attributes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    holes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    region_max_areas: np.ndarray = field(default_factory=lambda: np.zeros(0))
    region_names: tuple[str, ...] = ()
    region_colors: tuple[str, ...] = ()
    name: str = ""
    marker_names: tuple[tuple[int, str], ...] = ()

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def is_empty(self) -> bool:
        return not (len(self.vertices) or len(self.holes) or len(self.region_points))

    def bounds(self) -> tuple[float, float, float, float] | None:
        pts = np.concatenate([self.vertices, self.holes, self.region_points])
        if not len(pts):
            return None
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def region_color(self, i: int) -> str:
        c = self.region_colors[i] if i < len(self.region_colors) else ""
        return c or REGION_PALETTE[int(self.region_ids[i]) % len(REGION_PALETTE)]

    def color_for_region_id(self, region_id: int) -> str:
        hits = np.flatnonzero(self.region_ids == region_id)
        if len(hits):
            return self.region_color(int(hits[0]))
        return REGION_PALETTE[int(region_id) % len(REGION_PALETTE)]

    def to_geometry(self) -> Geometry:
        """The geometry as drawn (what is saved)."""
        return Geometry(
            vertices=self.vertices.copy(), segments=self.segments.copy(),
            segment_markers=self.segment_markers.copy(), holes=self.holes.copy(),
            region_points=self.region_points.copy(), region_ids=self.region_ids.copy(),
            region_max_areas=self.region_max_areas.copy(),
            vertex_markers=self.vertex_markers.copy(),
            vertex_attributes=self.vertex_attributes.copy(),
            region_names=list(self.region_names), region_colors=list(self.region_colors),
            name=self.name, marker_names=dict(self.marker_names))

    def geometry_to_mesh(self) -> Geometry:
        """The geometry to mesh: the outlines healed into a planar arrangement
        (:func:`meshcore.arrangement.heal_graph`) where they cross or touch between vertices,
        so that outer boundaries drawn over each other mesh as their union."""
        return self.healed_geometry()[0]

    def _healed(self):
        if self.n_segments and np.isfinite(self.vertices).all():
            from meshcore.arrangement import heal_graph

            return heal_graph(self.vertices, self.segments, self.segment_markers)
        return self.vertices, self.segments, self.segment_markers, []

    def outline_repairs(self) -> list:
        """The repairs meshing will make to the outlines (crossings split, ...), each with
        its position: what the problems view marks."""
        return self._healed()[3]

    def healed_geometry(self):
        """(the geometry to mesh, the repairs made to the outlines, with their positions)."""
        vertices, segments, markers, repairs = self._healed()
        same = len(vertices) == self.n_vertices and np.array_equal(vertices, self.vertices)
        # Vertex markers and attributes belong to the vertices drawn; healing keeps every
        # vertex drawn (merging only ones closer than the tolerance), so carry them over by
        # position and give new vertices zeros.
        if same:
            vertex_markers, attributes = self.vertex_markers.copy(), \
                self.vertex_attributes.copy()
        else:
            vertex_markers = np.zeros(len(vertices), np.int32)
            attributes = np.zeros((len(vertices), self.vertex_attributes.shape[1]))
            lookup = {tuple(p): i for i, p in enumerate(self.vertices.tolist())}
            for j, p in enumerate(vertices.tolist()):
                i = lookup.get(tuple(p))
                if i is not None:
                    vertex_markers[j] = self.vertex_markers[i]
                    attributes[j] = self.vertex_attributes[i]
        geometry = Geometry(
            vertices=np.array(vertices, copy=True), segments=np.array(segments, copy=True),
            segment_markers=np.array(markers, copy=True), holes=self.holes.copy(),
            region_points=self.region_points.copy(), region_ids=self.region_ids.copy(),
            region_max_areas=self.region_max_areas.copy(), vertex_markers=vertex_markers,
            vertex_attributes=attributes,
            region_names=list(self.region_names), region_colors=list(self.region_colors),
            name=self.name)
        return geometry, repairs

    # -- serialisation of the recovery file (app-internal; keeps the segment kinds) --------
    def to_json(self) -> dict:
        return {
            "format": "leppmesh-recovery", "version": 1, "name": self.name,
            "vertices": self.vertices.tolist(), "segments": self.segments.tolist(),
            "segment_kinds": self.segment_kinds.tolist(),
            "segment_markers": self.segment_markers.tolist(),
            "vertex_markers": self.vertex_markers.tolist(),
            "vertex_attributes": self.vertex_attributes.tolist(),
            "holes": self.holes.tolist(), "region_points": self.region_points.tolist(),
            "region_ids": self.region_ids.tolist(),
            "region_max_areas": self.region_max_areas.tolist(),
            "region_names": list(self.region_names), "region_colors": list(self.region_colors),
            "marker_names": [list(item) for item in self.marker_names],
        }

    @classmethod
    def from_json(cls, data: dict) -> GeometryState:
        n = len(data.get("vertices", []))
        attrs = np.asarray(data.get("vertex_attributes") or np.zeros((n, 0)), np.float64)
        return cls(
            vertices=_f(data.get("vertices", [])), segments=_i(data.get("segments", [])),
            segment_kinds=_i(data.get("segment_kinds", []), 0, np.int8),
            segment_markers=_i(data.get("segment_markers", []), 0, np.int32),
            vertex_markers=_i(data.get("vertex_markers", [0] * n), 0, np.int32),
            vertex_attributes=attrs.reshape(n, -1),
            holes=_f(data.get("holes", [])), region_points=_f(data.get("region_points", [])),
            region_ids=_i(data.get("region_ids", []), 0),
            region_max_areas=_f(data.get("region_max_areas", []), 0),
            region_names=tuple(data.get("region_names", [])),
            region_colors=tuple(data.get("region_colors", [])),
            name=data.get("name", ""),
            marker_names=tuple((int(m), str(n)) for m, n in data.get("marker_names", [])))


def state_from_geometry(geometry: Geometry, kinds: np.ndarray | None = None) -> GeometryState:
    """The editable state of a geometry; segment kinds are inferred unless given."""
    if kinds is None:
        kinds = infer_segment_kinds(geometry)
    r = len(geometry.region_points)
    return GeometryState(
        vertices=geometry.vertices.copy(), segments=geometry.segments.copy(),
        segment_kinds=np.asarray(kinds, np.int8).copy(),
        segment_markers=geometry.segment_markers.copy(),
        vertex_markers=geometry.vertex_markers.copy(),
        vertex_attributes=geometry.vertex_attributes.copy(), holes=geometry.holes.copy(),
        region_points=geometry.region_points.copy(), region_ids=geometry.region_ids.copy(),
        region_max_areas=geometry.region_max_areas.copy(),
        region_names=tuple(geometry.region_names or [""] * r),
        region_colors=tuple(geometry.region_colors or [""] * r), name=geometry.name,
        marker_names=tuple(sorted(geometry.marker_names.items())))


def infer_segment_kinds(geometry: Geometry) -> np.ndarray:
    """(m,) int8 kind of each segment of a geometry read from a file.

    Files store segments without saying which bound the domain. Mesh the geometry as given
    (a constrained Delaunay triangulation, no refinement) and look on both sides of each
    segment's midpoint: domain on both sides is an interface; on one side, a boundary, of a
    hole when the outside is a hole's area, else the outer boundary. Without a mesh (bad
    geometry), closed loops around a hole seed are hole boundaries, the loop with the
    leftmost vertex the outer boundary, everything else an interface.
    """
    m = geometry.n_segments
    if m == 0:
        return np.zeros(0, np.int8)
    v, s = geometry.vertices, geometry.segments
    a, b = v[s[:, 0]], v[s[:, 1]]
    mid = 0.5 * (a + b)
    d = b - a
    length = np.hypot(*d.T)
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.maximum(length, 1e-300)[:, None]
    offset = 1e-4 * length[:, None]
    try:
        from meshcore import triangulate
        from meshcore.voronoi import TriangleLocator, triangle_edge_kinds

        mesh = triangulate(geometry)
        edge_kinds = triangle_edge_kinds(mesh)
        locator = TriangleLocator(mesh.points, mesh.triangles)
        left = locator.locate(mid + offset * normal)
        right = locator.locate(mid - offset * normal)
    except Exception:  # noqa: BLE001 - any failure means: fall back to the topology guess
        return _guess_kinds_without_mesh(geometry)
    kinds = np.full(m, INTERFACE, np.int8)
    # A boundary segment: the domain on one side only. Its kind is that of the mesh's rim
    # edge the segment lies on, in the triangle on the domain side.
    inside = np.where(left >= 0, left, right)
    one_side = (left >= 0) ^ (right >= 0)
    pts, tri = mesh.points, mesh.triangles
    for i in np.flatnonzero(one_side):
        t = inside[i]
        ea, eb = pts[tri[t]], pts[tri[t, [1, 2, 0]]]
        dist, _, _ = geom_ops.project_on_segments(mid[i, 0], mid[i, 1], ea, eb)
        k = int(np.argmin(dist))
        kinds[i] = HOLE_BOUNDARY if edge_kinds[t, k] == HOLE_BOUNDARY else OUTER_BOUNDARY
    return kinds


def _guess_kinds_without_mesh(geometry: Geometry) -> np.ndarray:
    m = geometry.n_segments
    kinds = np.full(m, INTERFACE, np.int8)
    v, s = geometry.vertices, geometry.segments
    loops = _closed_loops(s, len(v))
    leftmost = int(np.argmin(v[:, 0])) if len(v) else -1
    for loop in loops:
        if leftmost in set(s[loop].ravel().tolist()):
            kinds[loop] = OUTER_BOUNDARY
            continue
        poly = _loop_polygon(s[loop], v)
        if poly is not None and any(geom_ops.point_in_polygon(h[0], h[1], poly)
                                    for h in geometry.holes):
            kinds[loop] = HOLE_BOUNDARY
    return kinds


def _closed_loops(s: np.ndarray, n: int) -> list[np.ndarray]:
    """Connected groups of segments in which every vertex has degree two (simple loops)."""
    degree = np.bincount(s.ravel(), minlength=n)
    parent = list(range(n))

    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in s.tolist():
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for i, (a, _b) in enumerate(s.tolist()):
        groups.setdefault(root(a), []).append(i)
    loops = []
    for segs in groups.values():
        verts = np.unique(s[segs].ravel())
        if (degree[verts] == 2).all() and len(segs) >= 3:
            loops.append(np.array(segs))
    return loops


def _loop_polygon(loop_segments: np.ndarray, v: np.ndarray) -> np.ndarray | None:
    nxt: dict[int, list[int]] = {}
    for a, b in loop_segments.tolist():
        nxt.setdefault(a, []).append(b)
        nxt.setdefault(b, []).append(a)
    start = int(loop_segments[0, 0])
    order, prev, cur = [start], -1, start
    for _ in range(len(loop_segments)):
        options = [w for w in nxt[cur] if w != prev]
        if not options:
            return None
        prev, cur = cur, options[0]
        if cur == start:
            break
        order.append(cur)
    return v[order]


# -- edits: pure functions from state to state ---------------------------------------------

def _vertex_ids_for(state: GeometryState, points: np.ndarray):
    """Indices of points (k, 2) in a state where new vertices are appended; a point equal to
    an existing vertex (as snapping makes it) reuses that vertex."""
    ids = np.empty(len(points), np.int64)
    new_points: list[np.ndarray] = []
    n = state.n_vertices
    for i, p in enumerate(points):
        hit = np.flatnonzero((state.vertices == p).all(axis=1)) if n else np.zeros(0, int)
        if len(hit):
            ids[i] = hit[0]
            continue
        for j, q in enumerate(new_points):
            if (q == p).all():
                ids[i] = n + j
                break
        else:
            ids[i] = n + len(new_points)
            new_points.append(p)
    return ids, np.array(new_points, np.float64).reshape(-1, 2)


def add_polyline(state: GeometryState, points, kind: int, closed: bool) -> GeometryState:
    """Add a polyline (closed: a polygon) of segments of one kind; a hole also gets its seed."""
    pts = _f(points)
    ids, new = _vertex_ids_for(state, pts)
    keep = np.r_[True, ids[1:] != ids[:-1]]
    ids = ids[keep]
    if closed and len(ids) > 1 and ids[0] == ids[-1]:
        ids = ids[:-1]
    pairs = np.stack([ids[:-1], ids[1:]], axis=1)
    if closed and len(ids) >= 3:
        pairs = np.vstack([pairs, [[ids[-1], ids[0]]]])
    first_new = state.n_vertices
    state = _append_vertices(state, new)
    # A point snapped onto a segment (between its ends) splits it there: a T-junction drawn
    # on purpose, not a problem to report.
    for v in range(first_new, state.n_vertices):
        s = _segment_under(state, state.vertices[v])
        if s >= 0:
            state = _split_segment(state, s, v)
    k = len(pairs)
    state = replace(
        state,
        segments=np.vstack([state.segments, pairs]).astype(np.int64),
        segment_kinds=np.r_[state.segment_kinds, np.full(k, kind, np.int8)].astype(np.int8),
        segment_markers=np.r_[state.segment_markers,
                              np.full(k, DEFAULT_MARKERS[kind], np.int32)].astype(np.int32))
    if kind == HOLE_BOUNDARY and closed and len(ids) >= 3:
        seed = geom_ops.interior_point(state.vertices[ids])
        state = add_hole(state, *seed)
    return state


def _append_vertices(state: GeometryState, new: np.ndarray) -> GeometryState:
    k = len(new)
    if not k:
        return state
    attrs = state.vertex_attributes
    return replace(
        state, vertices=np.vstack([state.vertices, new]),
        vertex_markers=np.r_[state.vertex_markers, np.zeros(k, np.int32)].astype(np.int32),
        vertex_attributes=np.vstack([attrs, np.zeros((k, attrs.shape[1]))]))


def add_hole(state: GeometryState, x: float, y: float) -> GeometryState:
    return replace(state, holes=np.vstack([state.holes, [[x, y]]]))


def add_region(state: GeometryState, x: float, y: float, region_id: int, name: str = "",
               color: str = "", max_area: float = 0.0) -> GeometryState:
    return replace(
        state, region_points=np.vstack([state.region_points, [[x, y]]]),
        region_ids=np.r_[state.region_ids, [region_id]].astype(np.int64),
        region_max_areas=np.r_[state.region_max_areas, [max_area]].astype(np.float64),
        region_names=(*state.region_names, name), region_colors=(*state.region_colors, color))


def edit_region(state: GeometryState, i: int, region_id: int, name: str, color: str,
                max_area: float) -> GeometryState:
    ids = state.region_ids.copy()
    ids[i] = region_id
    areas = state.region_max_areas.copy()
    areas[i] = max_area
    names = list(state.region_names)
    names[i] = name
    colors = list(state.region_colors)
    colors[i] = color
    return replace(state, region_ids=ids, region_max_areas=areas, region_names=tuple(names),
                   region_colors=tuple(colors))


def next_region_id(state: GeometryState) -> int:
    return int(state.region_ids.max()) + 1 if len(state.region_ids) else 1


def move_items(state: GeometryState, items, dx: float, dy: float,
               base: GeometryState | None = None) -> GeometryState:
    """Move vertices, hole seeds and region seeds by (dx, dy) from their place in ``base``.

    items: iterable of (kind, index) with kind "vertex", "hole" or "region".
    """
    base = base or state
    vertices, holes, regions = state.vertices.copy(), state.holes.copy(), \
        state.region_points.copy()
    delta = np.array([dx, dy])
    for kind, i in items:
        if kind == "vertex":
            vertices[i] = base.vertices[i] + delta
        elif kind == "hole":
            holes[i] = base.holes[i] + delta
        elif kind == "region":
            regions[i] = base.region_points[i] + delta
    return replace(state, vertices=vertices, holes=holes, region_points=regions)


def set_vertex(state: GeometryState, v: int, x: float, y: float) -> GeometryState:
    vertices = state.vertices.copy()
    vertices[v] = (x, y)
    return replace(state, vertices=vertices)


def set_segment_marker(state: GeometryState, s: int, marker: int) -> GeometryState:
    markers = state.segment_markers.copy()
    markers[s] = marker
    return replace(state, segment_markers=markers)


def _on_segment_tolerance(state: GeometryState) -> float:
    """The distance under which a point counts as on a segment: that of the problem checks
    (1e-10 of the geometry's size), so a point split in is never reported as on it."""
    v = state.vertices
    extent = float(np.max(v.max(axis=0) - v.min(axis=0)))
    return 1e-10 * max(extent, float(np.abs(v).max()), 1e-300)


def _segment_under(state: GeometryState, point: np.ndarray) -> int:
    """The segment whose inside (not its ends) the point lies on, or -1."""
    if not state.n_segments:
        return -1
    a = state.vertices[state.segments[:, 0]]
    b = state.vertices[state.segments[:, 1]]
    distance, u, _ = geom_ops.project_on_segments(point[0], point[1], a, b)
    at_end = (a == point).all(axis=1) | (b == point).all(axis=1)
    hits = np.flatnonzero((distance <= _on_segment_tolerance(state)) & (u > 0) & (u < 1)
                          & ~at_end)
    return int(hits[np.argmin(distance[hits])]) if len(hits) else -1


def _split_segment(state: GeometryState, s: int, v: int) -> GeometryState:
    """Segment s becomes two, through vertex v, with its kind and marker."""
    a, b = state.segments[s]
    segments = state.segments.copy()
    segments[s] = (a, v)
    segments = np.insert(segments, s + 1, (v, b), axis=0)
    kinds = np.insert(state.segment_kinds, s + 1, state.segment_kinds[s])
    markers = np.insert(state.segment_markers, s + 1, state.segment_markers[s])
    return replace(state, segments=segments, segment_kinds=kinds, segment_markers=markers)


def insert_vertex(state: GeometryState, s: int, x: float, y: float) -> GeometryState:
    """Split segment s at (x, y) into two segments of the same kind and marker. A vertex
    already there (an interface's end snapped onto the segment) is used, not doubled."""
    point = np.array([x, y], np.float64)
    tolerance = _on_segment_tolerance(state) if state.n_vertices else 0.0
    if state.n_vertices:
        distance = np.hypot(*(state.vertices - point).T)
        near = int(np.argmin(distance))
        if distance[near] <= tolerance and near not in state.segments[s]:
            return _split_segment(state, s, near)
    state = _append_vertices(state, np.array([[x, y]]))
    return _split_segment(state, s, state.n_vertices - 1)


def delete_items(state: GeometryState, vertices=(), segments=(), holes=(),
                 regions=()) -> GeometryState:
    """Delete vertices (with every segment touching them), segments and seeds; a vertex left
    without segments by deleting segments stays (it may be a deliberate interior point)."""
    vertices = np.asarray(sorted(set(vertices)), np.int64)
    seg_del = np.zeros(state.n_segments, bool)
    seg_del[list(set(segments))] = True
    if len(vertices) and state.n_segments:
        seg_del |= np.isin(state.segments, vertices).any(axis=1)
    keep_v = np.ones(state.n_vertices, bool)
    keep_v[vertices] = False
    new_index = np.cumsum(keep_v) - 1
    segs = new_index[state.segments[~seg_del]].reshape(-1, 2)
    keep_h = np.ones(len(state.holes), bool)
    keep_h[list(set(holes))] = False
    keep_r = np.ones(len(state.region_points), bool)
    keep_r[list(set(regions))] = False
    return replace(
        state, vertices=state.vertices[keep_v], vertex_markers=state.vertex_markers[keep_v],
        vertex_attributes=state.vertex_attributes[keep_v], segments=segs.astype(np.int64),
        segment_kinds=state.segment_kinds[~seg_del],
        segment_markers=state.segment_markers[~seg_del], holes=state.holes[keep_h],
        region_points=state.region_points[keep_r], region_ids=state.region_ids[keep_r],
        region_max_areas=state.region_max_areas[keep_r],
        region_names=tuple(n for n, k in zip(state.region_names, keep_r, strict=True) if k),
        region_colors=tuple(c for c, k in zip(state.region_colors, keep_r, strict=True) if k))
