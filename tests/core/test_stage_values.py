"""The final row from the Lepp stage's per-triangle values (quality.stage_row's ``since``)
equals the row computed afresh, to the last bit; and quality.in_narrow_wedge, which looks at
the triangles near a narrow apex only, equals its whole-mesh definition."""

from __future__ import annotations

import numpy as np
import pytest

from meshcore import Geometry
from meshcore.cdt import build_cdt
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.quality import in_narrow_wedge, stage_row, stage_row_values, wedge_owners
from meshcore.refine import Refiner

SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
LOOP = [(0, 1), (1, 2), (2, 3), (3, 0)]


def corner_segment(gap: float) -> Geometry:
    """The unit square, its diagonal from (0, 0) and a segment from (0, 0) ending ``gap``
    above it at x = 0.9: an input angle of about gap / 1.8 radians."""
    return Geometry(SQUARE + [(0.9, 0.9 + gap)], LOOP + [(0, 2), (0, 4)])


def geometries():
    for name in ("spiral", "circles", "angles", "strip"):
        yield name, read_geometry(example_path(name))
    yield "narrow angle", corner_segment(1e-4)


def refined(geometry, min_angle=30.0, max_area=None, coarsen=True):
    """(the Lepp stage's row and values, the number of points it inserted, the final mesh)."""
    refiner = Refiner(build_cdt(geometry), min_angle=min_angle, max_area=max_area,
                      checkpoints=False, coarsen=coarsen)
    at_lepp = {}

    def lepp_done(r):
        at_lepp["row"], at_lepp["values"] = stage_row_values(r.mesh, min_angle)
        at_lepp["inserted"] = r.n_inserted

    refiner.on_lepp_done = lepp_done
    refiner.run_to_end()
    return at_lepp, refiner


@pytest.mark.parametrize("name, geometry", list(geometries()))
def test_the_final_row_from_the_lepp_stages_values_is_the_fresh_one(name, geometry):
    # With the coarsening, which moves vertices and triangles (20 removed on circles): the
    # values of what it changed are not used.
    at_lepp, refiner = refined(geometry, max_area=0.01 if name == "narrow angle" else None)
    final = refiner.mesh
    assert (stage_row(final, 30.0, since=at_lepp["values"]) == stage_row(final, 30.0))
    # Without it, every Lepp-stage vertex is where it was.
    at_lepp, refiner = refined(geometry, max_area=0.01 if name == "narrow angle" else None,
                               coarsen=False)
    final = refiner.mesh
    row, values = stage_row_values(final, 30.0, since=at_lepp["values"])
    fresh_row, fresh = stage_row_values(final, 30.0)
    assert row == fresh_row
    assert stage_row(final, 30.0, since=at_lepp["values"]) == fresh_row
    for key in ("kind", "smallest", "largest"):
        assert np.array_equal(getattr(values, key), getattr(fresh, key)), key
    # The values were used: most triangle slots are as the Lepp stage left them. Where the
    # postprocess inserted points, some are not (strip's inserts none).
    lepp = at_lepp["values"]
    unchanged = lepp.unchanged_vertices(final.points, final.vertex_apex, 30.0)
    assert unchanged[:len(lepp.points)].all() and not unchanged[len(lepp.points):].any()
    n = len(lepp.kind)
    same = ((final.triangles[:n] == lepp.tri.reshape(-1, 3)).all(axis=1)
            & (final.triangle_edge_markers()[:n] == lepp.marker.reshape(-1, 3)).all(axis=1))
    assert same.sum() > 0.5 * final.n_triangles
    if refiner.n_inserted > at_lepp["inserted"]:
        assert not same.all() or final.n_triangles > n


def test_values_that_do_not_serve_the_mesh_are_not_used():
    at_lepp, refiner = refined(read_geometry(example_path("spiral")))
    final, lepp = refiner.mesh, at_lepp["values"]
    # Another threshold: the sets and the constrained angles are others.
    assert lepp.unchanged_vertices(final.points, final.vertex_apex, 20.0) is None
    assert stage_row(final, 20.0, since=lepp) == stage_row(final, 20.0)
    # A vertex moved (not something refinement does): its triangles' angles are others.
    moved = final.copy()
    t = int(np.flatnonzero(final.triangles.max(axis=1) < len(lepp.points))[0])
    vertex, toward = (int(v) for v in final.triangles[t, :2])
    moved._points[vertex] += 0.01 * (moved.points[toward] - moved.points[vertex])
    unchanged = lepp.unchanged_vertices(moved.points, moved.vertex_apex, 30.0)
    assert not unchanged[vertex] and unchanged[:len(lepp.points)].sum() == len(lepp.points) - 1
    assert stage_row(moved, 30.0, since=lepp) == stage_row(moved, 30.0)
    assert stage_row(moved, 30.0) != stage_row(final, 30.0)


def _in_narrow_wedge_everywhere(mesh, wedge_degrees):
    """The definition over every triangle at once (what quality.in_narrow_wedge computed
    before it looked at the candidates only)."""
    t = mesh.triangles
    owner = wedge_owners(mesh)[t]
    mask = ((owner[:, 0] >= 0) & (owner[:, 0] == owner[:, 1]) & (owner[:, 1] == owner[:, 2])
            & (t != owner).all(axis=1))
    rows = np.flatnonzero(mask)
    p = np.asarray(mesh.points)
    u = p[t[rows]] - p[owner[rows, 0]][:, None, :]
    w = np.roll(u, -1, axis=1)
    dot = (u * w).sum(axis=-1)
    cross = np.abs(u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0])
    mask[rows] = (np.degrees(np.arctan2(cross, dot)) < wedge_degrees).all(axis=1)
    return mask


@pytest.mark.parametrize("gap", [1e-1, 1e-4, 1e-6])
def test_in_narrow_wedge_equals_its_whole_mesh_definition(gap):
    _, refiner = refined(corner_segment(gap), max_area=0.01)
    mesh = refiner.mesh
    assert (wedge_owners(mesh) >= 0).any()
    for degrees in (0.01, 1.0, 5.0):
        expected = _in_narrow_wedge_everywhere(mesh, degrees)
        assert np.array_equal(in_narrow_wedge(mesh, degrees), expected)
    # Below a degree (1e-4: 0.003 degrees), triangles are left inside the angle: the
    # comparison is not over empty masks alone.
    if gap < 1e-2:
        assert _in_narrow_wedge_everywhere(mesh, 1.0).any()


def test_in_narrow_wedge_without_a_narrow_angle_is_all_false():
    _, refiner = refined(Geometry(SQUARE, LOOP), max_area=0.001)
    mesh = refiner.mesh
    assert not (wedge_owners(mesh) >= 0).any()
    assert not in_narrow_wedge(mesh, 1.0).any()
    assert len(in_narrow_wedge(mesh, 1.0)) == mesh.n_triangles
