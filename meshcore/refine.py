"""The resumable refinement driver: one algorithm for batch runs, the command line and the app.

:class:`Refiner` owns a mesh and the refinement state (work queue, counters) in arrays, and
runs the compiled loop of :mod:`meshcore.refinement.loop` with a budget: everything at once
for a batch run, one insertion per call when stepping. ``peek()`` plans the next step without
taking it.
"""

from __future__ import annotations

import math
import time
import warnings
import weakref
from collections.abc import Mapping

import numpy as np

from .errors import PointLimitError
from .geometry import snap_distance
from .options import (
    DEFAULT_MIN_ANGLE,
    DEFAULT_VARIANT,
    GUARANTEED_MIN_ANGLE,
    SNAP_DEFAULT,
    check_options,
    point_cap,
    variant_lepp_point,
)
from .refinement.coarsen import coarsen_mesh
from .refinement.event import REC_EV, REC_PATH, REC_STEPS, write_record
from .refinement.lepp import WEDGE_DEGREES, small_angle_apexes
from .refinement.loop import advance
from .refinement.queue import seed_queue
from .refinement.state import (
    EVENT_FIELD_COUNT,
    FIELD_COUNT,
    FLOAT_FIELD_COUNT,
    PAPER_WITH_SAFEGUARDS,
    PARAM_COUNT,
    QUEUE_WIDTH,
    Apex,
    Case,
    EventField,
    Field,
    FloatField,
    Param,
    Phase,
    Status,
    Where,
)

# A plain int: step() compares every call's code with it.
BUDGET_SPENT = int(Status.BUDGET_SPENT)
# int64 slots given to a step's record (header, event, point, Lepp path, flips): room for
# all but rare steps, which get theirs built at their size.
RECORD_ROOM = 256
# Input angles narrower than this get their segments split on concentric shells.
SHELL_ANGLE = 60.0
# Below this many times the largest coordinate magnitude (about 4500 units in the last
# place), an edge is too short to refine around whatever the snapping tolerance: midpoints
# and centroids would round onto their corners.
RESOLUTION_FLOOR = 1e-12


def _nobody():
    return None


def offcentre_constant(min_angle: float) -> float:
    """How far from a bad triangle's shortest edge its off-centre goes, in that edge's
    lengths: Triangle's constant, 0.475 cot(min_angle / 2), a little under the 0.5 cot that
    makes the corner at the point exactly ``min_angle`` (about 31.5 degrees there at 30),
    so that the new triangle on the edge is not bad by rounding. 0 (no off-centres) without
    an angle threshold."""
    if not min_angle > 0.0:
        return 0.0
    c = math.cos(math.radians(min_angle))
    return 0.475 * math.sqrt((1.0 + c) / (1.0 - c))


def _cos2(min_angle: float) -> float:
    if min_angle <= 0:
        return 1.0
    if min_angle == 30.0:
        return 0.75  # exactly cos^2(30 degrees), so a 30-degree angle is never "below"
    return math.cos(math.radians(min_angle)) ** 2


def _expected_triangles(mesh, max_area: float, max_points: int) -> int:
    """About how many triangles the area limits alone will make, so that the arrays are sized
    once instead of doubling (and copying) a dozen times on the way. Lepp-centroid at 30
    degrees leaves about 1.5 triangles per limit's worth of area: 1.48 measured on a square
    with an interface at 1e6 triangles, 1.58 at 1e5, where the boundary weighs more. 1.7
    covers both, since a late doubling (copying, and touching twice the memory) costs more
    than the slack. Capped by the point cap."""
    n_t = mesh.n_triangles
    if n_t == 0:
        return 0
    p = mesh.points
    t = mesh.triangles
    area = 0.5 * np.abs((p[t[:, 1], 0] - p[t[:, 0], 0]) * (p[t[:, 2], 1] - p[t[:, 0], 1])
                        - (p[t[:, 1], 1] - p[t[:, 0], 1]) * (p[t[:, 2], 0] - p[t[:, 0], 0]))
    limit = np.minimum(mesh.component_max_area, max_area)[mesh._component[:n_t]]
    with np.errstate(divide="ignore"):
        expected = float(np.sum(np.where(limit < np.inf, area / limit, 0.0))) * 1.7
    return int(min(expected, 2.0 * max_points))


