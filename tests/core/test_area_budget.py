"""Area limits that the point cap cannot hold are refused before refining (issue 13, part 1).

No triangle may be larger than its limit, so a region of area A under a limit a needs at
least A / a triangles, about half as many vertices. When that alone exceeds the cap, the
command stops at once with one line naming the limit (``--max-area``, or the region seed and
its line), instead of filling the cap (a spiral at --max-area 1e-9 wrote 20 million vertices,
850 MB, before this check).
"""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from meshcore import Geometry, mesh_geometry
from meshcore.cli import main
from meshcore.errors import PointLimitError
from meshcore.io import read_mesh

SQUARE = "4 2 0 0\n1 0 0\n2 2 0\n3 2 1\n4 0 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n"


def run(*args) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, err.getvalue()


def test_a_global_area_limit_beyond_the_cap_stops_before_refining(tmp_path):
    source = tmp_path / "square.poly"
    source.write_text(SQUARE)
    out = tmp_path / "o.vtu"
    code, err = run("mesh", str(source), "-o", str(out), "--max-area", "1e-9")
    assert code == 3
    last = err.strip().splitlines()[-1]
    assert "the area limits need at least about 1e+09 vertices" in last
    assert "--max-area limits triangles to 1e-09 over an area of 2" in last
    # Nothing was refined: the mesh written is the triangulation of the input.
    assert read_mesh(out).n_vertices == 4


TWO_REGIONS = """\
6 2 0 0
1 0 0
2 1 0
3 2 0
4 2 1
5 1 1
6 0 1
7 0
1 1 2
2 2 3
3 3 4
4 4 5
5 5 6
6 6 1
7 2 5
0
2
1 0.5 0.5 1 0.1
2 1.5 0.5 2 1e-7
"""


def test_a_region_seed_beyond_the_cap_is_named_by_its_line(tmp_path):
    source = tmp_path / "two.poly"
    source.write_text(TWO_REGIONS)
    code, err = run("mesh", str(source), "-o", str(tmp_path / "o.vtu"),
                    "--max-points", "100000")
    assert code == 3
    assert "about 5e+06 vertices" in err
    assert "region seed 1 (line 19) limits its triangles to 1e-07 over an area of 1;" in err


def test_the_bound_is_below_what_refinement_makes():
    """The check refuses only what cannot fit: on meshes that do fit, refinement makes at
    least as many vertices as the bound says (half the triangles the limit forces)."""
    for max_area in (1e-2, 1e-3, 1e-4):
        geometry = Geometry(np.array([(0, 0), (2, 0), (2, 1), (0, 1)], float),
                            np.array([(0, 1), (1, 2), (2, 3), (3, 0)]))
        bound = 0.5 * 2.0 / max_area
        mesh = mesh_geometry(geometry, max_area=max_area).mesh
        assert mesh.n_vertices >= bound
        # With the cap just below the bound, the same job is refused up front.
        with pytest.raises(PointLimitError, match="the area limits need"):
            mesh_geometry(geometry, max_area=max_area, max_points=int(bound) - 1)


def test_a_cap_reached_by_the_area_limits_says_so_not_the_closest_features(tmp_path):
    # Between the bound (0.5 * 2 / 1e-4 = 1e4 vertices) and what refinement makes (about
    # 1.5 times that) the up-front check passes and the cap stops the loop: the message
    # blamed the input's closest features (the square's corners, 1 apart), which have
    # nothing to do with it. Most points split triangles that were too large: it says so.
    source = tmp_path / "square.poly"
    source.write_text(SQUARE)
    out = tmp_path / "o.vtu"
    code, err = run("mesh", str(source), "-o", str(out), "--max-area", "1e-4",
                    "--max-points", "12000")
    assert code == 3
    last = err.strip().splitlines()[-1]
    assert "point cap of 12000" in last and "closest features" not in last
    assert "points split triangles larger than their area limit" in last
    assert "--max-area limits triangles to 0.0001 over an area of 2" in last
    assert "at least about 1e+04 vertices" in last
    n_area, n_total = map(int, last.split("; ")[1].split(" points")[0].split(" of its "))
    assert 2 * n_area > n_total
    assert read_mesh(out).n_vertices == 12000
