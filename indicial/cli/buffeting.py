"""``indicial buffeting CASE --U 15 30 45 60``: RMS of the buffeting response.

For each wind speed and method (``--method spectral,covariance,time``) the RMS of each
response (``lateral``, ``vertical``, ``torsion`` on a section; ``vertical@X`` etc. on a
bridge at the positions ``--nodes X ...``, default the case's ``[bridge.wind] nodes``,
else midspan and quarter of the deck; IABSE 2a: the benchmark's midspan and quarter-span
nodes) is
printed and written to ``buffeting.json`` (``results[]`` with ``method``, ``U``,
``rms`` in m or rad, and a ``units`` table), with the response PSDs as
``buffeting-psd.png`` (log-log; for the time method the Welch estimate over the
target, the spectral PSD). Turbulence parameters come from the case (the IABSE cases
carry the benchmark's) and can be overridden (``--Iu --Iw --Lu --Lw --Cu --Cw``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from . import _options, _output

METHODS = ("spectral", "covariance", "time")
#: the files the command writes into its folder (an earlier result is any of them)
OUTPUTS = ("buffeting.json", "buffeting-psd.png")
ADMITTANCES = ("none", "davenport", "sears", "kuessner")
AERODYNAMICS = ("model", "derivatives")  # indicial.wind.buffeting.AERODYNAMICS (a lazy import)


def _positive(text: str) -> float:
    value = _options.as_float(text)
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def _non_negative(text: str) -> float:
    value = _options.as_float(text)
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def _methods(text: str) -> tuple[str, ...]:
    items = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [t for t in items if t not in METHODS]
    if not items or bad:
        raise argparse.ArgumentTypeError(
            f"must be methods among {', '.join(METHODS)} separated by commas, got {text!r}")
    return items


def _node(text: str) -> str:
    try:
        float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a position along the span [m], got {text!r}") from None
    return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", metavar="CASE",
                        help="bridge case file (.toml) or a shipped one: iabse-1.1a, "
                             "iabse-1.1c, iabse-2a")
    parser.add_argument("--U", nargs="+", type=_positive, required=True, metavar="U",
                        help="mean wind speeds [m/s]")
    parser.add_argument("--method", type=_methods, default=("spectral", "covariance"),
                        help="spectral, covariance, time, comma-separated "
                             "(default spectral,covariance)")
    parser.add_argument("--nodes", nargs="+", type=_node, default=None, metavar="X",
                        help="response positions along a bridge [m], written as given "
                             "(default: the case's nodes, e.g. 0 -400 on iabse-2a, the "
                             "benchmark's midspan and quarter-span nodes)")
    parser.add_argument("--aerodynamics", choices=AERODYNAMICS, default="model",
                        help="self-excited forces of the spectral method: the load model "
                             "(as covariance and time, default) or the case's flutter "
                             "derivatives themselves at each frequency")
    parser.add_argument("--admittance", choices=ADMITTANCES, default=None,
                        help="aerodynamic admittance (default: the case's, else davenport)")
    for name, what in (("Iu", "along-wind turbulence intensity [-]"),
                       ("Iw", "vertical turbulence intensity [-]"),
                       ("Lu", "along-wind integral length scale [m]"),
                       ("Lw", "vertical integral length scale [m]"),
                       ("Cu", "Davenport decay constant of u [-]"),
                       ("Cw", "Davenport decay constant of w [-]")):
        kind = _positive if name.startswith("L") else _non_negative
        parser.add_argument(f"--{name}", type=kind, default=None,
                            help=f"{what} (default: the case's)")
    parser.add_argument("--duration", type=_positive, default=3600.0,
                        help="time method: simulated record [s] (default 3600)")
    parser.add_argument("--dt", type=_positive, default=None,
                        help="time method: step [s] (default 1/(20 f_max))")
    parser.add_argument("--seed", type=int, default=1, help="time method: wind seed (default 1)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default indicial-output/buffeting-CASE)")
    parser.add_argument("--no-plot", action="store_true", help="do not draw the PSD figure")
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier result in --out (default: keep it)")


def run(args) -> int:
    """Run ``indicial buffeting``; returns the exit status."""
    from .._support import files as _files
    from ..cases.buffeting import read_buffeting_case

    started = time.time()
    overrides = {k: getattr(args, k) for k in ("Iu", "Iw", "Lu", "Lw", "Cu", "Cw")
                 if getattr(args, k) is not None}
    admittance = args.admittance
    if admittance == "kuessner":
        from ..aero.functions import kuessner

        admittance = kuessner()
    bc = read_buffeting_case(args.case, admittance=admittance, turbulence=overrides)
    buf = bc.buffeting
    # the output folder is claimed before any work: an earlier result is kept unless
    # --force, as for every command (indicial._support.files.claim)
    nodes = _nodes(args, buf)
    if "time" in args.method:  # memory estimated before the folder is made, any speed
        for U in args.U:
            buf.check_time(U, duration=args.duration, dt=args.dt, names=_TIME_OPTIONS)
    out = _output.claim(args, OUTPUTS, Path("indicial-output") / f"buffeting-{bc.name}",
                        "buffeting")
    results, psds = _run_all(args, buf, nodes)
    data = {"case": bc.name, "notes": list(bc.notes), "admittance": str(args.admittance or
            "case default"), "turbulence": vars_of(buf.turbulence), "nodes": nodes,
            "spectral_aerodynamics": args.aerodynamics,
            "results": results, "units": UNITS, "seconds": time.time() - started}
    batch = _files.Batch()
    written = [batch.json(out / "buffeting.json", data)]
    if not args.no_plot:
        fig = _plot(psds, bc.name)
        if fig is not None:
            written.append(batch.figure(fig, out / "buffeting-psd.png", dpi=120))
    _output.finish(batch, out, "buffeting", _output.inputs(args, case_name=bc.name), started)
    print(f"wrote {', '.join(str(f) for f in written)}, {out / _files.MANIFEST}")
    return 0


#: how the time method's run is set from the command line (its memory message)
_TIME_OPTIONS = {"duration": "--duration ", "dt": "--dt ", "discard": None, "points": None,
                 "method": "--method spectral,covariance"}


def _nodes(args, buf):
    """The response positions: ``--nodes`` (checked before ``--out`` is made: positions
    where the deck moves), else the case's own."""
    from ..wind.span import node_shapes

    nodes = args.nodes
    if buf.structure.n_nodes == 1 and nodes is not None:
        raise ValueError("--nodes: the case is a section (one strip); give --nodes only for "
                         "a bridge")
    if nodes is None:
        return None if buf.nodes is None else list(buf.nodes)
    try:
        node_shapes(buf.structure, nodes)
    except ValueError as err:
        raise ValueError(f"--nodes {' '.join(nodes)}: {err}") from None
    return nodes


