"""Short ``repr`` of result objects: what was found, not every array.

``print(result)`` on a :class:`~indicial.FlutterResult` printed over 100 lines of
arrays. These functions give one line that says what the result is; the arrays stay
attributes. A result class uses them as::

    def __repr__(self) -> str:
        from ._repr import flutter_result
        return flutter_result(self)

(a ``__repr__`` written in the class body is kept by ``@dataclass``). Each function
reads only attributes it finds, so a result with fewer fields still gets a line.
"""

from __future__ import annotations

import math

import numpy as np


def _num(x, spec: str = ".4g") -> str:
    if x is None:
        return "-"
    try:
        value = float(x)
    except (TypeError, ValueError):
        return repr(x)
    return "nan" if math.isnan(value) else format(value, spec)


def _short(text, limit: int = 80) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _sweep(sweep) -> str:
    U = getattr(sweep, "U", None)
    if U is None:
        return ""
    U = np.asarray(U, dtype=float)
    if not U.size:
        return "empty sweep"
    return f"sweep of {U.size} wind speeds, {_num(U.min())}-{_num(U.max())} m/s"


def flutter_result(r) -> str:
    """One line for a :class:`~indicial.FlutterResult`.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> import numpy as np
    >>> from indicial._support.reprs import flutter_result
    >>> r = SimpleNamespace(method="state-space", found=True, kind="flutter",
    ...                     branch="torsion", U=15.2461, f=7.3372, U_red=5.541,
    ...                     sweep=SimpleNamespace(U=np.linspace(0.15, 30, 200)),
    ...                     message="")
    >>> flutter_result(r)
    'FlutterResult(state-space: flutter of the torsion branch at U = 15.25 m/s, f = 7.337 Hz, U/(fB) = 5.541; sweep of 200 wind speeds, 0.15-30 m/s)'
    """
    method = getattr(r, "method", "?")
    sweep = _sweep(getattr(r, "sweep", None))
    tail = f"; {sweep}" if sweep else ""
    if getattr(r, "found", False):
        what = getattr(r, "kind", None) or "instability"
        branch = getattr(r, "branch", None)
        of = f" of the {branch} branch" if branch else ""
        return (f"FlutterResult({method}: {what}{of} at U = {_num(r.U)} m/s, f = "
                f"{_num(getattr(r, 'f', None))} Hz, U/(fB) = "
                f"{_num(getattr(r, 'U_red', None))}{tail})")
    message = _short(getattr(r, "message", "") or "no onset found")
    return f"FlutterResult({method}: not found, {message}{tail})"


def response(r) -> str:
    """One line for a :class:`~indicial.Response`.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> import numpy as np
    >>> from indicial._support.reprs import response
    >>> t = np.arange(5001) * 1e-3
    >>> r = SimpleNamespace(method="recursive", U=11.69, t=t, dt=1e-3,
    ...                     coordinates=("y", "alpha"), y=0.002 * np.cos(t),
    ...                     alpha=0.01 * np.cos(t))
    >>> response(r)
    'Response(recursive, U = 11.69 m/s, 5001 samples, t = 0-5 s, dt = 0.001 s; max |y| = 0.002, max |alpha| = 0.01)'
    """
    t = np.asarray(getattr(r, "t", []), dtype=float)
    span = f"t = {_num(t[0])}-{_num(t[-1])} s" if t.size else "no samples"
    parts = []
    for name in getattr(r, "coordinates", ("y", "alpha"))[:4]:
        values = getattr(r, name, None)
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        if values.size:
            parts.append(f"max |{name}| = {_num(np.nanmax(np.abs(values)), '.3g')}")
    extremes = f"; {', '.join(parts)}" if parts else ""
    return (f"Response({getattr(r, 'method', '?')}, U = {_num(getattr(r, 'U', None))} m/s, "
            f"{t.size} samples, {span}, dt = {_num(getattr(r, 'dt', None))} s{extremes})")


def fit_result(r) -> str:
    """One line for a :class:`~indicial.FitResult`.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from indicial._support.reprs import fit_result
    >>> r = SimpleNamespace(parameters={"CL_slope": 6.2, "a1": 0.9}, max_residual=0.031,
    ...                     cost=1.2e-3, converged=True, identified=False,
    ...                     flags={"a1": "on a bound"}, n_starts=4, n_evaluations=345)
    >>> fit_result(r)
    'FitResult(2 parameters, max relative residual 0.031, cost 0.0012, converged, not identified: a1 (on a bound); 4 starts, 345 evaluations)'
    """
    n = len(getattr(r, "parameters", {}) or {})
    parts = [f"{n} parameters"]
    if hasattr(r, "max_residual"):
        parts.append(f"max relative residual {_num(r.max_residual, '.3g')}")
    if hasattr(r, "cost"):
        parts.append(f"cost {_num(r.cost, '.3g')}")
    if hasattr(r, "converged"):
        parts.append("converged" if r.converged else "not converged")
    status = ""
    if hasattr(r, "identified"):
        if r.identified:
            status = "identified"
        else:
            flags = getattr(r, "flags", {}) or {}
            listed = ", ".join(f"{k} ({v})" for k, v in list(flags.items())[:3])
            more = ", ..." if len(flags) > 3 else ""
            status = "not identified" + (f": {listed}{more}" if listed else "")
        parts.append(status)
    runs = []
    if hasattr(r, "n_starts"):
        runs.append(f"{r.n_starts} starts")
    if hasattr(r, "n_evaluations"):
        runs.append(f"{r.n_evaluations} evaluations")
    tail = f"; {', '.join(runs)}" if runs else ""
    return f"FitResult({', '.join(parts)}{tail})"


def onset_result(r) -> str:
    """One line for an :class:`~indicial.analysis.postprocess.OnsetResult` (time-domain onset)."""
    U = np.asarray(getattr(r, "sweep_U", []), dtype=float)
    sweep = f"; {U.size} runs, {_num(U.min())}-{_num(U.max())} m/s" if U.size else ""
    if getattr(r, "found", False):
        return (f"OnsetResult({r.method}: free responses stop decaying at U = {_num(r.U)} "
                f"m/s, f = {_num(r.f)} Hz{sweep})")
    return f"OnsetResult({r.method}: not found, {_short(r.message)}{sweep})"
