"""How far a buffeting answer can be trusted: the checks of :class:`~indicial.wind.buffeting.Buffeting`.

* The time method's step (:func:`check_step`, :func:`step_bias`): the simulated gusts
  stop at ``1 / (2 dt)`` and the forces are linear between steps, so a step coarse for
  the highest in-wind mode loses resonant response (IABSE 1.1a at 15 m/s, ``dt = 2`` s:
  torsion RMS 45 % low while the record's standard error said 5 %). A step that does not
  resolve the modes is refused; the bias of an accepted one is reported.
* The spectral grid (:func:`grid_check`): the RMS on a grid twice as fine. Close to the
  flutter onset a resonance is narrower than the default grid resolves (1.1a, 1e-6
  below its onset: 50.6 on the default grid, 31.06 converged, 36.6 on the check's).
* The gusts below the band (:func:`gust_below_band`): the spectral method's first
  trapezoid and the covariance method's filters follow the gust spectrum only over the
  band (``Lw = 1e9`` m: spectral 17.6, covariance 0.0065, quasi-static 0.15).

Each failed check gives an :class:`~indicial.AccuracyWarning` (:func:`warn_step_bias`,
:func:`warn_untrusted`) and its estimate in the result's ``info``.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._support import checks as _checks
from .turbulence import COMPONENTS, reduced_spectrum

#: Steps per period of the highest in-wind natural frequency that the time method needs
#: at least (``dt <= 1 / (10 f_max)``; the default is 20): with fewer, the simulated gusts
#: stop near the mode (at ``1 / (2 dt)``) and the forces, linear between steps, lose the
#: resonant response (IABSE 1.1a at 15 m/s, ``dt = 2`` s: torsion RMS 45 % low).
STEPS_PER_PERIOD = 10


def check_step(dt: float, f_max: float, U: float) -> float:
    """``dt`` of the time method, or a clear error if it does not resolve the modes."""
    dt_max = 1.0 / (STEPS_PER_PERIOD * f_max)
    if dt > dt_max * (1.0 + 1e-9):
        raise ValueError(
            f"dt = {dt:g} s does not resolve the modes: the highest in-wind natural "
            f"frequency at U = {U:g} m/s is f_max = {f_max:.4g} Hz, and the largest step "
            f"that resolves it is dt = 1/({STEPS_PER_PERIOD} f_max) = {dt_max:.4g} s (the "
            f"default 1/(20 f_max) = {dt_max / 2:.4g} s); a coarser step drops the gusts "
            f"above 1/(2 dt) = {0.5 / dt:.4g} Hz and filters the resonant forces, so the "
            f"RMS comes out low")
    return dt


def warn_step_bias(dt: float, f_max: float, bias: dict, se: dict) -> None:
    """An :class:`~indicial.AccuracyWarning` when the step biases an RMS by more than
    1 % and by more than the record's standard error."""
    worst = max((k for k in bias if not k.startswith("q:")), key=lambda k: abs(bias[k]),
                default=None)
    if worst is None or abs(bias[worst]) <= max(0.01, se[worst]):
        return
    warnings.warn(
        f"time method: dt = {dt:g} s biases the RMS of {worst} by {100 * bias[worst]:+.1f} % "
        f"(more than the record's standard error, {100 * se[worst]:.1f} %): the highest "
        f"in-wind frequency is f_max = {f_max:.4g} Hz; dt = 1/(20 f_max) = "
        f"{1 / (20 * f_max):.4g} s keeps the bias within about 1 % (info['rms_step_bias'], "
        f"info['rms_error'])", _checks.AccuracyWarning, stacklevel=3)


#: Relative change of a spectral RMS on a grid twice as fine above which the answer is
#: flagged (:class:`~indicial.AccuracyWarning`; IABSE 1.1a 1e-6 below its onset the default
#: grid is 63 % off, and the check moves it by 38 %).
GRID_TOLERANCE = 0.01
#: Share of a gust's variance below the band that a method may misrepresent before the
#: answer is flagged (:func:`gust_below_band`; IABSE 1.1a with ``Lw = 1e9`` m:
#: all of it).
BELOW_BAND_TOLERANCE = 0.01


def _below(n, s) -> float:
    """``integral_0^n[-1] s dn`` on a log grid ``n`` (``s`` flat below ``n[0]``)."""
    return float(s[0] * n[0] + np.trapezoid(s * n, np.log(n)))


def warn_untrusted(method: str, U: float, info: dict) -> None:
    """An :class:`~indicial.AccuracyWarning` for each check of ``info`` that fails."""
    grid = {k: v for k, v in info.get("grid_error", {}).items() if not k.startswith("q:")}
    worst = max(grid, key=grid.get, default=None)
    if worst is not None and grid[worst] > GRID_TOLERANCE:
        warnings.warn(
            f"{method} at U = {U:g} m/s: the RMS of {worst} changes by "
            f"{100 * grid[worst]:.3g} % on a grid twice as fine (more than "
            f"{100 * GRID_TOLERANCE:g} %): a resonance is narrower than the grid resolves "
            f"(close to the flutter onset?); the RMS cannot be trusted (info['grid_error'], "
            f"info['rms_fine_grid']): the covariance method has no frequency grid, and "
            f"Buffeting.spectral takes a finer one (n_base, n_peak)",
            _checks.AccuracyWarning, stacklevel=4)
    for comp, share in info.get("gust_below_band", {}).items():
        if share > BELOW_BAND_TOLERANCE:
            warnings.warn(
                f"{method} at U = {U:g} m/s: the {comp} gusts' variance below the band is "
                f"misrepresented by {share:.3g} times sigma_{comp}^2 (more than "
                f"{BELOW_BAND_TOLERANCE:g}): the length scale puts the gusts below the "
                f"band's lower edge, where the {method} method does not follow their "
                f"spectrum; the RMS cannot be trusted (info['gust_below_band']): check the "
                f"length scale, or give Buffeting.{method} a band reaching below the gusts' "
                f"frequencies (about V / L / 100)", _checks.AccuracyWarning, stacklevel=4)


