"""Meshing off the GUI thread, with progress and cancel.

The job calls ``meshcore.mesh_geometry`` (the same entry point as the command line): the
constrained Delaunay triangulation, then the Lepp-Delaunay refinement. Cancel is
cooperative: the progress callback raises when the user has cancelled, which unwinds the core
at its next report (the refinement reports every 10 ms or so); a result that arrives after a
cancel is dropped.
"""

from __future__ import annotations

import time

from PySide6 import QtCore

from meshcore.options import DEFAULT_VARIANT

# How long the worker sleeps at each progress report (seconds), so the GUI thread runs.
GUI_TURN = 0.001


class Cancelled(Exception):
    """Raised inside the progress callback to stop a cancelled run."""


def run_meshing(geometry, min_angle: float, max_area: float | None, progress=None,
                variant: str = DEFAULT_VARIANT):
    """``meshcore.mesh_geometry`` with the app's settings: a MeshResult (.mesh, .stages rows,
    .inserted per case, .seconds)."""
    from meshcore import mesh_geometry

    kwargs = {"progress": progress} if progress is not None else {}
    return mesh_geometry(geometry, min_angle=min_angle, max_area=max_area, variant=variant,
                         **kwargs)


class MeshJob(QtCore.QThread):
    """One meshing run in a thread. Signals arrive in the GUI thread (queued)."""

    progressed = QtCore.Signal(float, str)
    succeeded = QtCore.Signal(object)
    failed = QtCore.Signal(object)
    cancelled = QtCore.Signal()

    def __init__(self, geometry, min_angle: float, max_area: float | None, parent=None,
                 variant: str = DEFAULT_VARIANT):
        super().__init__(parent)
        self.geometry = geometry
        self.min_angle = min_angle
        self.max_area = max_area
        self.variant = variant
        self._cancel = False

    def cancel(self) -> None:
        self._cancel = True

    def _progress(self, fraction: float, message: str = "") -> None:
        if self._cancel:
            raise Cancelled()
        self.progressed.emit(float(fraction), str(message))
        # The core calls this between chunks of about 10 ms, each holding the GIL: a short
        # sleep hands it over for sure (a bare release is often won back by this thread
        # before the GUI thread wakes).
        time.sleep(GUI_TURN)

    def run(self) -> None:
        try:
            result = run_meshing(self.geometry, self.min_angle, self.max_area, self._progress,
                                 self.variant)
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
