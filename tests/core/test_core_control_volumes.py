"""meshcore.control_volumes: Voronoi boxes and faces, against exact and independent oracles.

- The tiling property on every bundled example and on random polygons with holes and
  interfaces: positive boxes that sum to the domain's area (from Triangle, the oracle package,
  or the shoelace of the polygon), per region too, and no negative face.
- An exact oracle: the Voronoi cell of each vertex clipped to each triangle by half-planes in
  rational arithmetic, and the Voronoi face of each edge clipped the same way along the
  bisector; our floats agree to 1e-12.
- Hand-computed cases, and the command line: the --edges table and the .vtu point data read
  back with meshio.
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from fractions import Fraction

import meshio
import numpy as np
import pytest
import triangle as tr
from hypothesis import HealthCheck, given, settings
from meshcheck import polygon_area
from strategies import polygons

from meshcore import Geometry, cli, examples, mesh_geometry
from meshcore.control_volumes import control_volumes, corner_quads
from meshcore.io import read_geometry
from meshcore.mesh import Mesh

FACE_RTOL = 1e-10


# -- independent means ---------------------------------------------------------------------

def triangle_area(geometry: Geometry) -> float:
    """The area of the geometry's domain, meshed by Triangle (the oracle package)."""
    data = {"vertices": geometry.vertices, "segments": geometry.segments}
    if len(geometry.holes):
        data["holes"] = geometry.holes
    out = tr.triangulate(data, "p")
    p = out["vertices"][out["triangles"]]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return float(0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum())


def region_areas(mesh) -> dict[int, float]:
    """Each region's area from its triangles, by the shoelace formula."""
    p = np.asarray(mesh.points)[np.asarray(mesh.triangles)]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    areas = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    out: dict[int, float] = defaultdict(float)
    for region, area in zip(np.asarray(mesh.regions).tolist(), areas.tolist(), strict=True):
        out[region] += area
    return dict(out)


def mesh_edges(triangles) -> set[tuple[int, int]]:
    return {(min(a, b), max(a, b)) for tri in np.asarray(triangles).tolist()
            for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0]))}


def _clip(polygon, keep):
    """Sutherland-Hodgman: the part of a convex polygon where the affine ``keep(x, y) <= 0``."""
    out = []
    n = len(polygon)
    for k in range(n):
        p, q = polygon[k], polygon[(k + 1) % n]
        fp, fq = keep(*p), keep(*q)
        if fp <= 0:
            out.append(p)
        if (fp < 0 < fq) or (fq < 0 < fp):
            s = fp / (fp - fq)
            out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    return out


def _area(polygon) -> Fraction:
    n = len(polygon)
    return sum((polygon[k][0] * polygon[(k + 1) % n][1] - polygon[(k + 1) % n][0]
                * polygon[k][1] for k in range(n)), Fraction(0)) / 2


def _integer_points(points):
    """The points scaled by a power of two that makes every coordinate an integer (doubles
    are dyadic rationals, so this is exact), as Fractions, and that scale: Fraction arithmetic
    on integers skips most of its gcds."""
    exact = [(Fraction(float(x)), Fraction(float(y))) for x, y in points]
    scale = max((c.denominator for p in exact for c in p), default=1)
    return [(Fraction(int(x * scale)), Fraction(int(y * scale))) for x, y in exact], scale


def _closer_to(v, w):
    """The affine function that is <= 0 where a point is at least as close to v as to w."""
    a = 2 * (w[0] - v[0])
    b = 2 * (w[1] - v[1])
    c = (w[0] ** 2 + w[1] ** 2) - (v[0] ** 2 + v[1] ** 2)
    return lambda x, y: a * x + b * y - c


