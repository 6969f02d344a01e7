# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial (c): identification from flutter derivatives, one group or two
#
# The paper identifies its indicial models by fitting the flutter derivatives that
# the model implies (its Eq. 12-13) to measured ones, all eight at once, with one
# exponential group per indicial function (Sec. 5.1.1) - and, for the bluff deck, two
# groups for the moment (Sec. 5.2.1), which moved the onset from 5.35 to 7.20 m/s
# (Table 10; wind tunnel 6.90 m/s). ``indicial.fit_indicial`` does the fit;
# ``indicial.compare_groups`` fits several numbers of groups and computes each onset.
#
# Part 1 uses the paper's own B/D = 5 model as the "measurements" (the measured
# derivatives of Matsumoto et al. (1996) are not printed in the paper), with 3 %
# seeded noise. Part 2 fits real wind-tunnel data, the Langenuen deck (NTNU), where
# the ``shared/data`` folder is present, and is skipped otherwise.
# ``INDICIAL_TUTORIAL_QUICK=1`` makes it fast.

# %%
import csv
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import indicial
from indicial import plotting
from indicial import presets
from indicial.aero.conventions import quasi_steady_slopes, to_scanlan

QUICK = os.environ.get("INDICIAL_TUTORIAL_QUICK") == "1"
OUT = Path(os.environ.get("INDICIAL_TUTORIAL_OUT", "tutorial-output")) / "identification"
OUT.mkdir(parents=True, exist_ok=True)
N_STARTS = 2 if QUICK else 6
NAMES = ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")
TWO_FOR_MOMENT = {"lift_heave": 1, "lift_torsion": 1, "moment_heave": 2, "moment_torsion": 2}

# %% [markdown]
# ## Part 1: the paper's bluff deck, one group against two for the moment

# %%
rng = np.random.default_rng(2006)
U_red = np.linspace(2.0, 12.0, 12)
exact = presets.BLUFF_MODEL_2.derivatives(U_red)
noisy = exact.as_array() * (1.0 + 0.03 * rng.standard_normal((8, U_red.size)))
data = indicial.FlutterDerivatives.from_array(U_red, noisy, source="Tables 8-9 + 3 % noise")

comparison = indicial.compare_groups(data, presets.BLUFF_SECTION, presets.RHO,
                                     groups=(1, TWO_FOR_MOMENT), n_starts=N_STARTS)
print(comparison.table())
one, two = comparison.choices
print(f"fitted CM' with two groups: {two.fit.model.CM_slope:.3f} (Table 9: -0.74)")

# %% [markdown]
# One group cannot follow ``A1*`` and ``A2*`` of this deck and puts the onset far too
# low, as in the paper; two groups for the moment fit the data to the noise and give
# back the onset of Table 10 (d), close to p-k on the data themselves.

# %%
assert two.fit.max_residual < one.fit.max_residual
assert abs(two.onset.U - 7.20) / 7.20 < 0.05

fig, axes = plt.subplots(4, 2, figsize=(9, 10), constrained_layout=True)
panels = axes.T.ravel()  # left H1*-H4*, right A1*-A4*, as the paper's figures
for n, choice in enumerate(comparison.choices):
    label = "1 group" if n == 0 else "2 groups for the moment"
    plotting.plot_derivatives(choice.fit.model, None, panels, names=NAMES,
                                       U_red=np.linspace(2, 12, 200), label=label)
plotting.plot_derivatives(None, data, panels, names=NAMES,
                                   measured_label="data (Tables 8-9 + noise)")
fig.savefig(OUT / "bluff-fits.png", dpi=80)

# %% [markdown]
# The fitted model can be written as a case file and used with the command line
# (``indicial flutter``), which is what ``indicial fit DATA.csv --groups 1 1,1,2,2``
# does in one step.

# %%
from indicial.cases import read_case, write_case

path = write_case(OUT / "bluff-fitted.toml", rho=presets.RHO, section=presets.BLUFF_SECTION,
                  model=two.fit.model, name="bluff-fitted",
                  comments="fitted in tutorial (c) to the Tables 8-9 model + 3 % noise")
print(path.read_text()[:400])
assert read_case(path).model == two.fit.model

# %% [markdown]
# ## Part 2: real wind-tunnel data (Langenuen, NTNU)
#
# The file is a long table of all 18 derivatives for several girder heights and
# campaigns, against ``U / (omega B)``, in the NTNU convention (vertical motion
# positive upwards). ``to_scanlan`` converts it. We take one test series: campaign
# LN22, girder height 3.5 m, rows 0-7.


# %%
def find_shared(name):
    """``shared/data/<name>`` from $INDICIAL_SHARED_DATA or a parent folder, else None."""
    env = os.environ.get("INDICIAL_SHARED_DATA")
    roots = [Path(env)] if env else [p / "shared" / "data" for p in
                                     [Path.cwd(), *Path.cwd().resolve().parents]]
    for root in roots:
        if (root / name).is_dir():
            return root / name
    return None


