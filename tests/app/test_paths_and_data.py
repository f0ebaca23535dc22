"""The fast drawing helpers agree with the slow, obvious ways: paths with pyqtgraph's builder,
triangle-set outlines with the triangles' own areas, MeshData with meshcore's functions."""

import numpy as np
import pyqtgraph as pg
import pytest

from app import paths
from app.model.mesh_data import MeshData
from meshcore import mesh_geometry, quality, voronoi
from meshcore.cdt import build_cdt
from meshcore.examples import example_names, example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner


def elements(path):
    return [(path.elementAt(i).x, path.elementAt(i).y, int(path.elementAt(i).type.value))
            for i in range(path.elementCount())]


def test_build_path_matches_pyqtgraph(qapp):
    rng = np.random.default_rng(1)
    xy = rng.normal(size=(50, 2, 2))
    ours = paths.segments_path(xy)
    flat = xy.reshape(-1, 2)
    theirs = pg.arrayToQPath(flat[:, 0], flat[:, 1], connect="pairs")
    assert elements(ours) == elements(theirs)
    assert ours.boundingRect() == theirs.boundingRect()
    assert paths.segments_path(np.zeros((0, 2, 2))).elementCount() == 0


def meshes():
    for name in example_names():
        geometry = read_geometry(example_path(name))
        cdt = build_cdt(geometry)
        yield f"{name}-cdt", cdt
        refiner = Refiner(cdt)
        refiner.run_steps(20)
        yield f"{name}-20", refiner.mesh
        yield f"{name}-final", mesh_geometry(geometry).mesh


MESHES = dict(meshes())


def loop_area(points, seq, starts):
    """Signed area of each closed loop of a chain_loops result, summed."""
    total = 0.0
    bounds = np.append(np.flatnonzero(starts), len(seq))
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        p = points[seq[a:b]]
        assert seq[a] == seq[b - 1], "every loop closes"
        total += 0.5 * np.sum(p[:-1, 0] * p[1:, 1] - p[1:, 0] * p[:-1, 1])
    return total


@pytest.mark.parametrize("key", list(MESHES))
def test_outline_loops_enclose_exactly_the_set(key):
    data = MeshData(MESHES[key])
    p, tri = data.points, data.triangles
    c = p[tri]
    areas = 0.5 * ((c[:, 1, 0] - c[:, 0, 0]) * (c[:, 2, 1] - c[:, 0, 1])
                   - (c[:, 2, 0] - c[:, 0, 0]) * (c[:, 1, 1] - c[:, 0, 1]))
    rng = np.random.default_rng(0)
    for mask in (np.ones(len(tri), bool), data.small_angle_mask, rng.random(len(tri)) < 0.3,
                 data.regions == data.regions[0]):
        seq, starts = paths.chain_loops(paths.rim_edges(tri, data.neighbors, mask), len(p))
        assert loop_area(p, seq, starts) == pytest.approx(areas[mask].sum(), rel=1e-9,
                                                          abs=1e-12)


@pytest.mark.parametrize("key", list(MESHES))
def test_mesh_data_agrees_with_meshcore(key):
    mesh = MESHES[key]
    data = MeshData(mesh)
    np.testing.assert_array_equal(data.angles, quality.triangle_angles(mesh.points,
                                                                       mesh.triangles))
    np.testing.assert_array_equal(data.boundary_obtuse_mask | data.interface_obtuse_mask,
                                  quality.boundary_obtuse_mask(mesh))
    ours, core = data.boundary_centres, voronoi.boundary_centres(mesh)
    np.testing.assert_array_equal(ours.triangles, core.triangles)
    np.testing.assert_array_equal(ours.classes, core.classes)
    assert len(data.edges) == len({tuple(sorted(e)) for e in data.edges.tolist()})


def test_mesh_data_is_a_snapshot():
    refiner = Refiner(MESHES["spiral-cdt"])
    data = MeshData(refiner.mesh)
    points, triangles = data.points.copy(), data.triangles.copy()
    refiner.run_steps(30)
    np.testing.assert_array_equal(data.points, points)
    np.testing.assert_array_equal(data.triangles, triangles)


def test_histogram_counts_match_numpy():
    from app.panels.statistics import _counts

    rng = np.random.default_rng(3)
    edges = np.arange(0, 181, 2.5)
    values = np.concatenate([rng.uniform(0, 180, 10000), edges, [180.0, 0.0]])
    np.testing.assert_array_equal(_counts(values, edges), np.histogram(values, edges)[0])
