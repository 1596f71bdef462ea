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


PREDICTION = ("linear prediction ({seeds} seeds): each seed's noise\nprojected on the Fourier modes, "
              "each grown\nat its linear rate (eq:Sigma); no solver")
SIZE_KEY = (0.1, 0.5, 1.0)   # fractions of seeds shown in the disc-size key


def _frequency_panel(a, dist, main, Pmin, Pmax, nodes=None):
    Pg = np.geomspace(Pmin + 1e-6, Pmax, 600)
    a.plot(Pg, linear.continuous_mode(Pg), "k-", lw=0.9, label=r"$n_c$: fastest real mode number")
    a.plot(Pg, linear.asymptotic_mode(Pg), "k--", lw=0.7, label=r"$(P/2)^{1/2}$")
    a.plot(Pg, [linear.most_unstable_mode(p)[0] for p in Pg], color=RED, lw=0.6, drawstyle="steps-mid",
           label=r"$n^*$, most unstable integer mode")
    scale = 160.0
    ob = dist[dist["observed_count"] > 0]
    # simulations filled below, predictions as rings on top: a ring never tints a disc into a third colour
    a.scatter(ob["P"], ob["n"], s=scale * ob["observed_fraction"], color=BLUE, alpha=0.45, lw=0, zorder=3,
              label=f"simulations ({int(main['runs'].max())} seeds per P"
                    + (f", N = {nodes})" if nodes else ")"))
    pr = dist[dist["predicted_fraction"] > 0]
    a.scatter(pr["P"], pr["n"], s=scale * pr["predicted_fraction"], facecolors="none", edgecolors=GOLD,
              lw=0.9, zorder=4, label=PREDICTION.format(seeds=int(dist["prediction_seeds"].iloc[0])))
    for f in SIZE_KEY:
        a.scatter([], [], s=scale * f, color="0.6", lw=0, label=f"disc area: {100 * f:g} % of seeds")
    _p_axis(a, Pmin, Pmax)
    a.set_yscale("log")
    top = max(16.0, float(dist["n"].max()) * 1.2)     # the largest disc at the top stays whole
    ticks = [t for t in (2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 20) if t < top]
    a.set_yticks(ticks)
    a.set_yticklabels([str(t) for t in ticks])
    a.minorticks_off()
    a.set_ylim(1.7, top)
    a.set_xlabel(r"$P$")
    a.set_ylabel(r"lobe count $n$ at first visibility")
    a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=5.5)
    label(a, "a")


def _fractions_panel(b, main, Pmin, Pmax):
    # colour = source (blue simulations, gold linear prediction, black their per-seed agreement);
    # marker = quantity, as in (a)
    off = {"agreement": 1.0, "frac_n_star": 0.96, "frac_within_1": 1.04}
    for key, color, marker, face, text in (
            ("agreement", "k", "o", "k", "prediction = simulation, seed by seed"),
            ("frac_n_star", BLUE, "s", BLUE, r"simulations: $n = n^*$"),
            ("frac_within_1", BLUE, "^", "white", r"simulations: $|n - n^*| \leq 1$")):
        P = main["P"].to_numpy(float) * off[key]
        y = main[key].to_numpy(float)
        err = np.vstack([y - main[f"{key}_lo"].to_numpy(float), main[f"{key}_hi"].to_numpy(float) - y])
        b.errorbar(P, y, yerr=err, fmt=marker, ms=3, color=color, mfc=face, lw=0.7, capsize=1.5, label=text)
    if "predicted_frac_n_star" in main:
        b.plot(main["P"], main["predicted_frac_n_star"], color=GOLD, lw=0.9, ls="-",
               label=r"linear prediction: $n = n^*$")
        b.plot(main["P"], main["predicted_frac_within_1"], color=GOLD, lw=0.9, ls="--",
               label=r"linear prediction: $|n - n^*| \leq 1$")
    _p_axis(b, Pmin, Pmax)
    b.set_ylim(0, 1.08)
    b.set_xlabel(r"$P$")
    b.set_ylabel("fraction of seeds (95 % Wilson interval)")
    b.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1, fontsize=5.5)
    label(b, "b")


