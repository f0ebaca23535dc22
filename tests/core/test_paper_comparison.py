"""docs/paper-comparison.md and the README's block of departures from the paper are what
benchmarks/paper_tables.py makes from runs now (issue 16): after a change to the examples or
the meshes, rerun ``python benchmarks/paper_tables.py`` and commit what it writes."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "benchmarks" / "paper_tables.py"


def _tables():
    if "paper_tables" not in sys.modules:
        spec = importlib.util.spec_from_file_location("paper_tables", SCRIPT)
        module = importlib.util.module_from_spec(spec)
        sys.modules["paper_tables"] = module
        spec.loader.exec_module(module)
    return sys.modules["paper_tables"]


@pytest.fixture(scope="module")
def data():
    return _tables().collect()


def test_the_document_is_what_the_script_makes_now(data):
    tables = _tables()
    assert tables.DOC.read_text() == tables.document(data), (
        "docs/paper-comparison.md is stale: run python benchmarks/paper_tables.py")


def test_the_readme_holds_the_departures_the_script_makes_now(data):
    tables = _tables()
    readme = tables.README.read_text()
    assert tables.readme_with(readme, tables.departures(data)) == readme, (
        "the README's departures block is stale: run python benchmarks/paper_tables.py")


def test_comparisons_are_worded_by_the_numbers():
    than = _tables()._than
    assert than(219, 272) == "fewer than"
    assert than(272, 219) == "more than"
    assert than(99, 99) == "as many as"
    assert than(1.5, 2.0, "smaller") == "smaller than"
    assert than(2.0, 1.5, "lower") == "higher than"


def test_the_false_sentences_of_issue_16_are_gone():
    text = _tables().DOC.read_text()
    for words in ("none in three of the four", "no postprocess yet", "without shells",
                  "many more vertices than", "keep their 22.5-degree", "much larger than ours",
                  "excess over the paper"):
        assert words not in text
    readme = _tables().README.read_text()
    assert "re-making the same" not in readme
