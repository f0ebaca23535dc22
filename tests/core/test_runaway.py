"""Runaway refinement is impossible, and no input gives an internal error (issue 13, part 1).

Features closer than the snapping tolerance are snapped; refinement never makes an edge
shorter than it (a target whose point would is left alone and reported); an input whose
features alone need more vertices than the cap stops before refining, with one line naming
the two closest features; a cap reached in the loop names them too.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh, check_quality

from meshcore import Geometry, mesh_geometry
from meshcore.cdt import build_cdt
from meshcore.cli import main
from meshcore.errors import PointLimitError
from meshcore.geometry import snap_distance
from meshcore.io import read_mesh
from meshcore.options import SNAP_DEFAULT
from meshcore.quality import left_alone, stage_row
from meshcore.refine import VERTICES_PER_LFS_AREA, estimated_vertices


def run(*args) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, err.getvalue()


def poly_text(vertices, segments, holes=()) -> str:
    lines = [f"{len(vertices)} 2 0 0"]
    lines += [f"{i + 1} {x!r} {y!r}" for i, (x, y) in enumerate(vertices)]
    lines.append(f"{len(segments)} 0")
    lines += [f"{i + 1} {a + 1} {b + 1}" for i, (a, b) in enumerate(segments)]
    lines.append(f"{len(holes)}")
    lines += [f"{i + 1} {x!r} {y!r}" for i, (x, y) in enumerate(holes)]
    return "\n".join(lines) + "\n"


SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
LOOP = [(0, 1), (1, 2), (2, 3), (3, 0)]


def edge_lengths(mesh) -> np.ndarray:
    p, t = mesh.points, mesh.triangles
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return np.hypot(*(p[e[:, 0]] - p[e[:, 1]]).T)


def parallel_gap(gap: float) -> Geometry:
    """Two interfaces 0.8 long, ``gap`` apart: the mesh between them needs about 0.8 / gap
    vertices."""
    return Geometry(SQUARE + [(0.1, 0.5), (0.9, 0.5), (0.1, 0.5 + gap), (0.9, 0.5 + gap)],
                    LOOP + [(4, 5), (6, 7)])


def point_gap(gap: float) -> Geometry:
    """An interface whose end is ``gap`` from the boundary edge x = 1."""
    return Geometry(SQUARE + [(0.5, 0.5), (1.0 - gap, 0.3)], LOOP + [(4, 5)])


@pytest.mark.parametrize("gap", [1e-9, 1e-7])
def test_a_point_feature_above_the_tolerance_is_refined_around(gap):
    # A graded mesh around one small feature needs only about log(size / gap) rings.
    result = mesh_geometry(point_gap(gap), stats=False)
    check_mesh(result.mesh, area=1.0)
    assert result.mesh.n_vertices < 5000
    assert edge_lengths(result.mesh).min() >= snap_distance(np.array(SQUARE), SNAP_DEFAULT)


@pytest.mark.parametrize("snap", [SNAP_DEFAULT, 0.0])
def test_a_point_feature_below_the_tolerance_ends_with_a_valid_mesh(snap):
    # 1e-13 of the size: snapped onto the boundary by default; kept with snap 0, where the
    # refinement stops short of what rounding can resolve and says so.
    result = mesh_geometry(point_gap(1e-13), stats=False, snap=snap)
    check_mesh(result.mesh, area=1.0)
    kinds = {r.kind for r in result.repairs}
    if snap:
        assert "vertex-on-segment" in kinds and edge_lengths(result.mesh).min() > 1e-3
    else:
        assert "unrefinable" in kinds, [r.message for r in result.repairs]
        assert result.mesh.n_vertices < 5000


@pytest.mark.parametrize("gap", [1e-9, 1e-13])
def test_features_too_close_for_the_cap_stop_before_refining(tmp_path, gap):
    path = tmp_path / "gap.poly"
    geometry = parallel_gap(gap)
    path.write_text(poly_text(geometry.vertices.tolist(), geometry.segments.tolist()))
    output = tmp_path / "gap.vtu"
    code, err = run("mesh", str(path), "-o", str(output), "--snap", "0")
    assert code == 3, err
    lines = [line for line in err.splitlines() if line.startswith("leppmesh:")
             and "%" not in line]
    assert len(lines) == 1, err
    line = lines[0]
    # The two features, by input number and line, how close, and where.
    assert "vertex 4 (line 6) and vertex 6 (line 8)" in line, line
    assert f"{gap:.3g} apart at (0.1, 0.5)" in line and "--max-points" in line, line
    # Stopped before refining: what was written is the triangulation itself.
    mesh = read_mesh(output)
    assert mesh.n_vertices == build_cdt(geometry, snap=0).n_vertices
    check_mesh(mesh)


def corner_gaps(gap: float) -> Geometry:
    """A unit square drawn as four lines whose ends stop ``gap`` short of the corners, the
    gaps closed by short segments (as healing a drawing closes them): every corner of the
    triangulation's two big triangles has a feature ``gap`` small, each its own."""
    corners = [(0.0, 0.0), (1.0 - gap, 0.0), (1.0, 0.0), (1.0, 1.0 - gap), (1.0, 1.0),
               (gap, 1.0), (0.0, 1.0), (0.0, gap)]
    return Geometry(corners, [(i, (i + 1) % 8) for i in range(8)])


