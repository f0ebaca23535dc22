"""Painter paths built straight from numpy arrays, and the outlines of sets of triangles.

Two costs dominate the drawing of a large mesh, and both are avoided here:

- building a ``QPainterPath`` element by element. :func:`build_path` writes the coordinates
  into the path's own element array in one numpy assignment (the hook pyqtgraph uses for its
  experimental mode); when that hook does not match the running Qt (checked once, on a small
  path, against pyqtgraph's portable builder) it falls back to ``pg.arrayToQPath``.
- filling many small triangles. A set of triangles (all those of one region, or of one quality
  class) is filled through its outline instead: the rim half-edges of the set (those whose
  neighbour is outside it) chained into closed loops, which keep the triangles' counter-
  clockwise orientation, filled with the winding rule. Holes in the set wind the other way, so
  they stay empty; the fill costs the length of the rim, not the number of triangles.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6 import QtCore, QtGui

from .loops import chain_loops

# QPainterPath element types, as the element array stores them.
MOVE_TO, LINE_TO = 0, 1


def _direct_path(x: np.ndarray, y: np.ndarray, line_to: np.ndarray) -> QtGui.QPainterPath:
    from pyqtgraph.Qt import internals

    path = QtGui.QPainterPath()
    elements = internals.get_qpainterpath_element_array(path, len(x))
    elements["x"] = x
    elements["y"] = y
    elements["c"] = line_to
    # Marks the cached bounds dirty, so Qt recomputes them from the elements just written.
    path.setElementPositionAt(0, float(x[0]), float(y[0]))
    return path


def _portable_path(x: np.ndarray, y: np.ndarray, line_to: np.ndarray) -> QtGui.QPainterPath:
    # pyqtgraph's connect array says, for point i, whether it connects to point i + 1.
    connect = np.append(line_to[1:], 0).astype(np.int32)
    return pg.arrayToQPath(x, y, connect=connect, finiteCheck=False)


def _direct_works() -> bool:
    x = np.array([0.0, 1.0, 2.0, 5.0, 6.0])
    y = np.array([0.0, 1.0, 0.0, 3.0, -2.0])
    line_to = np.array([0, 1, 1, 0, 1], np.int32)
    try:
        got = _direct_path(x, y, line_to)
    except Exception:  # noqa: BLE001 - any failure means: use the portable builder
        return False
    want = _portable_path(x, y, line_to)
    if got.elementCount() != want.elementCount():
        return False
    for i in range(want.elementCount()):
        a, b = got.elementAt(i), want.elementAt(i)
        if (a.x, a.y, a.type) != (b.x, b.y, b.type):
            return False
    return got.boundingRect() == want.boundingRect()


_DIRECT: bool | None = None


def build_path(x: np.ndarray, y: np.ndarray, line_to: np.ndarray,
               winding: bool = False) -> QtGui.QPainterPath:
    """The path through points (x[i], y[i]) (n,) float64; ``line_to`` (n,) says, per point,
    whether a line joins it to the point before (else it starts a new subpath)."""
    global _DIRECT
    n = len(x)
    if n == 0:
        return QtGui.QPainterPath()
    x = np.ascontiguousarray(x, np.float64)
    y = np.ascontiguousarray(y, np.float64)
    line_to = np.asarray(line_to, np.int32).copy()
    line_to[0] = MOVE_TO
    if _DIRECT is None:
        _DIRECT = _direct_works()
    path = _direct_path(x, y, line_to) if _DIRECT else _portable_path(x, y, line_to)
    if winding:
        path.setFillRule(QtCore.Qt.FillRule.WindingFill)
    return path


def segments_arrays(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, line_to) of separate line segments; xy (n, 2, 2) holds their two ends."""
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    line_to = np.tile(np.array([MOVE_TO, LINE_TO], np.int32), len(xy) // 2)
    return xy[:, 0].copy(), xy[:, 1].copy(), line_to


def segments_path(xy: np.ndarray) -> QtGui.QPainterPath:
    """Separate line segments; xy (n, 2, 2) holds their two ends."""
    return build_path(*segments_arrays(xy))


def triangles_arrays(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, line_to) of triangles, each its own closed subpath; corners (n, 3, 2)."""
    corners = np.asarray(corners, np.float64).reshape(-1, 3, 2)
    closed = np.concatenate([corners, corners[:, :1]], axis=1).reshape(-1, 2)
    line_to = np.tile(np.array([MOVE_TO, LINE_TO, LINE_TO, LINE_TO], np.int32), len(corners))
    return closed[:, 0].copy(), closed[:, 1].copy(), line_to


def triangles_path(corners: np.ndarray) -> QtGui.QPainterPath:
    """Each triangle as its own closed subpath; corners (n, 3, 2). Drawn with a pen, every
    triangle shows its three edges (meant for a handful of triangles: see outline_path)."""
    return build_path(*triangles_arrays(corners), winding=True)


def polyline_arrays(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    return xy[:, 0].copy(), xy[:, 1].copy(), np.ones(len(xy), np.int32)


def polyline_path(xy: np.ndarray) -> QtGui.QPainterPath:
    return build_path(*polyline_arrays(xy))


# -- outlines of triangle sets -------------------------------------------------------------
def rim_edges(triangles: np.ndarray, neighbors: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(k, 2) vertex pairs: the edges of the masked triangles whose neighbour is not masked
    (or is none), oriented as in their triangle (counter-clockwise around the set).

    triangles, neighbors (n, 3) int; edge k of a triangle runs from corner k to corner k + 1
    and ``neighbors[t, k]`` is the triangle across it, -1 on the rim of the mesh.
    """
    ids = np.flatnonzero(mask)
    tri = triangles[ids]
    nb = neighbors[ids]
    rim = nb < 0
    rim |= ~mask[np.where(rim, 0, nb)]
    return np.stack([tri[rim], tri[:, [1, 2, 0]][rim]], axis=1)


def outline_arrays(points: np.ndarray, triangles: np.ndarray, neighbors: np.ndarray,
                   mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, line_to) of the masked triangles' rim loops (see outline_path)."""
    if not np.any(mask):
        return np.zeros(0), np.zeros(0), np.zeros(0, np.int32)
    seq, starts = chain_loops(rim_edges(triangles, neighbors, mask), len(points))
    xy = points[seq]
    return xy[:, 0].copy(), xy[:, 1].copy(), (1 - starts).astype(np.int32)


def outline_path(points: np.ndarray, triangles: np.ndarray, neighbors: np.ndarray,
                 mask: np.ndarray) -> QtGui.QPainterPath:
    """The masked triangles as closed rim loops (winding fill: filled exactly where the
    triangles are; a pen draws the set's outline only)."""
    return build_path(*outline_arrays(points, triangles, neighbors, mask), winding=True)
