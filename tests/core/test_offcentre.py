"""Off-centres and the worst-first Lepp queue (our variant; issue 18's point count).

A target whose smallest angle is below about 15.75 degrees gets Ungor's off-centre when it
lies inside its Lepp (meshcore.refinement.lepp.offcentre_in_lepp), and the Lepp queue is a
priority queue, smallest angle first (meshcore.refinement.queue). The meshes are checked
exactly (tests/meshcheck.py); the paper variant has neither.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from meshcheck import check_mesh, check_nonobtuse, check_quality

from meshcore import Geometry, mesh_geometry, triangulate
from meshcore.refine import Refiner, offcentre_constant
from meshcore.refinement.queue import KEY_BUCKETS, lepp_key
from meshcore.refinement.state import Case, Field, Param


def uneven_strip(n: int = 60, length: float = 6.0, jitter: float = 0.45, seed: int = 3):
    """A 6 x 1 strip whose long sides have ``n`` edges each of uneven length (graded input,
    where off-centres save the most), as benchmarks/bench_points.py's uneven strips."""
    rng = np.random.default_rng(seed)
    sides = []
    for _ in range(2):
        x = np.linspace(0.0, length, n + 1)
        x[1:-1] += rng.uniform(-jitter, jitter, n - 1) * length / n
        sides.append(x)
    bottom = np.stack([sides[0], np.zeros(n + 1)], 1)
    top = np.stack([sides[1][::-1], np.ones(n + 1)], 1)
    vertices = np.concatenate([bottom, top])
    m = len(vertices)
    segments = np.stack([np.arange(m), (np.arange(m) + 1) % m], 1)
    return Geometry(vertices=vertices, segments=segments)


def _places(geometry, **options):
    records = []
    result = mesh_geometry(geometry, min_angle=30, trace=records.append, **options)
    lepp = [r["where"] for r in records if r["phase"] == "lepp"]
    return result, lepp


def test_the_offcentre_makes_a_corner_just_above_the_threshold():
    k = offcentre_constant(30.0)
    assert k == pytest.approx(0.475 / math.tan(math.radians(15.0)), rel=1e-15)
    corner = math.degrees(2.0 * math.atan(0.5 / k))
    assert 30.0 < corner < 32.0
    # It lies inside the circumcircle of any triangle on that edge with a corner below 30
    # degrees opposite it (the circle reaches 0.5 cot(angle / 2) edges from the edge).
    assert k < 0.5 / math.tan(math.radians(15.0))
    assert offcentre_constant(0.0) == 0.0


def test_offcentres_go_in_and_the_mesh_keeps_every_guarantee():
    geometry = uneven_strip()
    result, lepp = _places(geometry)
    assert lepp.count("off-centre") > 20
    mesh = result.mesh
    check_mesh(mesh, segments=[(geometry.vertices[a], geometry.vertices[b])
                               for a, b in geometry.segments])
    check_quality(mesh, 30.0)
    check_nonobtuse(mesh)


@pytest.mark.parametrize("lepp_point", ["centroid", "midpoint"])
def test_offcentres_and_worst_first_save_points_on_graded_input(lepp_point):
    geometry = uneven_strip()
    cdt = triangulate(geometry)

    def vertices(offcentre: bool, worst_first: bool) -> int:
        refiner = Refiner(cdt, min_angle=30, lepp_point=lepp_point)
        if not offcentre:
            refiner.params[Param.OFFCENTRE] = 0.0
        if not worst_first:
            refiner.params[Param.WORST_FIRST] = 0.0
            # The queue was seeded by priority: take it in the order found, as it would be.
            tail = refiner.state[Field.TAIL]
            refiner.queue[:tail] = refiner.queue[np.argsort(refiner.queue[:tail, 0],
                                                            kind="stable")]
        refiner.run_to_end()
        mesh = refiner.mesh
        check_quality(mesh, 30.0)
        return mesh.n_vertices

    ours = vertices(True, True)
    assert ours < vertices(False, False)
    assert ours < vertices(True, False)


def test_the_paper_variant_has_no_offcentres():
    _, lepp = _places(uneven_strip(), variant="paper")
    assert lepp and "off-centre" not in lepp


def _bad_keys(mesh):
    """lepp_key of every triangle with a smallest angle below 30 degrees (the input here has
    no small input angle, so each of them is a target)."""
    p = mesh.points
    t = mesh.triangles
    flat = np.ascontiguousarray(t.reshape(-1), np.int32)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    lengths = np.stack([np.hypot(*(b - a).T), np.hypot(*(c - b).T), np.hypot(*(a - c).T)], 1)
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    shortest = lengths.min(1)
    sin_min = cross * shortest / lengths.prod(1)
    bad = np.flatnonzero(sin_min < 0.5 - 1e-9)
    return {int(i): lepp_key(p, flat, int(i), Case.BAD_ANGLE) for i in bad}


def test_each_new_lepp_target_is_the_worst_triangle():
    rng = np.random.default_rng(7)
    inner = rng.uniform(0.02, 0.98, (60, 2))
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    geometry = Geometry(vertices=np.concatenate([corners, inner]),
                        segments=np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))
    refiner = Refiner(triangulate(geometry), min_angle=30, nonobtuse=False)
    previous = None
    checked = 0
    while True:
        event = refiner.peek()
        if event is None or event["phase"] == "coarsen":
            break
        target = tuple(event["target_vertices"])
        if target != previous:
            keys = _bad_keys(refiner.mesh)
            assert event["target"] in keys
            assert keys[event["target"]] == min(keys.values())
            checked += 1
        previous = target
        refiner.step()
    assert checked > 30
    assert 0 < min(_bad_keys(triangulate(geometry)).values()) < KEY_BUCKETS
