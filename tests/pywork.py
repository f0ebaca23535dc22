"""How much Python work a call does, counted: the interpreter's function calls (Python and
built-in) while it runs. Unlike its time on a shared machine, the count is the same on every
run, so a test can bound it: a loop over lines or triangles in Python shows up as a count
that grows with the input."""

from __future__ import annotations

import sys


def python_calls(function, *args, **kwargs):
    """(function's result, the number of Python and built-in calls it made)."""
    count = 0

    def profile(frame, event, arg):
        nonlocal count
        if event in ("call", "c_call"):
            count += 1

    previous = sys.getprofile()
    sys.setprofile(profile)
    try:
        result = function(*args, **kwargs)
    finally:
        sys.setprofile(previous)
    return result, count
