"""The one engine on modal structures: a section is its one-strip case.

Independent references: the multimode p-k analysis with a model's own implied flutter
derivatives (frequency domain) against the state-space eigenvalues (time domain);
closed-form modal integrals; uncoupled modes, whose branches are 1-DoF systems solved
on their own.
"""

import numpy as np
import pytest

from indicial import (
    IndicialFunction,
    IndicialModel,
    LoadModel,
    LoadTerm,
    eigen_flutter,
    flutter_onset,
    presets,
    simulate,
    state_space,
)
from indicial.aero.loads import FORCES, INPUTS
from indicial.analysis.statespace import assemble
from indicial.structure.modal import ModalStructure, Section3, as_structure, span_weights

RHO = 1.25


def _uniform_deck(section, L=100.0, n_nodes=11):
    """A deck of length L moving as a rigid section: heave and torsion 'modes' equal to
    one along the span, modal masses m L and I L. Per unit length it is the section."""
    x = np.linspace(0.0, L, n_nodes)
    shapes = np.zeros((2, 3, n_nodes))
    shapes[0, 1] = 1.0
    shapes[1, 2] = 1.0
    return ModalStructure.from_modes(
        x, shapes, [section.f_heave, section.f_torsion],
        [section.zeta_heave, section.zeta_torsion], [section.m * L, section.I * L], section.B,
        names=("heave", "torsion"),
    )


def _random_three_component_model(rng):
    terms = []
    for force in FORCES:
        for inp in INPUTS:
            n = int(rng.integers(1, 3))
            fn = IndicialFunction(
                [(rng.uniform(-0.5, 0.5), rng.uniform(0.1, 3.0)) for _ in range(n)],
                a0=rng.uniform(0.5, 1.5),
            )
            scale = 0.3 if "drag" in (force,) or inp == "lateral_velocity" else 1.0
            terms.append(LoadTerm(force, inp, scale * rng.uniform(-3, 3), fn))
    return LoadModel(terms, direct=0.2 * rng.uniform(-1, 1, (3, 4)),
                     rate=0.05 * rng.uniform(-1, 1, (3, 4)))


