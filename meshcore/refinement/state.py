"""The refinement's state and outcomes, named: one declaration each, read by the compiled loop
(:mod:`meshcore.refinement.loop`), the driver (:mod:`meshcore.refine`), the command line and
the app.

numba compiles an ``IntEnum`` member as the integer constant it is, so the kernels index and
compare with these names at no cost (``state[Field.HEAD]``, ``case == Case.BAD_ANGLE``). A
kernel returning members returns them typed as the enum; the entries Python calls return
``.value`` (a plain int64), which keeps their exported signatures (``export=`` in their decorators)
integer.

The words a user reads for each value (a case's name in counts and traces, its row in the
statistics table, the sentence of a step's reason) are in one table per enum below, beside
the values they describe.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from .._compile import FLOATS, INT8S, INT32_ROWS, INT32S, INT64S, POINTS
from .._compile.records import record


class Case(IntEnum):
    """Why a target needs work, and so what kind of point went in (the event's CASE, the
    insertions counted per case)."""

    NONE = 0
    BAD_ANGLE = 1      # a smallest angle below the threshold
    TOO_LARGE = 2      # an area above its region's limit
    ONE_EDGE = 3       # obtuse opposite the only constrained edge (Theorem 6)
    TWO_EDGE = 4       # two constrained edges, the smallest and the longest: split the longest
    ISOSCELES = 5      # two constrained edges, interior smallest edge: M (Figure 14)
    ISOSCELES_N = 6    # ... and then N, at |BN| = |BM|
    THREE_EDGE = 7     # all three edges constrained: an isosceles construction's M
    INTERFACE = 8      # obtuse opposite an interface edge: one midpoint fixes both sides
    CONVERGENT = 9     # like ISOSCELES at a vertex where 3+ constrained edges meet
    CONVERGENT_N = 10  # ... and its points N_j, one on each edge (Figure 18)
    REMOVED = 11       # coarsening: inserted vertices removed (counted, not inserted)

    @property
    def label(self) -> str:
        """The case's name in insertion counts, traces and statistics files."""
        return CASE_TEXT[self].label

    @property
    def title(self) -> str:
        """The case's row in the app's statistics table."""
        return CASE_TEXT[self].title

    def reason(self, min_angle: float) -> str:
        """Why a step of this case was taken, as a phrase ("an angle below 30 degrees")."""
        return CASE_TEXT[self].reason.format(min_angle=min_angle)

    @classmethod
    def from_label(cls, label: str) -> Case:
        return _CASE_BY_LABEL[label]


@dataclass(frozen=True)
class CaseText:
    label: str
    title: str
    reason: str


CASE_TEXT = {
    Case.NONE: CaseText("none", "none", "nothing to do"),
    Case.BAD_ANGLE: CaseText("bad-angle", "an angle below the minimum",
                             "an angle below {min_angle:g} degrees"),
    Case.TOO_LARGE: CaseText("too-large", "an area above its limit", "an area above its limit"),
    Case.ONE_EDGE: CaseText("1-edge", "obtuse, 1 boundary edge",
                            "an obtuse angle opposite its one boundary edge"),
    Case.TWO_EDGE: CaseText("2-edge", "obtuse, 2 boundary edges",
                            "an obtuse angle opposite one of its two boundary edges"),
    Case.ISOSCELES: CaseText("2-edge-isosceles", "obtuse, isosceles point M",
                             "an obtuse angle opposite one of two boundary edges that meet at "
                             "a small angle (the isosceles construction, point M)"),
    Case.ISOSCELES_N: CaseText("2-edge-isosceles-N", "isosceles point N",
                               "the second point N of an isosceles construction"),
    Case.THREE_EDGE: CaseText("3-edge", "obtuse, 3 boundary edges",
                              "an obtuse angle, and all three edges constrained"),
    Case.INTERFACE: CaseText("interface", "obtuse at an interface",
                             "an obtuse angle opposite an interface edge"),
    Case.CONVERGENT: CaseText("convergent", "obtuse, isosceles fan point M",
                              "an obtuse angle where interfaces converge on a vertex (the "
                              "isosceles fan of Figure 18, point M)"),
    Case.CONVERGENT_N: CaseText("convergent-N", "isosceles fan point N",
                                "a point N_j of an isosceles fan"),
    Case.REMOVED: CaseText("removed", "removed by the coarsening",
                           "no longer needed: its removal keeps every guarantee"),
}
_CASE_BY_LABEL = {text.label: case for case, text in CASE_TEXT.items()}


