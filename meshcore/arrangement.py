"""The planar arrangement of a drawing: everything drawn, split where it meets, as regions.

A drawing (a DXF or SVG file, or the app's own outlines) is a list of :class:`Entity`:
polylines, closed or open, each with a label. Drawings made by people and programs are rarely
clean: loops cross and overlap, a border crosses itself by a hair, lines almost meet, a map is
an unordered soup of LINEs, the same line is drawn twice. :func:`arrange` builds the
arrangement of all of it and turns that into a :class:`~meshcore.geometry.Geometry` the
mesher takes, reporting each repair it made (a :class:`DrawingRepair`, which names the
entity). The rules:

**Tolerance.** Points closer than ``tolerance`` (default :data:`MERGE_TOLERANCE`, 1e-6 of the
bounding-box diagonal) are one vertex: the earliest in the drawing stays where it is and the
later ones move onto it. A vertex closer than that to an edge splits the edge there; crossing
points within it of a vertex, or of each other, are that vertex. An open end that meets
nothing is joined to the nearest other vertex within ``gap`` (default :data:`GAP_TOLERANCE`,
1e-4 of the diagonal): lines whose ends almost meet close into loops.

**Dropped.** An entity whose points all merge into one (zero length), and an entity that
repeats an earlier one with the same label (the same points, in either direction).

**Noding.** Edges are split where they cross (each other, or their own entity) and where a
vertex lies on them, so that what is left is a planar straight-line graph: candidate pairs
come from GEOS's STRtree (through shapely), crossings are decided with the exact predicates
(:mod:`meshcore.predicates`).

**Faces.** Every bounded face of the arrangement is meshed (or is a hole). Its material comes
from the *shapes* that cover it: each closed entity (a self-crossing one made valid by GEOS:
the union of the faces it winds around), and each *cell* that open lines close among
themselves (a LINE soup drawn as a map gives its cells). Shapes are stacked, and the face
takes the label of the top one: a shape lies above every shape that holds it whole (so the
innermost wins), and among shapes not nested in one another the later in the drawing lies
above (as SVG paints). A face whose top shape is labelled ``hole`` is a hole; a face inside no
shape (a gap enclosed by shapes around it) is meshed, unlabelled. A cell's label is that of
the lines around it when they agree, else none; its place in the drawing is that of its
earliest line. Labels starting with ``interface`` make their entities lines only.

**Lines.** Edges with a meshed face on either side are segments; the others (an open line
outside the domain, an edge between two holes) are dropped, and dropping an open line is
reported. Crossing edges inside the domain stay, as interfaces.

**Markers.** A segment's marker is the number of the label of the first open entity drawn
over it, else of the first closed one (so a line drawn over a boundary edge marks a contact);
an entity may also carry its own marker. Labels are numbered 1, 2, ... in order of first
appearance, and name both the regions (``region_names``) and the segment markers
(``marker_names``).

**Still errors** (:class:`~meshcore.errors.InputError`): nothing drawn, a coordinate that is
not a finite number, a drawing without extent, no bounded face ("no closed loop"), and a
drawing whose every face is a hole.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field

import numpy as np

from .errors import GeometryError, InputError
from .geometry import COORD_MAX, COORD_MIN, Geometry, SourceMap

MERGE_TOLERANCE = 1e-6   # of the bounding-box diagonal: closer points are one vertex
GAP_TOLERANCE = 1e-4     # of the diagonal: an open end this close to a vertex is joined to it
MAX_REPORTS_PER_KIND = 50  # repairs of one kind beyond this many are summarised in one line
MAX_NODING_ROUNDS = 8
# Of the diagonal: moves below this are the drawing's own rounding (an arc's end computed
# by cos and sin), not damage, and pass unreported.
NOISE = 1e-9

_WORD = re.compile(r"[\s\-_.:]+")


@functools.lru_cache(maxsize=4096)
def is_role(label: str, role: str) -> bool:
    """Whether the first word of ``label`` is ``role`` (or its plural)."""
    words = [w for w in _WORD.split(label.strip().lower()) if w]
    return bool(words) and words[0] in (role, role + "s")


@dataclass
class Entity:
    """One drawn thing: a polyline through ``points`` (k, 2), closed or not.

    ``where`` names it in messages (``LWPOLYLINE #2F on layer 'oxide'``), ``line`` is its
    line in the file; ``marker`` overrides the marker its label would give its segments.
    """

    points: np.ndarray
    closed: bool
    label: str = ""
    where: str = ""
    line: int | None = None
    marker: int | None = None


@dataclass
class DrawingRepair:
    """One repair: its kind, a sentence naming the entity, and where (a point, a line)."""

    kind: str
    message: str
    x: float
    y: float
    line: int | None = None


@dataclass
class Arrangement:
    geometry: Geometry
    repairs: list[DrawingRepair] = field(default_factory=list)


class _Report:
    """Collects repairs, at most MAX_REPORTS_PER_KIND of a kind, then counts."""

    def __init__(self):
        self.repairs: list[DrawingRepair] = []
        self.counts: dict[str, int] = {}

    def add(self, kind: str, entity: Entity | None, message: str, point) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if self.counts[kind] > MAX_REPORTS_PER_KIND:
            return
        where = f"{entity.where} " if entity is not None and entity.where else ""
        self.repairs.append(DrawingRepair(kind, where + message, float(point[0]),
                                          float(point[1]),
                                          entity.line if entity is not None else None))

    def finish(self) -> list[DrawingRepair]:
        for kind, count in self.counts.items():
            if count > MAX_REPORTS_PER_KIND:
                last = next(r for r in reversed(self.repairs) if r.kind == kind)
                self.repairs.append(DrawingRepair(
                    kind, f"... and {count - MAX_REPORTS_PER_KIND} more repairs of this kind "
                    f"({kind})", last.x, last.y))
        return self.repairs


def _fmt(point) -> str:
    return f"({float(point[0]):.6g}, {float(point[1]):.6g})"


# -- vertices ---------------------------------------------------------------------------------

def merge_points(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Distinct vertices, and the vertex of each point: points within ``tolerance`` are one.

    Points that lie within the tolerance of each other, directly or through a chain, are one
    vertex, placed at the earliest of them: so the result does not depend on grid cells, and
    a clean drawing keeps its coordinates exactly.
    """

    points = np.asarray(points, np.float64).reshape(-1, 2) + 0.0   # -0.0 is 0.0
    if not len(points):
        return points.copy(), np.zeros(0, np.int64)
    unique, first, inverse = np.unique(points, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    # Number the distinct points in order of first appearance.
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order))
    unique = unique[order]
    inverse = rank[inverse]
    label = np.arange(len(unique))
    if tolerance > 0 and len(unique) > 1:
        i, j = _near_pairs(unique, tolerance)
        label = _components(len(unique), i, j)
    # Each group's vertex is its earliest point (the smallest rank, which is the label).
    groups, vertex_of = np.unique(label, return_inverse=True)
    return unique[groups], vertex_of.reshape(-1)[inverse]