def fig12(tables, config):
    """(a) observed frequency of each n vs P (marker area), predicted P(n|P), n*, n_c, (P/2)^(1/2);
    (b) per-seed agreement of prediction and simulation, and the fractions n = n*, |n - n*| <= 1."""
    dist = tables["distribution"]
    summ = tables["summary"]
    main = summ[summ["variant"] == "main"].sort_values("P")
    fig, (a, b) = plt.subplots(1, 2, figsize=(PAGE, PAGE * 0.55))
    Pmin, Pmax = 3.0, max(330.0, float(dist["P"].max()) * 1.25)   # room for the largest P's discs
    nodes = (config or {}).get("resolution", {}).get("nodes")
    _frequency_panel(a, dist, main, Pmin, Pmax, nodes)
    _fractions_panel(b, main, Pmin, Pmax)
    fig.subplots_adjust(left=0.08, right=0.99, top=0.98, bottom=0.36, wspace=0.25)
    note = grid_check_note(summ, nodes)
    if note:
        fig.text(0.5, 0.005, note, ha="center", va="bottom", fontsize=7)
    return fig


def grid_check_note(summ, nodes):
    """The finer-grid reruns of the same seeds (variants ``N=M``, M > the main N), as one line:
    in how many seeds each gives the main run's lobe count (``same`` of ``compared_main``)."""
    if not nodes or "same" not in summ:
        return ""
    parts = []
    for variant, g in summ[summ["variant"].astype(str).str.startswith("N=")].groupby("variant"):
        m = int(str(variant)[2:])
        if m > nodes and g["compared_main"].sum() > 0:
            parts.append(f"N = {m}: {int(g['same'].sum())} of {int(g['compared_main'].sum())} seeds "
                         f"(P = {g['P'].min():g}-{g['P'].max():g})")
    return ("the same seeds on finer grids (the same noise, resampled) give the count of N = "
            f"{nodes} in " + "; ".join(parts)) if parts else ""


BIN = 0.25   # sigma_max t bins of a quarter growth time, common to the runs of one P


def surviving_median(g, runs):
    """Crest count per sigma_max t bin over the runs still going: median, quartiles, runs left.

    Each run contributes one value per bin (its median over the frames in the bin), so a bin
    counts runs, not frames; the median stops at the first bin where fewer than half of the
    ``runs`` of this P remain (later medians would be those of the few longest-lived runs),
    counted from the first bin where at least half have become visible.
    """
    grid = np.round(g["sigma_t"] / BIN) * BIN
    per_run = g.groupby([grid, g["run"]])["crests"].median()
    q = per_run.groupby(level=0).agg(median="median", q1=lambda v: v.quantile(0.25),
                                     q3=lambda v: v.quantile(0.75), left="count")
    enough = q["left"].to_numpy() >= runs / 2
    if not enough.any():
        return q.iloc[:0]
    first = int(np.argmax(enough))
    short = np.flatnonzero(~enough[first:])
    return q.iloc[first: first + short[0]] if short.size else q.iloc[first:]


def _counts_panel(a, counts, summ):
    pressures = sorted(counts["P"].unique())
    cmap = plt.get_cmap("viridis")
    for i, P in enumerate(pressures):
        g = counts[(counts["P"] == P) & (counts["crests"] > 0)]
        col = cmap(0.9 * i / max(1, len(pressures) - 1))
        rows = summ[summ["P"] == P]
        q = surviving_median(g, len(rows))
        mergers, splits = int(rows["mergers"].sum()), int(rows["splits"].sum())
        a.plot(q.index, q["median"], color=col, lw=1.0, drawstyle="steps-mid",
               label=f"P = {P:g} (n* = {linear.most_unstable_mode(P)[0]}): "
                     f"{mergers} mergers, {splits} split{'s' if splits != 1 else ''} in {len(rows)} runs")
        a.fill_between(q.index, q["q1"], q["q3"], color=col, alpha=0.12, lw=0, step="mid")
        if len(q):
            a.plot(q.index[-1], q["median"].iloc[-1], "o", ms=2.5, color=col)
    a.set_xlabel(r"$\sigma_{\max} t$")
    a.set_ylabel("crests (median over the runs left)")
    a.yaxis.set_major_locator(plt.MaxNLocator(integer=True))
    a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), fontsize=5.5, ncol=1, title_fontsize=5.5,
             title="shaded: interquartile range; each median ends (dot)\nwhere fewer than half of its runs are left")
    label(a, "a")


