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
1e-4 of the diagonal): lines whose ends almost meet close into loops. Ends are joined in
drawing order; an end that an earlier one was joined onto meets it, and stays.

**Dropped.** An entity whose points all merge into one (zero length), and an entity that
repeats an earlier one with the same label (the same points, in either direction).

**Noding.** Edges are split where they cross (each other, or their own entity) and where a
vertex lies on them, so that what is left is a planar straight-line graph: candidate pairs
come from a spatial hash (or GEOS's STRtree, through shapely, where the hash would do much
more work than it finds), crossings are decided with the exact predicates
(:mod:`meshcore.predicates`). All of it works on arrays of all the entities at once (only
polylines, for duplicates, and ends left open, for gaps, are looked at one by one): a
drawing of 1e5 LINEs is healed in about a second (benchmarks/bench_heal.py).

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
from .geometry import COORD_RANGE_TEXT, Geometry, SourceMap, out_of_range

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

    def add_each(self, kind: str, items, repair) -> None:
        """Count a repair of ``kind`` for each of ``items``, and make the message (``repair``
        of the item: entity, message, point) only for those that will be listed."""
        items = np.asarray(items).tolist()
        room = max(0, MAX_REPORTS_PER_KIND - self.counts.get(kind, 0))
        for item in items[:room]:
            self.add(kind, *repair(item))
        self.counts[kind] = self.counts.get(kind, 0) + len(items) - min(room, len(items))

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

    points = np.ascontiguousarray(np.asarray(points, np.float64).reshape(-1, 2) + 0.0)
    if not len(points):                                        # (+ 0.0: -0.0 is 0.0)
        return points.copy(), np.zeros(0, np.int64)
    # The distinct points, as complex numbers: one sort of 1-D keys, where np.unique with
    # axis=0 sorts rows through a structured view, three times slower.
    _, first, inverse = np.unique(points.view(np.complex128).reshape(-1), return_index=True,
                                  return_inverse=True)
    inverse = inverse.reshape(-1)
    # Number the distinct points in order of first appearance.
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order))
    unique = points[first[order]]
    inverse = rank[inverse]
    label = np.arange(len(unique))
    if tolerance > 0 and len(unique) > 1:
        i, j = _near_pairs(unique, tolerance)
        label = _components(len(unique), i, j)
    # Each group's vertex is its earliest point (the smallest rank, which is the label).
    groups, vertex_of = np.unique(label, return_inverse=True)
    return unique[groups], vertex_of.reshape(-1)[inverse]