def _mark_wedge_ends(mesh) -> None:
    """Mark the far end of each constrained edge from a narrow apex A with ``-2 - A`` (when
    it belongs to no apex already; the lowest apex wins), so that the kernels can tell a
    triangle inside the wedge whose shortest edge is the one closing it (see
    :func:`meshcore.refinement.lepp.in_narrow_wedge`). Negative, so that everything that asks
    whether a vertex lies on an apex's segment (a mark >= 0) reads the far end as before."""
    n_h = 3 * mesh.n_triangles
    tri = mesh._tri[:n_h]
    constrained = np.flatnonzero(mesh._marker[:n_h] != 0)
    if len(constrained) == 0:
        return
    origin = tri[constrained]
    dest = tri[3 * (constrained // 3) + (constrained % 3 + 1) % 3]
    apex = mesh._vertex_apex
    ends = np.concatenate([np.stack([origin, dest], 1), np.stack([dest, origin], 1)])
    ends = ends[(apex[ends[:, 0]] == ends[:, 0]) & (apex[ends[:, 1]] == -1)]
    if len(ends) == 0:
        return
    # Highest apex first, so that the lowest is written last and wins.
    ends = ends[np.argsort(-ends[:, 0], kind="stable")]
    apex[ends[:, 1]] = -2 - ends[:, 0]


class Refiner:
    """Lepp-Delaunay refinement of ``mesh`` (a copy is kept; the caller's mesh is untouched).

    ``min_angle`` in degrees (0: no angle criterion), ``max_area`` for the whole domain (None:
    none; region seeds' own limits apply in any case), ``max_points`` caps the vertex count.

    ``variant`` is ``"improved"`` (ours, the default) or ``"paper"``: the paper as written
    (terminal-edge midpoints, Figure 9's boundary rule on the last triangle of the Lepp, the
    postprocess's points at midpoints, and no Lepp re-entry during the postprocess; see
    meshcore.refinement.state.Param.PAPER). Both run the same loop.

    ``coarsen`` (ours, with an angle threshold): when no target is left, one last step removes
    the inserted vertices the mesh does not need, keeping every guarantee
    (meshcore.refinement.coarsen); False keeps every inserted vertex. The paper's variant never
    coarsens.

    ``lepp_point`` chooses the point for an interior terminal pair (None: the variant's):
    ``"centroid"`` (ours) inserts the centroid of the terminal quadrilateral, Rivara's
    Lepp-centroid variant; ``"midpoint"`` the midpoint of the terminal edge, as the paper
    does (but the centroid where the midpoint would only copy the target's bad corner at half
    the size: the kept-corner rule, meshcore.refinement.lepp._midpoint_keeps_bad_corner).
    On the paper's four examples the centroid needs fewer points than the midpoint or as
    many (docs/paper-comparison.md, the README's departures from the paper).

    ``checkpoints=False`` keeps only the snapshot of the start, for runs nobody steps back
    through (each snapshot copies the mesh); :meth:`back` still works, by replaying from
    the start.

    ``snap`` (relative to the bounding box diagonal, as for :func:`meshcore.cdt.build_cdt`)
    is the shortest edge an insertion may make: a target whose point would come nearer a
    vertex than that is left as it is (see :meth:`refused`), so features closer than the
    tolerance, or than rounding can resolve, never start a runaway refinement.
    """

    def __init__(self, mesh, *, min_angle: float = DEFAULT_MIN_ANGLE,
                 max_area: float | None = None, max_points: int | None = None,
                 lepp_point: str | None = None,
                 nonobtuse: bool = True, checkpoints: bool = True,
                 snap: float = SNAP_DEFAULT, variant: str = DEFAULT_VARIANT,
                 coarsen: bool = True):
        check_options(min_angle, max_area)
        lepp_point = variant_lepp_point(variant, lepp_point)
        if min_angle > GUARANTEED_MIN_ANGLE:
            warnings.warn(f"a minimum angle of {min_angle} degrees is above "
                          f"{GUARANTEED_MIN_ANGLE}: termination is not guaranteed",
                          stacklevel=2)
        self.mesh = mesh.copy()
        self.min_angle = float(min_angle)
        self.max_area = max_area
        self.params = np.zeros(PARAM_COUNT)
        self.params[Param.COS2] = _cos2(min_angle)
        self.params[Param.MAX_AREA] = np.inf if max_area is None else float(max_area)
        self.params[Param.CENTROID] = 1.0 if lepp_point == "centroid" else 0.0
        self.params[Param.NONOBTUSE] = 1.0 if nonobtuse else 0.0
        self.params[Param.PAPER] = PAPER_WITH_SAFEGUARDS if variant == "paper" else 0.0
        # Ours: off-centres for the worst targets, the worst taken first (the paper's
        # variant has neither: always its Lepp point, in the order found).
        ours = variant != "paper"
        self.params[Param.OFFCENTRE] = offcentre_constant(min_angle) if ours else 0.0
        self.params[Param.WORST_FIRST] = 1.0 if ours else 0.0
        # Ours also removes, at the end, the inserted vertices not needed; only with an angle
        # threshold, which is what makes a removal keep the mesh good (without it, any
        # vertex whose removal keeps the area limits would go, and the angles with it).
        self.params[Param.COARSEN] = (1.0 if coarsen and ours and self.params[Param.COS2] < 1.0
                                      else 0.0)
        self.variant = variant
        points = mesh.points
        floor = RESOLUTION_FLOOR * float(np.abs(points).max()) if len(points) else 0.0
        self.min_edge = max(snap_distance(points, snap), floor)
        self.params[Param.MIN_EDGE2] = self.min_edge ** 2
        # Without an angle threshold the postprocess still runs (with area limits), and
        # still needs the very narrow angles protected.
        wedge_cos2 = math.cos(math.radians(WEDGE_DEGREES)) ** 2
        cos2 = self.params[Param.COS2]
        self.params[Param.WEDGE_COS2] = max(cos2, wedge_cos2) if cos2 < 1.0 else wedge_cos2
        # Called with this refiner when the Lepp stage ends: before the first obtuse step, or
        # (without the postprocess) before the coarsening.
        self.on_lepp_done = None
        self._stop_at_phase_change = False
        # Area limit per component (its seed's), as the kernels index it.
        self.component_area = np.ascontiguousarray(self.mesh.component_max_area, np.float64)
        m = self.mesh
        n_expected = _expected_triangles(m, self.params[Param.MAX_AREA],
                                         point_cap(max_points))
        m.reserve(m.n_vertices + n_expected // 2 + 1024, m.n_triangles + n_expected + 2048)
        # What the area limits alone will make, about (for progress reports).
        self.expected_vertices = m.n_vertices + n_expected // 2
        self.apex = small_angle_apexes(m._points, m._tri, m._twin, m._marker,
                                            m.n_vertices, m._vedge, SHELL_ANGLE,
                                            cos2 if cos2 < 1.0 else wedge_cos2)
        m._vertex_apex[: m.n_vertices] = np.where(
            self.apex[: m.n_vertices] == Apex.NARROW, np.arange(m.n_vertices), -1)
        _mark_wedge_ends(m)
        self.state = np.zeros(FIELD_COUNT, np.int64)
        self.state_float = np.zeros(FLOAT_FIELD_COUNT)
        self.state[Field.CURRENT] = -1
        self.state[Field.OBTUSE_CURRENT] = -1
        self.state[Field.PENDING_B] = -1
        self.state[Field.N_VERTICES] = m.n_vertices
        # The vertices from here on are the refinement's own: the coarsening may remove them.
        self.first_inserted = m.n_vertices
        self.state[Field.N_TRIANGLES] = m.n_triangles
        self.state[Field.MAX_POINTS] = point_cap(max_points)
        self.queue = np.zeros((max(64, m.n_triangles // 4), QUEUE_WIDTH), np.int32)
        self.obtuse_queue = np.zeros((64, QUEUE_WIDTH), np.int32)
        self.event = np.zeros(EVENT_FIELD_COUNT, np.int64)
        self.event_point = np.zeros(2)
        self.path = np.zeros(64, np.int32)
        self.flips = np.zeros(256, np.int32)
        # (At least insertion.BEYOND_SCRATCH: the loop lends it to near_beyond's search.)
        self.stack = np.zeros(512, np.int32)
        self.queue = seed_queue(m._points, m._tri, m._marker, m._component, self.state,
                                     self.queue, self.params, self.component_area,
                                     m._vertex_apex)
        # The packed state and the compiled call that steps it (see meshcore.packed); None
        # until the first step, and again whenever an array is replaced here.
        self._packed = None
        self._step_call = None
        # The buffer packed calls write their record into, and the event that reads it (a
        # weak reference): before the buffer is rewritten, a live event takes a copy.
        self._record_buffer = np.empty(RECORD_ROOM, np.int64)
        self._last_event = _nobody
        # Steps between checkpoints, at least (see _plan_checkpoint).
        self.checkpoint_every = 256
        self._keep_checkpoints = checkpoints
        self._checkpoints = []
        self._checkpoint()

    # -- the loop ---------------------------------------------------------------------------
    def _run(self, budget: int, peek_only: bool, status: int | None = None) -> int:
        """Run the loop for ``budget`` insertions (or a peek), through growth and the phase
        change. ``status``: what a call just made by the caller returned, to be handled
        before calling again."""
        m = self.mesh
        state = self.state
        # A call the caller made counts against the budget when it inserted.
        at_entry = int(state[Field.STEPS]) - (1 if status == Status.BUDGET_SPENT else 0)
        remaining = budget
        # Arrays are replaced below, so a packed state would be stale; the loop rewrites the
        # point the last event reads.
        self._packed = None
        self._detach_last_event()
        while True:
            if status is None:
                status, self.queue, self.obtuse_queue, self.path, self.flips, self.stack = (
                    advance(m._points, m._tri, m._twin, m._marker, m._component, m._vedge,
                            m._vertex_marker, state, self.state_float, self.queue,
                            self.obtuse_queue, self.params, self.component_area, self.apex,
                            m._vertex_apex, remaining, peek_only, self.event,
                            self.event_point, self.path, self.flips, self.stack))
            # A restart (after growing, or at the end of the Lepp stage) gets what is left of
            # the budget, not all of it again.
            remaining = budget - (int(state[Field.STEPS]) - at_entry)
            m.n_vertices = int(state[Field.N_VERTICES])
            m.n_triangles = int(state[Field.N_TRIANGLES])
            if status == Status.PHASE_CHANGE:
                if self.on_lepp_done is not None:
                    self.on_lepp_done(self)
                if self._stop_at_phase_change:
                    break
                if remaining <= 0 and not peek_only:
                    status = Status.BUDGET_SPENT
                    break
                status = None
                continue
            if status == Status.DONE and self._coarsening_due():
                status = self._coarsen_step(peek_only)
                break
            if status != Status.NEED_ROOM:
                break
            m.reserve(2 * m.n_vertices + 16, 2 * m.n_triangles + 32)
            extra = len(m._points) - len(self.apex)
            if extra > 0:
                self.apex = np.concatenate([self.apex, np.zeros(extra, np.int8)])
            if remaining <= 0 and not peek_only:
                status = Status.BUDGET_SPENT
                break
            status = None
        return status

    def _coarsening_due(self) -> bool:
        return (self.params[Param.COARSEN] > 0.0
                and self.state[Field.PHASE] != Phase.COARSEN)

    def _coarsen_step(self, peek_only: bool) -> int:
        """The coarsening (meshcore.refinement.coarsen), one step: planned (a peek) or done.
        Its event names no target nor point; ``new_triangles`` is every triangle."""
        m = self.mesh
        state = self.state
        event = self.event
        event[:] = -1
        event[EventField.CASE] = Case.REMOVED
        event[EventField.PHASE] = Phase.COARSEN
        event[EventField.WHERE] = Where.NO_POINT
        event[EventField.PATH_LEN] = 0
        event[EventField.FLIPS] = 0
        self.event_point[:] = np.nan
        if peek_only:
            return Status.PEEKED
        if self.params[Param.NONOBTUSE] <= 0.0 and self.on_lepp_done is not None:
            # Without the postprocess the Lepp stage ends here, before the coarsening.
            self.on_lepp_done(self)
        n_vertices, n_triangles, removed = coarsen_mesh(
            m._points, m._tri, m._twin, m._marker, m._component, m._vedge, m._vertex_marker,
            self.apex, m._vertex_apex, m.n_vertices, m.n_triangles, self.first_inserted,
            self.params, self.component_area)
        m.n_vertices = state[Field.N_VERTICES] = n_vertices
        m.n_triangles = state[Field.N_TRIANGLES] = n_triangles
        state[Field.PHASE] = Phase.COARSEN
        state[Field.STEPS] += 1
        state[Field.COUNTS + Case.REMOVED] += removed
        event[EventField.VERTEX] = removed
        # Every triangle changed, or (nothing removed) none.
        event[EventField.NEW_T0] = 0
        event[EventField.NEW_COUNT] = n_triangles if removed else 0
        return Status.BUDGET_SPENT

    def _raise_point_limit(self):
        raise PointLimitError(
            f"refinement stopped at the point cap of {int(self.state[Field.MAX_POINTS])} "
            f"vertices (--max-points) with work left", mesh=self.mesh)

    def run_to_end(self, progress=None, cancel=None, chunk: int = 20000,
                   seconds: float | None = None) -> int:
        """Insert points until no target is left; returns the number inserted.

        ``progress(n_inserted, n_vertices)`` is called between chunks of insertions, and
        ``cancel()`` returning True stops the run there (it can be resumed later). With
        ``seconds``, chunks are sized as the run goes to take about that long each (a chunk
        holds the GIL, so this bounds how long another thread waits, at any mesh size);
        otherwise they are ``chunk`` insertions. Raises :class:`PointLimitError` when the
        point cap is reached, with the mesh so far.
        """
        start = self.n_inserted
        if seconds is not None:
            chunk = 1000
        while True:
            started = time.perf_counter()
            status = self._run(chunk if (progress or cancel) else 1 << 62, False)
            if seconds is not None:
                elapsed = max(time.perf_counter() - started, 1e-5)
                chunk = int(min(max(chunk * seconds / elapsed, 100), 4 * chunk, 1_000_000))
            if status == Status.POINT_LIMIT:
                self._raise_point_limit()
            if progress:
                progress(self.n_inserted - start, self.mesh.n_vertices)
            if status == Status.DONE or (cancel and cancel()):
                break
        self._checkpoint()
        return self.n_inserted - start

    def run_steps(self, n: int) -> int:
        """Insert up to ``n`` points at batch speed; returns how many went in. Raises
        :class:`PointLimitError` at the point cap."""
        start = self.n_inserted
        if n > 0:
            status = self._run(n, False)
            if status == Status.POINT_LIMIT:
                self._raise_point_limit()
        self._checkpoint()
        return self.n_inserted - start

    def run_to_phase_end(self, progress=None, cancel=None, chunk: int = 20000) -> int:
        """During the Lepp stage: insert points until it is done (the obtuse postprocess
        would come next). During the postprocess, which (in our variant) hands new work back
        to the Lepp stage as it goes, this runs to the end."""
        if self.state[Field.PHASE] == Phase.OBTUSE or self.params[Param.NONOBTUSE] <= 0:
            return self.run_to_end(progress=progress, cancel=cancel, chunk=chunk)
        start = self.n_inserted
        self._stop_at_phase_change = True
        try:
            while True:
                status = self._run(chunk, False)
                if status == Status.POINT_LIMIT:
                    self._raise_point_limit()
                if progress:
                    progress(self.n_inserted - start, self.mesh.n_vertices)
                if status in (Status.DONE, Status.PHASE_CHANGE) or (cancel and cancel()):
                    break
        finally:
            self._stop_at_phase_change = False
        self._checkpoint()
        return self.n_inserted - start

    # -- stepping ---------------------------------------------------------------------------
    def peek(self) -> StepEvent | None:
        """What the next step will do, without doing it; None when refinement is done."""
        self._detach_last_event()
        # Only a refiner already stepping peeks through the packed state: a lone peek (after a
        # batch run) need not load the stepping kernels (nor numba, see meshcore._compile).
        code, _ = self._call(True) if self._packed is not None else (-1, -1)
        record = self._record_buffer
        if code != Status.PEEKED:
            status = self._run(1, True, self._took(code))
            if status in (Status.DONE, Status.POINT_LIMIT):
                return None
            record = self._record()
        event = StepEvent(self, record, False)
        self._last_event = weakref.ref(event)
        return event

    def step(self) -> StepEvent | None:
        """Insert exactly one point (with its flips); returns the event record, or None when
        there is nothing left to do. Raises :class:`PointLimitError` at the point cap.

        The record (a read-only mapping) holds what :meth:`peek` said, plus ``flips`` (how
        many) and ``new_triangles`` (every triangle the insertion created or changed)."""
        # Kept lean: stepping runs this once per insertion, and the call itself costs less
        # than the insertion. Growth, the phase change and the end go through _run.
        last = self._last_event()
        if last is not None:
            # The call below rewrites the record buffer that event reads.
            last._detach()
        state = self._packed
        code, n_triangles = (self._step_call(state, 1, False) if state is not None
                             else self._call(False))
        m = self.mesh
        if code == BUDGET_SPENT:
            # One insertion: one vertex more.
            m.n_vertices += 1
            m.n_triangles = n_triangles
            record = self._record_buffer
        else:
            status = self._run(1, False, self._took(code))
            if status == Status.DONE:
                return None
            if status == Status.POINT_LIMIT:
                self._raise_point_limit()
            record = self._record()
        if m.n_vertices >= self._next_checkpoint:
            self._checkpoint()
        event = StepEvent(self, record, True)
        self._last_event = weakref.ref(event)
        return event

    def _detach_last_event(self):
        last = self._last_event()
        if last is not None:
            last._detach()

    def _call(self, peek_only: bool) -> tuple[int, int]:
        """One call of the loop, budget one, on the packed state (packed first when needed);
        returns its code (see meshcore.packed) and triangle count, or (-1, -1) where packing
        is not available. The call writes its record into ``_record_buffer``."""
        if self._packed is None:
            from . import packed

            if not packed.AVAILABLE:
                return -1, -1
            if self._step_call is None:
                self._step_call = packed.entry_point()
            m = self.mesh
            self._packed = packed.pack(
                m._points, m._tri, m._twin, m._marker, m._component, m._vedge, m._vertex_marker,
                self.state, self.state_float, self.queue, self.obtuse_queue, self.params,
                self.component_area,
                self.apex, m._vertex_apex, self.event, self.event_point, self.path,
                self.flips, self.stack, self._record_buffer)
        return self._step_call(self._packed, 1, peek_only)

    def _took(self, code: int) -> int | None:
        """Take back what a packed call that returned ``code`` changed; returns its status
        for _run (None: no call was made)."""
        if code < 0:
            return None
        from . import packed

        if code & packed.REPLACED:
            self.queue, self.obtuse_queue, self.path, self.flips, self.stack = packed.work_arrays(
                self._packed)
        return code & ~(packed.REPLACED | packed.NO_RECORD)

    def _record(self):
        """The record of the latest step or peek, from the refiner's arrays."""
        event = self.event
        record = np.empty(REC_PATH + int(event[EventField.PATH_LEN])
                          + 2 * int(event[EventField.FLIPS]), np.int64)
        write_record(self.state, event, self.path, self.flips, record)
        return record

    def back(self, progress=None, chunk: int = 20000) -> bool:
        """Undo the last step exactly (returns False when there is none).

        The state is restored from the nearest checkpoint at or before the step before, and
        the steps from there are replayed: the same input and the same steps give the same
        arrays, bit for bit. With ``progress``, the replay runs in chunks of ``chunk`` steps
        and ``progress(n_replayed, n_vertices)`` is called after each (as in run_to_end), so
        that a caller in a worker thread can let other threads run."""
        target = self.n_inserted - 1
        if target < 0:
            return False
        while self._checkpoints and self._checkpoints[-1][0] > target:
            self._checkpoints.pop()
        steps, snapshot = self._checkpoints[-1]
        self._restore(snapshot)
        while self.n_inserted < target:
            left = target - self.n_inserted
            self._run(left if progress is None else min(chunk, left), False)
            if self.n_inserted == target - left:
                break  # nothing replayed: cannot happen with the same steps; never loop
            if progress is not None:
                progress(self.n_inserted - steps, self.mesh.n_vertices)
        if target > steps:
            if target - steps >= self.checkpoint_every:
                # The next back() need not replay all of that again.
                self._checkpoint()
        self._plan_checkpoint()
        return True

    def reset(self) -> None:
        """Back to the triangulation this refiner started from."""
        del self._checkpoints[1:]
        self._restore(self._checkpoints[0][1])
        self._plan_checkpoint()

    def _snapshot(self):
        m = self.mesh
        n_v, n_t = m.n_vertices, m.n_triangles
        return (m._points[:n_v].copy(), m._tri[: 3 * n_t].copy(), m._twin[: 3 * n_t].copy(),
                m._marker[: 3 * n_t].copy(), m._component[:n_t].copy(), m._vedge[:n_v].copy(),
                m._vertex_marker[:n_v].copy(), m._vertex_apex[:n_v].copy(), self.state.copy(),
                self.state_float.copy(),
                self.queue[self.state[Field.HEAD]: self.state[Field.TAIL]].copy(),
                self.obtuse_queue[self.state[Field.OBTUSE_HEAD]:
                                  self.state[Field.OBTUSE_TAIL]].copy())

    def _checkpoint(self):
        if self._checkpoints and not self._keep_checkpoints:
            self._next_checkpoint = 1 << 62
            return
        if not (self._checkpoints and self._checkpoints[-1][0] == self.n_inserted):
            self._checkpoints.append((self.n_inserted, self._snapshot()))
        self._plan_checkpoint()

    def _plan_checkpoint(self):
        """Steps take the next snapshot when the mesh reaches ``_next_checkpoint`` vertices:
        ``checkpoint_every`` steps after the last one, or an eighth of its triangle count on
        bigger meshes. A snapshot copies the mesh, so this keeps its share of a step small
        at any size (and the memory they take linear in the steps); back() replays at most
        that many steps, at batch speed."""
        _, snapshot = self._checkpoints[-1]
        n_vertices, n_triangles = len(snapshot[0]), len(snapshot[4])
        self._next_checkpoint = n_vertices + max(self.checkpoint_every, n_triangles // 8)

    def _restore(self, snapshot):
        (points, tri, twin, marker, component, vedge, vertex_marker, seg_apex, state, state_float,
         queue, obtuse_queue) = snapshot
        m = self.mesh
        n_v, n_t = len(points), len(component)
        m._points[:n_v] = points
        m._tri[: 3 * n_t] = tri
        m._twin[: 3 * n_t] = twin
        m._marker[: 3 * n_t] = marker
        m._component[:n_t] = component
        m._vedge[:n_v] = vedge
        m._vertex_marker[:n_v] = vertex_marker
        m._vertex_apex[:n_v] = seg_apex
        m._vertex_apex[n_v:] = -1
        # Slots past the live part are garbage to the kernels, but clear them so a restored
        # state compares equal to the original, capacity and all.
        m._tri[3 * n_t:] = -1
        m._twin[3 * n_t:] = -1
        m._marker[3 * n_t:] = 0
        m._component[n_t:] = 0
        m._points[n_v:] = 0.0
        m._vedge[n_v:] = -1
        m._vertex_marker[n_v:] = 0
        m.n_vertices, m.n_triangles = n_v, n_t
        self._packed = None
        self.state[:] = state
        self.state_float[:] = state_float
        n_q = len(queue)
        if len(self.queue) < n_q + 64:
            self.queue = np.zeros((n_q + 64, QUEUE_WIDTH), np.int32)
        self.queue[:n_q] = queue
        self.state[Field.HEAD] = 0
        self.state[Field.TAIL] = n_q
        n_obtuse = len(obtuse_queue)
        if len(self.obtuse_queue) < n_obtuse + 64:
            self.obtuse_queue = np.zeros((n_obtuse + 64, QUEUE_WIDTH), np.int32)
        self.obtuse_queue[:n_obtuse] = obtuse_queue
        self.state[Field.OBTUSE_HEAD] = 0
        self.state[Field.OBTUSE_TAIL] = n_obtuse

    @property
    def n_inserted(self) -> int:
        return int(self.state[Field.STEPS])

    def refused(self) -> dict | None:
        """The targets left as they are because their point would come nearer a vertex than
        :attr:`min_edge`: ``{"count", "point": (x, y), "vertex", "vertex_point"}`` (the first
        such point and the vertex it came near), or None when there were none."""
        count = int(self.state[Field.REFUSED])
        if count == 0:
            return None
        v = int(self.state[Field.REFUSED_VERTEX])
        x, y = self.state_float[FloatField.REFUSED_X], self.state_float[FloatField.REFUSED_Y]
        return {"count": count,
                "point": (float(x), float(y)),
                "vertex": v, "vertex_point": tuple(float(c) for c in self.mesh._points[v])}

    def inserted(self) -> dict[str, int]:
        """Insertions per case so far."""
        return {case.label: int(self.state[Field.COUNTS + case])
                for case in Case if case not in (Case.NONE, Case.REMOVED)}

    @property
    def removed(self) -> int:
        """Vertices the coarsening removed (0 before it, and in the paper's variant)."""
        return int(self.state[Field.COUNTS + Case.REMOVED])

    def stats(self) -> dict:
        """The paper's table row of the mesh as it stands (see meshcore.quality)."""
        from .quality import stage_row

        return {"current": stage_row(self.mesh, self.min_angle), "inserted": self.inserted()}


class StepEvent(Mapping):
    """What one step does (planned by peek) or did (returned by step): a read-only mapping.

    Keys: ``step``, ``phase``, ``case``, ``target`` (triangle), ``target_vertices``,
    ``target_coordinates``, ``lepp`` (the Lepp path, triangle ids before the step),
    ``terminal_edge`` and ``split_edge`` (vertex pairs), ``where`` (what kind of point),
    ``point`` (x, y), ``vertex`` (its index), ``reason`` (a sentence); after a step also
    ``flips`` and ``new_triangles``. The coarsening's step (phase "coarsen", case "removed")
    has no target, Lepp nor point (``target`` and ``vertex`` -1; ``terminal_edge``,
    ``split_edge`` and ``point`` None), and every triangle is among its ``new_triangles``
    (none when it removed nothing).
    Values are built when first read, so stepping stays cheap when nobody looks.
    """

    _PLANNED = ("step", "phase", "case", "target", "target_vertices", "target_coordinates",
                "lepp", "terminal_edge", "split_edge", "where", "point", "vertex", "reason")
    _DONE = (*_PLANNED, "flips", "new_triangles")

    __slots__ = ("_refiner", "_record", "_point", "_done", "_values", "__weakref__")

    def __init__(self, refiner, record, done):
        # record: see meshcore.refinement.event.write_record; read only when a value is asked for,
        # as is the point, in the refiner's event_point until the next step or peek.
        self._refiner = refiner
        self._record = record
        self._point = refiner.event_point
        self._done = done
        self._values = None

    def _detach(self):
        """Keep a copy of the record and the point: the refiner is about to rewrite the
        buffers read so far."""
        self._record = self._record.copy()
        self._point = self._point.copy()

    def _field(self, field: int) -> int:
        return int(self._record[REC_EV + field])

    def _keys(self):
        return self._DONE if self._done else self._PLANNED

    def __iter__(self):
        return iter(self._keys())

    def __len__(self):
        return len(self._keys())

    def __getitem__(self, key):
        if key not in self._keys():
            raise KeyError(key)
        if self._values is None:
            self._values = {}
        if key not in self._values:
            self._values[key] = self._compute(key)
        return self._values[key]

    def __eq__(self, other):
        if isinstance(other, Mapping):
            return dict(self.items()) == dict(other.items())
        return NotImplemented

    __hash__ = None

    def __repr__(self):
        return f"StepEvent({dict(self.items())!r})"

    def _compute(self, key):
        record = self._record
        field = self._field
        if key == "step":
            # A planned step is the next one.
            return int(record[REC_STEPS]) + (0 if self._done else 1)
        if key == "phase":
            return Phase(field(EventField.PHASE)).label
        if key == "case":
            return Case(field(EventField.CASE)).label
        if key == "target":
            return field(EventField.TARGET)
        if key == "target_vertices":
            return [field(EventField.TARGET_V + k) for k in range(3)]
        if key == "target_coordinates":
            points = self._refiner.mesh._points
            return [[float(points[v, 0]), float(points[v, 1])] for v in self["target_vertices"]
                    if v >= 0]
        n_path = field(EventField.PATH_LEN)
        if key == "lepp":
            return [int(t) for t in record[REC_PATH: REC_PATH + n_path]]
        if key in ("terminal_edge", "split_edge"):
            # None for the coarsening's step, which has neither.
            first = EventField.TERMINAL_V if key == "terminal_edge" else EventField.SPLIT_V
            edge = (field(first), field(first + 1))
            return edge if edge[0] >= 0 else None
        if key == "where":
            return Where(field(EventField.WHERE)).label
        if key == "point":
            if field(EventField.WHERE) == Where.NO_POINT:
                return None
            return (float(self._point[0]), float(self._point[1]))
        if key == "vertex":
            return field(EventField.VERTEX)
        if key == "reason":
            return _reason(self, self._refiner.min_angle)
        if key == "flips":
            return field(EventField.FLIPS)
        # new_triangles
        touched = {field(EventField.NEW_T0) + i for i in range(field(EventField.NEW_COUNT))}
        touched |= {t for t in (field(EventField.SPLIT_T0), field(EventField.SPLIT_T1)) if t >= 0}
        first = REC_PATH + n_path
        flips = record[first: first + 2 * field(EventField.FLIPS)]
        touched |= {int(t) for t in flips}
        return sorted(touched)


def coarsening_reason(min_angle: float, removed: int | None = None) -> str:
    """The coarsening step's sentence: planned (``removed`` None) or done."""
    keeps = (f"each removal keeps every angle at {min_angle:g} degrees or more, the boundary "
             "nonobtuse and the mesh Delaunay")
    if removed is None:
        return f"removing the inserted vertices not needed: {keeps}"
    return f"removed {removed} inserted vert{'ex' if removed == 1 else 'ices'} not needed: {keeps}"


def _reason(record, min_angle: float) -> str:
    if record["phase"] == Phase.COARSEN.label:
        return coarsening_reason(min_angle, record._refiner.removed if record._done else None)
    why = Case.from_label(record["case"]).reason(min_angle)
    if record["phase"] == Phase.OBTUSE.label:
        return f"triangle {record['target']} has {why}; inserting a point on that edge"
    how = Where(record._field(EventField.WHERE)).how
    n_lepp = len(record["lepp"])
    return (f"triangle {record['target']} has {why}; its Lepp has {n_lepp} "
            f"triangle{'' if n_lepp == 1 else 's'}; inserting {how}")


# Vertices a 30-degree Lepp mesh puts per unit of the lower bound of the integral of
# 1 / lfs^2 (lfs the local feature size) that estimated_vertices computes: 3.5 to 4 measured
# on slivers, up to 12.5 on isolated small features (the inputs of tests/core/test_runaway.py).
# A quarter keeps the estimate at a fourteenth of the count or less, so that a run is refused
# up front only when it cannot fit under the cap.
VERTICES_PER_LFS_AREA = 0.25


def feature_sizes(mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The local feature size at each vertex of a constrained triangulation, estimated from
    its star: the distance to the nearest other vertex joined to it, or to a constrained edge
    opposite it. Returns (lfs (n_vertices,), kind (0: a vertex, 1: a constrained edge), which
    (the vertex, or the constrained half-edge))."""
    p = mesh.points
    t = mesh.triangles.astype(np.int64)
    n = len(p)
    lfs = np.full(n, np.inf)
    kind = np.zeros(n, np.int8)
    which = np.full(n, -1, np.int64)
    if len(t) == 0:
        return lfs, kind, which
    markers = mesh.markers.reshape(-1, 3)
    # Candidates (vertex, distance, kind, which): each edge for both its ends, and each
    # constrained edge for the vertex opposite it; the nearest per vertex wins.
    cand_v, cand_d, cand_kind, cand_which = [], [], [], []
    for k in range(3):
        i, j, o = t[:, k], t[:, (k + 1) % 3], t[:, (k + 2) % 3]
        d = np.hypot(*(p[j] - p[i]).T)
        cand_v += [i, j]
        cand_d += [d, d]
        cand_kind += [np.zeros(len(t), np.int8)] * 2
        cand_which += [j, i]
        c = np.flatnonzero(markers[:, k] != 0)
        if len(c):
            pi, pj, po = p[i[c]], p[j[c]], p[o[c]]
            u = pj - pi
            s = np.clip(((po - pi) * u).sum(axis=1) / (u * u).sum(axis=1), 0.0, 1.0)
            cand_v.append(o[c])
            cand_d.append(np.hypot(*(po - pi - s[:, None] * u).T))
            cand_kind.append(np.ones(len(c), np.int8))
            cand_which.append(3 * c + k)
    v, d = np.concatenate(cand_v), np.concatenate(cand_d)
    order = np.lexsort((d, v))
    first = order[np.r_[True, v[order][1:] != v[order][:-1]]]
    lfs[v[first]] = d[first]
    kind[v[first]] = np.concatenate(cand_kind)[first]
    which[v[first]] = np.concatenate(cand_which)[first]
    return lfs, kind, which


def _inverse_square_integral(area, f):
    """The integral of 1 / f^2 over triangles of ``area`` on which f is linear with corner
    values ``f`` (n, 3): 2 A times the second divided difference of -log at the three values
    (Hermite-Genocchi)."""
    f = np.maximum(np.sort(f, axis=1), np.finfo(float).tiny)
    a, b, c = f[:, 0], f[:, 1], f[:, 2]

    def first(x, y):
        # -(log y - log x) / (y - x), stable as y approaches x (then -1/x).
        gap = y - x
        with np.errstate(divide="ignore", invalid="ignore"):
            out = -np.log1p(gap / x) / gap
        return np.where(gap > 1e-9 * y, out, -1.0 / np.sqrt(x * y))

    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        second = (first(b, c) - first(a, b)) / (c - a)
    close = (c - a) <= 1e-3 * c
    # Nearly constant: the integrand is 1 / f^2 (and the divided difference 1 / (2 f^2)).
    second = np.where(close, 1.0 / (2.0 * a * c), second)
    return 2.0 * area * np.maximum(second, 0.0)


def _point_segment_distance(x, a, b):
    u = b - a
    length2 = np.maximum((u * u).sum(axis=1), np.finfo(float).tiny)
    s = np.clip(((x - a) * u).sum(axis=1) / length2, 0.0, 1.0)
    return np.hypot(*(x - a - s[:, None] * u).T)


def _cone_integrals(p, t, area, lfs):
    """Per triangle, a lower bound of the integral of 1 / lfs^2 from its corners alone.

    lfs is 1-Lipschitz, so lfs(x) <= f_i + |x - p_i| for each corner p_i (f_i its feature
    size). Over the sector of the corner's angle theta_i out to its altitude h_i (a part of
    the triangle), the integral of 1 / (f_i + r)^2 is theta_i (log(1 + h_i / f_i) -
    h_i / (f_i + h_i)); the largest of the three is kept. A large triangle whose corners all
    have tiny feature sizes of their own costs only about log(size / feature) by this
    bound, as a graded mesh does."""
    best = np.zeros(len(t))
    for k in range(3):
        i, j, o = t[:, k], t[:, (k + 1) % 3], t[:, (k + 2) % 3]
        u, w = p[j] - p[i], p[o] - p[i]
        opposite = np.hypot(*(p[o] - p[j]).T)
        theta = np.abs(np.arctan2(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0], (u * w).sum(axis=1)))
        with np.errstate(divide="ignore", invalid="ignore"):
            h = np.where(opposite > 0, 2.0 * area / opposite, 0.0)
        f = np.maximum(lfs[i], np.finfo(float).tiny)
        ratio = h / f
        sector = theta * (np.log1p(ratio) - ratio / (1.0 + ratio))
        best = np.maximum(best, np.where(np.isfinite(sector), sector, 0.0))
    return best


def _sliver_integrals(mesh, p, t, area):
    """Per triangle, a lower bound of the integral of 1 / lfs^2 where it lies between two
    constrained edges that share no vertex (two features close along a length: a sliver).

    For a constrained edge pq of the triangle and a constrained edge o-r at its opposite
    corner o, lfs(x) <= D(x) = max(d(x, pq), d(x, or)): a disk of that radius reaches both.
    D is convex, so on the triangle it is at most its linear interpolant from the corner
    values D(p) = d(p, or), D(q) = d(q, or), D(o) = d(o, pq), whose integral is exact (see
    :func:`_inverse_square_integral`). The largest over the triangle's pairs is kept.

    Pieces of one input segment (split by an input vertex on it) are separate features
    here, as they are to refinement: only the vertices refinement itself puts on the two
    segments of a narrow input angle let thin triangles between them stand (see
    :func:`meshcore.refinement.lepp.needs_work`), so this bound is for a triangulation before
    refinement, not for a mesh part-way through it."""
    n_t = len(t)
    best = np.zeros(n_t)
    markers = mesh.markers.reshape(-1, 3)
    # Constrained edges, once each (both half-edges carry the marker), by vertex (CSR).
    e_t, e_k = np.nonzero(markers)
    if len(e_t) == 0:
        return best
    a, b = t[e_t, e_k], t[e_t, (e_k + 1) % 3]
    n_v = len(p)
    # Sorted, each once: np.unique would import numpy.ma (10-19 ms of the command's start).
    edge_keys = np.sort(np.minimum(a, b) * n_v + np.maximum(a, b))
    edge_keys = edge_keys[np.r_[True, edge_keys[1:] != edge_keys[:-1]]]
    edges = np.stack([edge_keys // n_v, edge_keys % n_v], axis=1)
    ends = np.concatenate([edges[:, 0], edges[:, 1]])
    others = np.concatenate([edges[:, 1], edges[:, 0]])
    order = np.argsort(ends, kind="stable")
    ends, others = ends[order], others[order]
    start = np.searchsorted(ends, np.arange(n_v + 1))
    degree = np.diff(start)
    # Candidates: each constrained half-edge of a triangle, with each constrained edge at
    # its opposite corner.
    i, j, o = a, b, t[e_t, (e_k + 2) % 3]
    count = degree[o]
    which = np.repeat(np.arange(len(e_t)), count)
    if len(which) == 0:
        return best
    offset = np.arange(len(which)) - np.repeat(np.cumsum(count) - count, count)
    slot = start[o[which]] + offset
    r = others[slot]
    i, j, o, tri = i[which], j[which], o[which], e_t[which]
    apart = (r != i) & (r != j)
    i, j, o, r, tri = i[apart], j[apart], o[apart], r[apart], tri[apart]
    if len(tri) == 0:
        return best
    d = np.stack([_point_segment_distance(p[i], p[o], p[r]),
                  _point_segment_distance(p[j], p[o], p[r]),
                  _point_segment_distance(p[o], p[i], p[j])], axis=1)
    integral = _inverse_square_integral(area[tri], d)
    np.maximum.at(best, tri, integral)
    return best


def estimated_vertices(mesh, lfs=None) -> float:
    """A lower bound, about, of the vertices a quality mesh of this triangulation needs for
    its features alone (area limits aside): VERTICES_PER_LFS_AREA times a lower bound of the
    integral of 1 / lfs^2 over the domain (lfs the local feature size: the radius of the
    smallest disk about a point that reaches two features sharing no vertex).

    Each triangle contributes the larger of two bounds, both from upper bounds of lfs: the
    cone at each corner (see :func:`_cone_integrals`: an isolated small feature costs only
    the logarithm of its size) and the sliver between two constrained edges (see
    :func:`_sliver_integrals`: two features close along a length cost their length over
    their distance). Neither interpolates lfs between corners whose small sizes come from
    separate features, which would count a large triangle between them as full of them."""
    if lfs is None:
        lfs, _, _ = feature_sizes(mesh)
    t = mesh.triangles.astype(np.int64)
    if len(t) == 0:
        return 0.0
    p = mesh.points
    area = 0.5 * np.abs((p[t[:, 1], 0] - p[t[:, 0], 0]) * (p[t[:, 2], 1] - p[t[:, 0], 1])
                        - (p[t[:, 1], 1] - p[t[:, 0], 1]) * (p[t[:, 2], 0] - p[t[:, 0], 0]))
    per_triangle = np.maximum(_cone_integrals(p, t, area, lfs),
                              _sliver_integrals(mesh, p, t, area))
    return float(VERTICES_PER_LFS_AREA * np.sum(per_triangle))


def closest_features(mesh, geometry) -> tuple[str, float, tuple[float, float]]:
    """The two closest features of a constrained triangulation of ``geometry`` (a vertex and
    a vertex or a segment, named by input number and line where they are input items): a
    phrase naming them, their distance, and where."""
    lfs, kind, which = feature_sizes(mesh)
    if not np.isfinite(lfs).any():
        return "", float("inf"), (float("nan"), float("nan"))
    v = int(np.argmin(lfs))
    p = mesh.points
    first = _input_vertex_name(geometry, p[v])
    if kind[v] == 0:
        second = _input_vertex_name(geometry, p[which[v]])
    else:
        e = int(which[v])
        t, k = divmod(e, 3)
        tri = mesh.triangles[t]
        second = _input_segment_name(geometry, p[tri[k]], p[tri[(k + 1) % 3]])
    where = (float(p[v, 0]), float(p[v, 1]))
    return f"{first} and {second}", float(lfs[v]), where


def _line_note(geometry, kind: str, index: int) -> str:
    line = geometry.source.line(kind, index) if geometry.source else None
    return f" (line {line})" if line else ""


def _input_vertex_name(geometry, point) -> str:
    hit = np.flatnonzero((geometry.vertices == point).all(axis=1))
    if len(hit) == 0:
        return f"the crossing point ({point[0]:.6g}, {point[1]:.6g})"
    i = int(hit[0])
    return f"vertex {i}{_line_note(geometry, 'vertex', i)}"


def _input_segment_name(geometry, a, b) -> str:
    """The input segment that the mesh edge a-b is a piece of (the nearest to both ends)."""
    s = geometry.segments
    if len(s) == 0:
        return "the convex hull"
    p, q = geometry.vertices[s[:, 0]], geometry.vertices[s[:, 1]]
    u = q - p
    length2 = np.maximum((u * u).sum(axis=1), np.finfo(float).tiny)

    def distance(x):
        f = np.clip(((x - p) * u).sum(axis=1) / length2, 0.0, 1.0)
        return np.hypot(*(x - p - f[:, None] * u).T)

    i = int(np.argmin(np.maximum(distance(a), distance(b))))
    return f"segment {i}{_line_note(geometry, 'segment', i)}"


def check_feature_budget(mesh, geometry, max_points: int | None) -> float:
    """Raise :class:`PointLimitError` (with ``mesh``, the triangulation) before refining
    when the input's features alone need more vertices than the cap: two features so close
    that the mesh between them would not fit (see :func:`estimated_vertices`). Returns the
    estimate otherwise."""
    cap = point_cap(max_points)
    lfs, _, _ = feature_sizes(mesh)
    needed = estimated_vertices(mesh, lfs)
    if needed <= cap:
        return needed
    names, distance, (x, y) = closest_features(mesh, geometry)
    raise PointLimitError(
        f"the input's features need at least about {needed:.2g} vertices, more than the "
        f"point cap of {cap} (--max-points): {names} are only {distance:.3g} apart at "
        f"({x:.6g}, {y:.6g}); move them apart, or snap them together with a larger --snap",
        mesh=mesh)


def area_limit_demand(mesh, geometry, max_area: float | None):
    """``(needed, who, area)``: the vertices the area limits alone need at least (no
    triangle may be larger than its limit, so a region of area A under a limit a needs at
    least A / a triangles, and a triangulation has about half as many vertices as
    triangles); the limit that asks the most, named (``--max-area``, or a region seed by
    number and line); and the area it covers. None without an area limit."""
    n_t = mesh.n_triangles
    if n_t == 0:
        return None
    global_limit = np.inf if max_area is None else float(max_area)
    p = mesh.points
    t = mesh.triangles
    area = 0.5 * np.abs((p[t[:, 1], 0] - p[t[:, 0], 0]) * (p[t[:, 2], 1] - p[t[:, 0], 1])
                        - (p[t[:, 1], 1] - p[t[:, 0], 1]) * (p[t[:, 2], 0] - p[t[:, 0], 0]))
    component = mesh._component[:n_t]
    component_area = np.bincount(component, weights=area,
                                 minlength=len(mesh.component_max_area))
    own = mesh.component_max_area
    limit = np.minimum(own, global_limit)
    if not (limit < np.inf).any():
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        triangles = np.where(limit < np.inf, component_area / limit, 0.0)
    needed = 0.5 * float(triangles.sum())
    worst = int(np.argmax(triangles))
    if own[worst] <= global_limit:
        seeds = np.flatnonzero(geometry.region_max_areas == own[worst])
        i = int(seeds[0]) if len(seeds) else -1
        line = geometry.source.line("region", i) if geometry.source and i >= 0 else None
        who = (f"region seed {i}" + (f" (line {line})" if line else "")
               + f" limits its triangles to {own[worst]:.3g}")
    else:
        who = f"--max-area limits triangles to {global_limit:.3g}"
    return needed, who, float(component_area[worst])


def check_area_budget(mesh, geometry, max_area: float | None, max_points: int | None) -> None:
    """Raise :class:`PointLimitError` (with ``mesh``, the triangulation) before refining
    when the area limits alone need more vertices than the cap (see
    :func:`area_limit_demand`)."""
    cap = point_cap(max_points)
    demand = area_limit_demand(mesh, geometry, max_area)
    if demand is None or demand[0] <= cap:
        return
    needed, who, area = demand
    raise PointLimitError(
        f"the area limits need at least about {needed:.2g} vertices, more than the point cap "
        f"of {cap} (--max-points): {who} over an area of {area:.3g}; "
        "raise the maximum area or the point cap", mesh=mesh)
