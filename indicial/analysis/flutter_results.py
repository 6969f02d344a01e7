"""What a flutter search returns, and the helpers every search shares.

:class:`FlutterSweep` and :class:`FlutterResult` are the results of
:func:`~indicial.flutter_onset` (:mod:`indicial.analysis.flutter`, with
:mod:`indicial.analysis.continuation` on large systems) and of
:func:`~indicial.eigen_flutter` (:mod:`indicial.analysis.pk`). The helpers describe a
critical mode (heave-torsion ratio and phase, participation of each coordinate), decide
when a damping ratio counts as negative, and give the default top of a search.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from ..structure.modal import ModalStructure, as_structure

@dataclass(frozen=True, eq=False)
class FlutterSweep:
    """Frequency and damping ratio of each branch against wind speed.

    Attributes
    ----------
    U : ndarray, shape (n,)
        Wind speeds [m/s].
    frequency : ndarray, shape (N, n)
        Damped frequency ``|Im p| / (2 pi)`` of each branch [Hz] (NaN where a branch
        could not be computed or followed).
    damping : ndarray, shape (N, n)
        Damping ratio ``-Re p / |p|`` [-]; negative means growing.
    branches : tuple of str
        Branch names (a section's ``("heave", "torsion")``; a bridge's mode names):
        each branch is named after the still-air mode it starts from.
    """

    U: np.ndarray
    frequency: np.ndarray
    damping: np.ndarray
    branches: tuple[str, ...] = ()

    def plot(self, axes=None, **kwargs):
        """Frequency and damping against wind speed (see :func:`indicial.plotting.plot_sweep`)."""
        from ..plotting import plot_sweep

        return plot_sweep(self, axes=axes, **kwargs)


@dataclass(frozen=True, eq=False)
class FlutterResult:
    """The outcome of a flutter search.

    Attributes
    ----------
    found : bool
        Whether an instability was found in the searched range. When false, ``U``,
        ``f``, ``U_red``, ``kind`` and the mode are ``None``.
    U : float or None
        Critical wind speed [m/s].
    f : float or None
        Frequency of the critical mode [Hz] (0 for divergence).
    U_red : float or None
        ``U / (f B)`` at onset (``inf`` for divergence) [-].
    kind : {"flutter", "divergence"} or None
        A complex pair crossing (flutter) or a real eigenvalue crossing (divergence).
    branch : str or None
        The branch that goes unstable (a section's ``"heave"`` or ``"torsion"``, a
        bridge's mode name); ``None`` for a divergence or a root no branch follows.
    heave_torsion_ratio : float or None
        ``|y / alpha|`` of the critical mode [m/rad] (sections; ``None`` otherwise).
    phase : float or None
        Phase of heave relative to torsion in the critical mode [deg] (sections).
    eigenvalue : complex or None
        The critical eigenvalue [1/s] (real part ~ 0).
    method : str
        ``"state-space"`` or ``"p-k"``.
    U_range : tuple of float
        The range of wind speed searched [m/s].
    sweep : FlutterSweep
        The sweep the onset was bracketed on.
    message : str
        A sentence on what was found, or why nothing was.
    participation : tuple of float or None
        Share of each still-air mode (coordinate) in the critical mode, ``|q_j|^2 M_jj``
        (the kinetic energy of each coordinate) normalised to sum 1, in the order of
        ``sweep.branches``.
    mode : ndarray or None
        The critical mode in generalised coordinates (complex, largest entry 1); the
        deck motion at node ``n`` is ``structure.shapes[n] @ mode``.
    """

    found: bool
    U: float | None
    f: float | None
    U_red: float | None
    kind: str | None
    branch: str | None
    heave_torsion_ratio: float | None
    phase: float | None
    eigenvalue: complex | None
    method: str
    U_range: tuple[float, float]
    sweep: FlutterSweep
    message: str
    participation: tuple[float, ...] | None = None
    mode: np.ndarray | None = None

    def __repr__(self) -> str:
        if not self.found:
            return f"FlutterResult(method={self.method!r}, found=False, message={self.message!r})"
        return (f"FlutterResult(method={self.method!r}, kind={self.kind!r}, U={self.U:.6g}, "
                f"f={self.f:.6g}, branch={self.branch!r})")

    def plot(self, axes=None, **kwargs):
        """The sweep with the onset marked (see :func:`indicial.plotting.plot_flutter`)."""
        from ..plotting import plot_flutter

        return plot_flutter(self, axes=axes, **kwargs)


def _default_U_max(structure) -> float:
    st = as_structure(structure)
    f = np.abs(st.still_air()[0].imag) / (2 * np.pi)
    return 30.0 * float(f.max()) * st.B


def _mode(st: ModalStructure, vec):
    """(|y/alpha|, phase) of a section's mode, or (None, None) for other structures."""
    if "y" not in st.coordinates or "alpha" not in st.coordinates:
        return None, None
    y, a = vec[st.coordinates.index("y")], vec[st.coordinates.index("alpha")]
    if abs(a) == 0:
        return float("inf"), 0.0
    r = y / a
    return float(abs(r)), float(np.degrees(np.angle(r)))


def _normalised(q) -> np.ndarray:
    q = np.asarray(q, dtype=complex)
    return q / q[np.argmax(np.abs(q))]


def _participation(st: ModalStructure, q) -> tuple[float, ...]:
    e = np.abs(q) ** 2 * np.diag(st.mass)
    total = e.sum()
    return tuple(float(v) for v in (e / total if total > 0 else e))


def _check_U_max(structure, U_max) -> float:
    return _default_U_max(structure) if U_max is None else _checks.positive("U_max", U_max)


def _n_grid(n_grid) -> int:
    return _checks.integer("n_grid", n_grid, minimum=3)


#: A mode counts as growing when its damping ratio is below minus this: round-off on
#: an undamped structure in still air gives |zeta| ~ 1e-15, and on a double (defective)
#: root about sqrt(eps) ~ 1e-8, not a real instability.
_NOISE = 1e-7


def _growth(lam, noise: float = _NOISE) -> float:
    """``max(-zeta) - noise`` over the eigenvalues (positive: something grows)."""
    mag = np.abs(lam)
    ratio = np.where(mag > 0, lam.real / np.where(mag > 0, mag, 1.0), 0.0)
    return float(ratio.max()) - noise


def _not_found(method: str, U_range, sweep: FlutterSweep, message: str) -> FlutterResult:
    """The result of a search that found no instability (``found`` false)."""
    return FlutterResult(False, None, None, None, None, None, None, None, None, method,
                         U_range, sweep, message)
