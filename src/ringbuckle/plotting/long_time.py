"""Fig. 11: the weakly nonlinear orbit over many periods with each time scheme.

Top row: α_num(t) (`eqn:AlphaNum`) of the BDF2, the trapezoidal and the RATTLE runs, and the
amplitude equation `eq:ampEq` (closed form, :func:`ringbuckle.theory.wna.amplitude`),
one column per case (n, ΔP). Bottom row: E(t) − E(0) of both runs, with
E = K + B + P·A (:mod:`ringbuckle.model.energy`). Only the runs at the study's own N are drawn.

For a case with n > 2, mode 2 is unstable as well whenever P > p_2 = 3 (`eq:Sigma`): it grows
from its explicit seed (``long_time.perturb_amplitudes``) at σ₂ and ends the orbit. When ``long_time_series.csv`` has a
``mode2_amplitude`` column, that amplitude is drawn on a log axis at the right of the α panel,
with the linear growth e^{σ₂ t} beside it.
"""

from __future__ import annotations

import math
import string

import matplotlib.pyplot as plt
import numpy as np

from ..io import RunStatus
from ..theory import linear
from .style import BLUE, GOLD, PAGE, STATUS_MARK, label, power_of_ten

SCHEME_STYLE = {"bdf2": dict(color=GOLD, lw=1.0, ls="-"),
                "nondissipative": dict(color=BLUE, lw=0.8, ls="--"),
                "rattle": dict(color="#3a8f4a", lw=0.9, ls="-.")}
SCHEME_NAME = {"bdf2": "BDF2 (the paper's scheme)", "nondissipative": "trapezoidal rule (unstable on long runs)",
               "rattle": "RATTLE (symplectic, chain of chords)"}
MODE2 = "mode2_amplitude"
LINEAR_LIMIT = 1e-3   # the mode-2 amplitude is anchored to e^{σ₂ t} where it is still this small


def _mode2(ax, g, P):
    """The mode-2 amplitude of each scheme on a right log axis, and e^{σ₂ t} through it."""
    ar = ax.twinx()
    for scheme, gs in g.groupby("scheme"):
        gs = gs.sort_values("t")
        amp = gs[MODE2].to_numpy(float)
        ar.semilogy(gs["t"], np.where(amp > 0, amp, np.nan), color="0.45", lw=0.7,
                    ls=SCHEME_STYLE.get(scheme, {}).get("ls", "-"))
    gs = g[g["scheme"] == g["scheme"].iloc[0]].sort_values("t")
    t, amp = gs["t"].to_numpy(float), gs[MODE2].to_numpy(float)
    small = np.flatnonzero((amp > 0) & (amp < LINEAR_LIMIT))
    sigma2 = math.sqrt(max(linear.sigma2(2, P), 0.0))
    if small.size and sigma2 > 0:
        k = small[-1]
        ar.semilogy(t, amp[k] * np.exp(sigma2 * (t - t[k])), color="0.45", lw=0.6, ls=":")
    ar.set_ylim(1e-12, 1.0)
    ar.set_ylabel("mode-2 amplitude (grey)\n" rf"dotted: $e^{{\sigma_2 t}}$, $\sigma_2$ = {sigma2:.2g}",
                  fontsize=6, color="0.35")
    ar.tick_params(axis="y", colors="0.35", labelsize=6)
    return ar


def fig11(tables, config):
    """α(t) of both schemes and of the amplitude equation; E(t) − E(0) of both."""
    c = config["long_time"]
    df = tables["series"]
    df = df[df["nodes"] == c["nodes"]]
    if "perturb_amplitude" in df and c.get("perturb_amplitudes"):
        # the long_time group's runs (both schemes, the first seed amplitude of the modes unstable
        # besides n); the other amplitudes are BDF2-only runs for the contact-time claim
        df = df[df["perturb_amplitude"].isin([0.0, float(c["perturb_amplitudes"][0])])]
    cases = sorted({(int(n), float(dp)) for n, dp in zip(df["n"], df["delta_pressure"])})
    ncol = max(1, len(cases))
    fig, axes = plt.subplots(2, ncol, figsize=(PAGE, PAGE * 0.55), squeeze=False)
    for j, (n, dp) in enumerate(cases):
        g = df[(df["n"] == n) & (df["delta_pressure"] == dp)]
        ax, ae = axes[0, j], axes[1, j]
        ref = g[g["scheme"] == g["scheme"].iloc[0]].sort_values("t")
        ax.plot(ref["t"], ref["alpha_theory"], color="k", lw=0.6, ls=":", label="amplitude equation (closed form)")
        scale = power_of_ten(g["energy_change"])
        for scheme, gs in g.groupby("scheme"):
            gs = gs.sort_values("t")
            status = gs["status"].iloc[0]
            tag = SCHEME_NAME.get(scheme, scheme)
            ax.plot(gs["t"], gs["alpha"], label=tag, **SCHEME_STYLE.get(scheme, {}))
            ae.plot(gs["t"], gs["energy_change"] / 10.0 ** scale, label=tag, **SCHEME_STYLE.get(scheme, {}))
            if status != RunStatus.COMPLETED:
                ax.plot(gs["t"].iloc[-1], gs["alpha"].iloc[-1], "x", color=SCHEME_STYLE[scheme]["color"], ms=4)
        ends = sorted({STATUS_MARK.get(s, s).strip(" ()") for s in g["status"]} - {""})
        P = n * n - 1 + dp
        seeds = sorted({float(a) for a in g["perturb_amplitude"]} - {0.0}) if "perturb_amplitude" in g else []
        why = ("" if not (n > 2 and linear.sigma2(2, P) > 0) else
               f" (mode 2, seeded at {seeds[0]:.0e})" if seeds else " (mode 2 from round-off)")
        ax.set_title(rf"$n={n}$, $\Delta P={dp:g}$ ($P$ = {P:g})" + (f"\n× : {', '.join(ends)}{why}" if ends else ""))
        if n > 2 and MODE2 in g:
            _mode2(ax, g, P)
        ax.set_xlabel(r"$t$")
        ae.set_xlabel(r"$t$")
        ae.set_ylabel(rf"$E(t)-E(0)$ [$10^{{{scale}}}$]" if scale else r"$E(t)-E(0)$")
        label(ax, string.ascii_lowercase[j % 26])
        label(ae, string.ascii_lowercase[(ncol + j) % 26])
    axes[0, 0].set_ylabel(r"$\alpha_{\rm num}$")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    h, lab = axes[0, 0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=3, bbox_to_anchor=(0.5, 0.0))
    fig.text(0.5, -0.035, f"fixed steps, N = {c['nodes']}, Δt = {c['dt']:g}, α(0) = {c['alpha0']:g};  "
             r"$E = K + B + P A$: kinetic + bending energy + pressure × enclosed area (conserved by the "
             "exact dynamics)", ha="center", va="top", fontsize=6.5)
    return fig


FIGURES = {"plot_fig11": fig11}
