"""leppmesh's meshing core: constrained Delaunay triangulation, Lepp-Delaunay refinement and
the nonobtuse-boundary postprocess, over half-edge arrays compiled with numba. No Qt here.

Names are loaded on first use, so ``import meshcore`` stays cheap (numba loads only when a
kernel is needed, and not even then while the ahead-of-time kernels are fresh: see
:mod:`meshcore._compile`).
"""

from __future__ import annotations

import importlib

from .errors import GeometryError, InputError, LeppmeshError, MeshingError, PointLimitError
from .geometry import Geometry

__all__ = [
    "Geometry",
    "Mesh",
    "triangulate",
    "mesh_geometry",
    "MeshResult",
    "Refiner",
    "delaunay",
    "LeppmeshError",
    "InputError",
    "GeometryError",
    "MeshingError",
    "PointLimitError",
    "ControlVolumes",
]

_LAZY = {
    "Mesh": ("meshcore.mesh", "Mesh"),
    "triangulate": ("meshcore.api", "triangulate"),
    "delaunay": ("meshcore.api", "delaunay"),
    "mesh_geometry": ("meshcore.api", "mesh_geometry"),
    "MeshResult": ("meshcore.api", "MeshResult"),
    "Refiner": ("meshcore.refine", "Refiner"),
    # The function control_volumes is not exported here: importing its module sets
    # meshcore.control_volumes to the module, which would shadow it. Import it from
    # meshcore.control_volumes.
    "ControlVolumes": ("meshcore.control_volumes", "ControlVolumes"),
}


def __getattr__(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'meshcore' has no attribute {name!r}")
