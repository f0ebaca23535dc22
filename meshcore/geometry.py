"""The input of meshing: a planar straight-line graph with holes and material regions.

A :class:`Geometry` is what readers produce, what the app edits and what the mesher consumes.
It holds plain arrays, normalised in ``__post_init__`` (dtype, shape, contiguity), and an
optional :class:`SourceMap` that remembers where each item came from so that errors found later
still name the file and line.

Conventions (those of Triangle's .poly format, with 0-based indices):

- ``vertices``: (n, 2) float64.
- ``segments``: (m, 2) int64, indices into ``vertices``. Segments bound the domain (boundary)
  or separate materials inside it (interfaces, which may be open polylines).
- ``segment_markers``: (m,) int32. Every constrained edge of a mesh carries a nonzero marker,
  so a segment given marker 0 is meshed with marker 1 (Triangle does the same on the boundary).
- ``holes``: (h, 2) float64 seed points; the connected area around each is removed.
- ``region_points`` (r, 2) float64, ``region_ids`` (r,) int64, ``region_max_areas`` (r,)
  float64: region seeds with a material id and a maximum triangle area (0 or NaN: none);
  ``region_names`` and ``region_colors`` (lists of str, "" when unset) are for display.
- ``marker_names``: dict int -> str, a name for each segment marker that has one (a contact,
  an interface, a boundary part); writers name the rest ``boundary_<marker>``.
- ``vertex_markers``: (n,) int32, ``vertex_attributes``: (n, k) float64, carried through.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import GeometryError
from .options import SNAP_DEFAULT

COORD_MIN = 1e-40
COORD_MAX = 1e40
COORD_RANGE_TEXT = (f"coordinates must be 0 or between {COORD_MIN:g} and {COORD_MAX:g} in "
                    "magnitude")


def rows_any(mask: np.ndarray) -> np.ndarray:
    """``mask.any(axis=1)`` for an (n, k) boolean array, k small, computed column by column:
    numpy reduces the short axis of such an array row by row, tens of times slower (the
    reductions below cost 35 to 85 ms per million rows that way, 1 to 3 ms so)."""
    out = mask[:, 0].copy()
    for k in range(1, mask.shape[1]):
        out |= mask[:, k]
    return out


def rows_all(mask: np.ndarray) -> np.ndarray:
    """``mask.all(axis=1)`` column by column (see :func:`rows_any`)."""
    out = mask[:, 0].copy()
    for k in range(1, mask.shape[1]):
        out &= mask[:, k]
    return out


def column_min(points: np.ndarray) -> np.ndarray:
    """``points.min(axis=0)`` column by column (see :func:`rows_any`)."""
    return np.array([points[:, k].min() for k in range(points.shape[1])])


def column_max(points: np.ndarray) -> np.ndarray:
    """``points.max(axis=0)`` column by column (see :func:`rows_any`)."""
    return np.array([points[:, k].max() for k in range(points.shape[1])])


def out_of_range(points: np.ndarray) -> np.ndarray:
    """Which rows of ``points`` hold a finite coordinate the exact predicates cannot take:
    they multiply up to four coordinate differences, so beyond this range their products
    would overflow, or underflow and lose the exactness."""
    magnitude = np.abs(points)
    return rows_any((magnitude > COORD_MAX) | ((magnitude > 0) & (magnitude < COORD_MIN)))


def snap_distance(vertices: np.ndarray, snap: float | None) -> float:
    """The absolute snapping distance for ``vertices``: ``snap`` (None: SNAP_DEFAULT) times
    the diagonal of their bounding box."""
    from .errors import InputError

    snap = SNAP_DEFAULT if snap is None else snap
    if not (isinstance(snap, (int, float)) and np.isfinite(snap) and 0 <= snap < 1e-2):
        raise InputError(f"the snapping tolerance must be a number from 0 to below 0.01 "
                         f"(relative to the bounding box diagonal), not {snap}")
    if snap == 0 or len(vertices) == 0:
        return 0.0
    span = column_max(vertices) - column_min(vertices)
    return float(snap * np.hypot(span[0], span[1]))


@dataclass
class SourceMap:
    """Where each item of a geometry was read from: 1-based line numbers, or None."""

    path: str | None = None
    vertex_lines: list[int] | None = None
    segment_lines: list[int] | None = None
    hole_lines: list[int] | None = None
    region_lines: list[int] | None = None

    def line(self, kind: str, index: int) -> int | None:
        lines = getattr(self, f"{kind}_lines")
        if lines is None or not 0 <= index < len(lines):
            return None
        return lines[index]

    def keep_segments(self, keep: np.ndarray) -> None:
        """Follow the geometry's segments when only those where ``keep`` stay."""
        if self.segment_lines is not None:
            self.segment_lines = [line for line, k in zip(self.segment_lines, keep.tolist(),
                                                          strict=True) if k]


