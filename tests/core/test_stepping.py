"""Stepping through the refinement: peek, step, back, runs, and equality with batch runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from meshcheck import check_mesh, check_quality

from meshcore import Geometry, mesh_geometry, triangulate
from meshcore.cli import main
from meshcore.examples import example_path
from meshcore.io import read_geometry, read_mesh
from meshcore.refine import Refiner

PAPER_EXAMPLES = ["spiral", "strip", "circles", "angles"]


def arrays(mesh):
    """The live part of every array of a mesh."""
    n_v, n_t = mesh.n_vertices, mesh.n_triangles
    return (mesh._points[:n_v].copy(), mesh._tri[: 3 * n_t].copy(),
            mesh._twin[: 3 * n_t].copy(), mesh._marker[: 3 * n_t].copy(),
            mesh._component[:n_t].copy(), mesh._vedge[:n_v].copy(),
            mesh._vertex_marker[:n_v].copy(), mesh._vertex_apex[:n_v].copy())


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=False):
        assert x.shape == y.shape and np.array_equal(x, y)


def cdt_of(name, **kwargs):
    return triangulate(read_geometry(example_path(name)))


def test_peek_changes_nothing_and_step_does_what_peek_said():
    refiner = Refiner(cdt_of("spiral"))
    before = arrays(refiner.mesh)
    plan = refiner.peek()
    assert_same(before, arrays(refiner.mesh))
    assert plan == refiner.peek()
    assert {"step", "phase", "case", "target", "lepp", "terminal_edge", "point",
            "reason"} <= set(plan)
    assert plan["phase"] == "lepp" and plan["lepp"][0] == plan["target"]
    record = refiner.step()
    assert refiner.mesh.n_vertices == before[0].shape[0] + 1
    assert record["point"] == plan["point"]
    assert tuple(refiner.mesh.points[-1]) == plan["point"]
    for key in plan:
        assert record[key] == plan[key]
    assert record["flips"] >= 0 and record["new_triangles"]
    assert set(record["new_triangles"]) <= set(range(refiner.mesh.n_triangles))


def test_back_undoes_every_kind_of_step_exactly():
    geometry = read_geometry(example_path("angles"))
    refiner = Refiner(triangulate(geometry), min_angle=30, max_area=2.0)
    seen = set()
    while True:
        before = arrays(refiner.mesh)
        record = refiner.step()
        if record is None:
            break
        seen.add((record["case"], record["where"]))
        refiner.back()
        assert_same(before, arrays(refiner.mesh))
        assert refiner.step() == record
    kinds = {where for _, where in seen}
    cases = {case for case, _ in seen}
    assert {"centroid", "terminal-edge", "boundary-edge", "concentric-shell"} <= kinds
    assert {"bad-angle", "too-large", "1-edge"} <= cases


def test_back_all_the_way_to_the_cdt():
    cdt = cdt_of("circles")
    refiner = Refiner(cdt)
    start = arrays(refiner.mesh)
    for _ in range(300):
        refiner.step()
    while refiner.back():
        pass
    assert refiner.n_inserted == 0
    assert_same(start, arrays(refiner.mesh))
    assert not refiner.back()


@pytest.mark.parametrize("name", PAPER_EXAMPLES)
def test_a_peek_before_every_step_changes_no_step(name):
    # The app peeks after every step to show the next one. A peek at the point N of an
    # isosceles construction on one edge (circles: after its first 2-edge-isosceles M) used
    # to mark that N as placed, so the step after it skipped N and the mesh went its own way.
    batch = Refiner(cdt_of(name))
    batch.run_to_end()
    stepped = Refiner(cdt_of(name))
    while True:
        plan = stepped.peek()
        record = stepped.step()
        if record is None:
            assert plan is None
            break
        assert (record["case"], record["point"]) == (plan["case"], plan["point"])
    assert_same(arrays(batch.mesh), arrays(stepped.mesh))
    assert batch.inserted() == stepped.inserted()


@pytest.mark.parametrize("name", PAPER_EXAMPLES)
@pytest.mark.parametrize("n_steps", [1, 17, 300])
def test_stepping_then_running_equals_a_batch_run(name, n_steps):
    batch = Refiner(cdt_of(name))
    batch.run_to_end()
    stepped = Refiner(cdt_of(name))
    for _ in range(n_steps):
        if stepped.step() is None:
            break
    stepped.back()
    stepped.step()
    stepped.run_to_end()
    assert_same(arrays(batch.mesh), arrays(stepped.mesh))
    assert batch.inserted() == stepped.inserted()


def test_run_to_end_reports_progress_and_can_be_cancelled():
    cdt = triangulate(Geometry([(0, 0), (1, 0), (1, 1), (0, 1)],
                               [(0, 1), (1, 2), (2, 3), (3, 0)]))
    refiner = Refiner(cdt, min_angle=30, max_area=1e-4)
    calls = []
    refiner.run_to_end(progress=lambda n, n_v: calls.append((n, n_v)),
                       cancel=lambda: len(calls) >= 2, chunk=500)
    assert len(calls) == 2 and calls[-1][0] == 1000
    assert refiner.peek() is not None  # cancelled, work left
    refiner.run_to_end()
    assert refiner.peek() is None
    check_mesh(refiner.mesh, area=1.0)
    check_quality(refiner.mesh, 30.0, max_area=1e-4)
    batch = Refiner(cdt, min_angle=30, max_area=1e-4)
    batch.run_to_end()
    assert_same(arrays(batch.mesh), arrays(refiner.mesh))


def test_mesh_geometry_trace_sees_every_insertion():
    geometry = read_geometry(example_path("strip"))
    records = []
    result = mesh_geometry(geometry, trace=records.append)
    # Every insertion, then the coarsening's one step (which inserts nothing).
    assert len(records) == sum(result.inserted.values()) + 1
    assert records[-1]["phase"] == "coarsen" and records[-1]["point"] is None
    assert all(r["phase"] != "coarsen" for r in records[:-1])
    assert [r["step"] for r in records] == list(range(1, len(records) + 1))
    batch = mesh_geometry(geometry)
    assert np.array_equal(batch.mesh.points, result.mesh.points)


def test_command_line_trace_and_stop_after(tmp_path, capsys):
    source = str(example_path("spiral"))
    trace = tmp_path / "t.jsonl"
    assert main(["mesh", source, "-o", str(tmp_path / "full.vtu"), "--trace", str(trace),
                 "--stats", str(tmp_path / "s.json"), "-q"]) == 0
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    stats = json.loads((tmp_path / "s.json").read_text())
    counts = {k: v for k, v in stats["inserted"].items() if k != "expected"}
    # One line per insertion, then the coarsening's (no point, no target).
    *lines, last = lines
    assert len(lines) == sum(counts.values()) > 0
    for i, line in enumerate(lines, start=1):
        assert {"step", "phase", "case", "x", "y", "target", "lepp"} <= set(line)
        assert line["step"] == i and len(line["target"]) == 3 and line["lepp"] >= 1
    assert last == {"step": len(lines) + 1, "phase": "coarsen", "case": "removed", "x": None,
                    "y": None, "target": [], "lepp": 0, "where": "no-point", "flips": 0}
    assert stats["removed"] >= 0
    assert main(["mesh", source, "-o", str(tmp_path / "ten.vtu"), "--stop-after", "10",
                 "-q"]) == 0
    cdt = triangulate(read_geometry(example_path("spiral")))
    assert read_mesh(tmp_path / "ten.vtu").n_vertices == cdt.n_vertices + 10
    # The first ten points of the trace are the ten points of the stopped run.
    ten = read_mesh(tmp_path / "ten.vtu").points
    assert {(round(x, 12), round(y, 12)) for x, y in ten[cdt.n_vertices:]} == {
        (round(line["x"], 12), round(line["y"], 12)) for line in lines[:10]}
    capsys.readouterr()


def test_budgets_are_exact_across_growth_and_the_phase_change():
    geometry = read_geometry(example_path("circles"))
    refiner = Refiner(triangulate(geometry), min_angle=30, max_area=0.03)
    assert refiner.run_steps(5174) == 5174
    refiner = Refiner(triangulate(read_geometry(example_path("spiral"))))
    assert refiner.run_to_phase_end() == 112  # the Lepp stage alone
    assert refiner.peek()["phase"] == "obtuse"
    for _ in range(2):
        refiner.step()
    n = refiner.n_inserted
    refiner.back()
    assert refiner.n_inserted == n - 1


def test_obtuse_steps_come_after_the_lepp_stage_and_back_crosses_it():
    refiner = Refiner(triangulate(read_geometry(example_path("spiral"))))
    phases = []
    while (event := refiner.step()) is not None:
        phases.append(event["phase"])
    first = phases.index("obtuse")
    assert set(phases[:first]) == {"lepp"} and first == 112
    end = arrays(refiner.mesh)
    for _ in range(len(phases) - first + 3):
        refiner.back()
    assert refiner.peek()["phase"] == "lepp"
    refiner.run_to_end()
    assert_same(end, arrays(refiner.mesh))


def event_dicts(refiner, n):
    """The events of the next n steps, each read as soon as it is returned."""
    return [dict(refiner.step().items()) for _ in range(n)]


def test_events_kept_across_later_steps_stay_true():
    # Steps reuse a record buffer while no event holds it: kept events must not change.
    read_now = event_dicts(Refiner(cdt_of("circles"), max_area=0.05), 400)
    refiner = Refiner(cdt_of("circles"), max_area=0.05)
    kept = [refiner.step() for _ in range(400)]
    assert [dict(event.items()) for event in kept] == read_now
    assert [e["step"] for e in kept] == list(range(1, 401))


def test_events_too_big_for_the_step_record_are_built_whole(monkeypatch):
    # A record with room for no event at all sends every step down the slow path.
    import meshcore.refine as refine

    expected = event_dicts(Refiner(cdt_of("spiral")), 120)
    batch = Refiner(cdt_of("spiral"))
    batch.run_to_end()
    monkeypatch.setattr(refine, "RECORD_ROOM", refine.REC_PATH)
    refiner = Refiner(cdt_of("spiral"))
    assert event_dicts(refiner, 120) == expected
    plan = dict(refiner.peek().items())
    done = dict(refiner.step().items())
    assert {key: done[key] for key in plan} == plan and plan["step"] == 121
    while refiner.step() is not None:
        pass
    assert_same(arrays(batch.mesh), arrays(refiner.mesh))


def test_checkpoints_grow_apart_with_the_mesh():
    # A snapshot copies the mesh, so on a big mesh they are an eighth of its triangles
    # apart: their memory stays linear in the steps taken.
    refiner = Refiner(triangulate(Geometry([(0, 0), (1, 0), (1, 1), (0, 1)],
                                           [(0, 1), (1, 2), (2, 3), (3, 0)])),
                      min_angle=30, max_area=2e-5)
    refiner.run_steps(20000)
    n_triangles = refiner.mesh.n_triangles
    before = len(refiner._checkpoints)
    for _ in range(12000):
        refiner.step()
    taken = len(refiner._checkpoints) - before
    # Every 256 steps would be 46.
    assert 1 <= taken <= 12000 // (n_triangles // 8) + 1
    end = arrays(refiner.mesh)
    for _ in range(2):
        refiner.back()
    refiner.step()
    refiner.step()
    assert_same(end, arrays(refiner.mesh))


@pytest.mark.nojit
def test_stepping_without_jit_equals_a_batch_run():
    # Without numba the state is not packed: steps take the unpacked call.
    cdt = triangulate(Geometry([(0, 0), (4, 0), (4, 1), (0, 1)], loop_segments(4)))
    batch = Refiner(cdt, min_angle=30)
    batch.run_to_end()
    stepped = Refiner(cdt, min_angle=30)
    events = list(iter(stepped.step, None))
    assert [e["step"] for e in events] == list(range(1, batch.n_inserted + 1))
    assert events[0]["point"] == tuple(stepped.mesh.points[cdt.n_vertices])
    stepped.back()
    stepped.step()
    assert_same(arrays(batch.mesh), arrays(stepped.mesh))


def loop_segments(n):
    return [(i, (i + 1) % n) for i in range(n)]


def test_mesh_geometry_says_whether_a_stopped_run_left_work():
    geometry = read_geometry(example_path("spiral"))
    assert mesh_geometry(geometry, stop_after=10, stats=False).stopped_early
    assert not mesh_geometry(geometry, stop_after=10**6, stats=False).stopped_early
    assert not mesh_geometry(geometry, stats=False).stopped_early
    records = []
    assert mesh_geometry(geometry, stop_after=5, trace=records.append).stopped_early
    assert len(records) == 5


def test_a_refiner_without_checkpoints_still_steps_back_exactly():
    kept = Refiner(cdt_of("circles"), max_area=0.05)
    bare = Refiner(cdt_of("circles"), max_area=0.05, checkpoints=False)
    for refiner in (kept, bare):
        refiner.run_steps(300)
        for _ in range(600):
            refiner.step()
        refiner.back()
    assert len(bare._checkpoints) == 1 and len(kept._checkpoints) > 1
    assert_same(arrays(kept.mesh), arrays(bare.mesh))
    bare.run_to_end()
    kept.run_to_end()
    assert_same(arrays(kept.mesh), arrays(bare.mesh))


def test_an_event_keeps_its_point_after_later_steps_and_runs():
    # The point is read from the refiner's buffer only when asked for, so the event must keep
    # its own copy before a step, a peek or a batch run rewrites that buffer.
    cdt = triangulate(Geometry([(0, 0), (4, 0), (4, 1), (0, 1)], loop_segments(4)))
    refiner = Refiner(cdt, min_angle=30)
    first = refiner.step()
    peeked = refiner.peek()
    second = refiner.step()
    refiner.run_to_end()
    points = refiner.mesh.points
    assert first["point"] == tuple(points[first["vertex"]])
    assert second["point"] == tuple(points[second["vertex"]]) == peeked["point"]
    assert first["point"] != second["point"]


def test_step_reasons_count_the_lepp_in_words():
    """A Lepp of one triangle is "1 triangle", of more "N triangles" (not "triangle(s)")."""
    refiner = Refiner(cdt_of("spiral"))
    seen = {}
    while (record := refiner.step()) is not None and len(seen) < 2:
        if record["phase"] == "lepp":
            n = len(record["lepp"])
            seen.setdefault(n == 1, (n, record["reason"]))
    assert set(seen) == {True, False}
    for n, reason in seen.values():
        assert "triangle(s)" not in reason
        assert f"its Lepp has {n} triangle{'' if n == 1 else 's'};" in reason
