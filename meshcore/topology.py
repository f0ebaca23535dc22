"""Half-edge conventions shared by every kernel. This is the one place they are drawn.

A mesh of ``n_triangles`` triangles lives in flat int32 arrays of length ``3 * capacity``:

- half-edge ``e = 3*t + k`` belongs to triangle ``t = e // 3``;
- ``tri[e]`` is the vertex half-edge ``e`` starts from; the three vertices
  ``tri[3t], tri[3t+1], tri[3t+2]`` of a triangle run counter-clockwise;
- ``next(e)`` is the following half-edge of the same triangle, ``prev(e)`` the one before;
- ``twin[e]`` is the half-edge running the other way in the neighbouring triangle, or -1 on
  the outer boundary (and on the rim of a hole);
- ``marker[e]`` is 0 for a free edge and the (nonzero) segment marker for a constrained one;
  it is the same on both twins;
- ``vedge[v]`` is some half-edge that starts at vertex ``v`` (-1 for a vertex not in the mesh).

::

                     tri[prev(e)]   (the vertex opposite e)
                          /\\
                         /  \\
              prev(e)   /    \\   next(e)
                       /  t   \\
                      /        \\
         tri[e]      +---- e --->+   tri[next(e)]
                      <- twin[e]-
                     (triangle twin[e] // 3 lies below)

Edge ``k`` of triangle ``t`` in the compact (n, 3) view ``triangles[t]`` is half-edge
``3t + k``: it runs from ``triangles[t, k]`` to ``triangles[t, (k + 1) % 3]`` and the vertex
opposite it is ``triangles[t, (k + 2) % 3]``.
"""

from __future__ import annotations

from ._compile import njit


@njit(cache=True, inline="always")
def next_edge(e):
    return e - 2 if e % 3 == 2 else e + 1


@njit(cache=True, inline="always")
def prev_edge(e):
    return e + 2 if e % 3 == 0 else e - 1