def near_parallel(gap: float) -> Geometry:
    """A segment whose two ends are ``gap`` / 2 and ``gap`` above another segment: a sliver
    0.4 long that does not run parallel."""
    return Geometry(SQUARE + [(0.1, 0.5), (0.9, 0.5), (0.9, 0.5 + gap), (0.5, 0.5 + gap / 2)],
                    LOOP + [(4, 5), (6, 7)])


def test_the_estimate_stays_below_what_refinement_makes():
    # The up-front refusal only fires when the cap cannot hold the mesh: the estimate is a
    # fraction of the real count on these inputs, slivers (parallel or not) and isolated
    # small features alike (these the loosest: 1/50 of the count for the corner gaps of 1e-9,
    # where slivers are about 1/15).
    for geometry in (parallel_gap(1e-2), parallel_gap(1e-3), point_gap(1e-6),
                     near_parallel(1e-3), corner_gaps(2e-5), corner_gaps(1e-9)):
        cdt = build_cdt(geometry, snap=0)
        real = mesh_geometry(geometry, stats=False, snap=0).mesh.n_vertices
        assert estimated_vertices(cdt) < real
        assert estimated_vertices(cdt) > 0.05 * VERTICES_PER_LFS_AREA * real


def test_separate_small_features_cost_their_logarithm_not_the_area_between():
    # Four gaps of 2e-5 at the corners of a unit square: a graded mesh needs a couple of
    # hundred vertices, and the estimate grows only with log(1 / gap): gaps 1e5 times
    # smaller, not 1e10 times the estimate (as interpolating the corners' feature sizes
    # across the square made it: 3e8 vertices asked for at 2e-5) but not 3 times.
    small, tiny = (estimated_vertices(build_cdt(corner_gaps(gap), snap=0))
                   for gap in (2e-5, 2e-10))
    assert small < 100 and small < tiny < 3 * small
    result = mesh_geometry(corner_gaps(2e-5), stats=False)
    check_mesh(result.mesh, area=1.0)
    assert result.mesh.n_vertices < 1000


def test_a_sliver_costs_its_length_over_its_width():
    # Two segments 0.8 long, gap apart, need about 0.8 / gap vertices: the estimate follows
    # 1 / gap, parallel or not.
    for make in (parallel_gap, near_parallel):
        coarse, fine = (estimated_vertices(build_cdt(make(gap), snap=0)) for gap in (1e-4, 1e-6))
        assert 50 < fine / coarse < 200, (make.__name__, coarse, fine)


def narrow_angle(pieces: bool) -> Geometry:
    """Two segments from one vertex, ending 1e-9 apart; with ``pieces``, one of them drawn as
    three collinear segments."""
    vertices = SQUARE + [(0.1, 0.5), (0.9, 0.5), (0.9, 0.5 + 1e-9), (0.3, 0.5), (0.6, 0.5)]
    if pieces:
        return Geometry(vertices, LOOP + [(4, 7), (7, 8), (8, 5), (4, 6)])
    return Geometry(vertices[:7], LOOP + [(4, 5), (4, 6)])


