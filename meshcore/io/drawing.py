"""A geometry from a drawing: the conventions shared by the DXF and SVG readers.

A reader (:mod:`.dxf`, :mod:`.svg`) turns each drawn entity into a :class:`Curve` (straight
pieces, circular or elliptic arcs, Bézier curves, each with a label and a description for
error messages); :func:`geometry_from_curves` samples the curves (by the rule for curves
below) and builds the planar arrangement of them (:mod:`meshcore.arrangement`, whose rules
heal crossings, overlaps, gaps and duplicates, each repair a warning). With ``strict``
(``leppmesh mesh --strict``) the drawing is taken exactly as drawn, by these rules, and what
they do not allow is an error:

**Curves.** Arcs, circles, ellipses and Bézier curves become straight segments no farther
than ``tolerance`` from the curve (default: 1/1000 of the drawing's bounding-box diagonal),
and a full turn has at least 12 segments. Arcs are split at equal angles, so an arc drawn
twice (in either direction) gives the same vertices both times.

**Shared vertices.** Points closer than 1e-6 of the diagonal are one vertex, so edges that
two entities share become one segment.

**Loops and interfaces.** A closed entity (closed polyline, polygon, rectangle, circle,
ellipse, a path or polyline whose end meets its start) is a *loop*. Open entities are
*interfaces*: constrained segments inside the domain. Open entities that join end to end
into a cycle (four LINEs drawn as a rectangle), where exactly two meet at each junction,
are a loop too.

**Labels.** Every entity has a label: its layer in DXF; in SVG its ``class``, else that of
the nearest enclosing group with a ``class`` or an Inkscape layer name. A label whose first
word (words split at spaces, ``-``, ``_``, ``.``, ``:``) is ``hole`` or ``holes`` makes its
loops holes; ``interface`` makes its loops mere interfaces (constrained edges that bound
no region of their own). A loop joined from entities of different labels has no label.

**Regions.** Loops split the plane into faces: the inside of a loop less the loops inside it.
Each face is a material region (or a hole, if its loop is one), seeded automatically at a
point inside it. Faces whose loops carry the same label are one material, the unlabelled
included; material ids number the labels 1, 2, ... in order of first appearance in the file,
and the label is the region's name (Gmsh shows it).

**Markers.** Each segment's marker is the number of its entity's label; where entities share
a segment, an open one wins over a loop (draw a line over a boundary edge to mark a contact),
and otherwise the first in the file.

**Errors** (:class:`~meshcore.errors.InputError`, naming the file and the entity): no loop;
loops that cross (each other or themselves); a loop that encloses no area; an entity whose
points all coincide; an interface outside every region.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError, InputError, RepairWarning
from ..geometry import COORD_RANGE_TEXT, Geometry, SourceMap, out_of_range

CURVE_TOLERANCE = 1e-3   # of the bounding-box diagonal: the largest distance chord to curve
MERGE_TOLERANCE = 1e-6   # of the bounding-box diagonal: points this close are one vertex
MIN_SEGMENTS_PER_TURN = 12

_WORD = re.compile(r"[\s\-_.:]+")


# -- pieces of curves ----------------------------------------------------------------------

@dataclass
class Polyline:
    """Straight segments through ``points`` (k, 2)."""

    points: np.ndarray

    def control(self) -> np.ndarray:
        return self.points

    def sample(self, tolerance: float) -> np.ndarray:
        return self.points


@dataclass
class Arc:
    """``point(t)`` for t from ``t0`` to ``t0 + sweep`` (radians), split at equal steps.

    ``radius`` bounds the curve's radius of curvature times the parameter's speed (the radius
    of a circle; the major radius of an ellipse), which decides the number of steps.
    ``control`` holds points whose bounding box holds the arc.
    """

    point: Callable[[np.ndarray], np.ndarray]
    t0: float
    sweep: float
    radius: float
    control_points: np.ndarray
    # The exact end points, where the arc's parameters were computed from them (SVG arcs).
    ends: np.ndarray | None = None

    def control(self) -> np.ndarray:
        return self.control_points

    def sample(self, tolerance: float) -> np.ndarray:
        turns = abs(self.sweep) / (2 * math.pi)
        n = math.ceil(MIN_SEGMENTS_PER_TURN * turns - 1e-9)
        if tolerance < self.radius:
            step = 2 * math.acos(1 - tolerance / self.radius)
            n = max(n, math.ceil(abs(self.sweep) / step - 1e-9))
        t = self.t0 + self.sweep * np.linspace(0.0, 1.0, max(n, 1) + 1)
        points = np.asarray(self.point(t), np.float64).reshape(-1, 2)
        if self.ends is not None:
            points[[0, -1]] = self.ends
        return points


@dataclass
class Bezier:
    """A quadratic or cubic Bézier curve with control points ``points`` (3 or 4, 2)."""

    points: np.ndarray

    def control(self) -> np.ndarray:
        return self.points

    def sample(self, tolerance: float) -> np.ndarray:
        p = self.points
        degree = len(p) - 1
        # Uniform steps 1/n keep a chord within |B''|max / (8 n^2) of the curve, and
        # |B''| <= d (d - 1) max |second difference of the control points|.
        second = np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=1).max()
        bound = degree * (degree - 1) * second / 8
        n = max(1, math.ceil(math.sqrt(bound / tolerance))) if bound > 0 else 1
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        if degree == 2:
            return (1 - t) ** 2 * p[0] + 2 * (1 - t) * t * p[1] + t**2 * p[2]
        return ((1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1]
                + 3 * (1 - t) * t**2 * p[2] + t**3 * p[3])


@dataclass
class Sampled:
    """A curve that samples itself for a tolerance (a DXF spline)."""

    points_for: Callable[[float], np.ndarray]
    control_points: np.ndarray

    def control(self) -> np.ndarray:
        return self.control_points

    def sample(self, tolerance: float) -> np.ndarray:
        return np.asarray(self.points_for(tolerance), np.float64).reshape(-1, 2)


@dataclass
class Curve:
    """One drawn entity: its pieces in order, whether it is closed, its label, and where.

    ``where`` names the entity in messages (``LWPOLYLINE #2F``, ``<path id="p1">``);
    ``line`` is its line in the file, when the format has lines.
    """

    pieces: list
    closed: bool
    label: str
    where: str
    line: int | None = None
    # Filled in by geometry_from_curves: the vertex indices along the curve.
    indices: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


def circle_arc(centre, rx: float, ry: float, rotation: float, t0: float, sweep: float,
               transform=None, ends=None) -> Arc:
    """An elliptic arc ``centre + R(rotation) (rx cos t, ry sin t)``, then ``transform``.

    ``transform`` is an affine map (a, b, c, d, e, f): (x, y) -> (a x + c y + e, b x + d y + f);
    ``ends`` (2, 2), already transformed, replace the computed end points.
    """
    cx, cy = float(centre[0]), float(centre[1])
    cos_r, sin_r = math.cos(rotation), math.sin(rotation)
    matrix = np.array([[1.0, 0.0], [0.0, 1.0]]) if transform is None else np.array(
        [[transform[0], transform[2]], [transform[1], transform[3]]], np.float64)
    shift = np.zeros(2) if transform is None else np.array([transform[4], transform[5]])

    def point(t):
        x, y = rx * np.cos(t), ry * np.sin(t)
        local = np.column_stack([cx + cos_r * x - sin_r * y, cy + sin_r * x + cos_r * y])
        return local @ matrix.T + shift

    scale = float(np.linalg.svd(matrix, compute_uv=False)[0])
    r = max(abs(rx), abs(ry))
    box = np.array([[cx - r, cy - r], [cx + r, cy - r], [cx + r, cy + r], [cx - r, cy + r]])
    return Arc(point, t0, sweep, r * scale, box @ matrix.T + shift,
               None if ends is None else np.asarray(ends, np.float64).reshape(2, 2))


def is_role(label: str, role: str) -> bool:
    words = [w for w in _WORD.split(label.strip().lower()) if w]
    return bool(words) and words[0] in (role, role + "s")


# -- from curves to a geometry --------------------------------------------------------------

def geometry_from_curves(curves: list[Curve], path: str, *, tolerance: float | None = None,
                         check: bool = True, strict: bool = False) -> Geometry:
    """The geometry of ``curves``; ``path`` names the file.

    By default the drawing is healed (:func:`meshcore.arrangement.arrange`: crossings split,
    overlaps stacked, gaps closed, duplicates dropped), and each repair is issued as a
    :class:`~meshcore.errors.RepairWarning` naming the entity. With ``strict`` it is taken
    exactly as drawn, by the rules of this module, and anything those rules refuse is an
    error.
    """
    if strict:
        return _strict_geometry(curves, path, tolerance=tolerance, check=check)
    from ..arrangement import Entity, arrange

    if not curves:
        raise InputError("the drawing holds no lines, polylines, curves or shapes", path)
    control = [np.concatenate([piece.control() for piece in c.pieces]) for c in curves
               if c.pieces]
    for curve in curves:
        if not all(np.isfinite(p.control()).all() for p in curve.pieces):
            raise _error(curve, path, "has a coordinate that is not a finite number")
    if not control:
        raise InputError("the drawing holds no points", path)
    control = np.concatenate(control)
    diagonal = float(np.linalg.norm(control.max(axis=0) - control.min(axis=0)))
    if diagonal == 0:
        raise _error(curves[0], path, "is a single point: the drawing has no extent")
    if tolerance is None:
        tolerance = CURVE_TOLERANCE * diagonal
    elif not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"the curve tolerance must be a positive number, found {tolerance}")
    entities = []
    for curve in curves:
        points = (np.concatenate([piece.sample(tolerance) for piece in curve.pieces])
                  if curve.pieces else np.zeros((0, 2)))
        entities.append(Entity(points, curve.closed, curve.label, curve.where, curve.line))
    result = arrange(entities, path, name=os.path.splitext(os.path.basename(path))[0],
                     tolerance=MERGE_TOLERANCE * diagonal)
    emit_repairs(result.repairs, path)
    geometry = result.geometry
    if check:
        try:
            geometry.check()
        except GeometryError as error:
            raise error.with_path(path) from None
    return geometry


def emit_repairs(repairs, path: str | None) -> None:
    """Issue each repair as a :class:`~meshcore.errors.RepairWarning`."""
    import warnings

    for repair in repairs:
        warnings.warn(RepairWarning(repair.message, path, repair.line, repair.kind,
                                    (repair.x, repair.y)), stacklevel=3)


def _strict_geometry(curves: list[Curve], path: str, *, tolerance: float | None = None,
                     check: bool = True) -> Geometry:
    """The geometry of ``curves`` exactly as drawn (``--strict``): the rules of this module."""
    if not curves:
        raise InputError("the drawing holds no lines, polylines, curves or shapes", path)
    for curve in curves:
        if not curve.pieces:
            raise _error(curve, path, "has zero length: it has a single point")
    control = np.concatenate([piece.control() for c in curves for piece in c.pieces])
    if not np.isfinite(control).all():
        for curve in curves:
            if not all(np.isfinite(p.control()).all() for p in curve.pieces):
                raise _error(curve, path, "has a coordinate that is not a finite number")
    if out_of_range(control).any():
        for curve in curves:
            if any(out_of_range(p.control()).any() for p in curve.pieces):
                raise _error(curve, path, f"has a coordinate out of range: {COORD_RANGE_TEXT} "
                             "(rescale the drawing)")
    diagonal = float(np.linalg.norm(control.max(axis=0) - control.min(axis=0)))
    if diagonal == 0:
        raise _error(curves[0], path, "is a single point: the drawing has no extent")
    if tolerance is None:
        tolerance = CURVE_TOLERANCE * diagonal
    elif not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"the curve tolerance must be a positive number, found {tolerance}")
    merge = MERGE_TOLERANCE * diagonal

    samples = [np.concatenate([piece.sample(tolerance) for piece in c.pieces]) for c in curves]
    vertices, index = _merge_points(np.concatenate(samples), merge)
    start = 0
    for curve, sample in zip(curves, samples, strict=True):
        indices = index[start:start + len(sample)]
        start += len(sample)
        keep = np.ones(len(indices), bool)
        keep[1:] = indices[1:] != indices[:-1]
        indices = indices[keep]
        if len(indices) > 1 and indices[0] == indices[-1]:
            curve.closed = True
            indices = indices[:-1]
        if len(indices) < 2:
            raise _error(curve, path, "has zero length: all its points coincide")
        if curve.closed and len(indices) < 3:
            curve.closed = False
        curve.indices = indices
    _split_at_vertices(curves, vertices, merge)

    loops = [c for c in curves if c.closed and not is_role(c.label, "interface")]
    chained = _chain([c for c in curves if not c.closed], path)
    loops += chained
    if not loops:
        raise InputError("the drawing has no closed loop to bound the domain: draw its "
                         "boundary as a closed polyline or shape (or as lines that meet end "
                         "to end)", path)
    for loop in loops:
        if _signed_area(vertices[loop.indices]) == 0:
            raise _error(loop, path, "encloses no area")

    labels: dict[str, int] = {}
    for curve in curves:
        labels.setdefault(curve.label, len(labels) + 1)
    for loop in chained:
        labels.setdefault(loop.label, len(labels) + 1)

    segments, markers, owners = _segments(curves, labels)
    loop_keys = {key for loop in loops for key in _edge_keys(loop.indices, True)}
    temporary = _temporary_cdt(vertices, segments, owners, curves, loop_keys, path)
    seeds = _face_seeds(temporary)
    areas = np.array([abs(_signed_area(vertices[loop.indices])) for loop in loops])
    holds = np.column_stack([_inside(seeds, vertices[loop.indices]) for loop in loops])
    _require_nesting(holds, seeds, loops, path)
    face_loop = np.where(holds.any(axis=1),
                         np.argmin(np.where(holds, areas, np.inf), axis=1), -1)

    holes, region_points, region_ids, region_names = [], [], [], []
    for seed, k in zip(seeds, face_loop, strict=True):
        if k < 0:
            continue
        loop = loops[k]
        if is_role(loop.label, "hole"):
            holes.append(seed)
        else:
            region_points.append(seed)
            region_ids.append(labels[loop.label])
            region_names.append(loop.label)
    if not region_points:
        raise InputError("every loop of the drawing is a hole: nothing is left to mesh", path)
    _require_interfaces_inside(curves, vertices, loops, face_loop_of=lambda p: _innermost(
        p, [vertices[loop.indices] for loop in loops], areas), loop_keys=loop_keys, path=path)

    lines = [curves[o].line for o in owners]
    geometry = Geometry(
        vertices, segments=segments, segment_markers=markers,
        holes=np.array(holes, np.float64).reshape(-1, 2),
        region_points=np.array(region_points, np.float64).reshape(-1, 2),
        region_ids=np.array(region_ids, np.int64), region_names=region_names,
        name=os.path.splitext(os.path.basename(path))[0],
        source=SourceMap(path=path, segment_lines=lines if None not in lines else None),
        # A label that names a material names its regions; its outline keeps the default
        # name (boundary_<marker>): a physical group's name is unique across dimensions.
        marker_names={number: label for label, number in labels.items()
                      if label and label not in region_names},
    )
    if check:
        try:
            geometry.check()
        except GeometryError as error:
            raise error.with_path(path) from None
    return geometry


def _error(curve: Curve, path: str, message: str) -> InputError:
    return InputError(f"{curve.where} {message}", path, curve.line)


def _merge_points(points: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Distinct vertices, and the vertex of each point: points within ``tolerance`` are one.

    Each point joins the first earlier vertex within the tolerance (found among the grid
    cells around it), so the result does not depend on where cell borders fall.
    """
    cells = np.floor(points / tolerance).astype(np.int64)
    grid: dict[tuple[int, int], list[int]] = {}
    vertices: list[np.ndarray] = []
    index = np.empty(len(points), np.int64)
    for i, (point, (cx, cy)) in enumerate(zip(points, cells.tolist(), strict=True)):
        found = -1
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for v in grid.get((cx + dx, cy + dy), ()):
                    if (point[0] - vertices[v][0]) ** 2 + (point[1] - vertices[v][1]) ** 2 \
                            <= tolerance * tolerance:
                        found = v
                        break
                if found >= 0:
                    break
            if found >= 0:
                break
        if found < 0:
            found = len(vertices)
            vertices.append(point)
            grid.setdefault((cx, cy), []).append(found)
        index[i] = found
    return np.array(vertices, np.float64).reshape(-1, 2), index


def _split_at_vertices(curves: list[Curve], vertices: np.ndarray, tolerance: float) -> None:
    """Put on each curve the vertices that lie on its edges (a T-junction), in order.

    Then an edge that two entities share in part becomes segments they share in full.
    """
    # Vertices sorted by x: the candidates for an edge are a slice, found by bisection.
    by_x = np.argsort(vertices[:, 0], kind="stable")
    xs = vertices[by_x, 0]
    for curve in curves:
        indices = curve.indices
        n = len(indices)
        edges = [(indices[k], indices[(k + 1) % n]) for k in range(n if curve.closed else n - 1)]
        out: list[int] = []
        for a, b in edges:
            out.append(int(a))
            pa, pb = vertices[a], vertices[b]
            box_lo, box_hi = np.minimum(pa, pb) - tolerance, np.maximum(pa, pb) + tolerance
            near = by_x[np.searchsorted(xs, box_lo[0]):np.searchsorted(xs, box_hi[0], "right")]
            y = vertices[near, 1]
            near = near[(y >= box_lo[1]) & (y <= box_hi[1]) & (near != a) & (near != b)]
            if not len(near):
                continue
            ab = pb - pa
            t = (vertices[near] - pa) @ ab / (ab @ ab)
            distance = np.linalg.norm(pa + t[:, None] * ab - vertices[near], axis=1)
            on = (distance <= tolerance) & (t > 0) & (t < 1)
            out.extend(near[on][np.argsort(t[on])].tolist())
        if not curve.closed:
            out.append(int(indices[-1]))
        curve.indices = np.array(out, np.int64)


def _chain(open_curves: list[Curve], path: str) -> list[Curve]:
    """Loops made of open curves that meet end to end, two at each junction."""
    candidates = [c for c in open_curves if not is_role(c.label, "interface")]
    ends: dict[int, list[int]] = {}
    for k, curve in enumerate(candidates):
        for v in (int(curve.indices[0]), int(curve.indices[-1])):
            ends.setdefault(v, []).append(k)
    used = [False] * len(candidates)
    loops = []
    for k0 in range(len(candidates)):
        if used[k0]:
            continue
        # Walk forward from the end of k0 until the walk returns to its start or stops.
        order, reversed_ = [k0], [False]
        start = int(candidates[k0].indices[0])
        v = int(candidates[k0].indices[-1])
        seen = {k0}
        closed = False
        while True:
            if v == start:
                closed = True
                break
            meeting = ends.get(v, [])
            if len(meeting) != 2:
                break
            k = meeting[1] if meeting[0] == order[-1] else meeting[0]
            if k in seen:
                break
            curve = candidates[k]
            flipped = int(curve.indices[-1]) == v
            order.append(k)
            reversed_.append(flipped)
            seen.add(k)
            v = int(curve.indices[0] if flipped else curve.indices[-1])
        if not closed or len(order) < 2 or len(ends.get(start, [])) != 2:
            continue
        parts = [candidates[k].indices[::-1] if flipped else candidates[k].indices
                 for k, flipped in zip(order, reversed_, strict=True)]
        indices = np.concatenate([part[:-1] for part in parts])
        if len(np.unique(indices)) < 3:
            continue
        for k in order:
            used[k] = True
        labels = {candidates[k].label for k in order}
        first = candidates[order[0]]
        where = first.where + f" and the {len(order) - 1} entities joined to it"
        loop = Curve([], True, labels.pop() if len(labels) == 1 else "", where, first.line)
        loop.indices = indices
        loops.append(loop)
    return loops


def _edge_keys(indices: np.ndarray, closed: bool) -> list[tuple[int, int]]:
    a = indices if closed else indices[:-1]
    b = np.roll(indices, -1) if closed else indices[1:]
    return [(min(u, v), max(u, v)) for u, v in zip(a.tolist(), b.tolist(), strict=True)]


def _segments(curves: list[Curve], labels: dict[str, int]):
    """Distinct segments, their markers and the curve that gives each its marker."""
    owner: dict[tuple[int, int], int] = {}
    # Open curves first: where one lies on a loop's edge, its marker wins.
    order = [k for k, c in enumerate(curves) if not c.closed] + [
        k for k, c in enumerate(curves) if c.closed]
    for k in order:
        for key in _edge_keys(curves[k].indices, curves[k].closed):
            owner.setdefault(key, k)
    keys = list(owner)
    segments = np.array(keys, np.int64).reshape(-1, 2)
    owners = [owner[key] for key in keys]
    markers = np.array([labels[curves[k].label] for k in owners], np.int32)
    return segments, markers, owners


def _temporary_cdt(vertices, segments, owners, curves, loop_keys, path):
    """The CDT of every segment; loops that cross are an error naming both entities."""
    from ..cdt import build_cdt

    mesh = build_cdt(Geometry(vertices, segments), convex_hull_fallback=False)
    loop_segments = np.array([k for k, (a, b) in enumerate(segments.tolist())
                              if (a, b) in loop_keys], np.int64)
    for repair in mesh.repairs:
        if repair.kind != "crossing-segments":
            continue
        point = np.array([repair.x, repair.y])
        ends = vertices[segments[loop_segments]]
        distance = _distance_to_segments(point, ends[:, 0], ends[:, 1])
        scale = float(np.linalg.norm(np.ptp(vertices, axis=0)))
        near = loop_segments[distance <= 1e-9 * scale]
        crossing = sorted({owners[s] for s in near})
        if len(near) < 2:
            continue
        first = curves[crossing[0]]
        where = f"({repair.x:.6g}, {repair.y:.6g})"
        if len(crossing) == 1:
            raise _error(first, path, f"crosses itself at {where}: a loop must be simple")
        raise _error(first, path, f"crosses {curves[crossing[1]].where} at {where}: loops "
                     "may touch or nest, not cross")
    return mesh


def _require_nesting(holds: np.ndarray, seeds: np.ndarray, loops: list[Curve],
                     path: str) -> None:
    """Loops may nest or lie apart, not overlap: no two may each hold a face the other lacks
    while both hold a third. (Loops that cross between vertices were caught by the CDT; this
    catches those that cross where a vertex of one lies on the other.)"""
    inside = holds.astype(np.float64)  # floats, for BLAS: the counts stay exact
    both = inside.T @ inside
    only = inside.T @ (1 - inside)
    overlap = (both > 0) & (only > 0) & (only.T > 0)
    if overlap.any():
        a, b = (int(k) for k in np.argwhere(overlap)[0])
        x, y = seeds[int(np.argmax(holds[:, a] & holds[:, b]))]
        raise _error(loops[a], path, f"overlaps {loops[b].where} (both hold ({x:.6g}, "
                     f"{y:.6g})) without one holding the other: loops may touch or nest, "
                     "not cross")


def _distance_to_segments(point, a, b) -> np.ndarray:
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.where(length2 > 0, length2, 1),
                0, 1)
    return np.linalg.norm(a + t[:, None] * ab - point, axis=1)


