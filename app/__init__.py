"""leppmesh's desktop editor and visualiser (PySide6 + pyqtgraph) over :mod:`meshcore`.

The app holds no meshing logic: it edits a geometry, hands it to ``meshcore`` and draws what
comes back. Its model has no Qt (:mod:`app.model`). Input tools only report what the user
drew; the editing controller (:mod:`app.controllers.editing`) turns that into edits of the
document, recorded in its undo history; views redraw when the document changes.
"""
