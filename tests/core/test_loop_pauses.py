"""The refinement loop's core, compiled without numba's runtime, cannot allocate: when a step
needs a longer array it hands back to its caller, which grows the array, and goes on where it
stopped (meshcore.refinement.loop, Pause). Runs on work arrays too short for their steps pause
in every such place, and must make the meshes that runs with room make."""

from __future__ import annotations

import numpy as np
import pytest

from meshcore import triangulate
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner
from meshcore.refinement.state import QUEUE_WIDTH, Field


def arrays(mesh):
    n_v, n_t = mesh.n_vertices, mesh.n_triangles
    return (mesh._points[:n_v], mesh._tri[: 3 * n_t], mesh._twin[: 3 * n_t],
            mesh._marker[: 3 * n_t], mesh._component[:n_t], mesh._vedge[:n_v],
            mesh._vertex_marker[:n_v], mesh._vertex_apex[:n_v])


def tighten(refiner):
    """Leave the refiner's work arrays no room: the Lepp path holds two triangles, the flip
    log one flip, the Lepp queue only the rows seeded, the obtuse queue (in the Lepp stage,
    the first-in first-out queue of the triangles too large) none."""
    tail = int(refiner.state[Field.TAIL])
    assert refiner.state[Field.HEAD] == 0
    refiner.queue = refiner.queue[:tail].copy()
    refiner.obtuse_queue = np.zeros((0, QUEUE_WIDTH), np.int32)
    refiner.path = np.zeros(2, np.int32)
    refiner.flips = np.zeros(2, np.int32)
    return (refiner.queue.shape[0], refiner.obtuse_queue.shape[0], refiner.path.shape[0],
            refiner.flips.shape[0])


@pytest.mark.parametrize("name, max_area", [("circles", 0.03), ("strip", None),
                                            ("angles", None)])
def test_a_run_on_tight_work_arrays_makes_the_same_mesh(name, max_area):
    cdt = triangulate(read_geometry(example_path(name)))
    roomy = Refiner(cdt, min_angle=30, max_area=max_area)
    roomy.run_to_end()
    tight = Refiner(cdt, min_angle=30, max_area=max_area)
    before = tighten(tight)
    tight.run_to_end()
    after = (tight.queue.shape[0], tight.obtuse_queue.shape[0], tight.path.shape[0],
             tight.flips.shape[0])
    # Each array grew: the core paused for it (a Lepp of three triangles or more, a second
    # flip, a push on a full queue) and went on.
    assert all(a > b for a, b in zip(after, before, strict=True)), (before, after)
    assert tight.n_inserted == roomy.n_inserted
    assert np.array_equal(tight.state[Field.COUNTS:], roomy.state[Field.COUNTS:])
    for x, y in zip(arrays(tight.mesh), arrays(roomy.mesh), strict=True):
        assert x.shape == y.shape and np.array_equal(x, y)


def test_stepping_on_tight_work_arrays_makes_the_same_steps():
    cdt = triangulate(read_geometry(example_path("circles")))
    roomy = Refiner(cdt, min_angle=30, max_area=0.1)
    tight = Refiner(cdt, min_angle=30, max_area=0.1)
    before = tighten(tight)
    roomy_events = list(iter(roomy.step, None))
    tight_events = list(iter(tight.step, None))
    assert tight.flips.shape[0] > before[3] and tight.path.shape[0] > before[2]
    # Every step, those paused in their flips or their star too, reports what it did.
    assert len(tight_events) == len(roomy_events)
    for a, b in zip(tight_events, roomy_events, strict=True):
        assert dict(a) == dict(b)
    for x, y in zip(arrays(tight.mesh), arrays(roomy.mesh), strict=True):
        assert x.shape == y.shape and np.array_equal(x, y)
