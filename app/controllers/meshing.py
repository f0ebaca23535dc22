"""Meshing and stepping: runs the batch meshing (meshcore.mesh_geometry, in a worker thread),
starts the stepping sessions, puts each new mesh on screen (prepared off the GUI thread when
big, app.prepare) with its statistics, and marks a mesh the geometry has left behind.

The mesh and its statistics are the Qt-free :class:`app.model.session.MeshSession`; this
controller keeps it and the views in step.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6 import QtCore

from meshcore import checks

from ..meshing import MeshJob, run_meshing
from ..model.mesh_data import MeshData
from ..model.session import MeshSession
from ..prepare import OFF_THREAD_TRIANGLES, Preparer
from ..stepper import Stepper

# The variants (meshcore.options.VARIANTS) by the names the variant box shows.
VARIANT_NAMES = {"improved": "ours", "paper": "paper"}

OUTDATED_STATUS = ("the mesh shown is out of date: Mesh (Ctrl+M) or Step starts again from the "
                   "edited geometry; Undo or Redo back to the mesh's geometry makes it current")


def _counts_of(data, rows):
    """The histogram counts of these triangle slots of ``data`` (those it has)."""
    from ..panels.statistics import histogram_counts

    rows = rows[(rows >= 0) & (rows < data.n_triangles)]
    return histogram_counts(data.min_angles[rows], data.max_angles[rows])


class MeshingController(QtCore.QObject):
    """``settings()``: the settings shown (min angle, max area or None, variant);
    ``checked_settings()`` the same, or None (with the reason said) while the max area box
    holds refused text; ``show_message(text)``; ``show_busy(busy, determinate)`` and
    ``show_progress(fraction)`` for the status bar; ``problems()``: the geometry's problem
    marks, ``repairs()``: its repair marks; ``finished(ok)`` after every meshing run (True
    when a mesh came back); ``after_paint(callback)``: calls it once the canvas has painted
    next (a new mesh's statistics are computed then, see app.prepare; None: as soon as its
    layers are ready)."""

    def __init__(self, document, session: MeshSession, layers, stats_panel, outdated_mark, *,
                 settings: Callable, checked_settings: Callable,
                 show_message: Callable[[str], None],
                 show_busy: Callable[[bool, bool], None],
                 show_progress: Callable[[float], None],
                 problems: Callable[[], list], repairs: Callable[[], list],
                 finished: Callable[[bool], None], refiner_factory=None,
                 after_paint: Callable[[Callable], None] | None = None, parent=None):
        super().__init__(parent)
        self.document = document
        self.session = session
        self.layers = layers
        self.stats_panel = stats_panel
        self.outdated_mark = outdated_mark
        self._settings = settings
        self._checked_settings = checked_settings
        self._show_message = show_message
        self._show_busy = show_busy
        self._show_progress = show_progress
        self._problems = problems
        self._repairs = repairs
        self._finished = finished
        self.job: MeshJob | None = None
        self._last_peek = None
        # A new mesh's arrays and pictures are prepared off the GUI thread (app.prepare);
        # meshes from this many triangles on (tests set 0 to prepare every one).
        self.off_thread_triangles = OFF_THREAD_TRIANGLES
        self.preparer = Preparer(self._prepared_display, self._prepared_statistics,
                                 self._preparation_failed, self, after_paint=after_paint)
        # Callbacks to run once the mesh is on screen.
        self._when_shown: list = []
        self.stepper = Stepper(self, refiner_factory, start_session=self.start_stepping,
                               can_start=lambda: self.document.state.n_vertices >= 3,
                               settings=checked_settings, is_outdated=self.is_outdated)
        self.stepper.meshChanged.connect(self._stepper_mesh)
        self.stepper.peeked.connect(self._stepper_peek)
        self.stepper.message.connect(show_message)
        self.stepper.statsChanged.connect(self._stepper_stats)
        self.stepper.busyChanged.connect(self._stepper_busy)
        self.stepper.progressed.connect(self._stepper_progress)
        self.stepper.runFinished.connect(self._stepper_run_finished)

    @property
    def busy(self) -> bool:
        return self.job is not None or self.stepper.busy

    def shutdown(self) -> None:
        """Stop every run (before the window goes away)."""
        self.stepper.shutdown()
        if self.job is not None:
            self.job.cancel()
            self.job.wait(10000)

    # -- a mesh out of date ---------------------------------------------------------------
    def is_outdated(self) -> bool:
        """Whether a mesh or a stepping session is there, made from another geometry than the
        one being edited."""
        return self.session.is_outdated(self.document.state, self.stepper.session.has_session)

    def geometry_edited(self) -> None:
        """After an edit: keep the mesh and the session, marked out of date (a run or Play in
        progress stops, saying so); Undo/Redo back to their geometry unmarks them."""
        if self.session.mesh is None and not self.stepper.session.has_session:
            return
        was_marked = self.outdated_mark.shown
        if not self.is_outdated():
            self._update_outdated_mark()
            if was_marked:
                self._show_message("Back at the geometry the mesh was made from: it is up to "
                                   "date again")
            return
        stopped = ""
        if self.stepper.busy:
            self.stepper.cancel()
            stopped = "Geometry changed, the run is stopping: "
        elif self.stepper.playing:
            self.stepper.stop()
            stopped = "Geometry changed, Play paused: "
        self._update_outdated_mark()
        if not was_marked or stopped:
            self._show_message(f"{stopped or 'Geometry changed: '}{OUTDATED_STATUS}")

    def _update_outdated_mark(self) -> None:
        outdated = self.is_outdated()
        if outdated != self.outdated_mark.shown:
            self.outdated_mark.show(outdated)
            # The plan of the next step belongs to the old geometry's session.
            self._show_peek(None if outdated else self._last_peek)

    def settings_changed(self, what: str) -> None:
        """A setting changed: say so, and while a stepping session runs with another value,
        when it takes effect (a session keeps the settings it started with). Always said, so
        that no message about the setting's last value stays standing."""
        note = self.settings_note(what)
        if not note:
            now = self._setting_texts(what)[0]
            stepping = self.stepper.session.has_session and not self.is_outdated()
            note = (f"{what.capitalize()} set to {now}"
                    + (", as the refinement on screen has it" if stepping else ""))
        self._show_message(note)

    def _setting_texts(self, what: str) -> tuple[str, str]:
        """(the setting shown, the stepping session's), as the messages say them."""
        stepping = self.stepper.session
        angle, area, variant = self._settings()
        now = {"min angle": f"{angle:g}\N{DEGREE SIGN}",
               "max area": f"{area:g}" if area else "none",
               "variant": VARIANT_NAMES.get(variant, variant)}[what]
        was = {"min angle": f"{stepping.min_angle:g}\N{DEGREE SIGN}",
               "max area": f"{stepping.max_area:g}" if stepping.max_area else "none",
               "variant": VARIANT_NAMES.get(stepping.variant, stepping.variant)}[what]
        return now, was

    def settings_note(self, what: str) -> str:
        """When the setting shown takes effect, while the stepping session on screen has
        another ("" when it has this one, or there is none)."""
        if not self.stepper.session.has_session or self.is_outdated():
            return ""
        now, was = self._setting_texts(what)
        if now == was:
            return ""
        return (f"{what.capitalize()} set to {now}: the refinement on screen keeps {was}; "
                f"Reset (Ctrl+R) restarts the stepping with {now}, Mesh (Ctrl+M) meshes with it")

    # -- batch meshing ----------------------------------------------------------------------
    def mesh_now(self, synchronous: bool = False) -> None:
        """Mesh the geometry (meshcore.mesh_geometry): in a worker thread (the window stays
        responsive), or here. Stepping then starts at the end of the refinement."""
        if self.busy:
            self._show_message("A run is in progress: wait for it or cancel it (Esc)")
            return
        state = self.document.state
        if state.n_vertices < 3:
            self._show_message("Nothing to mesh: draw the outer boundary first (B)")
            self._finished(False)
            return
        settings = self._checked_settings()
        if settings is None:
            self._finished(False)
            return
        geometry = state.geometry_to_mesh()
        min_angle, max_area, variant = settings
        self._show_message("Meshing...")
        if synchronous:
            try:
                result = run_meshing(geometry, min_angle, max_area, variant=variant)
            except Exception as error:  # noqa: BLE001 - reported, never a crash
                self._mesh_failed(error)
            else:
                self._mesh_succeeded(result, geometry, state)
            return
        self.job = MeshJob(geometry, min_angle, max_area, self, variant=variant)
        self.job.progressed.connect(self._mesh_progress)
        self.job.succeeded.connect(lambda r, g=geometry, st=state: self._mesh_succeeded(r, g, st))
        self.job.failed.connect(self._mesh_failed)
        self.job.cancelled.connect(self._mesh_cancelled)
        self.job.finished.connect(self._job_done)
        self._set_busy(True, determinate=True)
        self.job.start()

    def cancel(self) -> None:
        if self.job is not None:
            self.job.cancel()
            self._show_message("Cancelling...")
        elif self.stepper.busy:
            self.stepper.cancel()

    def _set_busy(self, busy: bool, determinate: bool = False) -> None:
        self._show_busy(busy, determinate)
        self.stepper.update_enabled()

    def _mesh_progress(self, fraction: float, message: str) -> None:
        self._show_progress(fraction)
        if message:
            self._show_message(f"Meshing: {message}")

    def _job_done(self) -> None:
        job, self.job = self.job, None
        self._set_busy(False)
        if job is not None:
            job.deleteLater()

    def _mesh_succeeded(self, result, geometry=None, state=None) -> None:
        if state is not None and state is not self.document.state:
            self._show_message("The geometry changed while meshing: mesh again (Ctrl+M)")
            self._finished(False)
            return
        min_angle, max_area, variant = self._settings()
        inserted = dict(result.inserted or {})
        if result.removed:
            inserted["removed"] = result.removed
        self.session.mesh_state = state if state is not None else self.document.state
        self.set_mesh(result.mesh, result.stages, inserted, threshold=min_angle)
        self.stepper.start(geometry=geometry if geometry is not None
                           else self.document.state.geometry_to_mesh(),
                           min_angle=min_angle, max_area=max_area,
                           end_steps=result.steps, variant=variant)
        # The counts of obtuse triangles are the layers': said once the mesh is on screen.
        data = self.session.mesh_data
        self.after_shown(lambda: self._say_meshed(result, inserted, data))
        self._finished(True)

    def _say_meshed(self, result, inserted: dict, data) -> None:
        if data is not self.session.mesh_data:
            return
        summary = data.summary(angles=data.angles_known) if data is not None else {}
        final = self.session.stage_rows.get("final") or {}
        angle = final.get("min_angle")
        angle = summary.get("min_angle", float("nan")) if angle is None else angle
        forced = (final.get("constrained") or {}).get("min_angle")
        text = (f"Meshed: {summary.get('vertices', 0)} vertices, "
                f"{summary.get('triangles', 0)} triangles, "
                f"min angle {angle:.2f}\N{DEGREE SIGN}"
                + (f" ({forced:.2f}\N{DEGREE SIGN} at small input angles)" if forced else "")
                + f", {sum(inserted.values())} points inserted, "
                f"{summary.get('boundary_obtuse', 0)} boundary-obtuse, "
                f"{summary.get('interface_obtuse', 0)} interface-obtuse")
        repairs = self._mesh_repairs(result.mesh)
        if repairs:
            text += f"; {len(repairs)} repair{'s' if len(repairs) > 1 else ''} made (marked)"
        outside = sum(p.kind == "seed-outside" for p in self._problems())
        if outside:
            text += f"; {outside} region seed{'s' if outside > 1 else ''} outside the domain " \
                    "ignored (marked)"
        self._show_message(text + "; Back steps back from the end")

    def _mesh_repairs(self, mesh) -> list:
        """The repairs the mesher reports, but a region seed it ignored where the editor marks
        that seed outside the domain already: the same fact, which was counted as a repair
        and marked "repaired" over the seed's own mark."""
        marked = {(p.x, p.y) for p in self._problems() if p.kind == "seed-outside"}
        return [r for r in (getattr(mesh, "repairs", []) or [])
                if not (r.kind == "unused-seed" and (r.x, r.y) in marked)]

    def _mesh_failed(self, error) -> None:
        self._show_message(f"Meshing failed: {error}")
        partial = getattr(error, "mesh", None)
        if partial is not None:
            self.set_mesh(partial)
        location = getattr(error, "location", None)
        if location is not None:
            self.layers.set_problems([*self._problems(), *self._repairs(), checks.Problem(
                "meshing", str(getattr(error, "message", error)), float(location[0]),
                float(location[1]))])
        self._finished(False)

    def _mesh_cancelled(self) -> None:
        self._show_message("Meshing cancelled")
        self._finished(False)

    def clear_mesh(self) -> None:
        self.stepper.clear()
        self.set_mesh(None)

    def set_mesh(self, mesh, rows: dict | None = None, inserted: dict | None = None,
                 threshold: float | None = None) -> None:
        """Show a mesh (None clears), its layers, the histogram, and the statistics: ``rows``
        maps "delaunay", "lepp", "final" to meshcore.quality.stage_row dicts (None: the
        mesh's own row), ``inserted`` counts inserted points per case."""
        session = self.session
        session.mesh = mesh
        self.preparer.discard()  # a preparation of the mesh before is not wanted any more
        self._when_shown = []
        if mesh is None:
            session.mesh_state = None
            self._update_outdated_mark()
            session.clear()
            self.layers.set_mesh(None)
            self.layers.set_step(None)
            self.stats_panel.set_stages([])
            self.stats_panel.set_cases(None)
            self.stats_panel.set_angles(None, None)
            return
        if threshold is None:
            threshold = self._settings()[0]
        threshold = threshold if threshold > 0 else 30.0
        # A big one is copied in the worker threads too (a result: it does not change).
        session.mesh_data = (MeshData.deferred(mesh, threshold) if self._off_thread(mesh)
                             else MeshData(mesh, threshold))
        session.inserted = dict(inserted or {})
        self.stats_panel.set_cases(session.inserted if inserted is not None else None)
        self.layers.set_step(None)
        if self._show_new_mesh_data(threshold, rows):
            session.set_rows(rows, lambda: session.mesh_data.stage_row(threshold))
            self._show_rows()
            self.stats_panel.set_angles(session.mesh_data.min_angles,
                                        session.mesh_data.max_angles, threshold)
        self._update_outdated_mark()
        repairs = self._mesh_repairs(mesh)
        if repairs:
            self.layers.set_problems([*self._problems(), *self._repairs(), *(checks.Problem(
                r.kind, f"repaired: {r.message}", r.x, r.y) for r in repairs)])

    # -- a new mesh on screen (app.prepare) -------------------------------------------------
    def _show_new_mesh_data(self, min_angle: float, rows: dict | None = None) -> bool:
        """Put the session's mesh_data, a snapshot not derived from the one shown, on screen:
        here (True: the caller shows its statistics) when it is small, otherwise prepared
        off the GUI thread (False): the mesh before leaves the canvas at once (it is not the
        current one), this one appears when its layers are ready, and the statistics say
        "computing..." until its angles are in (given ``rows`` are shown at once)."""
        session = self.session
        data = session.mesh_data
        if not self._off_thread(session.mesh):
            self.layers.set_mesh(data, self.document.state)
            self._run_when_shown()
            return True
        self.layers.hide_mesh()
        session.set_rows(rows, session.computing_row)
        self._show_rows()
        self.stats_panel.set_angles(None, None, computing=True)
        display, statistics = self.layers.preparation_tasks(data, self.document.state,
                                                            min_angle)
        # The copies first (a deferred MeshData): the other tasks read them. (Started after
        # the canvas is emptied: the workers' numpy parts would hold the GIL from it.)
        self.preparer.start(data, {"build": data.build, **display}, statistics)
        return False

    def _off_thread(self, mesh) -> bool:
        return int(mesh.n_triangles) >= self.off_thread_triangles

    def after_shown(self, callback) -> None:
        """Call ``callback()`` once the current mesh is on screen (now when it is)."""
        if self.preparer.is_pending(self.session.mesh_data):
            self._when_shown.append(callback)
        else:
            callback()

    def _run_when_shown(self) -> None:
        callbacks, self._when_shown = self._when_shown, []
        for callback in callbacks:
            callback()

    def _prepared_display(self, prep, results: dict) -> None:
        if prep.data is not self.session.mesh_data:
            return
        self.layers.install_prepared(prep.data, self.document.state, results)
        self._run_when_shown()

    def _prepared_statistics(self, prep, results: dict) -> None:
        data = prep.target
        session = self.session
        if data is not session.mesh_data:
            return
        angles = results["angles"]
        row, counts = angles["row"], angles.get("counts")
        source = angles.get("source")
        if source is not None:
            # Computed of a copy of ``prep.source``; the steps and Backs since changed these
            # triangle slots, which are computed here (app.prepare).
            changed = prep.changed_since()
            # (Counted before the copy's arrays are taken over, and patched, by data.)
            old = _counts_of(source, changed) if counts is not None and len(changed) else None
            live = data.adopt_statistics(source, changed)
            if len(changed):
                row = data.stage_row(angles["min_angle"])
                if old is not None:
                    new = _counts_of(data, live)
                    # Counts add up.
                    counts = tuple(c - b + a for c, b, a in zip(counts, old, new, strict=True))
        session.angles_computed(row)
        if session.last_stepping_report is not None and self.stepper.session.refiner is not None:
            self._stepper_stats(session.last_stepping_report)
        else:
            self._show_rows(stepping=False)
        self.stats_panel.set_angles(data.min_angles, data.max_angles, data.angle_threshold,
                                    counts=counts)

    def _preparation_failed(self, prep, error) -> None:
        """A task failed in the worker: draw the mesh here instead (and say why)."""
        data = prep.target
        if data is not self.session.mesh_data:
            return
        self._show_message(f"Drawing the mesh in the background failed ({error}); drawn here")
        if "points" not in data.__dict__:
            data.__dict__.pop("_pending_build", None)
            data.__init__(self.session.mesh, data.angle_threshold)
        self.layers.set_mesh(data, self.document.state)
        self._prepared_statistics(prep, {"angles": {"row": data.stage_row(
            data.angle_threshold)}})
        self._run_when_shown()

    def _show_rows(self, stepping: bool = True) -> None:
        """The statistics table from the session's rows (``stepping`` False: under the
        stages' own titles, not a stepping column's)."""
        if not stepping:
            self.session.use_stage_titles()
        self.stats_panel.set_stages(self.session.stage_columns())

    # -- stepping -----------------------------------------------------------------------------
    def start_stepping(self) -> bool:
        """Triangulate the geometry (constrained Delaunay) and get ready to step through its
        refinement with the settings shown; False (with a message) when that cannot be."""
        if self.busy:
            self._show_message("A run is in progress: wait for it or cancel it (Esc)")
            return False
        state = self.document.state
        if state.n_vertices < 3:
            self._show_message("Nothing to step: draw the outer boundary first (B)")
            return False
        settings = self._checked_settings()
        if settings is None:
            return False
        try:
            from meshcore.cdt import build_cdt

            cdt = build_cdt(state.geometry_to_mesh())
        except Exception as error:  # noqa: BLE001 - reported, never a crash
            self._mesh_failed(error)
            return False
        min_angle, max_area, variant = settings
        self.session.mesh_state = state
        # Shows the triangulation and the plan.
        self.stepper.start(cdt, min_angle, max_area, variant=variant)
        return True

    def _stepper_mesh(self, mesh) -> None:
        session = self.session
        stepping = self.stepper.session
        threshold = stepping.min_angle
        # The refiner's own mesh: it changes only in this thread, and this runs after every
        # change; before a run hands the refiner to the worker thread it is copied
        # (_stepper_busy), so that what is shown stays whole meanwhile.
        session.mesh = mesh
        change = stepping.last_change
        previous = session.mesh_data

        def derive():
            # Only the triangles the step changed are recomputed and redrawn (issue 15), in
            # place: a picture of a new view being drawn from them in a worker is waited for
            # first.
            self.layers.settle()
            return MeshData.after_change(previous, mesh, change,
                                         threshold if threshold > 0 else 30.0)

        if self.preparer.is_pending(previous) and change is not None and previous is not None \
                and previous.key is not None and change.from_key == previous.key:
            # A step from the snapshot being prepared, which after_change patches in place:
            # its picture is shown first; its statistics go on, for the new snapshot.
            session.mesh_data = self.preparer.derive(previous, derive)
        else:
            if self.preparer.is_pending():
                self.preparer.discard()
                self._when_shown = []
            session.mesh_data = derive()
        self._last_peek = None  # this mesh's plan follows (peeked)
        data = session.mesh_data
        derived = data.changed_from is not None
        if derived or self._show_new_mesh_data(data.angle_threshold):
            if derived:
                self.layers.set_mesh(data, self.document.state)
            if self.preparer.is_pending(data) and not data.angles_known:
                self.stats_panel.set_angles(None, None, computing=True)
            else:
                self.stats_panel.set_angles(data.min_angles, data.max_angles,
                                            data.angle_threshold)
        self._update_outdated_mark()

    def _stepper_peek(self, event) -> None:
        self._last_peek = event
        self._show_peek(None if self.is_outdated() else event)

    def _show_peek(self, event) -> None:
        data = self.session.mesh_data
        if data is None or event is None:
            self.layers.set_step(None)
            return
        self.layers.set_step(event, data.points, data.triangles)

    def _stepper_stats(self, report) -> None:
        """The table during stepping (MeshSession.stepping_report), the current mesh's row
        from the arrays just drawn, patched per step (equal to stage_row(mesh)); while a new
        mesh's angles are computed off the GUI thread, "computing..." (this runs again when
        they are in)."""
        stepping = self.stepper.session
        data = self.session.mesh_data
        if data is None:
            current = None
        elif self.preparer.is_pending(data) and not data.angles_known:
            current = self.session.computing_row()
        else:
            current = data.stage_row(stepping.min_angle)
        self.session.stepping_report(report, stepping.cdt, stepping.min_angle, current)
        self._show_rows()
        self.stats_panel.set_cases(self.session.inserted)

    def _stepper_busy(self, busy: bool) -> None:
        refiner = self.stepper.session.refiner
        if busy and refiner is not None and self.session.mesh is refiner.mesh:
            self.session.mesh = self.session.mesh.copy()
        self._set_busy(busy or self.job is not None, determinate=False)

    def _stepper_progress(self, n_inserted: int, n_vertices: int) -> None:
        if not self.stepper.busy or self.is_outdated():
            return  # a run that was stopped or dropped: its late reports say nothing true
        self._show_message(f"Refining: {n_inserted} points inserted, {n_vertices} vertices")

    def _stepper_run_finished(self) -> None:
        if self.is_outdated():
            r = self.stepper.session.refiner
            at = f" at step {r.n_inserted}" if r is not None else ""
            self._show_message(f"Run stopped{at}, the geometry changed: {OUTDATED_STATUS}")