def _near_pairs(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """The pairs i < j of points at most ``tolerance`` apart.

    A grid of cells the tolerance wide: a point's partners lie in its cell or the eight
    around it, so each point looks up five cells (the other four see it from theirs), by
    bisection in the points sorted by cell. When the grid would have too many cells to
    number, GEOS's STRtree answers instead.
    """
    import shapely

    origin = points.min(axis=0)
    extent = (points.max(axis=0) - origin) / tolerance
    if not (extent < 2.0**30).all():
        tree = shapely.STRtree(shapely.points(points))
        i, j = tree.query(shapely.points(points), predicate="dwithin", distance=tolerance)
        keep = i < j
        return i[keep], j[keep]
    cell = np.floor((points - origin) / tolerance).astype(np.int64)
    width = int(cell[:, 1].max()) + 3
    key = cell[:, 0] * width + cell[:, 1] + 1
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    found_i, found_j = [], []
    for dx, dy in ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1)):
        target = key + dx * width + dy
        first = np.searchsorted(sorted_key, target, "left")
        count = np.searchsorted(sorted_key, target, "right") - first
        i = np.repeat(np.arange(len(points)), count)
        offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
        j = order[np.repeat(first, count) + offset]
        if dx == dy == 0:
            keep = i < j
            i, j = i[keep], j[keep]
        found_i.append(i)
        found_j.append(j)
    i, j = np.concatenate(found_i), np.concatenate(found_j)
    d = points[i] - points[j]
    near = np.einsum("ij,ij->i", d, d) <= tolerance * tolerance
    i, j = i[near], j[near]
    return np.minimum(i, j), np.maximum(i, j)


class _Grid:
    """Square cells over the plane, for finding boxes that overlap and points in boxes
    with array operations (a spatial hash): each box is entered in every cell it covers."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray):
        size = np.max(hi - lo, axis=1)
        self.cell = float(np.median(size)) if len(size) else 1.0
        extent = float(np.max(hi.max(axis=0) - lo.min(axis=0))) if len(lo) else 1.0
        if not self.cell > 0:
            self.cell = extent / max(1.0, np.sqrt(len(lo))) or 1.0
        self.origin = lo.min(axis=0) if len(lo) else np.zeros(2)
        self.lo, self.hi = lo, hi
        c0, c1 = self.cells(lo), self.cells(hi)
        self.width = int(max(c1[:, 1].max(initial=0), 0)) + 2
        nx, ny = c1[:, 0] - c0[:, 0] + 1, c1[:, 1] - c0[:, 1] + 1
        count = nx * ny
        self.n_entries = int(count.sum())
        # Boxes far bigger than the cells (long diagonal edges among many short ones) would
        # fill too many cells: then the caller asks GEOS's STRtree instead.
        self.ok = self.n_entries <= 16 * len(lo) + 100_000
        if not self.ok:
            return
        box = np.repeat(np.arange(len(lo)), count)
        t = np.arange(self.n_entries) - np.repeat(np.cumsum(count) - count, count)
        cx = c0[box, 0] + t % nx[box]
        cy = c0[box, 1] + t // nx[box]
        key = cx * self.width + cy
        order = np.lexsort((box, key))
        self.key, self.box = key[order], box[order]

    def cells(self, points: np.ndarray) -> np.ndarray:
        return np.floor((points - self.origin) / self.cell).astype(np.int64)

    def overlapping(self) -> tuple[np.ndarray, np.ndarray]:
        """The pairs i < j of boxes that overlap (closed boxes: touching counts)."""
        key, box = self.key, self.box
        start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        size = np.diff(np.r_[start, len(key)])
        group_end = np.repeat(start + size, size)
        partners = group_end - np.arange(len(key)) - 1
        first = np.repeat(np.arange(len(key)), partners)
        offset = np.arange(int(partners.sum())) - np.repeat(np.cumsum(partners) - partners,
                                                             partners)
        second = first + 1 + offset
        i, j = box[first], box[second]
        lo, hi = self.lo, self.hi
        # A pair shares several cells when both boxes are big: keep it in one, the cell of
        # the corner where their overlap starts.
        corner = self.cells(np.maximum(lo[i], lo[j]))
        here = corner[:, 0] * self.width + corner[:, 1] == key[first]
        i, j = i[here], j[here]
        meet = ((lo[i] <= hi[j]) & (lo[j] <= hi[i])).all(axis=1)
        i, j = i[meet], j[meet]
        return np.minimum(i, j), np.maximum(i, j)

    def containing(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The pairs (point, box) with the point in the (closed) box."""
        c = self.cells(points)
        inside = (c >= 0).all(axis=1) & (c[:, 1] < self.width)
        key = np.where(inside, c[:, 0] * self.width + c[:, 1], -1)
        first = np.searchsorted(self.key, key, "left")
        count = np.where(inside, np.searchsorted(self.key, key, "right") - first, 0)
        point = np.repeat(np.arange(len(points)), count)
        offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
        box = self.box[np.repeat(first, count) + offset]
        p = points[point]
        keep = ((self.lo[box] <= p) & (p <= self.hi[box])).all(axis=1)
        return point[keep], box[keep]