def test_a_narrow_angle_is_no_sliver_but_its_input_vertices_make_one():
    # Refinement leaves thin triangles in a narrow input angle (the vertices it puts on the
    # two segments are marked with their apex, see refinement.lepp.needs_work): a few hundred
    # vertices, and the estimate does not count the angle as a sliver.
    geometry = narrow_angle(pieces=False)
    mesh = mesh_geometry(geometry, stats=False, snap=0).mesh
    check_mesh(mesh, area=1.0)
    assert estimated_vertices(build_cdt(geometry, snap=0)) < mesh.n_vertices < 2000
    # Input vertices on one segment are features of their own, 2.5e-10 and 6e-10 from the
    # other: the angle between them is refined (run, it reaches the cap of 2e7 after about
    # 100 s here), and the estimate refuses it before refining, naming them.
    geometry = narrow_angle(pieces=True)
    with pytest.raises(PointLimitError) as caught:
        mesh_geometry(geometry, stats=False, snap=0)
    message = str(caught.value)
    assert "features need at least about" in message and "point cap of 20000000" in message
    assert "vertex 7 and segment 7 are only 2.5e-10 apart at (0.3, 0.5)" in message, message
    assert caught.value.mesh.n_vertices == build_cdt(geometry, snap=0).n_vertices


def fan(gap: float) -> Geometry:
    """Two segments from (0.1, 0.5) ending ``gap`` apart on the boundary edge x = 1: an input
    angle of about gap / 0.9, closed by a boundary edge ``gap`` long."""
    return Geometry(SQUARE + [(0.1, 0.5), (1.0, 0.5), (1.0, 0.5 + gap)], LOOP + [(4, 5), (4, 6)])


def corner_segment(gap: float) -> Geometry:
    """The unit square with its diagonal from (0, 0) and a segment from (0, 0) ending ``gap``
    above the diagonal at x = 0.9: an input angle of about gap / 1.8, open at its far end."""
    return Geometry(SQUARE + [(0.9, 0.9 + gap)], LOOP + [(0, 2), (0, 4)])


def wedge_repairs(result) -> list[str]:
    return [r.message for r in result.repairs if r.kind == "narrow-angle"]


@pytest.mark.parametrize("nonobtuse", [True, False])
def test_a_narrow_angle_closed_by_a_short_boundary_edge_is_left_alone(nonobtuse):
    # The triangle between the closing edge (1e-14 long, constrained, its shortest) and a
    # vertex on one segment was a target whose every refinement made another one like it:
    # the run went to every cap tried (1e6 vertices). Now it is left alone, and reported.
    # (The angle is too thin to split its segments in floating point where the Lepp paths
    # of two triangles outside it end: those are left unrefined, and reported too.)
    result = mesh_geometry(fan(1e-14), stats=False, snap=0, nonobtuse=nonobtuse)
    check_mesh(result.mesh, area=1.0)
    assert result.mesh.n_vertices < 200
    assert wedge_repairs(result), [r.message for r in result.repairs]
    assert {r.kind for r in result.repairs} >= {"narrow-angle", "unrefinable"}


@pytest.mark.parametrize("gap", [1e-4, 1e-6])
def test_a_narrow_angle_open_at_its_end_takes_no_postprocess_runaway(gap):
    # The postprocess split the segments of the angle wherever a triangle between them was
    # obtuse, about one vertex per width of the angle: 113,078 vertices at 1e-4 (32,936 of
    # them its insertions), over 3e6 at 1e-6. It leaves triangles inside angles below
    # refinement.lepp.WEDGE_DEGREES alone now; the Lepp stage alone made 221 at 1e-4.
    result = mesh_geometry(corner_segment(gap), stats=False)
    check_mesh(result.mesh, area=1.0)
    check_quality(result.mesh, 30.0)
    lepp_only = mesh_geometry(corner_segment(gap), stats=False, nonobtuse=False).mesh
    assert result.mesh.n_vertices < lepp_only.n_vertices + 50 < 1000
    assert result.inserted["interface"] < 10
    assert wedge_repairs(result), [r.message for r in result.repairs]
    # The statistics count the triangles left inside the angle as left alone.
    row = stage_row(result.mesh, 30.0)
    stuck = left_alone(result.mesh, 30.0)
    assert row["constrained"]["triangles"] == np.count_nonzero(stuck) > 0
    assert row["min_angle"] >= 30.0


def test_a_narrow_angle_is_protected_from_the_postprocess_without_an_angle_threshold():
    # With --min-angle 0 and an area limit the postprocess still runs: it made 36,374
    # vertices on the corner segment at 1e-4 (36,269 its own insertions) before angles
    # below refinement.lepp.WEDGE_DEGREES counted as narrow whatever the threshold.
    geometry = corner_segment(1e-4)
    result = mesh_geometry(geometry, stats=False, min_angle=0, max_area=0.01)
    check_mesh(result.mesh, area=1.0)
    assert result.mesh.n_vertices < 1000 and result.inserted["interface"] < 10
    assert wedge_repairs(result), [r.message for r in result.repairs]