class Phase(IntEnum):
    """Which of the paper's two phases a step belongs to."""

    LEPP = 0     # section 4: Lepp-Delaunay quality improvement
    OBTUSE = 1   # section 5: the nonobtuse-boundary postprocess
    COARSEN = 2  # ours: the inserted vertices not needed removed (meshcore.refinement.coarsen)

    @property
    def label(self) -> str:
        return PHASE_TEXT[self][0]

    @property
    def title(self) -> str:
        """The phase's name as the app's status line and statistics show it."""
        return PHASE_TEXT[self][1]


PHASE_TEXT = {
    Phase.LEPP: ("lepp", "Lepp-Delaunay"),
    Phase.OBTUSE: ("obtuse", "obtuse-angle postprocess"),
    Phase.COARSEN: ("coarsen", "coarsening"),
}


class Where(IntEnum):
    """Where a step's point goes (the event's WHERE)."""

    TERMINAL = 0   # midpoint of the terminal edge
    BOUNDARY = 1   # midpoint of a constrained edge of t* (Figure 9's boundary rule)
    SHELL = 2      # a constrained edge at a small input angle, split on a concentric shell
    CENTROID = 3   # the centroid of the terminal quadrilateral (Lepp-centroid)
    OFFCENTRE = 4  # the target's off-centre, inside a triangle of its Lepp (Param.OFFCENTRE)
    NO_POINT = 5   # the coarsening's step: vertices removed, none inserted

    @property
    def label(self) -> str:
        return WHERE_TEXT[self][0]

    @property
    def how(self) -> str:
        """What the point is, as a phrase ("the centroid of the terminal quadrilateral")."""
        return WHERE_TEXT[self][1]


WHERE_TEXT = {
    Where.TERMINAL: ("terminal-edge", "the midpoint of the terminal edge of its Lepp"),
    Where.BOUNDARY: ("boundary-edge", "the midpoint of a boundary edge that the planned point "
                                      "would encroach on"),
    Where.SHELL: ("concentric-shell", "a point on a concentric shell of a constrained edge at "
                                      "a small input angle"),
    Where.CENTROID: ("centroid", "the centroid of the terminal quadrilateral"),
    Where.OFFCENTRE: ("off-centre", "the target's off-centre (Triangle's point), in its Lepp"),
    Where.NO_POINT: ("no-point", "no point"),
}


class Apex(IntEnum):
    """Kinds of vertex in the apex array: where constrained edges meet at a small angle."""

    NONE = 0
    SHELL = 1    # an input angle below 60 degrees: its segments split on concentric shells
    NARROW = 2   # below the threshold too: triangles spanning it are left alone


class Status(IntEnum):
    """Why the loop returned (meshcore.refinement.loop.advance)."""

    DONE = 0           # no target left
    BUDGET_SPENT = 1   # the insertions asked for went in
    NEED_ROOM = 2      # the mesh arrays are full: grow them and call again
    POINT_LIMIT = 3    # the vertex cap is reached with work left
    PEEKED = 4         # the next step is planned (event written), nothing inserted
    PHASE_CHANGE = 5   # the Lepp stage is done; the obtuse postprocess starts with the next call


class Pause(IntEnum):
    """Why the loop's core (meshcore.refinement.loop) handed back to its caller for what
    only numba's runtime can do (allocate), and where it goes on once that is done. Inside
    the loop only: callers of the loop see a Status."""

    NONE = 0    # nothing to do: the core returned a Status
    PATH = 1    # the Lepp outgrew the path: grow it and plan the step again
    FLIPS = 2   # the insertion's flips want a longer stack or flip log: finish them there
    STAR = 3    # a queue filled while the new vertex's star was queued: grow it, go on
    PHASE = 4   # the Lepp stage is done: seed the obtuse queue (it allocates)


