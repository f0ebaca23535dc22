"""The event record of a step: its plan (what a peek shows), then what the insertion did.

``event`` is an int64 vector indexed by :class:`~meshcore.refinement.state.EventField`,
``event_point`` the float64 point ``(x, y)``. A planner (:func:`meshcore.refinement.lepp.
plan_lepp`, :func:`meshcore.refinement.nonobtuse.plan_obtuse`, :func:`meshcore.refinement.
nonobtuse.plan_pending`) fills both with :func:`write_plan`; the insertion reads the plan back
and adds its flips and new triangles. :func:`write_record` copies the integer part, with the
Lepp path and the flips, into the one int64 buffer the stepping call hands back; the point
stays in ``event_point`` (float64), where the reader of the record finds it.
"""

from __future__ import annotations

from .._compile import INT32S, INT64S, njit
from ..topology import next_edge
from .state import EVENT_FIELD_COUNT, EventField, Field

# The record of a step or a peek (int64, see write_record): the step count after it,
# the event (EventField), the Lepp path and the flips.
REC_STEPS = 0      # insertions so far
REC_EV = 1         # EVENT_FIELD_COUNT fields
# Then the path (EventField.PATH_LEN triangles), and 2 triangles per flip.
REC_PATH = REC_EV + EVENT_FIELD_COUNT


@njit(cache=True, inline="always")
def write_plan(tri, state, event, event_point, phase, case, t, terminal, e, px, py, where,
               n_path):
    """The plan of the next step: the target ``t``, the terminal half-edge of its Lepp (of
    ``n_path`` triangles, already in the path array), the half-edge ``e`` the point (px, py)
    goes on or beside, and where it is (Where). (Without a loop or a branch: inlined as one
    block, the reference counts that binding its arrays takes are pruned.)"""
    event[EventField.PHASE] = phase
    event[EventField.CASE] = case
    event[EventField.TARGET] = t
    event[EventField.TARGET_V] = tri[3 * t]
    event[EventField.TARGET_V1] = tri[3 * t + 1]
    event[EventField.TARGET_V2] = tri[3 * t + 2]
    event[EventField.TERMINAL_V] = tri[terminal]
    event[EventField.TERMINAL_V + 1] = tri[next_edge(terminal)]
    event[EventField.SPLIT_V] = tri[e]
    event[EventField.SPLIT_V + 1] = tri[next_edge(e)]
    event_point[0] = px
    event_point[1] = py
    event[EventField.TERMINAL] = terminal
    event[EventField.SPLIT] = e
    event[EventField.WHERE] = where
    event[EventField.PATH_LEN] = n_path
    event[EventField.FLIPS] = 0
    event[EventField.VERTEX] = state[Field.N_VERTICES]
    event[EventField.NEW_T0] = state[Field.N_TRIANGLES]
    event[EventField.NEW_COUNT] = 0


@njit(cache=True, inline="always", export=(INT64S, INT64S, INT32S, INT32S, INT64S))
def write_record(state, event, path, flips, record):
    """Write the record of the step (or peek) just made into ``record`` (see ``REC_*``);
    returns False, having written only the step count, when it needs more room than that."""
    record[REC_STEPS] = state[Field.STEPS]
    n_path = event[EventField.PATH_LEN]
    n_flips = 2 * event[EventField.FLIPS]
    if REC_PATH + n_path + n_flips > record.shape[0]:
        return False
    # Element by element: slice assignments would cost more than the step.
    for k in range(EVENT_FIELD_COUNT):
        record[REC_EV + k] = event[k]
    for k in range(n_path):
        record[REC_PATH + k] = path[k]
    for k in range(n_flips):
        record[REC_PATH + n_path + k] = flips[k]
    return True
