"""Contacts, with no Qt: a marker and a name for boundary or interface segments (the edit,
its check, and the dialog's proposal). app.contacts asks the user; see there."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from meshcore.errors import GroupNameError
from meshcore.io.names import check_name, default_marker_name, default_region_name

from .geometry import GeometryState


def name_contact(state: GeometryState, segments, marker: int, name: str) -> GeometryState:
    """The state with ``segments`` given ``marker``, and ``marker`` named ``name`` (no name:
    the marker's name is removed, and writers call it ``boundary_<marker>``)."""
    markers = state.segment_markers.copy()
    markers[np.asarray(sorted(set(segments)), np.int64)] = marker
    names = {m: n for m, n in state.marker_names if m != marker}
    if name:
        names[marker] = name
    return replace(state, segment_markers=markers, marker_names=tuple(sorted(names.items())))


def name_problem(state: GeometryState, segments, marker: int, name: str) -> str | None:
    """Why ``name`` cannot name ``marker`` (given to ``segments``), or None."""
    if marker == 0:
        return "the marker must not be 0 (0 means: no marker)"
    if not name:
        return None
    try:
        check_name(name, f"marker {marker}")
    except GroupNameError as error:
        return error.message
    after = name_contact(state, segments, marker, name)
    used = set(after.segment_markers.tolist())
    taken = {}
    for region_id, region_name in zip(state.region_ids.tolist(), state.region_names):
        taken.setdefault(region_name or default_region_name(region_id), f"region {region_id}")
    for other, other_name in after.marker_names:
        if other != marker and other in used:
            taken.setdefault(other_name, f"marker {other}")
    for other in used - {marker} - {m for m, _ in after.marker_names}:
        taken.setdefault(default_marker_name(other), f"marker {other}")
    if name in taken:
        return f"{taken[name]} is already named {name!r}"
    return None


def proposal(state: GeometryState, segments) -> tuple[int, str]:
    """The marker and name the dialog proposes for ``segments``: theirs when they share a
    named marker, otherwise a marker no segment has yet (so that naming it names these
    segments only)."""
    names = dict(state.marker_names)
    chosen = set(state.segment_markers[list(segments)].tolist())
    if len(chosen) == 1:
        (marker,) = chosen
        if marker in names:
            return int(marker), names[marker]
    used = set(state.segment_markers.tolist()) | set(names)
    return max(used, default=0) + 1, ""