def exact_cells(points, triangles, regions) -> dict[tuple[int, int], Fraction]:
    """{(vertex, region): area of the vertex's Voronoi cell within that region}, exactly.

    The cell of v within triangle t is t clipped by the half-planes closer to v than to each
    other vertex. The vertices are tried nearest to t first, so that far triangles empty
    after a clip or two; the order changes the work, not the result.
    """
    exact, scale = _integer_points(points)
    out: dict[tuple[int, int], Fraction] = defaultdict(Fraction)
    for t, tri in enumerate(np.asarray(triangles).tolist()):
        centre = np.mean(np.asarray(points)[tri], axis=0)
        order = np.argsort(np.linalg.norm(np.asarray(points) - centre, axis=1)).tolist()
        for v in range(len(exact)):
            polygon = [exact[a] for a in tri]
            for w in order:
                if w != v:
                    polygon = _clip(polygon, _closer_to(exact[v], exact[w]))
                    if len(polygon) < 3:
                        break
            if len(polygon) >= 3:
                out[v, int(regions[t])] += _area(polygon) / scale**2
    return dict(out)


def exact_faces(points, triangles, regions, edges) -> dict[tuple[int, int, int], float]:
    """{(i, j, region): length of the Voronoi face between i and j within that region}.

    The face lies on the bisector x(s) = M + s d of ij; within triangle t it is the interval
    of s inside t and closer to i than to every vertex but j, found exactly; the intervals of
    a region's triangles are merged (a face running along a mesh edge would otherwise count
    twice), and the length is the interval's measure times |d|.
    """
    exact, scale = _integer_points(points)
    tris = np.asarray(triangles).tolist()
    out = {}
    for i, j in edges:
        pi, pj = exact[i], exact[j]
        mx, my = (pi[0] + pj[0]) / 2, (pi[1] + pj[1]) / 2
        dx, dy = -(pj[1] - pi[1]), pj[0] - pi[0]
        middle = (float(mx), float(my))
        order = np.argsort(np.linalg.norm(np.asarray(points) - middle, axis=1)).tolist()
        intervals = defaultdict(list)
        for t, tri in enumerate(tris):
            # The bisector misses t when t's vertices all lie strictly on one side of it.
            sides = {_sign((x - mx) * (pj[0] - pi[0]) + (y - my) * (pj[1] - pi[1]))
                     for x, y in (exact[v] for v in tri)}
            if sides in ({1}, {-1}):
                continue
            interval = (None, None)
            for k in range(3):
                # Inside t: cross(b - a, x(s) - a) >= 0.
                a, b = exact[tri[k]], exact[tri[(k + 1) % 3]]
                ex, ey = b[0] - a[0], b[1] - a[1]
                interval = _narrow(interval, ex * (my - a[1]) - ey * (mx - a[0]),
                                   ex * dy - ey * dx)
            for w in order:
                if interval[0] is None or interval[0] >= interval[1]:
                    break
                if w not in (i, j):
                    # Closer to i than to w: f(x(s)) = f(M) + s (f(M + d) - f(M)) <= 0.
                    f = _closer_to(pi, exact[w])
                    f0 = f(mx, my)
                    interval = _narrow(interval, -f0, f0 - f(mx + dx, my + dy))
            lo, hi = interval
            if lo is not None and lo < hi:
                intervals[int(regions[t])].append((lo, hi))
        length = math.hypot(float(dx / scale), float(dy / scale))
        for region, pieces in intervals.items():
            out[i, j, region] = float(_measure(pieces)) * length
    return out


def _sign(x) -> int:
    return (x > 0) - (x < 0)


def _narrow(interval, c0, c1):
    """The interval (lo, hi) of s cut down to where c0 + c1 s >= 0. None is an end not bound
    yet (after a triangle's three sides both are); a constant constraint that fails empties
    the interval."""
    lo, hi = interval
    if c1 == 0:
        return (Fraction(1), Fraction(0)) if c0 < 0 else interval
    bound = -c0 / c1
    if c1 > 0:
        return (bound if lo is None else max(lo, bound)), hi
    return lo, (bound if hi is None else min(hi, bound))


def _measure(pieces) -> Fraction:
    total, end = Fraction(0), None
    for lo, hi in sorted(pieces):
        if end is not None and lo < end:
            lo = end
        if hi > lo:
            total += hi - lo
            end = hi
    return total


# -- checks --------------------------------------------------------------------------------

