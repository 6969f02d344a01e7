"""Identification of load models from flutter derivatives (paper Sec. 4.1.2, Eq. 14).

Nobody measures indicial functions directly; they are fitted to flutter derivatives.
The residual of one derivative ``j`` at reduced velocity ``U_red,n`` is

.. math:: r_{jn} = w_{jn} \\frac{X_j^{model}(U_{red,n}) - X_j^{data}(U_{red,n})}{s_j},

with ``s_j`` the root mean square of the data of derivative ``j`` (so that ``H3*``,
which grows like ``U_red^2``, does not drown ``A2*``) and ``w`` optional weights; all
eight derivatives are fitted together by :func:`scipy.optimize.least_squares`. The
paper's Eq. 14 sums the norms of the four errors of each force; this is the
least-squares version of the same target.

Two layers:

* :func:`fit_load_model` is the generic fitter: any parametrised model
  ``build(params)`` with a ``.derivatives(U_red)`` method (an :class:`IndicialModel`,
  a :class:`LoadModel`, Lin's formulation, ...), with bounds, several starts, and
  optional fast ``predict`` / analytic ``jacobian`` callables.
* :func:`fit_indicial` is the front end for the paper's model (Eq. 7-13): the slopes
  ``dC_L/dalpha``, ``dC_M/dalpha`` (fitted or held) and ``(a_i, b_i)`` groups per
  function with ``b_i = exp(beta_i) > 0``. For fixed ``b_i`` the derivatives are linear
  in the slopes and in ``slope * a_i``: the fit is separable (variable projection,
  Golub & Pereyra 1973). Those are eliminated exactly and only ``beta_i`` is searched,
  from the best points of a screened grid, with the exact Jacobian of the projected
  residual.

Given a structure (``fit_indicial(..., section=, rho=)``) the fit serves its flutter
onset: :func:`onset_sensitivity` differentiates the p-k onset with respect to each
derivative, :func:`flutter_weights` turns that into weights around the flutter reduced
velocity, and the fitted model's own state-space onset is checked against p-k on the
data (``FitResult.onset_flags``), with its linearised uncertainty
(``FitResult.onset_std``). :func:`compare_groups` fits 1, 2, 3 groups side by side
with the flutter onset each predicts (the paper's Table 10 story) and recommends one
by a stated rule, never a flagged one.

References
----------
M. Costa, C. Borri, "Application of indicial functions in bridge deck aeroelasticity",
J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881, doi:10.1016/j.jweia.2006.06.004.
M. Zahlten, C. Borri, M. Salvatori (2004): several very different coefficient sets fit
the same derivatives equally well - judge a fit by its derivatives and its flutter onset.
G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and nonlinear least
squares problems whose variables separate", SIAM J. Numer. Anal. 10 (1973) 413-432,
doi:10.1137/0710036.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import NAMES, FlutterDerivatives
from ..aero.functions import DECAY_RATE_RANGE, IndicialFunction
from ..aero.loads import IndicialModel

FUNCTIONS = ("lift_heave", "lift_torsion", "moment_heave", "moment_torsion")
_SCREEN_NFEV = 60  # default evaluations per start in the screening of several starts
_TOL = 1e-7  # default ftol, xtol, gtol
#: Why FitResult.flags lists a parameter.
_REASONS = ("on a bound", "not determined by the data", "standard error above |value|")


@dataclass(frozen=True, eq=False)
class FitResult:
    """The outcome of a fit of a load model to flutter derivatives.

    Attributes
    ----------
    model : IndicialModel or LoadModel
        The fitted model (whatever ``build`` returns).
    parameters : dict of str to float
        The fitted parameters by name. :func:`fit_indicial` gives the physical ones
        (``CL_slope``, ``lift_heave.a1``, ``lift_heave.b1``, ...); the generic fitter
        the search variables themselves.
    standard_errors : dict of str to float
        One standard deviation of each parameter from the Jacobian at the solution,
        ``s^2 (J^T J)^-1`` with ``s^2`` the residual variance, the parameters on a
        bound held fixed. NaN for a parameter on a bound or one the data do not
        determine (listed in ``at_bounds`` and ``undetermined``).
    residual : dict of str to float
        Root mean square misfit of each derivative divided by the root mean square of
        its data [-].
    rms : dict of str to float
        Root mean square misfit of each derivative [-].
    cost : float
        ``0.5 * sum(r^2)`` of the scaled, weighted residuals (module docstring).
    n_evaluations : int
        Model evaluations over all starts: residuals (including those of finite
        differences and one check of each start) plus analytic Jacobians.
    converged : bool
        Whether the optimiser stopped, for the best start, on one of its tolerances
        (``ftol``, ``xtol``, ``gtol``) rather than on the evaluation limit. Only that:
        it does not say that the minimum is the global one, nor that the data
        determine the parameters (see ``flags`` and ``identified``).
    n_starts : int
        Number of starts tried.
    x : ndarray
        The search variables at the solution.
    message : str
        What the optimiser said for the best start, then the parameters of ``flags``
        by reason.
    fitted : FlutterDerivatives
        The model's derivatives on the data's grid.
    data : FlutterDerivatives
        The derivatives that were fitted.
    at_bounds : tuple of str
        Parameters that ended on a bound of the search (e.g. a decay rate ``b_i`` on
        ``b_bounds``): the optimum lies beyond what was allowed, or the parameter does
        not matter; its standard error is NaN.
    undetermined : tuple of str
        Parameters the data do not determine: the Jacobian at the solution (without
        the parameters on a bound) is numerically rank deficient (singular values
        below ``1e-8`` of the largest) and the parameter has a component above
        ``1e-3`` in that null space, so it can change without changing the fit; its
        standard error is NaN. Fitting more parameters than the data can determine
        is not an error as long as there are more data values than parameters (that
        is checked, :class:`ValueError`): it shows here and in ``flags``.
    rank : int
        Numerical rank of that Jacobian (at most the number of parameters not on a
        bound).
    n_screened : int
        Combinations of decay rates whose linear problem was solved to choose the
        starts (:func:`fit_indicial`'s screening grid; 0 for the generic fitter). Not
        counted in ``n_evaluations``.
    onset : FlutterResult or None
        With a section and air density (:func:`fit_indicial`'s ``section``, ``rho``):
        :func:`indicial.flutter_onset` of the fitted model, its own state-space onset.
    reference : FlutterResult or None
        :func:`indicial.eigen_flutter` (p-k) on the data for the same section: the
        onset the model should reproduce.
    onset_flags : tuple of str
        Why ``onset`` is not to be trusted as the structure's onset, one sentence
        each (see :func:`fit_indicial`, "The check"); empty when the model's
        instability is the one the data show. Not an error: the fit is returned.
    onset_std : float or None
        One standard deviation of the model's onset from the fit [m/s], linearised:
        ``sqrt(g^T C g)`` with ``C`` the covariance of the parameters (the sandwich
        form HC3 for the weighted residuals, over the directions the data determine)
        and ``g`` the
        gradient of the p-k onset with respect to them, ``dU/dX`` of the data
        (:func:`onset_sensitivity`) times the derivative of the model's ``X`` at the
        model's flutter reduced velocity. ``None`` without a reference onset. It
        is the scatter of the data seen through the fit, not the error of the
        model's form (one group where two are needed biases the onset far beyond
        it).
    sensitivity : OnsetSensitivity or None
        :func:`onset_sensitivity` of the data (the basis of the flutter weighting).
    """

    model: object
    parameters: dict
    standard_errors: dict
    residual: dict
    rms: dict
    cost: float
    n_evaluations: int
    converged: bool
    n_starts: int
    x: np.ndarray
    message: str
    fitted: FlutterDerivatives
    data: FlutterDerivatives
    at_bounds: tuple = ()
    undetermined: tuple = ()
    rank: int = 0
    n_screened: int = 0
    onset: object = None
    reference: object = None
    onset_flags: tuple = ()
    onset_std: float | None = None
    sensitivity: object = None

    def __repr__(self) -> str:
        from .._support.reprs import fit_result

        return fit_result(self)

    @property
    def max_residual(self) -> float:
        """The largest relative residual over the eight derivatives [-]."""
        return max(self.residual.values())

    @property
    def flags(self) -> dict:
        """Parameters not identified by the fit, each with the reason, in order.

        ``"on a bound"`` (``at_bounds``), ``"not determined by the data"``
        (``undetermined``) or ``"standard error above |value|"`` (the data cannot
        tell it from zero: a finite standard error larger than the value itself, of
        the reported parameter, e.g. ``b_i`` and not its logarithm). Empty when every
        parameter is determined.
        """
        bound, free, uncertain = _REASONS
        out = {}
        for name, value in self.parameters.items():
            se = self.standard_errors[name]
            if name in self.at_bounds:
                out[name] = bound
            elif name in self.undetermined:
                out[name] = free
            elif np.isfinite(se) and se > abs(value):
                out[name] = uncertain
        return out

    @property
    def onset_error(self) -> float | None:
        """``onset.U / reference.U - 1`` when both found an onset, else ``None`` [-]."""
        if self.onset is None or self.reference is None:
            return None
        if not (self.onset.found and self.reference.found):
            return None
        return float(self.onset.U / self.reference.U - 1.0)

    @property
    def physical(self) -> bool:
        """No ``onset_flags``: the model's instability is the one the data show (or
        no structure was given, and nothing was checked)."""
        return not self.onset_flags

    @property
    def identified(self) -> bool:
        """``converged`` and no ``flags``: every parameter determined, none on a bound."""
        return self.converged and not self.flags


def _check_derivatives(derivatives) -> FlutterDerivatives:
    if not isinstance(derivatives, FlutterDerivatives):
        raise ValueError(
            f"derivatives must be FlutterDerivatives (Scanlan & Tomko's convention; see "
            f"indicial.aero.conventions.to_scanlan), got {type(derivatives).__name__}"
        )
    return derivatives


def _weights(weights, n: int) -> np.ndarray:
    """``(8, n)`` non-negative weights from None, a mapping, ``(8,)`` or ``(8, n)``."""
    if weights is None:
        return np.ones((8, n))
    if isinstance(weights, Mapping):
        unknown = sorted(set(weights) - set(NAMES))
        if unknown:
            raise ValueError(f"weights has unknown derivatives {unknown}; valid: {', '.join(NAMES)}")
        w = np.array([_checks.non_negative(f"weights[{k!r}]", weights.get(k, 1.0)) for k in NAMES])
        w = np.repeat(w[:, None], n, axis=1)
    else:
        w = _checks.finite_array("weights", weights)
        if w.shape == (8,):
            w = np.repeat(w[:, None], n, axis=1)
        elif w.shape != (8, n):
            raise ValueError(
                f"weights must be a mapping name -> weight, or have shape (8,) or (8, {n}), "
                f"got shape {w.shape}"
            )
        if (w < 0).any():
            raise ValueError(f"weights must be >= 0, got {w[w < 0].flat[0]!r}")
    if not w.any():
        raise ValueError("weights must not all be zero")
    return w


def _scales(data: np.ndarray) -> np.ndarray:
    """Root mean square of each derivative, floored at 1e-9 of the largest (all zeros)."""
    rms = np.sqrt(np.mean(data**2, axis=1))
    floor = 1e-9 * rms.max() if rms.max() > 0 else 1.0
    return np.maximum(rms, floor)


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
    >>> from indicial.identify.core import fit_load_model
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
    from scipy.optimize import least_squares

    data_fd = _check_derivatives(derivatives)
    U_red = data_fd.U_red
    data = data_fd.as_array()
    n = U_red.size
    screen_nfev = _checks.integer("screen_nfev", screen_nfev, minimum=1)
    if max_nfev is not None:
        max_nfev = _checks.integer("max_nfev", max_nfev, minimum=1)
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

    def search(start, limit):
        return least_squares(
            residuals, start, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac",
            ftol=tol, xtol=tol, gtol=tol, max_nfev=limit,
        )

    # Every start gets at most max_nfev residual evaluations in all; with several
    # starts the first screen_nfev of them (or fewer) are the screening.
    if len(starts) == 1:
        screen = max_nfev
    else:
        screen = screen_nfev if max_nfev is None else min(screen_nfev, max_nfev)
    best = None
    for s, start in enumerate(starts):
        r0 = residuals(start)
        if not np.isfinite(r0).all():
            raise ValueError(f"the model's derivatives are not finite at start {s}: x = {start!r}")
        res = search(start, screen)
        if best is None or res.cost < best.cost:
            best = res
    if len(starts) > 1 and best.status == 0:  # stopped by the screening budget: go on
        left = None if max_nfev is None else max_nfev - best.nfev
        if left is None or left > 0:
            best = search(best.x, left)
    x = best.x
    model = build(x)
    fitted = model.derivatives(U_red)
    err = fitted.as_array() - data
    rms = np.sqrt(np.mean(err**2, axis=1))
    se, at_bound, undetermined, rank = _standard_errors(best, m, p)
    parameters = {k: float(v) for k, v in zip(names, x)}
    standard_errors = {k: float(v) for k, v in zip(names, se)}
    result = FitResult(
        model=model,
        parameters=parameters,
        standard_errors=standard_errors,
        residual={k: float(v) for k, v in zip(NAMES, rms / _scales(data))},
        rms={k: float(v) for k, v in zip(NAMES, rms)},
        cost=float(best.cost),
        n_evaluations=count[0],
        converged=bool(best.status > 0),
        n_starts=len(starts),
        x=x,
        message=best.message,
        fitted=fitted,
        data=data_fd,
        at_bounds=tuple(k for k, b in zip(names, at_bound) if b),
        undetermined=tuple(k for k, u in zip(names, undetermined) if u),
        rank=rank,
    )
    return result


def _with_flags(fit: FitResult) -> FitResult:
    """The fit with the flagged parameters, by reason, after the optimiser's message."""
    flags = fit.flags
    extra = ""
    if not fit.converged:
        extra += ("; NOT CONVERGED: the best start stopped on its evaluation budget "
                  "(max_nfev) before its tolerances - raise max_nfev, and check the fit")
    for reason in _REASONS:
        names = [k for k, r in flags.items() if r == reason]
        if names:
            extra += f"; {reason}: {', '.join(names)}"
    return replace(fit, message=fit.message + extra)


