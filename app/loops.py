"""Chaining the rim edges of a triangle set into closed loops, for drawing (app/paths.py).

In a module of its own, without Qt, so that the build (setup.py) can compile its kernel into
numba's cache with the others: the app's first step then loads it instead of compiling it.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _chain_loops(a, b, offsets, out_edges):
    """Chain directed edges a[i] -> b[i] into closed loops (every vertex has as many edges in
    as out, as on the rim of a set of consistently oriented triangles).

    ``out_edges[offsets[v]:offsets[v + 1]]`` lists the edges leaving vertex v. Returns the
    vertex sequence and, per entry, 1 where a loop starts; each loop repeats its first vertex
    at its end, so a pen draws it closed.
    """
    n = len(a)
    cursor = offsets[:-1].copy()
    used = np.zeros(n, np.bool_)
    seq = np.empty(2 * n, np.int64)
    starts = np.zeros(2 * n, np.int32)
    k = 0
    for first in range(n):
        if used[first]:
            continue
        v0 = a[first]
        seq[k] = v0
        starts[k] = 1
        k += 1
        e = first
        while True:
            used[e] = True
            v = b[e]
            seq[k] = v
            k += 1
            if v == v0:
                break
            nxt = -1
            while cursor[v] < offsets[v + 1]:
                c = out_edges[cursor[v]]
                cursor[v] += 1
                if not used[c]:
                    nxt = c
                    break
            if nxt < 0:
                break  # an open chain: only on inconsistent input; drawn as it is
            e = nxt
    return seq[:k], starts[:k]


def chain_loops(edges: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertex sequence, loop-start flags) of directed edges (k, 2), see _chain_loops."""
    edges = np.asarray(edges, np.int64).reshape(-1, 2)
    if not len(edges):
        return np.zeros(0, np.int64), np.zeros(0, np.int32)
    a = np.ascontiguousarray(edges[:, 0])
    b = np.ascontiguousarray(edges[:, 1])
    out_edges = np.argsort(a, kind="stable").astype(np.int64)
    offsets = np.zeros(n_vertices + 1, np.int64)
    np.cumsum(np.bincount(a, minlength=n_vertices), out=offsets[1:])
    return _chain_loops(a, b, offsets, out_edges)


def warm_up() -> None:
    """Compile the kernel into numba's cache, or load it from there (setup.py, make)."""
    chain_loops(np.array([[0, 1], [1, 2], [2, 0]]), 3)


if __name__ == "__main__":
    warm_up()