def _runs(first: np.ndarray, count: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For runs ``first[r] .. first[r] + count[r] - 1``: the run of each member, and the
    member (``first[run] + offset``)."""
    run = np.repeat(np.arange(len(count)), count)
    offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return run, np.repeat(first, count) + offset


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
        # Looked up in sorted order: the bisections then walk the keys in one direction.
        target = sorted_key + (dx * width + dy)
        first = np.searchsorted(sorted_key, target, "left")
        count = np.searchsorted(sorted_key, target, "right") - first
        i, j = _runs(first, count)
        i, j = order[i], order[j]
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


def _points_within(queries: np.ndarray, points: np.ndarray, distance: float):
    """The pairs (query, point) at most ``distance`` apart, and that distance.

    The points in cells ``distance`` wide, sorted by cell: a query's partners lie in its
    cell or the eight around it. When the cells would be too many to number, GEOS's STRtree
    finds the candidates instead.
    """
    origin = points.min(axis=0) - distance
    extent = (points.max(axis=0) - origin) / distance
    if not (extent < 2.0**30).all():
        import shapely

        q, j = shapely.STRtree(shapely.points(points)).query(
            _boxes(queries - distance, queries + distance))
    else:
        width = int(extent[1]) + 3
        cell = np.floor((points - origin) / distance).astype(np.int64)
        key = cell[:, 0] * width + cell[:, 1]
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        cell = np.floor((queries - origin) / distance).astype(np.int64)
        query_key = cell[:, 0] * width + cell[:, 1]
        found_q, found_j = [], []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                target = query_key + (dx * width + dy)
                first = np.searchsorted(sorted_key, target, "left")
                count = np.searchsorted(sorted_key, target, "right") - first
                q, j = _runs(first, count)
                found_q.append(q)
                found_j.append(order[j])
        q, j = np.concatenate(found_q), np.concatenate(found_j)
    d = np.hypot(*(points[j] - queries[q]).T)
    near = d <= distance
    return q[near], j[near], d[near]


class _Grid:
    """Boxes (closed, axis-aligned), and the queries the noding makes of them: which pairs
    overlap, which meet other boxes, which hold given points.

    A spatial hash answers with array operations: square cells as wide as the median box,
    each box entered in every cell it covers. Where that would do much more work than it
    finds (boxes far bigger than the cells: long diagonal edges among many short ones; or
    many boxes crowded in a few cells: a dense detail in a sparse drawing), GEOS's STRtree
    answers instead, which takes O(log n) per box wherever the boxes lie.
    """

    # Work (entries, candidate pairs) allowed per box before the tree answers instead.
    WORK_PER_BOX = 32

    def __init__(self, lo: np.ndarray, hi: np.ndarray):
        self.lo, self.hi = lo, hi
        self.x0, self.y0 = np.ascontiguousarray(lo[:, 0]), np.ascontiguousarray(lo[:, 1])
        self.x1, self.y1 = np.ascontiguousarray(hi[:, 0]), np.ascontiguousarray(hi[:, 1])
        self._tree = None
        size = np.maximum(self.x1 - self.x0, self.y1 - self.y0)
        self.cell = float(np.median(size)) if len(size) else 1.0
        extent = float(np.max(hi.max(axis=0) - lo.min(axis=0))) if len(lo) else 1.0
        if not self.cell > 0:
            self.cell = extent / max(1.0, np.sqrt(len(lo))) or 1.0
        self.origin = lo.min(axis=0) if len(lo) else np.zeros(2)
        self.cx0, self.cy0 = self._cell(self.x0, 0), self._cell(self.y0, 1)
        cx1, cy1 = self._cell(self.x1, 0), self._cell(self.y1, 1)
        self.width = int(cy1.max(initial=0)) + 2
        self.top = (int(cx1.max(initial=0)), int(cy1.max(initial=0)))   # the last cells
        nx, ny = cx1 - self.cx0 + 1, cy1 - self.cy0 + 1
        count = nx * ny
        self.n_entries = int(count.sum())
        self.ok = self.n_entries <= self._budget(len(lo))
        if not self.ok:
            return
        box, t = _runs(np.zeros(len(lo), np.int64), count)
        key = (self.cx0[box] + t % nx[box]) * self.width + self.cy0[box] + t // nx[box]
        order = np.argsort(key, kind="stable")     # by cell, then by box
        self.key, self.box = key[order], box[order]

    def _budget(self, n: int) -> int:
        return self.WORK_PER_BOX * (len(self.lo) + n) + 100_000

    def _cell(self, coordinate: np.ndarray, axis: int) -> np.ndarray:
        return np.floor((coordinate - self.origin[axis]) / self.cell).astype(np.int64)

    def cells(self, points: np.ndarray) -> np.ndarray:
        return np.stack([self._cell(points[:, 0], 0), self._cell(points[:, 1], 1)], axis=1)

    def tree(self):
        import shapely

        if self._tree is None:
            self._tree = shapely.STRtree(_boxes(self.lo, self.hi))
        return self._tree

    def _meet(self, i: np.ndarray, x0, y0, x1, y1) -> np.ndarray:
        """Whether box ``i[k]`` overlaps box (x0, y0, x1, y1)[k]."""
        return ((self.x0[i] <= x1) & (x0 <= self.x1[i]) & (self.y0[i] <= y1)
                & (y0 <= self.y1[i]))

    def overlapping(self) -> tuple[np.ndarray, np.ndarray]:
        """The pairs i < j of boxes that overlap (touching counts)."""
        if self.ok:
            key, box = self.key, self.box
            start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
            size = np.diff(np.r_[start, len(key)])
            # Each entry pairs with the entries after it in its cell (boxes ascending).
            partners = np.repeat(start + size, size) - np.arange(len(key)) - 1
            if int(partners.sum()) <= self._budget(0):
                first, second = _runs(np.arange(1, len(key) + 1), partners)
                i, j = box[first], box[second]
                # A pair shares several cells when both boxes are big: keep it in one, the
                # cell of the corner where their overlap starts.
                here = (np.maximum(self.cx0[i], self.cx0[j]) * self.width
                        + np.maximum(self.cy0[i], self.cy0[j])) == key[first]
                i, j = i[here], j[here]
                meet = self._meet(i, self.x0[j], self.y0[j], self.x1[j], self.y1[j])
                return i[meet], j[meet]
        i, j = self.tree().query(_boxes(self.lo, self.hi))
        keep = i < j
        return i[keep], j[keep]

    def meeting(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The pairs (query, box) of query boxes ``lo``-``hi`` and boxes that overlap."""
        if not len(lo):
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        if self.ok:
            qx0, qy0 = self._cell(lo[:, 0], 0), self._cell(lo[:, 1], 1)
            c0x, c0y = np.maximum(qx0, 0), np.maximum(qy0, 0)
            nx = np.maximum(np.minimum(self._cell(hi[:, 0], 0), self.top[0]) - c0x + 1, 0)
            ny = np.maximum(np.minimum(self._cell(hi[:, 1], 1), self.top[1]) - c0y + 1, 0)
            count = nx * ny
            if int(count.sum()) <= self._budget(len(lo)):
                query, t = _runs(np.zeros(len(lo), np.int64), count)
                key = (c0x[query] + t % nx[query]) * self.width + c0y[query] + t // nx[query]
                first = np.searchsorted(self.key, key, "left")
                found = np.searchsorted(self.key, key, "right") - first
                if int(found.sum()) <= self._budget(len(lo)):
                    entry, member = _runs(first, found)
                    q, b = query[entry], self.box[member]
                    # Each pair once: in the cell where their overlap starts.
                    here = (np.maximum(qx0[q], self.cx0[b]) * self.width
                            + np.maximum(qy0[q], self.cy0[b])) == key[entry]
                    q, b = q[here], b[here]
                    meet = self._meet(b, lo[q, 0], lo[q, 1], hi[q, 0], hi[q, 1])
                    return q[meet], b[meet]
        q, b = self.tree().query(_boxes(lo, hi))
        return q, b

    def containing(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The pairs (point, box) with the point in the (closed) box."""
        if self.ok:
            x, y = points[:, 0], points[:, 1]
            cx, cy = self._cell(x, 0), self._cell(y, 1)
            inside = (cx >= 0) & (cy >= 0) & (cy < self.width)
            key = np.where(inside, cx * self.width + cy, -1)
            first = np.searchsorted(self.key, key, "left")
            count = np.where(inside, np.searchsorted(self.key, key, "right") - first, 0)
            if int(count.sum()) <= self._budget(len(points)):
                point, member = _runs(first, count)
                box = self.box[member]
                px, py = x[point], y[point]
                keep = self._meet(box, px, py, px, py)
                return point[keep], box[keep]
        import shapely

        return self.tree().query(shapely.points(points))


_DIRECT_WORK = 4_000_000   # box comparisons made directly rather than through a hash


def _boxes_meeting(lo_q, hi_q, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The pairs (query, box) of query boxes and boxes that overlap (closed; a point is a
    box with lo = hi), by comparing each query with every box: for a few queries."""
    found_q, found_b = [], []
    chunk = max(1, _DIRECT_WORK // max(1, 4 * len(lo)))
    for start in range(0, len(lo_q), chunk):
        ql, qh = lo_q[start:start + chunk], hi_q[start:start + chunk]
        meet = ((ql[:, None, 0] <= hi[None, :, 0]) & (lo[None, :, 0] <= qh[:, None, 0])
                & (ql[:, None, 1] <= hi[None, :, 1]) & (lo[None, :, 1] <= qh[:, None, 1]))
        q, b = np.nonzero(meet)
        found_q.append(start + q)
        found_b.append(b)
    if not found_q:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(found_q).astype(np.int64), np.concatenate(found_b).astype(np.int64)


def _boxes(lo: np.ndarray, hi: np.ndarray):
    import shapely

    return shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])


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


# -- the chains of vertices of the entities -----------------------------------------------------
#
# All entities' chains are held together, flat: ``flat`` the vertex of each point, ``owner``
# its entity (ascending: each entity's points in a run, in order), ``closed`` per entity.

def _runs_of(owner: np.ndarray, n_entities: int) -> tuple[np.ndarray, np.ndarray]:
    """The start and length of each entity's run in the flat chains."""
    lengths = np.bincount(owner, minlength=n_entities)
    return np.cumsum(lengths) - lengths, lengths


def _clean_chains(flat, owner, closed):
    """The chains without repeated vertices: a chain whose last vertex is its first is
    closed (and loses the repeat); a closed chain of fewer than three vertices is open."""
    keep = np.ones(len(flat), bool)
    keep[1:] = (flat[1:] != flat[:-1]) | (owner[1:] != owner[:-1])
    flat, owner = flat[keep], owner[keep]
    starts, lengths = _runs_of(owner, len(closed))
    last = starts + lengths - 1
    loops = lengths > 1
    loops[loops] = flat[starts[loops]] == flat[last[loops]]
    keep = np.ones(len(flat), bool)
    keep[last[loops]] = False
    lengths = lengths - loops
    return flat[keep], owner[keep], (closed | loops) & (lengths >= 3)


def _chain_edges(flat, owner, closed, take=None) -> tuple[np.ndarray, np.ndarray]:
    """The edges (k, 2) of the chains (of the entities where ``take``), and the entity of
    each: a closed chain's last edge returns to its start."""
    starts, lengths = _runs_of(owner, len(closed))
    following = np.arange(1, len(flat) + 1)
    drawn = lengths > 0
    last = (starts + lengths - 1)[drawn]
    following[last] = starts[drawn]
    keep = np.ones(len(flat), bool)
    keep[last[~closed[drawn]]] = False
    if take is not None:
        keep &= take[owner]
    return np.stack([flat[keep], flat[following[keep]]], axis=1), owner[keep]


def _canonical(indices: np.ndarray, closed: bool) -> tuple:
    seq = indices.tolist()
    if closed:
        k = seq.index(min(seq))
        forward = seq[k:] + seq[:k]
        backward = [forward[0]] + forward[1:][::-1]
        return ("closed", *min(forward, backward))
    return ("open", *min(seq, seq[::-1]))


def _duplicates(flat, owner, closed, label_code, live) -> tuple[np.ndarray, np.ndarray]:
    """The entities (among ``live``) that repeat an earlier one with the same label (the
    same vertices, in either direction, from any start if closed), and the earlier one."""
    starts, lengths = _runs_of(owner, len(closed))
    # LINEs (two vertices, open), the bulk of a LINE soup, by sorting their keys.
    line = np.flatnonzero(live & (lengths == 2) & ~closed)
    a, b = flat[starts[line]], flat[starts[line] + 1]
    lo, hi, code = np.minimum(a, b), np.maximum(a, b), label_code[line]
    order = np.lexsort((line, hi, lo, code))
    lo, hi, code = lo[order], hi[order], code[order]
    same = np.zeros(len(order), bool)
    same[1:] = (lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1]) & (code[1:] == code[:-1])
    group_start = np.maximum.accumulate(np.where(~same, np.arange(len(order)), 0))
    repeats, of = [line[order][same]], [line[order][group_start][same]]
    # The others one by one.
    seen: dict[tuple, int] = {}
    others_repeat, others_of = [], []
    for k in np.flatnonzero(live & ((lengths > 2) | closed)).tolist():
        key = (int(label_code[k]), *_canonical(flat[starts[k]:starts[k] + lengths[k]],
                                               bool(closed[k])))
        if key in seen:
            others_repeat.append(k)
            others_of.append(seen[key])
        else:
            seen[key] = k
    repeats.append(np.array(others_repeat, np.int64))
    of.append(np.array(others_of, np.int64))
    return np.concatenate(repeats), np.concatenate(of)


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

    from .predicates import orient2d_many

    reported_crossings: list[np.ndarray] = []     # pairs of entities, as keys
    reported_touches: list[np.ndarray] = []       # pairs (entity, vertex), as keys
    checked_keys = None        # the edges checked in the last round, as keys
    checked_vertices = 0       # the vertices checked against every edge in the last round
    for _ in range(MAX_NODING_ROUNDS):
        n = len(vertices)
        edges, edge_of_row = _unique_edges(row_a, row_b, n)
        keys = (edges[:, 0] << 31) | edges[:, 1]
        # The first entity drawing each edge, for the messages.
        first_entity = np.full(len(edges), np.iinfo(np.int64).max)
        np.minimum.at(first_entity, edge_of_row, row_entity)
        pa, pb = vertices[edges[:, 0]], vertices[edges[:, 1]]
        lo, hi = np.minimum(pa, pb) - tolerance, np.maximum(pa, pb) + tolerance
        splits_edge, splits_vertex = [], []
        if checked_keys is None:
            # Every pair of edges whose boxes meet, every vertex in every box.
            grid = _Grid(lo, hi)
            i, j = grid.overlapping()
            v, e = grid.containing(vertices)
        else:
            # After the first round only what changed needs looking at: the new edges
            # (pieces of split ones) against all, the new vertices against all edges, the
            # old vertices against the new edges. Few of them (as when a line along another
            # is split one vertex a round) are compared with everything directly, without
            # hashing all the edges again.
            fresh = np.flatnonzero(~np.isin(keys, checked_keys))
            new_points = vertices[checked_vertices:]
            if (len(fresh) + len(new_points)) * len(edges) <= _DIRECT_WORK:
                q, j = _boxes_meeting(lo[fresh], hi[fresh], lo, hi)
                v_new, e_all = _boxes_meeting(new_points, new_points, lo, hi)
            else:
                grid = _Grid(lo, hi)
                q, j = grid.meeting(lo[fresh], hi[fresh])
                v_new, e_all = grid.containing(new_points)
            i = fresh[q]
            pair = np.unique(np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)[i != j],
                             axis=0)
            i, j = pair[:, 0], pair[:, 1]
            if len(fresh) * checked_vertices <= _DIRECT_WORK:
                v_old, q = _boxes_meeting(vertices[:checked_vertices],
                                          vertices[:checked_vertices], lo[fresh], hi[fresh])
            else:
                v_old, q = _Grid(lo[fresh], hi[fresh]).containing(vertices[:checked_vertices])
            pair = np.unique(np.stack([np.concatenate([checked_vertices + v_new, v_old]),
                                       np.concatenate([e_all, fresh[q]])], axis=1), axis=0)
            v, e = pair[:, 0], pair[:, 1]
        checked_keys, checked_vertices = np.sort(keys), n

        # Proper crossings: the exact signs say that each edge has the other's ends on
        # opposite sides.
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
                ea, eb = first_entity[ii], first_entity[jj]
                fresh_pairs = _first_time(np.minimum(ea, eb), np.maximum(ea, eb),
                                          reported_crossings)
                _report_crossings(report, entities, ea, eb, new_points, fresh_pairs)
        # Crossing points near a vertex are that vertex; near each other, one vertex.
        cross_vertex = np.zeros(0, np.int64)
        if len(new_points):
            found = np.full(len(new_points), -1, np.int64)
            if tolerance > 0:
                q, near, distance = _points_within(new_points, vertices, tolerance)
                order = np.lexsort((near, distance, q))      # the nearest first
                q, near = q[order], near[order]
                first = np.ones(len(q), bool)
                first[1:] = q[1:] != q[:-1]
                found[q[first]] = near[first]
            fresh = np.flatnonzero(found < 0)
            if len(fresh):
                merged, index = merge_points(new_points[fresh], tolerance)
                found[fresh] = n + index
                vertices = np.concatenate([vertices, merged])
            cross_vertex = found
            splits_edge += [ii, jj]
            splits_vertex += [cross_vertex, cross_vertex]

        # Vertices on (or within the tolerance of) an edge they are not an end of.
        inner = (edges[e, 0] != v) & (edges[e, 1] != v)
        v, e = v[inner], e[inner]
        distance, _ = _segment_distance(vertices[v], pa[e], pb[e])
        v, e, distance = v[distance <= tolerance], e[distance <= tolerance], \
            distance[distance <= tolerance]
        if len(v):
            ev = first_entity[e]
            far = np.flatnonzero(distance > noise)
            far = far[_first_time(ev[far], v[far], reported_touches)]
            _report_touches(report, entities, ev, v, vertices, distance, far)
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


