"""Repairs the geometry readers make: each issued as a RepairWarning naming file and line."""

from __future__ import annotations

import warnings

from ..errors import RepairWarning
from ..geometry import Geometry


def drop_zero_length_segments(geometry: Geometry, path: str) -> None:
    """Drop the segments of ``geometry`` whose two ends are one point, each with a
    :class:`~meshcore.errors.RepairWarning` naming its line in ``path``."""
    for index, line, point in geometry.drop_zero_length_segments():
        warnings.warn(RepairWarning(
            f"segment {index} has zero length (both ends at ({point[0]:.6g}, {point[1]:.6g})): "
            "dropped", path, line, "zero-length-segment", point), stacklevel=3)
