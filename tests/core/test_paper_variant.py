"""The paper's variant (``variant="paper"``, ``--variant paper``): the same loop as ours, with
the paper's rules as written (issue 16, item 1).

Shown here: on the paper's four examples it ends and meets the paper's guarantee (no obtuse
angle opposite a boundary or interface edge, a true Delaunay triangulation); every point it
inserts, but the points N of a construction, is the midpoint of the edge it splits (terminal
edges, Figure 9's boundary edges, M of Figures 14 and 18); N and the N_j lie at |BM| from B;
the postprocess never goes back to the Lepp stage; where its rules alone would not end (Figure
9's rule as written, on the angles example) our safeguard is what ends it; and the command
line takes the option and refuses a bad value in one line.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from meshcheck import check_nonobtuse

from meshcore import Geometry
from meshcore.cdt import build_cdt
from meshcore.cli import main
from meshcore.errors import InputError, PointLimitError
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner
from meshcore.refinement.state import PAPER_RULES_ALONE, Param

PAPER_EXAMPLES = ["spiral", "strip", "circles", "angles"]
# The points of a construction placed at a distance from B, not at a midpoint.
N_CASES = {"2-edge-isosceles-N", "convergent-N"}


def _steps(refiner):
    """Every insertion of the refiner to the end, as ``(event, split edge's end points)`` (the
    coarsening's step, which splits no edge, is taken but not listed)."""
    taken = []
    while True:
        points = refiner.mesh._points
        event = refiner.peek()
        if event is None:
            break
        if event["phase"] == "coarsen":
            refiner.step()
            continue
        a, b = event["split_edge"]
        ends = (tuple(points[a]), tuple(points[b]))
        taken.append((refiner.step(), ends))
    assert refiner.step() is None
    return taken


def _is_midpoint(point, ends):
    (ax, ay), (bx, by) = ends
    return point == (0.5 * (ax + bx), 0.5 * (ay + by))


@pytest.mark.parametrize("name", PAPER_EXAMPLES)
def test_paper_variant_ends_nonobtuse_with_midpoints_and_no_lepp_after_the_postprocess(name):
    refiner = Refiner(build_cdt(read_geometry(example_path(name))), variant="paper")
    lepp_end = []
    refiner.on_lepp_done = lambda r: lepp_end.append(r.n_inserted)
    taken = _steps(refiner)
    check_nonobtuse(refiner.mesh)
    # The Lepp stage, then the postprocess only: no Lepp step after the phase change.
    assert len(lepp_end) == 1
    assert all(event["phase"] == "lepp" for event, _ in taken[:lepp_end[0]])
    for event, _ in taken[lepp_end[0]:]:
        assert event["phase"] == "obtuse" and event["case"] not in ("bad-angle", "too-large")
    for event, ends in taken:
        assert event["where"] != "concentric-shell"
        if event["case"] not in N_CASES:
            assert _is_midpoint(event["point"], ends), (event["case"], event["point"], ends)


def test_our_variant_hands_work_back_to_the_lepp_stage():
    # What the paper's variant does not do: on circles our postprocess pushes triangles
    # below 30 degrees and the Lepp stage takes them again. Figure 14's M halves the
    # smallest constrained edge in ours too (issue 16 item 4: on a shell it cost circles 57
    # points after the Lepp stage, at the midpoint 23).
    refiner = Refiner(build_cdt(read_geometry(example_path("circles"))))
    lepp_end = []
    refiner.on_lepp_done = lambda r: lepp_end.append(r.n_inserted)
    taken = _steps(refiner)
    assert len(lepp_end) == 1
    assert "lepp" in [event["phase"] for event, _ in taken[lepp_end[0]:]]
    m_points = [(event, ends) for event, ends in taken if event["case"] == "2-edge-isosceles"]
    assert m_points and all(_is_midpoint(e["point"], ends) for e, ends in m_points)


def _wedge_with_obtuse_corner():
    # B = (0, 0), A = (4, 0), C at 2.5 from B and 20 degrees up: triangle ABC has two boundary
    # edges AB (the longest) and BC, the interior smallest edge CA, and its obtuse angle at C
    # (Figure 14's case); D closes the polygon with an acute triangle ACD.
    c = (2.5 * math.cos(math.radians(20)), 2.5 * math.sin(math.radians(20)))
    return Geometry([(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), c], [(0, 1), (1, 2), (2, 3), (3, 0)])


@pytest.mark.parametrize("variant", ["improved", "paper"])
def test_isosceles_construction_m_at_the_midpoint_in_both_variants(variant):
    refiner = Refiner(build_cdt(_wedge_with_obtuse_corner()), min_angle=0.0, variant=variant)
    taken = _steps(refiner)
    check_nonobtuse(refiner.mesh)
    cases = [event["case"] for event, _ in taken]
    assert cases[:2] == ["2-edge-isosceles", "2-edge-isosceles-N"]
    (m_event, m_ends), (n_event, _) = taken[0], taken[1]
    m, n = m_event["point"], n_event["point"]
    # N on BA at |BN| = |BM|, in both variants.
    assert n[1] == 0.0
    assert math.dist(n, (0, 0)) == pytest.approx(math.dist(m, (0, 0)), rel=1e-12)
    # M halves BC (2.5 long) in both variants.
    assert _is_midpoint(m, m_ends) and math.dist(m, (0, 0)) == pytest.approx(1.25)
    if variant == "paper":
        # What the construction leaves is fixed by the 1-edge midpoint loop of Figure 14,
        # nothing else.
        assert set(cases[2:]) <= {"1-edge"}


def test_isosceles_fan_m_at_the_midpoint_of_the_shortest_interface_edge():
    # Interfaces converge on A = (0, 0), 10 degrees apart, 5 and 3 long in turn (Figure 18;
    # the geometry of test_obtuse's fan test): M halves a 3-long interface, and every
    # constrained edge at A gets its N_j at |AM| = 1.5.
    v = [(-8.0, 0.0), (0.0, 0.0), (8.0, 0.0), (8.0, 8.0), (-8.0, 8.0)]
    s = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 0)]
    for i, degrees in enumerate(range(60, 130, 10)):
        length = 5.0 if i % 2 == 0 else 3.0
        a = math.radians(degrees)
        v.append((length * math.cos(a), length * math.sin(a)))
        s.append((1, len(v) - 1))
    refiner = Refiner(build_cdt(Geometry(v, s)), min_angle=0.0, variant="paper")
    taken = _steps(refiner)
    check_nonobtuse(refiner.mesh)
    cases = [event["case"] for event, _ in taken]
    first = cases.index("convergent")
    m_event, m_ends = taken[first]
    assert _is_midpoint(m_event["point"], m_ends)
    assert math.dist(m_event["point"], (0, 0)) == pytest.approx(1.5)
    fan = [event for event, _ in taken[first + 1:]]
    fan = fan[:next((i for i, e in enumerate(fan) if e["case"] != "convergent-N"), len(fan))]
    assert len(fan) >= 3
    for event in fan:
        assert math.dist(event["point"], (0, 0)) == pytest.approx(1.5, rel=1e-12)


