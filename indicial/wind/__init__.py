"""Wind: turbulence and the buffeting response it drives.

* :mod:`~indicial.wind.turbulence`: spectra, coherence, shaping filters and simulated wind fields;
* :mod:`~indicial.wind.buffeting`: buffeting by the spectral, covariance (Lyapunov) and time methods.
"""

from .._support.lazy import exports

_NAMES = {
    "Turbulence": "turbulence",
    "reduced_spectrum": "turbulence",
    "spectrum": "turbulence",
    "coherence": "turbulence",
    "FilterFit": "turbulence",
    "fit_filter": "turbulence",
    "scaled_matrices": "turbulence",
    "shaping_filter": "turbulence",
    "WindField": "turbulence",
    "synthesize": "turbulence",
    "simulate_wind": "turbulence",
    "coherent_products": "turbulence",
    "StaticCoefficients": "buffeting",
    "davenport_admittance": "buffeting",
    "sears": "buffeting",
    "span_points": "buffeting",
    "node_shapes": "buffeting",
    "BuffetingResult": "buffeting",
    "Buffeting": "buffeting",
    "CoherenceModel": "buffeting",
    "white_noise_covariance": "buffeting",
    "derivative_frequency_response": "buffeting",
    "frequency_response": "buffeting",
    "white_noise_response": "buffeting",
    "BuffetingCase": "buffeting",
    "read_buffeting_case": "buffeting",
}

__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
