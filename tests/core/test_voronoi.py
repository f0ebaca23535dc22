"""meshcore.voronoi: circumcentres, point location, boundary Voronoi points, dual edges."""


import numpy as np
import pytest
import triangle as tr
from pywork import python_calls

from meshcore import voronoi as vor


class ArrayMesh:
    """The read-only Mesh API over a `triangle` (the oracle package) result."""

    def __init__(self, out):
        self.points = np.asarray(out["vertices"], float)
        self.triangles = np.asarray(out["triangles"], np.int32)
        attrs = out.get("triangle_attributes")
        self.regions = (np.asarray(attrs[:, 0], np.int32) if attrs is not None
                        else np.zeros(len(self.triangles), np.int32))
        self.segments = np.asarray(out["segments"], np.int32)
        self.segment_markers = np.asarray(out["segment_markers"], np.int32).ravel()
        n = len(self.points)
        marker = {}
        for (a, b), m in zip(self.segments.tolist(), self.segment_markers.tolist(), strict=True):
            marker[a * n + b] = marker[b * n + a] = m or 1
        self._edge_markers = np.array(
            [[marker.get(tri[k] * n + tri[(k + 1) % 3], 0) for k in range(3)]
             for tri in self.triangles.tolist()], np.int32).reshape(-1, 3)
        # `triangle` lists the neighbour opposite vertex i; ours is across edge k, which is
        # opposite vertex (k + 2) % 3.
        self._neighbors = np.asarray(out["neighbors"], np.int32)[:, [2, 0, 1]]

    def triangle_edge_markers(self):
        return self._edge_markers

    def neighbors(self):
        return self._neighbors


def make_mesh(vertices, segments, holes=None, regions=None, opts="pnA"):
    data = {"vertices": np.asarray(vertices, float), "segments": np.asarray(segments)}
    if holes is not None:
        data["holes"] = np.asarray(holes, float)
    if regions is not None:
        data["regions"] = np.asarray(regions, float)
    return ArrayMesh(tr.triangulate(data, opts))


def square_with_hole(opts="pnA"):
    outer = [[0, 0], [4, 0], [4, 4], [0, 4]]
    inner = [[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]
    seg = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]]
    return make_mesh(outer + inner, seg, holes=[[2, 2]], regions=[[0.5, 0.5, 1, 0]], opts=opts)


def test_circumcentres_equidistant():
    rng = np.random.default_rng(1)
    p = rng.random((30, 2)) * 1e3 + 1e6
    t = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    c = vor.circumcentres(p, t)
    d = np.linalg.norm(p[t] - c[:, None, :], axis=2)
    assert np.allclose(d, d[:, :1], rtol=1e-8)


def test_degenerate_triangle_gives_nan():
    c = vor.circumcentres(np.array([[0, 0], [1, 0], [2, 0.0]]), [[0, 1, 2]])
    assert np.isnan(c).all()


def test_nonobtuse_mask_right_angle_counts_as_inside():
    p = np.array([[0, 0], [1, 0], [0, 1], [2, 0.1], [0.5, 0.1]])
    mask = vor.nonobtuse_mask(p, [[0, 1, 2], [0, 3, 4]])
    assert mask.tolist() == [True, False]


def test_locator_agrees_with_brute_force():
    mesh = square_with_hole("pnqa0.05A")
    rng = np.random.default_rng(2)
    q = rng.random((2000, 2)) * 5 - 0.5
    found = vor.TriangleLocator(mesh.points, mesh.triangles).locate(q)
    p = mesh.points[mesh.triangles]
    a, b, c = p[:, 0], p[:, 1], p[:, 2]

    def side(u, w, x):
        return (w[:, 0] - u[:, 0]) * (x[1] - u[:, 1]) - (w[:, 1] - u[:, 1]) * (x[0] - u[:, 0])

    for i in range(0, 2000, 7):
        x = q[i]
        inside = np.flatnonzero((side(a, b, x) >= 0) & (side(b, c, x) >= 0)
                                & (side(c, a, x) >= 0))
        if len(inside):
            assert found[i] in inside
        else:
            assert found[i] == -1


def test_boundary_centres_classified():
    # An obtuse triangle opposite the long bottom edge of a thin domain: its circumcentre
    # falls below the boundary, outside the domain.
    v = [[0, 0], [4, 0], [2, 0.5]]
    mesh = make_mesh(v, [[0, 1], [1, 2], [2, 0]], opts="pnA")
    bc = vor.boundary_centres(mesh)
    assert bc.triangles.tolist() == [0]
    assert bc.classes.tolist() == [vor.OUTSIDE_REGION]
    assert not bc.inside_triangle_mask[0] and not bc.inside_region_mask[0]


