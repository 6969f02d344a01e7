"""Every fast path of the recursive engine equals the dense one (1e-9 relative).

The modal propagation (diagonal recursion in eigen-coordinates, used from
``MODAL_MIN`` states on), the factored block-start recursion, the preallocated record
and the flushing of subnormal tails, each against the plain or dense computation.
"""

from __future__ import annotations

import numpy as np
import pytest

from indicial import presets
from indicial.analysis import response
from indicial.analysis.response import (
    DenseFallbackWarning,
    _recur,
    discretise,
    propagate,
    propagate_outputs,
    simulate,
    stream,
    concatenate,
)
from indicial.structure.modal import ModalStructure

RHO = 1.25


def bridge(n_modes: int, span: float = 10.0) -> ModalStructure:
    """Heave and torsion sine modes with the streamlined section's properties (4 states
    per mode with its model): the section's flutter, ``N / 2`` times over."""
    sec = presets.STREAMLINED_SECTION
    x = np.linspace(0.0, span, 101)
    shapes = np.zeros((n_modes, 3, x.size))
    f, mass = [], []
    for j in range(n_modes):
        k = j // 2 + 1
        shapes[j, 1 + j % 2] = np.sin(k * np.pi * x / span)
        f.append((sec.f_heave if j % 2 == 0 else sec.f_torsion) * (1 + 0.15 * (k - 1)))
        mass.append((sec.m if j % 2 == 0 else sec.I) * span / 2)
    return ModalStructure.from_modes(x, shapes, f, 0.003, mass, sec.B)


def rel(a, b) -> float:
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def random_phi(n, seed, radius=0.999):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    lam = np.linalg.eigvals(A)
    return radius * A / np.abs(lam).max(), rng


def plain(Phi, x0, steps, G=None, u=None):
    X = np.empty((steps + 1, Phi.shape[0]))
    X[0] = x0
    for k in range(steps):
        X[k + 1] = Phi @ X[k] + (0.0 if u is None else G @ u[k])
    return X


@pytest.mark.parametrize("count", [0, 1, 15, 16, 17, 130, 1000, 4099])
@pytest.mark.parametrize("forced", [False, True])
def test_factored_recursion_equals_the_loop(count, forced):
    Phi, rng = random_phi(6, count)
    e = rng.standard_normal((count, 6)) if forced else None
    x0 = rng.standard_normal(6)
    got = _recur(Phi, x0, e, count, 8)
    want = plain(Phi, x0, count, np.eye(6), e)
    assert got.shape == want.shape
    assert rel(got, want) < 1e-12


@pytest.mark.parametrize("steps", [5, 40, 2047, 2048, 2049, 7000])
@pytest.mark.parametrize("forced", [False, True])
def test_modal_outputs_equal_dense(steps, forced):
    n, m = 50, 3
    Phi, rng = random_phi(n, steps)
    G = rng.standard_normal((n, m))
    u = rng.standard_normal((steps, m)) if forced else None
    rows = rng.standard_normal((4, n))
    x0 = rng.standard_normal(n)
    Yd, xd = propagate_outputs(Phi, x0, steps, rows, G if forced else None, u, modal=False)
    Ym, xm = propagate_outputs(Phi, x0, steps, rows, G if forced else None, u, modal=True)
    X = plain(Phi, x0, steps, G, u)
    assert rel(Yd, X[:-1] @ rows.T) < 1e-10 and rel(xd, X[-1]) < 1e-10
    assert rel(Ym, Yd) < 1e-9 and rel(xm, xd) < 1e-9


def test_ill_conditioned_basis_falls_back_to_dense_and_says_so():
    n = 45
    Phi = 0.99 * np.eye(n) + np.diag(np.full(n - 1, 1e-3), 1)  # one Jordan block
    rng = np.random.default_rng(3)
    rows, x0 = rng.standard_normal((2, n)), rng.standard_normal(n)
    with pytest.warns(DenseFallbackWarning, match="dense form is used"):
        Ym, xm = propagate_outputs(Phi, x0, 300, rows, modal=True)
    X = plain(Phi, x0, 300)
    assert rel(Ym, X[:-1] @ rows.T) < 1e-12 and rel(xm, X[-1]) < 1e-12


@pytest.fixture(scope="module")
def bridge_case():
    st = bridge(11)  # 44 states
    d = discretise(st, presets.STREAMLINED_MODEL, 20.0, RHO, 1e-3)
    assert d.Phi.shape == (44, 44)
    return st, d


@pytest.mark.parametrize("hold", ["foh", "zoh"])
@pytest.mark.parametrize("keep", [1, 3])
def test_modal_engine_equals_dense_on_a_44_state_bridge(bridge_case, monkeypatch, hold, keep):
    st, _ = bridge_case
    n = 6000
    rng = np.random.default_rng(5)
    forces = 1e4 * rng.standard_normal((11, n + 1))
    x0 = np.zeros(22)
    x0[0], x0[12] = 0.01, 0.02
    args = (st, presets.STREAMLINED_MODEL, 20.0, RHO, n * 1e-3, 1e-3, x0)
    fast = simulate(*args, forces=forces, hold=hold, keep_every=keep)
    monkeypatch.setattr(response, "MODAL_MIN", 10**9)
    dense = simulate(*args, forces=forces, hold=hold, keep_every=keep)
    for name in ("q", "qdot", "forces"):
        assert rel(getattr(fast, name), getattr(dense, name)) < 1e-9, name
    np.testing.assert_array_equal(fast.t, dense.t)
    free_fast = simulate(*args)
    monkeypatch.setattr(response, "MODAL_MIN", 1)
    free_modal_small = simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.0,
                                RHO, 3.0, 1e-3, (0.0, 0.01, 0.0, 0.0))
    monkeypatch.setattr(response, "MODAL_MIN", 10**9)
    free_dense = simulate(*args)
    section_dense = simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.0,
                             RHO, 3.0, 1e-3, (0.0, 0.01, 0.0, 0.0))
    assert rel(free_fast.q, free_dense.q) < 1e-9
    assert rel(free_modal_small.forces, section_dense.forces) < 1e-9


