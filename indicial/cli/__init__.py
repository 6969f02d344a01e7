"""The ``indicial`` command line: one module per command.

:mod:`~indicial.cli.entry` holds ``main`` (the console script), the command table and
the handling of user errors and signals; every command's module is imported only when
it runs.
"""

from .entry import UserError, main

__all__ = ["UserError", "main"]