def _standard_errors(res, m: int, p: int):
    """Standard errors of ``res.x``, which parameters are on a bound or undetermined,
    and the numerical rank of the Jacobian of the others.

    The parameters on a bound are held fixed; for the others, with the SVD
    ``J = U S V^T``, the covariance is ``s^2 V S^-2 V^T`` over the singular values
    above ``1e-8 S_max``, and a parameter with a component above ``1e-3`` in the
    remaining (null) directions of ``V`` is undetermined.
    """
    J = np.asarray(res.jac, dtype=float)
    at_bound = np.asarray(res.active_mask) != 0
    free = np.flatnonzero(~at_bound)
    se = np.full(p, np.nan)
    undetermined = np.zeros(p, dtype=bool)
    nothing = (se, at_bound, undetermined, 0)
    if free.size == 0:
        return nothing
    try:
        _, S, Vt = np.linalg.svd(J[:, free], full_matrices=True)
    except np.linalg.LinAlgError:  # not finite: nothing is known
        undetermined[free] = True
        return nothing
    S = np.concatenate([S, np.zeros(free.size - S.size)])  # J may have fewer rows
    kept = S > 1e-8 * S[0] if S[0] > 0 else np.zeros(free.size, dtype=bool)
    rank = int(kept.sum())
    V, V0 = Vt[kept].T, Vt[~kept].T  # columns: determined and null directions
    undetermined[free] = np.sqrt((V0**2).sum(axis=1)) > 1e-3
    s2 = 2.0 * res.cost / (m - p)
    var = ((V / S[kept]) ** 2).sum(axis=1) * s2
    se[free] = np.where(undetermined[free], np.nan, np.sqrt(var))
    return se, at_bound, undetermined, rank


# ------------------------------------------------------------------ paper's model


def _for_structure(structure, section, data_fd, rho, w, k_min, flutter_weighting):
    """What a fit for a structure needs: p-k on the data, the onset's sensitivity, the
    flutter weights and the lowest decay rate (which reaches the flutter frequency also
    where it is outside the data). ``(reference, sensitivity, w, k_min, note)``."""
    if structure is None:
        return None, None, w, k_min, ""
    from ..analysis.flutter import eigen_flutter

    U_min, U_max = structure
    reference = eigen_flutter(section, data_fd, rho, U_min=U_min, U_max=U_max)
    sensitivity, note = None, ""
    if reference.found and reference.kind == "flutter":
        sensitivity = onset_sensitivity(section, data_fd, rho, reference)
        k_min = min(k_min, np.pi / sensitivity.U_red)
        if flutter_weighting:
            w = w * flutter_weights(section, data_fd, rho, reference)
    elif flutter_weighting:
        note = (f"; fitted without flutter weights: p-k on the data finds no flutter "
                f"onset ({reference.message})")
    return reference, sensitivity, w, k_min, note


def _check_b_bounds(b_bounds) -> tuple[float, float]:
    """``b_bounds`` as an increasing pair of positive decay rates, or a ValueError."""
    try:
        b_lo, b_hi = b_bounds
    except (TypeError, ValueError):
        raise ValueError(f"b_bounds must be a pair (low, high), got {b_bounds!r}") from None
    b_lo, b_hi = _checks.positive("b_bounds[0]", b_lo), _checks.positive("b_bounds[1]", b_hi)
    if b_lo >= b_hi:
        raise ValueError(f"b_bounds must be increasing, got {b_bounds!r}")
    lo, hi = DECAY_RATE_RANGE
    if b_lo < lo or b_hi > hi:
        raise ValueError(f"b_bounds must lie in [{lo:g}, {hi:g}], the decay rates an "
                         f"IndicialFunction may have, got {b_bounds!r}")
    return b_lo, b_hi


def _groups(groups) -> dict[str, int]:
    def one(name, value) -> int:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ValueError(f"{name} must be an integer >= 0 (exponential groups), got {value!r}")
        return int(value)

    if isinstance(groups, Mapping):
        unknown = sorted(set(groups) - set(FUNCTIONS))
        missing = [f for f in FUNCTIONS if f not in groups]
        if unknown or missing:
            raise ValueError(
                f"groups must map each of {', '.join(FUNCTIONS)} to a number of groups; "
                f"unknown {unknown}, missing {missing}"
            )
        return {f: one(f"groups[{f!r}]", groups[f]) for f in FUNCTIONS}
    return {f: one("groups", groups) for f in FUNCTIONS}


class _Layout:
    """Parameter vector of the paper's model and its vectorised derivatives.

    ``x = [CL_slope?, CM_slope?, then per function: a_1..a_g, log b_1..log b_g]``.
    """

    def __init__(self, groups: dict[str, int], CL_slope, CM_slope):
        self.groups = groups
        self.held = {"lift": CL_slope, "moment": CM_slope}
        self.names = []
        self.slot = {}
        for force, symbol in (("lift", "CL_slope"), ("moment", "CM_slope")):
            if self.held[force] is None:
                self.slot[force] = len(self.names)
                self.names.append(symbol)
        self.index = {}
        for f in FUNCTIONS:
            g = groups[f]
            start = len(self.names)
            self.names += [f"{f}.a{i + 1}" for i in range(g)]
            self.names += [f"{f}.b{i + 1}" for i in range(g)]
            self.index[f] = (start, start + g, start + 2 * g)

    @property
    def p(self) -> int:
        return len(self.names)

    def slope(self, x, force):
        held = self.held[force]
        return x[self.slot[force]] if held is None else held

    def ab(self, x, f):
        i0, i1, i2 = self.index[f]
        return x[i0:i1], np.exp(x[i1:i2])

    def build(self, x) -> IndicialModel:
        fns = {}
        for f in FUNCTIONS:
            a, b = self.ab(x, f)
            fns[f] = IndicialFunction(tuple(zip(a.tolist(), b.tolist())))
        return IndicialModel(
            float(self.slope(x, "lift")), float(self.slope(x, "moment")),
            fns["lift_heave"], fns["lift_torsion"], fns["moment_heave"], fns["moment_torsion"],
            name="fitted",
        )

    # rows of (H1..A4) fed by each function: (row of Re X, row of Im X, sign)
    ROWS = {
        "lift_heave": (3, 0, -1.0),  # H4, H1
        "lift_torsion": (2, 1, -1.0),  # H3, H2
        "moment_heave": (7, 4, 1.0),  # A4, A1
        "moment_torsion": (6, 5, 1.0),  # A3, A2
    }

    @staticmethod
    def _force(f) -> str:
        return "lift" if f.startswith("lift") else "moment"

    @staticmethod
    def _motion(f, K):
        return 1j * K if f.endswith("heave") else np.ones_like(K, dtype=complex)

    def predict(self, x, U_red):
        K = 2 * np.pi / np.asarray(U_red, dtype=float)
        k = K / 2
        out = np.empty((8, K.size))
        for f in FUNCTIONS:
            a, b = self.ab(x, f)
            T = (1j * k)[None, :] / (b[:, None] + 1j * k[None, :])
            X = self._motion(f, K) * self.slope(x, self._force(f)) * (1.0 - a @ T)
            re, im, sign = self.ROWS[f]
            out[re] = sign * X.real / K**2
            out[im] = sign * X.imag / K**2
        return out

    def jacobian(self, x, U_red):
        K = 2 * np.pi / np.asarray(U_red, dtype=float)
        ik = 0.5j * K  # i k, k = K / 2
        J = np.zeros((8, K.size, self.p))
        for f in FUNCTIONS:
            force = self._force(f)
            a, b = self.ab(x, f)
            S = self.slope(x, force)
            mot = self._motion(f, K) / K**2
            T = ik[None, :] / (b[:, None] + ik[None, :])  # (g, n)
            i0, i1, i2 = self.index[f]
            re, im, sign = self.ROWS[f]
            blocks = [
                (slice(i0, i1), -(sign * S) * mot * T),  # d/d a_i
                # d/d log b_i = b_i d/db_i, dT/db = -ik/(b+ik)^2
                (slice(i1, i2), (sign * S) * mot * (a * b)[:, None] * ik / (b[:, None] + ik) ** 2),
            ]
            if self.held[force] is None:
                j = self.slot[force]
                blocks.append((slice(j, j + 1), sign * (mot * (1.0 - a @ T))[None, :]))
            for cols, d in blocks:
                J[re, :, cols] += d.real.T
                J[im, :, cols] += d.imag.T
        return J