def _report_crossings(report, entities, ea, eb, points, ks) -> None:
    """Report crossing ``k`` of edges of entities ``ea[k]`` and ``eb[k]`` at ``points[k]``,
    for each k of ``ks``."""
    report.add_each("self-crossing", ks[ea[ks] == eb[ks]], lambda k: (
        entities[int(ea[k])], f"crosses itself at {_fmt(points[k])}: split there", points[k]))

    def crossing(k):
        first, second = sorted((int(ea[k]), int(eb[k])))
        return (entities[first], f"crosses {entities[second].where} at {_fmt(points[k])}: "
                "both split there", points[k])

    report.add_each("crossing", ks[ea[ks] != eb[ks]], crossing)


def _report_touches(report, entities, edge_entity, v, vertices, distance, ks) -> None:
    """Report vertex ``v[k]`` split into an edge of entity ``edge_entity[k]`` it misses by
    ``distance[k]``, for each k of ``ks``."""
    report.add_each("vertex-near-edge", ks, lambda k: (
        entities[int(edge_entity[k])], f"passes {distance[k]:.3g} from the vertex at "
        f"{_fmt(vertices[v[k]])}: split there", vertices[v[k]]))


def _first_time(a: np.ndarray, b: np.ndarray, reported: list[np.ndarray]) -> np.ndarray:
    """The positions of the pairs (a, b) not reported before (nor earlier in the arrays),
    which are then recorded as reported: a pair is reported once."""
    key = (a.astype(np.int64) << 32) | b.astype(np.int64)
    _, first = np.unique(key, return_index=True)
    first = np.sort(first)
    if reported:
        first = first[~np.isin(key[first], np.concatenate(reported))]
    reported.append(key[first])
    return first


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

