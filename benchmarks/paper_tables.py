"""Regenerate the tables of docs/paper-comparison.md: the paper's Tables 1-5 beside ours.

For each of the paper's four examples (our rebuilt geometries in resources/examples) this runs
the command line, ``leppmesh mesh NAME.poly -o NAME.vtu --min-angle 30 --stats NAME.json -q``,
and reads the stage rows back from the statistics file; it meshes the same geometry with
Triangle (-pq30 and -pq30D) for context, and classifies the boundary-obtuse triangles left
after the Lepp stage the way the paper's Table 5 does. The paper's numbers are transcribed
below (PAPER, PAPER_TABLE5): they are the only numbers typed by hand.

The document keeps its prose; only the blocks between ``<!-- generated:KEY -->`` and
``<!-- end generated:KEY -->`` are replaced. Run: ``.venv/bin/python benchmarks/paper_tables.py``
(``--print`` shows the blocks instead of writing the document).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

DOC = ROOT / "docs" / "paper-comparison.md"
EXAMPLES = ROOT / "resources" / "examples"
NAMES = ("spiral", "strip", "circles", "angles")
STAGES = ("delaunay", "lepp", "final")
ROWS = (("vertices", "vertices"), ("triangles", "triangles"), ("min_angle", "min. angle"),
        ("mean_min_angle", "aver. min. angle"), ("max_angle", "max. angle"),
        ("mean_max_angle", "aver. max. angle"), ("boundary_obtuse", "b-obtuse triangles"))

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

# The paper's Table 5. Our copy of the text is garbled here; this is our reading, checked
# against the b-obtuse rows of Tables 1-4 (N_1b + N_1i + N_2b equals the Lepp-stage count):
# (N_1b, N_1i, N_2b, expected, inserted).
PAPER_TABLE5 = {
    "spiral": ("28", "0", "0", "28 (Cor. 7)", "28"),
    "strip": ("13", "8", "0", "10.5 <= N <= 21 (Cor. 10)", "17"),
    "circles": ("4", "0", "4", "20 (Prop. 3)", "19"),
    "angles": ("3", "0", "3", "16 (Prop. 3)", "12"),
}


def leppmesh_command() -> list[str]:
    script = Path(sys.executable).parent / "leppmesh"
    return [str(script)] if script.exists() else [sys.executable, "-m", "meshcore"]


def run_cli(name: str, workdir: Path, min_angle: float = 30.0) -> dict:
    """Mesh one example with the command line; returns its statistics file, parsed."""
    out = workdir / f"{name}.vtu"
    stats = workdir / f"{name}.json"
    cmd = [*leppmesh_command(), "mesh", str(EXAMPLES / f"{name}.poly"), "-o", str(out),
           "--min-angle", str(min_angle), "--stats", str(stats), "-q"]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr}")
    return json.loads(stats.read_text())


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


def triangle_counts(name: str) -> dict:
    """Triangle -pq30 and -pq30D on the same geometry: vertices, triangles, b-obtuse."""
    sys.path.insert(0, str(HERE))
    import triangle as tr
    from bench_core import example_pslg, mesh_quality, triangle_mesh

    pslg = example_pslg(name)
    counts = {}
    for switches in ("pq30", "pq30D"):
        out = tr.triangulate(pslg.triangle_input(), switches)
        quality = mesh_quality(triangle_mesh(out))
        counts[switches] = {"vertices": len(out["vertices"]),
                            "triangles": len(out["triangles"]),
                            "boundary_obtuse": quality["boundary_obtuse"]}
    return counts


def insertions_by_place(geometry) -> dict | None:
    """How many Lepp-stage points went where: the terminal edge's midpoint, a boundary or
    interface edge's midpoint (Figure 9's boundary rule) or a concentric shell. Runs the
    refinement step by step with a trace; None if the trace API is not available."""
    from meshcore import mesh_geometry

    records = []
    try:
        mesh_geometry(geometry, min_angle=30, trace=records.append, stats=False)
    except TypeError:
        return None
    counts = {}
    for record in records:
        where = str(record.get("where"))
        counts[where] = counts.get(where, 0) + 1
    return counts


def vertices_without_shells(geometry) -> int | None:
    """Diagnostic: our Lepp-stage vertex count with the concentric-shell splitting at small
    input angles switched off (``meshcore.refine.SHELL_ANGLE`` = 0), or None if that knob
    is gone. Without shells termination is not guaranteed; this is for the comparison only."""
    from meshcore import mesh_geometry, refine

    if not hasattr(refine, "SHELL_ANGLE"):
        return None
    saved = refine.SHELL_ANGLE
    try:
        refine.SHELL_ANGLE = 0.0
        return mesh_geometry(geometry, min_angle=30, max_points=100_000,
                             nonobtuse=False).mesh.n_vertices
    except Exception:  # noqa: BLE001 - a diagnostic: any failure just means "no number"
        return None
    finally:
        refine.SHELL_ANGLE = saved


def collect(names=NAMES) -> dict:
    """Everything the document's tables need, per example."""
    from meshcore import mesh_geometry
    from meshcore.io import read_geometry

    data = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            stats = run_cli(name, Path(tmp))
            # The same run in-process, for the classification (the CLI writes no markers of
            # its own to read back); it must agree with the CLI's counts.
            geometry = read_geometry(EXAMPLES / f"{name}.poly")
            result = mesh_geometry(geometry, min_angle=30)
            for stage in STAGES:
                for key in ("vertices", "triangles", "boundary_obtuse"):
                    if result.stages[stage][key] != stats["stages"][stage][key]:
                        raise RuntimeError(f"{name}: the CLI and the API disagree on the "
                                           f"{stage} {key}")
            data[name] = {"stages": stats["stages"], "inserted": stats["inserted"],
                          "classes": classify_boundary_obtuse(mesh_geometry(
                              geometry, min_angle=30, nonobtuse=False, stats=False).mesh),
                          "triangle": triangle_counts(name),
                          "no_shells": vertices_without_shells(geometry),
                          "where": insertions_by_place(geometry)}
    return data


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