# ------------------------------------------------- separable (variable projection) fit


class _Separable:
    """One force's fit by variable projection (Golub & Pereyra 1973).

    For given decay rates ``b = exp(theta)`` the force's four derivatives are linear in
    ``c = [S (when fitted), S a_1, ..., S a_g]`` (one column per group of the force's
    two functions): ``r(theta) = (I - A A^+) y`` with the scaled, weighted columns
    ``A(theta)`` and data ``y``. Only ``theta`` is searched; its Jacobian is exact,

    .. math:: \\frac{\\partial r}{\\partial \\theta_j} = -c_j P^\\perp d_j
              - (A^+)^T e_j \\, (d_j^T r),

    with ``P^perp = I - A A^+`` and ``d_j = dA/dtheta_j``, the only column of ``A``
    that depends on ``theta_j``.

    References
    ----------
    G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and nonlinear
    least squares problems whose variables separate", SIAM J. Numer. Anal. 10 (1973)
    413-432, doi:10.1137/0710036.
    """

    def __init__(self, layout, force, data, factor, U_red):
        self.force = force
        self.fs = FUNCTIONS[:2] if force == "lift" else FUNCTIONS[2:]
        rows = slice(0, 4) if force == "lift" else slice(4, 8)
        offset = 0 if force == "lift" else 4
        K = 2 * np.pi / np.asarray(U_red, dtype=float)
        self.ik = 0.5j * K
        self.n = K.size
        self.fac = factor[rows]
        held = layout.held[force]
        rhs = data.copy()
        slope_col = np.zeros_like(data)
        motion = {}
        for f in self.fs:
            X = layout._motion(f, K) / K**2
            motion[f] = X
            re, im, sign = layout.ROWS[f]
            if held is None:
                slope_col[re] += sign * X.real
                slope_col[im] += sign * X.imag
            else:
                rhs[re] -= sign * held * X.real
                rhs[im] -= sign * held * X.imag
        self.fitted_slope = held is None
        self.fixed = (self.fac * slope_col[rows]).ravel()[:, None] if held is None \
            else np.zeros((4 * self.n, 0))
        self.y = (self.fac * rhs[rows]).ravel()
        self.owner = [f for f in self.fs for _ in range(layout.groups[f])]  # per theta
        self.q = self.fixed.shape[1] + len(self.owner)
        # per function: its motion factor and the rows (within the force) it feeds
        self.place = {}
        for f in self.fs:
            re, im, sign = layout.ROWS[f]
            self.place[f] = (motion[f], re - offset, im - offset, sign)
        self._cache = (None, None)

    def _columns(self, f, b, derivative=False):
        """Scaled columns (4n, len(b)) of function ``f`` for the decay rates ``b``."""
        m, re, im, sign = self.place[f]
        b = np.asarray(b, dtype=float)[:, None]
        ik = self.ik[None, :]
        values = m * b * ik / (b + ik) ** 2 if derivative else -m * ik / (b + ik)
        cols = np.zeros((b.shape[0], 4, self.n))
        cols[:, re] = sign * values.real
        cols[:, im] = sign * values.imag
        return (self.fac[None] * cols).reshape(b.shape[0], -1).T

    def columns(self, theta):
        """``A(theta)`` (4n, q) and ``dA/dtheta_j`` (its varying columns, (4n, g))."""
        b = np.exp(np.asarray(theta, dtype=float))
        V, D = [self.fixed], []
        for f in self.fs:
            sel = np.array([o == f for o in self.owner], dtype=bool)
            if sel.any():
                V.append(self._columns(f, b[sel]))
                D.append(self._columns(f, b[sel], derivative=True))
        return np.hstack(V), (np.hstack(D) if D else np.zeros((self.y.size, 0)))

    def solve(self, theta):
        """Linear coefficients ``c``, residual ``r``, the SVD of ``A`` and ``dA``."""
        key = np.asarray(theta, dtype=float).tobytes()
        if self._cache[0] == key:
            return self._cache[1]
        A, D = self.columns(theta)
        if self.q == 0:
            out = (np.zeros(0), self.y.copy(), None, D)
        else:
            U, S, Vt = np.linalg.svd(A, full_matrices=False)
            keep = S > 1e-12 * S[0] if S[0] > 0 else np.zeros(S.size, dtype=bool)
            U, S, Vt = U[:, keep], S[keep], Vt[keep]
            c = Vt.T @ ((U.T @ self.y) / S)
            out = (c, self.y - A @ c, (U, S, Vt), D)
        self._cache = (key, out)
        return out

    def residuals(self, theta):
        return self.solve(theta)[1]

    def jacobian(self, theta):
        c, r, svd, D = self.solve(theta)
        if D.shape[1] == 0:
            return np.zeros((r.size, 0))
        U, S, Vt = svd
        nf = self.fixed.shape[1]
        proj = D - U @ (U.T @ D)  # P_perp d_j
        pinvT = U @ (Vt[:, nf:] / S[:, None])  # (A^+)^T e_j of the varying columns
        return -proj * c[nf:] - pinvT * (D.T @ r)

    def screen(self, grid, keep):
        """The ``keep`` best combinations of decay rates from ``grid`` (log b),
        increasing within each function, by the cost of their linear problem (normal
        equations, all combinations at once), and the number of combinations."""
        from itertools import combinations, product

        b = np.exp(np.asarray(grid, dtype=float))
        C, index, start = [self.fixed], [], self.fixed.shape[1]
        for f in self.fs:
            C.append(self._columns(f, b))
            index.append(start + np.arange(b.size))
            start += b.size
        C = np.hstack(C)
        G, h = C.T @ C, C.T @ self.y
        parts = []
        for f, idx in zip(self.fs, index):
            g = self.owner.count(f)
            parts.append([list(c) for c in combinations(range(b.size), g)])
        combos = np.array([sum(p, []) for p in product(*parts)], dtype=int)
        n_c = combos.shape[0]
        offsets = np.concatenate([np.full(self.owner.count(f), index[i][0])
                                  for i, f in enumerate(self.fs)]).astype(int)
        cols = np.hstack([np.tile(np.arange(self.fixed.shape[1]), (n_c, 1)),
                          combos + offsets[None, :]])
        if cols.shape[1] == 0:
            return [np.zeros(0)], 1
        Gs = G[cols[:, :, None], cols[:, None, :]]
        hs = h[cols]
        ridge = 1e-12 * np.trace(Gs, axis1=1, axis2=2)[:, None, None] * np.eye(cols.shape[1])
        coef = np.linalg.solve(Gs + ridge, hs[:, :, None])[:, :, 0]
        cost = self.y @ self.y - np.einsum("ij,ij->i", hs, coef)
        order = np.argsort(cost)[:keep]
        return [np.asarray(grid, dtype=float)[combos[i]] for i in order], n_c


_GRID = 9  # decay rates per function in the screening grid
#: default lower bound of the decay rates: the lowest reduced frequency k of the data
#: over this factor (a slower group has not decayed by the end of the data, so its
#: amplitude trades off against the slope, which then extrapolates badly)
_B_BELOW = 3.0
_GAP = np.log(1.5)  # smallest ratio of two decay rates of one function
_GAP_WEIGHT = 10.0  # penalty per unit of log(b) below that ratio
_TOL_SEPARABLE = 1e-8  # ftol, xtol, gtol of the search over log b


