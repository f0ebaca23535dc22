"""The names of a mesh's physical groups: every region and every segment marker has one.

Solvers find the parts of a mesh by name: DEVSIM's ``add_gmsh_region``, ``add_gmsh_contact``
and ``add_gmsh_interface`` take a Gmsh physical name, FiPy offers ``physicalCells`` and
``physicalFaces`` by name. So every file names every group, the same way:

- a region (material id ``r``) by its name, ``region_<r>`` when it has none;
- a segment group (marker ``m``: a contact, an interface, a part of the boundary) by its
  name, ``boundary_<m>`` when it has none.

The names come from the geometry when the writer is given one (its ``region_names`` per seed
and its ``marker_names``), otherwise from the mesh (:attr:`Mesh.region_names
<meshcore.mesh.Mesh.region_names>`, set from the geometry it was meshed from or from the file
it was read from).

A name is checked before anything is written: it must be unique across all groups of both
dimensions (Gmsh keys a physical name by itself, and DEVSIM refuses one name for two groups),
not empty or blank, free of quotes (``"`` ends a name in Gmsh's files) and of line breaks and
other control characters (they end a line in every text format), and without spaces at
either end (which readers strip). A bad name raises :class:`~meshcore.errors.GroupNameError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GroupNameError


@dataclass(frozen=True)
class PhysicalGroups:
    """The groups of a mesh, each ``(id, name)`` sorted by id: ``regions`` (dimension 2, by
    material id) and ``markers`` (dimension 1, by segment marker)."""

    regions: tuple[tuple[int, str], ...]
    markers: tuple[tuple[int, str], ...]

    def region_names(self) -> dict[int, str]:
        return dict(self.regions)

    def marker_names(self) -> dict[int, str]:
        return dict(self.markers)

    def field_data(self) -> dict[str, tuple[int, int]]:
        """``{name: (id, dimension)}``: meshio's ``field_data`` layout, which the .vtu uses."""
        return {name: (rid, 2) for rid, name in self.regions} | {
            name: (marker, 1) for marker, name in self.markers}


def default_region_name(region_id: int) -> str:
    return f"region_{region_id}"


def default_marker_name(marker: int) -> str:
    return f"boundary_{marker}"


def check_name(name: str, what: str, path=None) -> None:
    """Raise :class:`GroupNameError` if no mesh file could carry ``name`` (see the module)."""
    if not isinstance(name, str):
        raise GroupNameError(f"the name of {what} must be text, found {type(name).__name__}",
                             path)
    if not name.strip():
        raise GroupNameError(f"the name of {what} is empty", path)
    if '"' in name:
        raise GroupNameError(f"the name of {what}, {name!r}, holds a quote (\"), which ends a "
                             "name in Gmsh's files", path)
    bad = [c for c in name if ord(c) < 32 or ord(c) == 127]
    if bad:
        kind = "a line break" if bad[0] in "\n\r" else f"the control character {bad[0]!r}"
        raise GroupNameError(f"the name of {what}, {name!r}, holds {kind}", path)
    if name != name.strip():
        raise GroupNameError(f"the name of {what}, {name!r}, starts or ends with a space", path)


def _distinct(values) -> list[int]:
    """The distinct integers of ``values``, sorted: by counting where their range is small
    (material ids, markers), three times faster than sorting 1e6 of them."""
    values = np.asarray(values).reshape(-1)
    if not len(values):
        return []
    low, high = int(values.min()), int(values.max())
    if high - low < 4 * len(values) + 1024:
        return (np.flatnonzero(np.bincount(values - low)) + low).tolist()
    return np.unique(values).tolist()


def check_geometry_names(geometry, path=None) -> None:
    """Raise :class:`GroupNameError` where the groups of ``geometry`` (its seeds' material
    ids, its segment markers) would have bad names, before it is meshed. ``path``: the output
    to be written, named in the error."""

    class _Groups:  # what physical_groups reads of a mesh
        regions = geometry.region_ids
        segment_markers = np.where(geometry.segment_markers == 0, 1, geometry.segment_markers)

    physical_groups(_Groups, geometry, path)


def physical_groups(mesh, geometry=None, path=None) -> PhysicalGroups:
    """Every region and segment marker of ``mesh`` with its name, checked.

    ``geometry``, when given, names the groups (its seeds' ``region_names``, its
    ``marker_names``); otherwise the mesh's own names do. ``path`` (the file about to be
    written) is named in the error. Raises :class:`GroupNameError` on a bad name, two
    names for one material id, or one name for two groups.
    """
    if geometry is not None:
        given_regions: dict[int, str] = {}
        for region_id, name in zip(geometry.region_ids.tolist(), geometry.region_names):
            if name == "":
                continue
            check_name(name, f"region {region_id}", path)
            previous = given_regions.setdefault(int(region_id), name)
            if previous != name:
                raise GroupNameError(f"region {region_id} is named both {previous!r} and "
                                     f"{name!r}: its seeds must give it one name", path)
        given_markers = dict(geometry.marker_names)
    else:
        given_regions = dict(mesh.region_names)
        given_markers = dict(mesh.marker_names)
    region_ids = _distinct(mesh.regions)
    markers = _distinct(mesh.segment_markers)
    regions = tuple((r, given_regions.get(r) or default_region_name(r)) for r in region_ids)
    segment_groups = tuple((m, given_markers.get(m) or default_marker_name(m))
                           for m in markers)
    owner: dict[str, str] = {}
    for kind, groups in (("region", regions), ("segment marker", segment_groups)):
        for group_id, name in groups:
            what = f"{kind} {group_id}"
            check_name(name, what, path)
            if name in owner:
                raise GroupNameError(f"{owner[name]} and {what} are both named {name!r}: every "
                                     "region and segment group needs a name of its own", path)
            owner[name] = what
    return PhysicalGroups(regions, segment_groups)