def _entity_points(entities: list[Entity]) -> tuple[np.ndarray, np.ndarray]:
    """Every point of the entities, in order, (N, 2) float64, and how many each has."""
    points = [e.points for e in entities]
    try:     # at once, when each entity holds a (k, 2) array (or a list of pairs)
        every = np.concatenate(points).astype(np.float64, copy=False)
        counts = np.fromiter(map(len, points), np.int64, len(points))
        if every.ndim == 2 and every.shape[1] == 2 and len(every) == counts.sum():
            return np.ascontiguousarray(every), counts
    except (ValueError, TypeError):
        pass
    coordinates = [np.asarray(p, np.float64).reshape(-1, 2) for p in points]
    return (np.concatenate(coordinates),
            np.fromiter(map(len, coordinates), np.int64, len(coordinates)))


def arrange(entities: list[Entity], path: str | None = None, *, name: str = "",
            tolerance: float | None = None, gap: float | None = None) -> Arrangement:
    """The geometry of ``entities`` by the rules of this module, with its repairs.

    ``tolerance`` and ``gap`` are absolute distances (default: :data:`MERGE_TOLERANCE` and
    :data:`GAP_TOLERANCE` times the bounding-box diagonal); ``path`` names the file in errors.
    """
    report = _Report()
    if not entities:
        raise InputError("the drawing holds no lines, polylines, curves or shapes", path)
    n_entities = len(entities)
    every, counts = _entity_points(entities)
    owner = np.repeat(np.arange(n_entities), counts)
    bad_rows = ~np.isfinite(every).all(axis=1) | out_of_range(every)
    if bad_rows.any():
        entity = entities[int(owner[int(np.argmax(bad_rows))])]
        if not np.isfinite(every[bad_rows]).all():
            raise InputError(f"{entity.where} has a coordinate that is not a finite number",
                             path, entity.line)
        raise InputError(f"{entity.where} has a coordinate out of range: {COORD_RANGE_TEXT} "
                         "(rescale the drawing)", path, entity.line)
    if not len(every):
        raise InputError("the drawing holds no points", path)
    diagonal = float(np.linalg.norm(every.max(axis=0) - every.min(axis=0)))
    if diagonal == 0:
        first = entities[int(owner[0])]
        raise InputError(f"{first.where} is a single point: the drawing has no extent", path,
                         first.line)
    tolerance = MERGE_TOLERANCE * diagonal if tolerance is None else float(tolerance)
    gap = GAP_TOLERANCE * diagonal if gap is None else float(gap)

    vertices, index = merge_points(every, tolerance)
    moved = np.linalg.norm(every - vertices[index], axis=1)
    far = np.where(moved > NOISE * diagonal, moved, 0.0)
    point_start = np.cumsum(counts) - counts

    def merged(k):
        here = far[point_start[k]:point_start[k] + counts[k]]
        at = point_start[k] + int(np.argmax(here))
        return (entities[k], f"has {int((here > 0).sum())} point(s) within {here.max():.3g} "
                f"of another, merged (first at {_fmt(every[at])})", every[at])

    report.add_each("merged-points", np.unique(owner[far > 0]), merged)

    closed = np.array([e.closed for e in entities], bool).reshape(n_entities)
    flat, owner, closed = _clean_chains(index, owner, closed)
    flat = _join_gaps(vertices, flat, owner, closed, entities, tolerance, gap, report)
    flat, owner, closed = _clean_chains(flat, owner, closed)

    starts, lengths = _runs_of(owner, n_entities)
    labels = [e.label for e in entities]
    code_label = list(dict.fromkeys(labels))         # in order of first appearance
    codes = {label: code for code, label in enumerate(code_label)}
    label_code = np.fromiter(map(codes.__getitem__, labels), np.int64, n_entities)
    report.add_each("zero-length", np.flatnonzero(lengths == 0), lambda k: (
        entities[k], "holds no points: dropped", (math.nan, math.nan)))
    report.add_each("zero-length", np.flatnonzero(lengths == 1), lambda k: (
        entities[k], "has zero length: dropped", vertices[flat[starts[k]]]))
    kept = lengths >= 2
    repeats, of = _duplicates(flat, owner, closed, label_code, kept)
    order = np.argsort(repeats)
    repeats, of = repeats[order], of[order]
    first_of = dict(zip(repeats.tolist(), of.tolist(), strict=True))
    report.add_each("duplicate", repeats, lambda k: (
        entities[k], f"repeats {entities[first_of[k]].where}: dropped",
        vertices[flat[starts[k]]]))
    kept[repeats] = False

    interface_code = np.array([is_role(label, "interface") for label in code_label], bool)
    shape_ks = np.flatnonzero(kept & closed & ~interface_code[label_code])
    polygons = _shape_polygons(vertices, flat, owner, shape_ks)
    flat_loops = shape_ks[[p is None for p in polygons]]
    report.add_each("flat-loop", flat_loops, lambda k: (
        entities[k], "encloses no area: taken as a line", vertices[flat[starts[k]]]))
    shape_of = {k: p for k, p in zip(shape_ks.tolist(), polygons, strict=True) if p is not None}

    row_ab, row_entity = _chain_edges(flat, owner, closed, kept)
    vertices, row_a, row_b, row_entity = _node(vertices, row_ab[:, 0], row_ab[:, 1],
                                               row_entity, tolerance, NOISE * diagonal,
                                               entities, report)
    return _faces(vertices, row_a, row_b, row_entity, entities, shape_of, label_code,
                  code_label, path, name, report)