def check_tiling(mesh, area: float):
    """The boxes of a final mesh tile its domain; faces and region parts are consistent."""
    cv = control_volumes(mesh)
    triangles = np.asarray(mesh.triangles)
    regions = np.asarray(mesh.regions)
    n_vertices = len(mesh.points)
    assert cv.region_ids.tolist() == sorted(set(regions.tolist()))
    assert (cv.volume > 0).all()
    touches = np.zeros((n_vertices, len(cv.region_ids)), bool)
    for column, region_id in enumerate(cv.region_ids.tolist()):
        touches[triangles[regions == region_id].ravel(), column] = True
    scale = area / n_vertices
    assert (cv.volume_by_region[~touches] == 0).all()
    assert (cv.volume_by_region[touches] > 1e-9 * scale).all()
    assert cv.volume.sum() == pytest.approx(area, rel=1e-9)
    assert np.allclose(cv.volume_by_region.sum(axis=1), cv.volume, rtol=1e-12, atol=0)
    for column, region_id in enumerate(cv.region_ids.tolist()):
        assert cv.volume_by_region[:, column].sum() == pytest.approx(
            region_areas(mesh)[region_id], rel=1e-9)
    # Edges: each mesh edge once, i < j, with its length.
    assert {tuple(e) for e in cv.edges.tolist()} == mesh_edges(triangles)
    assert len(cv.edges) == len(mesh_edges(triangles))
    assert (cv.edges[:, 0] < cv.edges[:, 1]).all()
    p = np.asarray(mesh.points)
    assert np.allclose(cv.edge_length, np.linalg.norm(p[cv.edges[:, 1]] - p[cv.edges[:, 0]],
                                                      axis=1), rtol=1e-15, atol=0)
    # No negative face, in any region's part.
    limit = -FACE_RTOL * cv.edge_length[:, None]
    assert (cv.face_by_region[cv.edge_region_mask] >= limit.repeat(
        len(cv.region_ids), axis=1)[cv.edge_region_mask]).all()
    assert not cv.negative_face_mask(FACE_RTOL).any()
    assert (cv.face_by_region[~cv.edge_region_mask] == 0).all()
    assert np.allclose(cv.face_by_region.sum(axis=1), cv.voronoi_face, rtol=1e-12, atol=0)
    # The box method's own bookkeeping: a box is the sum over its edges of |e| face / 4.
    rebuilt = np.zeros_like(cv.volume_by_region)
    for end in (0, 1):
        np.add.at(rebuilt, cv.edges[:, end], cv.edge_length[:, None] * cv.face_by_region / 4)
    assert np.allclose(rebuilt, cv.volume_by_region, rtol=1e-9, atol=1e-12 * scale)
    return cv


def encroachments(mesh) -> list[tuple[int, int, int]]:
    """(a, b, w) for every constrained edge ab whose diametral circle holds vertex w strictly
    inside, exactly. The nonobtuse postprocess keeps out the apex of each triangle on ab, but
    not a vertex across a narrow slit of the domain's outside."""
    exact = [(Fraction(float(x)), Fraction(float(y))) for x, y in mesh.points]
    out = []
    for a, b in mesh.segments.tolist():
        (ax, ay), (bx, by) = exact[a], exact[b]
        for w, (wx, wy) in enumerate(exact):
            if w not in (a, b) and (ax - wx) * (bx - wx) + (ay - wy) * (by - wy) < 0:
                out.append((a, b, w))
    return out


def check_against_exact(mesh, rtol=1e-12, except_vertices=()):
    """Our boxes and faces equal the exact Voronoi cells and faces clipped to each region,
    but for the given vertices (their boxes, and the faces between two of them)."""
    cv = control_volumes(mesh)
    area = sum(region_areas(mesh).values())
    cells = exact_cells(mesh.points, mesh.triangles, mesh.regions)
    column = {r: c for c, r in enumerate(cv.region_ids.tolist())}
    expected = np.zeros_like(cv.volume_by_region)
    for (v, region), value in cells.items():
        expected[v, column[region]] = float(value)
    compared = np.ones(len(expected), bool)
    compared[list(except_vertices)] = False
    assert np.allclose(cv.volume_by_region[compared], expected[compared], rtol=rtol,
                       atol=rtol * area)
    faces = exact_faces(mesh.points, mesh.triangles, mesh.regions, cv.edges.tolist())
    expected = np.zeros_like(cv.face_by_region)
    for (i, j, region), value in faces.items():
        expected[_edge_index(cv, i, j), column[region]] = value
    compared = compared[cv.edges].any(axis=1)
    assert np.allclose(cv.face_by_region[compared], expected[compared], rtol=rtol,
                       atol=rtol * math.sqrt(area))


