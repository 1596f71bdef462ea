"""Fig. 10: the length constraint `eq:elltj` over time, by pressure and by resolution.

The runs are fixed-step runs of their own (the ``length`` group of the plan), not the
adaptive Fig. 3 runs. Every curve is one run, selected by its run id: two runs can share
(P, N, dt) (at P = 128 the panel-(a) run to self-contact and the panel-(b) run of the
resolution study), and joining them would mix two histories and two statuses.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .style import PAGE, status_note

FLOOR = 1e-17     # the row of exact zeros of the first run (an exact zero has no logarithm)
ZERO_STEP = 10 ** -0.5   # each further run's exact zeros one half-decade lower, so none hides another
BOUND = 1e-12     # the paper's bound (App. A)


def length_series(df, config):
    """The runs of each panel of Fig. 10: ``{"a": [(label, rows), ...], "b": [...]}``.

    Selects by ``panel`` and ``run`` (:func:`ringbuckle.analysis.tables.tabulate_length`),
    one entry per run, labelled with the run's own status; ordered by P (a) or by the
    config's resolutions (b).
    """
    if "panel" not in df:
        raise ValueError("length_error.csv has no 'panel' column (written by tabulate_length): rebuild it")
    out = {}
    for panel, key in (("a", "P"), ("b", "N")):
        runs = df[df["panel"].astype(str).str.contains(panel)]
        items = []
        for rid, g in runs.groupby("run", sort=False):
            g = g.sort_values("t")
            r0 = g.iloc[0]
            what = f"P = {r0['P']:g}" if panel == "a" else f"N = {int(r0['N'])}, Δt = {r0['dt']:g}"
            note = status_note(r0["status"], r0["contact_time"]) or f"completed, $t_{{end}}$ = {g['t'].max():.3g}"
            items.append((f"{what}: {note}", g, (r0["P"], r0["N"], -r0["dt"])))
        out[panel] = [(lab, g) for lab, g, _ in sorted(items, key=lambda item: item[2])]
    return out


def _draw(ax, series, markers, logt):
    every = max(1, int(np.median([len(g) for _, g in series]) // 30)) if series else 1
    for k, ((lab, g), mk) in enumerate(zip(series, markers)):
        t, e = g["t"].to_numpy(float), g["rel_length_error"].to_numpy(float)
        keep = t > 0 if logt else np.ones(t.size, bool)
        t, e = t[keep], e[keep]
        zero = FLOOR * ZERO_STEP ** k
        # the exact zeros of run k on a row of their own, so no run hides under another
        ax.plot(t, np.where(e > 0, e, zero), ls="-", lw=0.6, marker=mk, ms=3, mfc="none",
                markevery=every, label=lab)
    ax.set_yscale("log")
    if logt:
        ax.set_xscale("log")
    ax.axhline(BOUND, color="#b03030", lw=0.7, ls="--")
    lowest = FLOOR * ZERO_STEP ** max(0, len(series) - 1)
    ax.axhspan(lowest / 3, FLOOR * 1.8, color="0.93", lw=0, zorder=0)
    ax.text(0.98, FLOOR * 2.2, "exact zeros (length 2π to the last bit), one row per run", ha="right",
            va="bottom", fontsize=6, color="0.4", transform=ax.get_yaxis_transform())
    ax.set_ylim(lowest / 8, 1e-9)
    ax.legend(loc="upper left", ncol=1)


def fig10(tables, config):
    """|ℓ(t) − 2π|/2π vs t: (a) P = 8, 32, 128 at the default resolution; (b) P = 128, three (N, dt)."""
    series = length_series(tables["length_error"], config)
    res = config["resolution"]
    fig, axes = plt.subplots(1, 2, figsize=(PAGE, PAGE * 0.34), sharey=True)
    markers = ["o", "s", "^", "D", "v", "<"]
    # (a) spans t = 0.19 (P = 128) to 2.6 (P = 8): a log t axis keeps every run readable
    _draw(axes[0], series["a"], markers, logt=True)
    _draw(axes[1], series["b"], markers, logt=False)
    axes[0].set_title(f"(a) fixed steps, N = {res['nodes']}, Δt = {res['dt']:g}")
    axes[1].set_title(f"(b) fixed steps, P = {config['length']['resolution_pressure']:g}")
    axes[0].set_xlabel(r"$t$ (log scale)")
    axes[1].set_xlabel(r"$t$")
    axes[1].set_xlim(left=0)
    axes[1].xaxis.set_major_locator(plt.MaxNLocator(5))
    axes[0].text(0.98, BOUND, r"$10^{-12}$ (App. A)", ha="right", va="bottom", fontsize=6,
                 color="#b03030", transform=axes[0].get_yaxis_transform())
    axes[0].set_ylabel(r"$|\ell(t)-2\pi|/2\pi$")
    return fig


FIGURES = {"plot_fig10": fig10}
