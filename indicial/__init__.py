"""indicial: aeroelastic analysis of bridge decks and full bridges with indicial functions.

The public names are loaded lazily so that ``import indicial`` (and the command
line's ``--help``) stays fast: python-control and SciPy are imported on first use.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "Section": "section",
    "Section3": "structure",
    "ModalStructure": "structure",
    "as_structure": "structure",
    "IndicialFunction": "functions",
    "theodorsen": "functions",
    "wagner": "functions",
    "kuessner": "functions",
    "FlutterDerivatives": "derivatives",
    "flat_plate_derivatives": "derivatives",
    "quasi_steady_derivatives": "bridges",
    "read_bridge_case": "bridges",
    "theodorsen_derivatives": "derivatives",
    "ExactDerivatives": "derivatives",
    "thin_airfoil": "formulations",
    "lin_model": "formulations",
    "IndicialModel": "loads",
    "IndicialModel3": "loads",
    "LoadModel": "loads",
    "LoadTerm": "loads",
    "state_space": "statespace",
    "flutter_onset": "flutter",
    "eigen_flutter": "flutter",
    "FlutterResult": "flutter",
    "FlutterSweep": "flutter",
    "simulate": "response",
    "stream": "response",
    "Response": "response",
    "simulate_history": "history",
    "psd": "postprocess",
    "dominant_frequencies": "postprocess",
    "decay_rate": "postprocess",
    "time_domain_onset": "postprocess",
    "read_flutter_derivatives": "io",
    "write_flutter_derivatives": "io",
    "to_scanlan": "conventions",
    "from_scanlan": "conventions",
    "quasi_steady_slopes": "conventions",
    "smooth_polynomial": "conventions",
    "fit_indicial": "identify",
    "fit_rational": "rational",
    "RationalFit": "rational",
    "fit_load_model": "identify",
    "compare_groups": "identify",
    "FitResult": "identify", "fit_general": "identify",
    "onset_sensitivity": "identify", "flutter_weights": "identify",
    "read_case": "cases", "write_case": "cases",
    "set_blas_threads": "_threads",
    "get_blas_threads": "_threads",
    "blas_threads": "_threads",
    "study": "studies",
    "PlausibilityWarning": "_checks",
    "Buffeting": "buffeting", "StaticCoefficients": "buffeting", "read_buffeting_case": "buffeting",
    "Turbulence": "turbulence", "simulate_wind": "turbulence", "shaping_filter": "turbulence",
}
_SUBMODULES = ("presets", "plotting", "cases", "structure", "bridges", "rational", "studies")

__all__ = sorted(_EXPORTS) + list(_SUBMODULES)


def __getattr__(name: str):
    if name in _EXPORTS:
        module = importlib.import_module(f".{_EXPORTS[name]}", __name__)
        value = getattr(module, name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'indicial' has no attribute {name!r}")


def __dir__():
    return __all__