def _edge_index(cv, i, j) -> int:
    return int(np.flatnonzero((cv.edges[:, 0] == i) & (cv.edges[:, 1] == j))[0])


# -- hand-computed cases -------------------------------------------------------------------

def test_a_unit_square_in_two_right_triangles():
    # Two materials: (0, 1, 2) is region 1, (0, 2, 3) region 2. Each triangle's circumcentre
    # is the middle of the diagonal (0.5, 0.5): the right-angle corner's box is a quarter of
    # the square, the others an eighth; faces are half a side, and the diagonal's is zero.
    mesh = Mesh.from_arrays([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]],
                            regions=[1, 2])
    cv = control_volumes(mesh)
    assert cv.region_ids.tolist() == [1, 2]
    assert cv.volume_by_region.tolist() == [[0.125, 0.125], [0.25, 0], [0.125, 0.125],
                                            [0, 0.25]]
    assert cv.volume.tolist() == [0.25] * 4
    faces = {tuple(e): f.tolist() for e, f in zip(cv.edges.tolist(), cv.face_by_region,
                                                 strict=True)}
    assert faces == {(0, 1): [0.5, 0], (1, 2): [0.5, 0], (0, 2): [0, 0], (2, 3): [0, 0.5],
                     (0, 3): [0, 0.5]}
    assert cv.edge_region_mask[_edge_index(cv, 0, 2)].tolist() == [True, True]
    edges, length, face, region = cv.edge_rows()
    assert [(*e, r) for e, r in zip(edges.tolist(), region.tolist(), strict=True)] == [
        (0, 1, 1), (0, 2, 1), (0, 2, 2), (0, 3, 2), (1, 2, 1), (2, 3, 2)]
    assert face.tolist() == [0.5, 0, 0, 0.5, 0.5, 0.5]
    assert length[1] == length[2] == math.sqrt(2)


def test_an_equilateral_triangle_splits_in_three():
    # The circumcentre is the centroid, at height side / (2 sqrt 3) above each side.
    mesh = Mesh.from_arrays([[0, 0], [2, 0], [1, math.sqrt(3)]], [[0, 1, 2]])
    cv = control_volumes(mesh)
    assert np.allclose(cv.volume, math.sqrt(3) / 3, rtol=1e-15)
    assert np.allclose(cv.voronoi_face, 1 / math.sqrt(3), rtol=1e-15)


def test_an_obtuse_triangle_gives_a_negative_face_and_box_part():
    # Opposite the 120-degree angle the circumcentre lies outside, 1/sqrt(3) beyond the long
    # edge; the base corners' two right triangles then cancel exactly, and the apex holds
    # the whole area.
    mesh = Mesh.from_arrays([[0, 0], [2, 0], [1, 1 / math.sqrt(3)]], [[0, 1, 2]])
    cv = control_volumes(mesh)
    long_edge = _edge_index(cv, 0, 1)
    assert cv.voronoi_face[long_edge] == pytest.approx(-1 / math.sqrt(3), rel=1e-14)
    assert cv.negative_face_mask().tolist() == [e == long_edge for e in range(3)]
    assert np.allclose(cv.volume, [0, 0, 1 / math.sqrt(3)], rtol=1e-14, atol=1e-15)
    # Flatter still, the base corners' boxes go negative.
    cv = control_volumes(Mesh.from_arrays([[0, 0], [2, 0], [1, 0.2]], [[0, 1, 2]]))
    assert cv.volume[0] < 0 and cv.volume[1] < 0
    assert cv.volume.sum() == pytest.approx(0.2, rel=1e-14)


