"""Old module paths that still import, with a warning naming the new one.

Until version 0.2 the package was one flat folder (``indicial/flutter.py``,
``indicial/bridges.py``, ...). Those paths now live in subpackages; a script that
still says ``from indicial.bridges import read_bridge_case`` gets the module at its new
place and a :class:`DeprecationWarning` that names it.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``old`` module names and loads them as the module now at ``new``."""

    def __init__(self, moved: dict[str, str]):
        self.moved = moved
        self._specs = {}

    def find_spec(self, fullname, path=None, target=None):
        if fullname in self.moved:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        new = self.moved[spec.name]
        warnings.warn(f"{spec.name} has moved to {new}; import it from there (the old path "
                      f"will be removed in a later version)", DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        self._specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module):
        """Nothing to run: the module was loaded at its new place. The import system has
        just set its ``__spec__`` to the old name's; it gets its own back, or its relative
        imports would see ``__package__ != __spec__.parent``."""
        module.__spec__ = self._specs.pop(module.__spec__.name)


def install(moved: dict[str, str]) -> None:
    """Make each old dotted name in ``moved`` import as its new one (once per process)."""
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias(moved))