def grid_check(buf, res, Sff, band, n_base, n_peak, nodes, aerodynamics) -> dict:
    """The spectral RMS on a grid twice as fine (``2 n_base``, ``2 n_peak``), the load
    spectra interpolated (they are smooth; the resonances are in ``H``, computed
    afresh): ``grid_error`` per response, ``|rms / rms_fine - 1|``."""
    f2 = buf.frequency_grid(res.U, band, 2 * n_base, 2 * n_peak)
    flat = Sff.reshape(Sff.shape[0], -1)
    S2 = np.stack([np.interp(f2, res.f, col) for col in flat.T], axis=-1)
    H2 = buf.frequency_response(f2, res.U, aerodynamics)
    _, fine = buf._rms_psd(f2, H2, S2.reshape((f2.size,) + Sff.shape[1:]), nodes)
    return {"grid_error": {k: (abs(v / fine[k] - 1.0) if fine[k] > 0 else 0.0)
                           for k, v in res.rms.items()},
            "rms_fine_grid": fine}


def gust_below_band(buf, U: float, method: str, band=None, *, tol: float = 0.02,
                    max_order: int = 10) -> dict:
    """The share of each gust's variance below the band that a method misrepresents.

    Below the band's lower edge ``f_lo`` the spectral method has one trapezoid,
    from ``f = 0`` to ``f_lo``, and the covariance method's filters, fitted over the
    band, whatever their rational form gives: both are right while the gust
    spectrum is flat there (``n = f_lo L / V`` well below the spectrum's knee at
    about 0.1; about 1e-3 at the defaults), and far off for a length scale whose
    gusts lie below the band (``L = 1e9`` m: the variance of the gusts, acting
    quasi-statically, is left out or multiplied). Returned: gust component ->
    ``|represented - exact| / sigma^2`` of the variance below ``f_lo``.
    """
    _checks.choice("method", method, ("spectral", "covariance"))
    out = {}
    for c, comp in enumerate(COMPONENTS):
        if not buf._E[c].any() or buf.turbulence.intensity(comp) == 0.0:
            continue
        if method == "spectral":
            lo = buf.check_band(U, band)[0]
        else:
            lo = buf._n_band(comp, U, band)[0] * U / buf.turbulence.length(comp)
        n_lo = lo * buf.turbulence.length(comp) / U
        n = np.geomspace(n_lo * 1e-12, n_lo, 1201)
        exact = _below(n, reduced_spectrum(n, comp, buf.turbulence.kind))
        if method == "spectral":
            ends = reduced_spectrum(np.array([0.0, n_lo]), comp, buf.turbulence.kind)
            given = 0.5 * float(ends.sum()) * n_lo
        else:
            given = _below(n, buf._fit(comp, buf._n_band(comp, U, band), tol,
                                        max_order).magnitude2(n))
        out[comp] = float(abs(given - exact))
    return out


def step_bias(buf, U: float, dt: float, nodes=None, *, grid=None) -> dict:
    """Relative bias of the time method's RMS that the step ``dt`` gives.

    The simulated gusts stop at the Nyquist frequency ``1 / (2 dt)`` and the forces
    are linear between steps (``hold="foh"``; the response of the linear forces is
    exact): the record's load spectrum is the target folded about ``1 / (2 dt)``,
    times ``sinc^4(f dt)`` (the linear interpolation's filter). Its response
    variance on the spectral grid, against the spectral method's, gives the bias
    ``sqrt(var_dt / var) - 1`` (about ``-(pi f dt)^2 / 3`` at a resonance ``f``:
    -0.8 % at the default ``dt = 1 / (20 f_max)``, -3 % at ``1 / (10 f_max)``).
    The record's sampling error comes on top (``rms_standard_error``).

    Returns
    -------
    dict
        Response name -> relative bias (negative: the step loses response).
    """
    U = _checks.positive("U", U)
    dt = _checks.positive("dt", dt)
    if grid is None:
        f = buf.frequency_grid(U, None)
        Sff = buf.load_psd(f, U)
        spec = buf._spectral_from(U, f, Sff, nodes)
    else:
        f, Sff, spec = grid
    fold = np.abs(f - np.round(f * dt) / dt)
    S = Sff.copy()
    above = fold != f
    if above.any():
        S[above] = buf.load_psd(fold[above], U)
    S *= (np.sinc(f * dt) ** 4)[:, None, None]
    _, rms = buf._rms_psd(f, buf.frequency_response(f, U), S, nodes)
    return {k: (rms[k] / v - 1.0 if v > 0 else 0.0) for k, v in spec.rms.items()}
