"""leppmesh's desktop editor and visualiser (PySide6 + pyqtgraph) over :mod:`meshcore`.

The app holds no meshing logic: it edits a geometry, hands it to ``meshcore`` and draws what
comes back. Input tools only report what the user drew; the main window turns that into undo
commands on the :class:`app.document.Document`; views redraw when the document changes.
"""
