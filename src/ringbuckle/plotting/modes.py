"""The noise figures of the paper: Fig. 2 (the soap-film ring), Fig. 3 (zoology), Fig. 4 (mode number vs P).
"""

from __future__ import annotations

import re

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors as mcolors

from ..analysis import measure
from ..io import RunStatus
from ..theory import linear
from .style import BLUE, COLUMN, PAGE, dark_viridis, ring_axes, status_note, step_control

# --------------------------------------------------------------------------- Fig. 2
def how_typical(dist, P, n, rel=0.02):
    """A sentence on how often n lobes appear at this P: the linear prediction's frequency and
    the simulated ensemble's count (``mode_statistics_distribution.csv``, the ensemble whose P is
    within ``rel`` of P); ``""`` if there is no such ensemble or no count."""
    if dist is None or not len(dist) or n <= 0:
        return ""
    Ps = np.unique(dist["P"].to_numpy(float))
    near = Ps[np.argmin(np.abs(Ps - P))]
    if abs(near - P) > rel * P:
        return ""
    g = dist[np.isclose(dist["P"], near)]
    row = g[g["n"] == n]
    pred = float(row["predicted_fraction"].iloc[0]) if len(row) else 0.0
    seen = int(row["observed_count"].iloc[0]) if len(row) else 0
    mode = int(g.loc[g["predicted_fraction"].idxmax(), "n"])
    return (f"how typical: {n} lobes has probability {100 * pred:.1f} % in the linear prediction "
            f"({int(g['prediction_seeds'].iloc[0])} seeds at P = {near:g}; most likely {mode}) "
            f"and appeared in {seen} of {int(g['observed_count'].sum())} simulated seeds")


def fig02(tables, config):
    """The paper's soap-film ring (P ≈ 105) simulated: a time series of shapes in mm and ms."""
    shapes, summary = tables["shapes"], tables["experiment"].iloc[0]
    times = sorted(shapes["t_ms"].unique())
    fig, axes = plt.subplots(1, len(times), figsize=(PAGE, PAGE / len(times) * 1.15))
    lim = 1.1 * np.abs(shapes[["x_mm", "y_mm"]].to_numpy()).max()
    for ax, t in zip(np.atleast_1d(axes), times):
        g = shapes[shapes["t_ms"] == t].sort_values("s")
        xs, ys = np.append(g["x_mm"], g["x_mm"].iloc[0]), np.append(g["y_mm"], g["y_mm"].iloc[0])
        ax.fill(xs, ys, color="#cfe3f3")
        ax.plot(xs, ys, color="k", lw=1.2)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ring_axes(ax)
        ax.set_title(f"$t$ = {t:.1f} ms\n($t/t_*$ = {g['t'].iloc[0]:.3f})", fontsize=7)
    ax0 = np.atleast_1d(axes)[0]
    ax0.plot([-lim * 0.9, -lim * 0.9 + 10], [-lim * 0.95] * 2, color="k", lw=1.5)
    ax0.text(-lim * 0.9 + 5, -lim * 1.02, "10 mm", ha="center", va="top", fontsize=6.5)
    note = status_note(summary["status"], summary["contact_time"])
    n_vis = int(summary["n_visible"])
    seen = (f"{n_vis} lobes observed at first visibility" if n_vis > 0
            else f"not yet visible; {int(summary['n_final'])} lobes in the last frame")
    typical = how_typical(tables.get("distribution"), float(summary["P"]), n_vis)
    seed = re.search(r"_seed(\d+)", str(summary.get("run", "")))
    which = f"this seed ({seed.group(1)})" if seed else "this seed"
    fig.suptitle(f"Simulation (not the experiment) of the soap-film ring: E = {summary['youngs'] / 1e3:g} kPa, "
                 f"h = {summary['thickness'] * 1e3:g} mm, a = {summary['radius'] * 1e3:g} mm, "
                 f"γ = {summary['tension'] * 1e3:g} mN/m, so P = {summary['P']:.1f}, "
                 f"$t_*$ = {summary['t_star']:.3f} s\n"
                 f"linear theory predicts n* = {int(summary['n_star'])} lobes; {which} shows {seen}"
                 + (f"  [{note}]" if note else "") + (f"\n{typical}" if typical else ""),
                 fontsize=7, y=1.2 if not typical else 1.28)
    return fig