def _fit_separable(data_fd, layout, factor, log_lo, log_hi, *, n_starts, seed, max_nfev,
                   tol, grid_range, accept=None):
    """Variable-projection fit of the paper's model (see :class:`_Separable`).

    Returns the :class:`FitResult` (parameters as the layout's ``x``) and the verdict
    ``accept(model)`` gave it (``None`` without ``accept``). With
    ``accept(model) -> (info, flags)``, the lowest-cost local minimum over the starts
    whose ``flags`` are empty is taken, else the lowest-cost one.
    """
    from scipy.optimize import least_squares

    U_red = data_fd.U_red
    data = data_fd.as_array()
    n = U_red.size
    problems = [_Separable(layout, force, data, factor, U_red) for force in ("lift", "moment")]
    sizes = [len(p.owner) for p in problems]
    rng = np.random.default_rng(seed)
    # the grid spans grid_range (log b) within the bounds; a seed other than 0 shifts
    # it by less than half a step
    g_lo, g_hi = max(grid_range[0], log_lo), min(grid_range[1], log_hi)
    step = (g_hi - g_lo) / (_GRID - 1)
    shift = 0.0 if seed == 0 else rng.uniform(-0.5, 0.5) * step
    grid = np.clip(np.linspace(g_lo, g_hi, _GRID) + shift, log_lo, log_hi)
    screened, tried = [], 0
    for p in problems:
        best, count = p.screen(grid, n_starts)
        screened.append(best)
        tried += count
    count = [0]

    def split(theta):
        return theta[:sizes[0]], theta[sizes[0]:]

    # neighbouring decay rates of one function: theta[j + 1] - theta[j] >= _GAP, a
    # one-sided quadratic penalty (a cancelling pair b_1 ~ b_2, a_1 ~ -a_2 is the
    # derivative of one exponential, not two groups)
    owners = problems[0].owner + problems[1].owner
    pairs = np.array([(j, j + 1) for j in range(len(owners) - 1)
                      if owners[j] == owners[j + 1]], dtype=int).reshape(-1, 2)

    def gap(theta):
        d = theta[pairs[:, 1]] - theta[pairs[:, 0]]
        return _GAP_WEIGHT * np.maximum(_GAP - d, 0.0), d

    def residuals(theta):
        count[0] += 1
        a, b = split(theta)
        return np.concatenate([problems[0].residuals(a), problems[1].residuals(b),
                               gap(theta)[0]])

    def jacobian(theta):
        count[0] += 1
        a, b = split(theta)
        Ja, Jb = problems[0].jacobian(a), problems[1].jacobian(b)
        na, nb = Ja.shape[0], Jb.shape[0]
        J = np.zeros((na + nb + len(pairs), theta.size))
        J[:na, :sizes[0]] = Ja
        J[na:na + nb, sizes[0]:] = Jb
        active = gap(theta)[1] < _GAP
        rows = na + nb + np.flatnonzero(active)
        J[rows, pairs[active, 1]] = -_GAP_WEIGHT
        J[rows, pairs[active, 0]] = _GAP_WEIGHT
        return J

    p_theta = sum(sizes)
    lo, hi = np.full(p_theta, log_lo), np.full(p_theta, log_hi)
    results = []
    n_run = max(len(screened[0]), len(screened[1]))
    for s in range(n_run):
        theta0 = np.concatenate([screened[0][min(s, len(screened[0]) - 1)],
                                 screened[1][min(s, len(screened[1]) - 1)]])
        theta0 = np.clip(theta0, lo, hi)
        r0 = residuals(theta0)
        if p_theta == 0:
            res = _Fixed(theta0, r0)
        else:
            res = least_squares(residuals, theta0, jac=jacobian, bounds=(lo, hi),
                                method="trf", x_scale="jac", ftol=tol, xtol=tol, gtol=tol,
                                max_nfev=max_nfev)
        results.append(res)
    results.sort(key=lambda res: res.cost)

    def parameters(theta):
        """The layout's parameter vector for the decay rates ``exp(theta)``."""
        x = np.zeros(layout.p)
        for p, th in zip(problems, split(theta)):
            c, _, _, _ = p.solve(th)
            nf = p.fixed.shape[1]
            S = c[0] if p.fitted_slope else layout.held[p.force]
            if p.fitted_slope:
                x[layout.slot[p.force]] = S
            j = 0
            for f in p.fs:
                i0, i1, i2 = layout.index[f]
                g = i1 - i0
                x[i0:i1] = c[nf + j:nf + j + g] / S if abs(S) > 1e-300 else 0.0
                x[i1:i2] = th[j:j + g]
                j += g
        return x

    # the lowest cost, or with ``accept`` the lowest-cost local minimum it accepts
    best, x, verdict = results[0], parameters(results[0].x), None
    if accept is not None:
        for res in results:
            xr = parameters(res.x)
            v = accept(layout.build(xr))
            if verdict is None:
                verdict = v
            if not v[1]:
                best, x, verdict = res, xr, v
                break
    model = layout.build(x)
    fitted = model.derivatives(U_red)
    err = fitted.as_array() - data
    rms = np.sqrt(np.mean(err**2, axis=1))
    # standard errors from the Jacobian of all parameters (the same minimum)
    J_full = (factor[:, :, None] * layout.jacobian(x, U_red)).reshape(8 * n, layout.p)
    active = np.zeros(layout.p, dtype=int)
    theta_active = np.asarray(getattr(best, "active_mask", np.zeros(p_theta)), dtype=int)
    k = 0
    for f in (f for p in problems for f in p.fs):
        i0, i1, i2 = layout.index[f]
        g = i1 - i0
        active[i1:i2] = theta_active[k:k + g]
        k += g
    m = int(np.count_nonzero(factor))
    pseudo = _Fixed(x, None, cost=best.cost, jac=J_full, active_mask=active)
    se, at_bound, undetermined, rank = _standard_errors(pseudo, m, layout.p)
    fit = FitResult(
        model=model,
        parameters={k: float(v) for k, v in zip(layout.names, x)},
        standard_errors={k: float(v) for k, v in zip(layout.names, se)},
        residual={k: float(v) for k, v in zip(NAMES, rms / _scales(data))},
        rms={k: float(v) for k, v in zip(NAMES, rms)},
        cost=float(best.cost),
        n_evaluations=count[0],
        converged=bool(best.status > 0),
        n_starts=n_run,
        x=x,
        message=best.message,
        fitted=fitted,
        data=data_fd,
        at_bounds=tuple(k for k, b in zip(layout.names, at_bound) if b),
        undetermined=tuple(k for k, u in zip(layout.names, undetermined) if u),
        rank=rank,
        n_screened=tried,
    )
    return fit, verdict


@dataclass
class _Fixed:
    """What :func:`_standard_errors` reads of a ``least_squares`` result."""

    x: np.ndarray
    fun: np.ndarray | None
    cost: float = None
    jac: np.ndarray = None
    active_mask: np.ndarray = None
    status: int = 1
    message: str = "no decay rates to search: the linear least-squares solution"

    def __post_init__(self):
        if self.cost is None:
            self.cost = 0.5 * float(self.fun @ self.fun)
        if self.active_mask is None:
            self.active_mask = np.zeros(self.x.size, dtype=int)


def _check_counts(layout: _Layout, n: int) -> None:
    for force, symbol, fs, derivs in (
        ("lift", "CL_slope", FUNCTIONS[:2], "H1-H4"),
        ("moment", "CM_slope", FUNCTIONS[2:], "A1-A4"),
    ):
        p = (layout.held[force] is None) + 2 * sum(layout.groups[f] for f in fs)
        if 4 * n <= p:
            raise ValueError(
                f"too few points for the number of parameters: {n} reduced velocities give "
                f"{4 * n} values of {derivs} for {p} parameters ({symbol} if fitted, and "
                f"a_i, b_i of {layout.groups[fs[0]]} + {layout.groups[fs[1]]} groups); "
                f"need more values than parameters"
            )
        for f in fs:
            g = layout.groups[f]
            if n <= g:
                raise ValueError(
                    f"too few points for the number of parameters: {g} groups of {f} "
                    f"(2 x {g} coefficients from two derivatives) need more than {g} "
                    f"reduced velocities, got {n}"
                )


