"""The figures of the paper on the seeded modes and the schematic: Figs 1, 5, 6, 7 and 9.

Each ``figNN(tables, config)`` reads only tidy tables (``results/*.csv``, as
DataFrames) and returns a Matplotlib figure; :func:`ringbuckle.plotting.run_rule`
saves it as .pdf and .png atomically. Restyling a figure never needs a run file.

Runs that stopped at self-contact or failed are drawn and labelled as such.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors as mcolors

from .style import BLUE, COLUMN, PAGE, STATUS_MARK, ring_axes, status_note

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
            c = cmap(0.05 + 0.7 * k / max(1, len(times) - 1))   # plasma short of its pale yellow end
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
        # below the ring: inside, the key crossed the late shapes
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.04), fontsize=6.5, handlelength=1.2, ncol=3,
                  title="solid: numerics; dotted: weakly nonlinear\nshape to second order (§III.C)", title_fontsize=6.5)
    fig.tight_layout(pad=0.2, w_pad=0.3)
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


FIGURES = {"plot_fig01": fig01, "plot_fig05": fig05, "plot_fig06": fig06, "plot_fig07": fig07, "plot_fig09": fig09}
