"""Editing: turns what the tools report into edits of the document (the CGAL Qt demo's flow:
a tool emits what the user drew -> a slot here builds the next geometry state ->
``document.push`` records it in the undo history -> ``document.changed`` redraws the geometry
layers, the problem marks and the vertex table), keeps the selection, and marks problems and
repairs of the geometry."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from PySide6 import QtCore

from meshcore import checks
from meshcore.voronoi import HOLE_BOUNDARY, INTERFACE, OUTER_BOUNDARY

from ..model import geom_ops
from ..model import geometry as edits
from ..model.geometry import HEALED_PROBLEMS, REPAIR_PROBLEM_KIND
from ..tools import InsertVertexTool, PolylineTool, RegionTool, SelectTool

POLYLINE_EDITS = {OUTER_BOUNDARY: "Draw outer boundary", HOLE_BOUNDARY: "Draw hole",
                  INTERFACE: "Draw interface"}


class EditingController(QtCore.QObject):
    """``show_message(text)``; ``geometry_edited()`` after every change of the geometry (the
    meshing controller marks the mesh out of date); ``show_vertex(i)`` shows vertex i in the
    vertex table; ``name_segments(extra)`` names the selected segments and ``extra``
    (app.contacts)."""

    def __init__(self, document, layers, dialogs, vertex_table, *,
                 show_message: Callable[[str], None], geometry_edited: Callable[[], None],
                 show_vertex: Callable[[int], None], name_segments: Callable[[int], None],
                 parent=None):
        super().__init__(parent)
        self.document = document
        self.layers = layers
        self.dialogs = dialogs
        self.vertex_table = vertex_table
        self._show_message = show_message
        self._geometry_edited = geometry_edited
        self._show_vertex = show_vertex
        self._name_segments = name_segments
        self.selection: set[tuple[str, int]] = set()
        self.problems: list = []
        self.repairs: list = []      # what meshing will heal in the outlines, marked
        self._drag_base = None
        self.tools = {
            "select": SelectTool(lambda: self.selection, self),
            "outer": PolylineTool(OUTER_BOUNDARY, self),
            "hole": PolylineTool(HOLE_BOUNDARY, self),
            "interface": PolylineTool(INTERFACE, self),
            "region": RegionTool(self),
            "insert": InsertVertexTool(self),
        }
        for tool in self.tools.values():
            tool.message.connect(show_message)
        self.tools["select"].selected.connect(self.select_items)
        self.tools["select"].moved.connect(self.move_items)
        self.tools["select"].activated.connect(self._item_activated)
        for key in ("outer", "hole", "interface"):
            self.tools[key].finished.connect(self.add_polyline)
        self.tools["region"].placed.connect(self.place_region)
        self.tools["insert"].insert.connect(self.insert_vertex)
        vertex_table.vertex_model.edited.connect(self.set_vertex)

    def drop_drawings(self) -> None:
        """A new or opened geometry: half-drawn outlines of the old one go."""
        for tool in self.tools.values():
            tool.cancel()

    # -- edits ------------------------------------------------------------------------------
    def add_polyline(self, kind: int, points, closed: bool) -> None:
        repairs_before = len(self.repairs)
        self.document.push(POLYLINE_EDITS[kind], edits.add_polyline(self.document.state,
                                                                     points, kind, closed))
        if not self.problems and len(self.repairs) <= repairs_before:
            # Else the problem or repair said is the news; without this the tool's last hint
            # ("Not closed: ...") stayed in the status bar under a closed outline.
            what = {OUTER_BOUNDARY: "Outer boundary", HOLE_BOUNDARY: "Hole",
                    INTERFACE: "Interface"}[kind]
            shape = "closed, " if closed and kind == INTERFACE else ""
            self._show_message(f"{what} drawn ({shape}{len(points)} points): Mesh (Ctrl+M) "
                               "meshes the geometry, Step (F10) steps through its refinement")

    def place_region(self, x: float, y: float) -> None:
        state = self.document.state
        if not self._seeds_inside(np.array([[x, y]]))[0]:
            self._show_message("That point is outside the domain: a region seed there is "
                               "ignored when meshing (it is kept, to be dragged inside)")
        region_id = edits.next_region_id(state)
        answer = self.dialogs.region_properties(region_id, f"material {region_id}", "", 0.0)
        if answer is None:
            return
        region_id, name, color, max_area = answer
        self.document.push("Place region", edits.add_region(state, x, y, region_id, name,
                                                            color, max_area))
        if not self._seeds_inside(np.array([[x, y]]))[0]:
            # Kept, with the id chosen: dragged inside (Select tool), it seeds that material.
            self._show_message(f"This region seed (material {region_id}) is outside the "
                               "domain: meshing ignores it. Drag it inside with the Select "
                               "tool (S), or Undo")

    def _seeds_inside(self, points) -> np.ndarray:
        state = self.document.state
        return geom_ops.points_in_domain(points, state.vertices, state.segments,
                                         state.segment_kinds != INTERFACE)

    def _outside_seed_problems(self) -> list:
        """A problem mark at each region seed outside the domain."""
        state = self.document.state
        if not len(state.region_points):
            return []
        inside = self._seeds_inside(state.region_points)
        return [checks.Problem(
            "seed-outside", f"region seed {i} (material {int(state.region_ids[i])}) is "
            "outside the domain: meshing ignores it; drag it inside",
            float(state.region_points[i, 0]), float(state.region_points[i, 1]))
            for i in np.flatnonzero(~inside)]

    def edit_selected_region(self) -> None:
        regions = [i for kind, i in self.selection if kind == "region"]
        if regions:
            self._edit_region(regions[0])
        else:
            self._show_message("Select a region seed first")

    def _edit_region(self, i: int) -> None:
        state = self.document.state
        answer = self.dialogs.region_properties(
            int(state.region_ids[i]), state.region_names[i], state.region_colors[i],
            float(state.region_max_areas[i]))
        if answer is not None:
            self.document.push("Edit region", edits.edit_region(state, i, *answer))

    def _item_activated(self, item) -> None:
        kind, i = item
        if kind == "region":
            self._edit_region(i)
        elif kind == "segment":
            self._name_segments(i)
        elif kind == "vertex":
            self._show_vertex(i)

    def insert_vertex(self, segment: int, x: float, y: float) -> None:
        self.document.push("Insert vertex",
                           edits.insert_vertex(self.document.state, segment, x, y))

    def set_vertex(self, v: int, x: float, y: float) -> None:
        self.document.push("Edit vertex", edits.set_vertex(self.document.state, v, x, y))

    def select_items(self, items, additive: bool) -> None:
        items = {tuple(i) for i in items}
        if additive:
            self.selection ^= items
        else:
            self.selection = items
        self.layers.set_selection(self.document.state, self.selection)
        if len(self.selection) == 1:
            kind, i = next(iter(self.selection))
            self._show_message(self._describe_item(kind, i))

    def _describe_item(self, kind: str, i: int) -> str:
        state = self.document.state
        if kind == "vertex":
            x, y = state.vertices[i]
            return f"vertex {i} at ({x:.6g}, {y:.6g})"
        if kind == "segment":
            a, b = state.segments[i]
            return (f"segment {i} ({edits.KIND_NAMES[int(state.segment_kinds[i])]}, marker "
                    f"{int(state.segment_markers[i])}) from vertex {a} to {b}")
        if kind == "hole":
            return f"hole seed {i}"
        name = state.region_names[i]
        return f"region seed {i}: material {int(state.region_ids[i])} {name}"

    def move_items(self, items, dx: float, dy: float, drag_id: int, finished: bool) -> None:
        if self._drag_base is None or self._drag_base[0] != drag_id:
            self._drag_base = (drag_id, self.document.state)
        base = self._drag_base[1]
        moved = edits.move_items(base, items, dx, dy, base)
        self.document.push("Move", moved, merge_key=("move", drag_id))
        if finished:
            self._drag_base = None

    def delete_selection(self) -> None:
        if not self.selection:
            self._show_message("Nothing selected")
            return
        groups = {"vertex": [], "segment": [], "hole": [], "region": []}
        for kind, i in self.selection:
            groups[kind].append(i)
        state = edits.delete_items(self.document.state, groups["vertex"], groups["segment"],
                                   groups["hole"], groups["region"])
        self.selection = set()
        self.document.push("Delete", state)

    # -- the geometry changed -------------------------------------------------------------
    def document_changed(self) -> None:
        state = self.document.state
        self.selection = {(k, i) for k, i in self.selection if i < {
            "vertex": state.n_vertices, "segment": state.n_segments, "hole": len(state.holes),
            "region": len(state.region_points)}[k]}
        self.layers.set_geometry(state, self.selection)
        # What the arrangement heals (meshcore.arrangement.heal_graph: crossings, vertices on
        # segments, duplicates) is a repair, marked on the canvas; the rest are problems.
        found = checks.find_problems(state.vertices, state.segments,
                                     open_segment_mask=state.segment_kinds == INTERFACE)
        # Only outlines with something to heal are healed here (a big drawing opened clean
        # costs nothing per edit).
        repairs = state.outline_repairs() if any(
            p.kind in HEALED_PROBLEMS for p in found) else []
        self.problems = [p for p in found if p.kind not in HEALED_PROBLEMS]
        self.problems += self._outside_seed_problems()
        before = len(self.repairs)
        self.repairs = [checks.Problem(REPAIR_PROBLEM_KIND.get(r.kind, r.kind),
                                       f"repaired: {r.message}", r.x, r.y) for r in repairs]
        self.layers.set_problems([*self.problems, *self.repairs])
        self.vertex_table.vertex_model.set_state(state)
        self._geometry_edited()
        if self.problems:
            first = self.problems[0]
            more = f" (and {len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
            self._show_message(f"Problem: {first.message}{more}")
        elif len(self.repairs) > before:
            # Said once, when the edit makes it; the mark on the canvas stays.
            self._show_message(f"Meshing will heal this: {self.repairs[-1].message[10:]}")

    def mark_read_repairs(self, healed: list) -> None:
        """Repairs made in reading a file (RepairWarning messages): each marked where it was
        made."""
        self.repairs += [checks.Problem(REPAIR_PROBLEM_KIND.get(r.kind, r.kind),
                                        f"repaired: {r.message}", *r.location)
                         for r in healed if r.location is not None]
        self.layers.set_problems([*self.problems, *self.repairs])
