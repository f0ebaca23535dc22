"""Meshing off the GUI thread, with progress and cancel.

The job calls ``meshcore.triangulate`` (the same entry point as the command line). Cancel is
cooperative: the progress callback raises when the user has cancelled, which unwinds the core
at its next report; a result that arrives after a cancel is dropped.
"""

from __future__ import annotations

import inspect

from PySide6 import QtCore


class Cancelled(Exception):
    """Raised inside the progress callback to stop a cancelled run."""


def run_meshing(geometry, min_angle: float, max_area: float | None, progress=None,
                with_cdt: bool = True) -> dict:
    """Mesh a geometry; returns {"mesh": final, "stages": {"delaunay": cdt, "final": final}}.

    The constrained Delaunay triangulation is the paper's first stage; when refinement was
    asked for, it is computed too so the statistics can show both.
    """
    from meshcore import triangulate

    accepts_progress = "progress" in inspect.signature(triangulate).parameters
    kwargs = {"progress": progress} if accepts_progress and progress is not None else {}
    refine = min_angle > 0 or max_area is not None
    stages = {}
    if not refine or with_cdt:
        cdt = triangulate(geometry, **kwargs)
        stages["delaunay"] = cdt
    if refine:
        mesh = triangulate(geometry, min_angle=min_angle, max_area=max_area, **kwargs)
        stages["final"] = mesh
    else:
        mesh = stages["delaunay"]
    return {"mesh": mesh, "stages": stages}


class MeshJob(QtCore.QThread):
    """One meshing run in a thread. Signals arrive in the GUI thread (queued)."""

    progressed = QtCore.Signal(float, str)
    succeeded = QtCore.Signal(object)
    failed = QtCore.Signal(object)
    cancelled = QtCore.Signal()

    def __init__(self, geometry, min_angle: float, max_area: float | None, parent=None):
        super().__init__(parent)
        self.geometry = geometry
        self.min_angle = min_angle
        self.max_area = max_area
        self._cancel = False

    def cancel(self) -> None:
        self._cancel = True

    def _progress(self, fraction: float, message: str = "") -> None:
        if self._cancel:
            raise Cancelled()
        self.progressed.emit(float(fraction), str(message))

    def run(self) -> None:
        try:
            result = run_meshing(self.geometry, self.min_angle, self.max_area, self._progress)
        except Cancelled:
            self.cancelled.emit()
        except Exception as error:  # noqa: BLE001 - every failure is reported, none crashes
            if self._cancel:
                self.cancelled.emit()
            else:
                self.failed.emit(error)
        else:
            if self._cancel:
                self.cancelled.emit()
            else:
                self.succeeded.emit(result)