def _shape_polygons(vertices, flat, owner, ks) -> list:
    """The area each closed entity ``ks`` winds around (made valid when it crosses itself),
    or None when it encloses none."""
    import shapely

    if not len(ks):
        return []
    position = np.full(int(owner.max()) + 1 if len(owner) else 0, -1, np.int64)
    position[ks] = np.arange(len(ks))
    ring = position[owner]
    take = ring >= 0
    polygons = shapely.polygons(shapely.linearrings(vertices[flat[take]], indices=ring[take]))
    valid = shapely.is_valid(polygons)
    for i in np.flatnonzero(~valid).tolist():
        polygons[i] = _made_valid(polygons[i])
    empty = shapely.is_empty(polygons) | ~(shapely.area(polygons) > 0)
    return [None if e else p for p, e in zip(polygons.tolist(), empty.tolist(), strict=True)]


def _made_valid(polygon):
    """The union of the faces a self-crossing loop winds around, by GEOS."""
    import shapely

    polygon = shapely.make_valid(polygon, method="structure", keep_collapsed=False)
    if polygon.geom_type == "GeometryCollection":
        polygon = shapely.union_all([g for g in shapely.get_parts(polygon)
                                     if g.geom_type in ("Polygon", "MultiPolygon")])
    return polygon


def _join_gaps(vertices, flat, owner, closed, entities, tolerance, gap, report) -> np.ndarray:
    """The chains' vertices after joining each open end that meets nothing to the nearest
    other vertex within ``gap``.

    An end meets something when another chain uses its vertex or passes within the
    tolerance of it (a T-junction), or when an end joined earlier (in drawing order) was
    joined onto it.
    """

    starts, lengths = _runs_of(owner, len(closed))
    open_ks = np.flatnonzero((lengths > 1) & ~closed)
    if not len(open_ks) or gap <= 0:
        return flat
    degree = np.bincount(flat, minlength=len(vertices))
    first = starts[open_ks]
    last = first + lengths[open_ks] - 1
    # An end counts once in its own chain; any other use means it meets something.
    position = np.concatenate([first, last])
    beside = np.concatenate([first + 1, last - 1])
    own = np.concatenate([open_ks, open_ks])
    lone = (degree[flat[position]] == 1) & np.tile(flat[first] != flat[last], 2)
    order = np.argsort(np.tile(np.arange(len(open_ks)), 2)[lone], kind="stable")
    end_v, end_k = flat[position][lone][order], own[lone][order]
    end_beside = flat[beside][lone][order]
    if not len(end_v):
        return flat
    edges, _ = _chain_edges(flat, owner, closed)
    a, b = vertices[edges[:, 0]], vertices[edges[:, 1]]
    q, e = _Grid(np.minimum(a, b) - tolerance, np.maximum(a, b) + tolerance).containing(
        vertices[end_v])
    if len(e):
        distance, _ = _segment_distance(vertices[end_v[q]], a[e], b[e])
        q, e = q[distance <= tolerance], e[distance <= tolerance]
    touching = (edges[e, 0] != end_v[q]) & (edges[e, 1] != end_v[q])
    lone = np.ones(len(end_v), bool)
    lone[q[touching]] = False
    end_v, end_k, end_beside = end_v[lone], end_k[lone], end_beside[lone]
    if not len(end_v):
        return flat
    # The vertices within the gap of each end: by their boxes, then by distance.
    query, target, distance = _points_within(vertices[end_v], vertices, gap)
    near = (target != end_v[query]) & (target != end_beside[query])
    query, target, distance = query[near], target[near], distance[near]
    order = np.lexsort((target, distance, query))
    query, target, distance = query[order], target[order], distance[order]
    options_start = np.searchsorted(query, np.arange(len(end_v)))
    options_end = np.searchsorted(query, np.arange(len(end_v)), "right")
    lookup = np.arange(len(vertices))
    moved: set[int] = set()       # vertices joined elsewhere: no longer there to join
    joined: set[int] = set()      # vertices joined onto: their ends now meet something
    for end in np.flatnonzero(options_end > options_start).tolist():
        v = int(end_v[end])
        if v in joined:
            continue
        for option in range(options_start[end], options_end[end]):
            t = int(target[option])
            if t not in moved:
                break
        else:
            continue
        lookup[v] = t
        moved.add(v)
        joined.add(t)
        report.add("gap", entities[int(end_k[end])], f"ends {distance[option]:.3g} from the "
                   f"vertex at {_fmt(vertices[t])}: joined there", vertices[t])
    return lookup[flat]