folder = find_shared("langenuen-ntnu")
if folder is None:
    print("shared/data/langenuen-ntnu not found: Part 2 skipped")
else:
    with open(folder / "flutter-derivatives.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["campaign"] == "LN22"
                and r["girder_height_mm"] == "3500" and int(r["row"]) < 8
                and r["AD"] in NAMES]
    table = {}
    for r in rows:  # heave and torsion tests differ slightly in U/(omega B): average
        table.setdefault(int(r["row"]), {})[r["AD"]] = (float(r["Vred_U_over_omegaB"]),
                                                        float(r["value"]))
    order = sorted(table, key=lambda i: np.mean([v[0] for v in table[i].values()]))
    V = np.array([np.mean([v[0] for v in table[i].values()]) for i in order])
    values = {k: np.array([table[i][k][1] for i in order]) for k in NAMES}
    langenuen = to_scanlan(V, values, "ntnu", "U/(omega B)",
                           source="Langenuen LN22 h = 3.5 m (NTNU)")
    qs = quasi_steady_slopes(langenuen)
    print(f"U/(fB) in [{langenuen.U_red[0]:.2f}, {langenuen.U_red[-1]:.2f}]; quasi-steady "
          f"slopes CL' {qs.CL_from_H1:.2f} / {qs.CL_from_H3:.2f}, CM' {qs.CM_from_A1:.2f} / "
          f"{qs.CM_from_A3:.2f} (consistent: {qs.consistent})")
    fits = {label: indicial.fit_indicial(langenuen, groups, n_starts=N_STARTS, seed=1)
            for label, groups in (("1 group", 1), ("2 groups", 2))}
    for label, fit in fits.items():
        worst = max(fit.residual, key=fit.residual.get)
        print(f"{label}: CL' = {fit.model.CL_slope:.3f}, CM' = {fit.model.CM_slope:.3f}, "
              f"max relative residual {fit.max_residual:.3f} ({worst})")
    assert fits["2 groups"].cost <= fits["1 group"].cost * (1 + 1e-9)
    fig, axes = plt.subplots(4, 2, figsize=(9, 10), constrained_layout=True)
    panels = axes.T.ravel()
    grid = np.linspace(*langenuen.U_red_range, 200)
    for label, fit in fits.items():
        plotting.plot_derivatives(fit.model, None, panels, names=NAMES, U_red=grid,
                                           label=label)
    plotting.plot_derivatives(None, langenuen, panels, names=NAMES,
                                       measured_label="Langenuen LN22, 3.5 m")
    fig.savefig(OUT / "langenuen-fits.png", dpi=80)
    print("wrote", OUT / "langenuen-fits.png")

# %% [markdown]
# ## Part 3: a fit that serves a structure's flutter onset
#
# A fitted model is only worth its onset. Given the structure and the air density,
# ``fit_indicial`` weights the residuals by how much each derivative moves the
# onset (``onset_sensitivity``: the derivative of the p-k onset with respect to each
# flutter derivative, from a perturbation of the p-k eigenvalue) and emphasises the
# reduced velocities around flutter (``flutter_weights``). After the fit it checks
# the model's own state-space onset against p-k on the data: same kind (flutter or
# divergence), same branch, frequency within 10 %. A model that goes unstable in a
# way the data do not show is flagged in ``onset_flags``, not reported as an onset.
# The structure here is the heavy full-scale section of issue 11 (B = 31 m).

# %%
if folder is not None:
    heavy = indicial.Section(m=90960.0, I=9.88e6, f_heave=0.1, f_torsion=0.278,
                             zeta_heave=0.003, zeta_torsion=0.003, B=31.0)
    served = indicial.fit_indicial(langenuen, 2, section=heavy, rho=1.25,
                                   U_range=(80.0, 400.0))
    sens = served.sensitivity
    print("dU/U per dX/X at flutter:",
          ", ".join(f"{k} {v:+.3f}" for k, v in sens.relative.items()))
    print(f"model: {served.onset.message}; p-k on the data: {served.reference.message}")
    print(f"onset {served.onset.U:.1f} +- {served.onset_std:.1f} m/s "
          f"({100 * served.onset_error:+.2f} % from p-k), flags: {served.onset_flags or 'none'}")
    assert served.physical and abs(served.onset_error) < 0.05
    comparison = indicial.compare_groups(langenuen, heavy, 1.25, groups=(1, 2),
                                         U_range=(80.0, 400.0),
                                         n_starts=2 if QUICK else 4)
    print(comparison.table())
    assert comparison.recommended is not None and not comparison.recommended.flags
