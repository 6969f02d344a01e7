# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial (b): the time domain, recursive against full history
#
# The paper integrates the equations of motion with RK4 and evaluates every Duhamel
# integral over the whole past motion (rectangular rule, dt = 1 ms): the cost grows as
# the square of the length. With exponential indicial functions the same forces follow
# from a few aerodynamic states, so ``indicial.simulate`` steps the linear system
# exactly (``method="recursive"``), at a cost linear in the length. The paper's solver
# is kept as ``method="history"``, the reference. This tutorial
#
# 1. redraws the paper's Fig. 4 (B/D = 12.5 released at 11.69 m/s) with both solvers,
# 2. shows that they converge to each other as dt shrinks (first order: the
#    rectangular rule), and
# 3. measures both (``indicial.cli.bench.benchmark``, the engine of ``indicial bench``).
#
# ``INDICIAL_TUTORIAL_QUICK=1`` makes it short (the test suite does).

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import indicial
from indicial import plotting
from indicial import presets
from indicial.analysis.postprocess import dominant_frequencies, psd

QUICK = os.environ.get("INDICIAL_TUTORIAL_QUICK") == "1"
OUT = Path(os.environ.get("INDICIAL_TUTORIAL_OUT", "tutorial-output")) / "time-domain"
OUT.mkdir(parents=True, exist_ok=True)
T_END = 1.0 if QUICK else 5.0
section, model, RHO = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, presets.RHO
x0 = (0.002, 0.01, 0.0, 0.0)  # released from rest: y = 2 mm, alpha = 0.01 rad

# %% [markdown]
# ## Both solvers at the paper's Fig. 4 wind speed

# %%
rec = indicial.simulate(section, model, 11.69, RHO, T_END, 1e-3, x0=x0)
his = indicial.simulate(section, model, 11.69, RHO, T_END, 1e-3, x0=x0, method="history")
axes = rec.plot(label="recursive")
his.plot(axes, label="history (RK4, rectangular rule)", linestyle="--")
axes[0].figure.savefig(OUT / "fig4-recursive-vs-history.png", dpi=90)
difference = np.abs(his.alpha - rec.alpha).max() / np.abs(rec.alpha).max()
print(f"max |alpha_history - alpha_recursive| / max |alpha| = {difference:.2%} at dt = 1 ms")

# %% [markdown]
# The frequencies of the motion: the peaks of the spectra against the eigenvalues of
# ``A(U)`` (the paper's simulation gave 5.98 and 7.81 Hz).

# %%
spectra = {k: psd(getattr(rec, k), rec.dt) for k in ("y", "alpha")}
peaks = {k: dominant_frequencies(s, 2, f_min=1.0) for k, s in spectra.items()}
print("PSD peaks [Hz]:", {k: np.round(v, 2).tolist() for k, v in peaks.items()})
fig, ax = plt.subplots()
plotting.plot_psd(spectra["y"].frequency, {k: s.density for k, s in spectra.items()},
                           ax, f_max=12.0)
fig.savefig(OUT / "fig4-psd.png", dpi=90)

# %% [markdown]
# ## Convergence: the history solver is first order in dt
#
# The recursive solution is exact for any dt (the matrix exponential), so the
# difference is the history solver's error. Halving dt halves it.

# %%
errors = []
for dt in (2e-3, 1e-3, 5e-4):
    r = indicial.simulate(section, model, 11.69, RHO, 0.5, dt, x0=x0)
    h = indicial.simulate(section, model, 11.69, RHO, 0.5, dt, x0=x0, method="history")
    errors.append(np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max())
    print(f"dt = {dt:g} s: relative difference {errors[-1]:.3e}")
ratios = np.array(errors[:-1]) / np.array(errors[1:])
print("ratios on halving dt:", np.round(ratios, 2))
assert np.all((ratios > 1.6) & (ratios < 2.5))  # first order

# %% [markdown]
# ## The benchmark figure
#
# Wall time against the number of steps, and the convergence of the history solver
# (RK4 and Newmark), from ``indicial.cli.bench.benchmark`` - the same measurement as
# ``indicial bench`` on the command line, at small sizes here.

# %%
from indicial.workflows.benchmark import benchmark

lengths = (300, 1000, 3000) if QUICK else (1000, 3000, 10000, 30000)
result = benchmark(lengths=lengths, repeat=1 if QUICK else 3, peer_steps=1000,
                   stream_steps=2000 if QUICK else 10**5,
                   convergence_t_end=0.05 if QUICK else 0.25)
for row in result["lengths"]:
    print(f"n = {row['steps']:6d}: recursive {row['recursive_time']:.3g} s, history "
          f"{row['history_time'] if row['history_time'] is None else round(row['history_time'], 3)} s")
axes = plotting.plot_benchmark(result)
axes[0].figure.savefig(OUT / "benchmark.png", dpi=90)
print("wrote", OUT / "benchmark.png")