class Field(IntEnum):
    """Slots of the int64 state vector, in order, without holes (``FIELD_COUNT`` long)."""

    HEAD = 0                # Lepp work queue: first live entry
    TAIL = 1                # Lepp work queue: one past the last entry
    CURRENT = 2             # current Lepp target triangle, or -1
    CURRENT_A = 3           # its three vertices, to tell whether it still exists
    CURRENT_B = 4
    CURRENT_C = 5
    CURRENT_CASE = 6        # why the current target needs work (Case)
    N_VERTICES = 7
    N_TRIANGLES = 8
    STEPS = 9               # steps so far: the insertions, and the coarsening (one step)
    MAX_POINTS = 10
    PHASE = 11              # Phase.LEPP until the obtuse postprocess begins
    OBTUSE_HEAD = 12        # obtuse work queue: first live entry
    OBTUSE_TAIL = 13        # obtuse work queue: one past the last entry
    OBTUSE_CURRENT = 14     # current obtuse target, or -1
    OBTUSE_A = 15           # its three vertices
    OBTUSE_B = 16
    OBTUSE_C = 17
    OBTUSE_CASE = 18        # (Case.NONE: the target rows have a queue row's layout)
    PENDING_B = 19          # an isosceles construction under way at vertex B (-1: none): its
    PENDING_A = 20          # points N go at distance PENDING_R (FloatField) from B, on the
    #                         edge BA only (PENDING_A >= 0) or on every constrained edge at B
    #                         (PENDING_A = -1, a fan)
    PENDING_CASE = 21       # the case of those points (ISOSCELES_N or CONVERGENT_N)
    REFUSED = 22            # targets left as they are: their point would come too near a vertex
    REFUSED_VERTEX = 23     # the vertex the first such point would come too near
    N_PUSHED = 24           # rows pushed on the worst-first Lepp queue (each row's QUEUE_SEQ)
    COUNTS = 25             # insertions per case: COUNTS + case, len(Case) slots


FIELD_COUNT = Field.COUNTS + len(Case)


class FloatField(IntEnum):
    """Slots of the float64 state vector, in order, without holes (``FLOAT_FIELD_COUNT``)."""

    PENDING_R = 0    # the distance from B of the pending points N
    REFUSED_X = 1    # the first refused point
    REFUSED_Y = 2


FLOAT_FIELD_COUNT = len(FloatField)


class Param(IntEnum):
    """Slots of the float64 parameter vector (``PARAM_COUNT``), set once per run."""

    COS2 = 0        # cos^2 of the angle threshold
    MAX_AREA = 1    # global area limit (inf: none)
    CENTROID = 2    # > 0: insert the terminal quadrilateral's centroid (Lepp-centroid)
    NONOBTUSE = 3   # > 0: after the Lepp stage, remove obtuse angles opposite constrained edges
    MIN_EDGE2 = 4   # squared shortest edge an insertion may make (the snapping distance)
    WEDGE_COS2 = 5  # cos^2 of WEDGE_DEGREES (or of the threshold, if smaller): in_narrow_wedge
    PAPER = 6       # > 0: the paper as written (variant "paper"): terminal-edge midpoints,
    #                 no shells (M of Figures 14 and 18 at the midpoint), a postprocess
    #                 that only removes obtuse angles (no Lepp re-entry);
    #                 PAPER_WITH_SAFEGUARDS or PAPER_RULES_ALONE (see below)
    OFFCENTRE = 7   # > 0: a target with a smallest angle below about 15.75 degrees (at 30)
    #                 gets its off-centre, this many times its shortest edge from that edge
    #                 (meshcore.refinement.lepp.offcentre_in_lepp); 0: always the Lepp point
    WORST_FIRST = 8  # > 0: the Lepp queue is taken smallest angle first (a priority queue,
    #                 meshcore.refinement.queue), else in the order found
    COARSEN = 9     # > 0: when no target is left, one last step removes the inserted vertices
    #                 the mesh does not need (meshcore.refinement.coarsen)


PARAM_COUNT = len(Param)