def stage_table(name: str, entry: dict) -> str:
    """Paper and ours, stage by stage, for one example."""
    number = PAPER_TABLE_NUMBER[name]
    lines = [f"| Table {number} | Delaunay: paper | ours | Lepp-Del.: paper | ours | "
             "Final: paper | ours (= Lepp, no postprocess yet) |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for i, (key, label) in enumerate(ROWS):
        cells = []
        for stage in STAGES:
            cells += [PAPER[name][stage][i], _cell(entry["stages"][stage], key)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    tri = entry["triangle"]
    ours = entry["stages"]["lepp"]
    paper_lepp = int(PAPER[name]["lepp"][0])
    lines += [
        "",
        f"Vertices after the Lepp stage: ours {ours['vertices']}, paper {paper_lepp} "
        f"(ours/paper {ours['vertices'] / paper_lepp:.2f}); Triangle -pq30 "
        f"{tri['pq30']['vertices']} (b-obtuse {tri['pq30']['boundary_obtuse']}), "
        f"Triangle -pq30D {tri['pq30D']['vertices']} (b-obtuse "
        f"{tri['pq30D']['boundary_obtuse']}); the paper's final mesh has "
        f"{PAPER[name]['final'][0]}. In all (Lepp stage and postprocess) we inserted "
        + ", ".join(f"{v} ({k})" for k, v in entry["inserted"].items()
                    if k != "expected" and v)
        + (", placed at: " + ", ".join(f"{v} {k}" for k, v in sorted(entry["where"].items()))
           if entry.get("where") else "") + ".",
    ]
    return "\n".join(lines)


def summary_table(data: dict) -> str:
    lines = ["| example | input vertices (paper / ours) | Lepp-stage vertices paper | ours | "
             "ours/paper | ours without shells (diagnostic) | Triangle -pq30 | Triangle -pq30D | "
             "paper final | ours final | b-obtuse after Lepp: paper / ours |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, entry in data.items():
        ours = entry["stages"]
        paper = PAPER[name]
        lines.append(
            f"| {name} (Table {PAPER_TABLE_NUMBER[name]}) | {paper['delaunay'][0]} / "
            f"{ours['delaunay']['vertices']} | {paper['lepp'][0]} | {ours['lepp']['vertices']} | "
            f"{ours['lepp']['vertices'] / int(paper['lepp'][0]):.2f} | "
            f"{'n/a' if entry['no_shells'] is None else entry['no_shells']} | "
            f"{entry['triangle']['pq30']['vertices']} | "
            f"{entry['triangle']['pq30D']['vertices']} | {paper['final'][0]} | "
            f"{ours['final']['vertices']} | "
            f"{paper['lepp'][6]} / {ours['lepp']['boundary_obtuse']} |")
    return "\n".join(lines)


def table5(data: dict) -> str:
    lines = ["| example | paper N_1b | N_1i | N_2b | expected | inserted | ours after Lepp: "
             "1-edge boundary | 1-edge interface | 2-edge | 3-edge | ours inserted |",
             "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---|"]
    for name, entry in data.items():
        p = PAPER_TABLE5[name]
        c = entry["classes"]
        lines.append(f"| {name} | {p[0]} | {p[1]} | {p[2]} | {p[3]} | {p[4]} | {c['1b']} | "
                     f"{c['1i']} | {c['2']} | {c['3']} | {_postprocess_counts(entry)} |")
    return "\n".join(lines)


def _postprocess_counts(entry: dict) -> str:
    """Our postprocess insertions per case, from the statistics file (0 counts left out)."""
    lepp_cases = ("bad-angle", "too-large")
    counts = {k: v for k, v in entry["inserted"].items()
              if k not in lepp_cases and k != "expected" and v}
    total = sum(counts.values())
    expected = entry["inserted"].get("expected", {}).get("total")
    text = f"{total}" + (f" ({', '.join(f'{k} {v}' for k, v in counts.items())})"
                         if counts else "")
    return text + (f"; expected <= {expected}" if expected is not None else "")


def blocks(data: dict) -> dict[str, str]:
    out = {"summary": summary_table(data), "table5": table5(data)}
    for name, entry in data.items():
        out[name] = stage_table(name, entry)
    return out


def fill(text: str, generated: dict[str, str]) -> str:
    """Replace each generated block of ``text``; every block must be present."""
    for key, body in generated.items():
        pattern = re.compile(rf"(<!-- generated:{key} -->\n).*?(<!-- end generated:{key} -->)",
                             re.S)
        if not pattern.search(text):
            raise RuntimeError(f"{DOC} has no block <!-- generated:{key} -->")
        text = pattern.sub(lambda m, body=body: m.group(1) + body + "\n" + m.group(2), text)
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--print", action="store_true", help="print the blocks, write nothing")
    args = parser.parse_args(argv)
    generated = blocks(collect())
    if args.print:
        for key, body in generated.items():
            print(f"<!-- generated:{key} -->\n{body}\n")
        return 0
    DOC.write_text(fill(DOC.read_text(), generated))
    sys.stderr.write(f"updated {DOC}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