# A single-triangle domain with an angle of about 1.25e-10 rad at (1, 4), two sides 3.2 long
# and the closing edge 4e-10 long, its segments written twice, and region seeds outside it
# (found by fuzzing the command line: it ran to the cap, 2e5 here, with the default snap).
SLIVER = """3 2 0 1
1 1 7.205446075446222 0
2 1 4 0
3 1.0000000004010887 7.2054460763440495 0
6 1
1 2 1 3
2 1 3 2
3 3 2 3
4 1 2 1
5 1 3 0
6 3 2 1
0
2
1 9.078790919708657 2.7280627453505026 3 0.01
2 8.065884002697064 9.844044005571638 1 1e-9
"""


def mesh_poly_text(text: str, tmp_path, max_points: int) -> tuple[int, str, object]:
    """``leppmesh mesh`` on a .poly holding ``text``: (exit code, stderr, output path)."""
    source = tmp_path / "input.poly"
    source.write_text(text)
    output = tmp_path / "output.vtu"
    code, err = run("mesh", str(source), "-o", str(output), "--max-points", str(max_points))
    return code, err, output


def test_a_sliver_domain_with_the_default_snap_ends_and_says_what_it_left(tmp_path):
    code, err, output = mesh_poly_text(SLIVER, tmp_path, 200000)
    assert code == 0, err
    assert "inside input angles narrower than 1 degree" in err, err
    assert "internal error" not in err and "Traceback" not in err, err
    mesh = read_mesh(output)
    check_mesh(mesh)
    assert mesh.n_vertices < 1000


def wedge_between_apexes(width: float) -> Geometry:
    """A closed sliver (0, 0) - (1, 0) - (0, width) inside a square, its angle at (1, 0)
    about ``width`` rad, and two dangling segments making an angle of about 8.5 degrees at
    (0, 0): both ends of the sliver's long side are apexes of narrow input angles."""
    points = [(-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0),
              (0.0, 0.0), (1.0, 0.0), (0.0, width), (-1.0, -0.05), (-1.0, -0.2)]
    return Geometry(points, LOOP + [(4, 5), (5, 6), (6, 4), (4, 7), (4, 8)])


@pytest.mark.parametrize("width", [1e-8, 1e-5])
def test_a_narrow_angle_whose_far_end_is_another_apex_is_left_alone(width):
    # The points on a segment between two apex vertices took the apex of whichever end the
    # half-edge started from, so the vertices along the sliver had two owners and no
    # triangle inside it counted as inside a narrow angle: the refinement crawled along it
    # one width at a time, to the cap (2e5 here, at both widths; the fuzzed CRAWL below made
    # 3.2 million vertices in ten minutes). The segment now belongs to the end where its
    # narrow wedge is: about 600 vertices.
    result = mesh_geometry(wedge_between_apexes(width), stats=False, max_points=200_000)
    check_mesh(result.mesh)
    assert result.mesh.n_vertices < 2000, result.mesh.n_vertices
    assert wedge_repairs(result), [r.message for r in result.repairs]


# Found by fuzzing the command line: a sliver of about 7.5e-10 rad at (4, 4.54207) closed by
# an edge 8.2e-10 long (above the snapping distance) whose ends are apexes of other, wider
# angles; it ran to the point cap at any cap tried (3.2 million vertices after ten minutes).
CRAWL = """8 2 0 1
1 0 0 0
2 3 4.963442455721909 0
3 1 2.288967398686794 0
4 0 2 0
5 3.0000000000488094 4.9634424565427055 0
6 4 4.542072977150051 0
7 7.787741481911669e-13 2.000000000000083 0
8 3.0 4.963442455721909 0
10 1
1 3 2 0
2 2 6 3
3 6 5 2
4 5 1 0
5 1 7 0
6 7 3 2
7 8 2 3
8 3 1 3
9 3 3 0
10 7 6 3
0
1
1 5.52174190416237 6.644576915969979 1 0.01
"""


def test_a_fuzzed_sliver_between_two_apexes_ends_below_the_cap(tmp_path):
    code, err, output = mesh_poly_text(CRAWL, tmp_path, 50000)
    assert code == 0, err
    assert "inside input angles narrower than 1 degree" in err, err
    mesh = read_mesh(output)
    check_mesh(mesh)
    assert mesh.n_vertices < 2000, mesh.n_vertices