# Values of Param.PAPER. The paper's variant runs with our termination safeguards where its
# rules alone do not end (each shown by tests/core/test_paper_variant.py): the encroachment
# test of Figure 9's rule (meshcore.refinement.lepp.plan_lepp; PAPER_RULES_ALONE runs the
# rule as written, to show that it does not end, and is not for use); the triangles whose
# shortest edge spans a narrow input angle left alone (lepp._spans_narrow_angle,
# lepp.in_narrow_wedge: the paper leaves alone only those with a boundary-constrained
# angle, which on a 5-degree input angle ran to the point cap before the kept-corner rule
# and now takes 1672 vertices instead of fewer than 100: tests/core/test_paper_variant.py);
# the kept-corner rule
# (lepp._midpoint_keeps_bad_corner: a centroid where the terminal edge's midpoint would copy
# the target's bad corner at half the size, which ran to the cap on a ring,
# tests/core/test_lepp.py); and, as in ours, the snapping distance
# (insertion.refuse_unsafe) and the point cap. Shells, centroids (but the kept-corner
# rule's) and the Lepp re-entry are improvements, not safeguards: the paper's variant has
# none of them.
PAPER_WITH_SAFEGUARDS = 1.0
PAPER_RULES_ALONE = 2.0


class EventField(IntEnum):
    """Slots of the int64 event record of the latest (or, after a peek, the next) step."""

    CASE = 0
    TARGET = 1
    TERMINAL = 2      # terminal half-edge (in t*)
    SPLIT = 3         # the half-edge split by the insertion
    WHERE = 4
    PATH_LEN = 5
    FLIPS = 6
    VERTEX = 7        # the inserted vertex
    NEW_T0 = 8        # first new triangle slot; new triangles are NEW_T0 .. NEW_T0 + k - 1
    NEW_COUNT = 9
    SPLIT_T0 = 10     # the triangles on either side of the split edge (-1: none)
    SPLIT_T1 = 11
    TARGET_V = 12     # 12, 13, 14: the target's vertices, before the step
    TARGET_V1 = 13
    TARGET_V2 = 14
    TERMINAL_V = 15   # 15, 16: the terminal edge's vertices
    TERMINAL_V1 = 16
    SPLIT_V = 17      # 17, 18: the split edge's vertices
    SPLIT_V1 = 18
    PHASE = 19


EVENT_FIELD_COUNT = len(EventField)

# Columns of a work-queue row: triangle, its three vertices (to tell it still exists), case,
# and, for the Lepp queue taken worst first, its priority (QUEUE_KEY: smaller goes first) and
# its order of arrival (QUEUE_SEQ: first come first among equal keys).
QUEUE_WIDTH = 7
QUEUE_KEY = 5
QUEUE_SEQ = 6


# The arrays of a run, in one record (see meshcore._compile.records: passed as one argument,
# they cost the loop's helpers one reference each call instead of twenty). The mesh arrays
# are those of meshcore.mesh.Mesh (points, tri, twin, marker, component, vedge,
# vertex_marker) and the refiner's (apex, seg_apex: meshcore.refine); the loop may replace
# the growable work arrays (queue, obtuse_queue, path, flips, stack) by longer ones.
Work = record("Work", [
    ("points", POINTS), ("tri", INT32S), ("twin", INT32S), ("marker", INT32S),
    ("component", INT32S), ("vedge", INT32S), ("vertex_marker", INT32S),
    ("state", INT64S),            # Field
    ("state_float", FLOATS),      # FloatField
    ("queue", INT32_ROWS),        # the Lepp queue (meshcore.refinement.queue)
    ("obtuse_queue", INT32_ROWS),  # the postprocess queue
    ("params", FLOATS),           # Param
    ("component_area", FLOATS),   # each component's area limit
    ("apex", INT8S),              # Apex, per vertex
    ("seg_apex", INT32S),         # the narrow apex a vertex on a constrained edge belongs to
    ("event", INT64S),            # EventField: the latest (or peeked) step
    ("event_point", FLOATS),      # its point
    ("path", INT32S),             # its Lepp
    ("flips", INT32S),            # its flips, two triangles each
    ("stack", INT32S),            # the flip stack
    ("record", INT64S),           # the stepping call's step record (meshcore.packed)
], doc="The arrays of a refinement run, one record (fields: Work.FIELDS).")
