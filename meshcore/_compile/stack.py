"""``stack_doubles(n)``: a work array of ``n`` doubles on the calling kernel's stack.

The exact predicates' slow stages need a few hundred doubles of scratch per call; ``np.empty``
costs a heap allocation and numba's reference counting each time, which is most of a stage
that runs millions of times on cocircular input. In compiled code this is an ``alloca`` in
the caller's entry block (the overload is inlined into the caller, so the memory lives as
long as the calling kernel's frame), wrapped as an array without a memory owner. ``n`` must
be a compile-time constant. In plain Python (``NUMBA_DISABLE_JIT=1``) it is ``np.empty(n)``.

Importing this module registers the overload with numba once the kernels are numba's; only a
kernel module imports it (importing it decides the process's kernel mode, as a kernel's
decorator does).
"""

from __future__ import annotations

import numpy as np

from . import dispatch


def stack_doubles(n):
    return np.empty(n)


def _install() -> None:
    import numba
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic, overload

    @intrinsic
    def _alloca_doubles(typingctx, n):
        if not isinstance(n, types.IntegerLiteral):
            return None
        size = n.literal_value

        def codegen(context, builder, signature, args):
            double = context.get_value_type(types.float64)
            return cgutils.alloca_once(builder, double, size=size)

        return types.CPointer(types.float64)(n), codegen

    @overload(stack_doubles, inline="always")
    def _stack_doubles(n):
        if not isinstance(n, types.IntegerLiteral):
            return None
        size = n.literal_value

        def impl(n):
            return numba.carray(_alloca_doubles(size), size)

        return impl


dispatch.when_jit(_install)
