"""Workflows: what a command computes for a case, reachable from Python too.

* :mod:`~indicial.workflows.studies`: an analysis over a parameter grid or Monte Carlo
  samples, in a loop or on Dask.
"""

from .._support.lazy import exports

_NAMES = {
    "ANALYSES": "studies",
    "StudyResult": "studies",
    "dask_available": "studies",
    "flutter_analysis": "studies",
    "grid": "studies",
    "monte_carlo": "studies",
    "register_analysis": "studies",
    "study": "studies",
}

__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
