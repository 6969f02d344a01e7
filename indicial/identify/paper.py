"""The paper's indicial model fitted to flutter derivatives (Sec. 4.1.2, Eq. 7-14).

:func:`fit_indicial` fits the slopes ``dC_L/dalpha``, ``dC_M/dalpha`` (fitted or held)
and ``(a_i, b_i)`` groups of the four indicial functions (``b_i = exp(beta_i) > 0``).
For fixed ``b_i`` the derivatives are linear in the slopes and in ``slope * a_i``: the
fit is separable (:mod:`indicial.identify.separable`). :class:`_Layout` is the
parameter vector ``x`` of the model, its derivatives and their exact Jacobian;
:class:`_Separable` one force's linear problem.

References
----------
M. Costa, C. Borri, "Application of indicial functions in bridge deck aeroelasticity",
J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881, doi:10.1016/j.jweia.2006.06.004.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from functools import partial

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import NAMES, FlutterDerivatives
from ..aero.functions import IndicialFunction
from ..aero.loads import IndicialModel
from .guarantees import _attach_check, _prepare, _sandwich_std
from .result import FitResult, _with_flags
from .separable import (
    _TOL_SEPARABLE,
    _check_derivatives,
    _lstsq,
    _check_search,
    _choose,
    _Fixed,
    _misfit,
    _Projection,
    _scales,
    _search,
    _standard_errors,
)

FUNCTIONS = ("lift_heave", "lift_torsion", "moment_heave", "moment_torsion")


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



class _Separable(_Projection):
    """One force of the paper's model by variable projection (:class:`_Projection`).

    For given decay rates the force's four derivatives are linear in ``c = [S (when
    fitted), S a_1, ..., S a_g]``, one column per group of the force's two functions.
    """

    def __init__(self, layout, force, data, factor, U_red, guard=False):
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
        # the heave-damping guard (:func:`_refit_guarded`): with the lift_heave columns
        # shifted by the slope's, the slope's coefficient is S (1 - sum a_i)
        self.guard = bool(guard) and force == "lift" and held is None \
            and layout.groups["lift_heave"] > 0
        self._cache = (None, None)

    def solve(self, theta):
        """As :meth:`_Projection.solve`; with the guard, the high-frequency heave damping
        ``S (1 - sum a_i)`` (the first coefficient) held at 0 where the free least
        squares make it negative (one linear inequality: its optimum is then on it)."""
        out = super().solve(theta)
        if not self.guard or out[0][0] >= 0.0:
            return out
        A, D = self.columns(theta)
        c_kept, svd = _lstsq(A[:, 1:], self.y, 1e-12)
        c = np.concatenate([[0.0], c_kept])
        out = (c, self.y - A @ c, svd, D)
        self._cache = (np.asarray(theta, dtype=float).tobytes(), out)
        return out

    def slope(self, c):
        """The force's slope from the coefficients ``c`` of :meth:`solve`."""
        if not self.guard:
            return c[0]
        return c[0] + c[1:1 + self.owner.count("lift_heave")].sum()

    def _columns(self, f, b, derivative=False):
        """Scaled columns (4n, len(b)) of function ``f`` for the decay rates ``b``."""
        if self.guard and f == "lift_heave" and not derivative:
            return self._plain_columns(f, b) + self.fixed[:, :1]
        return self._plain_columns(f, b, derivative)

    def _plain_columns(self, f, b, derivative=False):
        m, re, im, sign = self.place[f]
        b = np.asarray(b, dtype=float)[:, None]
        ik = self.ik[None, :]
        values = m * b * ik / (b + ik) ** 2 if derivative else -m * ik / (b + ik)
        cols = np.zeros((b.shape[0], 4, self.n))
        cols[:, re] = sign * values.real
        cols[:, im] = sign * values.imag
        return (self.fac[None] * cols).reshape(b.shape[0], -1).T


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
    data, are minimised together (:mod:`indicial.identify.separable`).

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
    >>> from indicial.identify.paper import fit_indicial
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
    # long for its docstring (the public description of the fit and its check); the
    # steps are the functions below
    data_fd = _check_derivatives(derivatives)
    g = _groups(groups)
    held_L = None if CL_slope is None else _checks.finite("CL_slope", CL_slope)
    held_M = None if CM_slope is None else _checks.finite("CM_slope", CM_slope)
    n_starts, max_nfev = _check_search(n_starts, max_nfev, seed)
    _check_held(g, CL_slope, CM_slope)
    layout = _Layout(g, held_L, held_M)
    _check_counts(layout, data_fd.U_red.size)
    setup = _prepare(data_fd, weights, b_bounds, seed, section, rho, U_range, flutter_weighting)
    if setup.accept is not None:
        setup = replace(setup, accept=_scanned(setup.accept, setup.reference, section, rho))
    run = partial(_fit_separable, data_fd, layout, setup.factor, setup.log_lo, setup.log_hi,
                  setup.grid, n_starts=n_starts, max_nfev=max_nfev, tol=_TOL_SEPARABLE,
                  accept=setup.accept)
    fit, verdict = _refit_guarded(run, verdict_of=run())
    std = partial(_onset_std, layout, fit, setup.sensitivity, setup.w)
    fit = _attach_check(fit, setup, verdict, std, setup.note)
    return _with_flags(_decay_rates(fit))


