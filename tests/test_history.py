"""The paper's full-history solver against the exact recursive engine.

The two are independent: the history solver evaluates paper Eq. 9 (in time) with
rectangular-rule convolutions over the stored motion; the recursive engine steps the
state-space model exactly. With the rectangular rule the difference must shrink in
proportion to ``dt`` (issue 3), whatever the integrator (RK4, Newmark-beta with
``gamma = 1/2`` and ``beta = 1/6, 1/4``, paper Sec. 5).
"""

from __future__ import annotations

import numpy as np
import pytest

from indicial import (
    IndicialFunction,
    LoadModel,
    LoadTerm,
    presets,
    simulate,
    thin_airfoil,
)
from indicial.analysis.history import simulate_history
from indicial.analysis.postprocess import decay_rate, dominant_frequencies, psd
from indicial.analysis.statespace import assemble
from indicial.structure.modal import ModalStructure, Section3

from .conftest import COUPLED, general_model

RHO = presets.RHO
SCHEMES = [("rk4", None), ("newmark", 1.0 / 6.0), ("newmark", 0.25)]


def difference(section, model, U, t_end, dt, x0, **kw) -> float:
    h = simulate_history(section, model, U, RHO, t_end, dt, x0, **kw)
    r = simulate(section, model, U, RHO, t_end, dt, x0)
    return float(max(np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max(),
                     np.abs(h.y - r.y).max() / np.abs(r.y).max(),
                     np.abs(h.lift - r.lift).max() / np.abs(r.lift).max()))


@pytest.mark.parametrize("integrator, beta", SCHEMES)
def test_first_order_convergence_to_the_recursive_engine(integrator, beta):
    """B/D = 12.5 at 11.69 m/s (paper Fig. 4), a short run of 0.2 s."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    x0 = (0.001, 0.01, 0.0, 0.0)
    dts = [1e-3, 5e-4, 2.5e-4, 1.25e-4]
    err = [difference(s, m, 11.69, 0.2, dt, x0, integrator=integrator, beta=beta) for dt in dts]
    ratios = np.array(err[:-1]) / np.array(err[1:])
    assert np.all((ratios > 1.7) & (ratios < 2.3)), ratios  # first order: 2 per halving
    assert err[-1] < 0.01  # below 1 % of the peak at dt = 0.125 ms


@pytest.mark.parametrize("integrator, beta", SCHEMES)
def test_general_load_model_with_added_mass_and_coupled_mass(integrator, beta):
    """All three inputs, direct and rate terms, x_alpha != 0: same first-order agreement."""
    x0 = (0.002, 0.01, 0.0, 0.1)
    err = [difference(COUPLED, general_model(), 12.0, 0.2, dt, x0, integrator=integrator,
                      beta=beta) for dt in (4e-4, 2e-4, 1e-4)]
    ratios = np.array(err[:-1]) / np.array(err[1:])
    assert np.all((ratios > 1.7) & (ratios < 2.3)), ratios
    assert err[-1] < 0.002


def test_forced_response_converges_too():
    s, m = presets.BLUFF_SECTION, presets.BLUFF_MODEL_2
    t_end = 0.3
    errs = []
    for dt in (4e-4, 2e-4, 1e-4):
        n = int(round(t_end / dt))
        t = np.arange(n + 1) * dt
        forces = np.vstack([np.sin(2 * np.pi * 5.0 * t), 0.02 * np.cos(2 * np.pi * 7.0 * t)])
        h = simulate_history(s, m, 6.0, RHO, t_end, dt, forces=forces)
        r = simulate(s, m, 6.0, RHO, t_end, dt, forces=forces)
        errs.append(np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max())
    assert errs[0] / errs[1] > 1.7 and errs[1] / errs[2] > 1.7
    assert errs[-1] < 0.01


def test_fading_memory_window():
    """A window longer than the run is the full history; one longer than the slowest
    kernel's memory (b = 0.6636 half-chords: e^-20 after 0.49 s at 11.69 m/s) changes
    nothing visible; a window of a few steps changes the answer."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    args = (s, m, 11.69, RHO, 1.5, 1e-3, (0.0, 0.01, 0.0, 0.0))
    full = simulate_history(*args)
    same = simulate_history(*args, window=10.0)
    np.testing.assert_array_equal(full.alpha, same.alpha)
    faded = simulate_history(*args, window=0.5)
    assert np.abs(faded.alpha - full.alpha).max() < 1e-7 * np.abs(full.alpha).max()
    short = simulate_history(*args, window=0.005)
    assert np.abs(short.alpha - full.alpha).max() > 0.05 * np.abs(full.alpha).max()


