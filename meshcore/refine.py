"""The resumable refinement driver: one algorithm for batch runs, the command line and the app.

:class:`Refiner` owns a mesh and the refinement state (work queue, counters) in arrays, and
runs the compiled loop of :mod:`meshcore.lepp` with a budget: everything at once for a batch
run, one insertion per call when stepping. ``peek()`` plans the next step without taking it.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from . import lepp
from .errors import InputError, PointLimitError

DEFAULT_MAX_POINTS = 20_000_000
GUARANTEED_MIN_ANGLE = 30.0
# Input angles narrower than this get their segments split on concentric shells.
SHELL_ANGLE = 60.0


def _cos2(min_angle: float) -> float:
    if min_angle <= 0:
        return 1.0
    if min_angle == 30.0:
        return 0.75  # exactly cos^2(30 degrees), so a 30-degree angle is never "below"
    return math.cos(math.radians(min_angle)) ** 2


class Refiner:
    """Lepp-Delaunay refinement of ``mesh`` (a copy is kept; the caller's mesh is untouched).

    ``min_angle`` in degrees (0: no angle criterion), ``max_area`` for the whole domain (None:
    none; region seeds' own limits apply in any case), ``max_points`` caps the vertex count.
    """

    def __init__(self, mesh, *, min_angle: float = 30.0, max_area: float | None = None,
                 max_points: int | None = None):
        if not (math.isfinite(min_angle) and 0 <= min_angle < 60):
            raise InputError(f"the minimum angle must be at least 0 and below 60 degrees, "
                             f"not {min_angle}")
        if min_angle > GUARANTEED_MIN_ANGLE:
            warnings.warn(f"a minimum angle of {min_angle} degrees is above "
                          f"{GUARANTEED_MIN_ANGLE}: termination is not guaranteed",
                          stacklevel=2)
        if max_area is not None and not (math.isfinite(max_area) and max_area > 0):
            raise InputError(f"the maximum area must be a positive number, not {max_area}")
        self.mesh = mesh.copy()
        self.min_angle = float(min_angle)
        self.max_area = max_area
        self.params = np.zeros(lepp.PAR_LEN)
        self.params[lepp.PAR_COS2] = _cos2(min_angle)
        self.params[lepp.PAR_MAX_AREA] = np.inf if max_area is None else float(max_area)
        ids = sorted(self.mesh.region_max_area)
        self.limit_ids = np.array(ids, np.int32)
        self.limit_values = np.array([self.mesh.region_max_area[i] for i in ids], np.float64)
        m = self.mesh
        self.apex = lepp.small_angle_apexes(m._points, m._tri, m._twin, m._marker,
                                            m.n_vertices, m._vedge, SHELL_ANGLE)
        self.st = np.zeros(lepp.ST_LEN, np.int64)
        self.st[lepp.ST_CUR] = -1
        self.st[lepp.ST_NV] = m.n_vertices
        self.st[lepp.ST_NT] = m.n_triangles
        self.st[lepp.ST_MAX_POINTS] = DEFAULT_MAX_POINTS if max_points is None else int(max_points)
        self.queue = np.zeros((max(64, m.n_triangles // 4), 4), np.int32)
        self.event = np.zeros(lepp.EV_LEN, np.int64)
        self.path = np.zeros(64, np.int32)
        self.flips = np.zeros(256, np.int32)
        self.stack = np.zeros(256, np.int32)
        m.reserve(m.n_vertices + 1024, m.n_triangles + 2048)
        self.queue = lepp.seed_queue(m._points, m._tri, m._marker, m._region, self.st,
                                     self.queue, self.params, self.limit_ids, self.limit_values)
        self.finished = False

    # -- the loop ---------------------------------------------------------------------------
    def _run(self, budget: int, peek_only: bool) -> int:
        m = self.mesh
        while True:
            if self.apex.shape[0] < len(m._points):
                self.apex = np.concatenate(
                    [self.apex, np.zeros(len(m._points) - len(self.apex), bool)])
            status, self.queue, self.path, self.flips, self.stack = lepp.advance(
                m._points, m._tri, m._twin, m._marker, m._region, m._vedge, m._vertex_marker,
                self.apex, self.st, self.queue, self.params, self.limit_ids, self.limit_values,
                budget, peek_only, self.event, self.path, self.flips, self.stack)
            m.n_vertices = int(self.st[lepp.ST_NV])
            m.n_triangles = int(self.st[lepp.ST_NT])
            if status != lepp.NEED_ROOM:
                break
            m.reserve(2 * m.n_vertices + 16, 2 * m.n_triangles + 32)
        if status == lepp.DONE:
            self.finished = True
        return status

    def run_to_end(self, progress=None, cancel=None, chunk: int = 20000) -> int:
        """Insert points until no target is left; returns the number inserted.

        ``progress(n_inserted, n_vertices)`` is called between chunks of insertions, and
        ``cancel()`` returning True stops the run there (it can be resumed later). Raises
        :class:`PointLimitError` when the point cap is reached, with the mesh so far.
        """
        start = int(self.st[lepp.ST_STEPS])
        while True:
            status = self._run(chunk if (progress or cancel) else 1 << 62, False)
            if status == lepp.POINT_LIMIT:
                raise PointLimitError(
                    f"refinement stopped at the point cap of {int(self.st[lepp.ST_MAX_POINTS])} "
                    f"vertices (--max-points) with work left", mesh=self.mesh)
            if progress:
                progress(int(self.st[lepp.ST_STEPS]) - start, self.mesh.n_vertices)
            if status == lepp.DONE:
                break
            if cancel and cancel():
                break
        return int(self.st[lepp.ST_STEPS]) - start

    @property
    def n_inserted(self) -> int:
        return int(self.st[lepp.ST_STEPS])

    def inserted(self) -> dict[str, int]:
        """Insertions per case so far."""
        return {name: int(self.st[lepp.ST_COUNT0 + i])
                for i, name in enumerate(lepp.CASE_NAMES) if i > 0}


def refine(mesh, *, min_angle: float = 30.0, max_area: float | None = None,
           max_points: int | None = None, progress=None):
    """Lepp-Delaunay refinement of ``mesh``; returns ``(refined mesh, inserted per case)``."""
    refiner = Refiner(mesh, min_angle=min_angle, max_area=max_area, max_points=max_points)
    refiner.run_to_end(progress=progress)
    return refiner.mesh, refiner.inserted()


def elapsed(since: float) -> float:
    return time.perf_counter() - since
