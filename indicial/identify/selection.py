"""The choice of the number of exponential groups: :func:`compare_groups`.

Fits the paper's model with 1, 2, 3 groups side by side, each for the section (flutter
weights and the check of its onset against p-k on the data), with the flutter onset
each predicts (the paper's Table 10 story), and recommends one by a stated rule, never
a flagged one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import FlutterDerivatives
from .paper import FUNCTIONS, _groups, fit_indicial
from .result import FitResult
from .separable import _check_derivatives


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
    >>> from indicial.identify.selection import compare_groups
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
