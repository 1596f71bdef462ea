"""Fig. 11: the weakly nonlinear orbit over many periods with both time schemes.

Top row: α_num(t) (`eqn:AlphaNum`) of the BDF2 and the nondissipative runs, and the
amplitude equation `eq:ampEq` (closed form, :func:`ringbuckle.theory.wna.amplitude`),
one column per case (n, ΔP). Bottom row: E(t) − E(0) of both runs
(:mod:`ringbuckle.model.energy`). Only the runs at the study's own N are drawn.
"""

from __future__ import annotations

import string

import matplotlib.pyplot as plt

from .style import BLUE, GOLD, PAGE, STATUS_MARK, label

SCHEME_STYLE = {"bdf2": dict(color=GOLD, lw=1.0, ls="-"),
                "nondissipative": dict(color=BLUE, lw=0.8, ls="--")}


def fig11(tables, config):
    """α(t) of both schemes and of the amplitude equation; E(t) − E(0) of both."""
    c = config["long_time"]
    df = tables["series"]
    df = df[df["nodes"] == c["nodes"]]
    cases = sorted({(int(n), float(dp)) for n, dp in zip(df["n"], df["delta_pressure"])})
    ncol = max(1, len(cases))
    fig, axes = plt.subplots(2, ncol, figsize=(PAGE, PAGE * 0.55), squeeze=False)
    for j, (n, dp) in enumerate(cases):
        g = df[(df["n"] == n) & (df["delta_pressure"] == dp)]
        ax, ae = axes[0, j], axes[1, j]
        first = True
        for scheme, gs in g.groupby("scheme"):
            gs = gs.sort_values("t")
            if first:
                ax.plot(gs["t"], gs["alpha_theory"], color="k", lw=0.6, ls=":", label="amplitude equation")
                first = False
            tag = scheme + STATUS_MARK.get(gs["status"].iloc[0], "")
            ax.plot(gs["t"], gs["alpha"], label=tag, **SCHEME_STYLE.get(scheme, {}))
            ae.plot(gs["t"], gs["energy_change"], label=tag, **SCHEME_STYLE.get(scheme, {}))
        ax.set_title(rf"$n={n}$, $\Delta P={dp:g}$")
        ax.set_xlabel(r"$t$")
        ae.set_xlabel(r"$t$")
        ae.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
        label(ax, string.ascii_lowercase[j % 26])
        label(ae, string.ascii_lowercase[(ncol + j) % 26])
    axes[0, 0].set_ylabel(r"$\alpha_{\rm num}$")
    axes[1, 0].set_ylabel(r"$E(t)-E(0)$")
    axes[0, -1].legend(loc="upper right", fontsize=6)
    axes[1, -1].legend(loc="lower left", fontsize=6)
    fig.tight_layout()
    return fig


FIGURES = {"plot_fig11": fig11}
