"""A three-component derivative table fitted for a bridge case's structure (``indicial fit``).

:func:`table_case_files` writes a bridge case file that takes a case's structure (and
its wind) with a derivative CSV as its aerodynamics (``[bridge.aerodynamics] kind =
"table"``, :mod:`indicial.cases.bridges`), and the files it refers to;
:func:`identify_table` identifies the load model of that case as ``indicial flutter``
and ``read_buffeting_case`` do when they read it
(:func:`indicial.cases.identified.identify_case`: with the case's wind and static
coefficients the buffeting checks at its speeds too, else the onset alone), so the model
the fit reports is the one the other commands will use.
"""

from __future__ import annotations

import tempfile
import tomllib
from pathlib import Path

#: the name of the written case file and of the copy of the derivative table in it
CASE_FILE = "case.toml"
TABLE_FILE = "derivatives.csv"
#: keys of [bridge.aerodynamics] that are the structure's, not the table's, kept
_KEPT_AERO = ("D", "static")


def table_case_files(case, data_path, *, rho: float | None = None,
                     name: str | None = None) -> dict[str, bytes]:
    """The files of a bridge case: ``case``'s structure with the table ``data_path``.

    Parameters
    ----------
    case : Case
        A bridge case as :func:`indicial.cases.sections.read_case` reads it (``case.bridge``
        set; shipped or a file).
    data_path : str or path-like
        The derivative CSV (:mod:`indicial.cases.derivative_csv`), copied unchanged.
    rho : float, optional
        Air density written [kg/m^3] (default the case's).
    name : str, optional
        The new case's name (default ``fit-<CSV stem>``).

    Returns
    -------
    dict
        File name -> content: :data:`CASE_FILE`, :data:`TABLE_FILE` and, for a modal case,
        its mode-shape CSV. The case's ``[bridge.published]`` (results with its own
        aerodynamics) is left out and its notes replaced by one saying where each part
        is from; the static coefficients and the deck depth are kept.
    """
    from .._support.errors import UserError

    if case.bridge is None or case.bridge.path is None:
        raise UserError(f"--section {case.name!r}: a three-component fit needs a bridge case "
                        f"file (a [bridge] table: kind section3 or modal), got a section case")
    source = Path(case.bridge.path)
    text = source.read_text(encoding="utf-8")
    doc = tomllib.loads(text)
    b = doc["bridge"]
    data_path = Path(data_path)
    b["name"] = name or f"fit-{data_path.stem}"
    b["description"] = (f"{b.get('description', b['name'])}; aerodynamics: the derivative "
                        f"table {data_path.name} ({TABLE_FILE} here)")
    if rho is not None:
        b["rho"] = float(rho)
    aero = b.get("aerodynamics", {})
    b["aerodynamics"] = {"kind": "table", "file": TABLE_FILE,
                         **{k: aero[k] for k in _KEPT_AERO if k in aero}}
    b.pop("published", None)
    # the case's notes describe its own aerodynamics too: replaced by where each part is from
    b["notes"] = [f"Structure, wind and static coefficients from the bridge case "
                  f"{case.bridge.name} ({source.name}; see its notes); aerodynamics: the table "
                  f"{data_path.name}, copied unchanged to {TABLE_FILE} (its header states its "
                  f"convention)."]
    files = {TABLE_FILE: data_path.read_bytes()}
    modes = b.get("modes")
    if isinstance(modes, dict) and "file" in modes:
        files[Path(modes["file"]).name] = (source.parent / modes["file"]).read_bytes()
        modes["file"] = Path(modes["file"]).name
    lead = []
    for line in text.splitlines():  # the source file's leading comments (licence notice)
        if not line.startswith("#"):
            break
        lead.append(line)
    comments = [f"# Written by 'indicial fit' from {data_path.name} (aerodynamics, copied to "
                f"{TABLE_FILE})", f"# and the bridge case {case.bridge.name} ({source.name}: "
                f"structure, wind, static coefficients).", "# Its load model is identified "
                "when a command reads it (indicial.cases.identified).", "#"]
    files[CASE_FILE] = ("\n".join(comments + lead) + "\n\n" + _toml(doc)).encode("utf-8")
    return files


def _toml(doc: dict) -> str:
    """TOML of a bridge case document: ``[bridge]``, then its tables ``[bridge.x]``; deeper
    tables inline."""
    from ..cases.sections import _toml_value

    out = []

    def table(name, t):
        out.append(f"[{name}]")
        out.extend(f"{k} = {_toml_value(v)}" for k, v in t.items() if not (
            isinstance(v, dict) and name.count(".") == 0))
        out.append("")
        if name.count(".") == 0:
            for k, v in t.items():
                if isinstance(v, dict):
                    table(f"{name}.{k}", v)

    for key, value in doc.items():
        table(key, value)
    return "\n".join(out)


def identify_table(files: dict[str, bytes]):
    """``(case, identification)``: the case of :func:`table_case_files` read back (from a
    temporary folder) and its load model identified as the other commands identify it."""
    from ..cases.buffeting import read_buffeting_case
    from ..cases.identified import identify_case
    from ..cases.sections import read_case

    with tempfile.TemporaryDirectory(prefix="indicial-fit-") as tmp:
        for fname, content in files.items():
            (Path(tmp) / fname).write_bytes(content)
        path = Path(tmp) / CASE_FILE
        case = read_case(path)
        bridge = case.bridge
        identification = None
        if "wind" in tomllib.loads(files[CASE_FILE].decode("utf-8"))["bridge"]:
            try:
                identification = read_buffeting_case(path).identification
            except ValueError:  # no static coefficients: the onset alone
                identification = None
        if identification is None:
            identification = identify_case(bridge.structure, bridge.aerodynamics, bridge.rho,
                                           measured_range=bridge.measured_range)
    return case, identification
