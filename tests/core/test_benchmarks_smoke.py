"""The benchmark scripts keep working: each benchmark at a tiny size, checked for correctness
only (equal counts, no exceptions). Never a timing assertion: times are the scripts' business.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"

pytest.importorskip("triangle")


def _load(name: str):
    if str(BENCH) not in sys.path:
        sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(name, module)
    spec.loader.exec_module(module)
    return sys.modules[name]


@pytest.fixture(scope="module")
def bench():
    return _load("bench_core")


def test_delaunay_small(bench):
    row = bench.bench_delaunay(1000, reps=1)
    assert row["same_count"] and row["same_edges"]
    assert row["ours_triangles"] == row["triangle_triangles"] > 0
    assert len(row["every"]["ours"]) == 1
    assert "| Delaunay" in bench.format_timing([row])


@pytest.mark.parametrize("kind, size", [("cdt-circles", "3"), ("cdt-chords", "1000")])
def test_cdt_small(bench, kind, size):
    row = bench.bench_cdt(kind, size, reps=1)
    # The CDT is unique up to cocircular ties, so the counts must agree.
    assert row["same_count"]
    assert row["ours_triangles"] > 0
    if kind == "cdt-chords":
        # Random points: no ties, so the very same edges.
        assert row["same_edges"]


def test_quality_small(bench):
    row = bench.bench_quality("0.001", reps=1)
    assert row["ours_vertices"] > 0 and row["triangle_vertices"] > 0
    assert row["ours_min_angle"] >= 30.0 - 1e-9
    assert row["triangle_d_b_obtuse"] == 0  # Triangle -D: conforming Delaunay
    assert "A = 0.001" in row["size"]
    assert "|" in bench.format_quality([row])


def test_area_switch_has_no_exponent(bench):
    assert bench.area_switch(1.6e-6) == "0.0000016"
    assert "e" not in bench.area_switch(1e-9)


def test_examples(bench):
    rows = bench.bench_examples(("strip",))
    assert rows[0]["ours_vertices"] >= rows[0]["input_vertices"]
    assert "| strip" in bench.format_examples(rows)


def test_memory_subprocess(bench):
    mem = bench.measure_rss("delaunay", "500", "ours")
    assert mem is not None and mem["peak_mb"] >= mem["baseline_mb"] > 0


def test_paper_tables_on_one_example(bench):
    tables = _load("paper_tables")
    doc = tables.document(tables.collect(("strip",)))
    assert "| vertices | 6 | 6 | 99 | 99 | 99 |" in doc
    assert "## Table 5" in doc and "## Example" in doc
    readme = "a\n<!-- generated:departures -->\nold\n<!-- end generated:departures -->\nb\n"
    assert "old" not in tables.readme_with(readme, "new")


def test_pipeline_small(tmp_path):
    """The whole-job benchmark at a tiny size: both sides mesh the same job and write a .vtu
    that meshio reads, ours with the regions and control volumes."""
    meshio = pytest.importorskip("meshio")
    pipeline = _load("bench_pipeline")
    inside = pipeline.in_process(1e-3, reps=1)
    assert inside["triangles ours"] > 0 and inside["triangles triangle"] > 0
    whole = pipeline.whole_process(1e-3, 1, tmp_path)
    assert whole["ours"] > 0 and whole["mb ours"] > 0
    ours = meshio.read(tmp_path / "ours.vtu")
    theirs = meshio.read(tmp_path / "triangle.vtu")
    assert "control_volume" in ours.point_data
    assert sorted(set(theirs.cell_data["region"][0].tolist())) == [1, 2]


def test_pipeline_peak_memory_is_each_commands_own():
    """Each command's peak RSS is its own, not the benchmark process's: Linux carries a
    parent's peak across fork and exec, which once printed one figure for both tools at
    every size. From a process grown to 200 MB, a bare interpreter must measure far less and
    one that fills 120 MB about that much."""
    pipeline = _load("bench_pipeline")
    ballast = np.ones(25_000_000)  # 200 MB, touched
    _, bare_mb = pipeline._run_measured([sys.executable, "-S", "-c", "pass"])
    _, filled_mb = pipeline._run_measured(
        [sys.executable, "-S", "-c", "block = b'x' * (120 * 2**20)"])
    assert ballast.sum() == 25_000_000
    assert bare_mb < 60
    assert 120 < filled_mb < 190


def test_msh_writer_bench_small(tmp_path):
    bench_io = _load("bench_io")
    rows = bench_io.bench(2000, reps=1, directory=tmp_path)
    assert [row["flavour"] for row in rows] == list(bench_io.FLAVOURS)
    for row in rows:
        assert row["exact"] and row["read_triangles"] == row["triangles"] > 0
    assert "| 2.2 ASCII |" in bench_io.format_rows(rows)


def test_points_bench_small():
    """The points benchmark on two small cases of its set: both tools mesh the same domain,
    both meet the guarantees (no boundary-obtuse triangle; 30 degrees away from small input
    angles), the stage split adds up, and the table has a row per case and the sum."""
    points = _load("bench_points")
    rows = points.run(only=("spiral", "12 deg triangle"))
    assert [r["case"] for r in rows] == ["spiral", "12 deg triangle + interface"]
    for r in rows:
        assert r["same_area"]
        assert r["ours"]["b_obtuse"] == 0 and r["triangle"]["b_obtuse"] == 0
        assert r["ours"]["min_angle"] >= 30.0 - 1e-9
        assert r["lepp_vertices"] + r["post_points"] - r["removed"] == r["ours"]["vertices"]
        assert r["post_own"] + r["post_reentry"] == r["post_points"]
        assert r["ratio"] == r["ours"]["vertices"] / r["triangle"]["vertices"]
    table = points.format_rows(rows)
    assert len([line for line in table.splitlines() if line.startswith("| ")]) == 1 + 2 + 1
    summary = points.summary(rows)
    assert summary["ours_vertices"] == sum(r["ours"]["vertices"] for r in rows)
    assert f"**{summary['summed_ratio']:.3f}**" in table
