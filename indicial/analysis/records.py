"""Time records and the checks of a run, shared by both time-domain engines.

:mod:`indicial.analysis.response` (the recursive state-space engine) and :mod:`indicial.analysis.history`
(the paper's full-history convolution) both return a :class:`Response` and check their
time grid, initial state and forces here, so that neither imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from ..structure.modal import ModalStructure, as_structure


@dataclass(frozen=True, eq=False)
class Response:
    """A time history of the structure's motion and self-excited forces.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    q, qdot : ndarray, shape (N, n)
        Generalised coordinates and their rates, one row per coordinate (named in
        ``coordinates``): on a :class:`~indicial.Section` heave ``y`` (positive
        downwards) [m] and torsion ``alpha`` (nose-up) [rad].
    forces : ndarray, shape (N, n)
        Self-excited forces (named in ``force_names``): on a section the lift (positive
        upwards) [N/m] and moment (nose-up) [N m/m] per unit length; on a modal
        structure the generalised forces [N for unit modal coordinates].
    U : float
        Wind speed [m/s].
    method : str
        ``"recursive"`` or ``"history"`` (with the integrator, e.g. ``"history/rk4"``).
    dt : float
        Spacing of the samples in ``t`` [s] (the step times ``keep_every``).
    coordinates, force_names : tuple of str
        Row names of ``q`` and ``forces``.

    The named rows are also attributes: ``r.y``, ``r.alpha``, ``r.ydot``,
    ``r.alphadot``, ``r.lift``, ``r.moment`` on a section (and ``r.p``, ``r.drag`` on a
    3-DoF section), ``r.coordinate("q3")`` in general.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    forces: np.ndarray
    U: float
    method: str
    dt: float
    coordinates: tuple[str, ...] = ("y", "alpha")
    force_names: tuple[str, ...] = ("L_se", "M_se")

    def __len__(self) -> int:
        return self.t.size

    def __repr__(self) -> str:
        from .._support.reprs import response

        return response(self)

    def coordinate(self, name: str) -> np.ndarray:
        """The record of coordinate ``name`` (or its rate, ``name + "dot"``)."""
        if name in self.coordinates:
            return self.q[self.coordinates.index(name)]
        if name.endswith("dot") and name[:-3] in self.coordinates:
            return self.qdot[self.coordinates.index(name[:-3])]
        raise ValueError(
            f"no coordinate {name!r} in this response; it has {', '.join(self.coordinates)}"
        )

    def force(self, name: str) -> np.ndarray:
        """The record of self-excited force ``name`` (e.g. ``"L_se"``)."""
        if name not in self.force_names:
            raise ValueError(f"no force {name!r} in this response; it has "
                             f"{', '.join(self.force_names)}")
        return self.forces[self.force_names.index(name)]

    def __getattr__(self, name):
        # y, alpha, p and their rates; lift, moment, drag (sections only)
        alias = {"lift": "L_se", "moment": "M_se", "drag": "D_se"}
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            if name in alias:
                return self.force(alias[name])
            return self.coordinate(name)
        except ValueError as err:
            raise AttributeError(str(err)) from None

    def plot(self, axes=None, **kwargs):
        """Plot the motion and forces (see :func:`indicial.plotting.plot_response`)."""
        from ..plotting import plot_response

        return plot_response(self, axes=axes, **kwargs)




def _check_section(structure) -> ModalStructure:
    """The structure as a :class:`~indicial.structure.modal.ModalStructure` (raises if it is none)."""
    return as_structure(structure)


def time_grid(t_end, dt) -> tuple[float, float, int]:
    """Check ``t_end`` and ``dt`` and return ``(t_end, dt, n_steps)``.

    The grid is ``t = k dt`` for ``k = 0 .. n_steps`` with ``n_steps = floor(t_end/dt)``,
    a quotient within ``1e-6`` below an integer counting as that integer (so that
    ``t_end = 1.0, dt = 1e-3``, where ``t_end / dt = 999.9999999999999``, gives 1000
    steps). The tolerance is absolute, in steps: the last sample never lies more than
    about ``1e-6 dt`` after ``t_end``, however long the run.

    Examples
    --------
    >>> from indicial.analysis.response import time_grid
    >>> time_grid(1.0, 1e-3)[2], time_grid(1000000.6, 1e-3)[2]
    (1000, 1000000600)
    """
    t_end = _checks.positive("t_end", t_end)
    dt = _checks.positive("dt", dt)
    if dt > t_end:
        raise ValueError(f"dt must be <= t_end = {t_end!r}, got dt = {dt!r}")
    ratio = t_end / dt
    n_steps = int(np.floor(ratio + 1e-6))
    if n_steps > 10**10:
        raise ValueError(f"t_end / dt = {ratio:.3g} steps is more than 1e10; increase dt")
    return t_end, dt, n_steps


def initial_state(x0, structure=None) -> np.ndarray:
    """Check ``x0 = (q0, qdot0)`` (a section: ``(y0, alpha0, ydot0, alphadot0)``).

    ``None`` is the structure at rest.
    """
    st = None if structure is None else as_structure(structure)
    N = 2 if st is None else st.n_coordinates
    if x0 is None:
        return np.zeros(2 * N)
    arr = _checks.finite_array("x0", x0)
    if arr.shape != (2 * N,):
        coords = ("y", "alpha") if st is None else st.coordinates
        listed = ", ".join(tuple(f"{c}(0)" for c in coords) + tuple(f"{c}dot(0)" for c in coords))
        raise ValueError(f"x0 must have {2 * N} entries ({listed}), got shape {arr.shape}")
    return arr


def check_forces(forces, n_samples: int, structure=None):
    """Check the shape ``(N, n_samples)`` of external forces; ``None`` stays ``None``.

    An ``np.memmap`` is returned as is (checked chunk by chunk later), so that very
    long records need not be loaded.
    """
    if forces is None:
        return None
    if isinstance(forces, np.ndarray) and forces.dtype.kind == "f":
        arr = forces
    else:
        arr = _checks.finite_array("forces", forces)
    st = None if structure is None else as_structure(structure)
    N = 2 if st is None else st.n_coordinates
    if arr.shape != (N, n_samples):
        what = "L_ext and M_ext" if st is None or st.force_names == ("L_se", "M_se") else \
            "one row per generalised coordinate"
        raise ValueError(
            f"forces must have shape ({N}, {n_samples}) ({what} on the time grid "
            f"t = 0, dt, ..., of {n_samples} samples), got {arr.shape}"
        )
    if not isinstance(arr, np.memmap) and not np.isfinite(arr).all():
        _checks.finite_array("forces", arr)
    return arr