# -- damaged geometry, thrown at the command line ---------------------------------------------


def ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


@st.composite
def damaged(draw):
    """A polygon with a few kinds of damage: near-coincident points, points a few ulps onto
    segments or onto each other, crossing segments, collinear overlaps, tiny features."""
    n = draw(st.integers(3, 7))
    angles = sorted(draw(st.lists(st.floats(0, 2 * math.pi), min_size=n, max_size=n,
                                  unique=True)))
    radii = draw(st.lists(st.floats(0.5, 1.0), min_size=n, max_size=n))
    vertices = [(r * math.cos(a), r * math.sin(a)) for a, r in zip(angles, radii, strict=True)]
    segments = [(i, (i + 1) % n) for i in range(n)]
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["near-point", "ulp-on-segment", "ulp-on-point",
                                     "crossing", "overlap", "tiny-loop", "duplicate"]))
        m = len(vertices)
        if kind == "near-point":
            base = vertices[draw(st.integers(0, m - 1))]
            scale = 10.0 ** -draw(st.integers(7, 16))
            vertices.append((base[0] + scale * draw(st.floats(-1, 1)),
                             base[1] + scale * draw(st.floats(-1, 1))))
            segments.append((m, draw(st.integers(0, m - 1))))
        elif kind in ("ulp-on-segment", "overlap"):
            a, b = segments[draw(st.integers(0, len(segments) - 1))]
            pa, pb = vertices[a], vertices[b]
            for _ in range(2 if kind == "overlap" else 1):
                t = draw(st.floats(0.05, 0.95))
                vertices.append((ulps(pa[0] + t * (pb[0] - pa[0]), draw(st.integers(-3, 3))),
                                 ulps(pa[1] + t * (pb[1] - pa[1]), draw(st.integers(-3, 3)))))
            if kind == "overlap":
                segments.append((m, m + 1))
            else:
                segments.append((m, draw(st.integers(0, m - 1))))
        elif kind == "ulp-on-point":
            base = vertices[draw(st.integers(0, m - 1))]
            vertices.append((ulps(base[0], draw(st.integers(-3, 3))),
                             ulps(base[1], draw(st.integers(-3, 3)))))
            segments.append((m, draw(st.integers(0, m - 1))))
        elif kind == "crossing":
            for _ in range(2):
                vertices.append((draw(st.floats(-1.2, 1.2)), draw(st.floats(-1.2, 1.2))))
            segments.append((m, m + 1))
        elif kind == "tiny-loop":
            cx, cy = draw(st.floats(-0.5, 0.5)), draw(st.floats(-0.5, 0.5))
            size = 10.0 ** -draw(st.integers(6, 15))
            vertices += [(cx, cy), (cx + size, cy), (cx, cy + size)]
            segments += [(m, m + 1), (m + 1, m + 2), (m + 2, m)]
        else:
            segments.append(segments[draw(st.integers(0, len(segments) - 1))])
    # Segments joining a vertex to itself are refused by the reader (exit 2): keep some.
    return vertices, segments


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(geometry=damaged(), snap=st.sampled_from([None, "0", "1e-6"]),
       options=st.sampled_from([[], ["--min-angle", "0"], ["--no-nonobtuse"]]))
def test_damaged_geometry_never_gives_an_internal_error(geometry, snap, options):
    vertices, segments = geometry
    with tempfile.TemporaryDirectory() as directory:
        source = os.path.join(directory, "damaged.poly")
        output = os.path.join(directory, "out.vtu")
        with open(source, "w") as f:
            f.write(poly_text(vertices, segments))
        args = ["mesh", source, "-o", output, "--max-points", "1500", *options]
        if snap is not None:
            args += ["--snap", snap]
        code, err = run(*args)
        assert code in (0, 2, 3), err
        assert "Traceback" not in err and "internal error" not in err, err
        if code in (0, 3):
            mesh = read_mesh(output)
            check_mesh(mesh)
            if snap is None:
                # No repair nor refinement made an edge shorter than the tolerance (the
                # input's own vertices are all at least that far apart once snapped).
                tol = snap_distance(np.array(vertices), SNAP_DEFAULT)
                assert edge_lengths(mesh).min() >= tol
        else:
            assert not os.path.exists(output)