def _faces(vertices, row_a, row_b, row_entity, entities, shape_of, label_code, code_label,
           path, name, report):
    import shapely

    from .cdt import build_cdt

    n = len(vertices)
    no_loop = InputError("the drawing has no closed loop to bound the domain: draw its "
                         "boundary as a closed polyline or shape (or as lines that meet end "
                         "to end)", path)
    edges, edge_of_row = _unique_edges(row_a, row_b, n)
    if not len(edges):
        raise no_loop
    # The entities over each edge, in drawing order.
    order = np.lexsort((row_entity, edge_of_row))
    cover_edge, cover_entity = edge_of_row[order], row_entity[order]
    distinct = np.r_[True, (cover_edge[1:] != cover_edge[:-1])
                     | (cover_entity[1:] != cover_entity[:-1])]
    cover_edge, cover_entity = cover_edge[distinct], cover_entity[distinct]
    is_open = np.ones(len(entities), bool)
    is_open[list(shape_of)] = False
    # Labels are numbered 1, 2, ... in order of first appearance among the entities kept
    # (then among the faces): ``number[code]``, 0 while unnumbered.
    if "" not in code_label:
        code_label = [*code_label, ""]
    empty_code = code_label.index("")
    number = np.zeros(len(code_label), np.int64)
    _number_in_order(number, label_code[np.flatnonzero(np.bincount(cover_entity))])
    interface_code = np.array([is_role(label, "interface") for label in code_label], bool)
    hole_code = np.array([is_role(label, "hole") for label in code_label], bool)
    line_entity = is_open & ~interface_code[label_code]

    # Faces: the components of the constrained Delaunay triangulation of the edges.
    used = np.flatnonzero(np.bincount(edges.reshape(-1), minlength=n))
    renumber = np.full(n, -1, np.int64)
    renumber[used] = np.arange(len(used))
    # Each edge's marker is its number (+ 1): the triangulation's sides then say which
    # edge they lie on.
    graph = Geometry(vertices[used], renumber[edges],
                     segment_markers=np.arange(1, len(edges) + 1))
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
    sides = _edge_sides(mesh, len(edges))
    component = mesh.components
    n_faces = int(component.max()) + 1 if len(component) else 0
    if not n_faces:
        raise no_loop
    seeds = _face_seeds(mesh, n_faces)

    # The faces each shape covers (shapes: closed entities; cells: closed by open lines).
    owners_code, owners_order = [], []
    pair_face, pair_owner = [], []
    shape_ks = np.array(list(shape_of), np.int64)
    if len(shape_ks):
        tree = shapely.STRtree(list(shape_of.values()))
        f, s = tree.query(shapely.points(seeds), predicate="within")
        pair_face.append(f)
        pair_owner.append(s)
        owners_code.append(label_code[shape_ks])
        owners_order.append(shape_ks)
    cell_of_face, cell_code, cell_order = _cells(sides, n_faces, cover_edge, cover_entity,
                                                 line_entity, label_code, empty_code)
    if len(cell_code):
        faces_in_cells = np.flatnonzero(cell_of_face >= 0)
        pair_face.append(faces_in_cells)
        pair_owner.append(len(shape_ks) + cell_of_face[faces_in_cells])
        owners_code.append(cell_code)
        owners_order.append(cell_order)
    owners_code = np.concatenate(owners_code) if owners_code else np.zeros(0, np.int64)
    owners_order = np.concatenate(owners_order) if owners_order else np.zeros(0, np.int64)
    pair_face = np.concatenate(pair_face) if pair_face else np.zeros(0, np.int64)
    pair_owner = np.concatenate(pair_owner) if pair_owner else np.zeros(0, np.int64)
    top = _top_owner(pair_face, pair_owner, n_faces, owners_order, seeds, entities,
                     [code_label[c] for c in owners_code.tolist()], report)

    face_code = np.where(top >= 0, owners_code[np.maximum(top, 0)] if len(owners_code)
                         else empty_code, empty_code)
    hole_face = hole_code[face_code] & (top >= 0)
    _report_gaps(np.flatnonzero(top < 0), sides, cover_edge, cover_entity, seeds, entities,
                 report)
    if hole_face.all():
        raise InputError("every loop of the drawing is a hole: nothing is left to mesh", path)
    _number_in_order(number, face_code)

    # Segments: the edges with a meshed face on either side.
    meshed = np.r_[~hole_face, False]      # index -1 (no face) is the outside
    keep = meshed[sides[:, 0]] | meshed[sides[:, 1]]
    gone = (~keep)[cover_edge] & is_open[cover_entity]
    if gone.any():
        # Each open entity dropped somewhere, at the first of its edges dropped.
        gone_entity, at = np.unique(cover_entity[gone], return_index=True)
        middle = vertices[edges[cover_edge[gone][at]]].mean(axis=1)
        report.add_each("outside", np.arange(len(gone_entity)), lambda i: (
            entities[int(gone_entity[i])], f"lies outside the domain (at {_fmt(middle[i])}): "
            "dropped there", middle[i]))
    # Marker: the first open entity over the edge, else the first closed one.
    priority = np.where(is_open[cover_entity], 0, 1)
    pick = np.lexsort((cover_entity, priority, cover_edge))
    first = np.r_[True, cover_edge[pick][1:] != cover_edge[pick][:-1]]
    owner = np.empty(len(edges), np.int64)
    owner[cover_edge[pick][first]] = cover_entity[pick][first]
    kept_edges = np.flatnonzero(keep)
    segments = edges[kept_edges]
    owners = owner[kept_edges]
    markers = number[label_code[owners]].astype(np.int32)
    own_marker = [e.marker for e in entities]
    if own_marker.count(None) < len(own_marker):
        has_marker = np.array([m is not None for m in own_marker], bool)
        own_marker = np.array([0 if m is None else m for m in own_marker], np.int64)
        markers = np.where(has_marker[owners], own_marker[owners], markers).astype(np.int32)
    used = np.flatnonzero(np.bincount(segments.reshape(-1), minlength=n))
    renumber = np.full(n, -1, np.int64)
    renumber[used] = np.arange(len(used))

    regions = np.flatnonzero(~hole_face)
    region_names = [code_label[c] for c in face_code[regions].tolist()]
    entity_line = [e.line for e in entities]
    lines = None if None in entity_line else np.array(entity_line)[owners].tolist()
    named = set(region_names)
    geometry = Geometry(
        vertices[used], renumber[segments], segment_markers=markers,
        holes=seeds[hole_face].reshape(-1, 2), region_points=seeds[regions].reshape(-1, 2),
        region_ids=number[face_code[regions]], region_names=region_names, name=name,
        source=SourceMap(path=path, segment_lines=lines),
        # A label that names a material names its regions; its outline keeps the default
        # name (boundary_<marker>): a physical group's name is unique across dimensions.
        marker_names={int(number[c]): label for c, label in enumerate(code_label)
                      if number[c] and label and label not in named},
    )
    return Arrangement(geometry, report.finish())


