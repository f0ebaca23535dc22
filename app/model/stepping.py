"""The stepping session through the core's refinement, with no Qt: the triangulation it
started from, its settings, the :class:`meshcore.refine.Refiner` it drives, the Lepp stage's
table row once the refinement is past it, and what each recent step changed (for Back and the
incremental redraw). app.stepper puts buttons, a timer and a worker thread around it.

A session starts from a constrained Delaunay triangulation (:meth:`SteppingSession.start`).
After a batch Mesh it starts *at the end* (``pending_end``): the final mesh is on screen and
no refiner exists yet; the first Back replays all but the last step (same input, same steps,
same mesh), which is where one step back from the end lies.
"""

from __future__ import annotations

import numpy as np

from meshcore.options import DEFAULT_VARIANT
from meshcore.refinement.state import Phase

from .mesh_data import MeshChange

# The phases' names in the status line.
_PHASE_BY_LABEL = {phase.label: phase for phase in Phase}
# Steps whose changed triangles are kept, so that Back can redraw only what it undoes.
UNDO_RECORDS = 10_000


def describe(event) -> str:
    """The status line for a peek record: what the next step will do."""
    if not event:
        return "Refinement finished: no step left"
    phase = _PHASE_BY_LABEL.get(event.get("phase"))
    title = phase.title if phase is not None else str(event.get("phase", ""))
    head = f"Next step {event['step']} ({title})" if "step" in event else f"Next ({title})"
    reason = event.get("reason") or (f"case {event.get('case', '?')}, target triangle "
                                     f"{event.get('target', '?')}")
    point = event.get("point")
    where = f", at ({point[0]:.4g}, {point[1]:.4g})" if point is not None else ""
    return f"{head}: {reason}{where}"


def prepare_back(refiner, progress=None, chunk: int = 20000):
    """After a run to the end: step back once and forward again, so that the refiner keeps a
    checkpoint one step before the end (its back() replays from the nearest checkpoint,
    which after a long run lies up to an eighth of the mesh behind) and the last step's
    record is known. Back from the end then restores that checkpoint at once and redraws
    only what the last step changed. Returns (n_inserted, the triangles the last step made
    or changed), or None at the triangulation. ``progress`` and ``chunk``: as for
    Refiner.back (a worker thread hands over the GIL in ``progress``)."""
    end = refiner.n_inserted
    if end <= 0 or not refiner.back(progress=progress, chunk=chunk):
        return None
    event = refiner.step()
    return end, changed_triangles(event)


def changed_triangles(event) -> np.ndarray | None:
    """The triangle slots a step changed, for redrawing only those; None for a coarsening
    step that removed vertices: it moves vertices and renumbers triangles all over the mesh
    (its redraw, and its Back's, is a whole one)."""
    triangles = np.asarray(event["new_triangles"], np.int64)
    if event["phase"] == Phase.COARSEN.label and len(triangles):
        return None
    return triangles