def _random_bridge(rng, n_modes=4, n_nodes=31, L=600.0, B=20.0):
    """Sine modes on a simply supported span, each with its own mix of lateral,
    vertical and torsional motion (library convention)."""
    x = np.linspace(0.0, L, n_nodes)
    shapes = np.zeros((n_modes, 3, n_nodes))
    for j in range(n_modes):
        s = np.sin((j // 2 + 1) * np.pi * x / L)
        mix = rng.uniform(-1, 1, 3) * np.array([0.3, 1.0, 0.05])
        shapes[j] = mix[:, None] * s
    f = np.sort(rng.uniform(0.1, 0.5, n_modes))
    m = rng.uniform(5e6, 2e7, n_modes)
    return ModalStructure.from_modes(x, shapes, f, 0.005, m, B)


def test_section_through_the_modal_path_is_the_section():
    """A Section and the uniform deck that is the same section along 100 m: per unit
    length the same equations, so A(U) has the same eigenvalues (to round-off) and the
    onsets agree to the root finder's tolerance."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    deck = _uniform_deck(s)
    for U in (5.0, 12.0, 20.0):
        a = np.sort_complex(np.linalg.eigvals(assemble(s, m, RHO).A(U)))
        b = np.sort_complex(np.linalg.eigvals(assemble(deck, m, RHO).A(U)))
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(a).max())
    r_s = flutter_onset(s, m, RHO, rtol=1e-10)
    r_d = flutter_onset(deck, m, RHO, rtol=1e-10)
    assert r_d.U == pytest.approx(r_s.U, rel=1e-9)
    assert r_d.f == pytest.approx(r_s.f, rel=1e-9)
    assert r_s.branch == r_d.branch == "torsion"


def test_section_time_response_through_the_modal_path():
    """The deck released with the section's initial state: q equals (y, alpha) and the
    generalised forces are L times the section's (with the lift's sign)."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    L = 100.0
    deck = _uniform_deck(s, L)
    x0 = (0.001, 0.01, 0.0, 0.0)
    r = simulate(s, m, 11.69, RHO, 1.0, 1e-3, x0=x0)
    d = simulate(deck, m, 11.69, RHO, 1.0, 1e-3, x0=x0)
    assert np.allclose(d.q, r.q, rtol=0, atol=1e-10 * np.abs(r.q).max())
    assert np.allclose(d.forces[0], -L * r.lift, rtol=1e-9, atol=1e-9 * np.abs(r.lift).max() * L)
    assert np.allclose(d.forces[1], L * r.moment, rtol=1e-9,
                       atol=1e-9 * np.abs(r.moment).max() * L)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_state_space_onset_equals_multimode_pk_with_the_models_own_derivatives(seed):
    """The identity that proves both: at neutral stability the state-space system is
    the p-k problem with the derivatives the model implies (all 18 of them), so the two
    onsets are one number, here on a 4-mode bridge with lateral, vertical and torsional
    motion in every mode and a three-component model."""
    rng = np.random.default_rng(seed)
    bridge = _random_bridge(rng)
    model = _random_three_component_model(rng)
    ss = flutter_onset(bridge, model, RHO, U_max=400.0, n_grid=80, rtol=1e-9)
    pk = eigen_flutter(bridge, model, RHO, U_max=400.0, n_grid=80, rtol=1e-9)
    assert ss.found and pk.found
    assert ss.kind == pk.kind  # seed 1 diverges (the p-k's K -> 0 limit), the others flutter
    assert pk.U == pytest.approx(ss.U, rel=1e-6)
    assert pk.f == pytest.approx(ss.f, rel=1e-6, abs=1e-12)
    assert pk.branch == ss.branch


def test_flat_plate_on_a_bridge_state_space_equals_pk_theodorsen_jones():
    """R.T. Jones' thin airfoil as lag states on a 4-mode bridge against the p-k with
    the same model's closed-form derivatives."""
    from indicial import thin_airfoil

    rng = np.random.default_rng(5)
    bridge = _random_bridge(rng)
    model = thin_airfoil()
    ss = flutter_onset(bridge, model, RHO, rtol=1e-9)
    pk = eigen_flutter(bridge, model, RHO, rtol=1e-9)
    assert ss.found and pk.found
    assert pk.U == pytest.approx(ss.U, rel=1e-6)


def test_three_dof_section_without_lateral_aerodynamics_is_the_two_dof_section():
    """A Section3 whose load model has no drag and no lateral input: the lateral mode is
    a lone oscillator, and the onset is the 2-DoF section's."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    s3 = Section3(s.m, s.I, 3.0, s.f_heave, s.f_torsion, 0.01, s.zeta_heave, s.zeta_torsion, s.B)
    r2 = flutter_onset(s, m, RHO, rtol=1e-10)
    r3 = flutter_onset(s3, m, RHO, rtol=1e-10)
    assert r3.U == pytest.approx(r2.U, rel=1e-8)
    assert r3.branch == "torsion"
    assert r3.participation[0] < 1e-20  # no lateral motion in the flutter mode


def test_trapezoidal_modal_integrals_converge_at_second_order():
    """int_0^L sin^2(pi x/L) dx = L/2 exactly: the trapezoidal error of the modal
    integral falls by ~4 when the node spacing halves (sin^2 vanishes at the ends,
    so the rule is far better than O(h^2) here: use a shifted shape instead)."""
    L = 1000.0
    errors = []
    for n in (11, 21, 41, 81):
        x = np.linspace(0.0, L, n)
        phi = np.exp(x / L)  # int exp(2x/L) = L/2 (e^2 - 1)
        shapes = np.zeros((1, 3, n))
        shapes[0, 1] = phi
        st = ModalStructure.from_modes(x, shapes, [0.2], 0.01, [1e6], 20.0)
        exact = L / 2 * (np.exp(2) - 1)
        errors.append(abs(st.modal_integral(1, 1)[0, 0] - exact) / exact)
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(np.abs(ratios - 4) < 0.05)
    assert span_weights([0.0, 1.0, 3.0]).tolist() == [0.5, 1.5, 1.0]


def _uncoupled_pair():
    """Heave and torsion modes with no aerodynamic coupling: lift from heave only,
    moment from torsion only. The torsional frequency falls with U (CM' > 0) and
    crosses the heave frequency; the heave branch is strongly damped by its lift."""
    s = presets.STREAMLINED_SECTION
    none = IndicialFunction(())
    zero = IndicialFunction((), a0=0.0)
    model = IndicialModel(6.0, 1.0, IndicialFunction([(0.5, 0.3)]), zero, zero,
                          IndicialFunction([(0.4, 0.5)]))
    import dataclasses

    s = dataclasses.replace(s, f_heave=6.0, f_torsion=8.3)
    return s, model, none


def _one_dof_eigenvalue(section, model, U, which):
    """The branch of one mode alone: its own 1-DoF system with its own lag states."""
    st = as_structure(section)
    j = 0 if which == "heave" else 1
    one = ModalStructure(mass=st.mass[j:j + 1, j:j + 1], damping=st.damping[j:j + 1, j:j + 1],
                         stiffness=st.stiffness[j:j + 1, j:j + 1], shapes=st.shapes[:, :, j:j + 1],
                         weights=[1.0], B=st.B)
    lam, vec = np.linalg.eig(assemble(one, model, RHO).A(U))
    structural = np.linalg.norm(vec[:2], axis=0) / np.linalg.norm(vec, axis=0)
    up = np.flatnonzero(lam.imag > 0)
    return lam[up[np.argmax(structural[up])]]


def test_branches_follow_eigenvectors_through_a_crossing():
    """Frequencies that cross: each tracked branch equals its own mode's 1-DoF
    eigenvalue (an independent computation) at every wind speed, before and after
    the crossing."""
    s, model, _ = _uncoupled_pair()
    r = flutter_onset(s, model, RHO, U_max=30.0, n_grid=60)
    sw = r.sweep
    f_h = sw.frequency[0]
    f_t = sw.frequency[1]
    crossed = np.flatnonzero(np.diff(np.sign(f_t - f_h)))
    assert crossed.size >= 1, "the test case must cross"
    for k, U in enumerate(sw.U):
        for b, name in enumerate(("heave", "torsion")):
            if not np.isfinite(sw.frequency[b, k]):
                continue
            ref = _one_dof_eigenvalue(s, model, U, name)
            assert sw.frequency[b, k] == pytest.approx(abs(ref.imag) / (2 * np.pi), rel=1e-8)
    # no branch is a copy of another anywhere
    same = np.isclose(sw.frequency[0], sw.frequency[1], rtol=1e-12) & \
        np.isclose(sw.damping[0], sw.damping[1], rtol=1e-12)
    assert not same.any()


def test_pk_branches_never_copy_each_other_on_the_thin_airfoil():
    """issue 13 item 1: the p-k sweep of the thin airfoil lost the heave branch onto the
    torsion one above 26 m/s; now no two branches hold one root."""
    from indicial import thin_airfoil

    s = presets.STREAMLINED_SECTION
    r = eigen_flutter(s, thin_airfoil(), RHO)
    f, d = r.sweep.frequency, r.sweep.damping
    ok = np.isfinite(f).all(axis=0)
    assert not np.any(np.isclose(f[0, ok], f[1, ok], rtol=1e-9)
                      & np.isclose(d[0, ok], d[1, ok], rtol=1e-9))


def test_participation_and_branch_names_on_a_bridge():
    rng = np.random.default_rng(0)
    bridge = _random_bridge(rng)
    r = flutter_onset(bridge, _random_three_component_model(rng), RHO, U_max=400.0)
    assert r.found
    assert len(r.participation) == bridge.n_coordinates
    assert sum(r.participation) == pytest.approx(1.0)
    assert r.sweep.branches == bridge.branches
    assert r.branch in bridge.branches
    assert r.heave_torsion_ratio is None  # a section quantity


def test_state_space_names_on_a_bridge():
    rng = np.random.default_rng(0)
    bridge = _random_bridge(rng, n_modes=3)
    sys = state_space(bridge, presets.STREAMLINED_MODEL, 20.0, RHO)
    assert sys.input_labels == ["Q1_ext", "Q2_ext", "Q3_ext"]
    assert sys.output_labels == ["q1", "q2", "q3", "Q1", "Q2", "Q3"]
    assert sys.state_labels[:6] == ["q1", "q2", "q3", "q1dot", "q2dot", "q3dot"]


@pytest.mark.parametrize("bad, match", [
    (dict(shapes=np.zeros((2, 3, 5))), "shapes have 5 nodes but x has 4"),
    (dict(modal_mass=[1.0, 0.0]), "modal_mass"),
    (dict(frequencies=[0.1, -0.2]), "frequencies"),
    (dict(damping=[0.01, 1.5]), r"damping\[1\]"),
])
def test_from_modes_bad_input(bad, match):
    x = np.array([0.0, 10.0, 20.0, 30.0])
    shapes = np.zeros((2, 3, 4))
    shapes[0, 1] = 1.0
    shapes[1, 2] = 0.01
    args = dict(x=x, shapes=shapes, frequencies=[0.1, 0.2], damping=[0.01, 0.01],
                modal_mass=[1e6, 1e6], B=20.0)
    args.update(bad)
    with pytest.raises(ValueError, match=match):
        ModalStructure.from_modes(**args)


def test_one_node_modal_form_is_the_section():
    """A single node is a section, one strip of unit span (weight 1 m, not the
    trapezoid's 0, which dropped every aerodynamic force): the streamlined section
    written as one node flutters at the Section's onset."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    shapes = np.zeros((2, 3, 1))
    shapes[0, 1, 0] = shapes[1, 2, 0] = 1.0
    one = ModalStructure.from_modes([0.0], shapes, [s.f_heave, s.f_torsion],
                                    [s.zeta_heave, s.zeta_torsion], [s.m, s.I], s.B)
    assert one.weights.tolist() == [1.0]
    ref = flutter_onset(s, m, RHO)
    r = flutter_onset(one, m, RHO)
    assert r.found and r.kind == "flutter"
    assert r.U == pytest.approx(ref.U, rel=1e-6)
    assert r.f == pytest.approx(ref.f, rel=1e-6)


def test_weights_all_zero_are_refused():
    st = as_structure(presets.STREAMLINED_SECTION)
    import dataclasses

    with pytest.raises(ValueError, match=r"weights must not all be 0.*aerodynamic force"):
        dataclasses.replace(st, weights=[0.0])


def test_from_modes_nan_and_degrees():
    x = np.array([0.0, 10.0, 20.0])
    shapes = np.zeros((1, 3, 3))
    shapes[0, 2] = [0.0, 57.3, 0.0]  # one radian written in degrees
    with pytest.raises(ValueError, match="radians, not degrees"):
        ModalStructure.from_modes(x, shapes, [0.2], 0.01, [1e6], 20.0)
    shapes[0, 2] = [0.0, np.nan, 0.0]
    with pytest.raises(ValueError, match="shapes"):
        ModalStructure.from_modes(x, shapes, [0.2], 0.01, [1e6], 20.0)


def test_as_structure_refuses_other_things():
    with pytest.raises(ValueError, match="structure must be a Section, Section3 or ModalStructure"):
        as_structure({"m": 1.0})


def test_damping_per_coordinate_and_scaled_structure():
    """with_damping takes one ratio per coordinate; scaled multiplies the frequencies
    and the masses and keeps the damping ratios and the shapes."""
    st = as_structure(presets.STREAMLINED_SECTION)
    assert st.damping_ratios == pytest.approx([0.0018, 0.0028], rel=1e-12)
    assert st.with_damping([0.01, 0.02]).damping_ratios == pytest.approx([0.01, 0.02])
    with pytest.raises(ValueError, match=r"damping\[1\] must lie in \[0, 1\)"):
        st.with_damping([0.01, 1.0])
    with pytest.raises(ValueError, match="one ratio per coordinate"):
        st.with_damping([0.01])
    big = st.scaled(frequency=1.5, mass=3.0)
    lam0, lam1 = st.still_air()[0], big.still_air()[0]
    assert np.abs(lam1) == pytest.approx(1.5 * np.abs(lam0), rel=1e-12)
    assert big.mass == pytest.approx(3.0 * st.mass, rel=1e-15)
    assert big.damping_ratios == pytest.approx(st.damping_ratios, rel=1e-12)
    with pytest.raises(ValueError, match="frequency must be > 0"):
        st.scaled(frequency=0.0)
    with pytest.raises(ValueError, match="overflow"):
        st.scaled(frequency=1e200)


def test_with_damping_and_select():
    """One damping ratio for every coordinate is the section's own damping formula;
    a subset of the modes keeps their matrices and names."""
    import dataclasses

    s = presets.STREAMLINED_SECTION
    st = as_structure(s)
    same = dataclasses.replace(s, zeta_heave=0.01, zeta_torsion=0.01)
    assert np.allclose(st.with_damping(0.01).damping, same.damping_matrix, rtol=1e-14)
    rng = np.random.default_rng(0)
    bridge = _random_bridge(rng)
    sub = bridge.select([2, 0])
    assert sub.branches == ("mode 3", "mode 1")
    assert np.allclose(sub.mass, np.diag(np.diag(bridge.mass)[[2, 0]]))
    assert np.allclose(sub.modal_integral(1, 2), bridge.modal_integral(1, 2)[np.ix_([2, 0], [2, 0])])
    with pytest.raises(ValueError, match="distinct coordinates in 0..3"):
        bridge.select([0, 0])
    with pytest.raises(ValueError, match="damping"):
        bridge.with_damping(1.5)


def test_three_component_indicial_model():
    """IndicialModel3 with the paper's four functions is the paper's model; with drag
    and lateral functions on a 3-DoF section its state-space onset is the p-k onset of
    its own 18 derivatives."""
    from indicial import IndicialModel3

    p = presets.STREAMLINED_MODEL
    same = IndicialModel3(0.0, p.CL_slope, p.CM_slope, lift_heave=p.lift_heave,
                          lift_torsion=p.lift_torsion, moment_heave=p.moment_heave,
                          moment_torsion=p.moment_torsion)
    grid = np.linspace(1.0, 20.0, 20)
    assert np.allclose(same.derivatives(grid).as_array(), p.derivatives(grid).as_array(),
                       rtol=1e-13, atol=1e-13)
    s = presets.STREAMLINED_SECTION
    full = IndicialModel3(
        0.4, p.CL_slope, p.CM_slope, drag_lateral=[(0.3, 0.8)], drag_heave=[(0.2, 1.5)],
        drag_torsion=[(0.5, 0.6)], lift_lateral=[(0.1, 0.4)], lift_heave=p.lift_heave,
        lift_torsion=p.lift_torsion, moment_lateral=[(0.2, 0.9)], moment_heave=p.moment_heave,
        moment_torsion=p.moment_torsion)
    fd = full.derivatives(grid)
    assert {"P1", "P4", "H5", "A5"} <= set(fd.given) and fd.has_lateral
    s3 = Section3(s.m, s.I, 4.0, s.f_heave, s.f_torsion, 0.005, s.zeta_heave, s.zeta_torsion, s.B)
    ss = flutter_onset(s3, full, RHO, rtol=1e-9)
    pk = eigen_flutter(s3, full, RHO, rtol=1e-9)
    assert ss.found and pk.U == pytest.approx(ss.U, rel=1e-6)


def test_derivatives_that_cover_no_wind_speed_of_every_branch():
    """A table whose reduced velocities no wind speed gives every mode at once (the
    modes' frequencies spread wider than the table): one clear error, not a silent
    empty search."""
    from indicial import flat_plate_derivatives

    rng = np.random.default_rng(0)
    bridge = _random_bridge(rng)  # frequencies 0.1-0.5 Hz: a ratio above 1.5
    narrow = flat_plate_derivatives(np.linspace(4.0, 5.0, 11))
    with pytest.raises(ValueError, match="no wind speed puts every branch inside"):
        eigen_flutter(bridge, narrow, RHO)


def test_whole_sweep_and_stepwise_tracking_agree():
    """The tracking of the whole sweep at once (small systems) and one step at a time
    (large ones) follow the same branches."""
    import indicial.analysis.tracking as F
    from indicial import thin_airfoil

    rng = np.random.default_rng(5)
    bridge = _random_bridge(rng)
    asm = assemble(bridge, thin_airfoil(), RHO)
    U = np.linspace(2.0, 200.0, 60)
    lams, vecs = np.linalg.eig(asm.A0 + U[:, None, None] * asm.A1
                               + (U * U)[:, None, None] * asm.A2)
    _, whole = F._track_state_space(bridge, U, lams, vecs)
    N = bridge.n_coordinates
    qs = vecs[:, :N, :] / np.linalg.norm(vecs[:, :N, :], axis=1, keepdims=True)
    lam0, q0 = bridge.still_air()
    up = lams.imag > 0
    allowed = np.where((up.sum(axis=1) < N)[:, None], lams.imag >= 0, up)
    _, step = F._track_stepwise(bridge, U, lams, qs, q0 / np.linalg.norm(q0, axis=0), lam0,
                                allowed)
    assert np.all(np.isclose(whole, step) | (np.isnan(whole) & np.isnan(step)))
