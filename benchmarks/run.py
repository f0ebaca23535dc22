"""Run every benchmarks/bench_*.py and rewrite benchmarks/RESULTS.md (``make bench``).

Each bench script runs in its own subprocess (Qt offscreen) and prints markdown; this script
puts their output under one header that records the machine, the versions and the date.
A script that fails is reported in RESULTS.md with the end of its error output, and the run
goes on. Options (--quick, --reps, --reps-1e6, --no-memory) are passed to bench_core.py;
``--only NAME`` runs the named scripts only (``--only core``), and ``--output`` writes
elsewhere than RESULTS.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

# What each bench script is called in RESULTS.md; scripts not listed use their file name.
TITLES = {
    "bench_core": "Meshing core against Triangle (bench_core.py)",
    "bench_app": "App redraw, offscreen (bench_app.py)",
    "bench_stepping": "Stepping against batch (bench_stepping.py)",
    "bench_pipeline": "The whole job against Triangle -pq30DAa (bench_pipeline.py)",
    "bench_io": "The .msh writer against meshio's (bench_io.py)",
    "bench_heal": "Healing a damaged drawing against GEOS (bench_heal.py)",
    "bench_startup": "Start-up with and without the ahead-of-time module (bench_startup.py)",
    "bench_points": "Points for the same guarantees against Triangle -pq30D (bench_points.py)",
}


def _version(module: str) -> str:
    code = (f"import importlib.metadata as m; print(m.version({module!r}))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return done.stdout.strip() or "not installed"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _git(*args: str) -> str:
    done = subprocess.run(["git", *args], capture_output=True, text=True, cwd=ROOT)
    return done.stdout.strip()


def machine() -> list[str]:
    commit = _git("rev-parse", "--short", "HEAD") or "unknown"
    dirty = _git("status", "--porcelain", "--untracked-files=no", "--", "meshcore", "app")
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return [
        f"- date: {datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}",
        f"- machine: {os.cpu_count()} logical CPUs (`nproc`), {_cpu_model()}, "
        f"{platform.system()} {platform.release()}",
        f"- load average at start: {', '.join(f'{x:.2f}' for x in load) if load else 'n/a'} "
        "(the machine is shared: times are best-of-k to damp the noise)",
        f"- python {platform.python_version()}, numpy {_version('numpy')}, "
        f"numba {_version('numba')}, triangle {_version('triangle')}",
        f"- leppmesh at commit {commit}" + (" with uncommitted changes in meshcore/ or app/"
                                            if dirty else ""),
    ]


def run_script(path: Path, args: list[str]) -> tuple[str, float, bool]:
    """Run one bench script; returns (markdown, seconds, ok)."""
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    started = time.perf_counter()
    done = subprocess.run([sys.executable, str(path), *args], capture_output=True, text=True,
                          cwd=ROOT, env=env)
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-15:])
        return (f"**Failed** (exit {done.returncode}). End of its error output:\n\n"
                f"```\n{tail}\n```", seconds, False)
    return done.stdout.strip(), seconds, True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="bench_core: the 1e5 cases only")
    parser.add_argument("--reps", type=int, help="bench_core: repetitions per case")
    parser.add_argument("--reps-1e6", type=int, help="bench_core: repetitions of 1e6 cases")
    parser.add_argument("--no-memory", action="store_true", help="bench_core: skip memory")
    parser.add_argument("--only", nargs="+", metavar="NAME",
                        help="run only these scripts (core, app, ...)")
    parser.add_argument("--output", type=Path, default=HERE / "RESULTS.md")
    args = parser.parse_args(argv)

    core_args = []
    if args.quick:
        core_args.append("--quick")
    if args.reps:
        core_args += ["--reps", str(args.reps)]
    if args.reps_1e6:
        core_args += ["--reps-1e6", str(args.reps_1e6)]
    if args.no_memory:
        core_args.append("--no-memory")

    scripts = sorted(HERE.glob("bench_*.py"), key=lambda p: (p.stem != "bench_core", p.stem))
    if args.only:
        wanted = {name if name.startswith("bench_") else f"bench_{name}" for name in args.only}
        scripts = [p for p in scripts if p.stem in wanted]
    head = machine()
    sections = []
    all_ok = True
    for path in scripts:
        sys.stderr.write(f"running {path.name}\n")
        text, seconds, ok = run_script(path, core_args if path.stem == "bench_core" else [])
        all_ok &= ok
        title = TITLES.get(path.stem, path.name)
        sections.append(f"## {title}\n\n{text}\n\n(`{path.name}` took {seconds:.0f} s in all.)")
    command = "python benchmarks/run.py" + (" " + " ".join(argv if argv is not None
                                                            else sys.argv[1:])).rstrip()
    text = "\n".join([
        "# Benchmark results",
        "",
        f"Generated by `{command}` (`make bench`); do not edit by hand.",
        "See benchmarks/README.md for what each case measures.",
        "",
        *head,
        "",
        "\n\n".join(sections),
        "",
    ])
    args.output.write_text(text)
    sys.stderr.write(f"wrote {args.output}\n")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