def test_paper_fig4_frequencies_from_the_papers_own_method():
    """Paper Sec. 6: RK4 with full-history convolutions at dt = 1 ms gave 5.98 and
    7.81 Hz at 11.69 m/s, where the eigenvalues give 6.02 and 7.77 Hz (model.md).
    The same method here gives the torsion frequency 7.81 Hz, the shift being the
    rectangular rule's first-order error; halving dt moves it back towards 7.77."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    x0 = (0.01, 0.01, 0.0, 0.0)
    h = simulate_history(s, m, 11.69, RHO, 16.384, 1e-3, x0, window=2.0)
    f_alpha = dominant_frequencies(psd(h.alpha, h.dt), 1, f_min=1.0)[0]
    f_y = dominant_frequencies(psd(h.y, h.dt), 1, f_min=1.0)[0]
    assert f_alpha == pytest.approx(7.81, rel=0.003)
    assert f_y == pytest.approx(5.98, rel=0.01)
    h2 = simulate_history(s, m, 11.69, RHO, 16.384, 5e-4, x0, window=2.0)
    f2 = dominant_frequencies(psd(h2.alpha, h2.dt), 1, f_min=1.0)[0]
    assert abs(f2 - 7.773) < 0.6 * abs(f_alpha - 7.773)


def test_paper_fig10_bluff_section_at_7_20():
    """Paper Fig. 10: at 7.20 m/s the one-group model (Tables 6-7) diverges strongly,
    the two-group model (Tables 8-9) is close to neutral torsional flutter. With the
    paper's solver and dt = 1 ms; Richardson extrapolation of the first-order
    error lands on the eigenvalue's damping ratio."""
    s = presets.BLUFF_SECTION
    x0 = (0.01 * s.b, 0.01, 0.0, 0.0)

    def zeta(model, dt):
        h = simulate_history(s, model, 7.20, RHO, 10.0, dt, x0)
        return decay_rate(h.t, h.alpha).damping_ratio

    assert zeta(presets.BLUFF_MODEL_1, 1e-3) < -0.005
    z1, z2 = zeta(presets.BLUFF_MODEL_2, 1e-3), zeta(presets.BLUFF_MODEL_2, 5e-4)
    assert abs(z1) < 0.002 and abs(z2) < 0.001
    lam = np.linalg.eigvals(assemble(s, presets.BLUFF_MODEL_2, RHO).A(7.20))
    lam = lam[np.argmax(lam.real)]
    assert 2 * z2 - z1 == pytest.approx(-lam.real / abs(lam), abs=1e-4)


S, M = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL


@pytest.mark.parametrize("kwargs, match", [
    (dict(integrator="euler"), "integrator must be one of 'rk4', 'newmark'"),
    (dict(integrator="newmark", beta=0.6), r"beta must lie in \[0, 0.5\]"),
    (dict(integrator="rk4", beta=0.25), "beta applies to integrator='newmark' only"),
    (dict(window=1e-4), "window must be >= dt"),
    (dict(window=-1.0), "window must be > 0"),
    (dict(t_end=-1.0), "t_end must be > 0"),
    (dict(x0=(1.0,)), "x0 must have 4 entries"),
    (dict(forces=np.zeros((3, 101))), r"forces must have shape \(2, 101\)"),
])
def test_bad_input(kwargs, match):
    args = dict(structure=S, model=M, U=10.0, rho=RHO, t_end=0.1, dt=1e-3)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        simulate_history(**args)


