"""Real public drawings mesh (issue 13), and real solvers open what comes out.

tests/data/drawings holds public drawings under the MIT licence (maps, line soups, shapes
of lines and arcs, state borders that cross themselves by a hair, a web world map in SVG
whose countries overlap), gzipped, each with its repository, commit and path in
SOURCES.tsv and its licence beside it. Drawings whose licence does not let us ship them
(mechanical parts of unstated licence, a CC BY-SA map) are tested too when a folder holds
them: $LEPPMESH_DRAWINGS, or ../shared/drawings next to the repository.

Each drawing is read (healed) and triangulated (the constrained Delaunay triangulation, so
that the big maps stay quick), the same way benchmarks/real_drawings.py meshes them: either
it meshes, with valid triangles covering its regions, or it is refused with a typed error,
never an internal one. The small ones are refined all the way (30 degrees, the obtuse
postprocess), checked exactly, written as .msh and opened by Gmsh, FiPy and DEVSIM.
"""

from __future__ import annotations

import gzip
import os
import pathlib
import sys
import warnings

import numpy as np
import pytest
from meshcheck import check_mesh, check_nonobtuse, check_quality

import meshcore
from meshcore.errors import InputError

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
COMMITTED = REPOSITORY / "tests" / "data" / "drawings"
CANDIDATES = [pathlib.Path(os.environ["LEPPMESH_DRAWINGS"])] if os.environ.get(
    "LEPPMESH_DRAWINGS") else [REPOSITORY.parent / "shared" / "drawings"]
FOLDER = next((c for c in CANDIDATES if c.is_dir()), None)
SUFFIXES = (".dxf", ".svg")
SHIPPED = sorted(COMMITTED.glob("*.gz"))
EXTRA = sorted(p for p in FOLDER.rglob("*") if p.suffix.lower() in SUFFIXES
               and not (COMMITTED / (p.name + ".gz")).exists()) if FOLDER else []
# Drawings that hold nothing a mesher reads (a terrain of 3-D faces and points only).
REFUSED = {"ezdxf-graz.dxf": "holds no lines"}
# Refined all the way and taken into the solvers: a shape of lines and arcs, a line soup
# that closes into cells, and a loop of lines and arcs that crosses itself.
REFINED = ["ezdxf-forms.dxf", "ezdxf-edgeminer-1_polylines.dxf",
           "ezdxf-edgeminer-6_closed_loop_with_arcs.dxf"]


def unpacked(path: pathlib.Path, folder: pathlib.Path) -> pathlib.Path:
    """The drawing as a file the readers take: a .gz is unpacked into ``folder``."""
    if path.suffix != ".gz":
        return path
    target = folder / path.stem
    target.write_bytes(gzip.decompress(path.read_bytes()))
    return target


def read_quietly(path):
    from meshcore.io import read_geometry

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_geometry(path)


def check_triangulates(path):
    if path.name in REFUSED:
        with pytest.raises(InputError, match=REFUSED[path.name]):
            read_quietly(path)
        return
    geometry = read_quietly(path)
    mesh = meshcore.triangulate(geometry)
    mesh.validate()
    assert mesh.n_triangles > 0 and len(geometry.region_points) > 0
    p = mesh.points[mesh.triangles]
    u, w = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    assert (u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0] > 0).all()


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_shipped_real_drawing_meshes(path, tmp_path):
    check_triangulates(unpacked(path, tmp_path))


@pytest.mark.skipif(not EXTRA, reason="no further drawings ($LEPPMESH_DRAWINGS or "
                    "../shared/drawings): those whose licence we cannot ship are fetched")
@pytest.mark.parametrize("path", EXTRA, ids=[p.name for p in EXTRA])
def test_a_further_real_drawing_meshes(path):
    check_triangulates(path)


