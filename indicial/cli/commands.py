"""The ``indicial flutter``, ``indicial simulate`` and ``indicial fit`` subcommands.

Each subcommand reads a case file (:mod:`indicial.cases.sections`; a path or the name of a
shipped case), writes its results only into the folder given by ``--out`` (default
``indicial-output/<case file name>``), prints a short summary (or, with ``--json``,
one JSON document) on standard output and its progress on standard error.

The results of a run appear together, with a ``manifest.json`` (inputs, versions,
time, files with SHA-256), or not at all (:mod:`indicial._support.files`). An earlier result
is never replaced without ``--force``: with ``--out`` that is an error, and the
default folder moves aside to ``<name>-2``, ``<name>-3``, ... A bad input raises :class:`ValueError` or
:class:`~indicial.cli.entry.UserError` with one line naming the file, key, value and what
is valid; :func:`indicial.cli.entry.main` prints it and exits with status 2.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from .._support import checks as _checks

FLUTTER_METHODS = ("state-space", "p-k", "both")


def _progress(command: str, message: str) -> None:
    print(f"indicial {command}: {message}", file=sys.stderr, flush=True)


def _emit(args, data: dict, lines: list[str]) -> None:
    if args.json:
        from .._support.files import dumps_json

        sys.stdout.write(dumps_json(data))
    else:
        print("\n".join(lines))


def _case(command: str, case_arg: str, need_section: bool = True, rho=None):
    from .._support import checks as _checks
    from .entry import UserError
    from ..cases.sections import read_case

    if rho is not None:
        _checks.plausible_as("rho", "--rho", rho)
    case = read_case(case_arg)
    if need_section and case.section is None:
        raise UserError(f"{case.path}: has no [section] table; 'indicial {command}' needs one")
    return case


def _figure(nrows: int, ncols: int, size, **kwargs):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, constrained_layout=True)
    return fig, fig.subplots(nrows, ncols, squeeze=False, **kwargs)


#: the files each command writes into its folder (an earlier result is any of them)
OUTPUTS = {
    "flutter": ("flutter.json", "sweep.csv", "flutter.png"),
    "simulate": ("response.json", "response.csv", "response.png"),
    "fit": ("fit.json", "fit.png"),
}


def _out(args, case, command: str) -> Path:
    """The output folder: ``--out``, else ``indicial-output/<case file's stem>``.

    Named after the case *file*, not its ``name``: two files that share a name do
    not share a folder. An earlier result is kept (:func:`indicial._support.files.claim`).
    """
    from .._support import files as _files

    names = OUTPUTS.get(command, ())
    force = getattr(args, "force", False)
    if args.out:
        return _files.claim(args.out, names=names, force=force, explicit=True)
    stem = Path(case.path).stem if case.path is not None else case.name
    wanted = Path("indicial-output") / stem
    out = _files.claim(wanted, names=names, force=force, explicit=False)
    if out != wanted:
        _progress(command, f"{wanted} holds an earlier result (kept; --force replaces it): "
                           f"writing to {out}")
    return out


def _inputs(args, case=None) -> dict:
    """What a run used, for its manifest: the options and the case file."""
    options = {k: v for k, v in vars(args).items() if k not in ("json",)}
    inputs = {"options": options}
    if case is not None:
        inputs.update(case_file=None if case.path is None else str(case.path),
                      case_name=case.name)
    return inputs


def _finish(batch, out: Path, command: str, inputs: dict, started: float) -> list[Path]:
    from .._support import files as _files

    _files.finish_run(batch, out, command, inputs, started=started)
    return [*batch.written]


def _add_common(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument(
        "--out", default=None,
        help=f"folder for the {what} and a manifest.json (default: "
             f"indicial-output/<case file name>, or <name>-2, ... beside an earlier result)",
    )
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier result in --out (default: keep it)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON document instead of a summary")


def _positive(text: str) -> float:
    """An argparse type: a finite number > 0 (argparse prefixes the option's name)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not np.isfinite(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return x


def _count(text: str) -> int:
    """An argparse type: a whole number, also written as ``2e3``."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not np.isfinite(x) or x != int(x):
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}")
    return int(x)


# --------------------------------------------------------------------------- flutter


def add_flutter_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", metavar="CASE",
                        help="case file (.toml), or a shipped case: streamlined, bluff-1, "
                             "bluff-2, streamlined-flat-plate, bluff-flat-plate")
    parser.add_argument(
        "--method", choices=FLUTTER_METHODS, default=None,
        help="state-space eigenvalues of the indicial model, p-k with flutter derivatives "
             "(the case's, or the model's own), or both (default: the case's [flutter] "
             "method, else state-space with a model and p-k without)",
    )
    parser.add_argument("--U-max", dest="U_max", type=_positive, default=None,
                        help="upper end of the search [m/s] (default: the case's, else "
                             "30 f_max B)")
    parser.add_argument("--n-grid", dest="n_grid", type=_count, default=None,
                        help="wind speeds of the sweep (default: the case's, else 200)")
    parser.add_argument("--rho", type=_positive, default=None,
                        help="air density [kg/m^3] (default: the case's)")
    parser.add_argument("--damping", type=_damping, default=None, metavar="ZETA",
                        help="one structural damping ratio for every mode or DoF [-] "
                             "(default: the case's)")
    parser.add_argument("--modes", type=_modes, default=None, metavar="1,3,9",
                        help="a subset of the dry modes (1-based, comma-separated; bridge "
                             "cases and sections alike)")
    _add_common(parser, "results (flutter.json, sweep.csv, flutter.png, mode.png)")


def _damping(text: str) -> float:
    value = _positive(text) if text.strip() not in ("0", "0.0") else 0.0
    if value >= 1.0:
        raise argparse.ArgumentTypeError(
            f"must be a damping ratio in [0, 1) (0.3 % is 0.003), got {text!r}")
    return value


def _modes(text: str) -> tuple[int, ...]:
    try:
        modes = tuple(int(t) for t in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be mode numbers separated by commas (e.g. 1,3,9), got {text!r}") from None
    if not modes or min(modes) < 1 or len(set(modes)) != len(modes):
        raise argparse.ArgumentTypeError(
            f"must be distinct mode numbers >= 1 separated by commas, got {text!r}")
    return modes


def flutter_structure(case, damping=None, modes=None):
    """The case's structure with ``--damping`` and ``--modes`` applied.

    Raises
    ------
    UserError
        If a mode number exceeds the structure's.
    """
    from .entry import UserError
    from ..structure.modal import as_structure

    st = case.section
    if damping is None and modes is None:
        return st
    st = as_structure(st)
    if modes is not None:
        N = st.n_coordinates
        if max(modes) > N:
            raise UserError(f"--modes {','.join(map(str, modes))}: the case has modes 1..{N} "
                            f"({', '.join(st.branches)})")
        st = st.select([m - 1 for m in modes])
    if damping is not None:
        st = st.with_damping(damping)
    return st


def _model_derivatives(case, U_max: float, structure=None):
    """The model's own flutter derivatives, on a grid wide enough for a p-k search."""
    from ..structure.modal import as_structure

    st = as_structure(case.section if structure is None else structure)
    f_min = float(np.min(np.abs(st.still_air()[0].imag))) / (2 * np.pi)
    hi = max(30.0, 2.0 * U_max / (f_min * st.B))
    return case.model.derivatives(np.linspace(0.2, hi, 800))


def _finite(x):
    """``x`` as a float, or ``None`` where JSON has no number for it (None, inf, NaN)."""
    return None if x is None or not np.isfinite(x) else float(x)


#: units of the numbers in a flutter result (flutter.json, fit.json)
RESULT_UNITS = {"U": "m/s", "f": "Hz", "U_red": "-, U/(f B)", "heave_torsion_ratio": "m/rad",
                "phase": "deg, heave relative to torsion", "U_range": "m/s", "rho": "kg/m^3"}

#: columns of response.csv: (name, unit)
RESPONSE_COLUMNS = (("t", "s"), ("y", "m"), ("alpha", "rad"), ("ydot", "m/s"),
                    ("alphadot", "rad/s"), ("lift", "N/m"), ("moment", "N m/m"))


def _result_dict(r) -> dict:
    d = {
        "method": r.method, "found": r.found, "U": _finite(r.U), "f": _finite(r.f),
        "U_red": _finite(r.U_red), "kind": r.kind, "branch": r.branch,
        "heave_torsion_ratio": _finite(r.heave_torsion_ratio), "phase": _finite(r.phase),
        "U_range": list(r.U_range), "message": r.message,
    }
    if r.participation is not None:
        d["participation"] = {b: float(p) for b, p in zip(r.sweep.branches, r.participation)}
    return d


def _sweep_csv(results) -> str:
    """One row per method and wind speed; one column per branch and quantity."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    branches = results[0].sweep.branches if results else ()
    head = ["method", "U [m/s]"]
    for b in branches:
        key = b.replace(" ", "")
        head += [f"f_{key} [Hz]", f"damping_{key} [-]"]
    w.writerow(head)
    for r in results:
        sw = r.sweep
        for n in range(sw.U.size):
            row = [r.method, repr(float(sw.U[n]))]
            for i in range(len(branches)):
                row += [repr(float(sw.frequency[i, n])), repr(float(sw.damping[i, n]))]
            w.writerow(row)
    return buf.getvalue()


def flutter_method(case, method: str | None = None) -> str:
    """The method of a flutter run: ``method``, else the case's, else by what it has.

    Raises
    ------
    UserError
        If the case cannot support the method (no model for state-space, nothing for
        p-k).
    """
    from .entry import UserError

    where = case.path or case.name
    method = method or case.flutter.get("method") or (
        "state-space" if case.model is not None else "p-k"
    )
    if method not in FLUTTER_METHODS:
        raise UserError(f"method must be one of {', '.join(FLUTTER_METHODS)}; got {method!r}")
    fittable = case.bridge is not None and case.bridge.measured_range is not None
    if method in ("state-space", "both") and case.model is None and not fittable:
        raise UserError(f"{where}: has no [model] table; the state-space method needs an "
                        f"indicial model (use --method p-k with [derivatives])")
    if method == "p-k" and case.model is None and case.derivatives is None:
        raise UserError(f"{where}: has neither [model] nor [derivatives]; p-k needs one")
    return method


#: lag rates of the rational model fitted for the state space of a bridge case that
#: has measured derivatives only
FIT_LAGS = 2


def flutter_case(case, method: str | None = None, U_max: float | None = None,
                 n_grid: int | None = None, rho: float | None = None, progress=None,
                 damping: float | None = None, modes=None):
    """Flutter onset(s) of a case, by the state-space model, p-k, or both.

    A bridge case with measured derivatives and no load model gets one for the state
    space by :func:`indicial.identify.rational.fit_rational` (``FIT_LAGS`` shared lag rates on
    the measured range).

    Parameters
    ----------
    case : Case
        From :func:`indicial.cases.sections.read_case`.
    method : {"state-space", "p-k", "both"}, optional
        Default: the case's ``[flutter] method``, else state-space when the case has
        a model and p-k when it has only derivatives.
    U_max : float, optional
        Upper end of the search [m/s].
    n_grid : int, optional
        Number of wind speeds of the sweep.
    rho : float, optional
        Air density [kg/m^3]; default the case's.
    progress : callable, optional
        Called with a short message before each analysis.
    damping : float, optional
        One structural damping ratio for every mode or DoF.
    modes : sequence of int, optional
        A subset of the dry modes (1-based).

    Returns
    -------
    list of FlutterResult

    Raises
    ------
    ValueError
        If the case cannot support the method (no model for state-space).
    """
    from .._support.memory import check_flutter
    from ..analysis.flutter import eigen_flutter, flutter_onset
    from ..analysis.flutter_results import _default_U_max

    where = case.path or case.name
    method = flutter_method(case, method)

    rho = case.rho if rho is None else rho
    st = flutter_structure(case, damping, modes)
    U_max = U_max or case.flutter.get("U_max") or _default_U_max(st)
    n_from = "--n-grid" if n_grid else f"{where}: flutter.n_grid"
    n_grid = n_grid or case.flutter.get("n_grid") or (100 if case.bridge else 200)
    check_flutter(n_grid, name=n_from)
    say = progress or (lambda message: None)
    results = []
    if method in ("state-space", "both"):
        model = case.model
        if model is None:
            from ..identify.rational import fit_rational

            lo, hi = case.bridge.measured_range
            fit = fit_rational(case.derivatives, FIT_LAGS, U_red_range=(lo, hi))
            model = fit.model
            say(f"fitted a rational load model to the derivatives ({FIT_LAGS} lag rates, "
                f"U_red {lo:g}-{hi:g}, worst misfit {100 * max(fit.residual.values()):.1f} %)")
        say(f"state-space eigenvalues on {n_grid} wind speeds up to {U_max:g} m/s")
        results.append(flutter_onset(st, model, rho, U_max, n_grid=n_grid))
    if method in ("p-k", "both"):
        if case.derivatives is not None:
            fd, what = case.derivatives, "the case's flutter derivatives"
        else:
            fd, what = _model_derivatives(case, U_max, st), "the model's flutter derivatives"
        say(f"p-k iteration with {what}")
        from ..structure.modal import as_structure

        f_min = float(np.min(np.abs(as_structure(st).still_air()[0].imag))) / (2 * np.pi)
        U_data = fd.U_red_range[1] * st.B * f_min
        results.append(eigen_flutter(st, fd, rho, U_max=min(U_max, U_data),
                                     n_grid=max(n_grid // 2, 3)))
    return results


def run_flutter(args: argparse.Namespace) -> int:
    from .._support import files as _files
    from ..plotting import focus_damping, plot_flutter

    from .._support.memory import check_flutter

    started = time.time()
    case = _case("flutter", args.case, rho=args.rho)
    if args.n_grid is not None and args.n_grid < 3:
        raise ValueError(f"--n-grid must be an integer >= 3, got {args.n_grid}")
    if args.n_grid is not None:
        check_flutter(args.n_grid, name="--n-grid")
    flutter_method(case, args.method)  # a case that cannot run fails before --out is made
    flutter_structure(case, args.damping, args.modes)
    out = _out(args, case, "flutter")
    t0 = time.perf_counter()
    results = flutter_case(case, args.method, args.U_max, args.n_grid, args.rho,
                           progress=lambda m: _progress("flutter", m),
                           damping=args.damping, modes=args.modes)
    _progress("flutter", f"done in {time.perf_counter() - t0:.1f} s; drawing")
    many = len(results[0].sweep.branches) > 10 if results else False
    fig, axes = _figure(2, 1, (9.5, 7.0) if many else (6.5, 6.0), sharex=True)
    styles = ("-", "--")
    for k, (r, style) in enumerate(zip(results, styles)):
        # a bridge: one legend of the branches (the first method's); the styles say which
        plot_flutter(r, axes[:, 0], linestyle=style, legend=not (many and k))
    focus_damping(axes[1, 0], results)
    title = f"{case.name}: {case.description}" if case.description else case.name
    if many and len(results) == 2:
        title += f"\nsolid: {results[0].method}, dashed: {results[1].method}"
    axes[0, 0].set_title(title, fontsize="small")
    batch = _files.Batch()
    files = [
        batch.figure(fig, out / "flutter.png", dpi=120),
        batch.text(out / "sweep.csv", _sweep_csv(results)),
    ]
    found = [r for r in results if r.found and r.mode is not None]
    st = flutter_structure(case, args.damping, args.modes)
    if found and getattr(st, "n_nodes", 1) > 1:  # a bridge: the critical mode along the span
        from ..plotting import plot_mode_shape

        fig_m, axes_m = _figure(2, 1, (7.0, 5.0), sharex=True)
        plot_mode_shape(st, found[0], axes_m[:, 0])
        files.append(batch.figure(fig_m, out / "mode.png", dpi=120))
    data = {
        "case": case.name, "file": str(case.path), "rho": args.rho or case.rho,
        "results": [_result_dict(r) for r in results], "units": RESULT_UNITS,
    }
    if args.damping is not None:
        data["damping"] = args.damping
    if args.modes is not None:
        data["modes"] = list(args.modes)
    files += [out / "flutter.json", out / _files.MANIFEST]
    data["files"] = [str(f) for f in files]
    batch.json(out / "flutter.json", data)
    _finish(batch, out, "flutter", _inputs(args, case), started)
    lines = [f"{case.name}: {case.description}" if case.description else case.name]
    for r in results:
        searched = f"(searched U = {r.U_range[0]:.4g} to {r.U_range[1]:.4g} m/s)"
        if r.found:
            what = f"the {r.branch} branch" if r.branch else "a root no branch follows" \
                if r.kind == "flutter" else "the structure"
            lines.append(f"  {r.method:<12} {r.kind} of {what} at U = "
                         f"{r.U:.3f} m/s, f = {r.f:.3f} Hz, U/(fB) = {r.U_red:.3f} {searched}")
        else:
            lines.append(f"  {r.method:<12} {r.message} {searched}")
    ss = [r for r in results if r.method == "state-space" and r.found]
    pk = [r for r in results if r.method == "p-k" and r.found]
    if ss and pk:
        model = "the fitted model" if case.model is None else "the model"
        lines.append(f"  state space of {model} vs p-k on the derivatives: "
                     f"{100 * (ss[0].U / pk[0].U - 1):+.2f} % in U")
    lines.append(f"wrote {', '.join(str(f) for f in files)}")
    _emit(args, data, lines)
    return 0


# --------------------------------------------------------------------------- simulate

SIMULATE_METHODS = ("recursive", "history")


def add_simulate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", metavar="CASE",
                        help="case file (.toml) with [section] and [model], or a shipped "
                             "case: streamlined, bluff-1, bluff-2")
    parser.add_argument("--U", type=_positive, default=None,
                        help="wind speed [m/s] (default: the case's [simulate] U)")
    parser.add_argument("--t-end", dest="t_end", type=_positive, default=None,
                        help="duration [s] (default: the case's, else 5)")
    parser.add_argument("--dt", type=_positive, default=None,
                        help="time step [s] (default: the case's, else 0.001)")
    parser.add_argument("--method", choices=SIMULATE_METHODS, default=None,
                        help="recursive: the state-space model stepped exactly (fast); "
                             "history: the paper's full-history convolution, O(n^2) "
                             "(default: the case's, else recursive)")
    parser.add_argument("--x0", nargs="+", type=_number, default=None, metavar="X",
                        help="initial state: heave [m] and torsion [rad], optionally their "
                             "rates [m/s] [rad/s] (default: the case's [simulate] x0)")
    parser.add_argument("--keep-every", dest="keep_every", type=_count, default=None,
                        metavar="N", help="keep every N-th step in the output (recursive "
                                          "solver; default: the case's, else 1)")
    parser.add_argument("--rho", type=_positive, default=None,
                        help="air density [kg/m^3] (default: the case's)")
    _add_common(parser, "results (response.csv, response.json, response.png)")


def _number(text: str) -> float:
    """An argparse type: a finite number (of either sign)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not np.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return x


#: the most samples ``indicial simulate`` writes (response.csv is ~150 bytes a sample)
MAX_SAMPLES = 2_000_000


#: a complex pole pair of ``A(U)`` counts as a mode (listed, marked on the PSD) only
#: below this damping ratio; above it a free motion barely completes a cycle (the
#: overdamped aerodynamic lag poles of a two-group model have ratios near 1)
OSCILLATORY_DAMPING = 0.5


def eigen_modes(section, model, U: float, rho: float) -> list[tuple[float, float]]:
    """``(damped frequency [Hz], damping ratio)`` of the oscillatory modes of ``A(U)``.

    A mode is a complex pair with damping ratio ``-Re(lambda)/|lambda|`` below
    :data:`OSCILLATORY_DAMPING`; sorted by frequency.

    Examples
    --------
    >>> from indicial import presets
    >>> [(round(f, 2), round(z, 3)) for f, z in eigen_modes(
    ...     presets.BLUFF_SECTION, presets.BLUFF_MODEL_2, 7.2, presets.RHO)]
    [(3.96, 0.043), (7.37, -0.0)]
    """
    from ..analysis.statespace import assemble

    lam = np.linalg.eigvals(assemble(section, model, rho).A(U))
    up = lam[lam.imag > 1e-9 * np.abs(lam).max()]
    zeta = -up.real / np.abs(up)
    keep = zeta < OSCILLATORY_DAMPING
    return sorted((float(w / (2 * np.pi)), float(z)) for w, z in zip(up.imag[keep], zeta[keep]))


def eigen_frequencies(section, model, U: float, rho: float) -> list[float]:
    """Damped frequencies [Hz] of the oscillatory modes of ``A(U)`` (:func:`eigen_modes`)."""
    return [f for f, _ in eigen_modes(section, model, U, rho)]


def _response_csv(r) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([f"{name} [{unit}]" for name, unit in RESPONSE_COLUMNS])
    cols = [np.asarray(getattr(r, name), dtype=float) for name, _ in RESPONSE_COLUMNS]
    for row in zip(*cols):
        w.writerow([repr(float(x)) for x in row])
    return buf.getvalue()


#: the fewest samples a run may have: what a Welch PSD (:func:`indicial.analysis.postprocess.psd`) takes
MIN_SAMPLES = 8


def simulate_settings(case, U=None, t_end=None, dt=None, method=None, x0=None,
                      keep_every=None) -> dict:
    """The settings of a run: the arguments, else the case's ``[simulate]``, else defaults.

    Raises
    ------
    UserError
        If no wind speed is given anywhere, ``t_end`` is shorter than
        ``MIN_SAMPLES - 1`` steps of ``dt``, the run would keep more than
        :data:`MAX_SAMPLES` samples, or ``x0`` has not 2 or 4 entries; the message
        names where each came from (option, case file key or default).
    """
    from .entry import UserError

    opts = case.simulate
    U = U if U is not None else opts.get("U")
    if U is None:
        raise UserError(f"{case.path}: no wind speed: give --U or 'U' in [simulate]")

    def pick(value, option, key, default):
        if value is not None:
            return float(value), option
        if key in opts:
            return float(opts[key]), f"{case.path}: simulate.{key}"
        return default, f"{option} (default)"

    t_end, t_from = pick(t_end, "--t-end", "t_end", 5.0)
    dt, dt_from = pick(dt, "--dt", "dt", 1e-3)
    if int(np.floor(t_end / dt + 1e-6)) + 1 < MIN_SAMPLES:
        raise UserError(
            f"{t_from} = {t_end:g} s is too short for {dt_from} = {dt:g} s: a run needs at "
            f"least {MIN_SAMPLES} samples, so t_end >= {(MIN_SAMPLES - 1) * dt:g} s "
            f"(or a smaller dt)"
        )
    method = method or opts.get("method", "recursive")
    keep, keep_from = (keep_every, "--keep-every") if keep_every is not None else (
        opts.get("keep_every", 1), f"{case.path}: simulate.keep_every")
    if keep < 1:
        raise UserError(f"{keep_from} must be an integer >= 1, got {keep}")
    n_steps = int(np.floor(t_end / dt + 1e-6))
    kept = n_steps // keep + 1
    if kept > MAX_SAMPLES:
        fit = -(-(n_steps + 1) // MAX_SAMPLES)
        option = ("--keep-every {fit}, " if method != "history" else "").format(fit=fit)
        raise UserError(
            f"{t_from} = {t_end:g} s at {dt_from} = {dt:g} s would write {kept:.3g} samples; "
            f"'indicial simulate' writes at most {MAX_SAMPLES:.3g} (response.csv of about "
            f"{MAX_SAMPLES * 150 / 1e6:.0f} MB): give {option}a larger --dt or a shorter "
            f"--t-end, or use indicial.stream() in Python"
        )
    if x0 is not None:
        if len(x0) not in (2, 4):
            raise UserError(f"--x0 takes 2 numbers (heave [m], torsion [rad]) or 4 (and "
                            f"their rates [m/s], [rad/s]), got {len(x0)}: "
                            f"{' '.join(map(repr, x0))}")
        state = [float(v) for v in x0] + [0.0] * (4 - len(x0))
    else:
        table = opts.get("x0", {})
        state = [float(table.get(k, 0.0)) for k in ("y", "alpha", "ydot", "alphadot")]
    return {
        "U": float(U),
        "t_end": t_end,
        "dt": dt,
        "method": method,
        "x0": state,
        "keep_every": int(keep),
    }


def run_simulate(args: argparse.Namespace) -> int:
    from .._support import files as _files
    from .entry import UserError
    from ..analysis.response import simulate

    from .._support.checks import at_rest

    started = time.time()
    case = _case("simulate", args.case, rho=args.rho)
    from ..structure.section import Section

    if not isinstance(case.section, Section):
        raise UserError(
            f"{case.path}: 'indicial simulate' runs 2-DoF sections; this case is a "
            f"{type(case.section).__name__} ({case.section.n_coordinates if hasattr(case.section, 'n_coordinates') else 3} "
            f"coordinates): use indicial.simulate(structure, model, U, rho, t_end, dt, x0) "
            f"from Python")
    if case.model is None:
        hint = (" (for Theodorsen's flat plate add [model] type = \"thin_airfoil\")"
                if case.derivatives is not None else "")
        raise UserError(f"{case.path}: has no [model] table; 'indicial simulate' needs an "
                        f"indicial model{hint}")
    settings = simulate_settings(case, args.U, args.t_end, args.dt, args.method, args.x0,
                                 args.keep_every)
    rho = args.rho or case.rho
    if settings["method"] == "history" and settings["keep_every"] != 1:
        source = "--keep-every" if args.keep_every is not None else \
            f"{case.path}: simulate.keep_every"
        raise UserError(f"{source} = {settings['keep_every']} applies to the recursive "
                        f"solver only, not to the history method")
    from .._support.memory import check_simulate

    check_simulate(settings["t_end"], settings["dt"], settings["method"],
                   keep_every=settings["keep_every"])
    if at_rest(settings["x0"], what="the initial state x0"):
        pass  # warned; the run goes on (a user may want the file of zeros)
    out = _out(args, case, "simulate")
    n_steps = int(settings["t_end"] / settings["dt"])
    cost = " (full-history convolution, cost grows as n^2)" if settings["method"] == "history" \
        else ""
    _progress("simulate", f"{settings['method']} solver, U = {settings['U']:g} m/s, "
                          f"{n_steps} steps of {settings['dt']:g} s{cost}")
    t0 = time.perf_counter()
    keep = {"keep_every": settings["keep_every"]} if settings["keep_every"] != 1 else {}
    with warnings.catch_warnings():  # the command has said so already, in one line
        warnings.simplefilter("ignore", _checks.AtRestWarning)
        r = simulate(case.section, case.model, settings["U"], rho, settings["t_end"],
                     settings["dt"], x0=settings["x0"], method=settings["method"], **keep)
    elapsed = time.perf_counter() - t0
    _check_finite(r, case, settings)
    _progress("simulate", f"done in {elapsed:.2f} s; writing")
    modes = eigen_modes(case.section, case.model, settings["U"], rho)
    freqs = [f for f, _ in modes]
    peaks, resolution, fig = _response_figure(case, r, freqs)
    batch = _files.Batch()
    files = [
        batch.text(out / "response.csv", _response_csv(r)),
        batch.figure(fig, out / "response.png", dpi=120),
        out / "response.json",
        out / _files.MANIFEST,
    ]
    data = {
        "case": case.name, "file": str(case.path), "rho": rho, **settings,
        "n_samples": int(len(r)), "solver": r.method, "seconds": elapsed,
        "max_abs": {k: float(np.max(np.abs(getattr(r, k)))) for k in ("y", "alpha")},
        "final_abs": {k: float(np.max(np.abs(getattr(r, k)[-max(len(r) // 10, 1):])))
                      for k in ("y", "alpha")},
        "psd_peak_frequency": peaks,
        "psd_resolution": resolution,
        "eigen_frequencies": freqs,
        "eigen_damping_ratios": [z for _, z in modes],
        "files": [str(f) for f in files],
        "units": {"U": "m/s", "t_end": "s", "dt": "s", "rho": "kg/m^3", "seconds": "s",
                  "x0": "m, rad, m/s, rad/s", "max_abs": "m, rad", "final_abs": "m, rad",
                  "psd_peak_frequency": "Hz", "psd_resolution": "Hz",
                  "eigen_frequencies": "Hz", "eigen_damping_ratios": "-"},
    }
    batch.json(out / "response.json", data)
    _finish(batch, out, "simulate", _inputs(args, case), started)
    lines = [
        f"{case.name}: {settings['method']} response at U = {settings['U']:g} m/s, "
        f"{len(r)} samples in {elapsed:.2f} s",
        f"  max |y| = {data['max_abs']['y']:.4g} m, max |alpha| = "
        f"{data['max_abs']['alpha']:.4g} rad (last tenth: {data['final_abs']['y']:.4g} m, "
        f"{data['final_abs']['alpha']:.4g} rad)",
        "  " + _peaks_text(peaks, resolution, freqs[0] if freqs else None, settings["dt"]),
        "  modes of A(U): "
        + (", ".join(f"{f:.3f} Hz (damping ratio {z:.3f})" for f, z in modes) or "none"),
        f"wrote {', '.join(str(f) for f in files)}",
    ]
    _emit(args, data, lines)
    return 0


def _check_finite(r, case, settings) -> None:
    """Refuse to write a response that is NaN or infinite somewhere (an overflow)."""
    from .entry import UserError

    bad = ~(np.isfinite(np.asarray(r.y, dtype=float))
            & np.isfinite(np.asarray(r.alpha, dtype=float)))
    if bad.any():
        n = int(np.argmax(bad))
        raise UserError(
            f"{case.path}: the response at U = {settings['U']:g} m/s is not finite from "
            f"t = {float(r.t[n]):.4g} s on (an overflow: the model is numerically unusable "
            f"with these values); check the magnitudes of [section], rho and U"
        )


#: a PSD peak is reported only when one Welch segment spans at least this many periods
#: of the lowest mode of ``A(U)`` (of the peak itself when ``A(U)`` has none)
MIN_PERIODS = 3


def response_psd(r, f_lowest: float | None = None):
    """Welch PSD of heave and torsion (:func:`indicial.analysis.postprocess.psd`) and its peaks.

    Parameters
    ----------
    r : Response
        From :func:`indicial.analysis.response.simulate`.
    f_lowest : float, optional
        Lowest mode frequency [Hz]; a peak is kept only when one Welch segment spans
        :data:`MIN_PERIODS` periods of it (default: of the peak's own frequency).

    Returns
    -------
    tuple
        ``(frequency, {"y": density, "alpha": density}, {"y": peak, "alpha": peak},
        resolution)``: peaks [Hz] from :func:`indicial.analysis.postprocess.dominant_frequencies`,
        ``None`` where the record is too short; ``resolution = 1 / segment`` [Hz].
    """
    from ..analysis.postprocess import dominant_frequencies, psd

    spectra = {k: psd(np.asarray(getattr(r, k)), r.dt) for k in ("y", "alpha")}
    resolution = spectra["y"].resolution
    peaks = {}
    for k, spectrum in spectra.items():
        found = dominant_frequencies(spectrum, 1, f_min=0.1)
        peak = float(found[0]) if found.size else None
        reference = f_lowest or peak
        enough = reference is not None and reference / resolution >= MIN_PERIODS
        peaks[k] = peak if enough else None
    return (spectra["y"].frequency, {k: s.density for k, s in spectra.items()}, peaks,
            resolution)


def _rounded(f: float | None, resolution: float) -> str:
    """A peak frequency to the first digit of the resolution ("-" when omitted)."""
    if f is None:
        return "-"
    return f"{f:.{max(0, int(np.ceil(-np.log10(resolution))))}f}"


def _peaks_text(peaks: dict, resolution: float, f_lowest: float | None, dt: float) -> str:
    segment = 1.0 / resolution
    if all(p is not None for p in peaks.values()):
        return (f"PSD peaks: y {_rounded(peaks['y'], resolution)} Hz, alpha "
                f"{_rounded(peaks['alpha'], resolution)} Hz (resolution {resolution:.3g} Hz "
                f"= 1 / Welch segment of {segment:.3g} s)")
    if f_lowest is None:
        return (f"PSD peaks omitted: a Welch segment of {segment:.3g} s spans fewer than "
                f"{MIN_PERIODS} periods of either peak; lengthen --t-end")
    n_seg = 2 ** int(np.ceil(np.log2(MIN_PERIODS / (f_lowest * dt))))
    return (f"PSD peaks omitted: a Welch segment of {segment:.3g} s spans "
            f"{segment * f_lowest:.2g} periods of the lowest mode ({f_lowest:.3f} Hz), "
            f"fewer than {MIN_PERIODS}; use --t-end >= {(2 * n_seg - 1) * dt:.3g} s")


def _response_figure(case, r, freqs):
    from ..plotting import plot_psd, plot_response

    fig, axes = _figure(3, 1, (7.0, 7.5))
    plot_response(r, axes[:2, 0])
    axes[1, 0].sharex(axes[0, 0])
    f, psd, peaks, resolution = response_psd(r, freqs[0] if freqs else None)
    labels = {k: k if peaks[k] is None else f"{k} (peak {_rounded(peaks[k], resolution)} Hz)"
              for k in ("y", "alpha")}
    plot_psd(f, {labels["y"]: psd["y"], labels["alpha"]: psd["alpha"]},
             axes[2, 0], marks=freqs, f_max=min(f[-1], 1.6 * max(freqs or [f[-1] / 1.6])))
    axes[2, 0].set_title(f"PSD, resolution {resolution:.3g} Hz; dotted: modes of A(U)",
                         fontsize="small")
    axes[0, 0].set_title(f"{case.name}: U = {r.U:g} m/s ({r.method})", fontsize="medium")
    return peaks, resolution, fig


# --------------------------------------------------------------------------- fit

_FIT_FUNCTIONS = ("lift_heave", "lift_torsion", "moment_heave", "moment_torsion")


def parse_groups(text: str):
    """``"2"`` -> 2 (all functions); ``"1,1,2,2"`` -> a mapping Ly, La, My, Ma -> groups.

    Raises
    ------
    ValueError
        If ``text`` is not one integer >= 1 or four integers >= 0 separated by commas.
    """
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = None
    if values is None or len(values) not in (1, 4) or min(values) < 0 or max(values) < 1:
        raise ValueError(
            f"--groups {text!r} is not valid: give one integer >= 1 (groups of every "
            f"function) or four integers >= 0 for {', '.join(_FIT_FUNCTIONS)}, e.g. 1,1,2,2"
        )
    if len(values) == 1:
        return values[0]
    return dict(zip(_FIT_FUNCTIONS, values))


def _groups_label(groups) -> str:
    if isinstance(groups, int):
        return f"{groups}"
    return "-".join(str(groups[f]) for f in _FIT_FUNCTIONS)


def add_fit_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", metavar="DATA.csv",
                        help="flutter derivatives in the indicial.cases.derivative_csv CSV format (its header "
                             "states source, convention and reduced velocity)")
    parser.add_argument("--groups", nargs="+", default=["1"], metavar="G",
                        help="exponential groups: one integer for every function, or four "
                             "(Ly,La,My,Ma) such as 1,1,2,2; several candidates are fitted "
                             "and compared (default: 1)")
    parser.add_argument("--section", default=None, metavar="CASE",
                        help="a case file (or shipped case) whose [section] and rho are "
                             "written with the fitted model, and whose onset is computed")
    parser.add_argument("--CL-slope", dest="CL_slope", type=float, default=None,
                        help="hold dC_L/dalpha at this value [1/rad] (default: fitted)")
    parser.add_argument("--CM-slope", dest="CM_slope", type=float, default=None,
                        help="hold dC_M/dalpha at this value [1/rad] (default: fitted)")
    parser.add_argument("--n-starts", dest="n_starts", type=int, default=4,
                        help="starts of the optimiser per candidate (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the perturbed starts (default: %(default)s)")
    parser.add_argument("--rho", type=_positive, default=None,
                        help="air density written into the case file [kg/m^3] (default: "
                             "the --section case's, else 1.25)")
    parser.add_argument("--out", default=None,
                        help="folder for the fitted case files, fit.json, fit.png and a "
                             "manifest.json (default: indicial-output/fit-<data file name>, "
                             "or fit-<name>-2, ... beside an earlier result)")
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier result in --out (default: keep it; a "
                             "fitted case file may have been edited)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON document instead of a summary")


def run_fit(args: argparse.Namespace) -> int:
    from .._support import files as _files
    from ..cases.sections import case_toml
    from ..identify.paper import fit_indicial
    from ..identify.selection import compare_groups
    from ..cases.derivative_csv import read_flutter_derivatives
    from ..plotting import plot_derivatives

    started = time.time()
    candidates = [parse_groups(g) for g in args.groups]
    if args.n_starts < 1:
        raise ValueError(f"--n-starts must be an integer >= 1, got {args.n_starts}")
    data = read_flutter_derivatives(args.data)
    section_case = _case("fit", args.section) if args.section else None
    rho = args.rho or (section_case.rho if section_case else 1.25)
    names = (*OUTPUTS["fit"], *(f"model-groups-{_groups_label(g)}.toml" for g in candidates))
    out = _files.claim(args.out or Path("indicial-output") / f"fit-{Path(args.data).stem}",
                       names=names, force=args.force, explicit=bool(args.out))
    batch = _files.Batch()
    fig, axes = _figure(4, 2, (9.0, 11.0))
    panels = axes.T.ravel()  # left column H1-H4, right column A1-A4 (paper Figs. 2-3)
    fits, files, lines = [], [], [f"{args.data}: {len(data)} reduced velocities, U_red in "
                                   f"[{data.U_red_range[0]:g}, {data.U_red_range[1]:g}]"]
    grid = np.linspace(*data.U_red_range, 200)
    comparison = None
    if section_case is not None:
        # for a structure: each candidate fitted for its onset (flutter weights, the check
        # against p-k on the data) and one recommended by compare_groups' rule
        _progress("fit", f"fitting groups {', '.join(map(_groups_label, candidates))} for "
                         f"{section_case.name}, with p-k on the data ({args.n_starts} starts)")
        t0 = time.perf_counter()
        comparison = compare_groups(data, section_case.section, rho, groups=candidates,
                                    CL_slope=args.CL_slope, CM_slope=args.CM_slope,
                                    seed=args.seed, n_starts=args.n_starts)
        per_fit = (time.perf_counter() - t0) / len(candidates)
    for n, groups in enumerate(candidates):
        label = _groups_label(groups)
        if comparison is None:
            _progress("fit", f"fitting groups {label} ({args.n_starts} starts)")
            t0 = time.perf_counter()
            fit = fit_indicial(data, groups, CL_slope=args.CL_slope, CM_slope=args.CM_slope,
                               seed=args.seed, n_starts=args.n_starts)
            elapsed = time.perf_counter() - t0
            onset = None
        else:
            fit, elapsed = comparison.choices[n].fit, per_fit
            onset = fit.onset
        path = out / f"model-groups-{label}.toml"
        comments = (
            f"Indicial model fitted by 'indicial fit' to {args.data}\n"
            f"(source: {data.source}); groups {label} (Ly, La, My, Ma), relative residuals "
            f"max {fit.max_residual:.3g}.\n"
            + ("" if section_case else "Add a [section] table to use it with 'indicial "
               "flutter' or 'indicial simulate'.\n")
        )
        batch.text(path, case_toml(
            rho=rho, section=section_case.section if section_case else None, model=fit.model,
            name=f"fit-{Path(args.data).stem}-groups-{label}",
            description=f"fitted to {Path(args.data).name}, groups {label}",
            comments=comments))
        files.append(path)
        plot_derivatives(fit.model, None, panels, names=("H1", "H2", "H3", "H4", "A1", "A2",
                                                         "A3", "A4"),
                         U_red=grid, label=f"groups {label}", color=f"C{n}")
        fits.append({
            "groups": groups, "label": label, "parameters": fit.parameters,
            "standard_errors": fit.standard_errors, "residual": fit.residual,
            "max_residual": fit.max_residual, "cost": fit.cost, "converged": fit.converged,
            "identified": fit.identified, "flags": fit.flags, "seconds": elapsed, "case_file": str(path),
            "onset": None if onset is None else _result_dict(onset),
        })
        if comparison is not None:
            fits[-1].update(
                onset_error=_finite(fit.onset_error), onset_std=_finite(fit.onset_std),
                onset_flags=list(fit.onset_flags),
                recommended=comparison.choices[n] is comparison.recommended)
        onset_text = "" if onset is None else (
            f"; onset {onset.U:.3f} m/s, {onset.f:.3f} Hz" if onset.found else
            f"; {onset.message}")
        if comparison is not None and fit.onset_error is not None:
            onset_text += f" ({100 * fit.onset_error:+.2f} % vs p-k on the data"
            onset_text += (f", +-{100 * fit.onset_std / onset.U:.1f} %)"
                           if fit.onset_std and onset.found else ")")
        lines.append(f"  groups {label:<8} max relative residual {fit.max_residual:.3g}, "
                     f"CL' = {fit.model.CL_slope:.4g}, CM' = {fit.model.CM_slope:.4g}"
                     f"{onset_text}")
        if not fit.identified:
            flagged = ", ".join(f"{name} ({why})" for name, why in fit.flags.items())
            lines.append(f"    not identified: {'not converged; ' if not fit.converged else ''}"
                         f"{flagged or 'see fit.json'}")
    if comparison is not None:
        ref = comparison.reference
        if ref is not None:
            lines.append("  p-k on the data: " + (f"{ref.U:.3f} m/s, {ref.f:.3f} Hz"
                                                   if ref.found else ref.message))
        lines.append(f"  {comparison.rule}")
        for c, entry in zip(comparison.choices, fits):
            if c.fit.onset_flags:
                lines.append(f"    groups {entry['label']} flagged: {'; '.join(c.fit.onset_flags)}")
    plot_derivatives(None, data, panels, names=("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4"),
                     measured_label="data")
    fig.suptitle(f"{Path(args.data).name}: {data.source}\nplotted in Scanlan & Tomko's "
                 f"convention against U/(f B)", fontsize="small")
    files.append(batch.figure(fig, out / "fit.png", dpi=110))
    files += [out / "fit.json", out / _files.MANIFEST]
    result = {"data": str(args.data), "source": data.source, "rho": rho,
              "section": args.section, "fits": fits, "files": [str(f) for f in files],
              "reference": None if comparison is None or comparison.reference is None
              else _result_dict(comparison.reference),
              "recommendation": None if comparison is None else comparison.rule,
              "units": {"rho": "kg/m^3", "seconds": "s", "onset": RESULT_UNITS}}
    batch.json(out / "fit.json", result)
    inputs = _inputs(args)
    inputs["data_file"] = str(args.data)
    if section_case is not None:
        inputs["case_file"] = str(section_case.path)
    _finish(batch, out, "fit", inputs, started)
    lines.append(f"wrote {', '.join(str(f) for f in files)}")
    _emit(args, result, lines)
    return 0
