"""Load the compiled kernels the app needs in a background thread, once per process.

The first call of a numba kernel loads it from numba's cache (or, in a process without the
ahead-of-time module, compiles it): tens of milliseconds each, and opening the first example
calls about twenty of them (triangulation, the stepping call, the display arrays, the
rasteriser). Before that, an ahead-of-time process switches to numba (meshcore._compile) the first
time the app calls a kernel it has no export for, which every session does (the stepping
call, meshcore.voronoi, the app's own kernels): about 2 s, a third of it numba importing
scipy. Done in the GUI thread that is a freeze of the window; done here first thing, on a
tiny mesh, while the window comes up, it costs the GUI thread little (numba's loader spends
much of its time in LLVM calls that release the GIL). A kernel the GUI thread needs before
the thread got to it waits for the switch or numba's compiler lock, as it would have waited
for the load anyway; :func:`when_ready` runs a callback in the GUI thread once all is loaded.
"""

from __future__ import annotations

import atexit
import threading

import numpy as np

_thread: threading.Thread | None = None
_lock = threading.Lock()
_done = threading.Event()


def start() -> threading.Thread:
    """Start the warm-up (only the first call in a process does anything)."""
    global _thread
    with _lock:
        if _thread is None:
            _thread = threading.Thread(target=_run, name="leppmesh-warmup", daemon=True)
            _thread.start()
            # Let it finish loading before the interpreter shuts down (it takes seconds).
            atexit.register(_thread.join, 30.0)
        return _thread


def done() -> bool:
    """Whether the warm-up has finished (or failed: then the kernels load when first used)."""
    return _done.is_set()


def when_ready(callback, poll_ms: int = 20) -> None:
    """Call ``callback()`` in the calling (GUI) thread once the warm-up is done (at once when
    it is; it is started if it was not)."""
    from PySide6 import QtCore

    start()
    if done():
        callback()
        return
    timer = QtCore.QTimer()
    timer.setInterval(poll_ms)

    def poll():
        if done():
            timer.stop()
            _pending.discard(timer)
            callback()

    timer.timeout.connect(poll)
    _pending.add(timer)
    timer.start()


_pending: set = set()


def _run() -> None:
    try:
        warm()
    except Exception:  # noqa: BLE001, S110 - a failed warm-up only means a later load
        pass
    finally:
        _done.set()


def warm() -> None:
    """Call every kernel the app's drawing and stepping use, on a tiny mesh.

    Without Qt (meshcore, app.model.mesh_data, app.raster and app.loops only), so that the build
    (setup.py) can run it too, as ``python -m app.warmup``: the kernels then sit in numba's
    cache beside the installed package, and the app's first step loads them."""
    import importlib

    from meshcore import _compile

    # Every session needs numba (see the module docstring): switch now, not at the first
    # kernel call without an export. Every kernel module is imported first: one imported
    # while another thread switches would keep kernels the switch did not reach.
    for name in _compile.kernel_modules():
        importlib.import_module(name)
    _compile.require_jit("the app steps and draws through numba code")
    from meshcore.cdt import build_cdt
    from meshcore.geometry import Geometry
    from meshcore.quality import stage_row
    from meshcore.refine import Refiner

    from . import loops, raster
    from .model.mesh_data import MeshChange, MeshData

    square = Geometry(np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]),
                      [(0, 1), (1, 2), (2, 3), (3, 0)], region_points=[(0.5, 0.5)],
                      region_ids=[1])
    refiner = Refiner(build_cdt(square), min_angle=30.0, max_area=0.05)
    refiner.peek()
    for _ in range(3):
        if refiner.step() is None:
            break
    refiner.peek()
    refiner.back()
    mesh = refiner.mesh.copy()
    stage_row(mesh, 30.0)
    data = MeshData(mesh, 30.0)
    for name in ("small_angle_mask", "boundary_obtuse_mask", "interface_obtuse_mask",
                 "constrained", "boundary_centres", "region_ids", "max_angles", "edges"):
        getattr(data, name)
    data.stage_row(30.0)
    image = np.zeros((8, 8, 4), np.uint8)
    xs, ys = raster.device_coordinates(data.points, 8.0, -8.0, 0.0, 8.0)
    index = np.zeros(data.n_triangles, np.int32)
    palette = np.stack([raster.premultiplied("#8ecae6", 150)])
    raster.fill_triangles(image, xs, ys, data.triangles, index, palette, 0, 0, 8, 8)
    raster.draw_edges(image, xs, ys, data.triangles, data.twins, data.small_angle_mask, True,
                      palette[0], 0, 0, 8, 8)
    raster.draw_edges(image, xs, ys, data.triangles, data.twins, np.zeros(0, np.bool_), False,
                      palette[0], 0, 0, 8, 8)
    ids = raster.triangles_touching(xs, ys, data.triangles, 2, 2, 6, 6)
    for mask, rim in ((data.small_angle_mask, True), (np.zeros(0, np.bool_), False)):
        raster.draw_edges_of(image, xs, ys, data.triangles, data.twins, ids, mask, rim,
                             palette[0], 2, 2, 6, 6)
    # The outline loops of app.paths (which imports Qt) go through this kernel.
    loops.warm_up()
    # Opening a file: the point locator (the region of a seed, a centre off its triangle)
    # and the healing's spatial tree (shapely: ~0.1 s to import), which would otherwise
    # load in the GUI thread when the first example opens.
    from meshcore import voronoi

    voronoi.TriangleLocator(data.points, data.triangles).locate(
        np.array([[0.5, 0.5]]), data.regions, data.regions[:1])
    # A stepped snapshot: the patching path and the statistics row it takes (last: it
    # takes the arrays of ``data`` over, which is not to be read afterwards).
    data.key = "before"
    event = refiner.step()
    if event is not None:
        stepped = MeshData.after_change(data, refiner.mesh.copy(), MeshChange(
            "before", "after", np.asarray(event["new_triangles"], np.int64)), 30.0)
        stepped.stage_row(30.0)
        _ = stepped.constrained, stepped.boundary_centres
    try:
        import shapely  # noqa: F401
    except ImportError:
        # The package's build environment (setup.py runs this warm-up) has numba and numpy
        # only; the installed app has shapely, and imports it here.
        pass


if __name__ == "__main__":
    warm()
