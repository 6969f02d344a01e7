"""The error of a user's input that the command line reports in one line."""


class UserError(ValueError):
    """An error in what the user gave (file, key, value); reported in one line.

    A :class:`ValueError`, so that Python callers of the workflows catch it as one;
    :func:`indicial.cli.entry.main` prints it as ``indicial <command>: error: ...`` and
    exits with status 2.
    """
