"""Lazy package faces (PEP 562): a package's public names, imported on first use.

A package's ``__init__`` names the modules its public face is assembled from,
in the order of its ``__all__``; :func:`lazy_face` returns the module-level
``__getattr__`` and ``__dir__`` that import them only when a name is asked
for.  ``import flexshape`` therefore loads no numerical code, while
``flexshape.X``, ``from flexshape import X``, ``from flexshape import *``
and ``flexshape.__all__`` behave as with eager imports: ``__all__`` is the
concatenation of the parts' ``__all__``, in order, and a name is looked up
in the parts in that order (the first part that exports it wins, as the
last star-import would not -- no two parts export the same name).

Examples
--------
>>> import sys, types
>>> pkg = types.ModuleType("demo")
>>> getattr_, dir_ = lazy_face("demo", [("flexshape.validate", ("InputError",))], submodules={})
>>> getattr_("InputError").__name__
'InputError'
>>> getattr_("__all__")
['InputError']
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["lazy_face"]

#: One part of a face: a module path and the names it contributes (``None``: its ``__all__``).
Part = tuple[str, "Sequence[str] | None"]


def lazy_face(package: str, parts: Sequence[Part], submodules: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``, exporting the names of ``parts``.

    Parameters
    ----------
    package : str
        The package's dotted name (its ``__name__``).
    parts : sequence of (str, sequence of str or None)
        Absolute module paths, each with the names it exports (``None`` for
        the module's own ``__all__``), in the order of the package's ``__all__``.
    submodules : mapping of str to str
        Attribute name to module path of the modules that are attributes of
        the package (``flexshape.families``, say), imported on first access.

    Returns
    -------
    tuple of callables
        The module-level ``__getattr__`` and ``__dir__``.  A resolved name is
        stored in the package's namespace, so a second access is a plain
        attribute lookup.
    """

    def names(path: str, listed: Sequence[str] | None) -> list[str]:
        return list(listed) if listed is not None else list(importlib.import_module(path).__all__)

    def public() -> list[str]:
        out: list[str] = []
        for path, listed in parts:
            out += names(path, listed)
        return out

    def getattr_(name: str) -> Any:
        namespace = vars(sys.modules[package]) if package in sys.modules else {}
        if name == "__all__":
            value: Any = public()
        elif name in submodules:
            value = importlib.import_module(submodules[name])
        else:
            # parts already imported first, then the others in order
            order = sorted(parts, key=lambda part: part[0] not in sys.modules)
            for path, listed in order:
                if listed is not None and name not in listed:
                    continue
                module = importlib.import_module(path)
                if name in (listed if listed is not None else module.__all__):
                    value = getattr(module, name)
                    break
            else:
                raise AttributeError(f"module {package!r} has no attribute {name!r}")
        namespace[name] = value
        return value

    def dir_() -> list[str]:
        namespace = vars(sys.modules[package]) if package in sys.modules else {}
        return sorted({*namespace, *submodules, *public()})

    return getattr_, dir_