def test_corner_quads_are_the_boxes():
    geometry = read_geometry(examples.example_path("circles"))
    mesh = mesh_geometry(geometry).mesh
    cv = control_volumes(mesh)
    quads, owner, region = corner_quads(mesh)
    x, y = quads[..., 0], quads[..., 1]
    areas = 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)
    column = np.searchsorted(cv.region_ids, region)
    summed = np.zeros_like(cv.volume_by_region)
    np.add.at(summed, (owner, column), areas)
    assert np.allclose(summed, cv.volume_by_region, rtol=1e-9, atol=1e-15)
    assert len(quads) == 3 * mesh.n_triangles
    # The quads of a few vertices only: exactly theirs.
    some = [0, 7, 42]
    quads_some, owner_some, _ = corner_quads(mesh, some)
    assert sorted(set(owner_some.tolist())) == some
    assert len(quads_some) == np.isin(mesh.triangles, some).sum()
    assert (quads_some[:, 0] == mesh.points[owner_some]).all()


def test_a_mesh_with_neighbors_only_gives_the_same():
    mesh = mesh_geometry(read_geometry(examples.example_path("circles"))).mesh

    class Plain:
        points, triangles, regions = mesh.points, mesh.triangles.astype(np.int64), mesh.regions

        def neighbors(self):
            return mesh.neighbors()

    ours, plain = control_volumes(mesh), control_volumes(Plain())
    for name in ("volume_by_region", "edges", "edge_length", "face_by_region",
                 "edge_region_mask"):
        assert np.array_equal(getattr(ours, name), getattr(plain, name)), name


def test_region_ids_spread_far_apart():
    mesh = Mesh.from_arrays([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]],
                            regions=[-7, 2_000_000_000])
    cv = control_volumes(mesh)
    assert cv.region_ids.tolist() == [-7, 2_000_000_000]
    assert cv.volume_by_region[1].tolist() == [0.25, 0]


@pytest.mark.parametrize("n_regions", range(0, 11))
def test_totals_over_regions_are_numpys_sums_bit_for_bit(n_regions):
    """control_volumes adds the region columns one at a time (faster): the same bits as
    numpy's sum over each row, signed zeros included."""
    from meshcore.control_volumes import _sum_rows

    rng = np.random.default_rng(n_regions)
    by_region = rng.standard_normal((5000, n_regions)) * 10.0 ** rng.integers(
        -8, 8, (5000, n_regions))
    by_region[rng.random(by_region.shape) < 0.3] = -0.0
    by_region[rng.random(by_region.shape) < 0.2] = 0.0
    assert _sum_rows(by_region).tobytes() == by_region.sum(axis=1).tobytes()


def test_the_negative_face_mask_is_its_definition():
    mesh = mesh_geometry(read_geometry(examples.example_path("spiral")), nonobtuse=False).mesh
    cv = control_volumes(mesh)
    for rtol in (0.0, 1e-9, 1e-2):
        limit = -rtol * cv.edge_length[:, None]
        definition = (cv.edge_region_mask & (cv.face_by_region < limit)).any(axis=1)
        assert definition.any()
        np.testing.assert_array_equal(cv.negative_face_mask(rtol), definition)


def _box_volume_meshes():
    """Meshes with and without negative faces: the examples after the postprocess, without
    it, and bare triangulations; one region and several (circles, the MOSFET drawing)."""
    for name in ("spiral", "circles", "angles"):
        geometry = read_geometry(examples.example_path(name))
        yield f"{name} final", mesh_geometry(geometry, stats=False).mesh
        yield f"{name} Lepp only", mesh_geometry(geometry, stats=False, nonobtuse=False).mesh
        yield f"{name} triangulation", mesh_geometry(geometry, min_angle=0, stats=False).mesh
    mosfet = read_geometry(examples.EXAMPLES_DIR / "mosfet.dxf")
    yield "mosfet Lepp only", mesh_geometry(mosfet, stats=False, nonobtuse=False).mesh


