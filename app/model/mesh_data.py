"""Everything the views draw about one mesh, computed once, in bulk, from numpy arrays.

Angles, the edge list, the triangles below the angle threshold, the triangles obtuse opposite a
boundary or interface edge, the circumcentres and where they fall, the control volumes (boxes)
of the vertices. Views take their arrays from here; nothing loops over triangles in Python.

A MeshData is a snapshot: it copies the arrays it reads, so the mesh it came from may go on
changing (a refinement running in a worker thread) while the views still draw this one.
After a refinement step, :meth:`MeshData.after_change` makes the next snapshot from the one
before and the step's record of the triangles it made or changed: only those rows (and the
neighbours' links) are recomputed, in place (the snapshot before is used up), and the result
equals a snapshot made from scratch (tests/app/test_incremental_redraw.py).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from meshcore import quality, voronoi
from meshcore.control_volumes import ControlVolumes, control_volumes, corner_quads
from meshcore.quality import OBTUSE_TOLERANCE

# Above this many (queries x rim edges) the point-in-domain test hands over to the grid locator.
RAY_CAST_LIMIT = 4_000_000
# A point within this fraction of a rim edge's length from it counts as on the rim (the
# tolerance of meshcore.voronoi.TriangleLocator).
ON_RIM_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MeshChange:
    """What one refinement step (or its undo) changed: the states before and after (keys the
    stepper gives them) and every triangle slot whose corners differ between the two."""

    from_key: object
    to_key: object
    triangles: np.ndarray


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

    # Who made this snapshot, and of what state (see after_change); None: unknown.
    key = None
    # (weak reference to the previous MeshData, triangles changed since it, bounds) when made
    # by after_change.
    changed_from = None

    def __init__(self, mesh, angle_threshold: float = 30.0):
        self.angle_threshold = float(angle_threshold)
        # The per-triangle and per-vertex arrays lie in storage with room to grow (the
        # buffers after_change patches in place): the first step or Back from this snapshot
        # copies none of them.
        buffers = self.__dict__.setdefault("_buffers", {})
        self.points = _with_room(buffers, "points", mesh.points, np.float64)
        self.triangles = _with_room(buffers, "triangles",
                                    np.asarray(mesh.triangles).reshape(-1, 3), np.int64)
        twins = _with_room(buffers, "twins", np.asarray(mesh.twins).reshape(-1, 3), np.int32)
        self.twins = twins.reshape(-1)
        self.regions = _with_room(buffers, "regions", np.asarray(mesh.regions).reshape(-1))
        self.edge_markers = _with_room(buffers, "edge_markers",
                                       np.asarray(mesh.triangle_edge_markers()).reshape(-1, 3))
        self.neighbors = _with_room(buffers, "neighbors",
                                    np.where(twins >= 0, twins // 3, -1))
        self.vertex_apex = _vertex_apex(mesh)
        # Who made this snapshot, and of what state (see after_change); None: unknown.
        self.key = None
        # (weak reference to the previous MeshData, triangles changed since it) when made by
        # after_change (weak: a chain of snapshots must not keep every earlier one alive).
        self.changed_from: tuple[weakref.ref, np.ndarray, tuple | None] | None = None

    @classmethod
    def deferred(cls, mesh, angle_threshold: float = 30.0) -> MeshData:
        """A MeshData of ``mesh`` whose arrays are copied later, by :meth:`build` (app.prepare
        calls it in a worker thread: at 1e6 triangles the copies are most of what a new mesh
        costs the GUI thread). Reading an array before that waits for it. ``mesh`` must not
        change meanwhile (a meshing result; not a refiner's mesh)."""
        import threading

        data = cls.__new__(cls)
        data.__dict__["_pending_build"] = (threading.Event(), mesh, float(angle_threshold))
        data.angle_threshold = float(angle_threshold)
        return data

    def build(self) -> None:
        """Copy the arrays of a deferred MeshData (nothing for one made whole)."""
        pending = self.__dict__.get("_pending_build")
        if pending is None or pending[0].is_set():
            return
        try:
            self.__init__(pending[1], pending[2])
        finally:
            pending[0].set()

    def compute(self, *names: str) -> None:
        """Compute these cached arrays, in this order (each after those it reads), without
        the lock a cached_property takes (Python 3.11's is one per name for every instance:
        a worker thread computing one for a new mesh would stall the GUI thread asking the
        same name of another). For app.prepare's worker threads; a value already there is
        kept."""
        cache = self.__dict__
        for name in names:
            if name not in cache:
                value = type(self).__dict__[name].func(self)
                cache.setdefault(name, value)

    def __getattr__(self, name):
        # Only reached for what is not set: the arrays of a deferred MeshData being built.
        pending = self.__dict__.get("_pending_build")
        if pending is None or name.startswith("__"):
            raise AttributeError(name)
        pending[0].wait()
        return object.__getattribute__(self, name)

    @classmethod
    def after_change(cls, previous: MeshData | None, mesh, change,
                     angle_threshold: float = 30.0) -> MeshData:
        """The MeshData of ``mesh``, computed from ``previous`` where that is the snapshot of
        the state ``change`` started from: only the rows of the triangles the change made or
        altered are recomputed (a refinement step changes a handful of them).

        ``change`` has ``from_key``, ``to_key`` (the states before and after, whatever the
        caller uses to name them) and ``triangles``: every triangle slot whose corners differ
        between the two meshes (a step's ``new_triangles``; for an undone step, the same list,
        slots past the end included). With no change, or one that does not start from
        ``previous``, a MeshData is built from scratch. Either way the result's ``key`` is
        ``change.to_key``, and a derived one has ``changed_from = (weakref.ref(previous),
        triangles, the bounds those triangle slots covered in previous)``.
        The result equals ``MeshData(mesh, angle_threshold)`` array for array (tested).

        A derived snapshot takes over the per-triangle arrays of ``previous`` (patched in
        place, in storage with room to grow, so a step copies no whole array): ``previous``
        is not to be read afterwards.
        """
        key = getattr(change, "to_key", None)
        if (previous is None or change is None or change.from_key is None
                or previous.key != change.from_key
                or previous.angle_threshold != float(angle_threshold)):
            data = cls(mesh, angle_threshold)
            data.key = key
            return data
        data = _derived(previous, mesh, np.asarray(change.triangles, np.int64))
        if data is None:
            data = cls(mesh, angle_threshold)
        data.key = key
        return data

    # -- the statistics of a snapshot being stepped from (app.prepare) -----------------------
    # What the statistics' pass reads (stage_row, the histogram), and the cached arrays of
    # theirs a copy takes along when they are known.
    _STATISTICS_INPUTS = ("points", "triangles", "edge_markers", "neighbors", "vertex_apex")
    _STATISTICS_CACHED = ("small_angle_mask", "_obtuse_opposite", "boundary_obtuse_mask",
                          "interface_obtuse_mask", "min_angles", "max_angles", "_left_alone")

    def statistics_copy(self) -> MeshData:
        """A private copy of what the statistics read of this snapshot, for a worker thread
        to compute them from while a step or Back patches this one in place (app.prepare):
        their results are then handed to the snapshot shown by :meth:`adopt_statistics`,
        which recomputes the slots changed meanwhile. The copy may catch such a slot half
        patched (after_change writes only changed rows, and rows beside them with the
        same values where the statistics look); one naming a vertex added since, past the
        copy's points, is made a triangle of existing vertices, so that it stays readable
        (its values are recomputed anyway)."""
        copy = object.__new__(MeshData)
        copy.angle_threshold = self.angle_threshold
        for name in self._STATISTICS_INPUTS:
            setattr(copy, name, np.array(getattr(self, name)))
        n_v = len(copy.points)
        torn = np.flatnonzero((copy.triangles >= n_v).any(axis=1))
        if len(torn) and n_v >= 3:
            copy.triangles[torn] = (0, 1, 2)
        cache = self.__dict__
        for name in self._STATISTICS_CACHED:
            if name in cache:
                value = cache[name]
                copy.__dict__[name] = ((value[0], value[1].copy()) if name == "_left_alone"
                                       else value.copy())
        return copy

    def adopt_statistics(self, source: MeshData, changed: np.ndarray) -> np.ndarray:
        """Take the smallest and largest angles and the left-alone mask computed of
        ``source`` (a statistics_copy of a snapshot this one was derived from by steps or
        Backs whose triangle slots ``changed`` lists, all of them since the copy): the rows
        outside ``changed`` are the same triangles, the others are computed here. Returns
        the rows of this snapshot so computed. What it has of them already is kept. The
        copy's arrays are taken over (patched in place): it is not to be read afterwards."""
        n = self.n_triangles
        changed = np.unique(np.asarray(changed, np.int64))
        live = changed[(changed >= 0) & (changed < n)]
        cache = self.__dict__
        buffers = cache.setdefault("_buffers", {})
        same = not len(changed) and source.n_triangles == n
        angles = self._angles_of(live) if len(live) else np.zeros((0, 3))

        def adopted(name, values, rows):
            # The copy's own array (it is private), in its storage when that has room.
            if same:
                return values
            kept = source.__dict__.get("_buffers", {}).get(name)
            if kept is not None:
                buffers[name] = kept
            values = reuse_rows(buffers, name, values, n)
            values[live] = rows
            return values

        for name, pick in (("min_angles", np.minimum), ("max_angles", np.maximum)):
            if name in cache or name not in source.__dict__:
                continue
            cache[name] = adopted(name, source.__dict__[name],
                                  pick(pick(angles[:, 0], angles[:, 1]), angles[:, 2]))
        kept = source.__dict__.get("_left_alone")
        if kept is not None and (cache.get("_left_alone") or (None,))[0] != kept[0]:
            cache["_left_alone"] = (kept[0], adopted(
                "_left_alone", kept[1], self._left_alone_rows(live, kept[0], angles)
                if len(live) else np.zeros(0, bool)))
        cache.pop("_stage_row", None)
        return live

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
    def _corner_pass(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(dot, cross, lengths, angles), each (n_triangles, 3), from one compiled pass (see
        app.raster.triangle_angles): dot[t, k] and |cross[t, k]| of the two edge vectors
        leaving corner k, lengths[t, k] of edge k (corner k to k + 1), angles[t, k] in
        degrees."""
        n = self.n_triangles
        out = tuple(np.empty((n, 3)) for _ in range(4))
        _corner_rows(self, np.arange(n), *out)
        return out

    @property
    def _corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dot, cross, lengths), each (n_triangles, 3), see _corner_pass."""
        return self._corner_pass[:3]

    @cached_property
    def angles(self) -> np.ndarray:
        """(n_triangles, 3) degrees; column k is the angle at triangles[:, k]."""
        return self._corner_pass[3]

    @cached_property
    def _extremes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(min_angles, max_angles, _obtuse_opposite) from one compiled pass that skips the
        angle arrays (app.raster.triangle_extremes), or from the angles when they exist."""
        if "angles" in self.__dict__ or "_corner_pass" in self.__dict__:
            a = self.angles
            dot, _, lengths = self._corners
            obtuse = dot < -OBTUSE_TOLERANCE * (lengths * lengths[:, [2, 0, 1]])
            return (np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2]),
                    np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2]), obtuse[:, [2, 0, 1]])
        from .. import raster

        n = self.n_triangles
        # (With room to grow, as the arrays after_change and adopt_statistics patch.)
        buffers = self.__dict__.setdefault("_buffers", {})
        smallest = _empty_with_room(buffers, "min_angles", (n,), np.float64)
        largest = _empty_with_room(buffers, "max_angles", (n,), np.float64)
        opposite = np.empty((n, 3), np.bool_)
        raster.triangle_extremes(self.points, self.triangles, smallest, largest, opposite,
                                 OBTUSE_TOLERANCE)
        return smallest, largest, opposite

    @cached_property
    def min_angles(self) -> np.ndarray:
        return self._extremes[0]

    @cached_property
    def max_angles(self) -> np.ndarray:
        return self._extremes[1]

    @cached_property
    def _obtuse_opposite(self) -> np.ndarray:
        """(n_triangles, 3) bool: the angle opposite edge k (at corner k + 2) is obtuse, beyond
        rounding (the test of meshcore.quality.obtuse_corners)."""
        if "_extremes" in self.__dict__:
            return self._extremes[2]
        return self._flags()[1]

    def _flags(self) -> tuple[np.ndarray, np.ndarray]:
        """(small_angle_mask, _obtuse_opposite) from one compiled pass without the angles
        (app.raster.triangle_flags: the same values, mostly without atan2), kept as those
        two: what the layers need of the angles, before the statistics need them all."""
        from .. import raster

        n = self.n_triangles
        # (With room to grow, as the arrays after_change patches: see __init__.)
        buffers = self.__dict__.setdefault("_buffers", {})
        small = _empty_with_room(buffers, "small_angle_mask", (n,), np.bool_)
        opposite = _empty_with_room(buffers, "_obtuse_opposite", (n, 3), np.bool_)
        raster.triangle_flags(self.points, self.triangles, self.angle_threshold, small,
                              opposite, OBTUSE_TOLERANCE)
        self.__dict__.setdefault("small_angle_mask", small)
        self.__dict__.setdefault("_obtuse_opposite", opposite)
        return self.__dict__["small_angle_mask"], self.__dict__["_obtuse_opposite"]

    @cached_property
    def boundary_obtuse_mask(self) -> np.ndarray:
        """Triangles with an obtuse angle opposite an edge of the outer or a hole boundary."""
        rim = (self.edge_markers != 0) & (self.neighbors < 0)
        return _any3(self._obtuse_opposite & rim)

    @cached_property
    def interface_obtuse_mask(self) -> np.ndarray:
        """Triangles with an obtuse angle opposite an interface edge."""
        inner = (self.edge_markers != 0) & (self.neighbors >= 0)
        return _any3(self._obtuse_opposite & inner)

    @cached_property
    def small_angle_mask(self) -> np.ndarray:
        """(n_triangles,) bool: min_angles < angle_threshold (from the angles when they are
        known, otherwise without them: see _flags)."""
        if "min_angles" in self.__dict__ or "_extremes" in self.__dict__:
            return self.min_angles < self.angle_threshold
        return self._flags()[0]

    @property
    def angles_known(self) -> bool:
        """Whether the smallest and largest angles are computed (the statistics need them; a
        new mesh's layers do not, see app.prepare)."""
        return "min_angles" in self.__dict__ and "max_angles" in self.__dict__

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
    def _marked_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(triangles with a constrained edge, those and the triangles on the rim), ids in
        increasing order: all that boundary_centres and constrained look at."""
        from .. import raster

        return raster.marked_rows(np.ascontiguousarray(self.edge_markers),
                                  np.ascontiguousarray(self.neighbors))

    @cached_property
    def constrained(self) -> tuple[np.ndarray, np.ndarray]:
        """(edges (k, 2) vertex pairs, kinds (k,) int8) of the constrained edges, once each:
        meshcore.voronoi.constrained_edges_of's, array for array (tested), from the rows that
        have a constrained or rim edge only (its kinds of a row depend on the rim loops,
        which those rows hold, and on the row itself)."""
        rows = self._marked_rows[1]
        neighbors = self.neighbors[rows]
        kinds = voronoi.triangle_edge_kinds_of(self.points, self.triangles[rows], neighbors,
                                               self.edge_markers[rows])
        once = (kinds >= 0) & ((neighbors < 0) | (rows[:, None] < neighbors))
        r, k = np.nonzero(once)
        t = rows[r]
        edges = np.stack([self.triangles[t, k], self.triangles[t, (k + 1) % 3]],
                         axis=1).astype(np.int64)
        self.__dict__.setdefault("_constrained_keys", 3 * t + k)
        return edges, kinds[r, k]

    @cached_property
    def _constrained_keys(self) -> np.ndarray:
        """Which half-edge (3 t + k) each constrained edge came from, in their order (for
        after_change, which patches both)."""
        return _owner_keys(self.neighbors, _edge_kinds_known(self))

    @cached_property
    def region_ids(self) -> np.ndarray:
        """np.unique(regions): by counting when the ids are small and not negative (they
        are material numbers), which is several times faster at 1e6 triangles."""
        regions = self.regions
        if len(regions) and (regions.dtype.kind == "i" or (regions.dtype.kind == "u"
                                                           and regions.dtype.itemsize < 8)):
            lo, hi = int(regions.min()), int(regions.max())
            if lo >= 0 and hi < 4 * len(regions) + 1024:
                return np.flatnonzero(np.bincount(regions, minlength=hi + 1)).astype(
                    regions.dtype)
        return np.unique(regions)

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
        return self._boundary_centres_of(self._marked_rows[0])

    def _boundary_centres_of(self, ids: np.ndarray) -> voronoi.BoundaryCentres:
        """boundary_centres over the given boundary triangles only."""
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

    @cached_property
    def _triangles32(self) -> np.ndarray:
        """(3 n_triangles,) int32: the corners as meshcore.kernels' walks read them (kept,
        and patched by after_change: converting them costs 40 ms at 1e6 triangles)."""
        return _with_room(self.__dict__.setdefault("_buffers", {}), "_triangles32",
                          self.triangles, np.int32).reshape(-1)

    def _in_own_region(self, start: np.ndarray, queries: np.ndarray) -> np.ndarray:
        """(q,) bool: query point q lies in a triangle of the region of triangle start[q]."""
        from meshcore import kernels

        tri = self._triangles32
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

    @cached_property
    def _rim(self) -> np.ndarray:
        """The half-edges on the rim (no twin), in increasing order (kept, and patched by
        after_change)."""
        return np.flatnonzero(self.twins < 0)

    def _inside_domain(self, queries: np.ndarray) -> np.ndarray:
        """(q,) bool by ray casting against the rim of the mesh (outer and hole boundaries);
        True also where the test would be too costly, and for a point on the rim itself,
        which the ray cannot decide (the caller then locates exactly, as the core does: a
        circumcentre on a boundary edge lies in the region of the triangle there)."""
        rim = self._rim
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
        d = b - a
        rel_x, rel_y = qx - a[:, 0], qy - a[:, 1]
        length2 = (d * d).sum(axis=1)
        along = (rel_x * d[:, 0] + rel_y * d[:, 1]) / length2
        across = np.abs(rel_x * d[:, 1] - rel_y * d[:, 0])
        on_rim = ((across <= ON_RIM_TOLERANCE * length2) & (along >= -ON_RIM_TOLERANCE)
                  & (along <= 1 + ON_RIM_TOLERANCE)).any(axis=1)
        return (crossings % 2 == 1) | on_rim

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

    @cached_property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the points (refinement adds points inside them only)."""
        x, y = self.points[:, 0], self.points[:, 1]
        return float(x.min()), float(y.min()), float(x.max()), float(y.max())

    def triangle_bounds(self, ids) -> tuple[float, float, float, float] | None:
        """(x0, y0, x1, y1) around the given triangles, or None when there are none."""
        ids = np.asarray(ids, np.int64)
        ids = ids[(ids >= 0) & (ids < self.n_triangles)]
        if not len(ids):
            return None
        xy = self.points[self.triangles[ids].reshape(-1)]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    # -- the paper's table row (meshcore.quality.stage_row), from the arrays above ------------
    def _left_alone_rows(self, rows, min_angle: float, angles=None) -> np.ndarray:
        """meshcore.quality.left_alone of the given triangles (``angles``: theirs, when
        known); of all of them for a slice, computed on the candidates only."""
        if isinstance(rows, slice):
            return self._left_alone_all(min_angle)
        if angles is None:
            angles = self._angles_of(rows)
        return quality.left_alone(_RowsView(self, rows), min_angle, angles)

    def _angles_of(self, rows: np.ndarray) -> np.ndarray:
        if "angles" in self.__dict__:
            return self.angles[rows]
        from .. import raster

        dot, cross, lengths, angles = (np.empty((len(rows), 3)) for _ in range(4))
        raster.triangle_angles(self.points, self.triangles[rows], np.arange(len(rows)), dot,
                               cross, lengths, angles)
        return angles

    def _left_alone_all(self, min_angle: float) -> np.ndarray:
        """left_alone of every triangle, from the few that can be left alone: those with a
        corner between two constrained edges, or with two corners on a narrow input angle's
        segments (left_alone's two reasons; it decides each triangle by its own rows)."""
        constrained = self.edge_markers != 0
        corner = _any3(constrained & constrained[:, [2, 0, 1]])
        on_apex = self.vertex_apex[self.triangles] >= 0
        two = (on_apex[:, 0] & on_apex[:, 1]) | (on_apex[:, 1] & on_apex[:, 2]) | (
            on_apex[:, 2] & on_apex[:, 0])
        rows = np.flatnonzero(corner | two)
        mask = np.zeros(self.n_triangles, bool)
        if len(rows):
            mask[rows] = quality.left_alone(_RowsView(self, rows), min_angle,
                                            self._angles_of(rows))
        return mask

    def left_alone_mask(self, min_angle: float) -> np.ndarray:
        """(n_triangles,) bool: the triangles the refinement leaves alone at ``min_angle``
        (meshcore.quality.left_alone); kept, and patched by after_change."""
        cached = self.__dict__.get("_left_alone")
        if cached is None or cached[0] != min_angle:
            cached = (float(min_angle), self._left_alone_rows(slice(None), min_angle))
            self.__dict__["_left_alone"] = cached
        return cached[1]

    def stage_row(self, min_angle: float = 30.0) -> dict:
        """meshcore.quality.stage_row of the mesh, equal to it key for key and bit for bit
        (tested), from the per-triangle arrays kept here (the smallest and largest angles,
        the obtuse flags, the left-alone mask): no second pass over the angles, and after a
        step only the changed triangles' entries were recomputed; what is left is a pass of
        sums."""
        import copy

        from .. import raster

        kept = self.__dict__.get("_stage_row")
        if kept is not None and kept[0] == min_angle:
            # (A snapshot does not change: a second ask, e.g. once app.prepare made it.)
            return copy.deepcopy(kept[1])
        n_t = self.n_triangles
        row = {"vertices": self.n_vertices, "triangles": n_t}
        if n_t:
            sums = raster.set_sums(self.left_alone_mask(min_angle), self.min_angles,
                                   self.max_angles)
        else:
            sums = np.zeros((2, 5))
        row.update(_angle_keys(sums[0]))
        row["boundary_obtuse"] = int(np.count_nonzero(self.boundary_obtuse_mask
                                                      | self.interface_obtuse_mask))
        if sums[1][0] > 0:
            row["constrained"] = {"triangles": int(sums[1][0]), **_angle_keys(sums[1])}
        self.__dict__["_stage_row"] = (float(min_angle), copy.deepcopy(row))
        return row

    def summary(self, angles: bool = True) -> dict:
        """Counts and extremes for the status bar and the statistics panel (without the
        angle extremes when ``angles`` is False: they cost a pass of atan2)."""
        if not self.n_triangles:
            return {"vertices": len(self.points), "triangles": 0}
        out = {"vertices": len(self.points), "triangles": self.n_triangles}
        if angles:
            out.update({"min_angle": float(self.min_angles.min()),
                        "mean_min_angle": float(self.min_angles.mean()),
                        "max_angle": float(self.max_angles.max()),
                        "mean_max_angle": float(self.max_angles.mean())})
        out.update({"small_angle": int(np.count_nonzero(self.small_angle_mask)),
                    "boundary_obtuse": int(np.count_nonzero(self.boundary_obtuse_mask)),
                    "interface_obtuse": int(np.count_nonzero(self.interface_obtuse_mask))})
        return out


def _corner_rows(data: MeshData, ids: np.ndarray, dot, cross, lengths, angles) -> None:
    from .. import raster

    raster.triangle_angles(data.points, data.triangles, np.ascontiguousarray(ids, np.int64),
                           dot, cross, lengths, angles)


def _with_room(buffers: dict, name: str, values, dtype=None) -> np.ndarray:
    """A copy of ``values`` in new storage with room to grow (kept in ``buffers[name]``, as
    reuse_rows keeps it)."""
    values = np.asarray(values)
    n = len(values)
    buffer = np.empty((n + n // 4 + 64, *values.shape[1:]), dtype or values.dtype)
    buffer[:n] = values
    buffers[name] = buffer
    return buffer[:n]


def _empty_with_room(buffers: dict, name: str, shape: tuple, dtype) -> np.ndarray:
    """An uninitialised array of ``shape`` in new storage with room to grow (see
    _with_room)."""
    n = shape[0]
    buffer = np.empty((n + n // 4 + 64, *shape[1:]), dtype)
    buffers[name] = buffer
    return buffer[:n]


def reuse_rows(buffers: dict, name: str, array: np.ndarray, n: int) -> np.ndarray:
    """``array`` with n rows (cut, or grown by uninitialised rows), in the storage kept in
    ``buffers[name]`` when ``array`` lies there: the rows kept are not copied, and the
    storage grows by a quarter when full. (The snapshot that ``array`` belonged to is given
    up: see MeshData.after_change.)"""
    buffer = buffers.get(name)
    if (buffer is None or array.dtype != buffer.dtype or array.shape[1:] != buffer.shape[1:]
            or array.ctypes.data != buffer.ctypes.data or n > len(buffer)):
        buffer = np.empty((n + n // 4 + 64, *array.shape[1:]), array.dtype)
        m = min(n, len(array))
        buffer[:m] = array[:m]
        buffers[name] = buffer
    return buffer[:n]


# Cached arrays of a MeshData that after_change recomputes from scratch when asked (they are
# not per-triangle rows, or cheap enough); everything else cached is patched row by row.
_DROPPED = ("edges", "edge_kinds", "centres", "locator", "control_volumes", "_marked_rows",
            "all_corner_quads", "voronoi_edges", "_vertices_in_triangles")


def _derived(previous: MeshData, mesh, changed: np.ndarray) -> MeshData | None:
    """MeshData.after_change's patch; None when the change does not account for the
    difference (slots appended that it does not list), so the caller builds from scratch."""
    n_t, n_v = int(mesh.n_triangles), int(mesh.n_vertices)
    n_before = previous.n_triangles
    changed = np.unique(changed)
    live = changed[(changed >= 0) & (changed < n_t)]
    if n_t > n_before and np.count_nonzero(live >= n_before) != n_t - n_before:
        return None
    if n_t == 0:
        return None
    cache = previous.__dict__
    # What is read of the previous snapshot, read before its arrays are taken over.
    before_area = previous.triangle_bounds(changed)
    n_v_before = previous.n_vertices
    keys_before = previous._constrained_keys if "constrained" in cache else None
    buffers = cache.setdefault("_buffers", {})
    data = object.__new__(MeshData)
    data.__dict__["_buffers"] = buffers
    data.angle_threshold = previous.angle_threshold
    # Refinement never moves a vertex: only those added since are copied.
    data.points = reuse_rows(buffers, "points", previous.points, n_v)
    if n_v > n_v_before:
        data.points[n_v_before:] = mesh.points[n_v_before:]
    tri_all = mesh.triangles
    data.triangles = reuse_rows(buffers, "triangles", previous.triangles, n_t)
    data.triangles[live] = tri_all[live]
    twins = mesh.twins.reshape(-1, 3)
    # Rows whose neighbours may have changed: the changed triangles and those beside them
    # (a neighbour of the cavity keeps its corners but its twin across the cavity's rim moves).
    beside = twins[live].reshape(-1)
    rows = np.unique(np.concatenate([live, beside[beside >= 0] // 3]))
    data.twins = reuse_rows(buffers, "twins", previous.twins.reshape(-1, 3), n_t)
    data.twins[rows] = twins[rows]
    data.twins = data.twins.reshape(-1)
    data.regions = reuse_rows(buffers, "regions", previous.regions, n_t)
    data.regions[live] = mesh.region_table[mesh.components[live]]
    data.edge_markers = reuse_rows(buffers, "edge_markers", previous.edge_markers, n_t)
    data.edge_markers[rows] = mesh.triangle_edge_markers()[rows]
    data.neighbors = reuse_rows(buffers, "neighbors", previous.neighbors, n_t)
    tw = data.twins.reshape(-1, 3)[rows]
    data.neighbors[rows] = np.where(tw >= 0, tw // 3, -1)
    data.vertex_apex = _vertex_apex(mesh)
    data.key = None
    data.changed_from = (weakref.ref(previous), changed, before_area)
    if not len(data.points) or n_v != len(data.points):
        return None
    new = data.__dict__
    if any(name in cache for name in ("angles", "min_angles", "max_angles",
                                      "_obtuse_opposite", "_left_alone",
                                      "small_angle_mask")):
        # The changed rows' corners; the dot products and lengths of the others are not
        # kept (only the masks made from them are), so a step copies one (n, 3) array.
        local = np.arange(len(live))
        rows_data = _RowsView(data, live)
        dot, cross, lengths, angles = (np.empty((len(live), 3)) for _ in range(4))
        from .. import raster

        raster.triangle_angles(data.points, rows_data.triangles, local, dot, cross, lengths,
                               angles)
        if "angles" in cache:
            new["angles"] = reuse_rows(buffers, "angles", cache["angles"], n_t)
            new["angles"][live] = angles
        if "min_angles" in cache:
            new["min_angles"] = reuse_rows(buffers, "min_angles", cache["min_angles"], n_t)
            new["min_angles"][live] = np.minimum(np.minimum(angles[:, 0], angles[:, 1]),
                                                 angles[:, 2])
        if "max_angles" in cache:
            new["max_angles"] = reuse_rows(buffers, "max_angles", cache["max_angles"], n_t)
            new["max_angles"][live] = np.maximum(np.maximum(angles[:, 0], angles[:, 1]),
                                                 angles[:, 2])
        if "_obtuse_opposite" in cache:
            obtuse = dot < -OBTUSE_TOLERANCE * (lengths * lengths[:, [2, 0, 1]])
            new["_obtuse_opposite"] = reuse_rows(buffers, "_obtuse_opposite",
                                               cache["_obtuse_opposite"], n_t)
            new["_obtuse_opposite"][live] = obtuse[:, [2, 0, 1]]
            opposite = new["_obtuse_opposite"][rows]
            marked = data.edge_markers[rows] != 0
            rim = data.neighbors[rows] < 0
            for name, where in (("boundary_obtuse_mask", marked & rim),
                                ("interface_obtuse_mask", marked & ~rim)):
                if name in cache:
                    new[name] = reuse_rows(buffers, name, cache[name], n_t)
                    new[name][rows] = (opposite & where).any(axis=1)
        if "small_angle_mask" in cache:
            new["small_angle_mask"] = reuse_rows(buffers, "small_angle_mask",
                                               cache["small_angle_mask"], n_t)
            new["small_angle_mask"][live] = np.minimum(np.minimum(
                angles[:, 0], angles[:, 1]), angles[:, 2]) < data.angle_threshold
    if "_left_alone" in cache:
        min_angle, mask = cache["_left_alone"]
        mask = reuse_rows(buffers, "_left_alone", mask, n_t)
        mask[live] = data._left_alone_rows(live, min_angle, angles)
        new["_left_alone"] = (min_angle, mask)
    if "_rim" in cache:
        rim = cache["_rim"]
        keep = rim[(rim < 3 * n_t) & ~np.isin(rim // 3, rows)]
        r, k = np.nonzero(data.twins.reshape(-1, 3)[rows] < 0)
        new["_rim"] = np.sort(np.concatenate([keep, 3 * rows[r] + k]))
    if "_triangles32" in cache:
        flat = reuse_rows(buffers, "_triangles32", cache["_triangles32"].reshape(-1, 3), n_t)
        flat[live] = data.triangles[live]
        new["_triangles32"] = flat.reshape(-1)
    if "bounds" in cache and n_v >= n_v_before:
        new["bounds"] = _union_bounds(cache["bounds"], data.points[n_v_before:])
    if "region_ids" in cache:
        new["region_ids"] = cache["region_ids"]
    if "constrained" in cache:
        patched = _patched_constrained(data, cache["constrained"], keys_before, rows)
        if patched is not None:
            new["constrained"], new["_constrained_keys"] = patched
    if "boundary_centres" in cache:
        new["boundary_centres"] = _patched_centres(data, cache["boundary_centres"], changed,
                                                   live)
    return data


def _patched_centres(data: MeshData, before: voronoi.BoundaryCentres, changed: np.ndarray,
                     live: np.ndarray) -> voronoi.BoundaryCentres:
    """MeshData.boundary_centres after a change: the entries of the triangles it left alone
    are kept (where a circumcentre falls depends on its triangle and on the regions, which
    refinement does not move), those of the changed triangles computed afresh."""
    keep = ~np.isin(before.triangles, changed) & (before.triangles < data.n_triangles)
    ids = live[(data.edge_markers[live] != 0).any(axis=1)]
    fresh = data._boundary_centres_of(ids)
    merged = [np.concatenate([getattr(before, name)[keep], getattr(fresh, name)])
              for name in ("triangles", "centres", "inside_triangle_mask", "inside_region_mask",
                           "classes")]
    order = np.argsort(merged[0], kind="stable")
    return voronoi.BoundaryCentres(*(m[order] for m in merged))


class _RowsView:
    """Some triangles of a MeshData as the mesh API meshcore.quality.left_alone reads."""

    def __init__(self, data: MeshData, rows):
        self.points = data.points
        self.triangles = data.triangles[rows]
        self.vertex_apex = data.vertex_apex
        self._markers = data.edge_markers[rows]

    def triangle_edge_markers(self) -> np.ndarray:
        return self._markers


def _vertex_apex(mesh) -> np.ndarray:
    apex = getattr(mesh, "vertex_apex", None)
    if apex is None:
        return np.full(int(mesh.n_vertices), -1, np.int32)
    return np.array(apex)


def _angle_keys(sums) -> dict:
    """The angle keys of a stage row from (count, min of mins, sum of mins, max of maxes,
    sum of maxes), as meshcore.quality computes them."""
    count = int(sums[0])
    if count == 0:
        return dict.fromkeys(quality.ANGLE_KEYS)
    return {"min_angle": float(sums[1]), "mean_min_angle": float(sums[2] / count),
            "max_angle": float(sums[3]), "mean_max_angle": float(sums[4] / count)}


def _union_bounds(bounds, points: np.ndarray):
    if not len(points):
        return bounds
    x, y = points[:, 0], points[:, 1]
    return (min(bounds[0], float(x.min())), min(bounds[1], float(y.min())),
            max(bounds[2], float(x.max())), max(bounds[3], float(y.max())))


def _any3(mask: np.ndarray) -> np.ndarray:
    """mask.any(axis=1) of an (n, 3) bool array, column by column (numpy reduces a short
    last axis slowly)."""
    return mask[:, 0] | mask[:, 1] | mask[:, 2]


def _edge_kinds_known(data: MeshData, rows=slice(None)) -> np.ndarray:
    """(n, 3) bool: the edges meshcore.voronoi gives a kind (constrained with a triangle on
    both sides: an interface; or on the rim); of the given rows only, when given."""
    neighbors = data.neighbors[rows]
    return ((data.edge_markers[rows] != 0) & (neighbors >= 0)) | (neighbors < 0)


def _owner_keys(neighbors: np.ndarray, known: np.ndarray) -> np.ndarray:
    """3 t + k of the half-edges voronoi.constrained_edges_of lists, in its order."""
    t = np.arange(len(neighbors))[:, None]
    once = known & ((neighbors < 0) | (t < neighbors))
    return np.flatnonzero(once.reshape(-1))


def _patched_constrained(data: MeshData, before, keys: np.ndarray, rows: np.ndarray):
    """MeshData.constrained after a change, from the one before: the entries of the rows
    around the change are made afresh. A new rim edge takes the kind (outer or hole) of the
    rim loop its old end lies on. None when that cannot be told (then it is recomputed).
    Linear in the constrained edges (no sort: the kept entries are in order already)."""
    edges, kinds = before
    n_t = data.n_triangles
    owner = keys // 3
    keep = ~np.isin(owner, rows) & (owner < n_t)
    nb = data.neighbors[rows]
    known = _edge_kinds_known(data, rows)
    once = known & ((nb < 0) | (rows[:, None] < nb))
    r, k = np.nonzero(once)
    t = rows[r]
    a = data.triangles[t, k]
    b = data.triangles[t, (k + 1) % 3]
    interface = data.neighbors[t, k] >= 0
    kind_a, kind_b = _rim_kinds_of(edges, kinds, a), _rim_kinds_of(edges, kinds, b)
    rim_kind = np.where(kind_a >= 0, kind_a, kind_b)
    if np.any(~interface & (rim_kind < 0)):
        return None
    new_kinds = np.where(interface, voronoi.INTERFACE, rim_kind).astype(np.int8)
    # (The kept keys are in increasing order, the new ones too, and no key is in both.)
    kept_keys = keys[keep]
    new_keys = 3 * t + k
    at = np.searchsorted(kept_keys, new_keys)
    all_edges = np.insert(edges[keep], at, np.stack([a, b], axis=1).astype(edges.dtype),
                          axis=0)
    return ((all_edges, np.insert(kinds[keep], at, new_kinds)),
            np.insert(kept_keys, at, new_keys))


def _rim_kinds_of(edges: np.ndarray, kinds: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """The kind (outer or hole) of the rim edges before that touch each of ``vertices``, -1
    where none does (where several do, the last one's, first ends before second ends)."""
    wanted = np.unique(vertices)
    kind = np.full(len(wanted), -1, np.int8)
    rim = kinds != voronoi.INTERFACE
    for end in (0, 1):
        hit = rim & np.isin(edges[:, end], wanted)
        kind[np.searchsorted(wanted, edges[hit, end])] = kinds[hit]
    return kind[np.searchsorted(wanted, vertices)]