def _components(n: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The smallest index in each connected component of the graph with edges (i, j)."""
    label = np.arange(n)
    if not len(i):
        return label
    while True:
        low = np.minimum(label[i], label[j])
        changed = (label[i] != low) | (label[j] != low)
        np.minimum.at(label, i, low)
        np.minimum.at(label, j, low)
        label = label[label]      # pointer jumping: follow the labels to their roots
        if not changed.any():
            return label


# -- the chains of vertices of each entity ------------------------------------------------------

def _chains(chains, closed, ks) -> None:
    """Each chain of ``ks`` without repeated vertices, in place: a chain whose last vertex is
    its first is closed (and loses the repeat); a closed chain of fewer than three vertices
    is open. Vectorised over all of them."""
    ks = [k for k in ks if chains[k] is not None and len(chains[k])]
    if not ks:
        return
    lengths = np.array([len(chains[k]) for k in ks])
    flat = np.concatenate([chains[k] for k in ks])
    owner = np.repeat(np.arange(len(ks)), lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    keep = np.ones(len(flat), bool)
    keep[1:] = (flat[1:] != flat[:-1]) | (owner[1:] != owner[:-1])
    flat, owner = flat[keep], owner[keep]
    lengths = np.bincount(owner, minlength=len(ks))
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    last = starts + lengths - 1
    loops = (lengths > 1) & (flat[starts] == flat[last])
    keep = np.ones(len(flat), bool)
    keep[last[loops]] = False
    flat, owner = flat[keep], owner[keep]
    lengths = np.bincount(owner, minlength=len(ks))
    ends = np.cumsum(lengths)
    for position, k in enumerate(ks):
        chains[k] = flat[ends[position] - lengths[position]:ends[position]]
        closed[k] = bool((closed[k] or loops[position]) and lengths[position] >= 3)


def _edges_of(indices: np.ndarray, closed: bool) -> np.ndarray:
    if closed:
        return np.stack([indices, np.roll(indices, -1)], axis=1)
    return np.stack([indices[:-1], indices[1:]], axis=1)


def _all_edges(chains, closed, ks) -> tuple[np.ndarray, np.ndarray]:
    """The edges (k, 2) of the chains of entities ``ks``, and the entity of each."""
    if not ks:
        return np.zeros((0, 2), np.int64), np.zeros(0, np.int64)
    lengths = np.array([len(chains[k]) for k in ks])
    is_closed = np.array([closed[k] for k in ks], bool)
    flat = np.concatenate([chains[k] for k in ks])
    entity = np.repeat(np.asarray(ks, np.int64), lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    following = np.arange(1, len(flat) + 1)
    last = starts + lengths - 1
    following[last] = starts          # a closed chain's last edge returns to its start
    keep = np.ones(len(flat), bool)
    keep[last[~is_closed]] = False
    return np.stack([flat[keep], flat[following[keep]]], axis=1), entity[keep]


def _canonical(indices: np.ndarray, closed: bool) -> tuple:
    seq = indices.tolist()
    if closed:
        k = seq.index(min(seq))
        forward = seq[k:] + seq[:k]
        backward = [forward[0]] + forward[1:][::-1]
        return ("closed", *min(forward, backward))
    return ("open", *min(seq, seq[::-1]))


# -- noding -------------------------------------------------------------------------------------

def _unique_edges(a: np.ndarray, b: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Distinct undirected edges (k, 2) with lo < hi, and the edge of each (a, b) row."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * n + hi
    keys, inverse = np.unique(key, return_inverse=True)
    return np.stack([keys // n, keys % n], axis=1), inverse.reshape(-1)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance from points p to segments a-b (rows), and the parameter of the closest."""
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.einsum("ij,ij->i", p - a, ab) / np.where(length2 > 0, length2, 1.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1), t


def _node(vertices: np.ndarray, row_a: np.ndarray, row_b: np.ndarray, row_entity: np.ndarray,
          tolerance: float, noise: float, entities: list[Entity], report: _Report):
    """Split the edges (rows, one per entity edge) until no two cross and no vertex lies
    within the tolerance of an edge it is not an end of. Returns the new vertices and rows.
    A vertex split into an edge it misses by more than ``noise`` is reported.
    """
    import shapely

    from .predicates import orient2d_many

    reported_crossings: set[tuple[int, int]] = set()
    reported_touches: set[tuple[int, int]] = set()
    checked_keys = None        # the edges checked in the last round, as keys
    checked_vertices = 0       # the vertices checked against every edge in the last round
    for _ in range(MAX_NODING_ROUNDS):
        n = len(vertices)
        edges, edge_of_row = _unique_edges(row_a, row_b, n)
        keys = (edges[:, 0] << 31) | edges[:, 1]
        # After the first round only what changed needs looking at: the new edges (pieces
        # of split ones) against all, and the new vertices against all edges.
        fresh = np.arange(len(edges)) if checked_keys is None else np.flatnonzero(
            ~np.isin(keys, checked_keys))
        # The first entity drawing each edge, for the messages.
        first_entity = np.full(len(edges), np.iinfo(np.int64).max)
        np.minimum.at(first_entity, edge_of_row, row_entity)
        pa, pb = vertices[edges[:, 0]], vertices[edges[:, 1]]
        splits_edge, splits_vertex = [], []
        # Candidates on a grid when it fits (a spatial hash, no geometry objects to make),
        # else from GEOS's STRtree.
        grid = _Grid(np.minimum(pa, pb) - tolerance, np.maximum(pa, pb) + tolerance)
        is_fresh = np.zeros(len(edges), bool)
        is_fresh[fresh] = True
        if grid.ok:
            lines = tree = None
        else:
            lines = shapely.linestrings(np.stack([pa, pb], axis=1))
            tree = shapely.STRtree(lines)

        # Proper crossings: the exact signs say that each edge has the other's ends on
        # opposite sides.
        if tree is None:
            i, j = grid.overlapping()
            if checked_keys is not None:
                keep = is_fresh[i] | is_fresh[j]
                i, j = i[keep], j[keep]
        elif checked_keys is None:
            i, j = tree.query(lines)
            keep = i < j
            i, j = i[keep], j[keep]
        else:
            q, j = tree.query(lines[fresh])
            i = fresh[q]
            pair = np.unique(np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)[i != j],
                             axis=0)
            i, j = pair[:, 0], pair[:, 1]
        shared = ((edges[i, 0] == edges[j, 0]) | (edges[i, 0] == edges[j, 1])
                  | (edges[i, 1] == edges[j, 0]) | (edges[i, 1] == edges[j, 1]))
        i, j = i[~shared], j[~shared]
        new_points = np.zeros((0, 2))
        if len(i):
            o1 = orient2d_many(pa[i], pb[i], pa[j])
            o2 = orient2d_many(pa[i], pb[i], pb[j])
            cross = (o1 * o2 < 0)
            ii, jj = i[cross], j[cross]
            o3 = orient2d_many(pa[jj], pb[jj], pa[ii])
            o4 = orient2d_many(pa[jj], pb[jj], pb[ii])
            proper = o3 * o4 < 0
            ii, jj = ii[proper], jj[proper]
            if len(ii):
                # The crossing point, in floating point: within rounding of both edges.
                d1, d2 = pb[ii] - pa[ii], pb[jj] - pa[jj]
                denominator = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
                w = pa[jj] - pa[ii]
                t = (w[:, 0] * d2[:, 1] - w[:, 1] * d2[:, 0]) / denominator
                t = np.clip(t, 0.0, 1.0)
                new_points = pa[ii] + t[:, None] * d1
                for k in range(len(ii)):
                    ea, eb = int(first_entity[ii[k]]), int(first_entity[jj[k]])
                    pair = (min(ea, eb), max(ea, eb))
                    if pair in reported_crossings:
                        continue
                    reported_crossings.add(pair)
                    if ea == eb:
                        report.add("self-crossing", entities[ea],
                                   f"crosses itself at {_fmt(new_points[k])}: split there",
                                   new_points[k])
                    else:
                        first, second = entities[pair[0]], entities[pair[1]]
                        report.add("crossing", first, f"crosses {second.where} at "
                                   f"{_fmt(new_points[k])}: both split there", new_points[k])
        # Crossing points near a vertex are that vertex; near each other, one vertex.
        cross_vertex = np.zeros(0, np.int64)
        if len(new_points):
            near = shapely.STRtree(shapely.points(vertices)).query_nearest(
                shapely.points(new_points), max_distance=tolerance, return_distance=False,
                all_matches=False)
            found = np.full(len(new_points), -1, np.int64)
            found[near[0]] = near[1]
            fresh = np.flatnonzero(found < 0)
            if len(fresh):
                merged, index = merge_points(new_points[fresh], tolerance)
                found[fresh] = n + index
                vertices = np.concatenate([vertices, merged])
            cross_vertex = found
            splits_edge += [ii, jj]
            splits_vertex += [cross_vertex, cross_vertex]

        # Vertices on (or within the tolerance of) an edge they are not an end of.
        if tree is None:
            v, e = grid.containing(vertices[:n])
            if checked_keys is not None:
                keep = (v >= checked_vertices) | is_fresh[e]
                v, e = v[keep], e[keep]
            distance, _ = _segment_distance(vertices[v], pa[e], pb[e])
            v, e = v[distance <= tolerance], e[distance <= tolerance]
        elif checked_keys is None:
            v, e = tree.query(shapely.points(vertices[:n]), predicate="dwithin",
                              distance=tolerance)
        else:
            new_v = np.arange(checked_vertices, n)
            q, e_new = tree.query(shapely.points(vertices[new_v]), predicate="dwithin",
                                  distance=tolerance)
            v_fresh, q2 = shapely.STRtree(lines[fresh]).query(
                shapely.points(vertices[:n]), predicate="dwithin", distance=tolerance)
            pair = np.unique(np.stack([np.concatenate([new_v[q], v_fresh]),
                                       np.concatenate([e_new, fresh[q2]])], axis=1), axis=0)
            v, e = pair[:, 0], pair[:, 1]
        checked_keys, checked_vertices = np.sort(keys), n
        inner = (edges[e, 0] != v) & (edges[e, 1] != v)
        v, e = v[inner], e[inner]
        if len(v):
            distance, _ = _segment_distance(vertices[v], pa[e], pb[e])
            for k in np.flatnonzero(distance > noise):
                ev = int(first_entity[e[k]])
                pair = (ev, int(v[k]))
                if pair in reported_touches:
                    continue
                reported_touches.add(pair)
                report.add("vertex-near-edge", entities[ev],
                           f"passes {distance[k]:.3g} from the vertex at "
                           f"{_fmt(vertices[v[k]])}: split there", vertices[v[k]])
            splits_edge.append(e)
            splits_vertex.append(v)
        if not splits_edge:
            return vertices, row_a, row_b, row_entity
        split_e = np.concatenate(splits_edge)
        split_v = np.concatenate(splits_vertex)
        # A crossing merged into one of the edge's own ends splits nothing.
        inner = (edges[split_e, 0] != split_v) & (edges[split_e, 1] != split_v)
        split_e, split_v = split_e[inner], split_v[inner]
        if not len(split_e):
            return vertices, row_a, row_b, row_entity
        edges, row_a, row_b, row_entity = _split(vertices, edges, edge_of_row, row_entity,
                                                 split_e, split_v)
    return vertices, row_a, row_b, row_entity


