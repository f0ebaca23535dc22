"""The mesh on screen and its statistics, with no Qt: which mesh, the geometry it was made
from (an edit leaves it out of date rather than dropping it, see app/outdated.py), its drawing
arrays (app.model.mesh_data.MeshData), the statistics table's stage rows and the points inserted
per case, kept as the meshing and stepping controllers report them."""

from __future__ import annotations

from meshcore.quality import STAGE_TITLES

from .geometry import GeometryState

# The statistics table's columns, in order (their titles are the core's, STAGE_TITLES).
STAGES = ("delaunay", "lepp", "final")


class MeshSession:
    """``mesh``: the meshcore.mesh.Mesh shown (None: none); ``mesh_data`` its MeshData;
    ``mesh_state``: the GeometryState it (and the stepping session) was made from;
    ``stage_rows``: "delaunay", "lepp", "final" to meshcore.quality.stage_row dicts (None:
    not reached yet, or a row of a mesh whose angles are being computed, see
    :meth:`computing_row`); ``inserted``: points inserted per case (the core's labels)."""

    def __init__(self):
        self.mesh = None
        self.mesh_data = None
        self.mesh_state: GeometryState | None = None
        self.stage_rows: dict = {}
        self.inserted: dict = {}
        self.titles = {key: STAGE_TITLES[key] for key in STAGES}
        # The triangulation's row, computed once per triangulation and threshold:
        # (cdt, min_angle, row).
        self._cdt_row = None
        # The stepping session's last report: its rows are made again once the angles of a
        # mesh prepared off the GUI thread are in.
        self.last_stepping_report = None

    def clear(self) -> None:
        self.mesh = self.mesh_data = self.mesh_state = None
        self.stage_rows, self.inserted = {}, {}
        self.titles = {key: STAGE_TITLES[key] for key in STAGES}

    def is_outdated(self, state: GeometryState, has_stepping_session: bool) -> bool:
        """Whether a mesh or a stepping session is there, made from another geometry than
        ``state`` (the one being edited)."""
        return (self.mesh is not None or has_stepping_session) and self.mesh_state is not state

    def computing_row(self) -> dict:
        """A statistics column of the mesh shown whose angles are being computed."""
        return {"vertices": int(self.mesh.n_vertices), "triangles": int(self.mesh.n_triangles),
                "computing": True}

    def set_rows(self, rows: dict | None, own_row) -> None:
        """The rows of a mesh just made: ``rows`` as meshing reported them, or the mesh's
        own row as the final one (``own_row()``)."""
        self.stage_rows = dict(rows) if rows else {"final": own_row()}
        self.use_stage_titles()

    def use_stage_titles(self) -> None:
        """The columns titled by their stage, not by a step being taken in one."""
        self.titles = {key: STAGE_TITLES[key] for key in STAGES}

    def angles_computed(self, final_row: dict) -> None:
        """The angles of a mesh prepared off the GUI thread are in: its final row."""
        final = self.stage_rows.get("final")
        if isinstance(final, dict) and final.get("computing"):
            self.stage_rows["final"] = final_row

    def stage_columns(self) -> list[tuple[str, dict | None]]:
        """The statistics table's columns: (title, row) per stage reached."""
        return [(self.titles.get(key, key), self.stage_rows.get(key)) for key in STAGES
                if key in self.stage_rows]

    def stepping_report(self, report: dict, cdt, min_angle: float, current_row) -> None:
        """The rows during stepping (``report``: the stepper's statsChanged): the
        triangulation's row, the current mesh's (``current_row``), and the final row once
        the refinement is done; a column being stepped is titled with its step."""
        from meshcore.quality import stage_row

        if cdt is not None and (self._cdt_row is None or self._cdt_row[0] is not cdt
                                or self._cdt_row[1] != min_angle):
            self._cdt_row = (cdt, min_angle, stage_row(cdt, min_angle))
        self.last_stepping_report = report
        n, done, lepp_row = (report.get("n_inserted", 0), report.get("done"),
                             report.get("lepp_row"))
        cdt_row = self._cdt_row[2] if self._cdt_row else None
        self.titles = {key: STAGE_TITLES[key] for key in STAGES}
        if lepp_row is None:
            # In the Lepp stage (or a refinement without the postprocess).
            self.stage_rows = {"delaunay": cdt_row, "lepp": current_row,
                               "final": current_row if done else None}
            if not done:
                self.titles["lepp"] = f"Lepp, step {n}"
        else:
            self.stage_rows = {"delaunay": cdt_row, "lepp": lepp_row, "final": current_row}
            if not done:
                self.titles["final"] = f"Obtuse, step {n}"
        self.inserted = dict(report.get("inserted") or {})

    def export_statistics(self) -> dict | None:
        """What a mesh file written from here records of its statistics (None: nothing)."""
        if not self.stage_rows:
            return None
        return {"stages": {key: row for key, row in self.stage_rows.items() if row},
                "inserted": self.inserted}
