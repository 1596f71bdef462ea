"""The figures of the paper: one draw function per figure.

Each ``figNN(tables, config)`` reads only tidy tables (``results/*.csv``, as
DataFrames) and returns a Matplotlib figure; :func:`ringbuckle.plotting.run_rule`
saves it as .pdf and .png atomically. Restyling a figure never needs a run file.

Runs that stopped at self-contact or failed are drawn and labelled as such.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors as mcolors

from ..analysis import diagnostics
from ..theory import linear
from .style import BLUE, COLUMN, GOLD, PAGE, STATUS_MARK, label, ring_axes, status_note


# --------------------------------------------------------------------------- Fig. 1
def fig01(tables, config):
    """Schematic: ring under pressure p, arc-length s from 0, tangent t, normal n, angle θ."""
    fig, ax = plt.subplots(figsize=(COLUMN, COLUMN * 0.9))
    s = np.linspace(0, 2 * np.pi, 400)
    r = 1 + 0.06 * np.cos(3 * s)            # a slightly buckled ring, mode 3
    x, y = r * np.sin(s), -r * np.cos(s)   # s from the bottom point, counter-clockwise
    ax.fill(x, y, color="#cfe3f3", zorder=0)
    ax.plot(x, y, color="k", lw=2.2, solid_capstyle="round")
    # pressure arrows, pointing inward
    for a in np.linspace(0, 2 * np.pi, 12, endpoint=False) + np.pi / 12:
        ra = 1 + 0.06 * np.cos(3 * a)
        px, py = np.sin(a), -np.cos(a)
        ax.annotate("", xy=(ra * px * 1.03, ra * py * 1.03), xytext=(ra * px * 1.32, ra * py * 1.32),
                    arrowprops=dict(arrowstyle="-|>", color="#b03030", lw=0.9))
    ax.text(-1.33, 0.95, r"$p$", color="#b03030", fontsize=10)
    # point 0 and arc length s
    ax.plot([0], [-1.06], "ko", ms=3)
    ax.text(0.0, -1.2, r"$0$", ha="center", va="top", fontsize=9)
    sa = np.linspace(0.0, 0.95, 50)
    ra = 0.8
    ax.annotate("", xy=(ra * np.sin(0.95), -ra * np.cos(0.95)), xytext=(ra * np.sin(0.9), -ra * np.cos(0.9)),
                arrowprops=dict(arrowstyle="-|>", color="0.3", lw=0.8))
    ax.plot(ra * np.sin(sa), -ra * np.cos(sa), color="0.3", lw=0.8)
    ax.text(0.45, -0.58, r"$s$", fontsize=9, color="0.3")
    # frame at s0: tangent t and normal n (inward), angle theta with the x-axis
    s0 = 2 * np.pi / 3  # between two pressure arrows
    r0 = 1 + 0.06 * np.cos(3 * s0)
    dr = -0.18 * np.sin(3 * s0)
    px, py = r0 * np.sin(s0), -r0 * np.cos(s0)
    tx, ty = dr * np.sin(s0) + r0 * np.cos(s0), -dr * np.cos(s0) + r0 * np.sin(s0)
    norm = np.hypot(tx, ty)
    tx, ty = tx / norm, ty / norm
    nx, ny = -ty, tx
    L = 0.45
    ax.annotate("", xy=(px + L * tx, py + L * ty), xytext=(px, py),
                arrowprops=dict(arrowstyle="-|>", color=BLUE, lw=1.1))
    ax.annotate("", xy=(px + L * nx, py + L * ny), xytext=(px, py),
                arrowprops=dict(arrowstyle="-|>", color=BLUE, lw=1.1))
    ax.text(px + 1.1 * L * tx, py + 1.1 * L * ty, r"$\mathbf{t}$", color=BLUE, fontsize=9,
            ha="center", va="center")
    ax.text(px + 1.2 * L * nx, py + 1.2 * L * ny, r"$\mathbf{n}$", color=BLUE, fontsize=9,
            ha="center", va="center")
    ax.plot([px, px + 0.55], [py, py], color="0.4", lw=0.7, ls="--")
    th = np.arctan2(ty, tx)
    arc = np.linspace(0, th, 30)
    ax.plot(px + 0.3 * np.cos(arc), py + 0.3 * np.sin(arc), color="0.4", lw=0.7)
    ax.text(px + 0.36 * np.cos(th / 2), py + 0.36 * np.sin(th / 2), r"$\theta$", fontsize=9,
            ha="left", va="bottom")
    # axes
    ax.annotate("", xy=(-1.25, -1.3), xytext=(-1.55, -1.3), arrowprops=dict(arrowstyle="-|>", lw=0.7))
    ax.annotate("", xy=(-1.55, -1.0), xytext=(-1.55, -1.3), arrowprops=dict(arrowstyle="-|>", lw=0.7))
    ax.text(-1.22, -1.3, r"$x$", va="center", fontsize=8)
    ax.text(-1.55, -0.97, r"$y$", ha="center", va="bottom", fontsize=8)
    ring_axes(ax)
    ax.set_xlim(-1.6, 1.45)
    ax.set_ylim(-1.45, 1.45)
    return fig


# --------------------------------------------------------------------------- Fig. 2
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
    fig.suptitle(f"Simulation (not the experiment) of the soap-film ring: E = {summary['youngs'] / 1e3:g} kPa, "
                 f"h = {summary['thickness'] * 1e3:g} mm, a = {summary['radius'] * 1e3:g} mm, "
                 f"γ = {summary['tension'] * 1e3:g} mN/m, so P = {summary['P']:.1f}, "
                 f"$t_*$ = {summary['t_star']:.3f} s\n"
                 f"linear theory predicts n* = {int(summary['n_star'])} lobes; the simulation shows {seen}"
                 + (f"  [{note}]" if note else ""), fontsize=7, y=1.2)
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
    cmap = mcolors.LinearSegmentedColormap.from_list("viridis_dark", plt.get_cmap("viridis")(np.linspace(0, 0.78, 256)))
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
        n_last = diagnostics.crest_count(last["x"].to_numpy(), last["y"].to_numpy())
        note = status_note(r0["status"], r0["contact_time"])
        # three short lines, so neighbouring titles never collide: P and n*, the lobes drawn, why it ended
        end = {"contact": "stopped at self-contact", "failed": "run FAILED"}.get(r0["status"], note or " ")
        ax.set_title(f"P = {P:g} (n* = {int(r0['n_star'])})\n{n_last} lobes at t = {last['t'].iloc[0]:.3g}"
                     f"\n{end}", fontsize=7,
                     color="#b03030" if r0["status"] == "failed" else "k")
        lim = max(1.12, 1.04 * float(np.max(np.abs(g[["x", "y"]].to_numpy()))))
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ring_axes(ax)
    for ax in list(axes.flat)[len(pressures):]:
        ax.axis("off")
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, ax=axes, shrink=0.8, pad=0.02, fraction=0.03)
    cb.set_label(r"$t$")
    return fig


# --------------------------------------------------------------------------- Fig. 4
def fig04(tables, config):
    """Mode number vs P: numerics (seeds, spread), n*, n_c of eq:ModeSelection, (P/2)^(1/2)."""
    df = tables["modes"]
    fig, ax = plt.subplots(figsize=(COLUMN, COLUMN * 0.8))
    Pmin, Pmax = 3.0, max(300.0, df["P"].max() * 1.1)
    Pg = np.geomspace(Pmin + 1e-6, Pmax, 600)
    ax.plot(Pg, linear.continuous_mode(Pg), "k-", lw=1.0, label=r"$n_c$: fastest real mode number")
    ax.plot(Pg, linear.asymptotic_mode(Pg), "k--", lw=0.8, label=r"$(P/2)^{1/2}$, large $P$")
    nstar = [linear.most_unstable_mode(p)[0] for p in Pg]
    ax.plot(Pg, nstar, color="#c0392b", lw=0.6, alpha=0.5, drawstyle="steps-mid")
    seen = df[df["n_observed"].notna()]
    # every seed, slightly spread in P so coincident points stay visible
    seeds = sorted(df["seed"].unique())
    spread = {s: 1 + 0.025 * (i - (len(seeds) - 1) / 2) for i, s in enumerate(seeds)}
    for status, marker, face in (("completed", "o", BLUE), ("contact", "o", BLUE), ("failed", "x", "#b03030")):
        g = seen[seen["status"] == status]
        if len(g):
            ax.scatter(g["P"] * g["seed"].map(spread), g["n_observed"].astype(float), s=22, marker=marker,
                       color=face, alpha=0.55, lw=0.8, zorder=3,
                       label="numerics" + ("" if status != "failed" else " (failed run)"))
    ax.scatter(sorted(df["P"].unique()), [linear.most_unstable_mode(p)[0] for p in sorted(df["P"].unique())],
               s=6, color="#c0392b", zorder=4, label=r"$n^*$ (most unstable integer mode)")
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
    ax.legend(uniq.values(), uniq.keys(), loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    return fig


# --------------------------------------------------------------------------- Fig. 5
def fig05(tables, config):
    """α/α(0) vs σt: closed form for three μ̃, cosh, and the numerical solution on top."""
    df = tables["amplitude_equation"]
    fig, ax = plt.subplots(figsize=(COLUMN, COLUMN * 0.8))
    styles = ["-", "-.", ":", (0, (5, 1, 1, 1, 1, 1))]
    tt = np.sort(df["t_tilde"].unique())
    top = 0
    for (m, g), ls in zip(df.groupby("mu_tilde"), styles):
        ax.plot(g["t_tilde"], g["alpha_closed"], color="k", ls=ls, lw=1.1,
                label=rf"$\tilde\mu = 10^{{{int(round(np.log10(m)))}}}$")
        k = slice(None, None, max(1, len(g) // 25))
        ax.plot(g["t_tilde"].iloc[k], g["alpha_numeric"].iloc[k], "o", ms=2.5, mfc="none",
                mec=BLUE, mew=0.6)
        top = max(top, g["alpha_closed"].max())
    ax.plot(tt, np.cosh(tt), color="#c0392b", ls="--", lw=0.9, label=r"$\cosh\tilde t$ (linear)")
    ax.plot([], [], "o", ms=2.5, mfc="none", mec=BLUE, mew=0.6, label="numerical solution")
    ax.set_yscale("log")
    ax.set_ylim(0.8, 2 * top)
    ax.set_xlim(0, tt.max())
    ax.set_xlabel(r"$\tilde t = \sigma t$")
    ax.set_ylabel(r"$\tilde\alpha = \alpha/\alpha(0)$")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    return fig


# --------------------------------------------------------------------------- Fig. 6
def fig06(tables, config):
    """Numerical (solid) vs weakly nonlinear (dotted) shapes at P = 3.5 (n = 2) and 8.7 (n = 3)."""
    df = tables["shapes"]
    cases = df[["n", "P"]].drop_duplicates().sort_values("n").to_numpy()
    fig, axes = plt.subplots(1, len(cases), figsize=(PAGE * 0.75, PAGE * 0.75 / len(cases) * 1.05),
                             squeeze=False)
    for ax, (n, P), letter in zip(axes.flat, cases, "abcdef"):
        g = df[(df["n"] == n) & (df["P"] == P)]
        times = sorted(g["t"].unique())
        cmap = plt.get_cmap("plasma")
        for k, t in enumerate(times):
            c = cmap(0.1 + 0.75 * k / max(1, len(times) - 1))
            for source, ls, lw in (("numerics", "-", 1.0), ("wna", ":", 1.2)):
                h = g[(g["t"] == t) & (g["source"] == source)].sort_values("s")
                ax.plot(np.append(h["x"], h["x"].iloc[0]), np.append(h["y"], h["y"].iloc[0]),
                        color=c, ls=ls, lw=lw, label=f"t = {t:g}" if source == "numerics" else None)
        r0 = g.iloc[0]
        ax.set_title(f"({letter}) P = {P:g}, n = {int(n)}")
        note = status_note(r0["status"], r0["contact_time"])
        if note:
            ax.text(0.5, -0.02, note, transform=ax.transAxes, ha="center", va="top", fontsize=6.5)
        ring_axes(ax)
        ax.legend(loc="center", fontsize=6.5, handlelength=1.2)
    fig.tight_layout(pad=0.2, w_pad=0.3)
    fig.text(0.5, 0.0, "solid: numerics     dotted: weakly nonlinear shape to second order (§III.C)",
             ha="center", va="top", fontsize=6.5)
    return fig


# --------------------------------------------------------------------------- Fig. 7
def fig07(tables, config):
    """α(t) from eqn:AlphaNum (solid) vs the amplitude equation (dashed), n = 2 and 3, by ΔP."""
    df = tables["amplitude"]
    modes = [c for c in config["seeded"]["modes"]]
    fig, axes = plt.subplots(1, len(modes), figsize=(PAGE, PAGE * 0.33), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, case, letter in zip(axes.flat, modes, "abcdef"):
        n = case["n"]
        dps = case["delta_pressures"]
        for k, dp in enumerate(dps):
            g = df[(df["n"] == n) & np.isclose(df["dP"], dp)].sort_values("t")
            if not len(g):
                continue
            c = cmap(0.85 * k / max(1, len(dps) - 1))
            mark = STATUS_MARK.get(g["status"].iloc[0], "")
            ax.plot(g["t"], g["alpha_num"], color=c, lw=1.1, label=rf"$\Delta P$ = {dp:g}{mark}")
            ax.plot(g["t"], g["alpha_wna"], color=c, lw=1.0, ls="--")
        ax.set_xlabel(r"$t$")
        ax.set_ylabel(r"$\alpha(t)$")
        ax.set_title(f"({letter}) n = {n}, $p_{n}$ = {n * n - 1}")
        ax.set_xlim(left=0)
        ax.set_ylim(0, 1.45 * ax.get_ylim()[1])     # headroom: the legend sits above the curves
        ax.legend(loc="upper left", title="solid: numerics, dashed: amplitude equation", title_fontsize=6,
                  fontsize=6.5, ncol=2, framealpha=0.9)
    return fig


# --------------------------------------------------------------------------- Fig. 8
def fig08(tables, config):
    """Area change: (a) vs α², (b) vs t − t_1% with exp(2σt), (c) error vs α with slope 4."""
    all_n = tables["area"]
    n_main = config["resolution"]["nodes"]
    df = all_n[all_n["N"] == n_main]
    cases = [(c["n"], c["shape_pressure"]) for c in config["seeded"]["modes"]]
    colours = [GOLD, BLUE, "#7f3fbf", "#2e8b57"]
    fig, axes = plt.subplots(1, 3, figsize=(PAGE, PAGE * 0.3))
    for (n, P), c in zip(cases, colours):
        g = df[(df["n"] == n) & np.isclose(df["P"], P)].sort_values("t")
        if not len(g):
            continue
        # the growing phase, up to the first maximum of alpha
        g = g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]
        lab = f"P = {P:g} (n = {n}){STATUS_MARK.get(g['status'].iloc[0], '')}"
        a2 = g["alpha"] ** 2
        axes[0].plot(a2, g["dA_over_A_num"], color=c, lw=1.1, label=lab)
        axes[0].plot(a2, (n * n - 1) / 2 * a2, color=c, lw=0.9, ls="--")
        pos = g["dA_over_A_num"] > 0
        axes[1].semilogy(g["t_minus_t1pct"][pos], g["dA_over_A_num"][pos], color=c, lw=1.1, label=lab)
        sig = g["sigma_theory"].iloc[0]
        tt = g["t_minus_t1pct"].to_numpy()
        early = tt[(tt <= 0.5)]
        axes[1].semilogy(early, 0.01 * np.exp(2 * sig * early), color=c, ls=":", lw=1.0)
        e = g[g["abs_error"] > 0]
        axes[2].loglog(e["alpha"], e["abs_error"], color=c, lw=1.1, label=f"{lab}, N = {n_main}")
        # the coarser grid beside it: the dip and the small-alpha floor are its O(N^-2) alpha^2 part
        for N in sorted(set(all_n["N"]) - {n_main}):
            h = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P) & (all_n["N"] == N)].sort_values("t")
            if len(h):
                h = h.iloc[: int(np.argmax(h["alpha"].to_numpy())) + 1]
                h = h[h["abs_error"] > 0]
                axes[2].loglog(h["alpha"], h["abs_error"], color=c, lw=0.8, ls=(0, (2, 1)), label=f"N = {N}")
    a = np.geomspace(0.02, 0.3, 10)
    ref = df["abs_error"][df["alpha"].between(0.1, 0.12)].median()
    if np.isfinite(ref) and ref > 0:
        axes[2].loglog(a, ref * (a / 0.11) ** 4, "k--", lw=0.8, label=r"$\propto\alpha^4$")
    axes[0].set_xlabel(r"$\alpha(t)^2$")
    axes[0].set_ylabel(r"$\Delta A/A(0)$")
    axes[0].plot([], [], "k--", lw=0.9, label=r"$(n^2-1)\alpha^2/2$")
    axes[1].set_xlabel(r"$t - t_{1\%}$")
    axes[1].set_ylabel(r"$\Delta A/A(0)$")
    axes[1].plot([], [], "k:", lw=1.0, label=r"$\propto e^{2\sigma t}$")
    axes[2].set_xlabel(r"$\alpha(t)$")
    axes[2].set_ylabel(r"$|\Delta A/A(0) - (n^2-1)\alpha^2/2|$")
    for ax, letter in zip(axes, "abc"):
        label(ax, letter)
        if letter == "c":    # (c) has four curves crossing the panel: its legend goes beside it
            ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=6.5)
    axes[0].set_xlim(left=0)
    axes[0].set_ylim(bottom=0)
    fig.tight_layout(w_pad=1.0)
    # (a) and (b) share one legend below them: inside, it would cover the curves
    h0, l0 = axes[0].get_legend_handles_labels()
    h1, l1 = axes[1].get_legend_handles_labels()
    fig.legend(h0 + h1[-1:], l0 + l1[-1:], loc="upper center", bbox_to_anchor=(0.35, 0.0), ncol=4,
               fontsize=6.5)
    return fig


# --------------------------------------------------------------------------- Fig. 9
def fig09(tables, config):
    """λ(s,t) at P = 8.7 (n = 3) for 1/2 <= t <= 2: numerics (solid) vs WNA (dotted)."""
    df = tables["lam"]
    fig, ax = plt.subplots(figsize=(COLUMN * 1.3, COLUMN * 0.85))
    times = sorted(df["t"].unique())
    # viridis without its near-white yellow end (the latest curve is the one to read)
    cmap = mcolors.LinearSegmentedColormap.from_list("viridis_dark", plt.get_cmap("viridis")(np.linspace(0, 0.78, 256)))
    norm = mcolors.Normalize(vmin=min(times), vmax=max(times))
    for t in times:
        g = df[df["t"] == t].sort_values("s")
        ax.plot(g["s"], g["lam_num"], color=cmap(norm(t)), lw=1.1)
        ax.plot(g["s"], g["lam_wna"], color="k", ls=":", lw=0.9)
    r0 = df.iloc[0]
    ax.plot([], [], color=cmap(0.5), lw=1.1, label="numerics")
    ax.plot([], [], "k:", lw=0.9, label="weakly nonlinear")
    ax.set_xlim(0, 2 * np.pi)
    ax.set_xticks(np.arange(0, 2 * np.pi + 0.01, np.pi / 2))
    ax.set_xticklabels(["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
    ax.set_xlabel(r"$s$")
    ax.set_ylabel(r"$\lambda(s,t)$")
    note = status_note(r0["status"], r0["contact_time"])
    ax.set_title(f"P = {r0['P']:g}, n = {int(r0['n'])}" + (f"  [{note}]" if note else ""))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    cb = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, pad=0.02)
    cb.set_label(r"$t$")
    return fig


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


FIGURES = {"plot_fig01": fig01, "plot_fig02": fig02, "plot_fig03": fig03, "plot_fig04": fig04,
           "plot_fig05": fig05, "plot_fig06": fig06, "plot_fig07": fig07, "plot_fig08": fig08,
           "plot_fig09": fig09, "plot_fig10": fig10}