#: units of the numbers in buffeting.json
UNITS = {"U": "m/s", "rms": {"lateral": "m", "vertical": "m", "torsion": "rad"},
         "seconds": "s", "duration": "s", "dt": "s",
         "filter_error": "relative PSD error of the shaping filters over the band",
         "coherence_error": "relative error of the modal load matrix in the rational coherence model",
         "rms_standard_error": "relative standard error of the RMS (record length)"}

#: the run's diagnostics kept in buffeting.json
_INFO = ("filter_error", "coherence_error", "n_states", "rms_standard_error", "duration", "dt",
         "seed")


def _run_all(args, buf, nodes) -> tuple[list, list]:
    """Every wind speed by every method: the rows of ``results[]`` and the responses,
    each row printed as it is done."""
    results, psds = [], []
    if "covariance" in args.method:  # its filters fitted once, for every speed together
        buf.prepare_covariance(args.U)
    for U in args.U:
        for method in args.method:
            kwargs = {}
            if method == "spectral":
                kwargs = {"aerodynamics": args.aerodynamics}
            if method == "time":
                kwargs = dict(duration=args.duration, dt=args.dt, seed=args.seed)
            t0 = time.time()
            res = buf.run(U, method, nodes, **kwargs)
            seconds = time.time() - t0
            rms = {k: v for k, v in res.rms.items() if not k.startswith("q:")}
            info = {k: v for k, v in res.info.items() if k in _INFO}
            if "rms_standard_error" in info:
                info["rms_standard_error"] = {k: v for k, v in info["rms_standard_error"].items()
                                              if not k.startswith("q:")}
            results.append({"method": method, "U": U, "rms": rms, "seconds": seconds,
                            "info": info})
            psds.append(res)
            cells = "  ".join(f"{k} {v:.4g}" for k, v in rms.items())
            print(f"U = {U:g} m/s  {method:<10s}  {cells}", flush=True)
    return results, psds


def vars_of(turb) -> dict:
    """The turbulence parameters of ``buffeting.json``."""
    return {k: getattr(turb, k) for k in ("Iu", "Iw", "Lu", "Lw", "kind", "Cu", "Cw")}


def _plot(results, name):
    """The response PSDs as a figure (no pyplot: the caller's backend is left alone)."""
    from matplotlib.figure import Figure

    with_psd = [r for r in results if r.psd is not None]
    if not with_psd:
        return None
    names = [k for k in with_psd[0].psd if not k.startswith("q:")]
    fig = Figure(figsize=(7, 2.4 * len(names)))
    axes = fig.subplots(len(names), 1, squeeze=False)
    for ax, nm in zip(axes[:, 0], names):
        for r in with_psd:
            ok = r.f > 0
            style = "-" if r.method == "spectral" else "."
            ax.loglog(r.f[ok], r.psd[nm][ok], style, ms=2, label=f"{r.method}, U = {r.U:g}")
        ax.set_ylabel(f"{nm} PSD")
        ax.grid(True, which="both", alpha=0.3)
    axes[-1, 0].set_xlabel("f [Hz]")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title(f"{name}: one-sided response PSD [m^2/Hz, rad^2/Hz]")
    fig.tight_layout()
    return fig