def _xy(point) -> str:
    """A point as the user wrote it: (x, y), each coordinate's shortest exact form."""
    return f"({float(point[0])!r}, {float(point[1])!r})"


def _as_array(value, dtype, shape_tail: tuple[int, ...]) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(value if value is not None else [], dtype=dtype))
    if a.size == 0:
        a = np.zeros((0, *shape_tail), dtype=dtype)
    return a.reshape((-1, *shape_tail)) if shape_tail else a.reshape(-1)


@dataclass
class Geometry:
    vertices: np.ndarray
    segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    segment_markers: np.ndarray | None = None
    holes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region_ids: np.ndarray | None = None
    region_max_areas: np.ndarray | None = None
    vertex_markers: np.ndarray | None = None
    vertex_attributes: np.ndarray | None = None
    region_names: list[str] | None = None
    region_colors: list[str] | None = None
    name: str = ""
    source: SourceMap | None = None
    marker_names: dict[int, str] | None = None

    def __post_init__(self):
        self.vertices = _as_array(self.vertices, np.float64, (2,))
        self.segments = _as_array(self.segments, np.int64, (2,))
        n, m = len(self.vertices), len(self.segments)
        if self.segment_markers is None:
            self.segment_markers = np.ones(m, np.int32)
        self.segment_markers = _as_array(self.segment_markers, np.int32, ())
        self.holes = _as_array(self.holes, np.float64, (2,))
        self.region_points = _as_array(self.region_points, np.float64, (2,))
        r = len(self.region_points)
        if self.region_ids is None:
            self.region_ids = np.arange(1, r + 1, dtype=np.int64)
        self.region_ids = _as_array(self.region_ids, np.int64, ())
        if self.region_max_areas is None:
            self.region_max_areas = np.zeros(r)
        self.region_max_areas = _as_array(self.region_max_areas, np.float64, ())
        if self.vertex_markers is None:
            self.vertex_markers = np.zeros(n, np.int32)
        self.vertex_markers = _as_array(self.vertex_markers, np.int32, ())
        if self.vertex_attributes is None:
            self.vertex_attributes = np.zeros((n, 0))
        self.vertex_attributes = np.ascontiguousarray(
            np.asarray(self.vertex_attributes, np.float64).reshape(n, -1)
        )
        self.region_names = list(self.region_names or [""] * r)
        self.region_colors = list(self.region_colors or [""] * r)
        self.marker_names = {int(k): str(v) for k, v in (self.marker_names or {}).items() if v}
        for name, arr, size in (
            ("region_names", self.region_names, r),
            ("region_colors", self.region_colors, r),
            ("segment_markers", self.segment_markers, m),
            ("region_ids", self.region_ids, r),
            ("region_max_areas", self.region_max_areas, r),
            ("vertex_markers", self.vertex_markers, n),
        ):
            if len(arr) != size:
                raise GeometryError(f"{name} has {len(arr)} entries, expected {size}")

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    def _error(self, message: str, kind: str | None = None, index: int | None = None,
               location=None) -> GeometryError:
        path = self.source.path if self.source else None
        line = self.source.line(kind, index) if (self.source and kind is not None) else None
        return GeometryError(message, path=path, line=line, location=location)

    def drop_zero_length_segments(self) -> list[tuple[int, int | None, tuple[float, float]]]:
        """Remove, in place, the segments whose two ends are one point (the same vertex, or
        two vertices at the same coordinates): they bound nothing. Returns (index, line,
        point) of each one removed, its index and line those of the input. Segments that
        refer to vertices that do not exist are left for :meth:`check` to refuse."""
        s, v = self.segments, self.vertices
        if not len(s):
            return []
        valid = rows_all((s >= 0) & (s < len(v)))
        ends = np.where(valid[:, None], s, 0)
        zero = np.flatnonzero(valid & rows_all(v[ends[:, 0]] == v[ends[:, 1]]))
        if not len(zero):
            return []
        dropped = [(int(i), self.source.line("segment", int(i)) if self.source else None,
                    (float(v[s[i, 0], 0]), float(v[s[i, 0], 1]))) for i in zero.tolist()]
        keep = np.ones(len(s), bool)
        keep[zero] = False
        self.segments = np.ascontiguousarray(s[keep])
        self.segment_markers = np.ascontiguousarray(self.segment_markers[keep])
        if self.source is not None:
            self.source.keep_segments(keep)
        return dropped

    def check(self) -> None:
        """Raise :class:`GeometryError` on input no mesher can accept.

        Repairable problems (duplicate vertices, crossing segments, vertices lying on
        segments) are not errors: the mesher fixes them and reports each repair.
        """
        v = self.vertices
        bad = np.flatnonzero(~rows_all(np.isfinite(v)))
        if len(bad):
            i = int(bad[0])
            raise self._error(f"vertex {i} has a non-finite coordinate {_xy(v[i])}", "vertex", i)
        bad = np.flatnonzero(out_of_range(v))
        if len(bad):
            i = int(bad[0])
            raise self._error(f"vertex {i} has coordinate {_xy(v[i])} out of range: "
                              f"{COORD_RANGE_TEXT} (rescale the input)", "vertex", i)
        for kind, pts in (("hole", self.holes), ("region", self.region_points)):
            bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
            if len(bad):
                i = int(bad[0])
                raise self._error(f"{kind} {i} has a non-finite coordinate", kind, i)
        bad = np.flatnonzero(~np.isfinite(self.region_max_areas))
        self.region_max_areas[bad] = 0.0
        if self.n_segments:
            s = self.segments
            bad = np.flatnonzero(rows_any((s < 0) | (s >= len(v))))
            if len(bad):
                i = int(bad[0])
                missing = int(s[i].max() if s[i].max() >= len(v) else s[i].min())
                raise self._error(
                    f"segment {i} refers to vertex {missing}, which does not exist "
                    f"(there are {len(v)} vertices)", "segment", i)
            same = np.flatnonzero(rows_all(v[s[:, 0]] == v[s[:, 1]]))
            if len(same):
                i = int(same[0])
                x, y = float(v[s[i, 0], 0]), float(v[s[i, 0], 1])
                raise self._error(f"segment {i} has zero length (both ends at {_xy((x, y))})",
                                  "segment", i, location=(x, y))
        if len(v) < 3 or not _has_three_noncollinear(v):
            raise self._error("the geometry needs at least three non-collinear vertices")


def _has_three_noncollinear(v: np.ndarray) -> bool:
    from .predicates import orient2d

    a = v[0]
    squares = (v - a) ** 2
    far = np.argmax(squares[:, 0] + squares[:, 1])
    b = v[far]
    if (a == b).all():
        return False
    # The point farthest from the line ab (in floating point) is almost always the witness:
    # test it exactly first, then, only when it fails, every point exactly.
    d = (b[0] - a[0]) * (v[:, 1] - a[1]) - (b[1] - a[1]) * (v[:, 0] - a[0])
    i = int(np.argmax(np.abs(d)))
    if orient2d(a[0], a[1], b[0], b[1], v[i, 0], v[i, 1]) != 0.0:
        return True
    from .predicates import orient2d_many

    n = len(v)
    signs = orient2d_many(np.broadcast_to(a, (n, 2)), np.broadcast_to(b, (n, 2)), v)
    return bool((signs != 0.0).any())