class SteppingSession:
    """One stepping session (see the module docstring). ``refiner_factory``: the Refiner
    class (tests pass their own); None: stepping is unavailable."""

    def __init__(self, refiner_factory=None):
        self.factory = refiner_factory
        self.geometry = None
        self.cdt = None
        self.min_angle = 30.0
        self.max_area = None
        self.variant = DEFAULT_VARIANT
        self.refiner = None
        self.lepp_end = None
        self.pending_end = False
        self.end_steps = 0
        # Names of refinement states (state_key), what the last change was (last_change,
        # read by the window when the stepper reports a new mesh), and the triangles each
        # recent step changed (for Back).
        self._generation = 0
        self.last_change: MeshChange | None = None
        self.undo_records: list[tuple[int, np.ndarray | None]] = []
        # The step count from which Back is cheap however big the mesh: the end of a run,
        # after prepare_back (the refiner replays fewer than its checkpoint_every steps).
        self.quick_back_at: int | None = None

    @property
    def available(self) -> bool:
        return self.factory is not None

    @property
    def has_session(self) -> bool:
        return self.cdt is not None or self.geometry is not None

    def start(self, cdt=None, min_angle: float = 30.0, max_area=None, geometry=None,
              end_steps: int | None = None, variant: str = DEFAULT_VARIANT) -> None:
        """A session from this constrained Delaunay triangulation (or, lazily, from the
        geometry's). With ``end_steps`` the refinement has already been run to its end by a
        batch Mesh (that many insertions) and its final mesh is on screen; otherwise the
        refiner is made now."""
        self.clear()
        self.cdt, self.geometry = cdt, geometry
        self.min_angle, self.max_area, self.variant = float(min_angle), max_area, variant
        self.pending_end = end_steps is not None
        self.end_steps = int(end_steps or 0)
        if not self.pending_end and self.available:
            self.new_refiner()

    def clear(self) -> None:
        self.refiner = None
        self.cdt = self.geometry = None
        self.pending_end = False
        self.end_steps = 0

    def triangulation(self):
        """The constrained Delaunay triangulation the session starts from (built from the
        geometry the first time it is needed)."""
        if self.cdt is None and self.geometry is not None:
            from meshcore.cdt import build_cdt

            self.cdt = build_cdt(self.geometry)
        return self.cdt

    def state_key(self):
        """A name for the refinement state now (None without a refiner): equal keys, equal
        meshes. A MeshData made of the mesh carries it (see MeshData.after_change)."""
        if self.refiner is None:
            return None
        return (id(self), self._generation, self.refiner.n_inserted)

    def changed_wholesale(self) -> None:
        """The mesh changed by more than recorded steps (a new refiner, a run, a replay)."""
        self._generation += 1
        self.undo_records = []
        self.last_change = None
        self.quick_back_at = None

    def prepared_back(self, last_step) -> None:
        """A run to the end was followed by prepare_back, which gave ``last_step``: Back from
        here restores the checkpoint it kept (and redraws what the last step changed)."""
        self.undo_records = [last_step]
        self.quick_back_at = int(last_step[0])

    def starting_back(self) -> bool:
        """Called as each Back starts: whether it replays only a few steps (see
        prepared_back). A Back from anywhere else drops the checkpoint prepare_back kept
        (the refiner keeps none past the state it goes back to), so it ends this."""
        n = self.refiner.n_inserted if self.refiner is not None else None
        if n != self.quick_back_at:
            self.quick_back_at = None
        return n is not None and n == self.quick_back_at

    def record_step(self, before, event) -> None:
        """A step from state ``before`` just went in: keep what it changed (None: the whole
        mesh, see changed_triangles)."""
        triangles = changed_triangles(event)
        self.undo_records.append((self.refiner.n_inserted, triangles))
        del self.undo_records[:-UNDO_RECORDS]
        self.last_change = (MeshChange(before, self.state_key(), triangles)
                            if triangles is not None else None)

    def take_undo_record(self) -> np.ndarray | None:
        """The triangles the step Back is about to undo changed (None: not recorded)."""
        n = self.refiner.n_inserted
        if self.undo_records and self.undo_records[-1][0] == n:
            return self.undo_records.pop()[1]
        self.undo_records = []
        return None

    def new_refiner(self):
        """A refiner from the triangulation, with the session's settings."""
        self.changed_wholesale()
        self.refiner = self.factory(self.triangulation(), min_angle=self.min_angle,
                                    max_area=self.max_area, variant=self.variant)
        self.lepp_end = None
        self.refiner.on_lepp_done = self._lepp_done
        return self.refiner

    def _lepp_done(self, refiner) -> None:
        """The core's hook at the end of the Lepp stage (before the first step of the obtuse
        postprocess), in whichever thread runs the refiner: keep that stage's table row."""
        from meshcore.quality import stage_row

        self.lepp_end = (refiner.n_inserted, stage_row(refiner.mesh, refiner.min_angle))

    @property
    def lepp_row(self) -> dict | None:
        """The table row at the end of the Lepp stage, once the refinement is past it."""
        r = self.refiner
        if self.lepp_end is None or r is None or r.n_inserted < self.lepp_end[0]:
            return None
        return self.lepp_end[1]

    def report(self, peek) -> dict:
        """What the statistics show of the session now, ``peek`` being the next step."""
        r = self.refiner
        inserted = r.inserted()
        if r.removed:
            inserted["removed"] = r.removed
        return {"inserted": inserted, "n_inserted": r.n_inserted, "done": peek is None,
                "lepp_row": self.lepp_row,
                "phase": peek["phase"] if peek is not None else None}
