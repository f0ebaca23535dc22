"""numba's side of :mod:`.records`, imported once the kernels are numba's: the structref type
class of every record (at module level, so that numba's cache can pickle the types of the
kernels that take one)."""

from __future__ import annotations

from numba import types
from numba.experimental import structref


@structref.register
class RecordType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


def parse(text: str):
    """numba's type for one of :mod:`.signatures`' type names (``"int32[::1]"``)."""
    dtype, _, dims = text.replace(" ", "").partition("[")
    scalar = getattr(types, dtype)
    if not dims:
        return scalar
    contiguous = slice(None, None, 1)
    n_before = dims.count(",")
    # A 1-tuple index would make a 1-d array F-ordered: numba looks at the first ::1.
    return scalar[(slice(None),) * n_before + (contiguous,)] if n_before else scalar[contiguous]