def _split(vertices, edges, edge_of_row, row_entity, split_e, split_v):
    """The rows after splitting edge ``split_e[k]`` at vertex ``split_v[k]`` for every k."""
    pair = np.unique(np.stack([split_e, split_v], axis=1), axis=0)
    split_e, split_v = pair[:, 0], pair[:, 1]
    a, b = vertices[edges[split_e, 0]], vertices[edges[split_e, 1]]
    ab = b - a
    t = np.einsum("ij,ij->i", vertices[split_v] - a, ab) / np.einsum("ij,ij->i", ab, ab)
    order = np.lexsort((t, split_e))
    split_e, split_v = split_e[order], split_v[order]
    # Each edge becomes the path: its start, the split vertices in order, its end.
    counts = np.bincount(split_e, minlength=len(edges))
    pieces = counts + 1
    start = np.concatenate([[0], np.cumsum(pieces)[:-1]])
    path = np.empty(int(pieces.sum()) + len(edges), np.int64)
    path_start = start + np.arange(len(edges))
    path[path_start] = edges[:, 0]
    path[path_start + pieces] = edges[:, 1]
    offset_in_edge = np.arange(len(split_e)) - np.concatenate(
        [[0], np.cumsum(counts)[:-1]])[split_e]
    path[path_start[split_e] + 1 + offset_in_edge] = split_v
    piece_edge = np.repeat(np.arange(len(edges)), pieces)
    piece_start = np.repeat(path_start, pieces) + (
        np.arange(len(piece_edge)) - np.repeat(start, pieces))
    piece_a, piece_b = path[piece_start], path[piece_start + 1]
    # Every row (an entity's edge) becomes the pieces of its edge.
    row_pieces = pieces[edge_of_row]
    first_piece = np.repeat(start[edge_of_row], row_pieces) + (
        np.arange(int(row_pieces.sum())) - np.repeat(np.cumsum(row_pieces) - row_pieces,
                                                     row_pieces))
    new_a, new_b = piece_a[first_piece], piece_b[first_piece]
    new_entity = np.repeat(row_entity, row_pieces)
    keep = new_a != new_b
    return edges, new_a[keep], new_b[keep], new_entity[keep]


# -- the arrangement --------------------------------------------------------------------------