#: the start of the onset flag of :func:`_scanned`
_UNSTABLE = "unstable below the data's onset"


def _scanned(accept, reference, section, rho):
    """``accept`` (the onset check) with the stability scan: the model's state space
    (:func:`~indicial.identify.guarantees.stability_scan`) must be stable up to 1 %
    below the data's onset (p-k's, or without one the lowest wind speed p-k searched)
    and below the model's own onset, else a flag starting with :data:`_UNSTABLE`;
    so is an onset of the model below the data's that the onset check flags.
    ``flutter_onset`` alone does not see an instability in light wind: its search
    starts above it."""
    from .guarantees import stability_scan

    def check(model):
        onset, flags = accept(model)
        data_top = 0.99 * (reference.U if reference.found else reference.U_range[0])
        top = min(data_top, 0.99 * onset.U) if onset.found else data_top
        unstable, _ = stability_scan(section, model, rho, top)
        if unstable is not None:
            flags = tuple(flags) + (f"{_UNSTABLE} ({top:.4g} m/s, the stability scan's "
                                    f"top): an eigenvalue in the right half plane at "
                                    f"{unstable:.4g} m/s",)
        elif flags and onset.found and onset.U < data_top:
            flags = tuple(flags) + (f"{_UNSTABLE} ({data_top:.4g} m/s): the model's own "
                                    f"onset at {onset.U:.4g} m/s",)
        return onset, flags

    return check


def _unstable(verdict) -> int:
    """2: the stability scan found an instability below the model's own onset (one
    ``flutter_onset`` does not report); 1: only the model's own onset is below the
    data's; 0: neither (or no check)."""
    if verdict is None:
        return 0
    said = [f for f in verdict[1] if f.startswith(_UNSTABLE)]
    return 2 if any("right half plane" in f for f in said) else int(bool(said))


def _refit_guarded(run, verdict_of):
    """``(fit, verdict)`` of ``run()``, refitted with the heave-damping guard
    (``run(guard=True)``: the lift on the heave velocity keeps a non-negative damping
    at high frequency, ``S (1 - sum a_i) >= 0`` for the lift_heave function, the sign
    bound :mod:`indicial.identify.entries` puts on its diagonal entries) when the
    stability scan found the model unstable below the data's onset. The guarded fit
    is taken when it is less unstable (:func:`_unstable`: stable below the data's
    onset, or at least below its own); else the first is kept, its flag saying the
    guard did not help, and where the guarded model is unstable."""
    fit, verdict = verdict_of
    if not _unstable(verdict):
        return fit, verdict
    guarded, g_verdict = run(guard=True)
    if _unstable(g_verdict) < _unstable(verdict):
        return replace(guarded, message=guarded.message + "; refitted with the heave-damping "
                       "guard S (1 - sum a_i) >= 0 (the first fit was "
                       + next(f for f in verdict[1] if f.startswith(_UNSTABLE)) + ")"), \
            g_verdict
    said = next(f for f in g_verdict[1] if f.startswith(_UNSTABLE))
    flags = tuple(f + ("; also with the heave-damping guard S (1 - sum a_i) >= 0: " + said
                       if f.startswith(_UNSTABLE) else "") for f in verdict[1])
    return fit, (verdict[0], flags)


def _check_held(groups: dict[str, int], CL_slope, CM_slope) -> None:
    """A held slope of 0 with groups to fit is a ValueError (they would not enter)."""
    for symbol, given, fs in (("CL_slope", CL_slope, FUNCTIONS[:2]),
                              ("CM_slope", CM_slope, FUNCTIONS[2:])):
        if given is not None and float(given) == 0.0 and any(groups[f] for f in fs):
            raise ValueError(
                f"{symbol} = {_checks.show(given)} "
                f"cannot be held: the force is the slope times (1 - sum a_i ...), so with a "
                f"zero slope its indicial coefficients ({', '.join(fs)}) do not enter the "
                f"derivatives and cannot be fitted; hold a non-zero slope, fit it "
                f"({symbol}=None), or give those functions 0 groups"
            )


