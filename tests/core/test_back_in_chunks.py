"""Refiner.back(progress=..., chunk=...): the replay in chunks (for a worker thread that must
let the GUI thread run) lands on the same state as the replay in one go."""

import numpy as np

from meshcore.cdt import build_cdt
from meshcore.examples import example_path
from meshcore.io import read_geometry
from meshcore.refine import Refiner


def test_back_in_chunks_is_the_same_undo():
    geometry = read_geometry(example_path("circles"))
    one, chunked = (Refiner(build_cdt(geometry), max_area=0.01) for _ in range(2))
    one.run_to_end()
    chunked.run_to_end()
    end = one.n_inserted
    assert end > 600
    calls = []
    assert one.back()
    assert chunked.back(progress=lambda n, nv: calls.append((n, nv)), chunk=50)
    assert chunked.n_inserted == one.n_inserted == end - 1
    # The replay went from the last checkpoint in chunks of 50, reporting after each.
    assert len(calls) >= 2 and all(b - a <= 50 for (a, _), (b, _) in zip(calls, calls[1:]))
    for name in ("points", "triangles", "twins", "markers", "regions"):
        np.testing.assert_array_equal(getattr(chunked.mesh, name), getattr(one.mesh, name))
    assert chunked.peek() == one.peek()
    assert chunked.step() == one.step()
    assert chunked.peek() is None and one.peek() is None