def test_box_volumes_are_control_volumes_boxes_bit_for_bit():
    from meshcore.control_volumes import box_volumes

    seen_negative = seen_regions = False
    for name, mesh in _box_volume_meshes():
        cv = control_volumes(mesh)
        for rtol in (0.0, 1e-9, 1e-2):
            boxes = box_volumes(mesh, rtol)
            assert boxes.region_ids.tolist() == cv.region_ids.tolist(), name
            assert boxes.volume_by_region.tobytes() == cv.volume_by_region.tobytes(), name
            assert boxes.volume.tobytes() == cv.volume.tobytes(), name
            assert boxes.n_edges == len(cv.edges), name
            negative = int(cv.negative_face_mask(rtol).sum())
            assert boxes.n_negative_faces == negative, (name, rtol)
            seen_negative |= negative > 0
        seen_regions |= len(cv.region_ids) > 1
    assert seen_negative and seen_regions


@pytest.mark.nojit
def test_hand_case_without_the_jit():
    # Runs also under NUMBA_DISABLE_JIT=1 (make test), through the kernels' Python path.
    mesh = Mesh.from_arrays([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]])
    cv = control_volumes(mesh)
    assert cv.volume.tolist() == [0.25] * 4
    assert sorted(cv.voronoi_face.tolist()) == [0, 0.5, 0.5, 0.5, 0.5]


# -- tiling --------------------------------------------------------------------------------

@pytest.mark.parametrize("name", examples.example_names())
def test_boxes_tile_every_example(name):
    geometry = read_geometry(examples.example_path(name))
    mesh = mesh_geometry(geometry).mesh
    check_tiling(mesh, triangle_area(geometry))


def test_boxes_tile_the_readme_square_with_two_materials():
    angles = np.linspace(0, 2 * np.pi, 32, endpoint=False)
    circle = np.stack([0.5 + 0.3 * np.cos(angles), 0.5 + 0.3 * np.sin(angles)], axis=1)
    vertices = np.concatenate([[(0, 0), (1, 0), (1, 1), (0, 1)], circle])
    segments = [(0, 1), (1, 2), (2, 3), (3, 0)] + [(4 + i, 4 + (i + 1) % 32) for i in range(32)]
    geometry = Geometry(vertices, segments, region_points=[(0.05, 0.05), (0.5, 0.5)],
                        region_ids=[1, 2], region_max_areas=[0, 0.002])
    mesh = mesh_geometry(geometry, max_area=0.01).mesh
    cv = check_tiling(mesh, 1.0)
    assert cv.region_ids.tolist() == [1, 2]
    assert cv.volume_by_region[:, 1].sum() == pytest.approx(polygon_area(circle), rel=1e-12)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons())
def test_boxes_tile_random_polygons(case):
    geometry, area, _, _ = case
    mesh = mesh_geometry(geometry, min_angle=30, stats=False, max_points=200_000).mesh
    check_tiling(mesh, area)


# -- the exact oracle ----------------------------------------------------------------------

def small_geometry():
    """A square with a hole and a closed interface around it: three sides of everything."""
    outer = [(0, 0), (3, 0), (3, 2), (0, 2)]
    ring = [(0.7, 0.5), (2.2, 0.4), (2.4, 1.5), (0.8, 1.6)]
    hole = [(1.3, 0.9), (1.7, 0.9), (1.6, 1.1)]
    vertices = outer + ring + hole
    segments = ([(i, (i + 1) % 4) for i in range(4)] + [(4 + i, 4 + (i + 1) % 4)
                                                        for i in range(4)]
                + [(8 + i, 8 + (i + 1) % 3) for i in range(3)])
    return Geometry(vertices, segments, holes=[(1.5, 1.0)], region_points=[(0.1, 0.1)],
                    region_ids=[5])


def test_boxes_and_faces_equal_the_exact_voronoi_cells():
    mesh = mesh_geometry(small_geometry(), max_area=0.5).mesh
    assert mesh.n_vertices < 80
    assert len(set(mesh.regions.tolist())) == 2
    check_tiling(mesh, triangle_area(small_geometry()))
    check_against_exact(mesh)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons())
