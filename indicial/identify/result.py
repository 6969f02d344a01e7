"""What a fit of a load model to flutter derivatives returns: :class:`FitResult`.

Its flags say which parameters the data do not identify (on a bound, not determined,
standard error above the value) and, for a fit for a structure, why its onset is not
the structure's (``onset_flags``, see :mod:`indicial.identify.guarantees`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..aero.derivatives import FlutterDerivatives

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
        ``0.5 * sum(r^2)`` of the scaled, weighted residuals
        (:mod:`indicial.identify.separable`).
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
