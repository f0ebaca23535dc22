"""Generate docs/paper-comparison.md whole: the paper's Tables 1-5 beside our runs.

Every number in the document comes from a run made here, except the paper's own, which are
transcribed once below (PAPER, PAPER_TABLE5). Each of the paper's four examples (our rebuilds
in resources/examples, see build_examples.py) is meshed at 30 degrees by
:func:`meshcore.mesh_geometry`, the function ``leppmesh mesh`` calls, three ways:

- ``ours``: the default variant (``leppmesh mesh NAME.poly -o NAME.vtu``);
- ``midpoints``: the default with the paper's terminal-edge midpoints
  (``--lepp-point midpoint``), which isolates the Lepp point;
- ``paper``: the paper variant (``--variant paper``).

Each run is traced (where every point went, in which phase), its Lepp-stage mesh is classified
as the paper's Table 5 does and given the paper's bound (:func:`meshcore.quality.
postprocess_bounds`), and Triangle (-pq30, -pq30D) meshes the same geometry for context. Every
sentence that depends on a number is chosen by comparing the numbers.

The same numbers make the README's list of departures from the paper (``--readme`` prints that
block; the README holds it between ``<!-- generated:departures -->`` markers).
tests/core/test_paper_comparison.py regenerates both and fails when they differ from the
committed files. Run: ``.venv/bin/python benchmarks/paper_tables.py`` (writes the document and
the README block; ``--print`` shows the document instead).
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import sys
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

DOC = ROOT / "docs" / "paper-comparison.md"
README = ROOT / "README.md"
EXAMPLES = ROOT / "resources" / "examples"
NAMES = ("spiral", "strip", "circles", "angles")
STAGES = ("delaunay", "lepp", "final")
MIN_ANGLE = 30.0
ROWS = (("vertices", "vertices"), ("triangles", "triangles"), ("min_angle", "min. angle"),
        ("mean_min_angle", "aver. min. angle"), ("max_angle", "max. angle"),
        ("mean_max_angle", "aver. max. angle"), ("boundary_obtuse", "b-obtuse triangles"))
# The runs: key -> (mesh_geometry's options, the words the document uses, the command line).
RUNS = {
    "ours": ({}, "ours", ""),
    "midpoints": ({"lepp_point": "midpoint"}, "ours, midpoints", " --lepp-point midpoint"),
    "paper": ({"variant": "paper"}, "paper variant", " --variant paper"),
}

# The paper's Tables 1-4 (Hitschfeld and Rivara, section 6), cell by cell as printed: stage ->
# row -> text. "a - b" cells: a over the Lepp-improvable triangles, b over those with a
# boundary-constrained angle; "463 (16,4)": 16 triangles below 30 degrees made by the
# postprocess and 4 with a boundary-constrained angle.
PAPER = {
    "spiral": {
        "delaunay": ("16", "18", "2.59", "6.62", "145.53", "126.00", "8"),
        "lepp": ("130", "128", "30.53", "40.76", "111.03", "83.96", "28"),
        "final": ("158", "156", "30.53", "43.31", "112.52", "80.00", "0"),
    },
    "strip": {
        "delaunay": ("6", "6", "1.00", "4.10", "175.52", "144.80", "2"),
        "lepp": ("99", "128", "30.77", "43.53", "108.16", "83.65", "21"),
        "final": ("116", "149", "30.77", "44.72", "106.60", "81.68", "0"),
    },
    "circles": {
        "delaunay": ("100", "104", "0.84", "15.73", "172.49", "111.87", "9"),
        "lepp": ("272", "434", "30.06 - 14.99", "43.15 - 16.87", "115.17 - 129.32",
                 "79.80 - 124.87", "8"),
        "final": ("291", "463 (16,4)", "12.40 - 14.99", "42.39 - 16.87", "126.82 - 82.50",
                  "80.49 - 82.56", "0"),
    },
    "angles": {
        "delaunay": ("19", "18", "5.19", "25.91", "168.69", "105.85", "10"),
        "lepp": ("65", "80", "30.34 - 10.30", "43.34 - 20.52", "112.61 - 116.56",
                 "80.29 - 100.77", "6"),
        "final": ("77", "94 (5,4)", "17.91 - 10.30", "41.88 - 20.52", "113.62 - 90.00",
                  "80.78 - 86.32", "0"),
    },
}
PAPER_TABLE_NUMBER = {"spiral": 1, "strip": 2, "circles": 3, "angles": 4}
TITLES = {"spiral": "the right-angled spiral", "strip": "the strip with an interior interface",
          "circles": "two circles with interior interface edges",
          "angles": "the polygon with several constrained angles"}

# The paper's Table 5. Our copy of the text is garbled here; this is our reading, checked
# against the b-obtuse rows of Tables 1-4 (N_1b + N_1i + N_2b equals the Lepp-stage count):
# (N_1b, N_1i, N_2b, expected, inserted).
PAPER_TABLE5 = {
    "spiral": ("28", "0", "0", "28 (Cor. 7)", "28"),
    "strip": ("13", "8", "0", "10.5 <= N <= 21 (Cor. 10)", "17"),
    "circles": ("4", "0", "4", "20 (Prop. 3)", "19"),
    "angles": ("3", "0", "3", "16 (Prop. 3)", "12"),
}
# The cases of the postprocess in `inserted` (the rest, bad-angle and too-large, are Lepp
# insertions, in the Lepp stage or handed back to it during the postprocess).
LEPP_CASES = ("bad-angle", "too-large")


# -- the runs ------------------------------------------------------------------------------

def classify_boundary_obtuse(mesh) -> dict:
    """Count the boundary-obtuse triangles as the paper's Table 5 does.

    ``1b``: one constrained edge, on the outer boundary; ``1i``: one constrained edge, an
    interface (it has a triangle on both sides); ``2``: two constrained edges; ``3``: three.
    """
    from meshcore.quality import obtuse_corners

    markers = mesh.triangle_edge_markers()
    twins = mesh.twins.reshape(-1, 3)
    obtuse_opposite = np.roll(obtuse_corners(mesh.points, mesh.triangles), -2, axis=1)
    constrained = markers != 0
    bad = (constrained & obtuse_opposite).any(axis=1)
    n_constrained = constrained.sum(axis=1)
    edge = np.argmax(constrained & obtuse_opposite, axis=1)
    on_boundary = twins[np.arange(len(twins)), edge] < 0
    return {"1b": int((bad & (n_constrained == 1) & on_boundary).sum()),
            "1i": int((bad & (n_constrained == 1) & ~on_boundary).sum()),
            "2": int((bad & (n_constrained == 2)).sum()),
            "3": int((bad & (n_constrained == 3)).sum())}


def improvable_below(mesh, min_angle: float = MIN_ANGLE) -> int:
    """How many triangles outside the constrained set (meshcore.quality.left_alone) have an
    angle below ``min_angle``."""
    from meshcore.quality import left_alone, triangle_angles

    angles = triangle_angles(mesh.points, mesh.triangles)
    return int(((angles.min(axis=1) < min_angle) & ~left_alone(mesh, min_angle, angles)).sum())


def _bench_core():
    if "bench_core" not in sys.modules:
        spec = importlib.util.spec_from_file_location("bench_core", HERE / "bench_core.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["bench_core"] = module
        spec.loader.exec_module(module)
    return sys.modules["bench_core"]


def triangle_counts(name: str) -> dict:
    """Triangle -pq30 and -pq30D on the same geometry: vertices, b-obtuse."""
    import triangle as tr

    core = _bench_core()
    pslg = core.example_pslg(name)
    counts = {}
    for switches in ("pq30", "pq30D"):
        out = tr.triangulate(pslg.triangle_input(), switches)
        quality = core.mesh_quality(core.triangle_mesh(out))
        counts[switches] = {"vertices": len(out["vertices"]),
                            "boundary_obtuse": quality["boundary_obtuse"]}
    return counts


def run_one(geometry, options: dict) -> dict:
    """One traced run and its Lepp-stage mesh: rows, insertions, bounds, places."""
    from meshcore import mesh_geometry

    records = []
    result = mesh_geometry(geometry, min_angle=MIN_ANGLE, trace=records.append, **options)
    lepp = mesh_geometry(geometry, min_angle=MIN_ANGLE, nonobtuse=False, coarsen=False,
                         **options)
    for key in ("vertices", "triangles", "boundary_obtuse"):
        if lepp.stages["final"][key] != result.stages["lepp"][key]:
            raise RuntimeError(f"the Lepp stage alone and the Lepp stage of the whole run "
                               f"differ in {key}")
    places = {"lepp": {}, "obtuse": {}}
    for record in records:
        if record["phase"] == "coarsen":
            continue  # no point: its removals are counted apart (result.removed)
        label = (record["where"] if record["phase"] == "lepp"
                 else f"{record['case']} at {record['where']}")
        bucket = places[record["phase"]]
        bucket[label] = bucket.get(label, 0) + 1
    stages = result.stages
    # Points inserted after the Lepp stage (the coarsening's removals are counted apart).
    after_lepp = stages["final"]["vertices"] + result.removed - stages["lepp"]["vertices"]
    by_cases = sum(v for k, v in result.inserted.items() if k not in LEPP_CASES)
    return {"stages": stages, "inserted": dict(result.inserted), "bounds": result.expected,
            "classes": classify_boundary_obtuse(lepp.mesh), "places": places,
            "after_lepp": after_lepp, "by_cases": by_cases, "lepp_again": after_lepp - by_cases,
            "removed": result.removed,
            "below": improvable_below(result.mesh)}


def collect(names=NAMES) -> dict:
    """Everything the document needs, per example and run."""
    from meshcore.io import read_geometry

    data = {}
    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            geometry = read_geometry(EXAMPLES / f"{name}.poly")
        runs = {key: run_one(geometry, options) for key, (options, _, _) in RUNS.items()}
        cdt_rows = {key: run["stages"]["delaunay"] for key, run in runs.items()}
        if any(row != cdt_rows["ours"] for row in cdt_rows.values()):
            raise RuntimeError(f"{name}: the runs start from different triangulations")
        data[name] = {"runs": runs, "triangle": triangle_counts(name)}
    return data


# -- words chosen by the numbers -------------------------------------------------------------

def _than(ours: float, theirs: float, few: str = "fewer") -> str:
    """'fewer than', 'more than' or 'as many as' (``few``: 'fewer', 'smaller', 'lower')."""
    many = {"fewer": "more", "smaller": "larger", "lower": "higher"}[few]
    if ours < theirs:
        return f"{few} than"
    if ours > theirs:
        return f"{many} than"
    return "as many as" if few == "fewer" else "equal to"


def _angle(value) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def _cell(row: dict, key: str) -> str:
    constrained = row.get("constrained")
    if key in ("vertices", "boundary_obtuse"):
        return str(row[key])
    if key == "triangles":
        return f"{row[key]} ({constrained['triangles']})" if constrained else str(row[key])
    text = _angle(row.get(key))
    if constrained:
        text += " - " + _angle(constrained.get(key))
    return text


def _counts(counts: dict) -> str:
    return ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) or "none"


def _paper_int(name: str, stage: str, row: int) -> int:
    return int(PAPER[name][stage][row].split()[0])


def _paper_below(name: str) -> str:
    """The paper's final minimum angle and count of postprocess triangles below 30 degrees,
    read from its cells ("12.40 - 14.99", "463 (16,4)")."""
    final = PAPER[name]["final"]
    made = re.search(r"\((\d+),", final[1])
    count = f"{made.group(1)} below 30, " if made else ""
    return f"{count}smallest {final[2].split(' - ')[0]}"


def _series(data: dict, run: str, pick) -> str:
    return ", ".join(str(pick(data[name]["runs"][run])) for name in data)


# -- the document ----------------------------------------------------------------------------

def intro() -> str:
    commands = "; ".join(f"{words}: `leppmesh mesh NAME.poly -o NAME.vtu{flags}`"
                         for _, words, flags in RUNS.values())
    return f"""# Our meshes beside the paper's tables

