"""The paper's expected postprocess insertions (Table 5; quality.postprocess_bounds), on small
meshes whose obtuse triangles and bounds are counted by hand in the comments."""

import math

import pytest

from meshcore.cdt import build_cdt
from meshcore.examples import example_names, example_path
from meshcore.io import read_geometry
from meshcore.mesh import Mesh
from meshcore.quality import boundary_obtuse_mask, postprocess_bounds
from meshcore.refine import Refiner


def mesh(points, triangles, boundary, interfaces=()):
    segments = list(boundary) + list(interfaces)
    markers = [1] * len(boundary) + [2] * len(interfaces)
    return Mesh.from_arrays(points, triangles, segments=segments, segment_markers=markers)


def steps(angle_degrees):
    # An isosceles construction at a corner of angle beta: |CM| = |BM| and |MN| = 2 |BM|
    # sin(beta / 2), so ceil(|CM| / |MN|) = ceil(1 / (2 sin(beta / 2))).
    return math.ceil(1 / (2 * math.sin(math.radians(angle_degrees) / 2)))


def test_one_edge_triangles_need_one_point_each():
    # C = (1, 0.3) inside the triangle A, B, D: each of its three triangles is obtuse at C,
    # opposite its one boundary edge (Corollary 7).
    m = mesh([(0, 0), (2, 0), (1, 0.3), (1, 2)], [(0, 1, 2), (1, 3, 2), (3, 0, 2)],
             [(0, 1), (1, 3), (3, 0)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_1b"], bounds["1-edge"], bounds["total"]) == (3, 3, 3)


def test_an_interface_midpoint_fixes_both_sides():
    # The same fan above and below the interface AB: two triangles obtuse opposite AB (one
    # midpoint fixes both: 1 to 2 points, Corollary 10) and four opposite the boundary.
    m = mesh([(0, 0), (2, 0), (1, 0.3), (1, -0.3), (1, 2), (1, -2)],
             [(0, 1, 2), (1, 4, 2), (4, 0, 2), (1, 0, 3), (0, 5, 3), (5, 1, 3)],
             [(0, 5), (5, 1), (1, 4), (4, 0)], [(0, 1)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_1i"], bounds["interface"]) == (2, [1, 2])
    assert (bounds["n_1b"], bounds["total"]) == (4, 6)


def test_two_edge_with_the_smallest_edge_constrained_takes_one_midpoint():
    # B A C: AB (3, the longest) and BC (0.89, the smallest) on the boundary, obtuse at C
    # (section 5.1, case 1, Figure 11); the other triangle is acute.
    m = mesh([(0, 0), (3, 0), (0.4, 0.8), (2, 2)], [(0, 1, 2), (1, 3, 2)],
             [(0, 1), (1, 3), (3, 2), (2, 0)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_2e"], bounds["2-edge"], bounds["total"]) == (1, 1, 1)


def test_two_edge_with_an_interior_smallest_edge_is_bounded_by_corollary_9():
    # B = (0, 0), A = (3, 0), C = (2.5, 0.6): the smallest edge CA is interior, and the
    # angle at B is atan(0.6 / 2.5) = 13.50 degrees, so ceil(|CM| / |MN|) = 5 and Corollary
    # 9 gives 2 + 2 * 5 = 12.
    assert steps(math.degrees(math.atan2(0.6, 2.5))) == 5
    m = mesh([(0, 0), (3, 0), (2.5, 0.6), (3.4, 1.0)], [(0, 1, 2), (1, 3, 2)],
             [(0, 1), (1, 3), (3, 2), (2, 0)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_2b"], bounds["2-edge-isosceles"], bounds["total"]) == (1, 12, 12)


def test_three_edge_triangles_count_a_construction_at_each_end():
    # The lone triangle of the previous test: at B (13.50 degrees) 2 + 2 * 5 = 12, at A
    # (atan(0.6 / 0.5) = 50.19 degrees, ceil(1 / (2 sin 25.10)) = 2) 2 + 2 * 2 = 6.
    assert steps(math.degrees(math.atan2(0.6, 0.5))) == 2
    m = mesh([(0, 0), (3, 0), (2.5, 0.6)], [(0, 1, 2)], [(0, 1), (1, 2), (2, 0)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_3e"], bounds["3-edge"], bounds["total"]) == (1, 18, 18)


def test_converging_interfaces_are_bounded_by_corollary_11():
    # At A = (0, 0) three constrained edges, to X1 = (3, 0), X2 = (2.5, 0.6) (an interface)
    # and X3 = (2, 1.2): two triangles with both edges at A constrained, each obtuse
    # opposite its longer edge at A (Figure 18). r = |AX3| / 2 = 1.166; for A X1 X2 (13.50
    # degrees) min(3, 2.571) - r = 1.405 over 2 r sin(6.75) = 0.274: 6; for A X2 X3 (17.47
    # degrees) 2.332 - r = 1.166 over 2 r sin(8.73) = 0.354: 4. So 3 + 3 * 6 = 21. The
    # triangle X2 D X3 is 1-edge obtuse (at X2) besides.
    m = mesh([(0, 0), (3, 0), (2.5, 0.6), (2.0, 1.2), (3.6, 1.4)],
             [(0, 1, 2), (0, 2, 3), (1, 4, 2), (2, 4, 3)],
             [(0, 1), (1, 4), (4, 3), (3, 0)], [(0, 2)])
    bounds = postprocess_bounds(m)
    assert (bounds["n_2a"], bounds["n_2a_triangles"], bounds["convergent"]) == (1, 2, 21)
    assert (bounds["n_2b"], bounds["n_1b"], bounds["total"]) == (0, 1, 22)


@pytest.mark.parametrize("name", example_names())
def test_every_boundary_obtuse_triangle_of_an_example_is_counted_once(name):
    # The classification is exhaustive: the kinds add up to the Lepp-stage mesh's
    # boundary-obtuse triangles (those the paper's Table 5 counts as N_1b, N_1i, ...).
    geometry = read_geometry(str(example_path(name)))
    refiner = Refiner(build_cdt(geometry), min_angle=30)
    refiner.run_to_phase_end()
    bounds = postprocess_bounds(refiner.mesh)
    kinds = ("n_1b", "n_1i", "n_2e", "n_2b", "n_3e", "n_2a_triangles")
    assert sum(bounds[k] for k in kinds) == int(boundary_obtuse_mask(refiner.mesh).sum())
