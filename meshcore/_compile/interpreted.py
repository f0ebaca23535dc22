"""Calling the interpreter from compiled code: :func:`interpreted`, numba's ``objmode`` for one
call, in a form ``numba.pycc`` compiles too (pycc refuses an ``objmode`` block in an exported
function, and one in a function it calls crashes the module when it runs: its numba
environment is missing there)."""

from __future__ import annotations

from . import dispatch


def interpreted(signature: str):
    """Declare a module-level Python function callable from compiled kernels, where it runs in
    the interpreter.

    ``signature`` is numba's, e.g. ``"boolean(float64, float64)"``; compiled callers convert
    their arguments to it. Python callers, and kernels under ``NUMBA_DISABLE_JIT=1``, just
    call the function. In compiled code the call holds the GIL, finds the function by module
    and name, and lets an exception it raises propagate out of the kernel.
    """

    def declare(function):
        if "." in function.__qualname__:
            raise TypeError(f"{function.__qualname__} must be a module-level function")
        dispatch.when_jit(lambda: _register(function, signature))
        return function

    return declare


def _register(function, signature: str) -> None:
    """Teach numba the type of ``function`` and how to call it through the Python C API."""
    from numba.core import cgutils, sigutils
    from numba.core.imputils import lower_builtin
    from numba.core.typing.templates import AbstractTemplate, infer_global

    argument_types, return_type = sigutils.normalize_signature(signature)
    typed = return_type(*argument_types)
    module_name, name = function.__module__, function.__qualname__

    # An explicit key: numba's default (the function itself) wants it bound in its module
    # already, and the decorator runs before that.
    key = f"meshcore._compile.interpreted:{module_name}.{name}"

    @infer_global(function, typing_key=key)
    class _Typing(AbstractTemplate):
        def generic(self, args, kws):
            return typed

    @lower_builtin(key, *argument_types)
    def _call(context, builder, sig, args):
        pyapi = context.get_python_api(builder)
        gil = pyapi.gil_ensure()
        module = pyapi.import_module(context.insert_const_string(builder.module, module_name))
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, module)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        callee = pyapi.object_getattr_string(module, name)
        pyapi.decref(module)
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, callee)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        boxed = [pyapi.from_native_value(t, v) for t, v in zip(argument_types, args)]
        result = pyapi.call_function_objargs(callee, boxed)
        for obj in boxed:
            pyapi.decref(obj)
        pyapi.decref(callee)
        with cgutils.if_unlikely(builder, cgutils.is_null(builder, result)):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        native = pyapi.to_native_value(return_type, result)
        pyapi.decref(result)
        with cgutils.if_unlikely(builder, native.is_error):
            pyapi.gil_release(gil)
            context.call_conv.return_exc(builder)
        pyapi.gil_release(gil)
        return native.value
