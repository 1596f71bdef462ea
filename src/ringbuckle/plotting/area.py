"""Fig. 8: the area change of the seeded modes and the error of the area law `eqn:DeltaAPredMSA`.

One line style, one meaning, in every panel: solid = numerics at the study's N, thin light =
numerics at a coarser N, dashed = theory or reference slope. The dips of (c) are the zero
crossings of the error c₂α² + c₄α⁴: c₂ is the discretisation error (∝ N⁻²), so the dip sits at
α² = −c₂/c₄ and moves as 1/N (α ≈ 0.03 at N = 256, 0.06 at N = 128).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import BLUE, GOLD, PAGE, STATUS_MARK, label

THEORY = dict(ls="--", lw=0.9)
COARSE = dict(lw=0.7, alpha=0.5)


def growing(g):
    """The growing phase of a run: up to the first maximum of alpha."""
    g = g.sort_values("t")
    return g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]


def dip(g):
    """(alpha, error) at the deepest interior minimum of |error| (a sign change of the error), or None."""
    e, a = g["abs_error"].to_numpy(float), g["alpha"].to_numpy(float)
    if e.size < 3:
        return None
    k = 1 + int(np.argmin(e[1:-1]))
    # a zero crossing is a minimum far below both ends of the curve around it
    return (a[k], e[k]) if e[k] < 0.1 * min(e[:k].max(), e[k:].max()) else None


def _case(axes, all_n, n, P, c, n_main):
    df = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P)]
    g = growing(df[df["N"] == n_main])
    if not len(g):
        return []
    lab = f"P = {P:g} (n = {n}){STATUS_MARK.get(g['status'].iloc[0], '')}"
    a2 = g["alpha"] ** 2
    axes[0].plot(a2, g["dA_over_A_num"], color=c, lw=1.1, label=lab)
    axes[0].plot(a2, (n * n - 1) / 2 * a2, color=c, **THEORY)
    pos = g["dA_over_A_num"] > 0
    axes[1].semilogy(g["t_minus_t1pct"][pos], g["dA_over_A_num"][pos], color=c, lw=1.1)
    tt = g["t_minus_t1pct"].to_numpy()
    early = tt[tt <= 0.5]
    axes[1].semilogy(early, 0.01 * np.exp(2 * g["sigma_theory"].iloc[0] * early), color=c, **THEORY)
    dips = []
    e = g[g["abs_error"] > 0]
    axes[2].loglog(e["alpha"], e["abs_error"], color=c, lw=1.1)
    dips.append(dip(e))
    for N in sorted(set(all_n["N"]) - {n_main}):
        h = growing(df[df["N"] == N])
        h = h[h["abs_error"] > 0]
        if len(h):
            axes[2].loglog(h["alpha"], h["abs_error"], color=c, **COARSE)
            dips.append(dip(h))
    return [d for d in dips if d is not None]


def fig08(tables, config):
    """Area change: (a) vs α², (b) vs t − t_1% with exp(2σt), (c) error vs α with slope 4."""
    all_n = tables["area"]
    n_main = config["resolution"]["nodes"]
    cases = [(c["n"], c["shape_pressure"]) for c in config["seeded"]["modes"]]
    colours = [GOLD, BLUE, "#7f3fbf", "#2e8b57"]
    fig, axes = plt.subplots(1, 3, figsize=(PAGE, PAGE * 0.3))
    dips = []
    for (n, P), c in zip(cases, colours):
        dips += _case(axes, all_n, n, P, c, n_main)
    if dips:
        axes[2].plot(*np.transpose(dips), "o", ms=4, mfc="none", mec="0.3", mew=0.6)
        axes[2].text(0.97, 0.03, "circled dips: the error c$_2\\alpha^2$ + c$_4\\alpha^4$ changes sign;\n"
                     "c$_2\\propto N^{-2}$ (grid), so the dip moves as $1/N$", transform=axes[2].transAxes,
                     ha="right", va="bottom", fontsize=5.5, color="0.3")
    df = all_n[all_n["N"] == n_main]
    a = np.geomspace(0.02, 0.3, 10)
    ref = df["abs_error"][df["alpha"].between(0.1, 0.12)].median()
    if np.isfinite(ref) and ref > 0:
        axes[2].loglog(a, ref * (a / 0.11) ** 4, color="k", **THEORY)
    axes[0].set_xlabel(r"$\alpha(t)^2$")
    axes[0].set_ylabel(r"$\Delta A/A(0)$")
    axes[1].set_xlabel(r"$t - t_{1\%}$")
    axes[1].set_ylabel(r"$\Delta A/A(0)$")
    axes[2].set_xlabel(r"$\alpha(t)$")
    axes[2].set_ylabel(r"$|\Delta A/A(0) - (n^2-1)\alpha^2/2|$")
    axes[2].set_ylim(bottom=1e-12)   # room for the note under the dips
    for ax, letter in zip(axes, "abc"):
        label(ax, letter)
    axes[0].set_xlim(left=0)
    axes[0].set_ylim(bottom=0)
    fig.tight_layout(w_pad=1.0)
    # one key for the three panels, below them
    h, lab = axes[0].get_legend_handles_labels()
    h += [plt.Line2D([], [], color="0.3", lw=1.1), plt.Line2D([], [], color="0.3", **COARSE),
          plt.Line2D([], [], color="0.3", **THEORY)]
    coarse = ", ".join(f"{N}" for N in sorted(set(all_n["N"]) - {n_main}))
    lab += [f"solid: numerics, N = {n_main}", f"thin, light: N = {coarse} (c)" if coarse else "",
            r"dashed: theory, (a) $(n^2-1)\alpha^2/2$, (b) $0.01\,e^{2\sigma t}$, (c) $\propto\alpha^4$"]
    keep = [i for i, t in enumerate(lab) if t]
    fig.legend([h[i] for i in keep], [lab[i] for i in keep], loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=3, fontsize=6.5)
    return fig


FIGURES = {"plot_fig08": fig08}
