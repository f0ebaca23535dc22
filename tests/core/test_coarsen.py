"""The coarsening (our variant's last step, meshcore.refinement.coarsen): the inserted vertices
the mesh does not need are removed, and every guarantee still holds, checked exactly
(tests/meshcheck.py)."""

from __future__ import annotations

import numpy as np
import pytest
from meshcheck import check_mesh, check_nonobtuse, check_quality
from test_offcentre import uneven_strip

from meshcore import Geometry, mesh_geometry, triangulate
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner
from meshcore.refinement.coarsen import coarsen_mesh
from meshcore.refinement.state import Case, Field, Param, Phase


def _without_coarsening(geometry, **options):
    return mesh_geometry(geometry, coarsen=False, **options)


def _vertex_set(points):
    return {(float(x), float(y)) for x, y in points}


@pytest.mark.parametrize("name", ["uneven strip", "circles", "thin ring"])
def test_coarsening_removes_vertices_and_keeps_every_guarantee(name):
    if name == "uneven strip":
        geometry = uneven_strip()
    elif name == "thin ring":
        angles = 2 * np.pi * np.arange(100) / 100
        ring = [np.stack([r * np.cos(angles), r * np.sin(angles)], 1) for r in (2.0, 1.5)]
        loop = np.stack([np.arange(100), (np.arange(100) + 1) % 100], 1)
        geometry = Geometry(vertices=np.concatenate(ring),
                            segments=np.concatenate([loop, loop + 100]), holes=[(0.0, 0.0)])
    else:
        geometry = read_geometry(example_path(name))
    result = mesh_geometry(geometry, min_angle=30)
    mesh = result.mesh
    before = _without_coarsening(geometry, min_angle=30).mesh
    assert result.removed > 0
    assert mesh.n_vertices == before.n_vertices - result.removed
    assert mesh.n_triangles == before.n_triangles - 2 * result.removed
    check_mesh(mesh)
    check_quality(mesh, 30.0)
    check_nonobtuse(mesh)
    assert mesh.area() == pytest.approx(before.area(), rel=1e-12)
    # Only inserted vertices strictly inside a region went: every input vertex, and every
    # vertex on a constrained edge, is still there.
    kept = _vertex_set(mesh.points)
    assert _vertex_set(geometry.vertices) <= kept
    on_edges = np.unique(before.triangles[before.triangle_edge_markers() != 0])
    assert _vertex_set(before.points[on_edges]) <= kept
    assert _vertex_set(mesh.points) <= _vertex_set(before.points)


def test_a_coarsened_mesh_has_no_vertex_left_to_remove():
    refiner = Refiner(triangulate(uneven_strip()), min_angle=30)
    refiner.run_to_end()
    assert refiner.removed > 0
    m = refiner.mesh
    again = coarsen_mesh(m._points, m._tri, m._twin, m._marker, m._component, m._vedge,
                    m._vertex_marker, refiner.apex, m._vertex_apex, m.n_vertices,
                    m.n_triangles, refiner.first_inserted, refiner.params,
                    refiner.component_area)
    assert again == (m.n_vertices, m.n_triangles, 0)


def _two_regions(left_max_area):
    """A 4 x 1 rectangle of uneven boundary edges, cut at x = 2 into two regions (ids 1 and
    2), the left one with an area limit."""
    rng = np.random.default_rng(5)
    x = np.linspace(0.0, 4.0, 41)
    x[1:-1] += rng.uniform(-0.045, 0.045, 39)
    x[20] = 2.0
    bottom = np.stack([x, np.zeros(41)], 1)
    top = np.stack([x[::-1], np.ones(41)], 1)
    vertices = np.concatenate([bottom, top])
    loop = np.stack([np.arange(82), (np.arange(82) + 1) % 82], 1)
    segments = np.concatenate([loop, [(20, 61)]])
    return Geometry(vertices=vertices, segments=segments,
                    region_points=[(1.0, 0.5), (3.0, 0.5)], region_ids=[1, 2],
                    region_max_areas=[left_max_area, 0.0])


def test_regions_with_an_area_limit_keep_their_vertices():
    # A global limit: nothing is removed, the mesh is the refinement's.
    geometry = _two_regions(0.0)
    limited = mesh_geometry(geometry, min_angle=30, max_area=0.01)
    kept = _without_coarsening(geometry, min_angle=30, max_area=0.01).mesh
    assert limited.removed == 0
    assert np.array_equal(limited.mesh.points, kept.points)
    # A limit on the left region only: vertices go on the right, none on the left.
    geometry = _two_regions(0.01)
    result = mesh_geometry(geometry, min_angle=30)
    before = _without_coarsening(geometry, min_angle=30).mesh
    assert result.removed > 0
    check_mesh(result.mesh)
    check_quality(result.mesh, 30.0, region_max_area={1: 0.01})
    check_nonobtuse(result.mesh)
    left = _vertex_set(before.points[before.points[:, 0] < 2.0])
    assert left <= _vertex_set(result.mesh.points)


def test_the_coarsening_is_one_step_that_back_undoes():
    geometry = read_geometry(example_path("spiral"))
    refiner = Refiner(triangulate(geometry), min_angle=30)
    while True:
        event = refiner.peek()
        if event["phase"] == "coarsen":
            break
        refiner.step()
    assert event["case"] == "removed" and event["point"] is None
    assert event["target"] == -1 and event["lepp"] == [] and event["terminal_edge"] is None
    n_before = refiner.mesh.n_vertices
    points = refiner.mesh.points.copy()
    done = refiner.step()
    assert done["phase"] == "coarsen"
    assert done["new_triangles"] == (list(range(refiner.mesh.n_triangles)) if refiner.removed
                                     else [])
    assert refiner.mesh.n_vertices == n_before - refiner.removed
    assert done["reason"].startswith(f"removed {refiner.removed} inserted vert")
    assert refiner.state[Field.PHASE] == Phase.COARSEN
    assert refiner.step() is None and refiner.peek() is None
    # Back restores the mesh before it exactly, and the step again gives the same mesh.
    after = refiner.mesh.points.copy()
    assert refiner.back()
    assert np.array_equal(refiner.mesh.points, points)
    assert refiner.removed == 0
    refiner.step()
    assert np.array_equal(refiner.mesh.points, after)


def test_stepping_and_the_batch_run_coarsen_alike():
    geometry = uneven_strip(n=30, length=3.0)
    batch = mesh_geometry(geometry, min_angle=30)
    refiner = Refiner(triangulate(geometry), min_angle=30)
    while refiner.step() is not None:
        pass
    assert refiner.removed == batch.removed > 0
    assert np.array_equal(refiner.mesh.points, batch.mesh.points)
    assert np.array_equal(refiner.mesh.triangles, batch.mesh.triangles)


def test_no_coarsening_in_the_paper_variant_nor_without_an_angle_threshold():
    geometry = uneven_strip()
    paper = Refiner(triangulate(geometry), min_angle=30, variant="paper")
    assert paper.params[Param.COARSEN] == 0.0
    paper.run_to_end()
    assert paper.removed == 0 and paper.state[Field.COUNTS + Case.REMOVED] == 0
    areas = mesh_geometry(geometry, min_angle=0, max_area=0.01)
    assert areas.removed == 0
