"""Fig. 14: the mode selected under a ramped pressure against tau sigma_max(P_f).

The note under the panels states the runs' resolution and shared seeds, and why the count rises
above n* near τσ ≈ 2 (:mod:`ringbuckle.theory.ramp`: the adiabatic growth of the oscillating modes).

Reads ``loading_rate.csv`` (one row per run) and ``loading_rate_prediction.csv``
(:mod:`ringbuckle.analysis.loading_rate`); one panel per final pressure P_f.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import BLUE, PAGE, label, step_control

RED = "#c0392b"


def fig14(tables, config):
    """Selected mode vs tau sigma_max: runs (jittered) with median and IQR, prediction, n*, quasi-static 2."""
    df = tables["runs"]
    pred = tables["prediction"]
    pressures = sorted(df["P_f"].unique())
    fig, axes = plt.subplots(1, len(pressures), figsize=(PAGE, PAGE * 0.34), squeeze=False)
    for k, (ax, P) in enumerate(zip(axes[0], pressures)):
        g = df[df["P_f"] == P]
        xs = np.sort(g["tau_sigma"].unique())
        step = np.log(xs[1] / xs[0]) if xs.size > 1 else 1.0
        seeds = sorted(g["seed"].unique())
        jit = {s: np.exp(0.25 * step * ((i + 0.5) / len(seeds) - 0.5)) for i, s in enumerate(seeds)}
        seen = g[g["n_observed"].notna()]
        ax.scatter(seen["tau_sigma"] * seen["seed"].map(jit), seen["n_observed"].astype(float), s=7,
                   color=BLUE, alpha=0.35, lw=0, label="runs (every seed)")
        st = seen.groupby("tau_sigma")["n_observed"].quantile([0.25, 0.5, 0.75]).unstack()
        ax.errorbar(st.index, st[0.5], yerr=[st[0.5] - st[0.25], st[0.75] - st[0.5]], fmt="o", ms=3.5,
                    color=BLUE, capsize=1.5, lw=0.8, label="runs: median, IQR")
        same = g.dropna(subset=["n_predicted"]).groupby("tau_sigma")["n_predicted"].median()
        ax.plot(same.index, same.values, "s--", ms=2.5, color=RED, lw=0.7, label="linear theory, same seeds")
        gp = pred[pred["P_f"] == P].sort_values("tau_sigma")
        ax.plot(gp["tau_sigma"], gp["median"], "-", color="k", lw=0.9,
                label=f"linear theory, {int(gp['seeds'].iloc[0])} seeds (median, IQR)")
        ax.fill_between(gp["tau_sigma"], gp["q1"], gp["q3"], color="0.6", alpha=0.3, lw=0)
        ax.axhline(int(g["n_star"].iloc[0]), color=RED, lw=0.6, ls=":", label=r"$n^*$ (sudden load)")
        ax.axhline(2, color="0.3", lw=0.6, ls="-.", label="quasi-static limit $n = 2$")
        unseen = g[g["n_observed"].isna()]
        if len(unseen):
            ax.scatter(unseen["tau_sigma"], np.full(len(unseen), 1.5), marker="v", s=10, color="0.5",
                       label="not visible / failed")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\tau\,\sigma_{\max}(P_f)$")
        if k == 0:
            ax.set_ylabel("lobe count at first visibility")
        ax.set_title(f"$P_f = {P:g}$")
        top = max(float(np.nanmax(g["n_observed"].astype(float))) if len(seen) else 2,
                  float(gp["q3"].max()), int(g["n_star"].iloc[0]))
        ax.set_ylim(1.2, top + 1.5)
        ax.yaxis.set_major_locator(plt.MaxNLocator(integer=True))
        label(ax, "abc"[k % 3])
    h, lab = axes[0, 0].get_legend_handles_labels()
    uniq = dict(zip(lab, h))
    fig.legend(uniq.values(), uniq.keys(), loc="upper center", ncol=4, bbox_to_anchor=(0.5, -0.03))
    fig.text(0.5, -0.17, run_note(df), ha="center", va="top", fontsize=6.5)
    return fig


def run_note(df):
    """What the runs are (resolution, stepping, shared seeds) and why the count rises above n* near τσ ≈ 2."""
    nodes = ", ".join(str(int(N)) for N in sorted(df["N"].unique()))
    seeds = sorted(int(s) for s in df["seed"].unique())
    span = f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else ", ".join(map(str, seeds))
    return (f"runs: N = {nodes}, {step_control(df, by='P_f', name='$P_f$')}; "
            f"the same {len(seeds)} noise seeds ({span}) at every τ and $P_f$.\n"
            "The rise above n* near τσ ≈ 2 is in the linear theory too: until P(t) passes $p_k = k^2-1$, mode k "
            r"oscillates and its amplitude grows adiabatically as $(\omega_k(0)/\omega_k(t))^{1/2}$," "\n"
            "which favours the high modes; on slower ramps the head start of the low modes wins.")


FIGURES = {"plot_fig14": fig14}