def fit_indicial(
    derivatives: FlutterDerivatives,
    groups: int | Mapping[str, int] = 1,
    CL_slope: float | None = None,
    CM_slope: float | None = None,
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
    """Identify the paper's indicial model from flutter derivatives (Sec. 4.1.2).

    The model's derivatives are those of Eq. 12-13 (:meth:`IndicialModel.derivatives`);
    the residuals of all eight derivatives, each scaled by the root mean square of its
    data, are minimised together (module docstring).

    Parameters
    ----------
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention (convert with :mod:`indicial.aero.conventions`).
    groups : int or mapping, optional
        Exponential groups per indicial function: one number for all, or a mapping
        with keys ``lift_heave``, ``lift_torsion``, ``moment_heave``, ``moment_torsion``.
    CL_slope, CM_slope : float, optional
        ``dC_L/dalpha``, ``dC_M/dalpha`` [1/rad]: held at the given value, fitted when
        ``None`` (the paper's two variants). A held value must not be 0 while its
        force has groups to fit (they would not enter the derivatives).
    weights : mapping or array_like, optional
        Extra weights per derivative or per derivative and point (see
        :func:`fit_load_model`).
    seed : int, optional
        0 (default): the screening grid below as stated; another seed shifts it by a
        random fraction (less than half) of its step (``numpy.random.default_rng``).
        The fit is deterministic for a given seed.
    n_starts : int, optional
        Number of starts of the search. The fit is separable (variable projection,
        :class:`_Separable`): for given decay rates the slopes and ``a_i`` follow from
        a linear least-squares problem, so only ``log b_i`` are searched, with the
        exact Jacobian of the projected residual. The starts are the ``n_starts``
        best combinations, by their linear problem's cost, of a grid of 9 decay
        rates per function spaced evenly in logarithm over ``[k_min / 3, 3 k_max]``
        (``k = pi / U_red``, within ``b_bounds``), increasing within each function;
        lift and moment are screened separately and searched together. Two decay
        rates of one function are kept a factor 1.5 apart (a one-sided penalty in
        the residuals, zero otherwise): a pair closer than that with opposite
        amplitudes is one group's derivative, not two groups.
    b_bounds : (float, float), optional
        Bounds on every ``b_i``; default ``(k_min / 3, 100 k_max)``. A group much
        slower than the lowest reduced frequency of the data has not decayed where
        the data end: its amplitude trades off against the slope, and the model's
        quasi-steady limit and its stability outside the data are then not
        determined by the data (measured on the Langenuen data with ``k_min / 100``:
        moment slopes of 3-115 against quasi-steady 0.8-1.1). A fast group (``b``
        far above ``k_max``) acts as a rate (added-mass) term and is allowed.
    max_nfev : int, optional
        Limit on the residual evaluations of the search from each start (Jacobians
        come on top, at most one per residual). The screening's linear solves are
        not counted (``FitResult.n_screened``). Default: scipy's, ``100 x`` the
        number of decay rates.
    section : Section, optional
        The structure whose flutter onset the fit is to serve; give it with ``rho``
        or not at all. Without it the derivatives are fitted alone, as before.
    rho : float, optional
        Air density [kg/m^3], with ``section``.
    U_range : (float, float), optional
        ``(U_min, U_max)`` [m/s] of the p-k analysis on the data
        (:func:`indicial.eigen_flutter`; default its own range, where both branches'
        reduced velocities lie inside the data); ``U_max`` also ends the search of
        the model's onset (default :func:`indicial.flutter_onset`'s).
    flutter_weighting : bool, optional
        With ``section`` and ``rho``: multiply ``weights`` by
        :func:`flutter_weights` (default true), so that the fit spends itself on the
        derivatives, and the reduced velocities, that decide the onset. False keeps
        the given weights and still runs the check.

    Returns
    -------
    FitResult
        ``model`` is an :class:`IndicialModel` with ``a0 = 1``; ``parameters`` and
        ``standard_errors`` hold ``CL_slope``, ``CM_slope`` (when fitted) and
        ``<function>.a<i>``, ``<function>.b<i>``. Check ``identified`` (or ``flags``)
        before trusting the coefficients: more groups than the data support show up
        as parameters not determined, on a bound or with standard errors above their
        values, not as an error.

    Raises
    ------
    ValueError
        On fewer values than parameters, an invalid number of groups, a held slope
        of 0 with groups to fit, ``n_starts``
        or ``max_nfev`` not an integer >= 1, a non-finite slope or weight, invalid
        bounds, ``section`` without ``rho`` (or the reverse), or an invalid
        ``U_range``.

    Notes
    -----
    The check (with ``section`` and ``rho``). p-k on the data
    (``FitResult.reference``) is the onset the model must reproduce; the model's own
    state-space onset (``FitResult.onset``, :func:`indicial.flutter_onset`, which
    also sees what the model does outside the data) must be of the same kind
    (flutter or divergence), on the same branch and within 10 % of its frequency;
    when p-k on the data finds no onset, a model instability below the largest wind
    speed searched is one the data do not show, unless p-k finds that branch
    unstable somewhere in its sweep (e.g. already at the lowest wind speed). Each disagreement is a
    sentence in ``FitResult.onset_flags`` (and the message), and the onset is then
    not the structure's (``FitResult.physical`` is false). Of the local minima of
    the ``n_starts`` searches the one of lowest cost that passes the check is
    returned (the lowest-cost one if none does). Measured on the 32 Langenuen series
    (``benchmarks/bench_identify.py``, heavy section of issue 11), two groups: onset
    within 5 % of p-k on the data in 27 of the 28 series with a p-k onset, median
    0.83 %; the 28th is flagged (there p-k on the data reports the heave branch at
    87.18 m/s although the torsion branch crosses first, at about 87.08 m/s, in the
    same grid step; with the p-k analysis of commit e58c18d, which reported the
    torsion branch, all 28 are within 4.3 %, median 0.78 %). The derivatives alone:
    18 of 28 within 5 %, median 4.5 %.

    Examples
    --------
    Recover the paper's streamlined model (Tables 2-3) from its own derivatives:

    >>> import numpy as np
    >>> from indicial import presets
    >>> from indicial.identify.core import fit_indicial
    >>> data = presets.STREAMLINED_MODEL.derivatives(np.linspace(1.0, 20.0, 16))
    >>> fit = fit_indicial(data, groups=1)
    >>> round(fit.parameters["CL_slope"], 3), fit.max_residual < 1e-6, fit.identified
    (6.48, True, True)

    Two groups per function are more than these data determine:

    >>> two = fit_indicial(data, groups=2, n_starts=2)
    >>> two.identified, len(two.undetermined) > 0
    (False, True)

    For a structure: the B/D = 5 deck's derivatives (Tables 8-9) fitted for its
    section. One group cannot reproduce the onset even with flutter weights, two
    groups do, and both pass the check (p-k on the data, 7.18 m/s, is the reference):

    >>> bluff = presets.BLUFF_MODEL_2.derivatives(np.linspace(1.0, 20.0, 16))
    >>> for groups in (1, 2):
    ...     fit = fit_indicial(bluff, groups, section=presets.BLUFF_SECTION, rho=1.25)
    ...     print(groups, round(fit.onset.U, 2), round(fit.reference.U, 2), fit.physical)
    1 4.8 7.18 True
    2 7.18 7.18 True
    """
    data_fd = _check_derivatives(derivatives)
    g = _groups(groups)
    held_L = None if CL_slope is None else _checks.finite("CL_slope", CL_slope)
    held_M = None if CM_slope is None else _checks.finite("CM_slope", CM_slope)
    n_starts = _checks.integer("n_starts", n_starts, minimum=1)
    if max_nfev is not None:
        max_nfev = _checks.integer("max_nfev", max_nfev, minimum=1)
    if not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    for symbol, given, fs in (("CL_slope", CL_slope, FUNCTIONS[:2]),
                              ("CM_slope", CM_slope, FUNCTIONS[2:])):
        if given is not None and float(given) == 0.0 and any(g[f] for f in fs):
            raise ValueError(
                f"{symbol} = {_checks.show(given)} "
                f"cannot be held: the force is the slope times (1 - sum a_i ...), so with a "
                f"zero slope its indicial coefficients ({', '.join(fs)}) do not enter the "
                f"derivatives and cannot be fitted; hold a non-zero slope, fit it "
                f"({symbol}=None), or give those functions 0 groups"
            )
    layout = _Layout(g, held_L, held_M)
    U_red = data_fd.U_red
    n = U_red.size
    _check_counts(layout, n)
    k = np.pi / U_red
    k_min, k_max = float(k.min()), float(k.max())
    if b_bounds is not None:
        b_lo, b_hi = _check_b_bounds(b_bounds)
    data = data_fd.as_array()
    w = _weights(weights, n)
    structure = _check_structure(section, rho, U_range)
    accept = None
    reference, sensitivity, w, k_min, note = _for_structure(
        structure, section, data_fd, rho, w, k_min, flutter_weighting)
    if structure is not None:
        U_min, U_max = structure

        def accept(model):
            return _check_onset(section, rho, model, reference, U_max, data_fd)

    if b_bounds is None:
        b_lo, b_hi = k_min / _B_BELOW, 100.0 * k_max
    factor = w / _scales(data)[:, None]
    fit, verdict = _fit_separable(
        data_fd, layout, factor, np.log(b_lo), np.log(b_hi), n_starts=n_starts, seed=seed,
        max_nfev=max_nfev, tol=_TOL_SEPARABLE,
        grid_range=(np.log(k_min / 3.0), np.log(3.0 * k_max)), accept=accept,
    )
    if structure is not None:
        onset, flags = verdict
        std = None
        if sensitivity is not None and onset.found and onset.kind == "flutter":
            std = _onset_std(layout, fit, sensitivity, onset.U_red, w)
        fit = replace(fit, onset=onset, reference=reference, onset_flags=flags,
                      onset_std=std, sensitivity=sensitivity,
                      message=fit.message + note + "".join(f"; {f}" for f in flags))
    # report decay rates, not their logarithms (delta method for the errors)
    params, errors = {}, {}
    for name, value in fit.parameters.items():
        se = fit.standard_errors[name]
        if ".b" in name:
            params[name] = float(np.exp(value))
            errors[name] = float(np.exp(value) * se)
        else:
            params[name], errors[name] = value, se
    return _with_flags(replace(fit, parameters=params, standard_errors=errors))



#: largest relative difference of the model's flutter frequency from p-k on the data
_FREQUENCY_TOLERANCE = 0.1


def _check_structure(section, rho, U_range):
    """``(U_min, U_max)`` of the checks, or ``None`` without a structure."""
    from ..structure.section import Section

    if section is None and rho is None:
        if U_range is not None:
            raise ValueError("U_range needs section and rho (it is the range of their "
                             f"flutter analysis), got U_range = {U_range!r} alone")
        return None
    if section is None or rho is None:
        raise ValueError(
            f"section and rho must be given together (the fit then serves that "
            f"structure's onset) or not at all, got section = {section!r}, rho = {rho!r}"
        )
    if not isinstance(section, Section):
        raise ValueError(f"section must be a Section, got {type(section).__name__}")
    _checks.positive("rho", rho)
    if U_range is None:
        return None, None
    try:
        lo, hi = U_range
    except (TypeError, ValueError):
        raise ValueError(f"U_range must be a pair (U_min, U_max) [m/s], got {U_range!r}") from None
    lo, hi = _checks.positive("U_range[0]", lo), _checks.positive("U_range[1]", hi)
    if lo >= hi:
        raise ValueError(f"U_range must be increasing, got {U_range!r}")
    return lo, hi


def _quasi_steady_divergence(section, rho, data) -> float | None:
    """Torsional divergence speed ``sqrt(2 k_alpha / (rho B^2 CM'))`` [m/s] of the data's
    quasi-steady moment slope (``CM_from_A3`` of :func:`quasi_steady_slopes`: the
    static moment is ``q B^2 CM' alpha``, the heave velocity does not enter), or
    ``None`` when that slope is not positive (no divergence)."""
    from ..aero.conventions import quasi_steady_slopes

    CM = quasi_steady_slopes(data).CM_from_A3
    if not np.isfinite(CM) or CM <= 0:
        return None
    return float(np.sqrt(2.0 * section.stiffness_matrix[1, 1] / (rho * section.B**2 * CM)))


def _check_onset(section, rho, model, reference, U_max, data=None):
    """The model's state-space onset and why it disagrees with p-k on the data.

    p-k on tabulated derivatives cannot see a static divergence (it needs ``U_red ->
    inf``): a model divergence within 10 % of the data's quasi-steady divergence speed
    (:func:`_quasi_steady_divergence`, when ``data`` are given) is the data's, not
    flagged, whatever p-k found above it.
    """
    from ..analysis.flutter import flutter_onset

    onset = flutter_onset(section, model, rho, U_max=U_max)
    ref, flags = reference, []
    lo, hi = ref.U_range
    what = _describe(onset) if onset.found else ""
    if onset.found and onset.kind == "divergence" and data is not None:
        U_qs = _quasi_steady_divergence(section, rho, data)
        if U_qs is not None and abs(onset.U / U_qs - 1.0) <= _FREQUENCY_TOLERANCE:
            if not (ref.found and ref.U < onset.U):
                return onset, ()
    if ref.found:
        said = f"p-k on the data: {_describe(ref)}"
        if not onset.found:
            flags.append(f"the model finds no instability up to {onset.U_range[1]:.4g} m/s; "
                         f"{said}")
        elif onset.kind != ref.kind:
            flags.append(f"the model's onset is {what}; {said}")
        elif onset.kind == "flutter":
            if onset.branch != ref.branch:
                flags.append(f"wrong branch: the model's onset is {what}; {said}")
            if abs(onset.f / ref.f - 1.0) > _FREQUENCY_TOLERANCE:
                flags.append(f"wrong frequency (more than {_FREQUENCY_TOLERANCE:.0%} off): "
                             f"the model's onset is {what}; {said}")
    elif onset.found and onset.U <= hi and onset.branch not in _unstable_branches(ref):
        where = (f"below {lo:.4g} m/s, the lowest wind speed p-k on the data searched"
                 if onset.U < lo else f"where p-k on the data finds none in [{lo:.4g}, "
                 f"{hi:.4g}] m/s")
        flags.append(f"an instability the data do not show: {what}, {where}")
    return onset, tuple(flags)


def _describe(onset) -> str:
    """``"flutter of the torsion branch at 86.1 m/s, 0.258 Hz"`` or ``"static
    divergence at 7.42 m/s"`` (a zero-frequency instability belongs to no flutter
    branch, whatever branch the tracking names)."""
    if onset.kind == "divergence":
        return f"static divergence at {onset.U:.4g} m/s"
    return f"{onset.kind} of the {onset.branch} branch at {onset.U:.4g} m/s, {onset.f:.4g} Hz"


def _unstable_branches(reference) -> set:
    """Branches with negative damping somewhere in the searched range of a p-k
    analysis that found no onset (e.g. one already unstable at the lowest wind speed
    searched)."""
    sweep = getattr(reference, "sweep", None)
    if sweep is None:
        return set()
    lo, hi = reference.U_range
    inside = (np.asarray(sweep.U) >= lo) & (np.asarray(sweep.U) <= hi)
    damping = np.asarray(sweep.damping, dtype=float)[:, inside]
    return {name for name, d in zip(sweep.branches, damping)
            if np.isfinite(d).any() and np.nanmin(d) < 0}


def _onset_std(layout, fit, sensitivity, U_red, w):
    """Linearised standard deviation of the onset (see ``FitResult.onset_std``) of a
    fit of the paper's model: :func:`_sandwich_std` with the layout's Jacobian."""
    data = fit.data.as_array()
    scale = _scales(data)[:, None]
    U = fit.data.U_red
    free = np.array([name not in fit.at_bounds for name in layout.names])
    J = (layout.jacobian(fit.x, U) / scale[:, :, None]).reshape(8 * U.size, layout.p)
    dX = layout.jacobian(fit.x, np.array([float(U_red)]))[:, 0, :]  # (8, p)
    g = np.array([sensitivity.absolute[k] for k in NAMES]) @ dX
    r = ((fit.fitted.as_array() - data) / scale).ravel()
    return _sandwich_std(J[:, free], r, w.ravel(), g[free])


def _sandwich_std(J, r, wv, g):
    """``sqrt(g^T C g)`` with the weighted fit's parameter covariance ``C``.

    With weights ``w`` the parameters' covariance is the sandwich
    ``A^+ (J^T W^2 R^2 W^2 J) A^+``, ``A = J^T W^2 J``, of the scaled (unweighted)
    Jacobian ``J`` and the scaled residuals over one minus their leverage,
    ``R = diag(r_i / (1 - h_ii))`` (the heteroscedasticity-consistent form HC3 of
    MacKinnon & White 1985, doi:10.1016/0304-4076(85)90158-7): each point's scatter
    is its own residual, so a derivative the weights leave unfitted, whose misfit is
    not noise, enters only with its small weight. Parameters on a bound are left out
    by the caller, directions the data do not determine (singular values of ``W J``
    below ``1e-8`` of the largest) here. ``None`` without more data than parameters.
    """
    used = wv > 0
    if int(used.sum()) - J.shape[1] <= 0:
        return None
    WJ = wv[:, None] * J
    _, S, Vt = np.linalg.svd(WJ, full_matrices=False)
    kept = S > 1e-8 * S[0] if S.size and S[0] > 0 else np.zeros(S.size, dtype=bool)
    A_pinv = (Vt[kept].T / S[kept] ** 2) @ Vt[kept]  # (J^T W^2 J)^+
    # HC3: each point's own residual, over one minus its leverage
    leverage = np.einsum("ij,jk,ik->i", WJ, A_pinv, WJ)
    r3 = r / np.maximum(1.0 - leverage, 1e-3)
    W2J = (wv**2 * r3)[:, None] * J
    cov = A_pinv @ (W2J.T @ W2J) @ A_pinv
    return float(np.sqrt(max(g @ cov @ g, 0.0)))


# ------------------------------------------------ the general load model, separably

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


class _GeneralSeparable(_Separable):
    """One force of a general :class:`~indicial.LoadModel` by variable projection.

    Every coefficient of the model enters the derivatives through a complex gain ``T``
    on one (force, input) pair: 1 for a term's slope and a memoryless coefficient,
    ``i k`` for a rate coefficient, ``-i k / (b + i k)`` for ``slope * a_i`` of a group
    (``Phi = 1 - sum a_i exp(-b_i s)``). The derivatives are real-linear in ``(Re T,
    Im T)``: ``X = alpha Re T + beta Im T`` per derivative and point, with ``alpha``
    the derivatives of a unit memoryless coefficient and ``beta k`` those of a unit
    rate coefficient, both computed by :meth:`LoadModel.derivative_values` (exact:
    the model is linear in its coefficients). The search and its Jacobian are those of
    :class:`_Separable`.
    """

    def __init__(self, force, spec, data, factor, U_red):
        from ..aero.loads import LoadModel

        self.force = force
        rows = slice(0, 4) if force == "lift" else slice(4, 8)
        U_red = np.asarray(U_red, dtype=float)
        self.ik = 1j * np.pi / U_red
        self.n = U_red.size
        self.fac = factor[rows]
        self.extra = 0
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
        T = b * ik / (b + ik) ** 2 if derivative else -ik / (b + ik)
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
    >>> from indicial.identify.core import fit_general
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
    from ..aero.loads import LoadModel, LoadTerm

    data_fd = _check_derivatives(derivatives)
    spec = _GeneralSpec(terms, direct, rate)
    n_starts = _checks.integer("n_starts", n_starts, minimum=1)
    if max_nfev is not None:
        max_nfev = _checks.integer("max_nfev", max_nfev, minimum=1)
    if not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    U_red = data_fd.U_red
    n = U_red.size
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
    k = np.pi / U_red
    k_min, k_max = float(k.min()), float(k.max())
    if b_bounds is not None:
        b_lo, b_hi = _check_b_bounds(b_bounds)
    data = data_fd.as_array()
    w = _weights(weights, n)
    structure = _check_structure(section, rho, U_range)
    U_max = None if structure is None else structure[1]
    reference, sensitivity, w, k_min, _ = _for_structure(
        structure, section, data_fd, rho, w, k_min, flutter_weighting)
    if b_bounds is None:
        b_lo, b_hi = k_min / _B_BELOW, 100.0 * k_max
    factor = w / _scales(data)[:, None]
    problems = [_GeneralSeparable(f, spec, data, factor, U_red) for f in _FORCES_2D]
    log_lo, log_hi = np.log(b_lo), np.log(b_hi)
    g_lo, g_hi = max(np.log(k_min / 3.0), log_lo), min(np.log(3.0 * k_max), log_hi)
    step = (g_hi - g_lo) / (_GRID - 1)
    shift = 0.0 if seed == 0 else np.random.default_rng(seed).uniform(-0.5, 0.5) * step
    grid = np.clip(np.linspace(g_lo, g_hi, _GRID) + shift, log_lo, log_hi)

    def build(problem_thetas):
        term_list, D, E = [], np.zeros((2, 3)), np.zeros((2, 3))
        params = {}
        for p, th in problem_thetas:
            c = p.solve(th)[0]
            lin_names, grp_names = spec.names(p.force)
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

    accept = None
    if structure is not None:
        def accept(model):
            return _check_onset(section, rho, model, reference, U_max, data_fd)

    # screen each force, search both together (as _fit_separable)
    screened, tried = [], 0
    for p in problems:
        best, count = p.screen(grid, n_starts)
        screened.append(best)
        tried += count
    sizes = [len(p.owner) for p in problems]
    owners = [(p.force,) + o for p in problems for o in p.owner]
    pairs = np.array([(j, j + 1) for j in range(len(owners) - 1)
                      if owners[j] == owners[j + 1]], dtype=int).reshape(-1, 2)
    count = [0]

    def split(theta):
        return theta[:sizes[0]], theta[sizes[0]:]

    def residuals(theta):
        count[0] += 1
        a, b = split(theta)
        d = theta[pairs[:, 1]] - theta[pairs[:, 0]]
        return np.concatenate([problems[0].residuals(a), problems[1].residuals(b),
                               _GAP_WEIGHT * np.maximum(_GAP - d, 0.0)])

    def jacobian(theta):
        count[0] += 1
        a, b = split(theta)
        Ja, Jb = problems[0].jacobian(a), problems[1].jacobian(b)
        na, nb = Ja.shape[0], Jb.shape[0]
        J = np.zeros((na + nb + len(pairs), theta.size))
        J[:na, :sizes[0]] = Ja
        J[na:na + nb, sizes[0]:] = Jb
        d = theta[pairs[:, 1]] - theta[pairs[:, 0]]
        active = d < _GAP
        rows = na + nb + np.flatnonzero(active)
        J[rows, pairs[active, 1]] = -_GAP_WEIGHT
        J[rows, pairs[active, 0]] = _GAP_WEIGHT
        return J

    from scipy.optimize import least_squares

    p_theta = sum(sizes)
    lo, hi = np.full(p_theta, log_lo), np.full(p_theta, log_hi)
    results = []
    for s in range(max(len(screened[0]), len(screened[1]))):
        theta0 = np.clip(np.concatenate([screened[0][min(s, len(screened[0]) - 1)],
                                         screened[1][min(s, len(screened[1]) - 1)]]), lo, hi)
        r0 = residuals(theta0)
        if p_theta == 0:
            results.append(_Fixed(theta0, r0))
        else:
            results.append(least_squares(residuals, theta0, jac=jacobian, bounds=(lo, hi),
                                         method="trf", x_scale="jac", ftol=_TOL_SEPARABLE,
                                         xtol=_TOL_SEPARABLE, gtol=_TOL_SEPARABLE,
                                         max_nfev=max_nfev))
    results.sort(key=lambda res: res.cost)
    best = results[0]
    model, params = build(zip(problems, split(best.x)))
    verdict = None
    if accept is not None:
        for res in results:
            m_r, p_r = build(zip(problems, split(res.x)))
            v = accept(m_r)
            if verdict is None:
                verdict = v
            if not v[1]:
                best, model, params, verdict = res, m_r, p_r, v
                break
    fitted = model.derivatives(U_red)
    err = fitted.as_array() - data
    rms = np.sqrt(np.mean(err**2, axis=1))
    # standard errors in the (linear coefficients, log b) variables of the projection:
    # the full Jacobian is [A, c_j dA/dtheta_j] per force
    blocks, names_all, x_all, active = [], [], [], []
    theta_active = np.asarray(getattr(best, "active_mask", np.zeros(p_theta)), dtype=int)
    for i_p, (p, th) in enumerate(zip(problems, split(best.x))):
        c, _, _, D = p.solve(th)
        A, _ = p.columns(th)
        nf = p.fixed.shape[1]
        blocks.append(np.hstack([A, D * c[nf:]]))
        lin_names, grp_names = spec.names(p.force)
        amp_names = [nm.replace(".b", ".S_a") for nm in grp_names]
        names_all += lin_names + amp_names + grp_names
        x_all += list(c) + list(th)
        off = 0 if i_p == 0 else sizes[0]
        active += [0] * len(c) + list(theta_active[off:off + len(th)])
    J_full = np.zeros((sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)))
    r0 = c0 = 0
    for blk in blocks:
        J_full[r0:r0 + blk.shape[0], c0:c0 + blk.shape[1]] = blk
        r0, c0 = r0 + blk.shape[0], c0 + blk.shape[1]
    pseudo = _Fixed(np.array(x_all), None, cost=best.cost, jac=J_full,
                    active_mask=np.array(active, dtype=int))
    m = int(np.count_nonzero(factor))
    se_x, at_bound, undetermined, rank = _standard_errors(pseudo, m, len(x_all))
    se = dict(zip(names_all, se_x))
    # reported: slopes, direct, rate as they are; a_i = (S a_i) / S and b_i by the
    # delta method from the projection's variables (the slope's error neglected for a_i)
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
    flagged_bound = [nm for nm, b in zip(names_all, at_bound) if b]
    flagged_free = [nm for nm, u in zip(names_all, undetermined) if u]
    fit = FitResult(
        model=model, parameters=params, standard_errors=errors,
        residual={k: float(v) for k, v in zip(NAMES, rms / _scales(data))},
        rms={k: float(v) for k, v in zip(NAMES, rms)}, cost=float(best.cost),
        n_evaluations=count[0], converged=bool(best.status > 0),
        n_starts=len(results), x=np.asarray(best.x), message=best.message, fitted=fitted,
        data=data_fd,
        at_bounds=tuple(nm for nm in flagged_bound if nm in params),
        undetermined=tuple(nm.replace(".S_a", ".a") for nm in flagged_free
                           if nm.replace(".S_a", ".a") in params),
        rank=rank, n_screened=tried,
    )
    if structure is not None:
        onset, flags = verdict
        std = None
        if sensitivity is not None and onset.found and onset.kind == "flutter":
            # the projection's variables: [c, log b] per force, at the data (scaled,
            # unweighted) and at the model's flutter reduced velocity
            scale = _scales(data)
            ones = np.ones((8, n)) / scale[:, None]
            at = [_GeneralSeparable(f, spec, data, ones, U_red) for f in _FORCES_2D]
            at_c = [_GeneralSeparable(f, spec, np.zeros((8, 1)), np.ones((8, 1)),
                                      np.array([float(onset.U_red)])) for f in _FORCES_2D]
            J = np.zeros((8 * n, len(x_all)))
            dX = np.zeros((8, len(x_all)))
            col = 0
            for i_p, (p, pc, th) in enumerate(zip(at, at_c, split(best.x))):
                c = problems[i_p].solve(th)[0]
                nf = p.fixed.shape[1]
                A, D = p.columns(th)
                Ac, Dc = pc.columns(th)
                width = A.shape[1] + D.shape[1]
                J[4 * n * i_p:4 * n * (i_p + 1), col:col + width] = np.hstack([A, D * c[nf:]])
                dX[4 * i_p:4 * (i_p + 1), col:col + width] = np.hstack([Ac, Dc * c[nf:]])
                col += width
            free = np.array(active) == 0
            g = np.array([sensitivity.absolute[k] for k in NAMES]) @ dX
            r = (err / scale[:, None]).ravel()
            std = _sandwich_std(J[:, free], r, w.ravel(), g[free])
        fit = replace(fit, onset=onset, reference=reference, onset_flags=flags,
                      onset_std=std, sensitivity=sensitivity,
                      message=fit.message + "".join(f"; {f}" for f in flags))
    return _with_flags(fit)


