"""The app benchmark runs (at a small size) and prints its tables; no timing is checked."""

import importlib.util
import pathlib


def test_bench_app_runs_small(qapp, capsys):
    path = pathlib.Path(__file__).parents[2] / "benchmarks" / "bench_app.py"
    spec = importlib.util.spec_from_file_location("bench_app", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["bench_app.py", "3000"]) == 0
    out = capsys.readouterr().out
    assert "A new mesh on screen" in out and "Stepping with a redraw" in out
    assert "Play" in out and "fresh process" in out and "Zoom and pan" in out
    rows = [line for line in out.splitlines() if line.startswith("| ") and line[2].isdigit()]
    # Two mesh sizes, a zoom and a pan on each, one stepping size, Play, the long run with
    # Back at once and once the statistics are in.
    assert len(rows) == 10
    assert "A long run in the worker thread, then Back" in out
    assert [row.split("|")[2].strip() for row in rows[2:6]] == ["zoom", "pan"] * 2
    assert int(rows[6].split("|")[2]) == 200  # the stepping table took its 200 steps
    assert "| spiral |" in out
