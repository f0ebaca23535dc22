"""Meshes stay bit for bit what they were: every bundled example and every benchmark job
(at a size small enough for the suite) is meshed, and a digest of its arrays compared with
tests/core/mesh_digests.json.

The digests were written from commit fde1e0e, before the refinement core was reorganised
(issue 17), so any change to the algorithm's arithmetic, order of work or tie-breaking shows
here as a changed digest. A deliberate change to the meshes rewrites the file:

    PYTHONPATH=. python tests/core/test_mesh_digests.py --write

and says why in its commit.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
DIGESTS = Path(__file__).resolve().parent / "mesh_digests.json"


def _bench(name: str):
    if str(BENCH) not in sys.path:
        sys.path.insert(0, str(BENCH))
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def mesh_digest(mesh) -> str:
    """sha256 of the mesh's arrays, each with its dtype and shape."""
    h = hashlib.sha256()
    for name in ("points", "triangles", "markers", "regions", "components", "vertex_markers"):
        a = np.ascontiguousarray(getattr(mesh, name))
        h.update(f"{name} {a.dtype.str} {a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _geometry_job(geometry, **options):
    def run():
        from meshcore import mesh_geometry

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = mesh_geometry(geometry(), stats=False, **options)
        return result.mesh, result.inserted

    return run


def _example(path: Path):
    def geometry():
        from meshcore.io import read_geometry

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return read_geometry(path)

    return geometry


def _refiner_job(max_area: float, stepped: bool):
    """bench_stepping's job, run to the end at once or one step() per insertion (the app's
    path): the two must give the same digest."""
    def run():
        from meshcore import triangulate
        from meshcore.refine import Refiner

        cdt = triangulate(_bench("bench_stepping").square_with_circle())
        refiner = Refiner(cdt, min_angle=30, max_area=max_area)
        if stepped:
            while refiner.step() is not None:
                pass
        else:
            refiner.run_to_end()
        return refiner.mesh, refiner.inserted()

    return run


def _delaunay_job(n: int):
    def run():
        from meshcore import delaunay

        return delaunay(_bench("bench_core").random_points(n)), {}

    return run


def _cdt_job(make):
    def run():
        from meshcore import triangulate

        return triangulate(make().geometry()), {}

    return run


def _healed_job():
    def geometry():
        heal = _bench("bench_heal")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return heal.ours(heal.damaged_map(200)).geometry

    return _geometry_job(geometry, min_angle=30)


def _loop(first, count):
    return [(first + i, first + (i + 1) % count) for i in range(count)]


def _case_geometries() -> dict:
    """Small inputs that take the postprocess cases the examples do not (the geometries of
    tests/core/test_obtuse.py)."""
    import math

    from meshcore import Geometry

    fan_v = [(-8.0, 0.0), (0.0, 0.0), (8.0, 0.0), (8.0, 8.0), (-8.0, 8.0)]
    fan_s = _loop(0, 5)
    for i, degrees in enumerate(range(60, 130, 10)):
        length = 5.0 if i % 2 == 0 else 3.0
        a = math.radians(degrees)
        fan_v.append((length * math.cos(a), length * math.sin(a)))
        fan_s.append((1, len(fan_v) - 1))
    return {
        "2-edge": lambda: Geometry([(0, 0), (4, 0), (4, 3), (0, 3), (0.3, 0.6)], _loop(0, 5)),
        "3-edge": lambda: Geometry(
            [(0, 0), (6, 0), (6, 6), (0, 6), (2, 2), (4, 2), (3.3, 2.4)],
            _loop(0, 4) + [(4, 5), (5, 6), (6, 4)]),
        "interface": lambda: Geometry(
            [(0, 0), (4, 0), (4, 4), (0, 4), (0, 2), (4, 2), (2, 2.3)],
            [(0, 1), (1, 5), (5, 2), (2, 3), (3, 4), (4, 0), (4, 5)]),
        "convergent": lambda: Geometry(fan_v, fan_s),
    }


def jobs() -> dict:
    """name -> a function returning (mesh, insertions per case)."""
    from meshcore.examples import EXAMPLES_DIR

    found = {}
    for path in sorted(EXAMPLES_DIR.iterdir()):
        if path.suffix not in (".poly", ".json", ".dxf", ".svg"):
            continue
        found[f"example {path.name}"] = _geometry_job(_example(path))
        if path.suffix == ".poly":
            found[f"example {path.name} midpoint"] = _geometry_job(
                _example(path), lepp_point="midpoint")
            found[f"example {path.name} lepp only, 20 degrees"] = _geometry_job(
                _example(path), min_angle=20, nonobtuse=False)
    for case, geometry in _case_geometries().items():
        for degrees in (0, 30):
            found[f"case {case} at {degrees} degrees"] = _geometry_job(
                geometry, min_angle=degrees)
    core = _bench("bench_core")
    found["bench_core delaunay 2000"] = _delaunay_job(2000)
    found["bench_core cdt-circles 3"] = _cdt_job(lambda: core.circles_pslg(3, 16, 30))
    found["bench_core cdt-chords 2000"] = _cdt_job(lambda: core.chords_pslg(2000, 28))
    found["bench_core quality A=1e-3"] = _geometry_job(
        lambda: core.disc_square_pslg().geometry(), min_angle=30, max_area=1e-3)
    found["bench_pipeline job A=1e-3"] = _geometry_job(
        lambda: _bench("bench_pipeline").job_geometry(), min_angle=30, max_area=1e-3)
    found["bench_pipeline job A=1e-3, no angle"] = _geometry_job(
        lambda: _bench("bench_pipeline").job_geometry(), min_angle=0, max_area=1e-3)
    found["bench_stepping A=1.5e-3 batch"] = _refiner_job(1.5e-3, stepped=False)
    found["bench_stepping A=1.5e-3 stepped"] = _refiner_job(1.5e-3, stepped=True)
    found["bench_heal damaged map 200"] = _healed_job()
    return found


def record(name: str, run) -> dict:
    mesh, inserted = run()
    return {"digest": mesh_digest(mesh), "vertices": int(mesh.n_vertices),
            "triangles": int(mesh.n_triangles), "inserted": dict(sorted(inserted.items()))}


def _expected() -> dict:
    return json.loads(DIGESTS.read_text())


def test_every_job_has_a_digest():
    assert sorted(jobs()) == sorted(_expected())


@pytest.mark.parametrize("name", sorted(jobs()))
def test_mesh_is_bit_identical(name):
    expected = _expected()[name]
    assert record(name, jobs()[name]) == expected


def test_stepped_equals_batch():
    expected = _expected()
    assert (expected["bench_stepping A=1.5e-3 stepped"]["digest"]
            == expected["bench_stepping A=1.5e-3 batch"]["digest"])


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/core/test_mesh_digests.py --write")
    table = {name: record(name, run) for name, run in jobs().items()}
    DIGESTS.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(table)} digests to {DIGESTS}")
