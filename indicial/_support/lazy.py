"""Public names of a package, loaded from its modules on first use.

A package's ``__init__`` lists where each public name lives; nothing is imported
until the name is used, so ``import indicial`` (and ``indicial --help``) does not
load python-control or SciPy, and importing one module of a subpackage does not
import its siblings.

Examples
--------
>>> from indicial._support.lazy import exports
>>> getattr_, dir_ = exports("indicial", {"wagner": "aero.functions"})
>>> getattr_("wagner").__name__
'wagner'
"""

from __future__ import annotations

import importlib
import sys


def exports(package: str, names: dict[str, str], modules: dict[str, str] | None = None):
    """``__getattr__`` and ``__dir__`` for ``package``.

    Parameters
    ----------
    package : str
        The package's dotted name (``__name__`` in its ``__init__``).
    names : dict
        Public name -> the module that defines it, relative to ``package``
        (``"aero.functions"``); one with leading dots is a relative import from
        ``package`` (``"..aero.static"`` from ``indicial.wind`` is ``indicial.aero.static``),
        for a name a subpackage serves from a lower layer.
    modules : dict, optional
        Public submodule name -> the module it is, relative to ``package``: lets a
        module be reached under a name other than its file's (``indicial.presets``
        is ``indicial.cases.presets``).
    """
    modules = dict(modules or {})

    def __getattr__(name: str):
        if name in names:
            where = names[name]
            module = (importlib.import_module(where, package) if where.startswith(".")
                      else importlib.import_module(f"{package}.{where}"))
            value = getattr(module, name)
        elif name in modules:
            value = importlib.import_module(f"{package}.{modules[name]}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted(set(names) | set(modules))

    return __getattr__, __dir__
