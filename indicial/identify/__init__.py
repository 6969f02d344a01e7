"""Identification: load models fitted to measured flutter derivatives.

The paper's four indicial functions (:func:`fit_indicial`), the general model
(:func:`fit_general`, :func:`fit_load_model`) and the rational (Roger) form
(:func:`fit_rational`); the onset's sensitivity to the data and the weights it gives;
the choice of the number of exponential groups (:func:`compare_groups`).
"""

from .._support.lazy import exports

_NAMES = {
    "FitResult": "core",
    "fit_load_model": "core",
    "fit_indicial": "core",
    "fit_general": "core",
    "OnsetSensitivity": "core",
    "onset_sensitivity": "core",
    "flutter_weights": "core",
    "GroupChoice": "core",
    "GroupComparison": "core",
    "compare_groups": "core",
    "RationalFit": "rational",
    "fit_rational": "rational",
}

__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