def _number_in_order(number: np.ndarray, codes: np.ndarray) -> None:
    """Number the codes not yet numbered (``number[code] == 0``) next, in the order they
    first appear in ``codes``."""
    distinct, first = np.unique(codes, return_index=True)
    fresh = number[distinct] == 0
    distinct = distinct[fresh][np.argsort(first[fresh], kind="stable")]
    number[distinct] = int(number.max(initial=0)) + 1 + np.arange(len(distinct))


def _report_gaps(gaps, sides, cover_edge, cover_entity, seeds, entities, report) -> None:
    """Report each face that lies inside no shape, naming the entities around it."""
    if not len(gaps):
        return
    is_gap = np.zeros(len(seeds) + 1, bool)        # index -1: no face
    is_gap[gaps] = True
    face, entity = [], []
    for side in (0, 1):
        on = is_gap[sides[cover_edge, side]]
        face.append(sides[cover_edge[on], side])
        entity.append(cover_entity[on])
    pair = np.unique(np.stack([np.concatenate(face), np.concatenate(entity)], axis=1), axis=0)
    start = np.searchsorted(pair[:, 0], gaps)
    end = np.searchsorted(pair[:, 0], gaps, "right")

    def gap(i):
        f, names = int(gaps[i]), pair[start[i]:end[i], 1].tolist()
        listed = ", ".join(entities[k].where for k in names[1:4]) + (
            ", ..." if len(names) > 4 else "")
        return (entities[names[0]] if names else None,
                f"and {listed} enclose an area at {_fmt(seeds[f])} that lies inside none of "
                "them: meshed, unlabelled" if listed else f"encloses an area at "
                f"{_fmt(seeds[f])} that lies inside no shape: meshed, unlabelled", seeds[f])

    report.add_each("gap-face", np.arange(len(gaps)), gap)


