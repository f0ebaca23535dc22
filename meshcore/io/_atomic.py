"""Write files whole or not at all.

Every writer of :mod:`meshcore.io` goes through :func:`atomic_paths`: the data goes to a
temporary file in the destination's own directory (so the final rename never crosses a file
system), and only when every file of the set is complete are they renamed over their
destinations with :func:`os.replace`. On any failure, Ctrl-C included, the temporaries are
removed and the destinations keep whatever they held before.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator


@contextlib.contextmanager
def atomic_paths(*paths: str | os.PathLike) -> Iterator[list[str]]:
    """Yield one temporary path per destination; rename them all into place on success.

    A file set (Triangle's .node/.ele/.poly) is renamed file by file: each file is atomic, and
    a failure before the first rename leaves all destinations untouched.
    """
    destinations = [os.fspath(p) for p in paths]
    temporaries: list[str] = []
    try:
        for destination in destinations:
            directory = os.path.dirname(os.path.abspath(destination))
            handle, temporary = tempfile.mkstemp(
                prefix="." + os.path.basename(destination) + ".", suffix=".part", dir=directory
            )
            os.close(handle)
            temporaries.append(temporary)
        yield temporaries
        for temporary, destination in zip(temporaries, destinations, strict=True):
            # mkstemp creates files readable by the owner only; give the result the
            # permissions an ordinary open() would have.
            os.chmod(temporary, 0o666 & ~_umask())
            os.replace(temporary, destination)
    except BaseException:
        for temporary in temporaries:
            with contextlib.suppress(OSError):
                os.remove(temporary)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
