"""Records: named arrays that kernels pass around as one argument.

A kernel that hands many arrays to an inlined helper pays for each of them: numba's inlining
binds every parameter to a new variable, which takes a reference (an atomic increment before
the call and a decrement after it, two calls into numba's runtime per array) that its
reference-count pruning cannot remove across the helper's branches. A record is one
reference: the helper reads ``work.tri[e]`` through it, and numba prunes the reference each
such read takes (it dies in the block that took it). ``benchmarks/bench_records.py``
measures the difference (a helper given ten arrays, one record, or none); in the refinement
loop, whose steps call a dozen such helpers, passing them arrays cost 7% more instructions
per run than passing the record (benchmarks/RESULTS.md, "The refinement loop's helpers").

:func:`record` declares one, field by field with the types of :mod:`.signatures`. Kernels
construct it (``Work(points, tri, ...)``), read and assign its fields (``work.queue =
longer``), and may return it to Python (a JIT process then holds numba's structref; the
type for signatures is :func:`numba_type`). Constructed in Python, and under
``NUMBA_DISABLE_JIT=1`` everywhere, it is a plain object with the same fields, so the kernels
run unchanged as Python. Records never cross an exported signature
(``numba.pycc`` exports flat arrays and scalars only): an exported kernel builds the record
from its arguments.
"""

from __future__ import annotations

import sys

from . import dispatch
from .signatures import parse_argument_type


def record(name: str, fields: list[tuple[str, str]], doc: str = ""):
    """A record type named ``name`` with ``fields``, (field name, type) pairs in the order its
    constructor takes them. Returns the class that kernels and Python construct."""
    for field, text in fields:
        parse_argument_type(text)
        if field in _RESERVED:
            raise ValueError(f"a record field cannot be named {field!r}")
    names = tuple(field for field, _ in fields)

    def __init__(self, *values):
        if len(values) != len(names):
            raise TypeError(f"{name} takes {len(names)} fields ({', '.join(names)}), "
                            f"not {len(values)}")
        for field, value in zip(names, values, strict=True):
            setattr(self, field, value)

    module = sys._getframe(1).f_globals.get("__name__", __name__)
    cls = type(name, (), {"__slots__": names, "__init__": __init__, "__doc__": doc,
                          "__module__": module, "FIELDS": tuple(fields)})
    dispatch.when_jit(lambda: _register(cls))
    return cls


def numba_type(cls):
    """The numba type of a record declared by :func:`record` (in a JIT process)."""
    return _types[cls]


# Names the generated constructor uses for itself.
_RESERVED = {"made", "new", "record_type"}
# numba's type of each record class registered.
_types: dict = {}


def _register(cls) -> None:
    """Teach numba to construct ``cls`` in compiled code, as a structref of its fields."""
    from numba.experimental import structref
    from numba.extending import overload

    from . import record_types

    record_type = record_types.RecordType(
        [(field, record_types.parse(text)) for field, text in cls.FIELDS])
    _types[cls] = record_type
    names = [field for field, _ in cls.FIELDS]
    # numba's structref.define_constructor, with the type fixed by the declaration (not
    # taken from the arguments) and for a class that is not numba's proxy.
    arguments = ", ".join(names)
    assignments = "\n".join(f"        made.{field} = {field}" for field in names)
    source = (f"def constructor({arguments}):\n"
              f"    def build({arguments}):\n"
              f"        made = new(record_type)\n{assignments}\n"
              f"        return made\n"
              f"    return build\n")
    namespace = {"new": structref.new, "record_type": record_type}
    exec(source, namespace)
    overload(cls)(namespace["constructor"])
