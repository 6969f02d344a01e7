"""The error of the bridge-case readers (:mod:`~indicial.cases.bridges`,
:mod:`~indicial.cases.polimi`, :mod:`~indicial.cases.mode_shapes`): one line naming the file."""

from __future__ import annotations


class BridgeCaseError(ValueError):
    """A bridge case, mode-shape or derivative file that cannot be used (one line)."""


def _fail(where, message: str):
    raise BridgeCaseError(f"{where}: {message}" if where else message)


def _choice(where, what: str, value, options):
    if value not in options:
        _fail(where, f"unknown {what} {value!r}; valid: {', '.join(repr(o) for o in options)}")
    return value
