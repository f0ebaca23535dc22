"""The Python API: one call from geometry to mesh. The command line and the app use it too."""

from __future__ import annotations

import numpy as np

from .errors import InputError
from .geometry import Geometry


def triangulate(geometry: Geometry, *, min_angle: float = 0.0, max_area: float | None = None,
                max_points: int | None = None, progress=None):
    """Mesh ``geometry``; returns a :class:`meshcore.mesh.Mesh`.

    ``min_angle`` 0 gives the plain constrained Delaunay triangulation. ``progress`` is an
    optional ``callable(fraction, message)``.
    """
    from .cdt import build_cdt

    if not np.isfinite(min_angle) or min_angle < 0:
        raise InputError(f"the minimum angle must be a number of degrees >= 0, not {min_angle}")
    if max_area is not None and not (np.isfinite(max_area) and max_area > 0):
        raise InputError(f"the maximum area must be a positive number, not {max_area}")
    if min_angle > 0 or max_area is not None:
        raise InputError("minimum angles above 0 need the Lepp refinement, not built yet")
    return build_cdt(geometry, progress=progress)


def delaunay(points) -> object:
    """The Delaunay triangulation of a point set (its convex hull edges are the boundary)."""
    return triangulate(Geometry(vertices=points))