# ------------------------------------------------------- flutter sensitivity, weights


@dataclass(frozen=True, eq=False)
class OnsetSensitivity:
    """How the p-k flutter onset moves with each flutter derivative.

    Attributes
    ----------
    U, f, U_red : float
        The onset of :func:`indicial.eigen_flutter` on the data [m/s], [Hz], and its
        reduced velocity ``U / (f B)`` [-].
    absolute : dict of str to float
        ``dU_crit / dX_j`` [m/s per unit of X_j] for a change of ``X_j`` by the same
        amount at every reduced velocity (which, for any of the interpolations, is a
        change by that amount at the flutter reduced velocity).
    relative : dict of str to float
        ``(X_j / U_crit) dU_crit / dX_j`` with ``X_j`` at the flutter reduced velocity:
        the relative change of the onset per relative change of the derivative [-].
    """

    U: float
    f: float
    U_red: float
    absolute: dict
    relative: dict


def _pk_matrix(section, rho, U, omega, X):
    """The p-k state matrix (as :func:`indicial.eigen_flutter`) for the values ``X``."""
    B = section.B
    Kr = omega * B / U
    H1, H2, H3, H4, A1, A2, A3, A4 = X
    hr = 0.5 * rho
    Cae = hr * U * B * Kr * np.array([[H1, B * H2], [B * A1, B * B * A2]])
    Kae = hr * U * U * Kr * Kr * np.array([[H4, B * H3], [B * A4, B * B * A3]])
    Minv = np.linalg.inv(section.mass_matrix)
    top = np.hstack([np.zeros((2, 2)), np.eye(2)])
    bottom = np.hstack([-Minv @ (section.stiffness_matrix - Kae),
                        -Minv @ (section.damping_matrix - Cae)])
    return np.vstack([top, bottom])


