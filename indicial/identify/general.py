"""Fits of general load models to flutter derivatives.

* :func:`fit_load_model` is the generic fitter: any parametrised model
  ``build(params)`` with a ``.derivatives(U_red)`` method (an :class:`IndicialModel`,
  a :class:`LoadModel`, Lin's formulation, ...), with bounds, several starts, and
  optional fast ``predict`` / analytic ``jacobian`` callables, by
  :func:`scipy.optimize.least_squares` on all the parameters.
* :func:`fit_general` fits a general :class:`~indicial.LoadModel` (terms, memoryless
  and rate coefficients) by the separable least squares of
  :mod:`indicial.identify.separable`, as :func:`fit_indicial` fits the paper's model.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from functools import partial

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import NAMES, FlutterDerivatives
from ..aero.functions import IndicialFunction
from .guarantees import _attach_check, _prepare, _sandwich_std
from .result import FitResult, _with_flags
from .separable import (
    _TOL_SEPARABLE,
    _check_derivatives,
    _check_search,
    _choose,
    _Fixed,
    _lag,
    _minimise,
    _misfit,
    _Projection,
    _scales,
    _search,
    _standard_errors,
    _weights,
)

_SCREEN_NFEV = 60  # default evaluations per start in the screening of several starts
_TOL = 1e-7  # default ftol, xtol, gtol


def fit_load_model(
    derivatives: FlutterDerivatives,
    build: Callable[[np.ndarray], object],
    x0,
    lower=None,
    upper=None,
    *,
    names: Sequence[str] | None = None,
    weights=None,
    predict: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    jacobian: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    max_nfev: int | None = None,
    screen_nfev: int = _SCREEN_NFEV,
    tol: float = _TOL,
) -> FitResult:
    """Fit any parametrised load model to flutter derivatives by nonlinear least squares.

    Parameters
    ----------
    derivatives : FlutterDerivatives
        The data, Scanlan & Tomko's convention.
    build : callable
        ``build(x) -> model`` with ``model.derivatives(U_red)`` returning
        :class:`FlutterDerivatives` (an :class:`IndicialModel`, a :class:`LoadModel`, ...).
    x0 : array_like, shape (p,) or (n_starts, p)
        Start(s) of the search; each row is tried and the lowest cost kept.
    lower, upper : array_like, shape (p,), optional
        Bounds on ``x`` (default unbounded). Parametrise positive quantities (decay
        rates) by their logarithm, or bound them.
    names : sequence of str, optional
        Names of the parameters (default ``p0, p1, ...``).
    weights : mapping, array_like (8,) or (8, n), optional
        Weights of the residuals per derivative (a mapping from ``"H1"`` ... to a
        weight, missing names 1) or per derivative and point.
    predict : callable, optional
        ``predict(x, U_red) -> (8, n)`` array of the model's derivatives (H1-H4, A1-A4),
        a fast path; default ``build(x).derivatives(U_red).as_array()``.
    jacobian : callable, optional
        ``jacobian(x, U_red) -> (8, n, p)`` derivative of ``predict`` with respect to
        ``x``; default finite differences.
    max_nfev : int, optional
        Limit on the residual evaluations of each start, screening and continuation
        together (default: no limit but scipy's, ``100 p`` for the continuation).
        Jacobian evaluations come on top (at most one per residual evaluation).
    screen_nfev : int, optional
        With several starts, each is first run for at most this many residual
        evaluations (or ``max_nfev``, if smaller); only the best one is then continued
        to convergence, within what is left of its ``max_nfev`` (a start that crawls
        along a degenerate valley does not cost a full search).
    tol : float, optional
        ``ftol``, ``xtol`` and ``gtol`` of :func:`scipy.optimize.least_squares`.

    Returns
    -------
    FitResult
        ``parameters`` and ``standard_errors`` are in terms of ``x``.

    Raises
    ------
    ValueError
        If there are no more data than parameters, the starts violate the bounds or
        have the wrong length, ``screen_nfev`` or ``max_nfev`` is not an integer >= 1,
        or the model's derivatives are not finite at a start.

    Examples
    --------
    Fit the quasi-steady lift slope of the paper's streamlined model with its indicial
    functions held (one parameter):

    >>> import numpy as np
    >>> from dataclasses import replace
    >>> from indicial import presets
    >>> from indicial.identify.general import fit_load_model
    >>> true = presets.STREAMLINED_MODEL
    >>> data = true.derivatives(np.linspace(2.0, 16.0, 12))
    >>> fit = fit_load_model(data, lambda x: replace(true, CL_slope=x[0]), [1.0],
    ...                      weights={"A1": 0, "A2": 0, "A3": 0, "A4": 0})
    >>> round(fit.parameters["p0"], 6), fit.converged
    (6.48, True)
    """
    return _with_flags(_fit(
        derivatives, build, x0, lower, upper, names=names, weights=weights, predict=predict,
        jacobian=jacobian, max_nfev=max_nfev, screen_nfev=screen_nfev, tol=tol,
    ))


def _fit(derivatives, build, x0, lower, upper, *, names, weights, predict, jacobian,
         max_nfev, screen_nfev, tol) -> FitResult:
    """:func:`fit_load_model` without the flags in its message."""
    data_fd = _check_derivatives(derivatives)
    U_red = data_fd.U_red
    data = data_fd.as_array()
    n = U_red.size
    screen_nfev = _checks.integer("screen_nfev", screen_nfev, minimum=1)
    if max_nfev is not None:
        max_nfev = _checks.integer("max_nfev", max_nfev, minimum=1)
    starts, lo, hi, names = _check_starts(x0, lower, upper, names)
    p = starts.shape[1]
    w = _weights(weights, n)
    m = int(np.count_nonzero(w))
    if m <= p:
        raise ValueError(
            f"too few data for the number of parameters: {n} reduced velocities give {m} "
            f"weighted values of the eight derivatives for {p} parameters; need more "
            f"values than parameters"
        )
    factor = w / _scales(data)[:, None]
    if predict is None:
        def predict(x, U):
            return build(x).derivatives(U).as_array()

    count = [0]

    def residuals(x):
        count[0] += 1
        return (factor * (predict(x, U_red) - data)).ravel()

    jac = "2-point"
    if jacobian is not None:
        def jac(x):
            count[0] += 1
            return (factor[:, :, None] * jacobian(x, U_red)).reshape(8 * n, p)

    best = _best_start(residuals, jac, starts, lo, hi, max_nfev=max_nfev,
                       screen_nfev=screen_nfev, tol=tol)
    model = build(best.x)
    fitted = model.derivatives(U_red)
    residual, rms = _misfit(fitted, data)
    se, at_bound, undetermined, rank = _standard_errors(best, m, p)
    return FitResult(
        model=model,
        parameters={k: float(v) for k, v in zip(names, best.x)},
        standard_errors={k: float(v) for k, v in zip(names, se)},
        residual=residual,
        rms=rms,
        cost=float(best.cost),
        n_evaluations=count[0],
        converged=bool(best.status > 0),
        n_starts=len(starts),
        x=best.x,
        message=best.message,
        fitted=fitted,
        data=data_fd,
        at_bounds=tuple(k for k, b in zip(names, at_bound) if b),
        undetermined=tuple(k for k, u in zip(names, undetermined) if u),
        rank=rank,
    )


def _check_starts(x0, lower, upper, names):
    """The starts ``(n_starts, p)``, the bounds and the names of :func:`fit_load_model`,
    checked."""
    starts = _checks.finite_array("x0", x0)
    if starts.ndim == 1:
        starts = starts[None, :]
    if starts.ndim != 2 or starts.shape[1] == 0:
        raise ValueError(f"x0 must have shape (p,) or (n_starts, p) with p >= 1, got {starts.shape}")
    p = starts.shape[1]
    lo = np.full(p, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    hi = np.full(p, np.inf) if upper is None else np.asarray(upper, dtype=float)
    for label, bound in (("lower", lo), ("upper", hi)):
        if bound.shape != (p,) or np.isnan(bound).any():
            raise ValueError(f"{label} must have shape ({p},) without NaN, got {bound!r}")
    if (lo >= hi).any():
        i = int(np.argmax(lo >= hi))
        raise ValueError(f"lower[{i}] = {lo[i]!r} must be below upper[{i}] = {hi[i]!r}")
    outside = (starts < lo) | (starts > hi)
    if outside.any():
        s, i = np.argwhere(outside)[0]
        raise ValueError(
            f"start {s} has x[{i}] = {starts[s, i]!r} outside its bounds "
            f"[{lo[i]!r}, {hi[i]!r}]"
        )
    names = [f"p{i}" for i in range(p)] if names is None else [str(v) for v in names]
    if len(names) != p:
        raise ValueError(f"names must give {p} names, got {len(names)}")
    return starts, lo, hi, names


def _best_start(residuals, jac, starts, lo, hi, *, max_nfev, screen_nfev, tol):
    """The best of the searches from ``starts``: every start gets at most ``max_nfev``
    residual evaluations in all; with several starts the first ``screen_nfev`` of them
    (or fewer) are the screening, and only the best start goes on to convergence."""
    if len(starts) == 1:
        screen = max_nfev
    else:
        screen = screen_nfev if max_nfev is None else min(screen_nfev, max_nfev)
    best = None
    for s, start in enumerate(starts):
        r0 = residuals(start)
        if not np.isfinite(r0).all():
            raise ValueError(f"the model's derivatives are not finite at start {s}: x = {start!r}")
        res = _minimise(residuals, start, lo, hi, tol=tol, max_nfev=screen, jac=jac)
        if best is None or res.cost < best.cost:
            best = res
    if len(starts) > 1 and best.status == 0:  # stopped by the screening budget: go on
        left = None if max_nfev is None else max_nfev - best.nfev
        if left is None or left > 0:
            best = _minimise(residuals, best.x, lo, hi, tol=tol, max_nfev=left, jac=jac)
    return best


_FORCES_2D = ("lift", "moment")
_INPUTS_2D = ("heave_velocity", "torsion", "torsion_velocity")


def _pair(name, value) -> tuple[str, str]:
    try:
        force, inp = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (force, input), got {value!r}") from None
    if force not in _FORCES_2D or inp not in _INPUTS_2D:
        raise ValueError(
            f"{name} = {value!r}: force must be one of {', '.join(_FORCES_2D)} and input one "
            f"of {', '.join(_INPUTS_2D)} (the two-force, three-input model of "
            f"indicial.LoadModel that eight flutter derivatives determine)"
        )
    return str(force), str(inp)


class _GeneralSeparable(_Projection):
    """One force of a general :class:`~indicial.LoadModel` by variable projection.

    Every coefficient of the model enters the derivatives through a complex gain ``T``
    on one (force, input) pair: 1 for a term's slope and a memoryless coefficient,
    ``i k`` for a rate coefficient, ``-i k / (b + i k)`` for ``slope * a_i`` of a group
    (``Phi = 1 - sum a_i exp(-b_i s)``). The derivatives are real-linear in ``(Re T,
    Im T)``: ``X = alpha Re T + beta Im T`` per derivative and point, with ``alpha``
    the derivatives of a unit memoryless coefficient and ``beta k`` those of a unit
    rate coefficient, both computed by :meth:`LoadModel.derivative_values` (exact:
    the model is linear in its coefficients). The search and its Jacobian are those of
    :class:`~indicial.identify.separable._Projection`.
    """

    def __init__(self, force, spec, data, factor, U_red):
        from ..aero.loads import LoadModel

        self.force = force
        rows = slice(0, 4) if force == "lift" else slice(4, 8)
        U_red = np.asarray(U_red, dtype=float)
        self.ik = 1j * np.pi / U_red
        self.n = U_red.size
        self.fac = factor[rows]
        h = _FORCES_2D.index(force)
        self.maps = {}
        for (f, inp) in spec.pairs(force):
            unit = np.zeros((2, 3))
            unit[h, _INPUTS_2D.index(inp)] = 1.0
            alpha = LoadModel(direct=unit).derivative_values(U_red)[rows]
            beta = LoadModel(rate=unit).derivative_values(U_red)[rows] / self.ik.imag
            self.maps[(f, inp)] = (alpha, beta)
        self.linear = spec.linear(force)  # [(kind, pair)] of the theta-free columns
        fixed = [self._map(pair, np.ones(self.n) if kind != "rate" else self.ik)
                 for kind, pair in self.linear]
        self.fixed = np.column_stack(fixed) if fixed else np.zeros((4 * self.n, 0))
        self.y = (self.fac * data[rows]).ravel()
        self.owner = spec.owner(force)  # the pair of each decay rate
        self.fs = list(dict.fromkeys(self.owner))
        self.fitted_slope = True
        self.q = self.fixed.shape[1] + len(self.owner)
        self._cache = (None, None)

    def _map(self, pair, T):
        alpha, beta = self.maps[pair]
        return (self.fac * (alpha * T.real + beta * T.imag)).ravel()

    def _columns(self, f, b, derivative=False):
        b = np.asarray(b, dtype=float)[:, None]
        ik = self.ik[None, :]
        T = b * ik / (b + ik) ** 2 if derivative else -_lag(self.ik, b[:, 0])
        alpha, beta = self.maps[f]
        cols = alpha[None] * T.real[:, None, :] + beta[None] * T.imag[:, None, :]
        cols = self.fac[None] * cols
        return cols.reshape(b.shape[0], -1).T


class _GeneralSpec:
    """Which coefficients of a general load model are fitted, and their names."""

    def __init__(self, terms, direct, rate):
        if not isinstance(terms, Mapping) or not terms:
            raise ValueError(
                f"terms must be a non-empty mapping (force, input) -> number of groups, "
                f"e.g. {{('lift', 'torsion'): 2}}, got {terms!r}"
            )
        self.terms = {}
        for key, g in terms.items():
            pair = _pair("terms key", key)
            if isinstance(g, bool) or not isinstance(g, (int, np.integer)) or g < 0:
                raise ValueError(f"terms[{key!r}] must be an integer >= 0 (groups), got {g!r}")
            self.terms[pair] = int(g)
        self.direct = [_pair("direct entry", d) for d in direct]
        self.rate = [_pair("rate entry", r) for r in rate]
        for pair in self.direct:
            if pair in self.terms:
                raise ValueError(
                    f"direct entry {pair!r} duplicates the slope of the term on the same "
                    f"force and input (both are a memoryless gain): fit one of them"
                )
        for label, entries in (("direct", self.direct), ("rate", self.rate)):
            if len(set(entries)) != len(entries):
                raise ValueError(f"{label} lists a (force, input) pair twice: {entries!r}")

    def pairs(self, force):
        return sorted({p for p in list(self.terms) + self.direct + self.rate if p[0] == force})

    def linear(self, force):
        return ([("slope", p) for p in self.terms if p[0] == force]
                + [("direct", p) for p in self.direct if p[0] == force]
                + [("rate", p) for p in self.rate if p[0] == force])

    def owner(self, force):
        return [p for p in self.terms if p[0] == force for _ in range(self.terms[p])]

    def names(self, force):
        """Names of the linear coefficients, then of the decay rates, of one force."""
        lin = []
        for kind, (f, inp) in self.linear(force):
            lin.append(f"{f}.{inp}.slope" if kind == "slope" else f"{kind}.{f}.{inp}")
        groups, counts = [], {}
        for f, inp in self.owner(force):
            counts[(f, inp)] = counts.get((f, inp), 0) + 1
            groups.append(f"{f}.{inp}.b{counts[(f, inp)]}")
        return lin, groups


def fit_general(
    derivatives: FlutterDerivatives,
    terms: Mapping,
    direct: Sequence = (),
    rate: Sequence = (),
    weights=None,
    seed: int = 0,
    *,
    n_starts: int = 4,
    b_bounds: tuple[float, float] | None = None,
    max_nfev: int | None = None,
    section=None,
    rho: float | None = None,
    U_range: tuple[float, float] | None = None,
    flutter_weighting: bool = True,
) -> FitResult:
    """Identify a general :class:`~indicial.LoadModel` from flutter derivatives.

    The model's terms (a slope and ``Phi = 1 - sum a_i exp(-b_i s)`` on one force and
    input), memoryless (``direct``) and rate (``rate``, added-mass) coefficients are
    fitted to all eight derivatives by the separable least squares of
    :func:`fit_indicial` (every coefficient but the decay rates is linear and
    eliminated; ``log b_i`` from a screened grid, exact Jacobian), with the same
    scaling, weights, bounds, flutter weighting and check. The paper's model is
    ``terms = {("lift", "heave_velocity"): g, ("lift", "torsion"): g, ("moment",
    "heave_velocity"): g, ("moment", "torsion"): g}`` with one slope per term (the
    paper ties the two of each force together: :func:`fit_indicial`).

    Parameters
    ----------
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.
    terms : mapping of (force, input) to int
        Exponential groups of each term; forces ``"lift"``, ``"moment"``, inputs
        ``"heave_velocity"`` (``w = y'/U``), ``"torsion"`` (``alpha``),
        ``"torsion_velocity"`` (``b alpha'/U``) as in :class:`~indicial.LoadModel`.
        0 groups: a slope alone.
    direct, rate : sequence of (force, input), optional
        Memoryless and rate coefficients to fit (``LoadModel.direct``, ``.rate``); a
        memoryless one on a pair that has a term is refused (the same gain twice).
    weights, seed, n_starts, b_bounds, max_nfev, section, rho, U_range, flutter_weighting
        As for :func:`fit_indicial`.

    Returns
    -------
    FitResult
        ``model`` is a :class:`~indicial.LoadModel`; ``parameters`` are named
        ``lift.torsion.slope``, ``lift.torsion.a1``, ``lift.torsion.b1``,
        ``direct.lift.torsion_velocity``, ``rate.moment.heave_velocity``, ...

    Raises
    ------
    ValueError
        On an invalid ``terms``, ``direct`` or ``rate`` entry, fewer data values than
        parameters for a force, or as :func:`fit_indicial`.

    Examples
    --------
    Issue 11's extended one-group model: the paper's four terms, each with its own
    slope, plus a memoryless ``b alpha'/U`` coefficient and a heave added-mass
    coefficient per force. A model of that form is recovered from its own derivatives:

    >>> import numpy as np
    >>> from indicial import LoadModel, LoadTerm
    >>> from indicial.identify.general import fit_general
    >>> true = LoadModel(
    ...     terms=(LoadTerm("lift", "heave_velocity", 6.0, [(0.4, 0.2)]),
    ...            LoadTerm("lift", "torsion", 5.5, [(0.3, 0.5)]),
    ...            LoadTerm("moment", "heave_velocity", 1.2, [(0.5, 0.8)]),
    ...            LoadTerm("moment", "torsion", 1.4, [(0.4, 0.3)])),
    ...     direct=[[0.0, 0.0, 1.5], [0.0, 0.0, -0.4]], rate=[[1.57, 0.0, 0.0], [0.1, 0.0, 0.0]])
    >>> terms = {(f, i): 1 for f in ("lift", "moment") for i in ("heave_velocity", "torsion")}
    >>> both = [("lift", "torsion_velocity"), ("moment", "torsion_velocity")]
    >>> heave = [("lift", "heave_velocity"), ("moment", "heave_velocity")]
    >>> fit = fit_general(true.derivatives(np.linspace(1.0, 20.0, 16)), terms, both, heave)
    >>> round(fit.parameters["rate.lift.heave_velocity"], 6), fit.max_residual < 1e-8
    (1.57, True)
    """
    # long for its docstring; the steps are the functions below
    data_fd = _check_derivatives(derivatives)
    spec = _GeneralSpec(terms, direct, rate)
    n_starts, max_nfev = _check_search(n_starts, max_nfev, seed)
    _check_general_counts(spec, data_fd.U_red.size)
    setup = _prepare(data_fd, weights, b_bounds, seed, section, rho, U_range, flutter_weighting)
    problems = [_GeneralSeparable(f, spec, data_fd.as_array(), setup.factor, data_fd.U_red)
                for f in _FORCES_2D]
    results, tried, joint = _search(
        problems, [(p.force,) + o for p in problems for o in p.owner], setup.grid,
        n_starts=n_starts, log_lo=setup.log_lo, log_hi=setup.log_hi, max_nfev=max_nfev,
        tol=_TOL_SEPARABLE,
    )
    best, (model, params), verdict = _choose(
        results, lambda res: _general_model(spec, problems, joint.split(res.x)), setup.accept)
    thetas = joint.split(best.x)
    fit, free = _general_result(spec, problems, thetas, best, model, params, data_fd,
                                setup.factor, n_evaluations=joint.count,
                                n_starts=len(results), n_screened=tried)
    std = partial(_general_onset_std, spec, problems, thetas, free, fit, setup)
    return _with_flags(_attach_check(fit, setup, verdict, std))


def _general_result(spec, problems, thetas, best, model, params, data_fd, factor, *,
                    n_evaluations, n_starts, n_screened):
    """The :class:`FitResult` of :func:`fit_general` at the minimum ``best``, and which
    of the projection's variables are free (not on a bound)."""
    fitted = model.derivatives(data_fd.U_red)
    residual, rms = _misfit(fitted, data_fd.as_array())
    names_all, active, se, at_bound, undetermined, rank = _projection_errors(
        spec, problems, thetas, best, factor)
    fit = FitResult(
        model=model, parameters=params, standard_errors=_reported_errors(params, se),
        residual=residual, rms=rms, cost=float(best.cost),
        n_evaluations=n_evaluations, converged=bool(best.status > 0),
        n_starts=n_starts, x=np.asarray(best.x), message=best.message, fitted=fitted,
        data=data_fd,
        at_bounds=tuple(nm for nm, b in zip(names_all, at_bound) if b and nm in params),
        undetermined=tuple(nm.replace(".S_a", ".a") for nm, u in zip(names_all, undetermined)
                           if u and nm.replace(".S_a", ".a") in params),
        rank=rank, n_screened=n_screened,
    )
    return fit, np.array(active) == 0


def _check_general_counts(spec: _GeneralSpec, n: int) -> None:
    """More data values than parameters for each force, or a ValueError."""
    for force in _FORCES_2D:
        lin, grp = spec.names(force)
        p = len(lin) + 2 * len(grp)
        if 4 * n <= p:
            raise ValueError(
                f"too few points for the number of parameters: {n} reduced velocities give "
                f"{4 * n} values of the {force} derivatives for {p} parameters "
                f"({', '.join(lin + grp)} and the amplitudes); need more values than "
                f"parameters"
            )


def _general_model(spec: _GeneralSpec, problems, thetas):
    """The :class:`~indicial.LoadModel` of the decay rates ``exp(theta)`` of each
    force and its parameters by name: ``(model, params)``."""
    from ..aero.loads import LoadModel, LoadTerm

    term_list, D, E = [], np.zeros((2, 3)), np.zeros((2, 3))
    params = {}
    for p, th in zip(problems, thetas):
        c = p.solve(th)[0]
        lin_names, _ = spec.names(p.force)
        slopes = {}
        for (kind, pair), name, value in zip(p.linear, lin_names, c):
            params[name] = float(value)
            h, j = _FORCES_2D.index(pair[0]), _INPUTS_2D.index(pair[1])
            if kind == "slope":
                slopes[pair] = float(value)
            elif kind == "direct":
                D[h, j] = value
            else:
                E[h, j] = value
        amps = c[len(p.linear):]
        for pair, S in slopes.items():
            idx = [i for i, o in enumerate(p.owner) if o == pair]
            a = [float(amps[i] / S) if abs(S) > 1e-300 else 0.0 for i in idx]
            b = [float(np.exp(th[i])) for i in idx]
            for m, (ai, bi) in enumerate(zip(a, b), start=1):
                params[f"{pair[0]}.{pair[1]}.a{m}"] = ai
                params[f"{pair[0]}.{pair[1]}.b{m}"] = bi
            term_list.append(LoadTerm(pair[0], pair[1], S, IndicialFunction(tuple(zip(a, b)))))
    return LoadModel(terms=tuple(term_list), direct=D, rate=E, name="fitted"), params


def _projection_errors(spec: _GeneralSpec, problems, thetas, best, factor):
    """Standard errors in the (linear coefficients, log b) variables of the projection
    at the minimum ``best``: the full Jacobian is ``[A, c_j dA/dtheta_j]`` per force.
    ``(names, active, se by name, at_bound, undetermined, rank)``; the amplitudes
    are named ``<force>.<input>.S_a<i>`` (the slope times ``a_i``)."""
    blocks, names_all, x_all, active = [], [], [], []
    p_theta = sum(len(p.owner) for p in problems)
    theta_active = np.asarray(getattr(best, "active_mask", np.zeros(p_theta)), dtype=int)
    off = 0
    for p, th in zip(problems, thetas):
        c, _, _, D = p.solve(th)
        A, _ = p.columns(th)
        nf = p.fixed.shape[1]
        blocks.append(np.hstack([A, D * c[nf:]]))
        lin_names, grp_names = spec.names(p.force)
        amp_names = [nm.replace(".b", ".S_a") for nm in grp_names]
        names_all += lin_names + amp_names + grp_names
        x_all += list(c) + list(th)
        active += [0] * len(c) + list(theta_active[off:off + len(th)])
        off += len(th)
    J_full = np.zeros((sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)))
    r0 = c0 = 0
    for blk in blocks:
        J_full[r0:r0 + blk.shape[0], c0:c0 + blk.shape[1]] = blk
        r0, c0 = r0 + blk.shape[0], c0 + blk.shape[1]
    pseudo = _Fixed(np.array(x_all), None, cost=best.cost, jac=J_full,
                    active_mask=np.array(active, dtype=int))
    m = int(np.count_nonzero(factor))
    se_x, at_bound, undetermined, rank = _standard_errors(pseudo, m, len(x_all))
    return names_all, active, dict(zip(names_all, se_x)), at_bound, undetermined, rank


def _reported_errors(params: dict, se: dict) -> dict:
    """Standard errors of the reported parameters: slopes, direct, rate as they are;
    ``a_i = (S a_i) / S`` and ``b_i`` by the delta method from the projection's
    variables (the slope's error neglected for ``a_i``)."""
    errors = {}
    for name in params:
        stem, last = name.rsplit(".", 1)
        if last == "slope" or name.startswith(("direct.", "rate.")):
            errors[name] = float(se[name])
        elif last.startswith("a"):
            S = params[f"{stem}.slope"]
            errors[name] = float(se[f"{stem}.S_{last}"] / abs(S)) if S else float("nan")
        else:  # b_i = exp(theta_i)
            errors[name] = float(params[name] * se[name])
    return errors


def _general_onset_std(spec, problems, thetas, free, fit, setup, U_red_c):
    """Linearised standard deviation of the onset (``FitResult.onset_std``) of a fit of
    a general model, in the projection's variables ``[c, log b]`` per force: their
    Jacobian at the data (scaled, unweighted) and at the model's flutter reduced
    velocity ``U_red_c``, through :func:`_sandwich_std`."""
    data = fit.data.as_array()
    U_red = fit.data.U_red
    n = U_red.size
    scale = _scales(data)
    ones = np.ones((8, n)) / scale[:, None]
    at = [_GeneralSeparable(f, spec, data, ones, U_red) for f in _FORCES_2D]
    at_c = [_GeneralSeparable(f, spec, np.zeros((8, 1)), np.ones((8, 1)),
                              np.array([float(U_red_c)])) for f in _FORCES_2D]
    width = [p.fixed.shape[1] + 2 * len(p.owner) for p in problems]
    J = np.zeros((8 * n, sum(width)))
    dX = np.zeros((8, sum(width)))
    col = 0
    for i_p, (p, pc, th) in enumerate(zip(at, at_c, thetas)):
        c = problems[i_p].solve(th)[0]
        nf = p.fixed.shape[1]
        A, D = p.columns(th)
        Ac, Dc = pc.columns(th)
        w = A.shape[1] + D.shape[1]
        J[4 * n * i_p:4 * n * (i_p + 1), col:col + w] = np.hstack([A, D * c[nf:]])
        dX[4 * i_p:4 * (i_p + 1), col:col + w] = np.hstack([Ac, Dc * c[nf:]])
        col += w
    g = np.array([setup.sensitivity.absolute[k] for k in NAMES]) @ dX
    r = ((fit.fitted.as_array() - data) / scale[:, None]).ravel()
    return _sandwich_std(J[:, free], r, setup.w.ravel(), g[free])
