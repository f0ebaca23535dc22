"""Real public drawings mesh (issue 13): every .dxf and .svg in the shared drawings folder.

The drawings are public files (maps, mechanical parts, line soups) fetched for testing and
never committed; they live in the folder named by $LEPPMESH_DRAWINGS, or in
../shared/drawings next to the repository (SOURCES.tsv there names each one's repository).
Without that folder these tests skip, saying so. Each drawing is read (healed) and
triangulated (the constrained Delaunay triangulation, so that the big maps stay quick),
the same way benchmarks/real_drawings.py meshes them: either it meshes, with valid triangles
covering its regions, or it is refused with a typed error, never an internal one.
"""

from __future__ import annotations

import os
import pathlib
import warnings

import pytest

import meshcore
from meshcore.errors import InputError

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
CANDIDATES = [pathlib.Path(os.environ["LEPPMESH_DRAWINGS"])] if os.environ.get(
    "LEPPMESH_DRAWINGS") else [REPOSITORY.parent / "shared" / "drawings"]
FOLDER = next((c for c in CANDIDATES if c.is_dir()), None)
DRAWINGS = sorted(p for p in FOLDER.rglob("*") if p.suffix.lower() in (".dxf", ".svg")) \
    if FOLDER else []
# Drawings that hold nothing a mesher reads (a terrain of 3-D faces and points only).
REFUSED = {"ezdxf-graz.dxf": "holds no lines"}


@pytest.mark.skipif(FOLDER is None, reason="no drawings folder ($LEPPMESH_DRAWINGS "
                    "or ../shared/drawings): the public drawings are fetched, not committed")
@pytest.mark.parametrize("path", DRAWINGS, ids=[p.name for p in DRAWINGS])
def test_a_real_drawing_meshes(path):
    from meshcore.io import read_geometry

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if path.name in REFUSED:
            with pytest.raises(InputError, match=REFUSED[path.name]):
                read_geometry(path)
            return
        geometry = read_geometry(path)
    mesh = meshcore.triangulate(geometry)
    mesh.validate()
    assert mesh.n_triangles > 0 and len(geometry.region_points) > 0
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    assert (u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0] > 0).all()


def test_the_folder_holds_drawings_or_the_tests_say_why():
    if FOLDER is None:
        pytest.skip("no shared drawings folder: nothing to check")
    assert DRAWINGS, f"{FOLDER} holds no .dxf or .svg"
    assert os.path.exists(FOLDER / "SOURCES.tsv"), "each drawing's source is listed"
    named = {line.split("\t")[0] for line in (FOLDER / "SOURCES.tsv").read_text().splitlines()}
    assert {p.name for p in DRAWINGS} <= named