def arrange(entities: list[Entity], path: str | None = None, *, name: str = "",
            tolerance: float | None = None, gap: float | None = None) -> Arrangement:
    """The geometry of ``entities`` by the rules of this module, with its repairs.

    ``tolerance`` and ``gap`` are absolute distances (default: :data:`MERGE_TOLERANCE` and
    :data:`GAP_TOLERANCE` times the bounding-box diagonal); ``path`` names the file in errors.
    """
    report = _Report()
    if not entities:
        raise InputError("the drawing holds no lines, polylines, curves or shapes", path)
    coordinates = [np.asarray(e.points, np.float64).reshape(-1, 2) for e in entities]
    every = np.concatenate(coordinates) if coordinates else np.zeros((0, 2))
    magnitude = np.abs(every)
    bad_rows = ~np.isfinite(every).all(axis=1)
    bad_rows |= ((magnitude > COORD_MAX) | ((magnitude > 0) & (magnitude < COORD_MIN))).any(
        axis=1)
    if bad_rows.any():
        owner = np.repeat(np.arange(len(entities)), [len(xy) for xy in coordinates])
        entity = entities[int(owner[int(np.argmax(bad_rows))])]
        if not np.isfinite(every[bad_rows]).all():
            raise InputError(f"{entity.where} has a coordinate that is not a finite number",
                             path, entity.line)
        raise InputError(f"{entity.where} has a coordinate out of range: coordinates must "
                         f"be 0 or between {COORD_MIN:g} and {COORD_MAX:g} in magnitude "
                         "(rescale the drawing)", path, entity.line)
    drawn = [k for k, xy in enumerate(coordinates) if len(xy)]
    if not drawn:
        raise InputError("the drawing holds no points", path)
    diagonal = float(np.linalg.norm(every.max(axis=0) - every.min(axis=0)))
    if diagonal == 0:
        raise InputError(f"{entities[drawn[0]].where} is a single point: the drawing has no "
                         "extent", path, entities[drawn[0]].line)
    tolerance = MERGE_TOLERANCE * diagonal if tolerance is None else float(tolerance)
    gap = GAP_TOLERANCE * diagonal if gap is None else float(gap)

    vertices, index = merge_points(every, tolerance)
    moved = np.linalg.norm(every - vertices[index], axis=1)
    chains: list[np.ndarray | None] = [None] * len(entities)
    closed = [e.closed for e in entities]
    counts = np.array([len(coordinates[k]) for k in drawn])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    for k, start, count in zip(drawn, starts.tolist(), counts.tolist(), strict=True):
        chains[k] = index[start:start + count]
    far = np.where(moved > NOISE * diagonal, moved, 0.0)
    for position in np.flatnonzero(np.maximum.reduceat(far, starts) > 0).tolist():
        k, start, count = drawn[position], int(starts[position]), int(counts[position])
        here = far[start:start + count]
        at = int(np.argmax(here))
        report.add("merged-points", entities[k], f"has {int((here > 0).sum())} point(s) "
                   f"within {here.max():.3g} of another, merged (first at "
                   f"{_fmt(coordinates[k][at])})", coordinates[k][at])

    _chains(chains, closed, drawn)
    _join_gaps(vertices, chains, closed, entities, tolerance, gap, report)
    _chains(chains, closed, drawn)

    kept: list[int] = []
    seen: dict[tuple, int] = {}
    label_id: dict[str, int] = {}
    for k, entity in enumerate(entities):
        chain = chains[k]
        if chain is None or not len(chain):
            report.add("zero-length", entity, "holds no points: dropped", (math.nan, math.nan))
            continue
        if len(chain) < 2:
            report.add("zero-length", entity, "has zero length: dropped",
                       vertices[chain[0]])
            continue
        label = label_id.setdefault(entity.label, len(label_id))
        if len(chain) == 2 and not closed[k]:     # a LINE: its key without the general code
            a, b = int(chain[0]), int(chain[1])
            key = (label, min(a, b), max(a, b))
        else:
            key = (label, *_canonical(chain, closed[k]))
        if key in seen:
            report.add("duplicate", entity, f"repeats {entities[seen[key]].where}: dropped",
                       vertices[chain[0]])
            continue
        seen[key] = k
        kept.append(k)

    shape_of: dict[int, object] = {}
    for k in kept:
        if closed[k] and not is_role(entities[k].label, "interface"):
            polygon = _shape_polygon(vertices[chains[k]])
            if polygon is None:
                report.add("flat-loop", entities[k], "encloses no area: taken as a line",
                           vertices[chains[k][0]])
                continue
            shape_of[k] = polygon

    row_ab, row_entity = _all_edges(chains, closed, kept)
    vertices, row_a, row_b, row_entity = _node(vertices, row_ab[:, 0], row_ab[:, 1],
                                               row_entity, tolerance, NOISE * diagonal,
                                               entities, report)
    return _faces(vertices, row_a, row_b, row_entity, entities, shape_of, path, name, report)


def _shape_polygon(points: np.ndarray):
    """The area a closed entity winds around (made valid when it crosses itself), or None."""
    import shapely

    polygon = shapely.polygons(points)
    if not shapely.is_valid(polygon):
        polygon = shapely.make_valid(polygon, method="structure", keep_collapsed=False)
        polygon = shapely.union_all([g for g in shapely.get_parts(polygon)
                                     if g.geom_type in ("Polygon", "MultiPolygon")]) \
            if polygon.geom_type == "GeometryCollection" else polygon
    if polygon.is_empty or not polygon.area > 0:
        return None
    return polygon