def test_random_polygons_equal_the_exact_voronoi_cells(case):
    geometry, _, _, _ = case
    mesh = mesh_geometry(geometry, min_angle=20, stats=False, max_points=200_000).mesh
    if mesh.n_vertices > 50:
        return  # the exact oracle is quadratic in rationals: keep it to small meshes
    # Where a vertex encroaches on a constrained edge from across a slit, its plain Voronoi
    # cell reaches across and takes from the cells there (see the next test): such meshes
    # are the box method's, not the plain Voronoi diagram's, and are left out.
    if encroachments(mesh):
        return
    check_against_exact(mesh)


def test_across_a_slit_the_box_stops_at_the_boundary():
    # A square with a thin slit cut in from the right. Vertex (1, 0.5), on the slit's lower
    # lip, lies inside the diametral circle of the upper lip's edge: its plain Voronoi cell
    # reaches across the slit into the upper part of the domain, and the cells of that
    # edge's ends lose what it gains. The box method keeps each box on its own side, so
    # there, and only there, our boxes differ from the clipped Voronoi cells.
    vertices = [(0, 0), (1, 0), (1, 0.5), (0.5, 0.48), (1, 0.55), (1, 1), (0, 1)]
    geometry = Geometry(vertices, [(i, (i + 1) % 7) for i in range(7)])
    mesh = mesh_geometry(geometry).mesh
    check_tiling(mesh, polygon_area(vertices))
    triples = encroachments(mesh)
    assert len(triples) == 1
    involved = set(triples[0])
    check_against_exact(mesh, except_vertices=involved)
    cv = control_volumes(mesh)
    cells = exact_cells(mesh.points, mesh.triangles, mesh.regions)
    differ = {v for v in range(mesh.n_vertices)
              if abs(float(cells.get((v, 0), 0)) - cv.volume[v]) > 1e-6}
    assert differ == involved


def test_the_oracle_tells_an_obtuse_boundary_apart():
    # Without the postprocess a triangle is obtuse opposite a boundary edge: its box part
    # then reaches outside the domain, which the true clipped cell does not, so the two differ.
    geometry = read_geometry(examples.example_path("spiral"))
    mesh = mesh_geometry(geometry, min_angle=0, nonobtuse=False).mesh
    cv = control_volumes(mesh)
    assert cv.negative_face_mask().any()
    with pytest.raises(AssertionError):
        check_against_exact(mesh)


# -- the command line ----------------------------------------------------------------------

def _run(capsys, *args):
    code = cli.main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _read_rows(path):
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader)
        rows = [(int(i), int(j), float(length), float(face), int(region))
                for i, j, length, face, region in reader]
    return header, rows


def test_the_command_line_writes_point_data_and_the_edge_table(tmp_path, capsys):
    # An input with interfaces between materials (the edge table lists those edges once per
    # region): the MOSFET drawing (circles' interfaces are dangling, one region).
    source = examples.EXAMPLES_DIR / "mosfet.dxf"
    out, table = tmp_path / "mosfet.vtu", tmp_path / "edges.csv"
    code, _, err = _run(capsys, "mesh", str(source), "-o", str(out), "--edges", str(table))
    assert code == 0, err
    assert "warning" not in err
    written = meshio.read(out)
    points = written.points[:, :2]
    triangles = written.cells_dict["triangle"]
    regions = written.cell_data_dict["region"]["triangle"]
    region_ids = sorted(set(regions.tolist()))
    names = {f"control_volume_region_{r}" for r in region_ids}
    assert names | {"control_volume", "vertex_marker"} == set(written.point_data)
    volume = written.point_data["control_volume"]
    assert volume.sum() == pytest.approx(triangle_area(read_geometry(source)), rel=1e-9)
    assert np.allclose(sum(written.point_data[n] for n in names), volume, rtol=1e-12)

    header, rows = _read_rows(table)
    assert header == ["i", "j", "length", "voronoi_face", "region"]
    # One row per (edge, region it borders): every mesh edge, an interface edge twice.
    borders = defaultdict(set)
    for tri, region in zip(triangles.tolist(), regions.tolist(), strict=True):
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            borders[min(a, b), max(a, b)].add(region)
    assert sorted((i, j, r) for i, j, _, _, r in rows) == sorted(
        (i, j, r) for (i, j), rs in borders.items() for r in rs)
    assert [r[:2] for r in rows] == sorted(r[:2] for r in rows)
    for i, j, length, face, _ in rows:
        assert length == pytest.approx(math.dist(points[i], points[j]), rel=1e-15)
        assert face >= -FACE_RTOL * length
    assert sum(len(rs) == 2 for rs in borders.values()) > 0
    # Per vertex and region, |e| face / 4 over its edge rows is its box, as in the .vtu.
    rebuilt = defaultdict(float)
    for i, j, length, face, region in rows:
        rebuilt[i, region] += length * face / 4
        rebuilt[j, region] += length * face / 4
    for region in region_ids:
        written_region = written.point_data[f"control_volume_region_{region}"]
        ours = np.array([rebuilt.get((v, region), 0.0) for v in range(len(points))])
        assert np.allclose(ours, written_region, rtol=1e-9, atol=1e-15)
    # An edge's rows sum to its total face, which the mesh's control volumes give.
    total = defaultdict(float)
    for i, j, _, face, _ in rows:
        total[i, j] += face
    cv = control_volumes(Mesh.from_arrays(points, triangles, regions))
    for (i, j), face in zip(cv.edges.tolist(), cv.voronoi_face.tolist(), strict=True):
        assert total[min(i, j), max(i, j)] == pytest.approx(face, rel=1e-12, abs=1e-15)