def test_simulate_dispatches_to_history():
    r = simulate(S, M, 10.0, RHO, 0.1, 1e-3, (0.0, 0.01, 0.0, 0.0), method="history",
                 integrator="newmark", beta=1 / 6, window=0.05)
    h = simulate_history(S, M, 10.0, RHO, 0.1, 1e-3, (0.0, 0.01, 0.0, 0.0),
                         integrator="newmark", beta=1 / 6, window=0.05)
    assert r.method == "history/newmark"
    np.testing.assert_array_equal(r.alpha, h.alpha)


def test_elastic_axis_of_the_model_must_be_the_sections():
    """Review 1 item 3: the history solver checks the model's elastic axis like the
    recursive engine does (a thin-airfoil model about a = -0.3 on a section with a = 0)."""
    assert S.a == 0.0
    model = thin_airfoil(a=-0.3)
    for method in ("recursive", "history"):
        with pytest.raises(ValueError, match="elastic axis a = -0.3"):
            simulate(S, model, 10.0, RHO, 0.01, 1e-3, method=method)
    with pytest.raises(ValueError, match="elastic axis a = -0.3"):
        simulate_history(S, model, 10.0, RHO, 0.01, 1e-3)
    simulate_history(S, thin_airfoil(a=S.a), 10.0, RHO, 0.01, 1e-3, x0=(0.0, 0.01, 0.0, 0.0))  # runs


# --------------------------------------------------------------------------- structures


def three_component_model(seed: int = 3) -> LoadModel:
    """A term on every (force, input) pair, random groups, direct and rate coefficients."""
    rng = np.random.default_rng(seed)
    scale = {"lift": 5.0, "moment": 1.0, "drag": 0.5}
    terms = []
    for force in ("lift", "moment", "drag"):
        for inp in ("heave_velocity", "torsion", "torsion_velocity", "lateral_velocity"):
            groups = [(rng.uniform(0.1, 0.5), rng.uniform(0.1, 3.0))
                      for _ in range(rng.integers(1, 3))]
            terms.append(LoadTerm(force, inp, scale[force] * rng.uniform(-1.0, 1.0),
                                  IndicialFunction(groups)))
    return LoadModel(terms=terms, direct=0.3 * rng.uniform(-1.0, 1.0, (3, 4)),
                     rate=0.05 * rng.uniform(-1.0, 1.0, (3, 4)), name="random three-component")


def differences(structure, model, U, t_end, dts, x0, forcing=None, **kw) -> np.ndarray:
    """Largest difference from the recursive engine over every coordinate and force,
    each relative to its own peak, at each time step."""
    out = []
    for dt in dts:
        t = np.arange(int(round(t_end / dt)) + 1) * dt
        f = None if forcing is None else forcing(t)
        h = simulate_history(structure, model, U, RHO, t_end, dt, x0, f, **kw)
        r = simulate(structure, model, U, RHO, t_end, dt, x0, method="recursive", forces=f)
        assert h.coordinates == r.coordinates and h.force_names == r.force_names
        dq = np.abs(h.q - r.q).max(axis=1) / np.abs(r.q).max(axis=1)
        dF = np.abs(h.forces - r.forces).max(axis=1) / np.abs(r.forces).max(axis=1)
        out.append(max(dq.max(), dF.max()))
    return np.array(out)


