# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial (e): a full bridge, the IABSE TG3.1 benchmark step 2a
#
# The IABSE Task Group 3.1 benchmark (Diana et al., Structural Engineering
# International 30(3), 2020) compares bridge-aerodynamics codes on one Great-Belt-like
# suspension bridge: B = 31 m, a 1624 m main span, 12 dry modes, measured derivatives
# of the "BB3" deck. The package ships its inputs as the case ``iabse-2a`` (read its
# header: `indicial.cases.bridges` documents every convention decision). This tutorial goes
# from the case file to the flutter speed, the in-wind damping of the torsional mode,
# and which modes take part in flutter, two ways:
#
# 1. **multimode p-k** with the measured derivatives (the benchmark's method);
# 2. **state space**: a load model fitted to the derivatives (Roger's rational form,
#    two lag rates shared by all 18 derivatives), turned into one linear
#    time-invariant system with the 12 modes, and its eigenvalues.
#
# Published (benchmark reference values): flutter at 69.8 m/s; mode 9 in wind at
# 15/30/45/60/68 m/s has f = 0.274/0.267/0.254/0.234/0.220 Hz and damping ratio
# 0.008/0.014/0.019/0.015/0.004.

# %%
import os
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import indicial
from indicial.cases.bridges import read_bridge_case
from indicial.plotting import plot_mode_shape
from indicial.identify.rational import fit_rational
from indicial.identify.separable import FitWarning
from indicial.analysis.statespace import assemble

QUICK = os.environ.get("INDICIAL_TUTORIAL_QUICK") == "1"
OUT = Path(os.environ.get("INDICIAL_TUTORIAL_OUT", "tutorial-output")) / "full-bridge"
OUT.mkdir(parents=True, exist_ok=True)
N_GRID = 40 if QUICK else 120

# %% [markdown]
# ## The case: 12 modes at 71 deck nodes, measured derivatives
#
# ``case.structure`` is a ``ModalStructure``: generalised masses, frequencies and
# damping of the dry modes, and their shapes at the deck nodes in the library's
# convention (lateral downwind, heave down, torsion nose-up). The two torsional modes
# (9 and 11) carry lateral motion, up to 7-10 m per radian.

# %%
case = read_bridge_case("iabse-2a")
bridge = case.structure
print(case.name, "-", bridge.n_coordinates, "modes at", bridge.n_nodes, "nodes, rho =", case.rho)
lam, _ = bridge.still_air()
for name, f in zip(bridge.branches, np.abs(lam.imag) / (2 * np.pi)):
    print(f"  {name:8s} {f:.4f} Hz")

# %% [markdown]
# ## 1. Multimode p-k on the measured derivatives
#
# Each branch is iterated at its own reduced frequency with all 18 derivatives
# (``extrapolate=True``: the case holds the end values outside the measured range, as
# the benchmark does). Branches are followed by their eigenvectors.

# %%
pk = indicial.eigen_flutter(bridge, case.aerodynamics, case.rho, extrapolate=True,
                            U_max=120.0, n_grid=N_GRID)
print(pk.message)
assert abs(pk.U / 69.8 - 1) < 0.01  # the benchmark's 69.8 m/s

# %% [markdown]
# The in-wind frequency and damping ratio of the torsional mode 9 against the
# benchmark's values:

# %%
j = pk.sweep.branches.index("mode 9")
published = {15.0: (0.274, 0.008), 30.0: (0.267, 0.014), 45.0: (0.254, 0.019),
             60.0: (0.234, 0.015), 68.0: (0.220, 0.004)}
print("  U [m/s]   f [Hz] (published)   zeta [%] (published)")
for U, (f_ref, z_ref) in published.items():
    f = np.interp(U, pk.sweep.U, pk.sweep.frequency[j])
    z = np.interp(U, pk.sweep.U, pk.sweep.damping[j])
    print(f"  {U:5.0f}    {f:.4f} ({f_ref})       {100 * z:.2f} ({100 * z_ref:.1f})")
    assert abs(f / f_ref - 1) < 0.01

# %% [markdown]
# Which modes take part: the share of each dry mode in the critical mode (its kinetic
# energy), and the mode drawn along the span.

# %%
for name, share in sorted(zip(pk.sweep.branches, pk.participation), key=lambda t: -t[1])[:4]:
    print(f"  {name:8s} {100 * share:5.1f} %")
axes = plot_mode_shape(bridge, pk)
axes[0].figure.savefig(OUT / "critical-mode.png", dpi=120)

# %% [markdown]
# ## 2. The state space of a fitted model
#
# A deck known only by its derivatives gets a time-domain load model by fitting:
# ``fit_rational`` fits all nine force/motion coefficients with two shared decay
# rates (on the measured range V* = 1.3-17). On the bridge this is one LTI system:
# 24 structural states plus lag states per (mode, rate). A rate on a bound of its
# range is a flag of the fit and a ``FitWarning`` naming it: here the lower rate.

# %%
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always", FitWarning)
    fit = fit_rational(case.aerodynamics, 2, U_red_range=(1.3, 17.0))
print(fit, "flags:", fit.flags)
for w in caught:
    print("warning:", w.message)
n_states = assemble(bridge, fit.model, case.rho).n_states
ss = indicial.flutter_onset(bridge, fit.model, case.rho, U_max=120.0, n_grid=N_GRID)
print(f"{n_states} states:", ss.message)
print(f"fitted model's onset against p-k on the data: {100 * (ss.U / pk.U - 1):+.2f} %")
assert abs(ss.U / pk.U - 1) < 0.01
assert ss.branch == "mode 9"

# %% [markdown]
# The frequency and damping of every branch against the wind speed, both ways (the
# state space's branches are followed by eigenvectors from the still-air modes):

# %%
fig, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 7))
pk.plot(axes=ax, legend=False)
ss.plot(axes=ax, linestyle="--", legend=False)
ax[1].set_ylim(-5, 20)
ax[0].set_title("IABSE 2a: p-k on the data (solid), state space of the fit (dashed)",
                fontsize="medium")
fig.savefig(OUT / "sweep.png", dpi=120)
