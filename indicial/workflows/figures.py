"""The paper's figures, redrawn from this library's models into a folder.

Costa & Borri (2006), doi:10.1016/j.jweia.2006.06.004:

* Figs. 2-3: flutter derivatives ``H1*-H4*`` and ``A1*-A4*`` of the B/D = 12.5 model
  (Tables 2-3);
* Figs. 6-7: the same for the B/D = 5 model with one group (Tables 6-7);
* Fig. 8: ``A1*-A4*`` of the B/D = 5 model with two groups for the moment (Tables 8-9);
* Fig. 9: the moment indicial functions with one and two groups, against Wagner's;
* Figs. 4-5: B/D = 12.5 released from rest at 11.69 and 15.54 m/s, histories and PSD;
* Figs. 10-12: B/D = 5 at 7.20 m/s with one and two groups: torsion, heave, PSD.

The paper plots its models over the measured derivatives of Matsumoto et al. (1996),
which it does not print; here the model curves are drawn over Theodorsen's flat
plate (dashed) as the reference a reader knows. All derivatives are in Scanlan &
Tomko's convention (the paper's ``H_i*`` are their negatives; see the conventions page
of the documentation).
The time histories are the recursive (state-space) solution, released from
``x0 = (y, alpha) = (2 mm, 0.01 rad)`` at rest (the paper does not give its initial
conditions).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..cases import presets

#: Released from rest with this heave [m] and torsion [rad] (the paper gives none).
X0 = (0.002, 0.01, 0.0, 0.0)
H_NAMES = ("H1", "H2", "H3", "H4")
A_NAMES = ("A1", "A2", "A3", "A4")


def figure_grid(nrows: int, ncols: int, size, **kwargs):
    """A figure of ``size`` [in] with a ``nrows`` x ``ncols`` array of axes (no pyplot: the
    caller's backend is left alone)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, constrained_layout=True)
    return fig, fig.subplots(nrows, ncols, squeeze=False, **kwargs)


def _derivative_figure(models, names, title, U_red):
    from ..aero.derivatives import flat_plate_derivatives
    from ..plotting import plot_derivatives

    fig, axes = figure_grid(2, 2, (8.0, 6.0))
    panels = axes.ravel()
    plot_derivatives(flat_plate_derivatives(U_red), None, panels, names=names,
                     label="Theodorsen flat plate", color="0.4", linestyle="--")
    for n, (label, model) in enumerate(models):
        plot_derivatives(model, None, panels, names=names, U_red=U_red, label=label,
                         color=f"C{n}")
    fig.suptitle(title + " (Scanlan & Tomko's convention)", fontsize="medium")
    return fig


def _response(section, model, U, t_end, dt):
    from ..analysis.response import simulate

    return simulate(section, model, U, presets.RHO, t_end, dt, x0=X0)


def _psd(response):
    from .simulate import response_psd

    f, density, _, _ = response_psd(response)
    return f, density


def draw_figures(out, *, t_end: float = 8.0, dt: float = 1e-3, progress=None,
                 batch=None) -> list[Path]:
    """Redraw the paper's Figs. 2-12 (except its sketch, Fig. 1) as PNG files.

    Parameters
    ----------
    out : str or Path
        Folder to write into (created if needed).
    t_end : float, optional
        Duration of the time histories [s] (short values make a quick check).
    dt : float, optional
        Time step [s]; the paper's is 1 ms.
    progress : callable, optional
        Called with the name of each figure before it is drawn.
    batch : indicial._support.files.Batch, optional
        Stage the files in it (written when it is committed) instead of writing each
        at once.

    Returns
    -------
    list of Path
        The files written.

    References
    ----------
    M. Costa, C. Borri, "Application of indicial functions in bridge deck
    aeroelasticity", J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881,
    doi:10.1016/j.jweia.2006.06.004.
    """
    from .._support import files as _files

    out = Path(out) if batch is not None else _files.output_dir(out)
    say = progress or (lambda name: None)
    files: list[Path] = []

    def save(fig, name: str) -> None:
        if batch is not None:
            files.append(batch.figure(fig, out / name, dpi=110))
        else:
            files.append(_files.save_figure(fig, out / name, dpi=110))

    _derivative_figures(save, say)
    _indicial_function_figure(save, say)
    _streamlined_responses(save, say, t_end, dt)
    _bluff_responses(save, say, t_end, dt)
    return files


def _derivative_figures(save, say) -> None:
    """Figs. 2-3 and 6-8: the models' flutter derivatives over the flat plate's."""
    U_red = np.linspace(0.5, 16.0, 200)
    m12, m5a, m5b = presets.STREAMLINED_MODEL, presets.BLUFF_MODEL_1, presets.BLUFF_MODEL_2
    say("Figs. 2-3: derivatives, B/D = 12.5")
    for fig_no, names in ((2, H_NAMES), (3, A_NAMES)):
        fig = _derivative_figure([("indicial model, Tables 2-3", m12)], names,
                                 f"Fig. {fig_no}: B/D = 12.5", U_red)
        save(fig, f"fig{fig_no:02d}-derivatives-BD12.5.png")
    say("Figs. 6-8: derivatives, B/D = 5")
    for fig_no, names in ((6, H_NAMES), (7, A_NAMES)):
        fig = _derivative_figure([("1 group, Tables 6-7", m5a)], names,
                                 f"Fig. {fig_no}: B/D = 5", U_red)
        save(fig, f"fig{fig_no:02d}-derivatives-BD5.png")
    fig = _derivative_figure([("1 group, Tables 6-7", m5a), ("2 groups, Tables 8-9", m5b)],
                             A_NAMES, "Fig. 8: B/D = 5, two groups for the moment", U_red)
    save(fig, "fig08-derivatives-BD5-two-groups.png")


def _indicial_function_figure(save, say) -> None:
    """Fig. 9: the moment indicial functions with one and two groups, against Wagner's."""
    from ..plotting import plot_indicial_functions

    m5a, m5b = presets.BLUFF_MODEL_1, presets.BLUFF_MODEL_2
    say("Fig. 9: moment indicial functions")
    fig, axes = figure_grid(1, 2, (9.0, 3.8), sharey=True)
    for ax, (label, model) in zip(axes[0], (("one group", m5a), ("two groups", m5b))):
        plot_indicial_functions({"Phi_My": model.moment_heave, "Phi_Ma": model.moment_torsion},
                                ax, s_max=40.0)
        ax.set_title(f"B/D = 5, {label}", fontsize="medium")
    fig.suptitle("Fig. 9: moment indicial functions against Wagner's", fontsize="medium")
    save(fig, "fig09-indicial-functions.png")


def _streamlined_responses(save, say, t_end: float, dt: float) -> None:
    """Figs. 4-5: B/D = 12.5 released from rest at 11.69 and 15.54 m/s, with PSD."""
    from ..plotting import plot_psd, plot_response
    from .simulate import eigen_frequencies

    s12, m12 = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    for fig_no, U in ((4, 11.69), (5, 15.54)):
        say(f"Fig. {fig_no}: B/D = 12.5 at U = {U} m/s")
        r = _response(s12, m12, U, t_end, dt)
        fig, axes = figure_grid(3, 1, (7.0, 7.5))
        plot_response(r, axes[:2, 0])
        f, p = _psd(r)
        freqs = eigen_frequencies(s12, m12, U, presets.RHO)
        plot_psd(f, {"y": p["y"], "alpha": p["alpha"]}, axes[2, 0], marks=freqs, f_max=12.0)
        axes[2, 0].set_title("dotted: eigen-frequencies of A(U), "
                             + ", ".join(f"{x:.2f}" for x in freqs) + " Hz", fontsize="small")
        fig.suptitle(f"Fig. {fig_no}: B/D = 12.5, U = {U} m/s (indicial model, Tables 2-3)",
                     fontsize="medium")
        save(fig, f"fig{fig_no:02d}-response-BD12.5-U{U}.png")


def _bluff_responses(save, say, t_end: float, dt: float) -> None:
    """Figs. 10-12: B/D = 5 at 7.20 m/s with one and two groups: torsion, heave, PSD."""
    from ..plotting import plot_psd, plot_response
    from .simulate import eigen_frequencies

    s5, m5a, m5b = presets.BLUFF_SECTION, presets.BLUFF_MODEL_1, presets.BLUFF_MODEL_2
    say("Figs. 10-12: B/D = 5 at U = 7.20 m/s, one and two groups")
    U = 7.20
    runs = [("one group", m5a, _response(s5, m5a, U, t_end, dt)),
            ("two groups", m5b, _response(s5, m5b, U, t_end, dt))]
    for fig_no, signal, what in ((10, "alpha", "torsion"), (11, "y", "heave")):
        fig, axes = figure_grid(1, 2, (10.0, 3.6))
        for ax, (label, _, r) in zip(axes[0], runs):
            plot_response(r, [ax], signals=(signal,))
            ax.set_title(label, fontsize="medium")
        fig.suptitle(f"Fig. {fig_no}: {what} histories, B/D = 5, U = {U} m/s",
                     fontsize="medium")
        save(fig, f"fig{fig_no}-{what}-BD5-U{U}.png")
    fig, axes = figure_grid(1, 2, (10.0, 3.6))
    for ax, (label, model, r) in zip(axes[0], runs):
        f, p = _psd(r)
        freqs = eigen_frequencies(s5, model, U, presets.RHO)
        plot_psd(f, {"y": p["y"], "alpha": p["alpha"]}, ax, marks=freqs, f_max=12.0,
                 logy=True)
        ax.set_title(f"{label}; dotted: eigen-frequencies "
                     + ", ".join(f"{x:.2f}" for x in freqs) + " Hz", fontsize="small")
    fig.suptitle(f"Fig. 12: PSD, B/D = 5, U = {U} m/s", fontsize="medium")
    save(fig, f"fig12-psd-BD5-U{U}.png")
