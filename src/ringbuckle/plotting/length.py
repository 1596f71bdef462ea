"""Fig. 10: the length constraint `eq:elltj` over time, by pressure and by resolution.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import PAGE, STATUS_MARK

# --------------------------------------------------------------------------- Fig. 10
FLOOR = 1e-17  # errors below round-off are drawn at this floor (an exact zero has no logarithm)


def fig10(tables, config):
    """|ℓ(t) − 2π|/2π vs t: (a) P = 8, 32, 128 at the default resolution; (b) P = 128, three (N, dt)."""
    df = tables["length_error"]
    fig, axes = plt.subplots(1, 2, figsize=(PAGE, PAGE * 0.32), sharey=True)
    res = config["resolution"]
    markers = ["o", "s", "<", "^", "D", "v"]
    every = max(1, int(df.groupby("run").size().median() // 30))

    def draw(ax, g, marker, label):
        # each run over its own duration (t / t_end), so P = 8's long run does not squeeze the others
        g = g.sort_values("t")
        t_end = float(g["t"].max())
        ax.semilogy(g["t"] / t_end, np.maximum(g["rel_length_error"], FLOOR), ls="-", lw=0.6, marker=marker,
                    ms=3, mfc="none", markevery=every,
                    label=f"{label}, $t_{{end}}$ = {t_end:.3g}" + STATUS_MARK.get(g["status"].iloc[0], ""))

    for P, mk in zip(config["length"]["pressures"], markers):
        g = df[np.isclose(df["P"], P) & (df["N"] == res["nodes"]) & np.isclose(df["dt"], res["dt"])]
        if len(g):
            draw(axes[0], g, mk, f"P = {P:g}")
    axes[0].set_title(f"(a) N = {res['nodes']}, Δt = {res['dt']:g}")
    Pb = config["length"]["resolution_pressure"]
    for r, mk in zip(config["length"]["resolutions"], ["^", "s", "o", "D", "v"]):
        g = df[np.isclose(df["P"], Pb) & (df["N"] == r["nodes"]) & np.isclose(df["dt"], r["dt"])]
        if len(g):
            draw(axes[1], g, mk, f"N = {r['nodes']}, Δt = {r['dt']:g}")
    axes[1].set_title(f"(b) P = {Pb:g}")
    for ax in axes:
        ax.axhline(1e-12, color="#b03030", lw=0.7, ls="--")
        ax.axhline(FLOOR, color="0.6", lw=0.5, ls=":")
        ax.set_xlabel(r"$t/t_{end}$ of each run")
        ax.set_xlim(0, 1.02)
        ax.legend(loc="upper left", ncol=1)
    for ax in axes:
        ax.text(0.98, FLOOR / 1.6, "exact zeros (length 2π to the last bit) drawn at $10^{-17}$", ha="right",
                va="top", fontsize=6, color="0.4", transform=ax.get_yaxis_transform())
    axes[0].text(0.98, 1e-12, r"$10^{-12}$ (App. A)", ha="right", va="bottom", fontsize=6,
                 color="#b03030", transform=axes[0].get_yaxis_transform())
    axes[0].set_ylabel(r"$|\ell(t)-2\pi|/2\pi$")
    axes[0].set_ylim(FLOOR / 30, 1e-9)
    return fig


FIGURES = {"plot_fig10": fig10}
