"""Mesh quality: triangle angles, the rows of the paper's Tables 1-4, angle histograms.

Everything here is vectorised over all triangles at once (no Python loop per triangle).

The paper's table rows (:func:`stage_row`), for one mesh:

- ``vertices``, ``triangles``: counts;
- ``min_angle``: the smallest angle of any triangle; ``mean_min_angle``: the mean over the
  triangles of each one's smallest angle; ``max_angle`` and ``mean_max_angle`` likewise for the
  largest angles (degrees);
- ``boundary_obtuse``: the number of triangles with an obtuse angle (above 90 degrees) opposite
  a constrained edge, boundary or interface ("b-obtuse triangles"); such triangles put their
  circumcentre, hence their Voronoi point, across the edge.

When the mesh has triangles whose small angle the Lepp refinement cannot improve, the paper
gives two values per angle row (Tables 3 and 4): one for the "Lepp-improvable" triangles and
one for the triangles with boundary-constrained angles. A *boundary-constrained angle* is an
angle at a vertex where both edges of the triangle meeting there are constrained (an input
angle between two segments); a triangle is in the constrained set when it has such an angle
below ``min_angle``, or when it has an angle below ``min_angle`` and its shortest edge spans a
narrow input angle (see :func:`left_alone`): the triangles the refinement leaves alone.
Then ``stage_row`` computes the four angle keys over the improvable
triangles only, and adds ``"constrained": {"triangles": n, "min_angle": ..., ...}`` over the
constrained set. Counts (``vertices``, ``triangles``, ``boundary_obtuse``) are always over the
whole mesh. An angle statistic over no triangles is None.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# meshcore.refinement.lepp.WEDGE_DEGREES (not imported: importing this module loads no numba).
WEDGE_DEGREES = 1.0

ANGLE_KEYS = ("min_angle", "mean_min_angle", "max_angle", "mean_max_angle")
ROW_KEYS = ("vertices", "triangles", *ANGLE_KEYS, "boundary_obtuse")

# An angle counts as obtuse when its cosine is below -OBTUSE_TOLERANCE: an exact right angle
# computed in floating point must not count (the obtuse-angle postprocess makes right angles).
OBTUSE_TOLERANCE = 1e-12


def _corner_vectors(points, triangles):
    """For each triangle and corner k: the vectors from vertex k to vertex k+1 and k+2."""
    p = np.asarray(points, np.float64)[np.asarray(triangles, np.int64)]   # (n, 3, 2)
    to_next = np.roll(p, -1, axis=1) - p
    to_prev = np.roll(p, -2, axis=1) - p
    return to_next, to_prev


def triangle_angles(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(n_triangles, 3) float64 angles in degrees; column k is the angle at ``triangles[:, k]``.

    Computed as atan2(|cross|, dot), accurate for needle-thin triangles too.
    """
    to_next, to_prev = _corner_vectors(points, triangles)
    cross = to_next[..., 0] * to_prev[..., 1] - to_next[..., 1] * to_prev[..., 0]
    dot = (to_next * to_prev).sum(axis=-1)
    return np.degrees(np.arctan2(np.abs(cross), dot))


