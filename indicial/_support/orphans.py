"""Worker processes that end with the process that started them.

A study on Dask's local ``processes`` scheduler runs its samples in worker processes
(:class:`concurrent.futures.ProcessPoolExecutor`). When the study's own process is
killed with SIGKILL (or dies of anything it cannot handle), nothing shuts the pool
down: the workers, reparented to init, went on computing for a minute and more (issue
21 item 12). :func:`die_with_parent`, the pool's worker initialiser, ends each worker
when its parent is gone:

* on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the worker the
  moment its parent exits (through :mod:`ctypes`; the parent is the thread that
  started the worker, which for Dask's processes scheduler is the one that waits in
  ``dask.compute`` until every task is done);
* everywhere, a watchdog thread that ends the worker within :data:`POLL` seconds once
  its parent's pid is no longer its parent (reparented), and at once if the parent
  was already gone when the worker started.

Examples
--------
>>> import functools, os
>>> from indicial._support.orphans import die_with_parent
>>> initializer = functools.partial(die_with_parent, os.getpid())  # given to the pool
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

#: The watchdog's period [s].
POLL = 0.5
#: ``PR_SET_PDEATHSIG`` of ``<linux/prctl.h>``.
_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int | None = None) -> None:
    """End this process when ``parent`` (its parent's pid, default the current one) ends.

    Meant as a worker initialiser (``ProcessPoolExecutor(initializer=...)``, Dask's
    ``initializer=``): give the parent's pid, taken in the parent, so that a parent
    that died before the worker started is seen too.
    """
    parent = os.getppid() if parent is None else int(parent)
    _set_parent_death_signal()
    if os.getppid() != parent:  # the parent is already gone (the worker was reparented)
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), name="indicial-orphan-watchdog",
                     daemon=True).start()


def _set_parent_death_signal() -> bool:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)`` on Linux; True if it was set."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # no libc with prctl: the watchdog alone
        return False


def _watch(parent: int) -> None:
    """Exit the process once ``parent`` is no longer its parent."""
    while os.getppid() == parent:
        time.sleep(POLL)
    os._exit(1)
