"""Fig. 15: which mode-statistics conclusions depend on the grid N, the noise amplitude eps and the threshold.

Reads ``mode_statistics_sensitivity.csv`` (:func:`ringbuckle.analysis.mode_statistics.sensitivity_table`):
per variant, the runs pooled over its pressures above ``theory.linear.LARGE_P`` (or its one
pressure there), beside the main runs of the same seeds.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..theory import linear
from .style import BLUE, GOLD, PAGE, label

RED = "#c0392b"
#: the table's conclusion keys (analysis.mode_statistics.CONCLUSIONS) in words
NAMES = {"within_1": "within 1 lobe (>= 95 %)", "majority_n_star": "n* in a majority",
         "fewer_lobes": "bias to fewer lobes"}
#: panel order, axis label and scale of each parameter
PARAMETERS = (("N", r"grid nodes $N$", "log2"), ("eps", r"noise amplitude $\varepsilon$", "log"),
              ("threshold", "visibility threshold (max radial deviation)", "log"))


def pooled_rows(sens):
    """Per variant the pooled row, or its single row above LARGE_P; sorted by parameter and value."""
    rows = []
    for _, g in sens.groupby("variant", sort=True):
        pooled = g[g["P"] == "pooled"]
        if len(pooled):
            rows.append(pooled.iloc[0])
            continue
        big = g[g["P"] != "pooled"]
        big = big[big["P"].astype(float) > linear.LARGE_P]
        if len(big) == 1:
            rows.append(big.iloc[0])
    if not rows:
        return sens.iloc[0:0]
    return pd.DataFrame(rows).sort_values(["parameter", "value"]).reset_index(drop=True)


def _bars(ax, x, y, lo, hi, **kw):
    y, lo, hi = (np.asarray(v, float) for v in (y, lo, hi))
    ax.errorbar(x, y, yerr=np.vstack([y - lo, hi - y]), capsize=1.5, lw=0.7, ms=3, **kw)


def main_values(config):
    """The main runs' N, eps and threshold (config sections resolution, noise, mode_selection)."""
    return {"N": config.get("resolution", {}).get("nodes"), "eps": config.get("noise", {}).get("eps"),
            "threshold": config.get("mode_selection", {}).get("visible_threshold")}


def fig15(tables, config):
    """Top: fractions |n - n*| <= 1 and n = n* (Wilson 95 %); bottom: mean n - n* (Student-t 95 %)
    with the per-seed linear predictions (eq:Sigma, grid sigma_h). Filled: the variant; open, at the
    main runs' value: the main runs of the same seeds. A panel's title lists the conclusions whose
    verdict differs from the main runs' (``depends`` of the table)."""
    sens = pooled_rows(tables["sensitivity"])
    ref = main_values(config)
    fig, axes = plt.subplots(2, 3, figsize=(PAGE, PAGE * 0.55), sharey="row")
    for j, (kind, xlabel, scale) in enumerate(PARAMETERS):
        top, bot = axes[0, j], axes[1, j]
        g = sens[sens["parameter"] == kind]
        bot.set_xlabel(xlabel)
        label(top, "abc"[j])
        if not len(g):
            top.text(0.5, 0.5, "no variant above LARGE_P in this build\n(mode_statistics.converged, eps_variants)",
                     ha="center", va="center", transform=top.transAxes, fontsize="small")
            continue
        x = g["value"].to_numpy(float)
        x0 = float(ref[kind]) if ref.get(kind) is not None else None
        for key, color, marker, text in (("frac_within_1", BLUE, "^", r"$|n - n^*| \leq 1$"),
                                         ("frac_n_star", RED, "s", r"$n = n^*$")):
            _bars(top, x, g[key], g[f"{key}_lo"], g[f"{key}_hi"], fmt=marker, color=color, label=text)
            if x0 is not None:
                top.plot(np.full(len(g), x0), g[f"main_{key}"], marker, mfc="none", color=color, ms=3, lw=0)
        _bars(bot, x, g["mean_n_minus_n_star"], g["mean_lo"], g["mean_hi"], fmt="o", color="k",
              label="simulations (filled)")
        if x0 is not None:
            bot.plot(np.full(len(g), x0), g["main_mean_n_minus_n_star"], "o", mfc="none", color="k", ms=3, lw=0,
                     label="main runs of the same seeds (open)")
        bot.plot(x, g["predicted_mean_n_minus_n_star"], "D", mfc="none", color=GOLD, ms=4, lw=0,
                 label="linear prediction, eq:Sigma")
        bot.plot(x, g["predicted_grid_mean_n_minus_n_star"], "x", color=GOLD, ms=4, lw=0,
                 label=r"linear prediction, grid $\sigma_h$")
        bot.axhline(0.0, color="0.6", lw=0.5)
        top.axhline(0.95, color=BLUE, lw=0.4, ls=":")
        ticks = sorted(set(x) | ({x0} if x0 is not None else set()))
        for ax in (top, bot):
            ax.set_xscale("log", base=2 if scale == "log2" else 10)
            ax.set_xticks(ticks)
            ax.set_xticklabels([f"{v:g}" for v in ticks])
            ax.minorticks_off()
            ax.set_xlim(min(ticks) / 1.5, max(ticks) * 1.5)
        dep = sorted({d for s in g["depends"] for d in str(s).split(";") if d and d != "none"})
        top.set_title("verdicts that change:\n" + (", ".join(NAMES.get(d, d) for d in dep) if dep else "none"),
                      fontsize="small")
    axes[0, 0].set_ylabel("fraction of runs")
    axes[1, 0].set_ylabel(r"mean $n - n^*$")
    axes[0, 0].set_ylim(0, 1.05)
    axes[0, 0].legend(loc="lower left", fontsize="x-small")
    axes[1, 0].legend(loc="lower left", fontsize="x-small")
    fig.tight_layout()
    return fig


FIGURES = {"plot_fig15": fig15}
