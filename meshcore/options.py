"""The meshing options: their defaults and their checks, in one place.

The API (:func:`meshcore.api.mesh_geometry`), the refinement driver
(:class:`meshcore.refine.Refiner`), the command line and the app all take their defaults from
here and check what they are given here, so that a bad value fails the same way, with the same
message, wherever it comes from. This module imports nothing else of meshcore: everything may
import it.
"""

from __future__ import annotations

import math

from .errors import InputError

# The smallest angle wanted, in degrees: the paper's threshold, and the largest for which
# Lepp-Delaunay refinement is known to end.
DEFAULT_MIN_ANGLE = 30.0
GUARANTEED_MIN_ANGLE = 30.0
# Above this no triangulation can be asked for at all (an equilateral triangle has 60).
MIN_ANGLE_LIMIT = 60.0

# The point inserted for an interior terminal pair (see meshcore.refine.Refiner).
LEPP_POINTS = ("centroid", "midpoint")
DEFAULT_LEPP_POINT = "centroid"

# Which algorithm: ours ("improved": Lepp-centroid, Figure 9's rule tested by encroachment,
# shells at small input angles, a postprocess that hands new small angles back to the Lepp
# stage), or the paper's as written ("paper": terminal-edge midpoints, no shells, section 5's
# constructions with their points at midpoints, no Lepp re-entry), with the termination
# safeguards its rules need; see meshcore.refinement.state.Param.PAPER.
VARIANTS = ("improved", "paper")
DEFAULT_VARIANT = "improved"

# The vertex cap when none is given (--max-points).
DEFAULT_MAX_POINTS = 20_000_000

# The snapping tolerance, relative to the diagonal of the input's bounding box: what the
# mesher takes for the same place (vertices closer merge, a vertex closer to a segment splits
# it, a crossing closer to a vertex is that vertex; see meshcore.geometry.snap_distance).
# Every path (files, drawings, the app, the API) defaults to it; 0 takes the input exactly as
# given.
SNAP_DEFAULT = 1e-10


def check_options(min_angle, max_area) -> None:
    """Raise InputError unless the refinement options make sense (the API, the command line
    and the app all come through here)."""
    if not (isinstance(min_angle, (int, float)) and math.isfinite(min_angle)
            and 0 <= min_angle < MIN_ANGLE_LIMIT):
        raise InputError(f"the minimum angle must be a number of degrees from 0 to below 60, "
                         f"not {min_angle}")
    if max_area is not None and not (math.isfinite(max_area) and max_area > 0):
        raise InputError(f"the maximum area must be a positive number, not {max_area}")


def check_lepp_point(lepp_point) -> None:
    """Raise InputError unless ``lepp_point`` is one of LEPP_POINTS."""
    if lepp_point not in LEPP_POINTS:
        raise InputError(f"the Lepp point must be one of {', '.join(LEPP_POINTS)}, "
                         f"not {lepp_point!r}")


def point_cap(max_points: int | None) -> int:
    """The vertex cap a run works under: ``max_points``, or DEFAULT_MAX_POINTS for None."""
    return DEFAULT_MAX_POINTS if max_points is None else int(max_points)


def check_variant(variant) -> None:
    """Raise InputError unless ``variant`` is one of VARIANTS."""
    if variant not in VARIANTS:
        raise InputError(f"the variant must be one of {', '.join(VARIANTS)}, not {variant!r}")


def variant_lepp_point(variant, lepp_point) -> str:
    """The Lepp point a run of ``variant`` uses: ``lepp_point``, or for None the variant's own
    (the centroid in ours, the terminal-edge midpoint in the paper's). Raises InputError for
    a bad value, or for the centroid with the paper's variant (the paper inserts
    midpoints)."""
    check_variant(variant)
    if lepp_point is None:
        return "midpoint" if variant == "paper" else DEFAULT_LEPP_POINT
    check_lepp_point(lepp_point)
    if variant == "paper" and lepp_point != "midpoint":
        raise InputError(f"the paper's variant inserts terminal-edge midpoints, not the "
                         f"{lepp_point} (that goes with the improved variant)")
    return lepp_point