def test_every_shipped_drawing_names_its_source_and_licence():
    rows = [line.split("\t") for line in (COMMITTED / "SOURCES.tsv").read_text().splitlines()]
    header, rows = rows[0], rows[1:]
    assert header == ["file", "repository", "commit", "path", "licence"]
    assert sorted(row[0] for row in rows) == [p.name for p in SHIPPED]
    for row in rows:
        assert len(row[2]) == 40, row
        licence = row[4].split("(")[1].rstrip(")")
        assert (COMMITTED / licence).exists(), row
        assert "MIT License" in (COMMITTED / licence).read_text()


@pytest.fixture(scope="module")
def refined(tmp_path_factory):
    """name -> (mesh, .msh path) for the REFINED drawings, meshed as `leppmesh mesh` does."""
    folder = tmp_path_factory.mktemp("refined")
    done = {}
    for name in REFINED:
        path = unpacked(COMMITTED / (name + ".gz"), folder)
        geometry = read_quietly(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = meshcore.mesh_geometry(geometry, stats=False)
        msh = folder / (path.stem + ".msh")
        from meshcore.io import write_mesh

        write_mesh(result.mesh, msh, geometry=geometry)
        result.mesh.take_names(geometry)
        done[name] = (result.mesh, msh)
    return done


@pytest.mark.parametrize("name", REFINED)
def test_a_real_drawing_refines_to_the_guarantees(refined, name):
    mesh, _ = refined[name]
    check_mesh(mesh)
    check_quality(mesh, 30.0)
    check_nonobtuse(mesh)


@pytest.mark.parametrize("name", REFINED)
def test_gmsh_opens_the_msh_of_a_real_drawing(refined, name):
    gmsh = pytest.importorskip("gmsh")
    mesh, msh = refined[name]
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(msh))
        tags, _, _ = gmsh.model.mesh.getNodes()
        types, elements, _ = gmsh.model.mesh.getElements(2)
        groups = {gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
    finally:
        gmsh.finalize()
    assert len(tags) == mesh.n_vertices
    assert list(types) == [2] and len(elements[0]) == mesh.n_triangles
    assert "" not in groups and len(groups) >= 2


@pytest.mark.parametrize("name", REFINED)
def test_fipy_opens_the_msh_of_a_real_drawing(refined, name, monkeypatch):
    fipy = pytest.importorskip("fipy")
    mesh, msh = refined[name]
    # FiPy runs `gmsh --version`: the gmsh package's command, beside this Python.
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable) + os.pathsep
                       + os.environ.get("PATH", ""))
    fipy_mesh = fipy.Gmsh2D(str(msh))
    assert fipy_mesh.numberOfCells == mesh.n_triangles
    assert np.isclose(float(fipy_mesh.cellVolumes.sum()), mesh.area(), rtol=1e-12)
    for region in np.unique(mesh.regions):
        names = [n for n, cells in fipy_mesh.physicalCells.items()
                 if np.asarray(cells).sum() == (mesh.regions == region).sum()]
        assert names, region


def test_devsim_opens_the_msh_of_a_real_drawing(refined):
    os.environ.setdefault("DEVSIM_MATH_LIBS", "libopenblas.so.0:liblapack.so.3:libblas.so.3")
    devsim = pytest.importorskip("devsim", exc_type=ImportError)
    from meshcore.io.names import physical_groups

    mesh, msh = refined["ezdxf-forms.dxf"]
    region_names = physical_groups(mesh).region_names()
    devsim.create_gmsh_mesh(mesh="forms", file=str(msh))
    for region_name in region_names.values():
        devsim.add_gmsh_region(gmsh_name=region_name, mesh="forms", region=region_name,
                               material="oxide")
    devsim.finalize_mesh(mesh="forms")
    devsim.create_device(mesh="forms", device="forms")
    regions = devsim.get_region_list(device="forms")
    n_nodes = sum(len(devsim.get_node_model_values(device="forms", region=r, name="x"))
                  for r in regions)
    assert sorted(regions) == sorted(region_names.values())
    # Each region holds its own nodes; with one region, every vertex once.
    assert n_nodes >= mesh.n_vertices