def _points_in_boxes(points: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Pairs (point, box) with the point inside the box: the points sorted by x, each box
    takes the run of them within its x range, then y decides."""
    order = np.argsort(points[:, 0], kind="stable")
    xs = points[order, 0]
    first = np.searchsorted(xs, lo[:, 0], "left")
    count = np.searchsorted(xs, hi[:, 0], "right") - first
    box = np.repeat(np.arange(len(lo)), count)
    offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    point = order[np.repeat(first, count) + offset]
    y = points[point, 1]
    inside = (lo[box, 1] <= y) & (y <= hi[box, 1])
    return point[inside], box[inside]


def _join_gaps(vertices, chains, closed, entities, tolerance, gap, report) -> None:
    """Join each open end that meets nothing to the nearest other vertex within ``gap``.

    An end meets something when another chain uses its vertex or passes within the
    tolerance of it (a T-junction).
    """
    import shapely

    open_ks = [k for k, c in enumerate(chains) if c is not None and len(c) > 1
               and not closed[k]]
    if not open_ks or gap <= 0:
        return
    used = np.concatenate([c for c in chains if c is not None])
    degree = np.bincount(used, minlength=len(vertices))
    lengths = np.array([len(chains[k]) for k in open_ks])
    flat = np.concatenate([chains[k] for k in open_ks])
    first = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    last = first + lengths - 1
    # An end counts once in its own chain; any other use means it meets something.
    position = np.concatenate([first, last])
    beside = np.concatenate([first + 1, last - 1])
    owner = np.concatenate([open_ks, open_ks])
    lone = (degree[flat[position]] == 1) & np.tile(flat[first] != flat[last], 2)
    order = np.argsort(np.concatenate([np.arange(len(open_ks))] * 2)[lone], kind="stable")
    ends = list(zip(flat[position][lone][order].tolist(), owner[lone][order].tolist(),
                    flat[beside][lone][order].tolist(), strict=True))
    if not ends:
        return
    end_v = np.array([e[0] for e in ends])
    all_edges, _ = _all_edges(chains, closed, [k for k, c in enumerate(chains)
                                               if c is not None and len(c) > 1])
    # The edges near each end: by their boxes (few ends: numpy; many: an STRtree), then by
    # distance.
    lo = np.minimum(vertices[all_edges[:, 0]], vertices[all_edges[:, 1]]) - tolerance
    hi = np.maximum(vertices[all_edges[:, 0]], vertices[all_edges[:, 1]]) + tolerance
    q, e = _points_in_boxes(vertices[end_v], lo, hi)
    if len(e):
        distance, _ = _segment_distance(vertices[end_v[q]], vertices[all_edges[e, 0]],
                                        vertices[all_edges[e, 1]])
        q, e = q[distance <= tolerance], e[distance <= tolerance]
    touching = (all_edges[e, 0] != end_v[q]) & (all_edges[e, 1] != end_v[q])
    meets = np.zeros(len(ends), bool)
    meets[q[touching]] = True
    ends = [end for end, m in zip(ends, meets.tolist(), strict=True) if not m]
    if not ends:
        return
    end_v = np.array([e[0] for e in ends])
    tree = shapely.STRtree(shapely.points(vertices))
    query, target = tree.query(shapely.points(vertices[end_v]), predicate="dwithin",
                               distance=gap)
    candidates: dict[int, list[int]] = {}
    for q, t in zip(query.tolist(), target.tolist(), strict=True):
        candidates.setdefault(q, []).append(t)
    remap: dict[int, int] = {}
    for q, (v, k, neighbour) in enumerate(ends):
        if v in remap or q not in candidates:
            continue
        options = [t for t in candidates[q] if t != v and t != neighbour and t not in remap]
        chain = chains[k]
        if len(chain) == 2:
            options = [t for t in options if t not in (chain[0], chain[1])]
        if not options:
            continue
        distance = np.linalg.norm(vertices[options] - vertices[v], axis=1)
        target_v = int(options[int(np.argmin(distance))])
        remap[v] = target_v
        report.add("gap", entities[k], f"ends {distance.min():.3g} from the vertex at "
                   f"{_fmt(vertices[target_v])}: joined there", vertices[target_v])
    if remap:
        lookup = np.arange(len(vertices))
        for v, t in remap.items():
            lookup[v] = t
        for k, c in enumerate(chains):
            if c is not None:
                chains[k] = lookup[c]


def _faces(vertices, row_a, row_b, row_entity, entities, shape_of, path, name, report):
    import shapely

    from .cdt import build_cdt

    n = len(vertices)
    edges, edge_of_row = _unique_edges(row_a, row_b, n)
    if not len(edges):
        raise InputError("the drawing has no closed loop to bound the domain: draw its "
                         "boundary as a closed polyline or shape (or as lines that meet end "
                         "to end)", path)
    # The entities over each edge, in drawing order.
    order = np.lexsort((row_entity, edge_of_row))
    cover_edge, cover_entity = edge_of_row[order], row_entity[order]
    distinct = np.r_[True, (cover_edge[1:] != cover_edge[:-1])
                     | (cover_entity[1:] != cover_entity[:-1])]
    cover_edge, cover_entity = cover_edge[distinct], cover_entity[distinct]
    is_open = np.ones(len(entities), bool)
    is_open[list(shape_of)] = False
    # Per entity, computed once: its label's number (in order of first appearance among the
    # entities kept), whether it is an interface, its marker and line.
    labels: dict[str, int] = {}
    entity_label = np.zeros(len(entities), np.int64)
    interface_label = {}
    for k in np.unique(cover_entity).tolist():
        label = entities[k].label
        entity_label[k] = labels.setdefault(label, len(labels) + 1)
        if label not in interface_label:
            interface_label[label] = is_role(label, "interface")
    interface = np.array([interface_label.get(e.label, False) for e in entities], bool)
    line_entity = is_open & ~interface

    # Faces: the components of the constrained Delaunay triangulation of the edges.
    used = np.unique(edges)
    renumber = np.full(n, -1, np.int64)
    renumber[used] = np.arange(len(used))
    no_loop = InputError("the drawing has no closed loop to bound the domain: draw its "
                         "boundary as a closed polyline or shape (or as lines that meet end "
                         "to end)", path)
    graph = Geometry(vertices[used], renumber[edges])
    try:
        graph.check()
    except GeometryError as error:
        if "non-collinear" in error.message:      # lines along one line bound nothing
            raise no_loop from None
        raise error.with_path(path) if path else error from None
    try:
        mesh = build_cdt(graph, convex_hull_fallback=False)
    except GeometryError:
        # The one refusal left for a checked graph: no bounded face.
        raise no_loop from None
    sides = _edge_sides(mesh, vertices[used], renumber[edges])
    component = mesh.components
    n_faces = int(component.max()) + 1 if len(component) else 0
    seeds = _face_seeds(mesh, n_faces)

    # The faces each shape covers (shapes: closed entities; cells: closed by open lines).
    owners_label, owners_order = [], []
    pair_face, pair_owner = [], []
    shape_ks = list(shape_of)
    if shape_ks:
        tree = shapely.STRtree([shape_of[k] for k in shape_ks])
        f, s = tree.query(shapely.points(seeds), predicate="within")
        pair_face.append(f)
        pair_owner.append(s)
        owners_label += [entities[k].label for k in shape_ks]
        owners_order += shape_ks
    cell_of_face, cell_label, cell_order = _cells(sides, n_faces, cover_edge, cover_entity,
                                                  line_entity, entities)
    if len(cell_label):
        faces_in_cells = np.flatnonzero(cell_of_face >= 0)
        pair_face.append(faces_in_cells)
        pair_owner.append(len(owners_label) + cell_of_face[faces_in_cells])
        owners_label += cell_label
        owners_order += cell_order
    pair_face = np.concatenate(pair_face) if pair_face else np.zeros(0, np.int64)
    pair_owner = np.concatenate(pair_owner) if pair_owner else np.zeros(0, np.int64)
    top = _top_owner(pair_face, pair_owner, n_faces, np.array(owners_order, np.int64),
                     seeds, entities, owners_label, report)

    face_label = [owners_label[t] if t >= 0 else "" for t in top.tolist()]
    hole_face = np.array([is_role(label, "hole") and t >= 0
                          for label, t in zip(face_label, top.tolist(), strict=True)], bool)
    gaps = np.flatnonzero(top < 0)
    if len(gaps):
        around = (np.isin(sides[cover_edge, 0], gaps) | np.isin(sides[cover_edge, 1], gaps))
        for f in gaps.tolist():
            rim = around & ((sides[cover_edge, 0] == f) | (sides[cover_edge, 1] == f))
            names = sorted(set(cover_entity[rim].tolist()))
            listed = ", ".join(entities[k].where for k in names[1:4]) + (
                ", ..." if len(names) > 4 else "")
            report.add("gap-face", entities[names[0]] if names else None,
                       f"and {listed} enclose an area at {_fmt(seeds[f])} that lies inside "
                       "none of them: meshed, unlabelled" if listed else
                       f"encloses an area at {_fmt(seeds[f])} that lies inside no shape: "
                       "meshed, unlabelled", seeds[f])
    if not n_faces:
        raise InputError("the drawing has no closed loop to bound the domain: draw its "
                         "boundary as a closed polyline or shape (or as lines that meet end "
                         "to end)", path)
    if hole_face.all():
        raise InputError("every loop of the drawing is a hole: nothing is left to mesh", path)
    for label in face_label:
        labels.setdefault(label, len(labels) + 1)

    # Segments: the edges with a meshed face on either side.
    meshed = np.r_[~hole_face, False]      # index -1 (no face) is the outside
    keep = meshed[sides[:, 0]] | meshed[sides[:, 1]]
    dropped = np.flatnonzero(~keep)
    if len(dropped):
        gone = np.isin(cover_edge, dropped) & is_open[cover_entity]
        for k in np.unique(cover_entity[gone]).tolist():
            e = cover_edge[gone & (cover_entity == k)][0]
            middle = vertices[edges[e]].mean(axis=0)
            report.add("outside", entities[k], f"lies outside the domain (at {_fmt(middle)}): "
                       "dropped there", middle)
    # Marker: the first open entity over the edge, else the first closed one.
    priority = np.where(is_open[cover_entity], 0, 1)
    pick = np.lexsort((cover_entity, priority, cover_edge))
    first = np.r_[True, cover_edge[pick][1:] != cover_edge[pick][:-1]]
    owner = np.empty(len(edges), np.int64)
    owner[cover_edge[pick][first]] = cover_entity[pick][first]
    kept_edges = np.flatnonzero(keep)
    segments = edges[kept_edges]
    owners = owner[kept_edges]
    own_marker = {k: e.marker for k, e in enumerate(entities) if e.marker is not None}
    markers = entity_label[owners].astype(np.int32)
    if own_marker:
        for position, k in enumerate(owners.tolist()):
            if k in own_marker:
                markers[position] = own_marker[k]
    used = np.unique(segments)
    renumber = np.full(n, -1, np.int64)
    renumber[used] = np.arange(len(used))

    region_points, region_ids, region_names, holes = [], [], [], []
    for f in range(n_faces):
        if hole_face[f]:
            holes.append(seeds[f])
        else:
            region_points.append(seeds[f])
            region_ids.append(labels[face_label[f]])
            region_names.append(face_label[f])
    entity_line = [e.line for e in entities]
    lines = None if None in entity_line else np.array(entity_line)[owners].tolist()
    geometry = Geometry(
        vertices[used], renumber[segments], segment_markers=markers,
        holes=np.array(holes, np.float64).reshape(-1, 2),
        region_points=np.array(region_points, np.float64).reshape(-1, 2),
        region_ids=np.array(region_ids, np.int64), region_names=region_names, name=name,
        source=SourceMap(path=path, segment_lines=lines),
        # A label that names a material names its regions; its outline keeps the default
        # name (boundary_<marker>): a physical group's name is unique across dimensions.
        marker_names={number: label for label, number in labels.items()
                      if label and label not in region_names},
    )
    return Arrangement(geometry, report.finish())


def _edge_sides(mesh, points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(m, 2) the face (component) on each side of each edge; -1 where there is none."""
    n = len(points)
    # The triangulation's vertices are the input's (it adds none to a clean graph); map its
    # points back to ours by their coordinates, to be safe.
    if mesh.n_vertices == n and np.array_equal(mesh.points, points):
        mesh_to_ours = np.arange(n)
    else:
        ours = np.unique(np.concatenate([points, mesh.points]), axis=0,
                         return_inverse=True)[1].reshape(-1)
        code_of_ours = np.full(int(ours.max()) + 1, -1, np.int64)
        code_of_ours[ours[:n]] = np.arange(n)
        mesh_to_ours = code_of_ours[ours[n:]]
    triangles = mesh_to_ours[mesh.triangles]
    a = triangles.reshape(-1)
    b = triangles[:, [1, 2, 0]].reshape(-1)
    face = np.repeat(mesh.components.astype(np.int64), 3)
    valid = (a >= 0) & (b >= 0)
    a, b, face = a[valid], b[valid], face[valid]
    key = np.minimum(a, b) * n + np.maximum(a, b)
    edge_key = edges.min(axis=1) * n + edges.max(axis=1)
    order = np.argsort(edge_key)
    position = np.searchsorted(edge_key[order], key)
    position = np.clip(position, 0, len(edges) - 1)
    hit = edge_key[order][position] == key
    edge = order[position[hit]]
    face = face[hit]
    sides = np.full((len(edges), 2), -1, np.int64)
    # Each edge has at most two triangle sides: the first found, then the second.
    by_edge = np.argsort(edge, kind="stable")
    e_sorted, f_sorted = edge[by_edge], face[by_edge]
    first = np.r_[True, e_sorted[1:] != e_sorted[:-1]]
    sides[e_sorted[first], 0] = f_sorted[first]
    sides[e_sorted[~first], 1] = f_sorted[~first]
    return sides


def _face_seeds(mesh, n_faces: int) -> np.ndarray:
    """One point per face: the centroid of its largest triangle (strictly inside the face)."""
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    component = mesh.components
    order = np.lexsort((-area, component))
    first = order[np.r_[True, component[order][1:] != component[order][:-1]]]
    seeds = np.zeros((n_faces, 2))
    seeds[component[first]] = p[first].mean(axis=1)
    return seeds


def _cells(sides, n_faces, cover_edge, cover_entity, line_entity, entities):
    """The cells open lines close among themselves: groups of faces that only such lines
    separate from each other's outside. Returns the cell of each face (-1: none), and each
    cell's label and place in the drawing."""
    m = len(sides)
    on_line = np.zeros(m, bool)
    on_line[cover_edge[line_entity[cover_entity]]] = True
    outside = n_faces
    a = np.where(sides[:, 0] >= 0, sides[:, 0], outside)
    b = np.where(sides[:, 1] >= 0, sides[:, 1], outside)
    join = ~on_line & (sides >= 0).any(axis=1)
    group = _components(n_faces + 1, a[join], b[join])
    if not on_line.any():
        return np.full(n_faces, -1, np.int64), [], []
    outer = group[outside]
    cell_groups = np.unique(group[:n_faces][group[:n_faces] != outer])
    cell_index = np.full(n_faces + 1, -1, np.int64)
    cell_index[cell_groups] = np.arange(len(cell_groups))
    cell_of_face = cell_index[group[:n_faces]]
    # The lines on a cell's rim: edges on a line with the cell on one side only.
    ga, gb = cell_index[group[a]], cell_index[group[b]]
    rim = on_line & (ga != gb)
    cover_line = line_entity[cover_entity] & rim[cover_edge]
    edge_k, entity_k = cover_edge[cover_line], cover_entity[cover_line]
    cell_k = np.concatenate([ga[edge_k], gb[edge_k]])
    entity_k = np.concatenate([entity_k, entity_k])
    inside = cell_k >= 0
    cell_k, entity_k = cell_k[inside], entity_k[inside]
    names = sorted({entities[k].label for k in np.unique(entity_k).tolist()})
    name_id = {name: i for i, name in enumerate(names)}
    label_of = np.array([name_id.get(e.label, -1) for e in entities], np.int64)
    n_cells = len(cell_groups)
    low = np.full(n_cells, len(names), np.int64)
    high = np.full(n_cells, -1, np.int64)
    first = np.full(n_cells, len(entities), np.int64)
    np.minimum.at(low, cell_k, label_of[entity_k])
    np.maximum.at(high, cell_k, label_of[entity_k])
    np.minimum.at(first, cell_k, entity_k)
    cell_label = [names[lo] if lo == hi else "" for lo, hi in zip(low.tolist(), high.tolist(),
                                                                  strict=True)]
    return cell_of_face, cell_label, [int(k) if k < len(entities) else 0
                                      for k in first.tolist()]


def _top_owner(pair_face, pair_owner, n_faces, owner_order, seeds, entities, owner_label,
               report) -> np.ndarray:
    """The top shape over each face (-1: none): higher when nested inside another, then
    later in the drawing. Overlaps that are not nestings are reported."""
    top = np.full(n_faces, -1, np.int64)
    if not len(pair_face):
        return top
    n_owners = len(owner_order)
    faces_of = np.bincount(pair_owner, minlength=n_owners)
    # Co-occurrence of owners on faces: for every face, every ordered pair of its owners.
    order = np.argsort(pair_face, kind="stable")
    pf, po = pair_face[order], pair_owner[order]
    starts = np.flatnonzero(np.r_[True, pf[1:] != pf[:-1]])
    counts = np.diff(np.r_[starts, len(pf)])
    multi = np.flatnonzero(counts > 1)
    together: dict[tuple[int, int], int] = {}
    witness: dict[tuple[int, int], int] = {}
    for g in multi.tolist():
        members = po[starts[g]:starts[g] + counts[g]].tolist()
        face = int(pf[starts[g]])
        for x in members:
            for y in members:
                if x != y:
                    together[(x, y)] = together.get((x, y), 0) + 1
                    witness.setdefault((x, y), face)
    depth = np.zeros(n_owners, np.int64)
    for (x, _y), count in together.items():
        if count == faces_of[x]:          # x lies wholly inside y
            depth[x] += 1
    for (x, y), count in together.items():
        if x < y and count < faces_of[x] and count < faces_of[y]:
            upper, lower = (x, y) if owner_order[x] > owner_order[y] else (y, x)
            seed = seeds[witness[(x, y)]]
            report.add("overlap", entities[int(owner_order[lower])],
                       f"overlaps {entities[int(owner_order[upper])].where} (both hold "
                       f"{_fmt(seed)}): where they overlap, the later one's label "
                       f"{owner_label[upper]!r} holds", seed)
    rank = np.lexsort((owner_order, depth))
    position = np.empty(n_owners, np.int64)
    position[rank] = np.arange(n_owners)
    best = np.full(n_faces, -1, np.int64)
    np.maximum.at(best, pair_face, position[pair_owner])
    top[best >= 0] = rank[best[best >= 0]]
    return top


# -- a planar straight-line graph, healed (the app's own drawing) ---------------------------

def heal_graph(vertices, segments, markers, *, tolerance: float | None = None):
    """The graph (vertices, segments, markers) noded by the rules of this module: vertices
    within ``tolerance`` (default :data:`MERGE_TOLERANCE` of the diagonal) merged, segments
    split where they cross or pass a vertex, duplicates dropped. Returns the healed
    vertices, segments and markers (a split segment's pieces keep its marker), and the
    repairs. The app's outlines go through here, so that outer boundaries drawn over each
    other are meshed as their union, the crossing edges as interfaces."""
    v = np.asarray(vertices, np.float64).reshape(-1, 2)
    s = np.asarray(segments, np.int64).reshape(-1, 2)
    m = np.asarray(markers, np.int32).reshape(-1)
    report = _Report()
    if not len(s) or not len(v):
        return v, s, m, []
    diagonal = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    tolerance = MERGE_TOLERANCE * diagonal if tolerance is None else float(tolerance)
    merged, index = merge_points(v, tolerance)
    entities = [Entity(v[pair], False, where=f"segment {k}", marker=int(m[k]))
                for k, pair in enumerate(s.tolist())]
    a, b = index[s[:, 0]], index[s[:, 1]]
    keep = a != b
    for k in np.flatnonzero(~keep).tolist():
        report.add("zero-length", entities[k], "has zero length: dropped", v[s[k, 0]])
    rows = np.flatnonzero(keep)
    healed, row_a, row_b, row_entity = _node(merged, a[keep], b[keep], rows, tolerance,
                                             NOISE * diagonal, entities, report)
    edges, edge_of_row = _unique_edges(row_a, row_b, len(healed))
    owner = np.full(len(edges), np.iinfo(np.int64).max)
    np.minimum.at(owner, edge_of_row, row_entity)
    used = np.unique(np.concatenate([edges.reshape(-1), np.arange(len(merged))]))
    renumber = np.full(len(healed), -1, np.int64)
    renumber[used] = np.arange(len(used))
    return healed[used], renumber[edges], m[owner].astype(np.int32), report.finish()