def onset_sensitivity(section, derivatives: FlutterDerivatives, rho: float,
                      reference=None) -> OnsetSensitivity:
    """Sensitivity of the p-k flutter onset to each of the eight flutter derivatives.

    At the onset ``U_c`` the p-k eigenvalue ``lambda = i omega_c`` of the flutter
    branch solves ``lambda = Lambda(U, omega, X)``, an eigenvalue of the p-k state
    matrix with the derivatives ``X`` at ``U_red = 2 pi U / (omega B)``, with
    ``omega = Im lambda`` and ``Re lambda = 0``. First-order perturbation of that
    eigenvalue (``d Lambda = u^H dA v / u^H v`` with the left and right eigenvectors
    ``u``, ``v``; ``A`` is linear in ``X``) and of the two conditions give, with
    ``Lambda_U = a``, ``Lambda_omega = p + i q`` (finite differences, they include the
    interpolation of ``X``) and ``Lambda_X = e``:

    .. math:: \\frac{dU_c}{dX_j} = -\\frac{\\mathrm{Re}\\, e_j
              + p\\, \\mathrm{Im}\\, e_j / (1 - q)}
              {\\mathrm{Re}\\, a + p\\, \\mathrm{Im}\\, a / (1 - q)}.

    Parameters
    ----------
    section : Section
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.
    rho : float
        Air density [kg/m^3].
    reference : FlutterResult, optional
        :func:`indicial.eigen_flutter` of these derivatives (computed when not given).

    Returns
    -------
    OnsetSensitivity

    Raises
    ------
    ValueError
        If ``section`` is not a Section, ``derivatives`` not FlutterDerivatives,
        ``rho`` not > 0, or there is no p-k flutter onset (``reference.found`` false
        or a divergence) to differentiate.

    Examples
    --------
    The paper's B/D = 12.5 deck (Tables 2-3 derivatives): a 10 % larger ``A1*``
    lowers the onset by about 2.5 %, a 10 % larger ``A2*`` raises it by about 2 %.

    >>> import numpy as np
    >>> from indicial import presets
    >>> from indicial.identify.core import onset_sensitivity
    >>> fd = presets.STREAMLINED_MODEL.derivatives(np.linspace(1.0, 20.0, 40))
    >>> s = onset_sensitivity(presets.STREAMLINED_SECTION, fd, presets.RHO)
    >>> round(s.U, 2), round(s.relative["A1"], 2), round(s.relative["A2"], 2)
    (15.25, -0.25, 0.21)
    """
    from ..analysis.flutter import eigen_flutter
    from ..structure.section import Section

    if not isinstance(section, Section):
        raise ValueError(f"section must be a Section, got {type(section).__name__}")
    fd = _check_derivatives(derivatives)
    rho = _checks.positive("rho", rho)
    ref = eigen_flutter(section, fd, rho) if reference is None else reference
    if not getattr(ref, "found", False) or ref.kind != "flutter":
        raise ValueError(
            f"reference must be a p-k flutter onset (found, kind 'flutter') to "
            f"differentiate, got: {getattr(ref, 'message', ref)!r}"
        )
    B = section.B
    U_c, lam_c = float(ref.U), complex(ref.eigenvalue)
    if lam_c.imag < 0:
        lam_c = lam_c.conjugate()
    omega_c = lam_c.imag

    def X_at(U, omega):
        return fd.values(2 * np.pi * U / (omega * B), extrapolate=True)

    def Lam(U, omega, X=None):
        lam = np.linalg.eigvals(_pk_matrix(section, rho, U, omega,
                                           X_at(U, omega) if X is None else X))
        return lam[np.argmin(np.abs(lam - lam_c))]

    hU, hw = 1e-6 * U_c, 1e-6 * omega_c
    a = (Lam(U_c + hU, omega_c) - Lam(U_c - hU, omega_c)) / (2 * hU)
    dw = (Lam(U_c, omega_c + hw) - Lam(U_c, omega_c - hw)) / (2 * hw)
    p, q = dw.real, dw.imag
    X0 = X_at(U_c, omega_c)
    A0 = _pk_matrix(section, rho, U_c, omega_c, X0)
    lam, V = np.linalg.eig(A0)
    j = int(np.argmin(np.abs(lam - lam_c)))
    v = V[:, j]
    lamL, W = np.linalg.eig(A0.conj().T)  # left eigenvectors: A^H u = conj(lambda) u
    u = W[:, int(np.argmin(np.abs(lamL - np.conj(lam[j]))))]
    denom = np.vdot(u, v)
    zero = np.zeros(8)
    base = _pk_matrix(section, rho, U_c, omega_c, zero)
    den = a.real + p * a.imag / (1 - q)
    absolute, relative = {}, {}
    for i, name in enumerate(NAMES):
        unit = zero.copy()
        unit[i] = 1.0
        dA = _pk_matrix(section, rho, U_c, omega_c, unit) - base  # A is affine in X
        e = np.vdot(u, dA @ v) / denom
        dU = -(e.real + p * e.imag / (1 - q)) / den
        absolute[name] = float(dU)
        relative[name] = float(dU * X0[i] / U_c)
    return OnsetSensitivity(U_c, float(ref.f), float(ref.U_red), absolute, relative)


#: flutter_weights' defaults: the floor of each derivative's weight (relative to the
#: largest) and the width, in log(U_red), and floor of the weights over the points.
_DERIVATIVE_FLOOR = 0.05
_POINT_WIDTH = 0.5
_POINT_FLOOR = 0.2