def _face_seeds(mesh) -> np.ndarray:
    """One point per connected part of the temporary CDT: its largest triangle's centroid.

    A centroid lies strictly inside its triangle, so never on a segment.
    """
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    component = mesh.components
    order = np.lexsort((-area, component))
    first = order[np.r_[True, component[order][1:] != component[order][:-1]]]
    return p[first].mean(axis=1)


def _signed_area(polygon: np.ndarray) -> float:
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _inside(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of each of ``points`` (m, 2)."""
    x, y = points[:, 0:1], points[:, 1:2]
    ax, ay = polygon[:, 0], polygon[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    straddles = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross_x = ax + (y - ay) * (bx - ax) / (by - ay)
    return ((straddles & (x < cross_x)).sum(axis=1) % 2).astype(bool)


def _innermost(points: np.ndarray, polygons: list[np.ndarray], areas: np.ndarray) -> np.ndarray:
    """For each point, the index of the smallest polygon that holds it, or -1."""
    points = np.asarray(points, np.float64).reshape(-1, 2)
    best = np.full(len(points), -1, np.int64)
    best_area = np.full(len(points), np.inf)
    for k, polygon in enumerate(polygons):
        holds = _inside(points, polygon) & (areas[k] < best_area)
        best[holds] = k
        best_area[holds] = areas[k]
    return best


def _require_interfaces_inside(curves, vertices, loops, face_loop_of, loop_keys, path) -> None:
    """Every open curve's segments must lie in a region (on a loop counts)."""
    for curve in curves:
        if curve.closed and not is_role(curve.label, "interface"):
            continue
        keys = _edge_keys(curve.indices, curve.closed)
        middles = np.array([0.5 * (vertices[a] + vertices[b]) for a, b in keys
                            if (a, b) not in loop_keys]).reshape(-1, 2)
        if not len(middles):
            continue
        face = face_loop_of(middles)
        outside = (face < 0) | np.array([f >= 0 and is_role(loops[f].label, "hole")
                                         for f in face])
        if outside.any():
            x, y = middles[int(np.argmax(outside))]
            raise _error(curve, path, f"lies outside every region (at ({x:.6g}, {y:.6g})): "
                         "open lines are interfaces and must lie inside the domain")
