"""What an inlined numba helper costs per array argument, and what a record saves
(meshcore._compile.records, the refinement loop's Work).

One compiled loop calls a small inlined helper ten million times, the helper reading ten
arrays: given as ten arguments, given one record (``work.a[k]`` read through it), and written
out in the loop (no helper). numba binds each argument of an inlined helper to a new variable
that holds a reference, taken and dropped around every call by atomic operations its pruning
cannot remove across the helper's branches; a record is one such reference, and each field
read through it takes one that dies in the same block, which the pruning removes.

Run: .venv/bin/python benchmarks/bench_records.py [calls]   (JIT; best of 5 per way)
"""

from __future__ import annotations

import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402

from meshcore._compile import FLOATS, njit, require_jit  # noqa: E402
from meshcore._compile.records import record  # noqa: E402

require_jit("the benchmark compiles numba code of its own")

NAMES = "abcdefghij"
Ten = record("Ten", [(name, FLOATS) for name in NAMES])


@njit(inline="always")
def _helper_arrays(a, b, c, d, e, f, g, h, i, j, k):
    s = 0.0
    if a[k % a.shape[0]] > 0.5:
        s += b[k % 7] + c[1]
    else:
        for q in range(2):
            s += d[q] + e[q] + f[q] + g[q] + h[q] + i[q] + j[q]
    return s


@njit(inline="always")
def _helper_record(work, k):
    s = 0.0
    if work.a[k % work.a.shape[0]] > 0.5:
        s += work.b[k % 7] + work.c[1]
    else:
        for q in range(2):
            s += (work.d[q] + work.e[q] + work.f[q] + work.g[q] + work.h[q] + work.i[q]
                  + work.j[q])
    return s


@njit
def ten_arrays(a, b, c, d, e, f, g, h, i, j, n):
    s = 0.0
    for k in range(n):
        s += _helper_arrays(a, b, c, d, e, f, g, h, i, j, k)
    return s


@njit
def one_record(a, b, c, d, e, f, g, h, i, j, n):
    work = Ten(a, b, c, d, e, f, g, h, i, j)
    s = 0.0
    for k in range(n):
        s += _helper_record(work, k)
    return s


@njit
def written_out(a, b, c, d, e, f, g, h, i, j, n):
    s = 0.0
    for k in range(n):
        t = 0.0
        if a[k % a.shape[0]] > 0.5:
            t += b[k % 7] + c[1]
        else:
            for q in range(2):
                t += d[q] + e[q] + f[q] + g[q] + h[q] + i[q] + j[q]
        s += t
    return s


def main(argv: list[str]) -> None:
    n = int(float(argv[1])) if len(argv) > 1 else 10_000_000
    arrays = [np.random.default_rng(k).random(100) for k in range(len(NAMES))]
    ways = {"ten arrays as arguments": ten_arrays, "one record": one_record,
            "written out, no helper": written_out}
    best = {}
    results = {}
    for kernel in ways.values():
        kernel(*arrays, 10)
    for _ in range(5):
        for name, kernel in ways.items():
            start = time.perf_counter()
            results[name] = kernel(*arrays, n)
            best[name] = min(best.get(name, np.inf), time.perf_counter() - start)
    if len(set(results.values())) != 1:
        raise SystemExit(f"the three ways disagree: {results}")
    print(f"Load average at the start: {', '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{n:,} calls, best of 5.\n")
    print("| helper given | ns per call | against written out |")
    print("|---|---:|---:|")
    for name, seconds in best.items():
        print(f"| {name} | {seconds / n * 1e9:.1f} | "
              f"{seconds / best['written out, no helper']:.2f}x |")


if __name__ == "__main__":
    main(sys.argv)