def test_figure9_as_written_does_not_end_on_angles_and_the_safeguard_does():
    # Our one safeguard in the paper's variant that its rules need on these examples (see
    # meshcore.refinement.lepp.plan_lepp): Figure 9's rule as written splits boundary edges
    # far from where the Lepp ended, and on angles the cascades it starts run to any cap.
    geometry = read_geometry(example_path("angles"))
    as_written = Refiner(build_cdt(geometry), variant="paper", max_points=20_000,
                         checkpoints=False)
    as_written.params[Param.PAPER] = PAPER_RULES_ALONE
    with pytest.raises(PointLimitError):
        as_written.run_to_end()
    safeguarded = Refiner(build_cdt(geometry), variant="paper", max_points=20_000,
                          checkpoints=False)
    assert safeguarded.run_to_end() < 100


def test_narrow_input_angle_needs_our_narrow_angle_rule_in_the_paper_variant():
    # Two interfaces 5 degrees apart from (2, 5) in a square. The paper leaves alone only
    # the triangles with a boundary-constrained angle; between the two interfaces the
    # triangles whose shortest edge spans the 5-degree angle are bad too, and splitting them
    # moves the problem toward the apex without end. Our rule for them (Shewchuk's: leave
    # them alone, lepp._spans_narrow_angle and lepp.in_narrow_wedge, which read the marks
    # of the narrow apex's segments in mesh._vertex_apex) is kept in the paper's variant;
    # without the marks its rules ran to the point cap, and since the kept-corner rule
    # (lepp._midpoint_keeps_bad_corner) they end, but at 1672 vertices, not fewer than 100.
    a = math.radians(5)
    geometry = Geometry([(0, 0), (10, 0), (10, 10), (0, 10), (2, 5), (8, 5),
                         (2 + 6 * math.cos(a), 5 + 6 * math.sin(a))],
                        [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (4, 6)])
    kept = Refiner(build_cdt(geometry), variant="paper", max_points=20_000)
    kept.run_to_end()
    check_nonobtuse(kept.mesh)
    assert kept.mesh.n_vertices < 100
    unmarked = Refiner(build_cdt(geometry), variant="paper", max_points=1000,
                       checkpoints=False)
    unmarked.mesh._vertex_apex[:] = -1
    with pytest.raises(PointLimitError):
        unmarked.run_to_end()


def test_variant_options_are_checked():
    mesh = build_cdt(_wedge_with_obtuse_corner())
    with pytest.raises(InputError, match="variant must be one of improved, paper"):
        Refiner(mesh, variant="papers")
    with pytest.raises(InputError, match="midpoints"):
        Refiner(mesh, variant="paper", lepp_point="centroid")
    assert Refiner(mesh, variant="paper", lepp_point="midpoint").params[Param.CENTROID] == 0
    assert Refiner(mesh, variant="paper").params[Param.CENTROID] == 0
    assert Refiner(mesh).params[Param.CENTROID] == 1 and Refiner(mesh).params[Param.PAPER] == 0


def test_command_line_variant(tmp_path, capsys):
    import json

    source = str(example_path("angles"))
    counts = {}
    for variant in ("improved", "paper"):
        stats = tmp_path / f"{variant}.json"
        assert main(["mesh", source, "-o", str(tmp_path / f"{variant}.vtu"), "--variant",
                     variant, "--stats", str(stats), "-q"]) == 0
        counts[variant] = json.loads(stats.read_text())["stages"]["lepp"]["vertices"]
    # The paper's midpoints make another mesh than our centroids.
    assert counts["improved"] != counts["paper"]
    capsys.readouterr()
    assert main(["mesh", source, "-o", str(tmp_path / "x.vtu"), "--variant", "ours"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "variant must be one of improved, paper" in err
    assert not (tmp_path / "x.vtu").exists()


def test_command_line_refuses_a_bad_variant_in_a_process(tmp_path):
    result = subprocess.run([sys.executable, "-m", "meshcore", "mesh",
                             str(example_path("angles")), "-o", str(tmp_path / "x.vtu"),
                             "--variant", "paper", "--lepp-point", "centroid"],
                            capture_output=True, text=True, timeout=120,
                            cwd=Path(__file__).resolve().parents[2])
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "midpoints" in result.stderr
    assert "Traceback" not in result.stderr