def obtuse_corners(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(n_triangles, 3) bool: is the angle at corner k above 90 degrees (beyond rounding).

    Computed corner by corner on 1-D columns, the same values to the bit: numpy's gathers
    and reductions over the short axis of (n, 3, 2) arrays took half as long again (0.11 s
    against 0.074 on bench_pipeline's job at 3.7e5 triangles)."""
    p = np.asarray(points, np.float64)
    x = np.ascontiguousarray(p[:, 0])
    y = np.ascontiguousarray(p[:, 1])
    t = np.asarray(triangles, np.int64)
    corners = [np.ascontiguousarray(t[:, k]) for k in range(3)]
    out = np.empty((len(t), 3), bool)
    for k in range(3):
        a, b, c = corners[k], corners[(k + 1) % 3], corners[(k + 2) % 3]
        nx = x[b] - x[a]
        ny = y[b] - y[a]
        px = x[c] - x[a]
        py = y[c] - y[a]
        dot = nx * px + ny * py
        lengths = np.hypot(nx, ny) * np.hypot(px, py)
        out[:, k] = dot < -OBTUSE_TOLERANCE * lengths
    return out


def boundary_obtuse_mask(mesh, edge_markers: np.ndarray | None = None) -> np.ndarray:
    """(n_triangles,) bool: the angle opposite some constrained edge is obtuse.

    Edge k runs from corner k to corner k+1, so the angle opposite it is at corner (k+2) % 3.
    """
    if edge_markers is None:
        edge_markers = mesh.triangle_edge_markers()
    obtuse = obtuse_corners(mesh.points, mesh.triangles)
    opposite = np.roll(obtuse, -2, axis=1)          # column k: the corner opposite edge k
    return ((np.asarray(edge_markers) != 0) & opposite).any(axis=1)


def constrained_corners(edge_markers: np.ndarray) -> np.ndarray:
    """(n_triangles, 3) bool: both edges at corner k are constrained.

    The edges at corner k are edge k (to corner k+1) and edge (k+2) % 3 (from corner k+2).
    """
    constrained = np.asarray(edge_markers) != 0
    return constrained & np.roll(constrained, 1, axis=1)


def _angle_stats(angles: np.ndarray) -> dict:
    if len(angles) == 0:
        return dict.fromkeys(ANGLE_KEYS)
    smallest = angles.min(axis=1)
    largest = angles.max(axis=1)
    return {"min_angle": float(smallest.min()), "mean_min_angle": float(smallest.mean()),
            "max_angle": float(largest.max()), "mean_max_angle": float(largest.mean())}


def spans_narrow_angle(mesh) -> np.ndarray:
    """(n_triangles,) bool: the shortest edge is free and joins two vertices on segments of
    the same narrow input angle (``mesh.vertex_apex``), which the refinement leaves alone."""
    apex = getattr(mesh, "vertex_apex", None)
    if apex is None or len(mesh.triangles) == 0:
        return np.zeros(len(mesh.triangles), bool)
    p = np.asarray(mesh.points)[mesh.triangles]
    lengths = ((np.roll(p, -1, axis=1) - p) ** 2).sum(axis=-1)
    k = lengths.argmin(axis=1)
    rows = np.arange(len(k))
    a = apex[mesh.triangles[rows, k]]
    b = apex[mesh.triangles[rows, (k + 1) % 3]]
    free = mesh.triangle_edge_markers()[rows, k] == 0
    return free & (a >= 0) & (a == b)


def wedge_owners(mesh) -> np.ndarray:
    """(n_vertices,) int: the narrow apex each vertex belongs to (``mesh.vertex_apex``, where
    the far end of an apex's segment is marked ``-2 - apex``), or -1."""
    apex = np.asarray(mesh.vertex_apex, np.int64)
    return np.where(apex >= 0, apex, np.where(apex <= -2, -2 - apex, -1))


def in_narrow_wedge(mesh, wedge_degrees: float) -> np.ndarray:
    """(n_triangles,) bool: the three corners belong to one narrow apex A (none is A) and lie
    within ``wedge_degrees`` of each other as seen from A (as
    :func:`meshcore.refinement.lepp.in_narrow_wedge` decides, here in floating point, as
    :func:`meshcore._quality_kernel.row_sums` does)."""
    t = mesh.triangles
    mask = np.zeros(len(t), bool)
    if mesh.vertex_apex is None or len(t) == 0:
        return mask
    owners = wedge_owners(mesh)
    # Most inputs have no narrow angle, and most triangles of those that do lie nowhere near
    # one: only the triangles whose first corner has an owner are looked at (on 3.7e5
    # triangles without a narrow angle 0.5 ms, where gathering every corner's owner took 12).
    if not (owners >= 0).any():
        return mask
    rows = np.flatnonzero(owners[t[:, 0]] >= 0)
    corners = t[rows]
    owner = owners[corners]
    rows = rows[(owner[:, 0] == owner[:, 1]) & (owner[:, 1] == owner[:, 2])
                & (corners != owner).all(axis=1)]
    if len(rows):
        p = np.asarray(mesh.points)
        u = p[t[rows]] - p[owners[t[rows, 0]]][:, None, :]
        w = np.roll(u, -1, axis=1)
        dot = (u * w).sum(axis=-1)
        cross = np.abs(u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0])
        mask[rows] = (np.degrees(np.arctan2(cross, dot)) < wedge_degrees).all(axis=1)
    return mask


def left_alone(mesh, min_angle: float, angles=None) -> np.ndarray:
    """(n_triangles,) bool: triangles the refinement cannot improve because of the input's
    own small angles: a boundary-constrained angle below ``min_angle``, or (with an angle
    below it) a shortest edge spanning a narrow input angle, or a constrained shortest edge
    of a triangle inside an input angle below WEDGE_DEGREES."""
    if angles is None:
        angles = triangle_angles(mesh.points, mesh.triangles)
    small = angles < min_angle
    markers = mesh.triangle_edge_markers()
    stuck = (constrained_corners(markers) & small).any(axis=1)
    stuck |= small.any(axis=1) & spans_narrow_angle(mesh)
    if len(angles):
        p = np.asarray(mesh.points)[mesh.triangles]
        shortest = ((np.roll(p, -1, axis=1) - p) ** 2).sum(axis=-1).argmin(axis=1)
        constrained_shortest = markers[np.arange(len(shortest)), shortest] != 0
        stuck |= (small.any(axis=1) & constrained_shortest
                  & in_narrow_wedge(mesh, min(WEDGE_DEGREES, min_angle)))
    return stuck


def stage_row(mesh, min_angle: float = 30.0, *, since: StageValues | None = None) -> dict:
    """The paper's table row for ``mesh`` (see the module docstring for each key).

    One compiled pass over the triangles; it agrees with :func:`left_alone`,
    :func:`triangle_angles` and :func:`boundary_obtuse_mask`, which the tests check.
    ``since``: the :class:`StageValues` of an earlier row of the same refinement (from
    :func:`stage_row_values`), whose triangles that are still there unchanged are not
    computed again; the row is the same either way, to the last bit."""
    return _stage_row(mesh, min_angle, since, keep=False)[0]


def stage_row_values(mesh, min_angle: float = 30.0, *,
                     since: StageValues | None = None) -> tuple[dict, StageValues]:
    """:func:`stage_row`, and the per-triangle values behind it (a :class:`StageValues`), for
    the row of a later stage of the same refinement (``stage_row(later, since=values)``)."""
    return _stage_row(mesh, min_angle, since, keep=True)


@dataclass(frozen=True, eq=False)
class StageValues:
    """One stage row's per-triangle values and copies of the arrays they came from: a later
    mesh of the same refinement reuses the values of every triangle slot that still holds
    the same corners and markers, at vertices that are where they were, with the same apex.

    ``kind``: 0 improvable, 1 left alone, plus 2 when boundary-obtuse; ``smallest``,
    ``largest``: the triangle's extreme angles in degrees."""

    min_angle: float
    points: np.ndarray
    apex: np.ndarray
    tri: np.ndarray
    marker: np.ndarray
    kind: np.ndarray
    smallest: np.ndarray
    largest: np.ndarray

    def unchanged_vertices(self, points: np.ndarray, apex: np.ndarray,
                           min_angle: float) -> np.ndarray | None:
        """(len(points),) bool: the vertices that have the point and apex they had here;
        None when the threshold is another (then no value holds)."""
        if float(min_angle) != self.min_angle:
            return None
        n = min(len(points), len(self.points))
        unchanged = np.zeros(len(points), bool)
        unchanged[:n] = ((points[:n, 0] == self.points[:n, 0])
                         & (points[:n, 1] == self.points[:n, 1])
                         & (apex[:n] == self.apex[:n]))
        return unchanged


_NO_BOOL = np.zeros(0, np.bool_)
_NO_INT8 = np.zeros(0, np.int8)
_NO_INT32 = np.zeros(0, np.int32)
_NO_FLOAT = np.zeros(0)


def _stage_row(mesh, min_angle: float, since: StageValues | None, keep: bool):
    from ._quality_kernel import row_sums

    n_t = int(mesh.n_triangles)
    points = np.ascontiguousarray(mesh.points, np.float64)
    apex = getattr(mesh, "vertex_apex", None)
    apex = (np.full(len(points), -1, np.int32) if apex is None
            else np.ascontiguousarray(apex, np.int32))
    tri = np.ascontiguousarray(mesh.triangles, np.int32).reshape(-1)
    marker = np.ascontiguousarray(mesh.markers, np.int32)
    if keep:
        # Copies: a refinement goes on changing the mesh's own arrays in place.
        kept = StageValues(float(min_angle), points.copy(), apex.copy(), tri.copy(),
                           marker.copy(), np.empty(n_t, np.int8), np.empty(n_t),
                           np.empty(n_t))
        outputs = (kept.kind, kept.smallest, kept.largest)
    else:
        kept = None
        outputs = (_NO_INT8, _NO_FLOAT, _NO_FLOAT)
    unchanged = None if since is None else since.unchanged_vertices(points, apex, min_angle)
    if unchanged is not None:
        # Where no vertex of the earlier mesh changed (a refinement only adds points), the
        # kernel does not look each corner up.
        if unchanged[: len(since.points)].all():
            unchanged = _NO_BOOL
        previous = (since.tri, since.marker, unchanged, since.kind, since.smallest,
                    since.largest)
    else:
        previous = (_NO_INT32, _NO_INT32, _NO_BOOL, _NO_INT8, _NO_FLOAT, _NO_FLOAT)
    sums = row_sums(points, tri, marker, apex, n_t, float(min_angle), OBTUSE_TOLERANCE,
                    *previous, *outputs)
    row = {"vertices": int(mesh.n_vertices), "triangles": n_t}
    row.update(_from_sums(sums[0]))
    row["boundary_obtuse"] = int(sums[2][0])
    if sums[1][0] > 0:
        row["constrained"] = {"triangles": int(sums[1][0]), **_from_sums(sums[1])}
    return row, kept


def _from_sums(s) -> dict:
    """Angle keys from (count, min of mins, sum of mins, max of maxes, sum of maxes)."""
    count = int(s[0])
    if count == 0:
        return dict.fromkeys(ANGLE_KEYS)
    return {"min_angle": float(s[1]), "mean_min_angle": float(s[2] / count),
            "max_angle": float(s[3]), "mean_max_angle": float(s[4] / count)}


def angle_histogram(mesh, bins=36, which: str = "all") -> tuple[np.ndarray, np.ndarray]:
    """``(counts, edges)`` of the angles over [0, 180] degrees, as :func:`numpy.histogram`.

    ``which``: ``"all"`` every angle, ``"min"`` the smallest of each triangle, ``"max"`` the
    largest. ``bins`` is a count of equal bins or the sequence of edges.
    """
    angles = triangle_angles(mesh.points, mesh.triangles)
    if which == "min":
        values = angles.min(axis=1)
    elif which == "max":
        values = angles.max(axis=1)
    elif which == "all":
        values = angles.reshape(-1)
    else:
        raise ValueError(f"which must be 'all', 'min' or 'max', not {which!r}")
    return np.histogram(values, bins=bins, range=(0.0, 180.0))


# -- the table -----------------------------------------------------------------------------

# A stage's title, as the statistics table heads its column (the app's too).
STAGE_TITLES = {"delaunay": "Delaunay", "lepp": "Lepp-Delaunay", "lepp_delaunay":
                 "Lepp-Delaunay", "final": "Final"}
_ROW_TITLES = (("vertices", "vertices"), ("triangles", "triangles"),
               ("min_angle", "min. angle"), ("mean_min_angle", "aver. min. angle"),
               ("max_angle", "max. angle"), ("mean_max_angle", "aver. max. angle"),
               ("boundary_obtuse", "b-obtuse triangles"))


def _angle_text(value) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def _cell(row: dict, key: str) -> str:
    constrained = row.get("constrained")
    if key in ANGLE_KEYS:
        text = _angle_text(row.get(key))
        if constrained:
            text += " - " + _angle_text(constrained.get(key))
        return text
    value = row.get(key)
    text = "n/a" if value is None else str(value)
    if key == "triangles" and constrained:
        text += f" ({constrained['triangles']})"
    return text


def format_table(stages: dict[str, dict]) -> str:
    """A plain-text table with one column per stage, like the paper's Tables 1-4.

    Stage keys ``delaunay``, ``lepp`` and ``final`` get the paper's column titles. Where a
    stage has constrained triangles, angle cells read ``improvable - constrained`` and the
    triangle count is followed by the number of constrained triangles in parentheses.
    """
    titles = [STAGE_TITLES.get(name, name.replace("_", " ").title()) for name in stages]
    body = [[label, *(_cell(row, key) for row in stages.values())]
            for key, label in _ROW_TITLES]
    header = ["", *titles]
    widths = [max(len(r[c]) for r in [header, *body]) for c in range(len(header))]
    lines = ["  ".join([header[0].ljust(widths[0])]
                       + [h.rjust(w) for h, w in zip(header[1:], widths[1:], strict=True)])]
    lines += ["  ".join([r[0].ljust(widths[0])]
                        + [c.rjust(w) for c, w in zip(r[1:], widths[1:], strict=True)])
              for r in body]
    if any(row.get("constrained") for row in stages.values()):
        lines.append("(a - b: a over the Lepp-improvable triangles, b over those with a "
                     "boundary-constrained angle; (n): their number)")
    return "\n".join(lines)


# -- the postprocess's expected insertions (the paper's Table 5) ----------------------------

def postprocess_bounds(mesh) -> dict:
    """The paper's expected number of postprocess insertions for ``mesh`` (the mesh after the
    Lepp stage), per case, from its boundary- and interface-obtuse triangles, classified as
    the postprocess classifies them (meshcore.refinement.nonobtuse.obtuse_case):

    - ``1-edge``: N_1b, the 1-edge boundary-obtuse triangles (Corollary 7: one point each);
    - ``interface``: [ceil(N_1i / 2), N_1i] for the 1-edge interface-obtuse ones (Corollary
      10);
    - ``2-edge``: the 2-edge triangles whose smallest edge is the other constrained one
      (section 5.1, case 1: one midpoint each, as for 1-edge triangles);
    - ``2-edge-isosceles``: at most 2 N_2b + 2 sum ceil(abs(CM) / abs(MN)) over the isolated
      2-edge triangles with an interior smallest edge (Corollary 9; C the obtuse vertex, B
      the vertex the constrained edges share, M the midpoint of BC, N on BA with
      abs(BN) = abs(BM));
    - ``convergent``: per vertex A where two or more triangles have both their edges at A
      constrained (Figure 18), at most n + n max_j NV(j) (Corollary 11, read with n the
      number of constrained edges at A, the points M and N_j; the paper's N + 1 for a fan of
      N triangles), NV(j) = ceil(min(abs(B_j N_j), abs(B_k N_k)) / abs(N_j N_k)) over the
      triangles (A, B_j, B_k) of the fan, B_j the far end of edge j, N_j on it at the
      distance abs(AM), M the midpoint of the shortest constrained edge at A;
    - ``3-edge``: not in the paper (our postprocess builds an isosceles construction at an
      end of the longest edge, and a second at the other end if the triangle left there is
      obtuse): Corollary 9's bound at both ends, 2 + 2 ceil(abs(CM) / abs(MN)) each;
    - ``total``: the sum of the upper bounds (Proposition 3's sum, with the two cases the
      paper does not count).

    Counts the triangles of each kind too (``n_1b``, ``n_1i``, ``n_2e``, ``n_2b``, ``n_3e``;
    ``n_2a``: the convergence vertices, ``n_2a_triangles`` the obtuse triangles at them).
    Triangles inside very narrow input angles, which the postprocess leaves alone, are
    counted too (so the bound is looser there). Our default postprocess hands new small
    angles back to the Lepp stage, whose insertions are not in these bounds.
    """
    points = np.asarray(mesh.points, np.float64)
    tris = np.asarray(mesh.triangles, np.int64)
    markers = mesh.triangle_edge_markers()
    twins = mesh.twins.reshape(-1, 3)
    # Only a triangle with a constrained edge can be obtuse opposite one: the angles of those
    # alone are computed (a few percent of a refined mesh's triangles; all of them took
    # 0.074 s of 0.11 on bench_pipeline's job at 3.7e5 triangles).
    constrained_edges = markers != 0
    candidates = np.flatnonzero(constrained_edges[:, 0] | constrained_edges[:, 1]
                                | constrained_edges[:, 2])
    obtuse = obtuse_corners(points, tris[candidates])
    hit = (np.roll(obtuse, -2, axis=1) & constrained_edges[candidates]).any(axis=1)
    targets, obtuse = candidates[hit], obtuse[hit]
    counts = {"n_1b": 0, "n_1i": 0, "n_2e": 0, "n_2b": 0, "n_3e": 0, "n_2a_triangles": 0}
    extra_2b = 0
    bound_3e = 0
    convergent_at: dict[int, None] = {}
    fans = _Fans(points, tris, markers, tris[targets].reshape(-1))
    for t, obtuse_at in zip(targets.tolist(), obtuse, strict=True):
        constrained = markers[t] != 0
        k_long = int(np.flatnonzero(constrained & np.roll(obtuse_at, -2))[0])
        n_c = int(constrained.sum())
        p = points[tris[t]]
        c = p[(k_long + 2) % 3]
        if n_c == 1:
            counts["n_1i" if twins[t, k_long] >= 0 else "n_1b"] += 1
            continue
        if n_c == 3:
            counts["n_3e"] += 1
            for b, a in ((p[k_long], p[(k_long + 1) % 3]), (p[(k_long + 1) % 3], p[k_long])):
                bound_3e += 2 + 2 * _isosceles_steps(a, b, c)
            continue
        lengths = ((np.roll(p, -1, axis=0) - p) ** 2).sum(axis=1)
        k_other = int(np.flatnonzero(constrained & (np.arange(3) != k_long))[0])
        if int(np.argmin(lengths)) == k_other:
            counts["n_2e"] += 1
            continue
        # B: the corner both constrained edges touch (edge k runs from corner k to k + 1).
        k_b = k_long if (k_other + 1) % 3 == k_long else k_other
        b_vertex = int(tris[t, k_b])
        if fans.n_two_edge(b_vertex) >= 2:
            counts["n_2a_triangles"] += 1
            convergent_at[b_vertex] = None
            continue
        counts["n_2b"] += 1
        a = p[(k_b + 1) % 3] if k_b == k_long else p[(k_b + 2) % 3]
        extra_2b += _isosceles_steps(a, p[k_b], c)
    bounds = {"1-edge": counts["n_1b"],
              "interface": [int(np.ceil(counts["n_1i"] / 2)), counts["n_1i"]],
              "2-edge": counts["n_2e"],
              "2-edge-isosceles": 2 * counts["n_2b"] + 2 * extra_2b,
              "convergent": sum(fans.convergent_bound(a) for a in convergent_at),
              "3-edge": bound_3e}
    total = sum(v[1] if isinstance(v, list) else v for v in bounds.values())
    return {**bounds, "total": total, **counts, "n_2a": len(convergent_at)}


def _isosceles_steps(a, b, c) -> int:
    """ceil(abs(CM) / abs(MN)) of an isosceles construction at B of the triangle ABC
    (Corollary 9): M the midpoint of BC, N on BA with abs(BN) = abs(BM)."""
    m = 0.5 * (b + c)
    n = b + np.linalg.norm(m - b) / np.linalg.norm(a - b) * (a - b)
    return int(np.ceil(np.linalg.norm(c - m) / max(np.linalg.norm(m - n), 1e-300)))


class _Fans:
    """The triangles around the vertices ``at`` (the corners of the obtuse triangles), for
    the convergent case: found in one pass over the mesh, not one per vertex."""

    def __init__(self, points, tris, markers, at):
        self.points = points
        wanted = np.zeros(len(points), bool)
        wanted[at] = True
        t, k = np.nonzero(wanted[tris])
        self.corners = {}
        for ti, ki in zip(t.tolist(), k.tolist(), strict=True):
            self.corners.setdefault(int(tris[ti, ki]), []).append((ti, ki))
        self.tris = tris
        self.markers = markers

    def _edges_at(self, a):
        """For each triangle at vertex a: the far ends of its two edges at a, and whether
        each is constrained (edge k leaves corner k; edge k + 2 arrives at it)."""
        for t, k in self.corners.get(a, ()):
            yield ((int(self.tris[t, (k + 1) % 3]), self.markers[t, k] != 0),
                   (int(self.tris[t, (k + 2) % 3]), self.markers[t, (k + 2) % 3] != 0))

    def n_two_edge(self, a) -> int:
        """How many of a's triangles have both their edges at a constrained (as the
        postprocess's _fan_census counts them)."""
        return sum(1 for (_, c1), (_, c2) in self._edges_at(a) if c1 and c2)

    def convergent_bound(self, a) -> int:
        """Corollary 11's bound at a (see postprocess_bounds)."""
        p = self.points
        ends = {x for pair in self._edges_at(a) for x, constrained in pair if constrained}
        r = 0.5 * min(np.linalg.norm(p[x] - p[a]) for x in ends)

        def n_point(x):
            return p[a] + r / np.linalg.norm(p[x] - p[a]) * (p[x] - p[a])

        most = 0
        for (x, c1), (y, c2) in self._edges_at(a):
            if c1 and c2:
                nx, ny = n_point(x), n_point(y)
                remaining = min(np.linalg.norm(p[x] - nx), np.linalg.norm(p[y] - ny))
                most = max(most, int(np.ceil(remaining / max(np.linalg.norm(nx - ny),
                                                               1e-300))))
        return len(ends) + len(ends) * most