def test_record_equals_the_streamed_pieces(bridge_case):
    st, _ = bridge_case
    n = 5000
    forces = np.random.default_rng(2).standard_normal((11, n + 1))
    args = (st, presets.STREAMLINED_MODEL, 20.0, RHO, n * 1e-3, 1e-3, None, forces)
    whole = simulate(*args[:6], forces=forces)
    joined = concatenate(list(stream(*args, chunk=999)))
    for name in ("t", "q", "qdot", "forces"):
        assert rel(getattr(joined, name), getattr(whole, name)) < 1e-12


def test_propagate_with_identity_input_equals_the_loop():
    Phi, rng = random_phi(7, 1)
    u = rng.standard_normal((500, 7))
    x0 = rng.standard_normal(7)
    assert rel(propagate(Phi, x0, 501, None, u), plain(Phi, x0, 500, np.eye(7), u)) < 1e-12


@pytest.mark.parametrize("modal", [False, True])
def test_subnormal_tails_are_flushed_to_zero(modal):
    """A decay through the subnormal range ends in exact zeros: no lasting subnormal tail.

    Within one piece a fast decay passes through the subnormal range in a few dozen
    steps; the carried state is flushed below 1e-250 between pieces (speed itself is
    measured by the benchmark, never here)."""
    n = 42
    rng = np.random.default_rng(9)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    Phi = Q @ np.diag(np.linspace(0.5, 0.6, n)) @ Q.T
    rows = rng.standard_normal((3, n))
    Y, x_end = propagate_outputs(Phi, rng.standard_normal(n), 5000, rows, modal=modal)
    tiny = np.finfo(float).tiny
    assert np.isfinite(Y).all()
    subnormal = (Y != 0) & (np.abs(Y) < tiny)
    assert subnormal.mean() < 0.02
    assert (Y[-100:] == 0).all() and (x_end == 0).all()


# --------------------------------------------------------------------------- flutter onset


@pytest.mark.parametrize("track", [True, False])
def test_continued_onset_equals_the_dense_sweep(bridge_case, monkeypatch, track):
    from indicial import flutter_onset
    from indicial.analysis import continuation as _continuation

    st, _ = bridge_case
    calls = []
    real = _continuation.onset
    monkeypatch.setattr(_continuation, "onset",
                        lambda *a: calls.append(1) or real(*a))
    fast = flutter_onset(st, presets.STREAMLINED_MODEL, RHO, track=track)
    assert calls and fast.found  # the continuation answered (no fall-back)
    monkeypatch.setattr(_continuation, "MIN_STATES", 10**9)
    dense = flutter_onset(st, presets.STREAMLINED_MODEL, RHO, track=track)
    assert fast.U == pytest.approx(dense.U, rel=1e-6)
    assert fast.f == pytest.approx(dense.f, rel=1e-6)
    assert fast.kind == dense.kind and fast.branch == dense.branch
    assert np.allclose(fast.participation, dense.participation, atol=1e-6)
    if track:  # the sweep: the followed branches on the grid, up to 1.5 times the onset
        both = np.isfinite(fast.sweep.damping) & np.isfinite(dense.sweep.damping)
        near = both & (fast.sweep.U[None, :] < fast.U)
        assert near.sum() > 10
        assert np.abs(fast.sweep.frequency - dense.sweep.frequency)[near].max() < 0.05


def test_structured_eigenproblem_has_the_dense_eigenvalues(bridge_case):
    from indicial.analysis.continuation import Structured
    from indicial.analysis.statespace import assemble

    st, _ = bridge_case
    asm = assemble(st, presets.STREAMLINED_MODEL, RHO)
    sp = Structured(asm)
    assert sp.ok
    lam = np.linalg.eigvals(asm.A(12.0))
    parts = sp.parts(12.0)
    rng = np.random.default_rng(0)
    for target in lam[lam.imag > 1.0][:6]:
        got = sp.newton(parts, target * (1 + 1e-4), rng.standard_normal(11) + 0j)
        assert got is not None
        assert abs(got[0] - target) < 1e-9 * abs(target)


def test_a_failed_continuation_falls_back_to_the_dense_sweep(bridge_case, monkeypatch):
    from indicial import flutter_onset
    from indicial.analysis import continuation as _continuation

    st, _ = bridge_case
    monkeypatch.setattr(_continuation, "onset", lambda *a: None)
    r = flutter_onset(st, presets.STREAMLINED_MODEL, RHO, track=False)
    assert r.found and r.U == pytest.approx(15.2726366, rel=1e-6)
