"""Input and output: case files, derivative tables, mode shapes and the shipped cases.

* :mod:`~indicial.cases.sections`: section case files (TOML) and the shipped cases;
* :mod:`~indicial.cases.bridges`: bridge case files, Polimi derivative tables and mode shapes;
* :mod:`~indicial.cases.buffeting`: a buffeting model from a bridge case;
* :mod:`~indicial.cases.derivative_csv`: the flutter-derivative CSV format;
* :mod:`~indicial.cases.presets`: the paper's sections and models (Tables 1-9);
* ``shipped/``: the case files that come with the package, each with its source.
"""

from .._support.lazy import exports

_NAMES = {
    "CaseError": "sections",
    "Case": "sections",
    "parse_case": "sections",
    "shipped_cases": "sections",
    "resolve": "sections",
    "read_case": "sections",
    "case_toml": "sections",
    "write_case": "sections",
    "BridgeCase": "bridges",
    "BridgeCaseError": "bridges",
    "MODE_CONVENTIONS": "bridges",
    "THETA_CONVENTIONS": "bridges",
    "flutterbridge_derivatives": "bridges",
    "flutterbridge_load_model": "bridges",
    "flat_plate_benchmark": "bridges",
    "polimi_to_library": "bridges",
    "parse_bridge_case": "bridges",
    "read_bridge_case": "bridges",
    "read_mode_shapes": "bridges",
    "read_polimi_derivatives": "bridges",
    "shipped_bridge_cases": "bridges",
    "BuffetingCase": "buffeting",
    "read_buffeting_case": "buffeting",
    "read_flutter_derivatives": "derivative_csv",
    "write_flutter_derivatives": "derivative_csv",
}

__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
