"""Plain-Python twins of numba kernels, built from the very same source.

The ``"python"`` backend of the game core must run the same rules as the numba one without
a second copy of them. A jitted function keeps its source as ``py_func``; cloning that code
with a globals dictionary in which every jitted callee is replaced by its plain twin gives a
function that runs entirely in the interpreter.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from types import FunctionType, ModuleType
from typing import Any


def plain_functions(
    module: ModuleType, names: Iterable[str], overrides: Mapping[str, Any] | None = None
) -> dict[str, Callable[..., Any]]:
    """Plain twins of ``module``'s jitted functions ``names``.

    The twins share one globals dictionary (the module's, updated with ``overrides`` and the
    twins themselves), so calls between them, and to overridden callees, stay in Python.
    """
    namespace: dict[str, Any] = dict(vars(module))
    namespace.update(overrides or {})
    twins: dict[str, Callable[..., Any]] = {}
    for name in names:
        source = getattr(module, name)
        py_func = getattr(source, "py_func", source)
        twins[name] = FunctionType(
            py_func.__code__, namespace, name, py_func.__defaults__, py_func.__closure__
        )
    namespace.update(twins)
    return twins
