"""Input and output: case files, derivative tables, mode shapes and the shipped cases.

* :mod:`~indicial.cases.sections`: section case files (TOML) and the shipped cases;
* :mod:`~indicial.cases.bridges`: bridge case files (structure, derivatives, air, provenance);
* :mod:`~indicial.cases.polimi`: measured derivatives in the Politecnico di Milano notation;
* :mod:`~indicial.cases.mode_shapes`: FE mode shapes under a named axis convention;
* :mod:`~indicial.cases.buffeting`: a buffeting model from a bridge case;
* :mod:`~indicial.cases.identified`: the load model of a case with measured derivatives
  (candidates, their checks, the choice);
* :mod:`~indicial.cases.derivative_csv`: the flutter-derivative CSV format;
* :mod:`~indicial.cases.presets`: the paper's sections and models (Tables 1-9);
* :mod:`~indicial.cases.catalogue`: the shipped cases listed, and the files of a case;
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
    "BridgeCaseError": "errors",
    "MODE_CONVENTIONS": "mode_shapes",
    "THETA_CONVENTIONS": "polimi",
    "flutterbridge_derivatives": "..aero.quasi_steady",
    "flutterbridge_load_model": "..aero.quasi_steady",
    "flat_plate_benchmark": "..aero.quasi_steady",
    "polimi_to_library": "polimi",
    "parse_bridge_case": "bridges",
    "read_bridge_case": "bridges",
    "read_mode_shapes": "mode_shapes",
    "read_polimi_derivatives": "polimi",
    "shipped_bridge_cases": "bridges",
    "BuffetingCase": "buffeting",
    "read_buffeting_case": "buffeting",
    "case_files": "catalogue",
    "case_summaries": "catalogue",
    "case_summary": "catalogue",
    "published_text": "catalogue",
    "Candidate": "identified",
    "Identification": "identified",
    "IdentificationWarning": "identified",
    "identify_case": "identified",
    "read_flutter_derivatives": "derivative_csv",
    "write_flutter_derivatives": "derivative_csv",
}

__all__ = sorted(_NAMES)
__getattr__, __dir__ = exports(__name__, _NAMES)