# --------------------------------------------------------------------------- Fig. 3
def fig03(tables, config):
    """Zoology: profiles coloured by time for each pressure (one panel per P)."""
    df = tables["shapes"]
    pressures = sorted(df["P"].unique())
    ncol = min(3, len(pressures))
    nrow = int(np.ceil(len(pressures) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(PAGE, PAGE / ncol * nrow * 1.02), squeeze=False)
    tpos = df.loc[df["t"] > 0, "t"]
    norm = mcolors.LogNorm(vmin=tpos.min(), vmax=df["t"].max())
    # viridis without its near-white yellow end, so the late profiles keep their contrast
    cmap = dark_viridis()
    for ax, P in zip(axes.flat, pressures):
        g = df[df["P"] == P]
        for t, h in g.groupby("t"):
            h = h.sort_values("s")
            xs, ys = np.append(h["x"], h["x"].iloc[0]), np.append(h["y"], h["y"].iloc[0])
            if t == 0:
                ax.plot(xs, ys, color="0.6", lw=0.6, ls="--")
            else:
                ax.plot(xs, ys, color=cmap(norm(t)), lw=0.9)
        r0 = g.iloc[0]
        # lobes counted in the shapes drawn (the last profile), not at first visibility
        last = g[g["t"] == g["t"].max()].sort_values("s")
        n_last = measure.crest_count(last["x"].to_numpy(), last["y"].to_numpy())
        note = status_note(r0["status"], r0["contact_time"])
        # three short lines, so neighbouring titles never collide: P and n*, the lobes drawn, why it ended
        end = {RunStatus.CONTACT: "stopped at self-contact", RunStatus.FAILED: "run FAILED"}.get(r0["status"], note or " ")
        ax.set_title(f"P = {P:g} (n* = {int(r0['n_star'])})\n{n_last} lobes at t = {last['t'].iloc[0]:.3g}"
                     f"\n{end}", fontsize=7,
                     color="#b03030" if r0["status"] == RunStatus.FAILED else "k")
        lim = max(1.12, 1.04 * float(np.max(np.abs(g[["x", "y"]].to_numpy()))))
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ring_axes(ax)
    for ax in list(axes.flat)[len(pressures):]:
        ax.axis("off")
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, ax=axes, shrink=0.8, pad=0.02, fraction=0.03)
    cb.set_label(r"$t$")
    fig.text(0.45, 0.1, "lobes: crests of the last profile drawn (maxima of the inward displacement with "
             "prominence ≥ 10 % of max|d|), not the count at first visibility of Figs 4 and 12\n"
             f"one seed per P; {step_control(df)}", ha="center", va="top", fontsize=6.5)
    return fig


# --------------------------------------------------------------------------- Fig. 4
SPREAD = 0.025   # the seeds of one P drawn at P × (1 + SPREAD × offset), so coincident counts stay visible


def fig04(tables, config):
    """Mode number vs P: numerics (seeds, spread), n*, n_c of eq:ModeSelection, (P/2)^(1/2)."""
    df = tables["modes"]
    fig, ax = plt.subplots(figsize=(COLUMN, COLUMN * 0.8))
    Pmin, Pmax = 3.0, max(300.0, df["P"].max() * 1.1)
    Pg = np.geomspace(Pmin + 1e-6, Pmax, 600)
    ax.plot(Pg, linear.continuous_mode(Pg), "k-", lw=1.0, label=r"$n_c$: fastest real mode number")
    ax.plot(Pg, linear.asymptotic_mode(Pg), "k--", lw=0.8, label=r"$(P/2)^{1/2}$, large $P$")
    nstar = [linear.most_unstable_mode(p)[0] for p in Pg]
    ax.plot(Pg, nstar, color="#c0392b", lw=0.6, alpha=0.5, drawstyle="steps-mid",
            label=r"$n^*(P)$: most unstable integer mode (staircase, dots at the simulated P)")
    seen = df[df["n_observed"].notna()]
    # every seed, slightly spread in P so coincident points stay visible
    seeds = sorted(df["seed"].unique())
    spread = {s: 1 + SPREAD * (i - (len(seeds) - 1) / 2) for i, s in enumerate(seeds)}
    for status, marker, face in ((RunStatus.COMPLETED, "o", BLUE), (RunStatus.CONTACT, "o", BLUE),
                                 (RunStatus.FAILED, "x", "#b03030")):
        g = seen[seen["status"] == status]
        if len(g):
            ax.scatter(g["P"] * g["seed"].map(spread), g["n_observed"].astype(float), s=22, marker=marker,
                       color=face, alpha=0.55, lw=0.8, zorder=3,
                       label=(f"simulations, {len(seeds)} seeds per P (drawn spread by ±{100 * SPREAD * (len(seeds) - 1) / 2:g} % "
                              "in P, so equal counts do not coincide)"
                              if status != RunStatus.FAILED else "simulation (failed run)"))
    ax.scatter(sorted(df["P"].unique()), [linear.most_unstable_mode(p)[0] for p in sorted(df["P"].unique())],
               s=6, color="#c0392b", zorder=4, label=r"$n^*(P)$: most unstable integer mode (staircase, dots at the simulated P)")
    unseen = df[df["n_observed"].isna()]
    if len(unseen):
        ax.scatter(unseen["P"], np.full(len(unseen), 1.6), marker="v", s=12, color="0.5",
                   label="not visible / failed")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$P$")
    ax.set_ylabel(r"mode number $n$")
    ticks = [2, 3, 4, 5, 6, 8, 10, 12]
    ax.set_yticks(ticks)
    ax.set_yticklabels([str(t) for t in ticks])
    ax.minorticks_off()
    ax.set_xticks([3, 10, 30, 100, 300])
    ax.set_xticklabels(["3", "10", "30", "100", "300"])
    ax.set_xlim(Pmin, Pmax)
    top = float(seen["n_observed"].max()) if len(seen) else 2.0
    ax.set_ylim(1.5, max(14.0, top) * 1.15)          # room above the highest observed mode
    if top > 12:
        ax.set_yticks(ticks + [14])
        ax.set_yticklabels([str(t) for t in ticks + [14]])
    h, lab = ax.get_legend_handles_labels()
    uniq = dict(zip(lab, h))
    ax.legend(uniq.values(), uniq.keys(), loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1,
              title=f"lobe count at first visibility (max |d| = 2 % of a)\n{step_control(df)}", title_fontsize=5.5)
    return fig


FIGURES = {"plot_fig02": fig02, "plot_fig03": fig03, "plot_fig04": fig04}