def _tracks_panel(b, crests, events, ex):
    run = (np.isclose(crests["P"], ex["pressure"]) & (crests["seed"] == ex["seed"]))
    for _, tr in crests[run].groupby("track"):
        b.plot(tr["s"], tr["sigma_t"], ".", ms=1.2, color="k")
    mine = events[np.isclose(events["P"], ex["pressure"]) & (events["seed"] == ex["seed"])]
    ev, sp = mine[mine["kind"] == "merge"], mine[mine["kind"] == "split"]
    b.scatter(ev["s"], ev["sigma_t"], s=28, facecolors="none", edgecolors=RED, lw=1.0, zorder=4,
              label=f"merger ({len(ev)})")
    b.scatter(sp["s"], sp["sigma_t"], s=28, marker="^", facecolors="none", edgecolors=BLUE, lw=1.0, zorder=4,
              label=f"split ({len(sp)})")
    b.set_xlim(0, 2 * np.pi)
    b.set_xticks([0, np.pi, 2 * np.pi])
    b.set_xticklabels(["0", r"$\pi$", r"$2\pi$"])
    b.set_xlabel(r"crest position $s$")
    b.set_ylabel(r"$\sigma_{\max} t$")
    # the key sits above the panel: inside, its circle would read as one more merger
    b.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, title=f"P = {ex['pressure']:g}, seed {ex['seed']}",
             title_fontsize=6.5, fontsize=6)
    label(b, "b")


def _merger_panel(c, shapes, summ, ex, prominence):
    sh = shapes[np.isclose(shapes["P"], ex["pressure"]) & (shapes["seed"] == ex["seed"])]
    if not len(sh):
        c.text(0.5, 0.5, "no merger in the example run", ha="center", transform=c.transAxes)
        label(c, "c")
        return
    s0 = float(sh["event_s"].iloc[0])
    words = {"before": "before", "last": "last frame with both crests",
             "merged": f"merged: prominence < {100 * prominence:g} % of max|d|", "after": "after"}
    for role, color in (("before", "0.6"), ("last", BLUE), ("merged", RED), ("after", "k")):
        h = sh[sh["role"] == role].sort_values("s")
        if not len(h):
            continue
        ds = (h["s"].to_numpy() - s0 + np.pi) % (2 * np.pi) - np.pi     # centred on the vanished crest
        o = np.argsort(ds)
        c.plot(ds[o], -h["d"].to_numpy()[o], color=color, lw=0.9,
               label=rf"$\sigma t$ = {h['sigma_t'].iloc[0]:.2f}: {words[role]}")
    c.axvline(0, color="0.8", lw=0.5)
    half = 2.2 * np.pi / max(1, int(summ["n_star"].max()))
    c.set_xlim(-half, half)
    c.set_xlabel(r"$s - s_{\rm merger}$")
    c.set_ylabel(r"inward displacement $-d$")
    c.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), fontsize=5.5,
             title="a merger is a crest's prominence falling below the threshold,\nnot a topological event",
             title_fontsize=5.5)
    label(c, "c")


def fig13(tables, config):
    """(a) crests vs sigma_max t per P (median over the runs left, IQR); (b) space-time crests of the
    example run with its mergers and splits; (c) d(s) around the first merger of the example run."""
    ex = config["coarsening"]["example"]
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(PAGE, PAGE * 0.5))
    _counts_panel(a, tables["counts"], tables["coarsening"])
    _tracks_panel(b, tables["crests"], tables["events"], ex)
    _merger_panel(c, tables["shapes"], tables["coarsening"], ex, config["coarsening"].get("prominence", 0.1))
    # the keys of (a) and (c) sit below the panels, off the data
    fig.subplots_adjust(left=0.07, right=0.99, top=0.86, bottom=0.42, wspace=0.38)
    return fig


FIGURES = {"plot_fig12": fig12, "plot_fig13": fig13}