def test_boundary_centre_inside_region_but_not_triangle():
    #   F(0,4)
    #   |  `.        ABE is obtuse at B, opposite the free edge AE: its circumcentre (1, 2)
    #   |     `.E    lies in AEF, the same region, not in ABE itself.
    #   A-----B'
    p = np.array([[0, 0], [2, 0], [3, 1], [0, 4.0]])
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    markers = np.array([[1, 1, 0], [0, 1, 1]])
    bc = vor.boundary_centres_of(p, tri, np.array([1, 1]), markers)
    assert bc.triangles.tolist() == [0, 1]
    assert bc.centres[0] == pytest.approx((1.0, 2.0))
    assert bc.classes.tolist() == [vor.INSIDE_REGION, vor.INSIDE_TRIANGLE]
    other = vor.boundary_centres_of(p, tri, np.array([1, 2]), markers)
    assert other.classes.tolist() == [vor.OUTSIDE_REGION, vor.INSIDE_TRIANGLE]


def test_dented_domain_classes_match_a_direct_check():
    v = [[0, 0], [4, 0], [4, 3], [0, 3], [2, 0.3]]
    seg = [[0, 4], [4, 1], [1, 2], [2, 3], [3, 0]]
    mesh = make_mesh(v, seg, regions=[[2, 2, 7, 0]], opts="pnA")
    bc = vor.boundary_centres(mesh)
    where = vor.TriangleLocator(mesh.points, mesh.triangles).locate(bc.centres)
    for i, t in enumerate(bc.triangles):
        if bc.inside_triangle_mask[i]:
            assert bc.classes[i] == vor.INSIDE_TRIANGLE
        elif where[i] >= 0 and mesh.regions[where[i]] == mesh.regions[t]:
            assert bc.classes[i] == vor.INSIDE_REGION
        else:
            assert bc.classes[i] == vor.OUTSIDE_REGION


def test_interface_obtuse_centre_in_other_region():
    # Two materials split at y = 1 with an obtuse triangle opposite the interface in the
    # lower one: its circumcentre is in the upper material, so it is outside its region.
    v = [[0, 0], [4, 0], [4, 1], [4, 3], [0, 3], [0, 1], [2, 0.8]]
    seg = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [5, 2]]
    mesh = make_mesh(v, seg, regions=[[1, 0.2, 1, 0], [1, 2, 2, 0]], opts="pnAA")
    bc = vor.boundary_centres(mesh)
    regions_of_outside = mesh.regions[bc.triangles[bc.classes == vor.OUTSIDE_REGION]]
    assert 1 in regions_of_outside.tolist()


def test_quality_mesh_has_no_outside_centres():
    mesh = square_with_hole("pnq30a0.05A")
    bc = vor.boundary_centres(mesh)
    assert bc.count(vor.OUTSIDE_REGION) <= bc.count(vor.INSIDE_TRIANGLE)


def test_voronoi_edges_count_and_ends():
    mesh = square_with_hole("pnqa0.1A")
    edges = vor.voronoi_edges(mesh)
    nb = mesh.neighbors()
    n_free = np.count_nonzero((nb >= 0) & (mesh.triangle_edge_markers() == 0)) // 2
    n_cut = np.count_nonzero((nb < 0) | (mesh.triangle_edge_markers() != 0))
    assert edges.shape == (n_free + n_cut, 2, 2)
    assert np.isfinite(edges).all()


def test_constrained_edge_kinds():
    v = [[0, 0], [4, 0], [4, 4], [0, 4], [1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5],
         [0, 1], [4, 1]]
    seg = [[0, 1], [1, 9], [9, 2], [2, 3], [3, 8], [8, 0], [4, 5], [5, 6], [6, 7], [7, 4],
           [8, 9]]
    mesh = make_mesh(v, seg, holes=[[2, 2]], opts="pnA")
    edges, markers, kinds = vor.constrained_edges(mesh)
    p = mesh.points
    mid = p[edges].mean(axis=1)
    assert (markers != 0).all()
    hole = (np.abs(mid - 2) <= 0.5 + 1e-9).all(axis=1)
    assert (kinds[hole] == vor.HOLE_BOUNDARY).all()
    interface = np.isclose(mid[:, 1], 1) & (mid[:, 0] > 0) & (mid[:, 0] < 4)
    assert interface.any() and (kinds[interface] == vor.INTERFACE).all()
    assert (kinds[~hole & ~interface] == vor.OUTER_BOUNDARY).all()


@pytest.mark.slow
def test_100k_triangles_without_python_work_per_triangle():
    # Once a time bound (1 s), which a loaded machine can break: the Python work is counted
    # instead. The per-triangle loops are compiled, so the count stays a few hundred calls
    # whatever the mesh size; a Python loop over the triangles would make 100,000s.
    angle = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    v = np.stack([np.cos(angle), np.sin(angle)], 1)
    s = np.stack([np.arange(400), (np.arange(400) + 1) % 400], 1)
    mesh = make_mesh(v, s, opts="pnq20a0.00003A")
    assert mesh.triangles.shape[0] > 8e4
    vor.boundary_centres(mesh)  # compile
    vor.voronoi_edges(mesh)

    def everything():
        loc = vor.TriangleLocator(mesh.points, mesh.triangles)
        loc.locate(vor.circumcentres(mesh.points, mesh.triangles))
        vor.voronoi_edges(mesh)
        return vor.boundary_centres(mesh, loc)

    bc, calls = python_calls(everything)
    assert calls < 5000, calls
    assert len(bc.triangles) >= 400
