"""Figures of the statistics study: mode selection as statistics (fig12) and the coarsening (fig13)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..theory import linear
from .style import BLUE, GOLD, PAGE, label

RED = "#c0392b"


def _p_axis(ax, Pmin, Pmax):
    ax.set_xscale("log")
    ax.set_xticks([3, 10, 30, 100, 300])
    ax.set_xticklabels(["3", "10", "30", "100", "300"])
    ax.minorticks_off()
    ax.set_xlim(Pmin, Pmax)


def fig12(tables, config):
    """(a) observed frequency of each n vs P (marker area), predicted P(n|P), n*, n_c, (P/2)^(1/2);
    (b) per-seed agreement of prediction and simulation, and the fractions n = n*, |n - n*| <= 1."""
    dist = tables["distribution"]
    summ = tables["summary"]
    main = summ[summ["variant"] == "main"].sort_values("P")
    fig, (a, b) = plt.subplots(1, 2, figsize=(PAGE, PAGE * 0.40))
    Pmin, Pmax = 3.0, max(330.0, float(dist["P"].max()) * 1.15)
    Pg = np.geomspace(Pmin + 1e-6, Pmax, 600)
    a.plot(Pg, linear.continuous_mode(Pg), "k-", lw=0.9, label=r"$n_c$")
    a.plot(Pg, linear.asymptotic_mode(Pg), "k--", lw=0.7, label=r"$(P/2)^{1/2}$")
    a.plot(Pg, [linear.most_unstable_mode(p)[0] for p in Pg], color=RED, lw=0.6, drawstyle="steps-mid",
           label=r"$n^*$")
    scale = 160.0
    pr = dist[dist["predicted_fraction"] > 0]
    a.scatter(pr["P"], pr["n"], s=scale * pr["predicted_fraction"], facecolors="none", edgecolors=GOLD,
              lw=0.9, zorder=3, label=f"linear prediction ({int(dist['prediction_seeds'].iloc[0])} seeds)")
    ob = dist[dist["observed_count"] > 0]
    a.scatter(ob["P"], ob["n"], s=scale * ob["observed_fraction"], color=BLUE, alpha=0.6, lw=0, zorder=4,
              label=f"simulations ({int(main['runs'].max())} seeds per P)")
    _p_axis(a, Pmin, Pmax)
    a.set_yscale("log")
    ticks = [2, 3, 4, 5, 6, 8, 10, 12, 14]
    a.set_yticks(ticks)
    a.set_yticklabels([str(t) for t in ticks])
    a.minorticks_off()
    a.set_ylim(1.7, max(16.0, float(dist["n"].max()) + 1))
    a.set_xlabel(r"$P$")
    a.set_ylabel(r"lobe count $n$ at first visibility")
    a.legend(loc="upper left", bbox_to_anchor=(0.0, 0.93), markerscale=0.6)
    label(a, "a")
    off = {"agreement": 1.0, "frac_n_star": 0.96, "frac_within_1": 1.04}
    for key, color, marker, text in (("agreement", "k", "o", "prediction = simulation (per seed)"),
                                     ("frac_n_star", RED, "s", r"$n = n^*$"),
                                     ("frac_within_1", BLUE, "^", r"$|n - n^*| \leq 1$")):
        P = main["P"].to_numpy(float) * off[key]
        y = main[key].to_numpy(float)
        err = np.vstack([y - main[f"{key}_lo"].to_numpy(float), main[f"{key}_hi"].to_numpy(float) - y])
        b.errorbar(P, y, yerr=err, fmt=marker, ms=3, color=color, lw=0.7, capsize=1.5, label=text)
    if "predicted_frac_n_star" in main:
        b.plot(main["P"], main["predicted_frac_n_star"], color=RED, lw=0.7, ls=":",
               label=r"$n = n^*$, linear prediction (many seeds)")
        b.plot(main["P"], main["predicted_frac_within_1"], color=BLUE, lw=0.7, ls=":",
               label=r"$|n - n^*| \leq 1$, linear prediction")
    _p_axis(b, Pmin, Pmax)
    b.set_ylim(0, 1.12)
    b.set_xlabel(r"$P$")
    b.set_ylabel("fraction of seeds (95 % Wilson interval)")
    b.legend(loc="lower left", fontsize=5.5)
    label(b, "b")
    fig.tight_layout()
    return fig


def fig13(tables, config):
    """(a) crests vs sigma_max t per P (median over seeds, range shaded); (b) space-time crests of the
    example run with its mergers; (c) d(s) around the first merger of the example run."""
    counts, events, crests, shapes = tables["counts"], tables["events"], tables["crests"], tables["shapes"]
    summ = tables["coarsening"]
    ex = config["coarsening"]["example"]
    fig, axes = plt.subplots(1, 3, figsize=(PAGE, PAGE * 0.36))
    a, b, c = axes
    pressures = sorted(counts["P"].unique())
    cmap = plt.get_cmap("viridis")
    for i, P in enumerate(pressures):
        g = counts[(counts["P"] == P) & (counts["crests"] > 0)]
        col = cmap(i / max(1, len(pressures) - 1))
        grid = np.round(g["sigma_t"] * 4) / 4            # common sigma t bins of 1/4 growth time
        q = g.groupby(grid)["crests"].agg(["median", "min", "max", "count"])
        q = q[q["count"] >= max(1, summ[summ["P"] == P].shape[0] // 2)]
        a.plot(q.index, q["median"], color=col, lw=1.0, label=f"P = {P:g} (n* = {linear.most_unstable_mode(P)[0]})")
        a.fill_between(q.index, q["min"], q["max"], color=col, alpha=0.15, lw=0)
    a.set_xlabel(r"$\sigma_{\max} t$")
    a.set_ylabel("crests (median over seeds, range)")
    a.legend(loc="upper right", fontsize=5.5)
    label(a, "a")
    cr = crests[np.isclose(crests["P"], ex["pressure"]) & (crests["seed"] == ex["seed"])]
    for _, tr in cr.groupby("track"):
        b.plot(tr["s"], tr["sigma_t"], ".", ms=1.2, color="k")
    ev = events[np.isclose(events["P"], ex["pressure"]) & (events["seed"] == ex["seed"]) & (events["kind"] == "merge")]
    b.scatter(ev["s"], ev["sigma_t"], s=28, facecolors="none", edgecolors=RED, lw=1.0, zorder=4,
              label=f"merger ({len(ev)})")
    b.set_xlim(0, 2 * np.pi)
    b.set_xticks([0, np.pi, 2 * np.pi])
    b.set_xticklabels(["0", r"$\pi$", r"$2\pi$"])
    b.set_xlabel(r"crest position $s$")
    b.set_ylabel(r"$\sigma_{\max} t$")
    b.set_title(f"P = {ex['pressure']:g}, seed {ex['seed']}", fontsize=7)
    b.legend(loc="lower right")
    label(b, "b")
    sh = shapes[np.isclose(shapes["P"], ex["pressure"]) & (shapes["seed"] == ex["seed"])]
    if len(sh):
        s0 = float(sh["event_s"].iloc[0])
        for role, color in (("before", "0.6"), ("last", BLUE), ("merged", RED), ("after", "k")):
            h = sh[sh["role"] == role].sort_values("s")
            if not len(h):
                continue
            ds = (h["s"].to_numpy() - s0 + np.pi) % (2 * np.pi) - np.pi     # centred on the vanished crest
            o = np.argsort(ds)
            c.plot(ds[o], -h["d"].to_numpy()[o], color=color, lw=0.9,
                   label=rf"$\sigma t$ = {h['sigma_t'].iloc[0]:.2f} ({role})")
        c.axvline(0, color="0.8", lw=0.5)
        c.set_xlim(-2.2 * np.pi / max(1, int(summ["n_star"].max())), 2.2 * np.pi / max(1, int(summ["n_star"].max())))
        c.set_xlabel(r"$s - s_{\rm merger}$")
        c.set_ylabel(r"inward displacement $-d$")
        c.legend(loc="best", fontsize=5)
    else:
        c.text(0.5, 0.5, "no merger in the example run", ha="center", transform=c.transAxes)
    label(c, "c")
    fig.tight_layout()
    return fig


FIGURES = {"plot_fig12": fig12, "plot_fig13": fig13}