def _edge_sides(mesh, n_edges: int) -> np.ndarray:
    """(m, 2) the face (component) on each side of each edge; -1 where there is none. The
    triangulation's constrained sides carry the number of their edge (+ 1) as marker."""
    marker = mesh.markers
    half = np.flatnonzero(marker > 0)
    edge = marker[half].astype(np.int64) - 1
    face = mesh.components[half // 3].astype(np.int64)
    sides = np.full((n_edges, 2), -1, np.int64)
    # Each edge has at most two triangle sides: the first found, then the second.
    by_edge = np.argsort(edge, kind="stable")
    e_sorted, f_sorted = edge[by_edge], face[by_edge]
    first = np.ones(len(e_sorted), bool)
    first[1:] = e_sorted[1:] != e_sorted[:-1]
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


def _cells(sides, n_faces, cover_edge, cover_entity, line_entity, label_code, empty_code):
    """The cells open lines close among themselves: groups of faces that only such lines
    separate from each other's outside. Returns the cell of each face (-1: none), and each
    cell's label (code) and place in the drawing."""
    none = np.zeros(0, np.int64)
    m = len(sides)
    on_line = np.zeros(m, bool)
    on_line[cover_edge[line_entity[cover_entity]]] = True
    if not on_line.any():
        return np.full(n_faces, -1, np.int64), none, none
    outside = n_faces
    a = np.where(sides[:, 0] >= 0, sides[:, 0], outside)
    b = np.where(sides[:, 1] >= 0, sides[:, 1], outside)
    join = ~on_line & (sides >= 0).any(axis=1)
    group = _components(n_faces + 1, a[join], b[join])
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
    n_cells = len(cell_groups)
    low = np.full(n_cells, np.iinfo(np.int64).max)
    high = np.full(n_cells, -1, np.int64)
    first = np.full(n_cells, np.iinfo(np.int64).max)
    np.minimum.at(low, cell_k, label_code[entity_k])
    np.maximum.at(high, cell_k, label_code[entity_k])
    np.minimum.at(first, cell_k, entity_k)
    cell_code = np.where(low == high, low, empty_code)
    return cell_of_face, cell_code, np.where(high >= 0, first, 0)


def _top_owner(pair_face, pair_owner, n_faces, owner_order, seeds, entities, owner_label,
               report) -> np.ndarray:
    """The top shape over each face (-1: none): higher when nested inside another, then
    later in the drawing. Overlaps that are not nestings are reported."""
    top = np.full(n_faces, -1, np.int64)
    if not len(pair_face):
        return top
    n_owners = len(owner_order)
    faces_of = np.bincount(pair_owner, minlength=n_owners)
    # Co-occurrence of owners on faces: for every face, every ordered pair of its owners
    # (x, y), how many faces they share, and the first of them.
    order = np.argsort(pair_face, kind="stable")
    pf, po = pair_face[order], pair_owner[order]
    starts = np.flatnonzero(np.r_[True, pf[1:] != pf[:-1]])
    counts = np.diff(np.r_[starts, len(pf)])
    group_size = np.repeat(counts, counts)
    member, partner = _runs(np.repeat(starts, counts), group_size)
    x, y = po[member], po[partner]
    other = x != y
    x, y, face = x[other], y[other], pf[member][other]
    pair_key = x * n_owners + y
    keys, first, together = np.unique(pair_key, return_index=True, return_counts=True)
    x, y, witness = keys // n_owners, keys % n_owners, face[first]
    depth = np.bincount(x[together == faces_of[x]], minlength=n_owners)   # x inside y
    crossing = np.flatnonzero((x < y) & (together < faces_of[x]) & (together < faces_of[y]))

    def overlap(i):
        upper, lower = (x[i], y[i]) if owner_order[x[i]] > owner_order[y[i]] else (y[i], x[i])
        seed = seeds[witness[i]]
        return (entities[int(owner_order[lower])], f"overlaps "
                f"{entities[int(owner_order[upper])].where} (both hold {_fmt(seed)}): where "
                f"they overlap, the later one's label {owner_label[upper]!r} holds", seed)

    report.add_each("overlap", crossing, overlap)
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