Hitschfeld and Rivara, *Automatic construction of quality nonobtuse boundary Delaunay
triangulations* (TR/DCC-98-2), section 6, gives four test problems with one table each
(Tables 1-4: the mesh after the Delaunay triangulation, after the Lepp-Delaunay stage and after
the postprocess that removes boundary-obtuse angles) and a fifth table of postprocess
insertion counts. This page puts our numbers beside theirs.

**How this page is made.** `benchmarks/paper_tables.py` writes it whole; nothing here is typed
by hand except the paper's numbers, transcribed once in that script, and
`tests/core/test_paper_comparison.py` regenerates it and fails when it differs. Each example
(our rebuild, `resources/examples/NAME.poly`, see `build_examples.py`) is meshed at
{MIN_ANGLE:g} degrees three ways, by `meshcore.mesh_geometry`, the function the command line
calls: {commands}. "Ours" is the default variant; "ours, midpoints" differs from it only in the
Lepp point; the paper variant follows the paper as written, with the termination safeguards
listed in the README. Triangle (`-pq30`, `-pq30D`) meshes the same geometries for context.
Sentences that compare are chosen by the numbers they compare.

**How to read a cell.** As in the paper's Tables 3 and 4, an angle cell `a - b` gives `a` over
the Lepp-improvable triangles and `b` over the constrained set, and a triangle count `n (k)`
says `k` of the `n` are in the constrained set. Our constrained set is what
`meshcore.quality.left_alone` returns, the triangles the refinement cannot improve: those with
an angle below {MIN_ANGLE:g} degrees between two constrained edges (a boundary-constrained
angle), those with an angle below {MIN_ANGLE:g} whose shortest edge is free and joins two
vertices on the segments of one narrow input angle, and, inside input angles below 1
degree, those with an angle below {MIN_ANGLE:g} and a constrained shortest edge. The paper's
right-hand values are over "triangles with boundary constrained angles", a set it does not
define further, so the two sides of a cell may count different triangles. The paper writes
`463 (16,4)`: 16 triangles below 30 degrees made by its postprocess, 4 with a
boundary-constrained angle. "b-obtuse triangles" counts triangles with an obtuse angle
opposite a boundary or interface edge."""


def summary(data: dict) -> str:
    lines = ["## Summary", "",
             "| example | input vertices: paper / ours | CDT triangles: paper / ours | "
             "Lepp-stage vertices: paper | ours | ours, midpoints | paper variant | "
             "Triangle -pq30 | Triangle -pq30D | final vertices: paper | ours | "
             "paper variant | b-obtuse after the Lepp stage: paper | ours | paper variant |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, entry in data.items():
        runs = entry["runs"]
        cdt = runs["ours"]["stages"]["delaunay"]
        cells = [f"{PAPER[name]['delaunay'][0]} / {cdt['vertices']}",
                 f"{PAPER[name]['delaunay'][1]} / {cdt['triangles']}",
                 PAPER[name]["lepp"][0],
                 *(str(runs[k]["stages"]["lepp"]["vertices"]) for k in RUNS),
                 str(entry["triangle"]["pq30"]["vertices"]),
                 str(entry["triangle"]["pq30D"]["vertices"]), PAPER[name]["final"][0],
                 str(runs["ours"]["stages"]["final"]["vertices"]),
                 str(runs["paper"]["stages"]["final"]["vertices"]), PAPER[name]["lepp"][6],
                 str(runs["ours"]["stages"]["lepp"]["boundary_obtuse"]),
                 str(runs["paper"]["stages"]["lepp"]["boundary_obtuse"])]
        lines.append(f"| {name} (Table {PAPER_TABLE_NUMBER[name]}) | " + " | ".join(cells)
                     + " |")
    lines.append("")
    for name, entry in data.items():
        ours = entry["runs"]["ours"]["stages"]
        paper_variant = entry["runs"]["paper"]["stages"]
        lepp_paper = _paper_int(name, "lepp", 0)
        final_paper = _paper_int(name, "final", 0)
        pq30 = entry["triangle"]["pq30"]["vertices"]
        lines.append(
            f"- {name}: after the Lepp stage ours has {ours['lepp']['vertices']} vertices, "
            f"{_than(ours['lepp']['vertices'], lepp_paper)} the paper's {lepp_paper} and "
            f"{_than(ours['lepp']['vertices'], pq30)} Triangle -pq30's {pq30}; the paper "
            f"variant has {paper_variant['lepp']['vertices']}, "
            f"{_than(paper_variant['lepp']['vertices'], lepp_paper)} the paper's. The final "
            f"meshes have {ours['final']['vertices']} (ours) and "
            f"{paper_variant['final']['vertices']} (paper variant) vertices against the "
            f"paper's {final_paper}.")
    left = [name for name in data
            if data[name]["runs"]["ours"]["stages"]["lepp"]["boundary_obtuse"]]
    counts = _series(data, "ours", lambda r: r["stages"]["lepp"]["boundary_obtuse"])
    lines += ["", f"Our Lepp stage leaves boundary-obtuse triangles in {len(left)} of the "
              f"{len(data)} examples ({counts} in the order above; the paper's: "
              f"{', '.join(PAPER[n]['lepp'][6] for n in data)})."]
    return "\n".join(lines)


def rebuild_note(name: str) -> str:
    """The first paragraph of the example's builder docstring (build_examples.py)."""
    spec = importlib.util.spec_from_file_location("build_examples",
                                                  EXAMPLES / "build_examples.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    doc = getattr(module, name).__doc__
    return " ".join(doc.strip().split("\n\n")[0].split())


def stage_table(name: str, entry: dict) -> str:
    number = PAPER_TABLE_NUMBER[name]
    runs = entry["runs"]
    lines = [f"## Example {list(PAPER).index(name) + 1}: {TITLES[name]} (Table {number})", "",
             f"Our rebuild: {rebuild_note(name)} (`resources/examples/build_examples.py`, "
             f"`{name}`, says why.)", "",
             f"| Table {number} | Delaunay: paper | ours (all runs) | Lepp-Del.: paper | ours | "
             "paper variant | Final: paper | ours | paper variant |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for i, (key, label) in enumerate(ROWS):
        cells = [PAPER[name]["delaunay"][i], _cell(runs["ours"]["stages"]["delaunay"], key)]
        for stage in ("lepp", "final"):
            cells += [PAPER[name][stage][i], _cell(runs["ours"]["stages"][stage], key),
                      _cell(runs["paper"]["stages"][stage], key)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines.append("")
    for key in ("ours", "paper"):
        run = runs[key]
        lines.append(f"- {RUNS[key][1]}: the Lepp stage placed its "
                     f"{sum(run['places']['lepp'].values())} points at "
                     f"{_counts(run['places']['lepp'])}; after it, "
                     f"{_counts(run['places']['obtuse'])}.")
    lines.append(f"- Triangle on the same geometry: -pq30 {entry['triangle']['pq30']['vertices']}"
                 f" vertices (b-obtuse {entry['triangle']['pq30']['boundary_obtuse']}), -pq30D "
                 f"{entry['triangle']['pq30D']['vertices']} (b-obtuse "
                 f"{entry['triangle']['pq30D']['boundary_obtuse']}).")
    return "\n".join(lines)


def table5(data: dict) -> str:
    lines = ["## Table 5: the points the postprocess inserts", "",
             "The paper's Table 5 counts the boundary-obtuse triangles left by the Lepp stage "
             "by kind (N_1b: one boundary edge; N_1i: one interface edge; N_2b: two boundary "
             "edges with an interior smallest edge), the insertions its corollaries predict and "
             "the insertions it made. Our copy of the text is garbled in this table; the "
             "reading below is checked against the b-obtuse rows of Tables 1-4 (N_1b + N_1i + "
             "N_2b equals the Lepp-stage count in each). Beside it, for each of our variants: "
             "the same classification of our Lepp-stage mesh (1b, 1i, two constrained edges, "
             "three), the paper's bound computed for that mesh (`meshcore.quality."
             "postprocess_bounds`, also written by `--stats` under `inserted.expected`; it "
             "counts the cases the paper leaves out, 2-edge case 1 and 3-edge triangles, too), "
             "every point inserted after the Lepp stage (final vertices minus Lepp-stage "
             "vertices), of which how many the postprocess's own cases placed and how many the "
             "Lepp refinement placed when the postprocess handed triangles back to it (the "
             "default variant only), and 3 points per boundary-obtuse triangle of the "
             "Lepp-stage mesh.", "",
             "| example | paper: N_1b / N_1i / N_2b | expected | inserted | variant | "
             "Lepp stage: 1b / 1i / 2 / 3 | bound | after the Lepp stage | by the cases | by "
             "the Lepp refinement | 3 per b-obtuse | final min. angle, improvable |",
             "|---|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|"]
    for name, entry in data.items():
        p = PAPER_TABLE5[name]
        for i, key in enumerate(("ours", "paper")):
            run = entry["runs"][key]
            c = run["classes"]
            head = (f"| {name} | {p[0]} / {p[1]} / {p[2]} | {p[3]} | {p[4]} |" if i == 0
                    else "| | | | |")
            lines.append(f"{head} {RUNS[key][1]} | {c['1b']} / {c['1i']} / {c['2']} / "
                         f"{c['3']} | {run['bounds']['total']} | {run['after_lepp']} | "
                         f"{run['by_cases']} | {run['lepp_again']} | "
                         f"{3 * run['stages']['lepp']['boundary_obtuse']} | "
                         f"{_angle(run['stages']['final']['min_angle'])} |")
    lines += ["", "Issue 16 asks of the default variant that the postprocess insert no more "
              "points than the paper's bound and no more than 3 per boundary-obtuse triangle of "
              "the Lepp-stage mesh, with the improvable triangles kept at 30 degrees or more. "
              "On our rebuilds:", ""]
    met = 0
    for name, entry in data.items():
        run = entry["runs"]["ours"]
        n = run["after_lepp"]
        bound = run["bounds"]["total"]
        three = 3 * run["stages"]["lepp"]["boundary_obtuse"]
        kept = run["below"] == 0
        ok = n <= bound and n <= three and kept
        met += ok
        lines.append(
            f"- {name}: {n} points after the Lepp stage, "
            + ("within" if n <= bound else f"{n - bound} over") + f" the bound of {bound} and "
            + ("within" if n <= three else f"{n - three} over") + f" 3 per boundary-obtuse "
            f"triangle ({three}); " + (f"{run['lepp_again']} of them by the Lepp refinement "
                                       "the postprocess handed triangles back to; "
                                       if run["lepp_again"] else "")
            + ("no improvable triangle below 30 degrees at the end."
               if kept else f"{run['below']} improvable triangles below 30 degrees at the end."))
    lines += ["", f"The goal is met on {met} of the {len(data)} examples.", ""]
    for name, entry in data.items():
        ours = entry["runs"]["ours"]
        paper = entry["runs"]["paper"]
        bound = ours["bounds"]["total"]
        three = 3 * ours["stages"]["lepp"]["boundary_obtuse"]
        if ours["after_lepp"] <= min(bound, three):
            continue
        beyond = "the bound" if ours["after_lepp"] > bound else "3 per triangle"
        lines.append(
            f"On {name} the points beyond {beyond} are the Lepp refinement's: the "
            f"postprocess's own cases placed {ours['by_cases']} points ("
            + ("within" if ours["by_cases"] <= three else "over")
            + f" 3 per triangle, {three}) and the Lepp refinement {ours['lepp_again']}, "
            f"for the triangles the postprocess's points made below 30 degrees. The paper "
            f"variant, which hands nothing back, inserts "
            f"{paper['after_lepp']} points after its Lepp stage (bound {paper['bounds']['total']}) "
            f"and ends with a smallest improvable angle of "
            f"{_angle(paper['stages']['final']['min_angle'])} degrees "
            f"({paper['below']} improvable triangles below 30; the paper's "
            f"{_paper_below(name)}): what the extra points buy.")
    return "\n".join(lines)


def departures(data: dict) -> str:
    """The README's list of departures from the paper, with their measured effects."""
    def lepp(run):
        return run["stages"]["lepp"]["vertices"]

    def final(run):
        return run["stages"]["final"]["vertices"]

    def angle(run):
        return _angle(run["stages"]["final"]["min_angle"])

    names = ", ".join(data)
    table = ["| run (spiral, strip, circles, angles) | Lepp-stage vertices | final vertices | "
             "points after the Lepp stage | removed by the coarsening | final min. angle, "
             "improvable | improvable triangles below 30 at the end |",
             "|---|---|---|---|---|---|---|"]
    for key, (_, words, flags) in RUNS.items():
        table.append(f"| {words} (`{flags.strip() or 'default'}`) | {_series(data, key, lepp)} | "
                     f"{_series(data, key, final)} | "
                     f"{_series(data, key, lambda r: r['after_lepp'])} | "
                     f"{_series(data, key, lambda r: r['removed'])} | "
                     f"{_series(data, key, angle)} | "
                     f"{_series(data, key, lambda r: r['below'])} |")
    shells = _series(data, "ours", lambda r: r["places"]["lepp"].get("concentric-shell", 0))
    offcentres = _series(data, "ours", lambda r: r["places"]["lepp"].get("off-centre", 0))
    rule = {key: _series(data, key, lambda r: r["places"]["lepp"].get("boundary-edge", 0))
            for key in ("ours", "paper")}
    return "\n".join([
        f"Measured on the paper's four examples ({names}; `benchmarks/paper_tables.py`, which "
        "also writes docs/paper-comparison.md, made this block; "
        "`tests/core/test_paper_comparison.py` checks it is current):", "", *table, "",
        "- **Lepp point.** Ours inserts the centroid of the terminal quadrilateral (Rivara's "
        "later Lepp-centroid variant) for an interior terminal pair; the paper, and "
        "`--lepp-point midpoint`, the terminal edge's midpoint, except where the kept-corner "
        "rule (`refinement/lepp.py`) finds that the midpoint would leave the target's angle "
        "below the threshold as it is, in a triangle half the size: there the centroid, which "
        "ends the self-similar cycle that ran to the point cap on a ring "
        "(`tests/core/test_lepp.py`). The first two rows differ in that alone.",
        "- **Off-centres, worst first** (ours only). A target whose smallest angle is below "
        "about 15.75 degrees (at a threshold of 30) gets Ungor's off-centre, the point "
        "Triangle inserts there: on the bisector of its shortest edge, where the new corner "
        "is about 31.5 degrees, when that point lies strictly inside a triangle of its Lepp, "
        "in the diametral circle of no constrained edge of it and near no vertex; else the "
        "Lepp point. The Lepp queue is taken smallest angle first (Triangle takes its bad "
        "triangles shortest edge first; `refinement/queue.py`). Off-centres placed in the "
        f"Lepp stage: {offcentres}. On graded input they save points "
        "(benchmarks/bench_points.py, benchmarks/RESULTS.md).",
        "- **Coarsening** (ours only). When no target is left, one last step removes, in "
        "index order and again around each removal, every inserted vertex strictly inside a "
        "region without an area limit whose star can be retriangulated (a Delaunay "
        "triangulation of its link) with no angle below the threshold and no obtuse angle "
        "opposite a boundary or interface edge (`refinement/coarsen.py`; `--no-coarsen` keeps "
        "them). The fifth column counts them; the final vertices are after it.",
        "- **Small input angles, the postprocess's M, and the Lepp re-entry** (ours only, "
        "measured together with the off-centres: the second and third rows differ in these). "
        "Ours splits the "
        "segments at input angles below 60 degrees on concentric shells (points placed there "
        f"in the Lepp stage: {shells}), puts the fan's M (Figure 18) on such a shell, not at "
        "the midpoint of the smallest constrained edge (Figure 14's M is at the midpoint in "
        "both variants), and hands the triangles its "
        "postprocess pushes below the threshold back to the Lepp refinement instead of the "
        "paper's loop of 1-edge midpoints (the last column shows what that keeps).",
        "- **Figure 9's boundary rule**, as we read it (both variants): when the point planned "
        "for the terminal triangles would lie inside the diametral circle of one of their "
        "boundary or interface edges (not their shortest), that edge's midpoint goes in "
        f"instead (points so placed in the Lepp stage: ours {rule['ours']}, paper variant "
        f"{rule['paper']}). As written the rule does not end on the angles example "
        "(`tests/core/test_paper_variant.py`).",
        "- **Triangles left alone** (both variants): those with a boundary-constrained angle "
        "below the threshold, as in the paper, and those whose shortest edge spans a narrow "
        "input angle; without the second rule a 5-degree input angle runs to the point cap "
        "with midpoints in ours, and takes 1672 vertices instead of fewer than 100 in the "
        "paper variant (`tests/core/test_paper_variant.py`).",
        "- **Ties** between equal longest edges (both variants): a fixed rule (the edge the "
        "path came in by, then the lower edge index), not the paper's \"shorter path\".",
    ])


def document(data: dict) -> str:
    parts = [intro(), summary(data),
             "## The departures from the paper, measured\n\n" + departures(data)]
    parts += [stage_table(name, entry) for name, entry in data.items()]
    parts.append(table5(data))
    return "\n\n".join(parts) + "\n"


def readme_with(text: str, block: str) -> str:
    """``text`` (the README) with its departures block replaced by ``block``."""
    pattern = re.compile(r"(<!-- generated:departures -->\n).*?(<!-- end generated:departures -->)",
                         re.S)
    if not pattern.search(text):
        raise RuntimeError(f"{README} has no block <!-- generated:departures -->")
    return pattern.sub(lambda m: m.group(1) + block + "\n" + m.group(2), text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--print", action="store_true", help="print the document, write nothing")
    parser.add_argument("--readme", action="store_true",
                        help="print the README's departures block, write nothing")
    args = parser.parse_args(argv)
    data = collect()
    if args.print:
        print(document(data), end="")
        return 0
    if args.readme:
        print(departures(data))
        return 0
    DOC.write_text(document(data))
    README.write_text(readme_with(README.read_text(), departures(data)))
    sys.stderr.write(f"updated {DOC} and the departures block of {README}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
