"""Real solvers open our .msh as written: DEVSIM (box method) and FiPy (finite volumes).

The code is the README's "Use with DEVSIM / FiPy" section, read from there and run once: it
meshes two dielectrics stacked in a square (an interface between them, contacts on top and
bottom, all named), writes the .msh, and each solver loads it, finds the regions, contacts and
interface by name, and solves Laplace's equation with two permittivities and fixed potentials;
the tests compare with the exact piecewise-linear solution.
"""

from __future__ import annotations

import os
import pathlib
import re
import sys

import numpy as np
import pytest

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"
SECTION = "## Use with DEVSIM / FiPy"

# DEVSIM finds its BLAS/LAPACK by DEVSIM_MATH_LIBS (make sets it; these are Debian's names).
os.environ.setdefault("DEVSIM_MATH_LIBS", "libopenblas.so.0:liblapack.so.3:libblas.so.3")


def readme_code() -> list[str]:
    text = README.read_text()
    start = text.index(SECTION)
    end = text.find("\n## ", start + len(SECTION))
    blocks = re.findall(r"```python\n(.*?)```", text[start:end], flags=re.S)
    assert len(blocks) == 3, "the section has the mesh, DEVSIM and FiPy blocks"
    return blocks


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """The namespace the README's code leaves, run once (DEVSIM keeps its meshes and devices
    for the process)."""
    pytest.importorskip("devsim", exc_type=ImportError)
    pytest.importorskip("fipy")
    directory = tmp_path_factory.mktemp("solvers")
    # FiPy runs `gmsh --version`: the gmsh package's command, beside this Python (its script
    # runs `python`, which must be this one too).
    path = os.environ.get("PATH", "")
    os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + path
    here = os.getcwd()
    os.chdir(directory)
    namespace: dict = {}
    try:
        for k, block in enumerate(readme_code()):
            exec(compile(block, f"README.md (block {k + 1} of '{SECTION}')", "exec"),
                 namespace)
    finally:
        os.chdir(here)
        os.environ["PATH"] = path
    namespace["directory"] = directory
    return namespace


def test_the_msh_holds_only_what_devsim_reads(solved):
    text = (solved["directory"] / "stack.msh").read_text()
    sections = re.findall(r"^\$(\w+)$", text, flags=re.M)
    assert sections == ["MeshFormat", "EndMeshFormat", "PhysicalNames", "EndPhysicalNames",
                        "Nodes", "EndNodes", "Elements", "EndElements"]
    assert text.startswith("$MeshFormat\n2.2 0 8\n")
    names = re.findall(r'^(\d) (\d+) "(.*)"$', text, flags=re.M)
    assert names == [("2", "1", "oxide"), ("2", "2", "nitride"), ("1", "1", "boundary_1"),
                     ("1", "2", "substrate"), ("1", "3", "gate"), ("1", "4", "interface")]


def test_devsim_finds_the_groups_by_name_and_solves_exactly(solved):
    import devsim

    assert sorted(devsim.get_region_list(device="stack")) == ["nitride", "oxide"]
    assert sorted(devsim.get_contact_list(device="stack")) == ["gate", "substrate"]
    assert list(devsim.get_interface_list(device="stack")) == ["interface"]
    mesh = solved["mesh"]
    n_interface = len(np.unique(mesh.segments[mesh.segment_markers == 4]))
    # Each region holds its own triangles; the interface nodes are in both.
    h = solved["h"]
    y_oxide = np.array(devsim.get_node_model_values(device="stack", region="oxide", name="y"))
    y_nitride = np.array(devsim.get_node_model_values(device="stack", region="nitride",
                                                      name="y"))
    assert y_oxide.max() == h and y_nitride.min() == h
    assert (y_oxide == h).sum() == (y_nitride == h).sum() == n_interface
    # The exact solution is piecewise linear: the box method with leppmesh's Voronoi faces
    # reproduces it to rounding (the potentials are of order 1 V).
    error = solved["error_leppmesh_couplings"]
    print(f"DEVSIM max error: {error:.2e} V with leppmesh's couplings, "
          f"{solved['error_devsim_couplings']:.2e} V with DEVSIM's own")
    assert error < 1e-10
    # leppmesh's couplings are non-negative in every region (no negative Voronoi face on
    # its meshes), and so are DEVSIM's own.
    assert min(solved["leppmesh_couplings"]) >= 0
    for region in ("oxide", "nitride"):
        own = devsim.get_edge_model_values(device="stack", region=region, name="EdgeCouple")
        assert min(own) >= 0
    # DEVSIM's own unsigned couplings are exact only without obtuse triangles; this mesh has
    # some inside the layers (Delaunay allows them), so its error is larger, and says so.
    assert solved["error_devsim_couplings"] > error


def test_fipy_finds_the_groups_by_name_and_solves(solved):
    fipy_mesh, h = solved["fipy_mesh"], solved["h"]
    mesh = solved["mesh"]
    x, y = fipy_mesh.cellCenters.value
    oxide = np.asarray(fipy_mesh.physicalCells["oxide"])
    nitride = np.asarray(fipy_mesh.physicalCells["nitride"])
    assert oxide.sum() == (mesh.regions == 1).sum() and nitride.sum() == (mesh.regions == 2).sum()
    assert (y[oxide] < h).all() and (y[nitride] > h).all()
    fx, fy = fipy_mesh.faceCenters.value
    for name, marker, where in (("substrate", 2, 0.0), ("gate", 3, 1.0), ("interface", 4, h)):
        faces = np.asarray(fipy_mesh.physicalFaces[name])
        assert faces.sum() == (mesh.segment_markers == marker).sum()
        assert np.allclose(fy[faces], where, atol=1e-15)
    # Two-point fluxes between centroids are not exact on triangles: the error is the
    # method's (a few percent of the 1 V applied, 5.8% on this mesh since the off-centres of
    # issue 18 moved its points), not the file's (a file FiPy misread would be off by the
    # whole volt).
    error = solved["fipy_error"]
    print(f"FiPy max error at the cell centres: {error:.2e} V")
    assert error < 0.1
    potential = solved["potential"].value
    assert (potential > 0).all() and (potential < 1).all()