@pytest.mark.parametrize("integrator, beta", SCHEMES)
def test_section3_with_drag_and_lateral_input_converges(integrator, beta):
    """A 3-DoF section under a model with drag and lateral-velocity terms, external
    drag, lift and moment: first-order agreement on p, y, alpha and D, L, M."""
    s3 = Section3(m=3.81, I=0.037, f_lateral=4.0, f_heave=5.87, f_torsion=8.30,
                  zeta_lateral=0.003, zeta_heave=0.0018, zeta_torsion=0.0028, B=0.375)
    model = three_component_model()
    assert model.is_three_component

    def forcing(t):
        return np.vstack([0.5 * np.sin(2 * np.pi * 3.0 * t), np.sin(2 * np.pi * 5.0 * t),
                          0.02 * np.cos(2 * np.pi * 7.0 * t)])

    err = differences(s3, model, 12.0, 0.2, (4e-4, 2e-4, 1e-4),
                      (0.002, 0.001, 0.01, 0.0, 0.0, 0.1), forcing,
                      integrator=integrator, beta=beta)
    ratios = err[:-1] / err[1:]
    assert np.all((ratios > 1.8) & (ratios < 2.2)), (err, ratios)
    assert err[-1] < 0.005
    h = simulate_history(s3, model, 12.0, RHO, 0.01, 1e-3, (0.0, 0.0, 0.01, 0.0, 0.0, 0.0))
    assert h.coordinates == ("p", "y", "alpha") and h.drag.shape == h.p.shape == (11,)


def sine_mode_bridge() -> ModalStructure:
    """Three sine modes on a 100 m span (21 nodes): heave, torsion coupled with heave,
    lateral with a little torsion; library convention (p downwind, y down, alpha nose-up)."""
    x = np.linspace(0.0, 100.0, 21)
    s1, s2, z = np.sin(np.pi * x / 100.0), np.sin(2 * np.pi * x / 100.0), np.zeros(x.size)
    shapes = np.array([
        [0.2 * s1, s1, z],  # heave (and some lateral)
        [z, 0.3 * s2, 0.05 * s1],  # torsion coupled with heave
        [s1, z, 0.01 * s2],  # lateral
    ])
    return ModalStructure.from_modes(x, shapes, [0.25, 0.45, 0.15], 0.005,
                                     [5e5, 6e5, 5e5], B=20.0)


@pytest.mark.parametrize("integrator, beta", SCHEMES)
def test_modal_structure_converges(integrator, beta):
    """Generalised coordinates of a bridge: the same first-order agreement on q and Q."""
    bridge = sine_mode_bridge()
    assert bridge.uses_lateral and np.any(bridge.modal_integral(1, 2))  # heave-torsion coupling

    def forcing(t):
        return np.vstack([1e4 * np.sin(2 * np.pi * 0.3 * t), np.zeros(t.size),
                          2e3 * np.cos(2 * np.pi * 0.2 * t)])

    err = differences(bridge, three_component_model(), 30.0, 4.0, (8e-3, 4e-3, 2e-3),
                      (0.05, 0.02, 0.05, 0.0, 0.0, 0.0), forcing,
                      integrator=integrator, beta=beta)
    ratios = err[:-1] / err[1:]
    assert np.all((ratios > 1.8) & (ratios < 2.2)), (err, ratios)
    assert err[-1] < 0.005


def test_structure_without_memory_is_the_quasi_steady_model():
    """Only direct and rate coefficients (no kernels): nothing to convolve, and the
    history solver is then as exact as its integrator (RK4: fourth order)."""
    bridge = sine_mode_bridge()
    model = LoadModel(direct=0.3 * np.ones((3, 4)), rate=0.01 * np.ones((3, 4)))
    x0 = (0.05, 0.02, 0.05, 0.0, 0.0, 0.0)
    h = simulate_history(bridge, model, 30.0, RHO, 2.0, 1e-2, x0)
    r = simulate(bridge, model, 30.0, RHO, 2.0, 1e-2, x0)
    assert np.abs(h.q - r.q).max() < 1e-6 * np.abs(r.q).max()
    assert h.coordinates == ("q1", "q2", "q3") and h.force_names == ("Q1", "Q2", "Q3")
