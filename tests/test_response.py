"""The recursive engine against closed forms, a plain loop and python-control.

For ``x' = A x + B f`` with ``x(0) = x0`` and aerodynamic states at rest:

* free response: ``x(t) = expm(A t) x0`` exactly;
* constant forces ``f`` (a step at ``t = 0``): the augmented system ``(x, f)`` with
  ``f' = 0`` gives ``x(t) = [expm(M t)]_{x} (x0, f)``;
* a ramp ``f = r t``: the augmented ``(x, f, r)`` with ``f' = r``, ``r' = 0``.

Every one is evaluated at each sample time directly (no stepping), and the stepped
response must equal it to 1e-9 relative (issue 3).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from indicial import presets, simulate
from indicial.analysis.response import (
    Response,
    concatenate,
    discretise,
    propagate,
    propagate_outputs,
    stream,
    time_grid,
)
from indicial.analysis.statespace import assemble

from .conftest import COUPLED, general_model

RHO = presets.RHO


CASES = [
    pytest.param(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.69, id="Fig4"),
    pytest.param(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 15.54, id="Fig5-growing"),
    pytest.param(presets.BLUFF_SECTION, presets.BLUFF_MODEL_2, 7.20, id="Fig10-two-groups"),
    pytest.param(COUPLED, general_model(), 12.0, id="general-coupled"),
]


def states(r: Response) -> np.ndarray:
    return np.vstack([r.y, r.alpha, r.ydot, r.alphadot])


def rel_error(got: np.ndarray, want: np.ndarray) -> float:
    """Largest error per sample, relative to the norm of the exact state there."""
    return float((np.linalg.norm(got - want, axis=0) / np.linalg.norm(want, axis=0)).max())


@pytest.mark.parametrize("section, model, U", CASES)
def test_free_response_equals_matrix_exponential(section, model, U):
    asm = assemble(section, model, RHO)
    A = asm.A(U)
    x0 = np.zeros(asm.n_states)
    x0[:4] = (0.002, 0.01, -0.01, 0.05)
    dt, t_end = 1e-3, 20.0
    r = simulate(section, model, U, RHO, t_end, dt, x0[:4])
    idx = np.unique(np.r_[0, 1, 2, 7, 8, 9, 63, 64, 65, np.linspace(0, r.t.size - 1, 40).astype(int)])
    exact = np.array([expm(A * (k * dt)) @ x0 for k in idx]).T
    assert rel_error(states(r)[:, idx], exact[:4]) < 1e-9
    forces = asm.C(U)[2:4] @ exact
    assert np.abs(r.lift[idx] - forces[0]).max() < 1e-9 * np.abs(forces[0]).max()
    assert np.abs(r.moment[idx] - forces[1]).max() < 1e-9 * np.abs(forces[1]).max()


def augmented(A, B, t):
    """expm of [[A, B, 0], [0, 0, I], [0, 0, 0]] t: the response to f0 + r t."""
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n:n + m], M[n:n + m, n + m:] = A, B, np.eye(m)
    return expm(M * t)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("section, model, U", CASES[::3])
def test_step_forces_equal_closed_form(section, model, U, hold):
    asm = assemble(section, model, RHO)
    A, B = asm.A(U), asm.B
    n = asm.n_states
    dt, t_end = 2e-3, 4.0
    f = np.array([3.0, -0.2])  # [N/m, N m/m] from t = 0
    r = simulate(section, model, U, RHO, t_end, dt, (0.001, 0.0, 0.0, 0.0),
                 forces=np.repeat(f[:, None], int(round(t_end / dt)) + 1, axis=1), hold=hold)
    idx = np.linspace(0, r.t.size - 1, 25).astype(int)
    z0 = np.zeros(n + 4)
    z0[0], z0[n:n + 2] = 0.001, f
    exact = np.array([(augmented(A, B, k * dt) @ z0)[:4] for k in idx]).T
    assert rel_error(states(r)[:, idx[1:]], exact[:, 1:]) < 1e-9


@pytest.mark.parametrize("section, model, U", CASES[::3])
def test_ramp_forces_with_first_order_hold_equal_closed_form(section, model, U):
    asm = assemble(section, model, RHO)
    A, B = asm.A(U), asm.B
    n = asm.n_states
    dt, t_end = 2e-3, 3.0
    t = np.arange(int(round(t_end / dt)) + 1) * dt
    rate = np.array([2.0, 0.1])  # [N/m/s, N m/m/s]
    r = simulate(section, model, U, RHO, t_end, dt, forces=rate[:, None] * t, hold="foh")
    idx = np.linspace(1, t.size - 1, 25).astype(int)
    z0 = np.zeros(n + 4)
    z0[n + 2:] = rate
    exact = np.array([(augmented(A, B, k * dt) @ z0)[:4] for k in idx]).T
    assert rel_error(states(r)[:, idx], exact) < 1e-9


def test_random_forces_equal_plain_loop_and_control():
    """Blocked recurrence = the plain loop x+ = Phi x + Gamma u, and = control.forced_response."""
    import control

    section, model, U = COUPLED, general_model(), 12.0
    dt, n = 1e-3, 3000
    rng = np.random.default_rng(3)
    forces = rng.standard_normal((2, n + 1)) * np.array([[1.0], [0.05]])
    x0 = (0.001, 0.01, 0.0, 0.0)
    r = simulate(section, model, U, RHO, n * dt, dt, x0, forces=forces)

    d = discretise(section, model, U, RHO, dt, "foh")
    x = np.zeros(d.Phi.shape[0])
    x[:4] = x0
    loop = np.empty((n + 1, x.size))
    loop[0] = x
    for k in range(n):
        loop[k + 1] = d.Phi @ loop[k] + d.Gamma @ np.r_[forces[:, k], forces[:, k + 1]]
    assert rel_error(states(r), loop[:, :4].T) < 1e-9

    asm = assemble(section, model, RHO)
    ref = control.forced_response(control.ss(asm.A(U), asm.B, asm.C(U), asm.D),
                                  np.arange(n + 1) * dt, forces, loop[0])
    out = np.asarray(ref.outputs)
    for row, got in zip(out, (r.y, r.alpha, r.lift, r.moment)):
        assert np.abs(got - row).max() <= 1e-9 * np.abs(row).max()


@pytest.mark.parametrize("n_out", [1, 2, 3, 16, 17, 18, 19, 100, 1000, 4097])
@pytest.mark.parametrize("forced", [False, True])
def test_propagate_equals_loop(n_out, forced):
    rng = np.random.default_rng(n_out)
    n, m = 5, 3
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    Phi = 0.999 * Q @ np.diag(rng.uniform(0.9, 1.0, n)) @ Q.T + 0.01 * rng.standard_normal((n, n))
    G = rng.standard_normal((n, m))
    u = rng.standard_normal((max(n_out - 1, 0), m)) if forced else None
    x0 = rng.standard_normal(n)
    got = propagate(Phi, x0, n_out, G if forced else None, u)
    want = np.empty((n_out, n))
    want[0] = x0
    for k in range(n_out - 1):
        want[k + 1] = Phi @ want[k] + (G @ u[k] if forced else 0.0)
    assert got.shape == (n_out, n)
    assert np.abs(got - want).max() <= 1e-12 * max(1.0, np.abs(want).max())
    if n_out >= 2:  # outputs of samples 0 .. n_out-2 and the state after them
        rows = rng.standard_normal((3, n))
        Y, x_end = propagate_outputs(Phi, x0, n_out - 1, rows, G if forced else None,
                                     u[:n_out - 1] if forced else None)
        scale = max(1.0, np.abs(want).max())
        assert np.abs(Y - want[:-1] @ rows.T).max() <= 1e-12 * scale * np.abs(rows).sum(1).max()
        assert np.abs(x_end - want[-1]).max() <= 1e-12 * scale


def test_stream_and_keep_every_give_the_same_record():
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    rng = np.random.default_rng(7)
    n = 5000
    forces = rng.standard_normal((2, n + 1))
    args = (s, m, 15.54, RHO, n * 1e-3, 1e-3, (0.0, 0.01, 0.0, 0.0))
    full = simulate(*args, forces=forces)
    pieces = list(stream(*args, forces, chunk=777))
    assert len(pieces) > 5 and sum(len(p) for p in pieces) == n + 1
    joined = concatenate(pieces)
    for name in ("t", "y", "alpha", "ydot", "alphadot", "lift", "moment"):
        assert np.allclose(getattr(joined, name), getattr(full, name), rtol=0, atol=1e-13 *
                           np.abs(getattr(full, name)).max())
    thin = simulate(*args, forces=forces, keep_every=7)
    assert thin.dt == pytest.approx(7e-3)
    np.testing.assert_allclose(thin.t, full.t[::7])
    np.testing.assert_allclose(thin.alpha, full.alpha[::7], rtol=0, atol=1e-13)
    np.testing.assert_allclose(thin.lift, full.lift[::7], rtol=0,
                               atol=1e-12 * np.abs(full.lift).max())


def test_memmap_forces_are_read_chunk_by_chunk(tmp_path):
    s, m = presets.BLUFF_SECTION, presets.BLUFF_MODEL_1
    n = 3000
    mm = np.lib.format.open_memmap(tmp_path / "f.npy", mode="w+", shape=(2, n + 1))
    mm[:] = np.random.default_rng(1).standard_normal((2, n + 1))
    mm.flush()
    f = np.load(tmp_path / "f.npy", mmap_mode="r")
    a = simulate(s, m, 4.0, RHO, n * 1e-3, 1e-3, forces=f)
    b = simulate(s, m, 4.0, RHO, n * 1e-3, 1e-3, forces=np.array(f))
    np.testing.assert_array_equal(a.alpha, b.alpha)


def test_time_grid_and_response_fields():
    r = simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 10.0, RHO, 1.0,
                 1e-3, (0.0, 0.01, 0.0, 0.0))
    assert r.t.size == 1001 and r.t[-1] == pytest.approx(1.0)
    assert r.method == "recursive" and r.U == 10.0 and r.dt == 1e-3
    assert r.alpha[0] == 0.01 and r.y[0] == 0.0
    # released at rest aerodynamically: the lift at t = 0 is the instantaneous part only,
    # q B CL' Phi_La(0) alpha0 (paper Eq. 9 at s = 0)
    q = 0.5 * RHO * 10.0**2
    mdl = presets.STREAMLINED_MODEL
    assert r.lift[0] == pytest.approx(q * 0.375 * mdl.CL_slope * mdl.lift_torsion.initial * 0.01)


def test_time_grid_snaps_to_t_end_but_never_overshoots_it():
    """Review 1 item 11: a relative tolerance of 1e-9 is a whole step at 1e9 steps.

    1000000.6 s at 1 ms is 1000000600 steps exactly (the old rule gave 1000000601, a
    last sample 1 ms after t_end); t_end / dt rounded just below an integer still
    snaps to it (1.0 / 1e-3 = 999.9999999999999 in floating point).
    """
    assert time_grid(1000000.6, 1e-3)[2] == 1000000600
    assert time_grid(1.0, 1e-3)[2] == 1000
    assert time_grid(0.3, 0.1)[2] == 3  # 0.3 / 0.1 = 2.9999999999999996
    assert time_grid(0.35, 0.1)[2] == 3


@settings(max_examples=200, deadline=None)
@given(dt=st.floats(1e-5, 1.0), ratio=st.floats(1.0, 1e8))
def test_time_grid_property(dt, ratio):
    """The last sample n dt lies in (t_end - dt, t_end + 2e-6 dt], in exact arithmetic."""
    t_end = dt * ratio
    n = time_grid(t_end, dt)[2]
    last, T, h = Fraction(n) * Fraction(dt), Fraction(t_end), Fraction(dt)
    assert last <= T + Fraction(2, 10**6) * h
    assert last + h > T


def test_plot_delegates_to_plotting():
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    import matplotlib.pyplot as plt

    r = simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 10.0, RHO, 0.5,
                 1e-3, (0.0, 0.01, 0.0, 0.0))
    axes = r.plot()
    assert len(np.ravel(axes)) == 2
    plt.close("all")


S, M = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL


@pytest.mark.parametrize("kwargs, match", [
    (dict(t_end=0.0), "t_end must be > 0"),
    (dict(t_end=float("nan")), "t_end must be finite"),
    (dict(dt=-1e-3), "dt must be > 0"),
    (dict(dt=2.0), "dt must be <= t_end"),
    (dict(x0=(0.0, 0.1)), r"x0 must have 4 entries"),
    (dict(x0=(0.0, np.inf, 0.0, 0.0)), "x0 must be finite"),
    (dict(forces=np.zeros((2, 10))), r"forces must have shape \(2, 1001\)"),
    (dict(forces=np.full((2, 1001), np.nan)), "forces must be finite"),
    (dict(method="rk4"), "method must be one of 'recursive', 'history'"),
    (dict(hold="linear"), "hold must be one of 'zoh', 'foh'"),
    (dict(keep_every=0), "keep_every must be >= 1, got 0"),
    (dict(keep_every=None), "keep_every must be an integer, got None"),  # review 1 item 9
    (dict(keep_every=float("nan")), "keep_every must be an integer, got nan"),
    (dict(keep_every=2.5), "keep_every must be an integer, got 2.5"),
    (dict(window=1.0), "apply to method='history' only"),
    (dict(method="history", keep_every=2), "apply to method='recursive' only"),
    (dict(U=0.0), "U must be > 0"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    args = dict(structure=S, model=M, U=10.0, rho=RHO, t_end=1.0, dt=1e-3)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        simulate(**args)


def test_bad_chunk_and_model():
    with pytest.raises(ValueError, match="chunk must be >= 16, got 4"):
        stream(S, M, 10.0, RHO, 1.0, 1e-3, chunk=4)
    for bad in (None, float("nan"), 20.5):  # review 1 item 9: not a TypeError or truncation
        with pytest.raises(ValueError, match=f"chunk must be an integer, got {bad}"):
            stream(S, M, 10.0, RHO, 1.0, 1e-3, chunk=bad)
    with pytest.raises(ValueError, match="model must be an IndicialModel or a LoadModel"):
        simulate(S, "flat plate", 10.0, RHO, 1.0, 1e-3)
    with pytest.raises(ValueError, match="structure must be a Section"):
        simulate(None, M, 10.0, RHO, 1.0, 1e-3)


def test_streaming_memory_does_not_grow_with_length():
    """Peak traced memory of a streamed run (chunks reduced on the fly) is the same for
    2*10^4 and 2*10^5 steps: bounded by the chunk, not the length."""
    import tracemalloc

    def peak(n):
        tracemalloc.start()
        try:
            top = 0.0
            for piece in stream(S, M, 11.69, RHO, n * 1e-3, 1e-3, (0.0, 0.01, 0.0, 0.0),
                                chunk=4096):
                top = max(top, float(np.abs(piece.alpha).max()))
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    small, large = peak(20000), peak(200000)
    assert large < 1.2 * small
    assert large < 20000 * 8 * 8  # far less than one record of the states
