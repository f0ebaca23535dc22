"""The compiled statistics pass agrees with the vectorised numpy definitions."""

from __future__ import annotations

import numpy as np
import pytest

from meshcore import mesh_geometry
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.quality import (
    ANGLE_KEYS,
    boundary_obtuse_mask,
    left_alone,
    stage_row,
    triangle_angles,
)


@pytest.mark.parametrize("name", ["spiral", "strip", "circles", "angles"])
@pytest.mark.parametrize("min_angle", [0.0, 30.0])
def test_stage_row_matches_the_numpy_definitions(name, min_angle):
    geometry = read_geometry(example_path(name))
    for mesh in (mesh_geometry(geometry, min_angle=0, stats=False).mesh,
                 mesh_geometry(geometry, min_angle=30, stats=False).mesh):
        row = stage_row(mesh, min_angle)
        angles = triangle_angles(mesh.points, mesh.triangles)
        stuck = left_alone(mesh, min_angle, angles)
        assert row["boundary_obtuse"] == int(boundary_obtuse_mask(mesh).sum())
        for subset, stats in ((~stuck, row), (stuck, row.get("constrained"))):
            if not subset.any():
                assert stats is None or stats.get("triangles", 0) == 0
                continue
            a = angles[subset]
            expected = {"min_angle": a.min(), "mean_min_angle": a.min(axis=1).mean(),
                        "max_angle": a.max(), "mean_max_angle": a.max(axis=1).mean()}
            for key in ANGLE_KEYS:
                assert stats[key] == pytest.approx(expected[key], rel=1e-12, abs=1e-12)
        assert np.count_nonzero(stuck) == row.get("constrained", {}).get("triangles", 0)
