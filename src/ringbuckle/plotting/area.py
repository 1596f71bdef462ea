"""Fig. 8: the area change of the seeded modes and the error of the area law `eqn:DeltaAPredMSA`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import BLUE, GOLD, PAGE, STATUS_MARK, label

# --------------------------------------------------------------------------- Fig. 8
def fig08(tables, config):
    """Area change: (a) vs α², (b) vs t − t_1% with exp(2σt), (c) error vs α with slope 4."""
    all_n = tables["area"]
    n_main = config["resolution"]["nodes"]
    df = all_n[all_n["N"] == n_main]
    cases = [(c["n"], c["shape_pressure"]) for c in config["seeded"]["modes"]]
    colours = [GOLD, BLUE, "#7f3fbf", "#2e8b57"]
    fig, axes = plt.subplots(1, 3, figsize=(PAGE, PAGE * 0.3))
    for (n, P), c in zip(cases, colours):
        g = df[(df["n"] == n) & np.isclose(df["P"], P)].sort_values("t")
        if not len(g):
            continue
        # the growing phase, up to the first maximum of alpha
        g = g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]
        lab = f"P = {P:g} (n = {n}){STATUS_MARK.get(g['status'].iloc[0], '')}"
        a2 = g["alpha"] ** 2
        axes[0].plot(a2, g["dA_over_A_num"], color=c, lw=1.1, label=lab)
        axes[0].plot(a2, (n * n - 1) / 2 * a2, color=c, lw=0.9, ls="--")
        pos = g["dA_over_A_num"] > 0
        axes[1].semilogy(g["t_minus_t1pct"][pos], g["dA_over_A_num"][pos], color=c, lw=1.1, label=lab)
        sig = g["sigma_theory"].iloc[0]
        tt = g["t_minus_t1pct"].to_numpy()
        early = tt[(tt <= 0.5)]
        axes[1].semilogy(early, 0.01 * np.exp(2 * sig * early), color=c, ls=":", lw=1.0)
        e = g[g["abs_error"] > 0]
        axes[2].loglog(e["alpha"], e["abs_error"], color=c, lw=1.1, label=f"{lab}, N = {n_main}")
        # the coarser grid beside it: the dip and the small-alpha floor are its O(N^-2) alpha^2 part
        for N in sorted(set(all_n["N"]) - {n_main}):
            h = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P) & (all_n["N"] == N)].sort_values("t")
            if len(h):
                h = h.iloc[: int(np.argmax(h["alpha"].to_numpy())) + 1]
                h = h[h["abs_error"] > 0]
                axes[2].loglog(h["alpha"], h["abs_error"], color=c, lw=0.8, ls=(0, (2, 1)), label=f"N = {N}")
    a = np.geomspace(0.02, 0.3, 10)
    ref = df["abs_error"][df["alpha"].between(0.1, 0.12)].median()
    if np.isfinite(ref) and ref > 0:
        axes[2].loglog(a, ref * (a / 0.11) ** 4, "k--", lw=0.8, label=r"$\propto\alpha^4$")
    axes[0].set_xlabel(r"$\alpha(t)^2$")
    axes[0].set_ylabel(r"$\Delta A/A(0)$")
    axes[0].plot([], [], "k--", lw=0.9, label=r"$(n^2-1)\alpha^2/2$")
    axes[1].set_xlabel(r"$t - t_{1\%}$")
    axes[1].set_ylabel(r"$\Delta A/A(0)$")
    axes[1].plot([], [], "k:", lw=1.0, label=r"$\propto e^{2\sigma t}$")
    axes[2].set_xlabel(r"$\alpha(t)$")
    axes[2].set_ylabel(r"$|\Delta A/A(0) - (n^2-1)\alpha^2/2|$")
    for ax, letter in zip(axes, "abc"):
        label(ax, letter)
        if letter == "c":    # (c) has four curves crossing the panel: its legend goes beside it
            ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=6.5)
    axes[0].set_xlim(left=0)
    axes[0].set_ylim(bottom=0)
    fig.tight_layout(w_pad=1.0)
    # (a) and (b) share one legend below them: inside, it would cover the curves
    h0, l0 = axes[0].get_legend_handles_labels()
    h1, l1 = axes[1].get_legend_handles_labels()
    fig.legend(h0 + h1[-1:], l0 + l1[-1:], loc="upper center", bbox_to_anchor=(0.35, 0.0), ncol=4,
               fontsize=6.5)
    return fig


FIGURES = {"plot_fig08": fig08}
