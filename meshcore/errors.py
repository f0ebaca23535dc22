"""Typed exceptions of the meshing core.

Bad input is an expected outcome, not a bug: every reader and every geometry check raises an
:class:`InputError` whose message a user can act on (what is wrong, and where). The command line
turns these into one line on stderr and exit code 2; the app marks the spot on the canvas.
"""

from __future__ import annotations


class LeppmeshError(Exception):
    """Base class of every error leppmesh raises on purpose."""


class InputError(LeppmeshError):
    """Malformed or invalid input.

    ``path`` and ``line`` (1-based) locate the problem in a file, ``location`` (x, y) on the
    canvas; any of them may be None. ``str(error)`` is the one-line message the user sees,
    ``path:line: message``.
    """

    def __init__(
        self,
        message: str,
        path: str | None = None,
        line: int | None = None,
        location: tuple[float, float] | None = None,
    ):
        self.message = message
        self.path = path
        self.line = line
        self.location = location
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.path is not None:
            where = str(self.path)
            if self.line is not None:
                where += f":{self.line}"
        elif self.line is not None:
            where = f"line {self.line}"
        return f"{where}: {self.message}" if where else self.message

    def with_path(self, path: str) -> InputError:
        """The same error, now naming the file it came from."""
        self.path = str(path)
        self.args = (self._format(),)
        return self


class GeometryError(InputError):
    """The input parses but does not describe a meshable domain."""


class GroupNameError(InputError):
    """A physical group (a region, a segment marker) has a name a mesh file cannot carry:
    shared with another group, empty, or with a quote or a line break in it."""
class RepairWarning(UserWarning):
    """A repair made to the input (a drawing healed), naming the entity and where.

    ``kind`` says what was repaired ("crossing", "gap", "duplicate", ...), ``location`` is
    the point (x, y) to mark, ``path`` and ``line`` locate the entity in its file.
    ``str(warning)`` is the line the command line prints.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None,
                 kind: str = "", location: tuple[float, float] | None = None):
        self.message = message
        self.path = path
        self.line = line
        self.kind = kind
        self.location = location
        where = "" if path is None else str(path) + (f":{line}" if line is not None else "")
        super().__init__(f"{where}: {message}" if where else message)


class MeshingError(LeppmeshError):
    """An internal failure of the algorithm (a bug, not bad input)."""


class PointLimitError(LeppmeshError):
    """Refinement stopped because it would exceed the point cap; the mesh so far is kept."""

    def __init__(self, message: str, mesh=None):
        self.mesh = mesh
        super().__init__(message)