def flutter_weights(section, derivatives: FlutterDerivatives, rho: float, reference=None, *,
                    derivative_floor: float = _DERIVATIVE_FLOOR,
                    point_width: float = _POINT_WIDTH,
                    point_floor: float = _POINT_FLOOR) -> np.ndarray:
    """Weights of the fit's residuals that serve the flutter onset of ``section``.

    A misfit ``dX_j`` of derivative ``j`` near the flutter reduced velocity moves the
    onset by ``(dU_c/dX_j) dX_j`` (:func:`onset_sensitivity`). The fit divides each
    derivative's residual by the root mean square ``s_j`` of its data, so the weight
    of derivative ``j`` is ``|dU_c/dX_j| s_j``, relative to the largest and floored at
    ``derivative_floor`` (every derivative still constrains the model). Over the
    points, ``exp(-(ln(U_red / U_red,c) / point_width)^2 / 2)`` floored at
    ``point_floor`` emphasises the data around the flutter reduced velocity
    ``U_red,c``, where the onset is decided, and keeps the rest in the fit.

    Parameters
    ----------
    section : Section
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.
    rho : float
        Air density [kg/m^3].
    reference : FlutterResult, optional
        :func:`indicial.eigen_flutter` of the derivatives (computed when not given).
    derivative_floor, point_floor : float, optional
        Smallest weight of a derivative and of a point, in ``[0, 1]``.
    point_width : float, optional
        Width in ``ln U_red`` of the emphasis around the flutter reduced velocity,
        ``> 0``.

    Returns
    -------
    ndarray, shape (8, n)
        Weights per derivative (H1-H4, A1-A4) and point, largest 1; pass them as
        ``weights`` to :func:`fit_indicial`.

    Raises
    ------
    ValueError
        As :func:`onset_sensitivity`, or for a floor outside ``[0, 1]`` or a width not
        ``> 0``.
    """
    derivative_floor = _checks.in_range("derivative_floor", derivative_floor, 0.0, 1.0)
    point_floor = _checks.in_range("point_floor", point_floor, 0.0, 1.0)
    point_width = _checks.positive("point_width", point_width)
    fd = _check_derivatives(derivatives)
    s = onset_sensitivity(section, fd, rho, reference)
    scale = _scales(fd.as_array())
    w = np.abs([s.absolute[k] for k in NAMES]) * scale
    w = np.maximum(w / w.max(), derivative_floor) if w.max() > 0 else np.ones(8)
    z = np.log(fd.U_red / s.U_red) / point_width
    p = np.maximum(np.exp(-0.5 * z**2), point_floor)
    return w[:, None] * (p / p.max())[None, :]


# ---------------------------------------------------------------- model selection


@dataclass(frozen=True, eq=False)
class GroupChoice:
    """One candidate of :func:`compare_groups`.

    Attributes
    ----------
    groups : dict of str to int
        Groups per indicial function.
    n_parameters : int
        Number of fitted parameters.
    fit : FitResult
        The fit, with its check (``fit.onset``, ``fit.onset_flags``).
    onset : FlutterResult
        :func:`indicial.flutter_onset` of the fitted model on the section.
    """

    groups: dict
    n_parameters: int
    fit: FitResult
    onset: object

    @property
    def onset_error(self) -> float | None:
        """``onset.U / U_p-k - 1`` against p-k on the data, ``None`` if either is missing."""
        return self.fit.onset_error

    @property
    def flags(self) -> tuple:
        """Why the candidate is not physical (``fit.onset_flags``, and ``"not
        converged"`` when the optimiser stopped on its budget)."""
        return (() if self.fit.converged else ("not converged",)) + self.fit.onset_flags

    @property
    def aic(self) -> float:
        """Akaike's criterion ``m ln(2 cost / m) + 2 p`` of the fit (``m`` data values,
        ``p`` parameters), for the rule without a reference onset."""
        m = 8 * len(self.fit.data)
        return float(m * np.log(max(2 * self.fit.cost, 1e-300) / m) + 2 * self.n_parameters)


@dataclass(frozen=True, eq=False)
class GroupComparison:
    """Fits with different numbers of groups side by side.

    Attributes
    ----------
    choices : tuple of GroupChoice
    reference : FlutterResult or None
        :func:`indicial.eigen_flutter` on the data themselves, the onset every fit
        should approach (``None`` when not asked for).
    recommended : GroupChoice or None
        The candidate the rule picks; ``None`` when every candidate is flagged.
    rule : str
        The rule, and why it picked ``recommended`` (or nothing).
    """

    choices: tuple
    reference: object
    recommended: object = None
    rule: str = ""

    def table(self) -> str:
        """A plain-text table: groups, parameters, cost, worst residual, onset, its
        difference from p-k on the data, the flags, and the recommendation."""
        lines = [
            f"{'groups (Ly La My Ma)':>22} {'params':>6} {'cost':>10} {'max resid':>9} "
            f"{'U_crit':>9} {'f_crit':>7} {'vs p-k':>7}  flags"
        ]
        for c in self.choices:
            gs = " ".join(str(c.groups[f]) for f in FUNCTIONS)
            U = f"{c.onset.U:9.4g}" if c.onset.found else f"{'none':>9}"
            fr = f"{c.onset.f:7.4g}" if c.onset.found else f"{'':>7}"
            err = f"{100 * c.onset_error:+6.2f}%" if c.onset_error is not None else f"{'-':>7}"
            mark = "  <- recommended" if c is self.recommended else ""
            flags = "; ".join(c.flags) if c.flags else "none"
            lines.append(
                f"{gs:>22} {c.n_parameters:6d} {c.fit.cost:10.3g} {c.fit.max_residual:9.3g} "
                f"{U} {fr} {err}  {flags}{mark}"
            )
        if self.reference is not None:
            r = self.reference
            U = f"{r.U:9.4g}" if r.found else f"{'none':>9}"
            fr = f"{r.f:7.4g}" if r.found else f"{'':>7}"
            lines.append(f"{'p-k on the data':>22} {'':6} {'':10} {'':9} {U} {fr}")
        if self.rule:
            lines.append(self.rule)
        return "\n".join(lines)


def _recommend(choices, reference, tolerance: float):
    """The rule of :func:`compare_groups`: ``(choice or None, explanation)``."""
    ok = [c for c in choices if not c.flags and c.onset.found]
    if not ok:
        return None, ("recommended: none - every candidate is flagged (see its flags) or "
                      "finds no onset")
    if reference is not None and reference.found:
        within = [c for c in ok if abs(c.onset_error) <= tolerance]
        if within:
            pick = min(within, key=lambda c: (c.n_parameters, abs(c.onset_error)))
            why = (f"the fewest parameters among the unflagged candidates whose onset is "
                   f"within {tolerance:.1%} of p-k on the data")
        else:
            pick = min(ok, key=lambda c: abs(c.onset_error))
            why = (f"no unflagged candidate within {tolerance:.1%} of p-k on the data: the "
                   f"one closest to it")
    else:
        pick = min(ok, key=lambda c: c.aic)
        why = ("no p-k onset on the data to compare with: the smallest Akaike criterion "
               "among the unflagged candidates")
    label = " ".join(str(pick.groups[f]) for f in FUNCTIONS)
    return pick, f"recommended: groups {label} ({why})"


def compare_groups(
    derivatives: FlutterDerivatives,
    section,
    rho: float,
    groups: Sequence = (1, 2, 3),
    *,
    CL_slope: float | None = None,
    CM_slope: float | None = None,
    weights=None,
    seed: int = 0,
    n_starts: int = 4,
    reference: bool = True,
    flutter_weighting: bool = True,
    U_range: tuple[float, float] | None = None,
    tolerance: float = 0.02,
) -> GroupComparison:
    """Fit the paper's model with several numbers of groups and recommend one.

    One group per function is enough for a streamlined deck and can mislead for a
    bluff one (paper Table 10: 5.35 m/s with one group, 7.20 m/s with two for the
    moment, 6.65 m/s from the measured derivatives). Every candidate is fitted for
    the section (:func:`fit_indicial` with ``section`` and ``rho``: flutter weights,
    and the check of its onset against p-k on the data).

    The rule: a candidate is out if it is flagged (its onset fails the check, or the
    optimiser did not converge) or finds no onset. Of the others, with a p-k onset on
    the data, the one with the fewest parameters whose onset is within ``tolerance``
    of it (ties: the closer onset), or, if none is, the closest; without a p-k onset,
    the smallest Akaike criterion (:attr:`GroupChoice.aic`). Never a flagged one.

    Parameters
    ----------
    derivatives : FlutterDerivatives
    section : Section
        The 2-DoF section the onsets are computed for.
    rho : float
        Air density [kg/m^3].
    groups : sequence of int or mapping, optional
        The candidates (each as ``fit_indicial``'s ``groups``).
    CL_slope, CM_slope, weights, seed, n_starts, flutter_weighting, U_range
        As for :func:`fit_indicial`.
    reference : bool, optional
        Report p-k on the data as ``reference`` (default true; the fits' check runs
        it either way).
    tolerance : float, optional
        Relative onset difference from p-k on the data that the rule accepts, in
        ``(0, 1)`` (default 0.02).

    Returns
    -------
    GroupComparison

    Raises
    ------
    ValueError
        As :func:`fit_indicial`, or for a ``tolerance`` outside ``(0, 1)``.

    Examples
    --------
    >>> import numpy as np
    >>> from indicial import presets
    >>> from indicial.identify.core import compare_groups
    >>> data = presets.BLUFF_MODEL_2.derivatives(np.linspace(2.0, 20.0, 14))
    >>> cmp = compare_groups(data, presets.BLUFF_SECTION, presets.RHO, groups=(1, 2),
    ...                      n_starts=2)
    >>> [round(c.onset.U, 1) for c in cmp.choices], cmp.recommended is cmp.choices[1]
    ([4.8, 7.2], True)
    """
    tolerance = _checks.in_range("tolerance", tolerance, 0.0, 1.0)
    if tolerance <= 0.0 or tolerance >= 1.0:
        raise ValueError(f"tolerance must lie in (0, 1), got {tolerance!r}")
    data_fd = _check_derivatives(derivatives)
    choices = []
    for gr in groups:
        fit = fit_indicial(
            data_fd, gr, CL_slope, CM_slope, weights, seed, n_starts=n_starts,
            section=section, rho=rho, U_range=U_range, flutter_weighting=flutter_weighting,
        )
        choices.append(GroupChoice(_groups(gr), len(fit.parameters), fit, fit.onset))
    ref = choices[0].fit.reference if choices else None
    pick, rule = _recommend(choices, ref, tolerance)
    return GroupComparison(tuple(choices), ref if reference else None, pick, rule)