def _decay_rates(fit: FitResult) -> FitResult:
    """The fit with decay rates, not their logarithms (delta method for the errors)."""
    params, errors = {}, {}
    for name, value in fit.parameters.items():
        se = fit.standard_errors[name]
        if ".b" in name:
            params[name] = float(np.exp(value))
            errors[name] = float(np.exp(value) * se)
        else:
            params[name], errors[name] = value, se
    return replace(fit, parameters=params, standard_errors=errors)


def _fit_separable(data_fd, layout, factor, log_lo, log_hi, grid, *, n_starts, max_nfev,
                   tol, accept=None, guard=False):
    """Variable-projection fit of the paper's model (see :class:`_Separable`).

    Returns the :class:`FitResult` (parameters as the layout's ``x``) and the verdict
    ``accept(model)`` gave it (``None`` without ``accept``). With
    ``accept(model) -> (info, flags)``, the lowest-cost local minimum over the starts
    whose ``flags`` are empty is taken, else the lowest-cost one.
    """
    U_red = data_fd.U_red
    data = data_fd.as_array()
    problems = [_Separable(layout, force, data, factor, U_red, guard)
                for force in ("lift", "moment")]
    results, tried, joint = _search(
        problems, problems[0].owner + problems[1].owner, grid, n_starts=n_starts,
        log_lo=log_lo, log_hi=log_hi, max_nfev=max_nfev, tol=tol,
    )

    def make(res):
        x = _parameters(layout, problems, joint.split(res.x))
        return layout.build(x), x

    best, (model, x), verdict = _choose(results, make, accept)
    fitted = model.derivatives(U_red)
    residual, rms = _misfit(fitted, data)
    se, at_bound, undetermined, rank = _layout_errors(layout, problems, best, x, factor, U_red)
    fit = FitResult(
        model=model,
        parameters={k: float(v) for k, v in zip(layout.names, x)},
        standard_errors={k: float(v) for k, v in zip(layout.names, se)},
        residual=residual,
        rms=rms,
        cost=float(best.cost),
        n_evaluations=joint.count,
        converged=bool(best.status > 0),
        n_starts=len(results),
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


def _parameters(layout: _Layout, problems, thetas) -> np.ndarray:
    """The layout's parameter vector for the decay rates ``exp(theta)`` of each force."""
    x = np.zeros(layout.p)
    for p, th in zip(problems, thetas):
        c, _, _, _ = p.solve(th)
        nf = p.fixed.shape[1]
        S = p.slope(c) if p.fitted_slope else layout.held[p.force]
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


def _layout_errors(layout: _Layout, problems, best, x, factor, U_red):
    """:func:`_standard_errors` of all the layout's parameters at ``x`` (the minimum
    ``best`` of the search over log b), from the layout's exact Jacobian."""
    J_full = (factor[:, :, None] * layout.jacobian(x, U_red)).reshape(8 * U_red.size, layout.p)
    active = np.zeros(layout.p, dtype=int)
    p_theta = sum(len(p.owner) for p in problems)
    theta_active = np.asarray(getattr(best, "active_mask", np.zeros(p_theta)), dtype=int)
    k = 0
    for f in (f for p in problems for f in p.fs):
        i0, i1, i2 = layout.index[f]
        g = i1 - i0
        active[i1:i2] = theta_active[k:k + g]
        k += g
    m = int(np.count_nonzero(factor))
    pseudo = _Fixed(x, None, cost=best.cost, jac=J_full, active_mask=active)
    return _standard_errors(pseudo, m, layout.p)


def _onset_std(layout, fit, sensitivity, w, U_red):
    """Linearised standard deviation of the onset (see ``FitResult.onset_std``) of a
    fit of the paper's model at the model's flutter reduced velocity ``U_red``:
    :func:`_sandwich_std` with the layout's Jacobian."""
    data = fit.data.as_array()
    scale = _scales(data)[:, None]
    U = fit.data.U_red
    free = np.array([name not in fit.at_bounds for name in layout.names])
    J = (layout.jacobian(fit.x, U) / scale[:, :, None]).reshape(8 * U.size, layout.p)
    dX = layout.jacobian(fit.x, np.array([float(U_red)]))[:, 0, :]  # (8, p)
    g = np.array([sensitivity.absolute[k] for k in NAMES]) @ dX
    r = ((fit.fitted.as_array() - data) / scale).ravel()
    return _sandwich_std(J[:, free], r, w.ravel(), g[free])
