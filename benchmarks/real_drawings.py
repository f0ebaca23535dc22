"""Mesh every real drawing (.dxf, .svg) found under the folders given, and print a table.

Usage: ``python benchmarks/real_drawings.py [--min-angle 20] [--timeout 300] [--write] [DIR...]``

Each drawing is read (healed, as ``leppmesh mesh`` does by default) and meshed in its own
subprocess, with a time limit, so that one drawing cannot stop the others. A ``SOURCES.tsv``
in a folder (file, repository, then the commit, path in the repository and licence, or
just the path; tab-separated) names where each drawing came from. Without folders: the
drawings the repository ships (tests/data/drawings, MIT-licensed, gzipped: unpacked for
the run) and ../shared/drawings when it exists (public drawings fetched for testing whose
licence does not let us ship them). With ``--write`` the table replaces this script's
section of benchmarks/RESULTS.md.

Columns: the file, its source, the entities read, the repairs reported (warnings), the
regions (seeded faces) and holes, the triangles of the mesh, the seconds to read and mesh,
and ok or the one-line error.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
SECTION = "## Real drawings (real_drawings.py)"
SHIPPED = os.path.join(os.path.dirname(HERE), "tests", "data", "drawings")
FETCHED = os.path.join(os.path.dirname(os.path.dirname(HERE)), "shared", "drawings")


def mesh_one(path: str, min_angle: float) -> dict:
    """Read and mesh one drawing; the counts, the time, and the outcome."""
    from unittest import mock

    import meshcore
    from meshcore.errors import LeppmeshError, RepairWarning
    from meshcore.io import dxf, read_geometry, svg

    counted = {}

    def counting(original):
        def wrapper(curves, *args, **kwargs):
            counted["entities"] = len(curves)
            return original(curves, *args, **kwargs)
        return wrapper

    row = {"entities": None, "repairs": None, "regions": None, "holes": None,
           "triangles": None, "seconds": None, "outcome": "ok", "strict": ""}
    try:   # as drawn, as before the arrangement (--strict): read only
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            read_geometry(path, strict=True)
        row["strict"] = "ok"
    except LeppmeshError as error:
        row["strict"] = "refused: " + str(error).split(": ", 1)[-1][:60]
    except Exception as error:  # noqa: BLE001
        row["strict"] = f"internal error: {type(error).__name__}"
    started = time.perf_counter()
    try:
        with mock.patch.object(dxf, "geometry_from_curves",
                               counting(dxf.geometry_from_curves)), \
                mock.patch.object(svg, "geometry_from_curves",
                                  counting(svg.geometry_from_curves)), \
                warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RepairWarning)
            geometry = read_geometry(path)
        row["repairs"] = sum(issubclass(w.category, RepairWarning) for w in caught)
        row["regions"] = len(geometry.region_points)
        row["holes"] = len(geometry.holes)
        result = meshcore.mesh_geometry(geometry, min_angle=min_angle, stats=False)
        row["triangles"] = result.mesh.n_triangles
    except LeppmeshError as error:
        row["outcome"] = "error: " + str(error).replace(path, os.path.basename(path))
    except Exception as error:  # noqa: BLE001 - a bug; the table says which
        row["outcome"] = f"internal error: {type(error).__name__}: {error}"
    row["entities"] = counted.get("entities")
    row["seconds"] = round(time.perf_counter() - started, 2)
    return row


def drawings(folders: list[str]) -> list[tuple[str, str]]:
    """(path, source) of every drawing under the folders, sorted."""
    found = []
    for folder in folders:
        for directory, _, files in os.walk(folder):
            sources = {}
            listing = os.path.join(directory, "SOURCES.tsv")
            if os.path.exists(listing):
                for line in open(listing, encoding="utf-8"):
                    parts = line.rstrip("\n").split("\t")
                    if len(parts) == 3:
                        sources[parts[0]] = f"{parts[1]}:{parts[2]}"
                    elif len(parts) == 5 and parts[0] != "file":
                        sources[parts[0]] = f"{parts[1]}:{parts[3]}"
            for name in files:
                if name.lower().endswith((".dxf", ".svg", ".dxf.gz", ".svg.gz")):
                    found.append((os.path.join(directory, name), sources.get(name, "")))
    # A drawing both shipped and fetched is meshed once.
    seen = set()
    unique = []
    for path, source in sorted(found):
        name = os.path.basename(path).removesuffix(".gz")
        if name not in seen:
            seen.add(name)
            unique.append((path, source))
    return unique


def unpacked(path: str, folder: str) -> str:
    """The drawing as a file the readers take: a .gz is unpacked into ``folder``."""
    if not path.endswith(".gz"):
        return path
    target = os.path.join(folder, os.path.basename(path).removesuffix(".gz"))
    with gzip.open(path, "rb") as packed, open(target, "wb") as out:
        out.write(packed.read())
    return target


def table(rows) -> str:
    lines = ["| file | source (repository:path) | entities | repairs | regions | holes | "
             "triangles | seconds | outcome | as drawn (--strict) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|---|"]
    for path, source, row in rows:
        cells = [os.path.basename(path), source or "?"] + [
            "" if row[k] is None else f"{row[k]:,}" if isinstance(row[k], int) else str(row[k])
            for k in ("entities", "repairs", "regions", "holes", "triangles", "seconds")]
        outcome = row["outcome"].replace("|", "\\|")
        strict = row.get("strict", "").replace("|", "\\|")
        lines.append("| " + " | ".join(cells + [outcome[:160], strict]) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="*", default=[])
    parser.add_argument("--min-angle", type=float, default=20.0)
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--write", action="store_true",
                        help="replace this script's section of benchmarks/RESULTS.md")
    parser.add_argument("--one", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(mesh_one(args.one, args.min_angle)))
        return 0
    folders = args.folders or [f for f in (SHIPPED, FETCHED) if os.path.isdir(f)]
    rows = []
    scratch = tempfile.mkdtemp(prefix="real-drawings-")
    for packed, source in drawings(folders):
        path = unpacked(packed, scratch)
        started = time.perf_counter()
        try:
            done = subprocess.run([sys.executable, os.path.abspath(__file__), "--one", path,
                                   "--min-angle", str(args.min_angle)], capture_output=True,
                                  text=True, timeout=args.timeout)
            row = json.loads(done.stdout.strip().splitlines()[-1]) if done.returncode == 0 \
                else {"outcome": f"crashed: {done.stderr.strip().splitlines()[-1:]}"}
        except subprocess.TimeoutExpired:
            row = {"outcome": f"timeout after {args.timeout:g} s"}
        for key in ("entities", "repairs", "regions", "holes", "triangles"):
            row.setdefault(key, None)
        row.setdefault("seconds", round(time.perf_counter() - started, 1))
        rows.append((path, source, row))
        print(f"{os.path.basename(path)}: {row['outcome']} ({row['seconds']} s)",
              file=sys.stderr, flush=True)
    text = (f"{SECTION}\n\nEvery public drawing found, read (healed) and meshed at "
            f"{args.min_angle:g} degrees, one subprocess each (limit {args.timeout:g} s); "
            "the MIT-licensed ones ship in tests/data/drawings, the others were fetched for "
            "the run and are not in the repository (their licence is unstated or share-alike). "
            "Seconds include reading, and loading the kernels in the fresh process; the machine "
            "was shared with other jobs.\n\n" + table(rows) + "\n")
    print(text)
    if args.write:
        results = os.path.join(HERE, "RESULTS.md")
        old = open(results, encoding="utf-8").read() if os.path.exists(results) else ""
        if SECTION in old:
            before, _, rest = old.partition(SECTION)
            after = rest[rest.find("\n## "):] if "\n## " in rest else ""
            old = before.rstrip("\n") + "\n\n" + text + after
        else:
            old = old.rstrip("\n") + "\n\n" + text
        with open(results, "w", encoding="utf-8") as out:
            out.write(old)
    return 0


if __name__ == "__main__":
    sys.exit(main())
