"""What the ahead-of-time module buys: a command's start-up and the app's first step, with the
AOT module and with numba's cache only. Prints markdown.

Each case runs as a fresh process, the way a user starts it: ``leppmesh mesh`` on a bundled
example (``python -m meshcore``), and the app's first step (``leppmesh gui --example spiral
--steps 1 --screenshot``, offscreen, which is how tests/core/test_install.py checks it). Every
case runs once untimed in each mode first (so that numba's cache is warm: a run that still
compiles says so on stderr and fails the script), then ``--runs`` times with the modes
alternating; each run's wall time and CPU time (user + system, the process and its children,
from ``getrusage``) are kept, and the table shows the median and the smallest. ``LEPPMESH_AOT=0``
is the numba-cache-only mode; the AOT mode needs a fresh ``meshcore._aot`` (``python -m
meshcore._compile.aot``), and the script stops when it is missing or stale.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "resources" / "examples"
NOTICE = "compiling the numba kernels"
MODES = {"AOT module": "1", "numba cache only": "0"}


def _environment(aot: str) -> dict:
    environment = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    path = [str(ROOT), environment.get("PYTHONPATH", "")]
    environment.update(PYTHONPATH=os.pathsep.join(filter(None, path)), LEPPMESH_AOT=aot,
                       LEPPMESH_COMPILE_NOTICE="1", QT_QPA_PLATFORM="offscreen")
    return environment


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_once(command: list[str], aot: str, cwd: Path) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of one run of ``command``."""
    cpu = _children_cpu()
    started = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=_environment(aot), capture_output=True,
                          text=True, timeout=900)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr[-3000:]}")
    if NOTICE in done.stderr:
        raise SystemExit(f"{' '.join(command)} compiled kernels: numba's cache is cold "
                         f"(run the warm-up, python -m meshcore._compile.warmup)")
    return wall, _children_cpu() - cpu


def check_mode(aot: str, expected: str) -> None:
    code = "from meshcore import _compile; print(_compile.mode())"
    done = subprocess.run([sys.executable, "-c", code], env=_environment(aot),
                          capture_output=True, text=True, timeout=300)
    if done.stdout.strip() != expected:
        raise SystemExit(f"LEPPMESH_AOT={aot} runs on {done.stdout.strip() or done.stderr!r}, "
                         f"not {expected!r}: build the AOT module (python -m "
                         f"meshcore._compile.aot)")


def cases(example: str, app: bool) -> dict[str, list[str]]:
    mesh = [sys.executable, "-m", "meshcore", "mesh", str(EXAMPLES / f"{example}.poly"),
            "-o", "out.vtu", "--stats", "out.json"]
    found = {f"`leppmesh mesh {example}.poly -o out.vtu --stats out.json`": mesh}
    if app:
        found["app's first step: `leppmesh gui --example spiral --steps 1 --screenshot`"] = [
            sys.executable, "-m", "meshcore", "gui", "--example", "spiral", "--steps", "1",
            "--screenshot", "first-step.png"]
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=7, help="timed runs per case and mode")
    parser.add_argument("--examples", nargs="+", default=["spiral", "circles"])
    parser.add_argument("--no-app", action="store_true", help="skip the app's first step")
    args = parser.parse_args()
    check_mode("1", "aot")
    check_mode("0", "jit")
    all_cases = {}
    for index, example in enumerate(args.examples):
        all_cases.update(cases(example, app=not args.no_app and index == 0))
    results = {}
    with tempfile.TemporaryDirectory(prefix="leppmesh-startup-") as directory:
        cwd = Path(directory)
        for name, command in all_cases.items():
            for aot in MODES.values():
                run_once(command, aot, cwd)
            times = {mode: [] for mode in MODES}
            for _ in range(args.runs):
                for mode, aot in MODES.items():
                    times[mode].append(run_once(command, aot, cwd))
            results[name] = times
    load = os.getloadavg()
    print(f"{args.runs} runs per case and mode, alternating, after one untimed run each "
          f"(numba's cache warm); load average at the end {load[0]:.2f}, {load[1]:.2f}, "
          f"{load[2]:.2f} (2 cores, shared). Wall and CPU (user + system) seconds of the whole "
          "process: median (smallest).\n")
    print("| command | mode | wall (s) | CPU (s) | AOT saves, wall / CPU (s, medians) |")
    print("|---|---|---:|---:|---:|")
    for name, times in results.items():
        medians = {}
        for mode, runs in times.items():
            walls, cpus = [w for w, _ in runs], [c for _, c in runs]
            medians[mode] = (statistics.median(walls), statistics.median(cpus))
            saved = ""
            if mode != "AOT module":
                wall_saved = medians[mode][0] - medians["AOT module"][0]
                cpu_saved = medians[mode][1] - medians["AOT module"][1]
                saved = f"{wall_saved:.2f} / {cpu_saved:.2f}"
            print(f"| {name} | {mode} | {medians[mode][0]:.2f} ({min(walls):.2f}) | "
                  f"{medians[mode][1]:.2f} ({min(cpus):.2f}) | {saved} |")


if __name__ == "__main__":
    main()