def test_without_the_postprocess_negative_faces_are_a_warning(tmp_path, capsys):
    source = examples.example_path("spiral")
    out, table = tmp_path / "spiral.vtu", tmp_path / "edges.csv"
    code, _, err = _run(capsys, "mesh", str(source), "-o", str(out), "--edges", str(table),
                        "--no-nonobtuse")
    assert code == 0
    warnings = [line for line in err.splitlines() if "negative Voronoi face" in line]
    assert len(warnings) == 1
    _, rows = _read_rows(table)
    negative = sum(face < -FACE_RTOL * length for _, _, length, face, _ in rows)
    assert f"warning: {negative} of " in warnings[0]
    assert negative > 0
    assert meshio.read(out).point_data["control_volume"].sum() == pytest.approx(
        triangle_area(read_geometry(source)), rel=1e-9)


def test_without_the_edge_table_the_warning_counts_the_same(tmp_path, capsys):
    # The command counts negative faces without the faces (box_volumes) unless --edges asks
    # for them: the same warning, and the same file.
    source = examples.example_path("spiral")
    lines, files = [], []
    for extra in ([], ["--edges", str(tmp_path / "edges.csv")]):
        out = tmp_path / f"spiral{len(extra)}.vtu"
        code, _, err = _run(capsys, "mesh", str(source), "-o", str(out), "--no-nonobtuse",
                            *extra)
        assert code == 0
        lines.append([line for line in err.splitlines() if "negative Voronoi face" in line])
        files.append(out.read_bytes())
    assert len(lines[0]) == 1 and lines[0] == lines[1]
    assert files[0] == files[1]


@pytest.mark.parametrize("name, message", [
    ("missing/edges.csv", "does not exist"),
    ("edges.txt", "must end in .csv"),
])
def test_a_bad_edge_table_path_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, name,
                                                                      message):
    out = tmp_path / "out.vtu"
    code, _, err = _run(capsys, "mesh", str(examples.example_path("strip")), "-o", str(out),
                        "--edges", str(tmp_path / name))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert list(tmp_path.rglob("*")) == []


def test_a_failed_mesh_write_leaves_no_edge_table(tmp_path, capsys, monkeypatch):
    from meshcore import io

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io, "write_mesh", fail)
    code, _, err = _run(capsys, "mesh", str(examples.example_path("strip")), "-o",
                        str(tmp_path / "out.vtu"), "--edges", str(tmp_path / "edges.csv"))
    assert code == 2 and "No space left" in err
    assert list(tmp_path.iterdir()) == []


def test_help_documents_the_edge_table(capsys):
    code, out, _ = _run(capsys, "mesh", "--help")
    assert code == 0
    text = " ".join(out.split())
    assert "--edges FILE.csv" in text and "i,j,length,voronoi_face,region" in text
