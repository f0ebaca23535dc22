"""The Python API: geometry in, mesh out. The command line and the app call the same code.

::

    from meshcore import Geometry, mesh_geometry
    result = mesh_geometry(geometry, min_angle=30, max_area=0.01)
    result.mesh, result.stages["lepp"], result.inserted, result.seconds
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .geometry import Geometry
from .options import (
    DEFAULT_MIN_ANGLE,
    DEFAULT_VARIANT,
    SNAP_DEFAULT,
    check_options,
    variant_lepp_point,
)


@dataclass
class MeshResult:
    """A mesh and how it was made.

    ``stages`` maps "delaunay", "lepp" and "final" to the paper's table rows
    (:func:`meshcore.quality.stage_row`); ``inserted`` counts inserted points per case;
    ``seconds`` times each stage; ``repairs`` lists the fixes made to the input.
    """

    mesh: object
    stages: dict = field(default_factory=dict)
    inserted: dict = field(default_factory=dict)
    # The paper's expected postprocess insertions for the Lepp-stage mesh (Table 5), see
    # meshcore.quality.postprocess_bounds; empty without statistics or without postprocess.
    expected: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)
    stopped_early: bool = False
    # Inserted vertices the coarsening removed (meshcore.refinement.coarsen; ours only).
    removed: int = 0
    # The refinement's steps: one per insertion, and the coarsening's one (Refiner.n_inserted).
    steps: int = 0

    @property
    def repairs(self):
        return self.mesh.repairs


def mesh_geometry(geometry: Geometry, *, min_angle: float = DEFAULT_MIN_ANGLE,
                  max_area: float | None = None, max_points: int | None = None,
                  stats: bool = True, progress=None, stop_after: int | None = None,
                  trace=None, lepp_point: str | None = None,
                  nonobtuse: bool = True, expected: bool | None = None,
                  snap: float = SNAP_DEFAULT, variant: str = DEFAULT_VARIANT,
                  coarsen: bool = True) -> MeshResult:
    """Constrained Delaunay triangulation, then Lepp-Delaunay refinement, then (unless
    ``nonobtuse`` is False) the postprocess that removes every obtuse angle opposite a boundary
    or interface edge, keeping the angle threshold as it goes (in our variant).

    ``min_angle`` 0 and no area limit (neither ``max_area`` nor a region seed's) stop after the
    triangulation. ``progress(fraction, message)`` is called now and then. ``stop_after`` ends
    the refinement after that many insertions (``stopped_early`` tells whether work was left);
    ``trace(record)`` is called with the event record of each insertion (see
    :meth:`meshcore.refine.Refiner.step`), which runs the same loop one step at a time.
    ``variant`` is "improved" (ours, the default) or "paper" (the paper as written), and
    ``lepp_point`` "centroid" (ours) or "midpoint" (the paper's; None: the variant's), see
    :class:`meshcore.refine.Refiner`. ``expected`` (default: as ``stats``) also computes the
    paper's expected postprocess insertions for the Lepp-stage mesh (``result.expected``), which
    costs less than a statistics row (0.010 s against 0.034 at 3.7e5 triangles). ``snap`` is
    the snapping tolerance relative to the bounding box diagonal (0: the input exactly as
    given; see :func:`meshcore.cdt.build_cdt`); refinement never makes an edge shorter than
    it, and reports the targets it left alone for that in ``result.repairs``. ``coarsen``
    (ours): the last step removes the inserted vertices the mesh does not need
    (``result.removed``; see :class:`meshcore.refine.Refiner`); ``result.stages["lepp"]`` is
    the mesh before it. Raises
    :class:`~meshcore.errors.InputError` for bad input, and
    :class:`~meshcore.errors.PointLimitError` (carrying the mesh so far) at the point cap.
    """
    from .cdt import build_cdt
    from .quality import stage_row, stage_row_values

    check_options(min_angle, max_area)
    lepp_point = variant_lepp_point(variant, lepp_point)
    say = progress or (lambda fraction, message: None)
    result = MeshResult(mesh=None)
    started = time.perf_counter()
    mesh = build_cdt(geometry, progress=lambda f, m: say(0.2 * f, m), snap=snap)
    result.seconds["delaunay"] = time.perf_counter() - started
    result.mesh = mesh
    if stats:
        result.stages["delaunay"] = stage_row(mesh, min_angle)
    if min_angle == 0 and max_area is None and not np.isfinite(mesh.component_max_area).any():
        if stats:
            result.stages["lepp"] = result.stages["final"] = result.stages["delaunay"]
        return result

    from .errors import PointLimitError
    from .refine import (
        Refiner,
        area_limit_demand,
        check_area_budget,
        check_feature_budget,
        closest_features,
    )

    # Area limits or features that the cap cannot hold are refused at once, not after
    # filling it.
    check_area_budget(mesh, geometry, max_area, max_points)
    needed = check_feature_budget(mesh, geometry, max_points)
    started = time.perf_counter()
    refiner = Refiner(mesh, min_angle=min_angle, max_area=max_area, max_points=max_points,
                      lepp_point=lepp_point, nonobtuse=nonobtuse, checkpoints=False,
                      snap=snap, variant=variant, coarsen=coarsen)
    n_start = mesh.n_vertices

    lepp_inserted = None
    # The Lepp stage's per-triangle values: the final row computes only the triangles the
    # postprocess changed (most of a large mesh is as the Lepp stage left it).
    lepp_values = None

    def lepp_done(r):
        nonlocal lepp_inserted, lepp_values
        result.seconds["lepp"] = time.perf_counter() - started
        lepp_inserted = r.n_inserted
        if stats:
            result.stages["lepp"], lepp_values = stage_row_values(r.mesh, min_angle)
        if stats if expected is None else expected:
            from .quality import postprocess_bounds

            result.expected = postprocess_bounds(r.mesh)

    refiner.on_lepp_done = lepp_done

    # The vertices to expect: what the area limits make, or what the features need (the
    # estimate is a lower bound, 1/14 to 1/50 of the count on the inputs of
    # tests/core/test_runaway.py; without its factor VERTICES_PER_LFS_AREA, 1/3.5 to 1/12).
    from .refine import VERTICES_PER_LFS_AREA

    expected_vertices = max(refiner.expected_vertices, needed / VERTICES_PER_LFS_AREA,
                            n_start + 1)

    def report(n_inserted, n_vertices):
        say(min(0.95, 0.2 + 0.75 * n_vertices / expected_vertices),
            f"Lepp refinement: {n_vertices} vertices")

    try:
        if trace is not None:
            while stop_after is None or refiner.n_inserted < stop_after:
                record = refiner.step()
                if record is None:
                    break
                trace(record)
        elif stop_after is not None:
            refiner.run_steps(stop_after)
        else:
            # With a progress callback (the app's worker, the command line), chunks of
            # about 10 ms: the compiled loop holds the GIL, and the caller's other threads
            # wait at most that long.
            refiner.run_to_end(progress=report if progress else None,
                               seconds=0.01 if progress else None)
        # Only a stopped run can have work left (a peek would also load the stepping kernels).
        result.stopped_early = stop_after is not None and refiner.peek() is not None
    except PointLimitError as error:
        # Say what filled the cap: the area limits, when most points split triangles that
        # were too large (the up-front check is a lower bound, so it can pass), else the
        # input's closest features.
        inserted = refiner.inserted()
        n_total = sum(inserted.values())
        n_area = inserted.get("too-large", 0)
        demand = area_limit_demand(mesh, geometry, max_area)
        if demand is not None and 2 * n_area > n_total:
            needed, who, area = demand
            raise PointLimitError(
                f"{error}; {n_area} of its {n_total} points split triangles larger than "
                f"their area limit: {who} over an area of {area:.3g}, which needs at least "
                f"about {needed:.2g} vertices, and refinement about 1.5 times that (its "
                "triangles end at about two thirds of the limit); raise the maximum area or "
                "the point cap",
                mesh=error.mesh) from None
        names, distance, (x, y) = closest_features(mesh, geometry)
        if names:
            raise PointLimitError(f"{error}; the closest features of the input are {names}, "
                                  f"{distance:.3g} apart at ({x:.6g}, {y:.6g})",
                                  mesh=error.mesh) from None
        raise
    finally:
        total = time.perf_counter() - started
        if "lepp" in result.seconds:
            result.seconds["obtuse"] = total - result.seconds["lepp"]
        else:
            result.seconds["lepp"] = total
        result.inserted = refiner.inserted()
        result.removed = refiner.removed
        result.steps = refiner.n_inserted
        result.mesh = refiner.mesh
        _report_refused(refiner)
        _report_wedges(refiner, min_angle, nonobtuse)
    if stats:
        if (lepp_inserted == sum(result.inserted.values()) and result.removed == 0
                and "lepp" in result.stages):
            # The postprocess inserted nothing, the coarsening removed nothing: the final
            # mesh is the Lepp stage's.
            result.stages["final"] = result.stages["lepp"]
        else:
            result.stages["final"] = stage_row(refiner.mesh, min_angle, since=lepp_values)
        result.stages.setdefault("lepp", result.stages["final"])
    say(1.0, "done")
    return result


def _report_wedges(refiner, min_angle: float, nonobtuse: bool) -> None:
    """Say where triangles inside very narrow input angles were left as they are: a smallest
    angle below the threshold opposite a constrained edge, or (with the postprocess) an
    obtuse angle opposite one (see :func:`meshcore.refinement.lepp.in_narrow_wedge`)."""
    from .mesh import Repair
    from .quality import boundary_obtuse_mask, in_narrow_wedge, triangle_angles, wedge_owners
    from .refinement.lepp import WEDGE_DEGREES

    mesh = refiner.mesh
    if mesh.n_triangles == 0 or (min_angle <= 0 and not nonobtuse):
        return
    wedge_degrees = min(WEDGE_DEGREES, min_angle) if min_angle > 0 else WEDGE_DEGREES
    inside = np.flatnonzero(in_narrow_wedge(mesh, wedge_degrees))
    if len(inside) == 0:
        return
    triangles = mesh.triangles[inside]
    angles = triangle_angles(mesh.points, triangles)
    p = mesh.points[triangles]
    lengths = ((np.roll(p, -1, axis=1) - p) ** 2).sum(axis=-1)
    shortest = lengths.argmin(axis=1)
    markers = mesh.triangle_edge_markers()[inside]
    left = (angles.min(axis=1) < min_angle) & (markers[np.arange(len(inside)), shortest] != 0)
    if nonobtuse:
        left |= boundary_obtuse_mask(mesh)[inside]
    count = int(np.count_nonzero(left))
    if count == 0:
        return
    first = int(np.flatnonzero(left)[0])
    x, y = (float(c) for c in p[first].mean(axis=0))
    apex = int(wedge_owners(mesh)[triangles[first, 0]])
    ax, ay = (float(c) for c in mesh.points[apex])
    mesh.repairs.append(Repair(
        "narrow-angle",
        f"{count} triangle{'s' if count > 1 else ''} left as "
        f"{'they are' if count > 1 else 'it is'} inside input angles narrower than "
        f"{wedge_degrees:g} degree{'s' if wedge_degrees != 1 else ''} (first at ({x:.6g}, "
        f"{y:.6g}), in the angle at ({ax:.6g}, {ay:.6g})): refining them would only move "
        f"the small or obtuse angle along the wedge, one width of it at a time", x, y))


def _report_refused(refiner) -> None:
    """Say where refinement left targets alone rather than make an edge shorter than the
    snapping distance (features closer than that cannot be refined apart)."""
    from .mesh import Repair

    refused = refiner.refused()
    if refused is None:
        return
    x, y = refused["point"]
    vx, vy = refused["vertex_point"]
    count = refused["count"]
    refiner.mesh.repairs.append(Repair(
        "unrefinable",
        f"{count} triangle{'s' if count > 1 else ''} left unrefined (first at ({x:.6g}, "
        f"{y:.6g}), by the vertex at ({vx:.6g}, {vy:.6g})): the input has features there "
        f"closer than the shortest edge allowed, {refiner.min_edge:.3g} (the snapping "
        f"tolerance, --snap), or triangles too thin to split in floating point", x, y))


def triangulate(geometry: Geometry, *, min_angle: float = 0.0, max_area: float | None = None,
                max_points: int | None = None, progress=None, snap: float = SNAP_DEFAULT):
    """Mesh ``geometry`` and return the :class:`~meshcore.mesh.Mesh` alone.

    ``min_angle`` 0 (the default) gives the constrained Delaunay triangulation, refined only
    where an area limit asks for it.
    """
    return mesh_geometry(geometry, min_angle=min_angle, max_area=max_area,
                         max_points=max_points, stats=False, progress=progress,
                         snap=snap).mesh


def delaunay(points, snap: float = 0.0):
    """The Delaunay triangulation of a point set (its convex hull edges are the boundary).

    Every point is kept as given (``snap`` 0): a point set has no segments to heal, and
    merging close points would change the set asked for."""
    return triangulate(Geometry(vertices=points), snap=snap)
