"""A run at a glance: one figure from one run file (``ringbuckle plot``).

Four panels:

(a) profiles ``(x, y)`` at up to ten instants, coloured by time;
(b) the Fourier amplitudes :math:`|\\hat d_n|(t)` of the radial deviation
    (:func:`ringbuckle.analysis.measure.mode_spectrum`) on a log axis, modes
    ``2 .. min(N/4, 24)``, the selected mode (the lobe count at first
    visibility, :func:`ringbuckle.analysis.measure.visible_time`, else at the last
    snapshot) highlighted: its growth should be :math:`\\propto\\cosh\\sigma t`
    (`eq:Sigma`);
(c) the relative length error :math:`|\\ell-2\\pi|/2\\pi` (`eq:elltj`);
(d) the energy drift :math:`(E - E(0))/\\max K` with :math:`K/\\max K` if the run file has
    arrays ``energy`` and ``kinetic`` (E = K + B + P A, :mod:`ringbuckle.model.energy`: E
    itself is dominated by P A), otherwise the maximum radial deviation with the
    visibility threshold.

The title carries the status, the contact time, the parameters and the step control
(adaptive: rtol and the range of steps taken; fixed: dt).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ..io import RunStatus

__all__ = ["quicklook", "quicklook_figure", "SUFFIXES", "ENERGY_ARRAYS"]

SUFFIXES = (".png", ".pdf")
ENERGY_ARRAYS = ("energy", "kinetic", "bending")
N_PROFILES = 10
N_MODES_MAX = 24


def _extra_arrays(run):
    """The optional energy arrays of the run (checked by :func:`ringbuckle.io.load_run`).

    Non-finite values become NaN (gaps in the line; an infinity would break the
    axis limits); an array with no finite value is left out.
    """
    out = {}
    for k in ENERGY_ARRAYS:
        a = getattr(run, k, None)
        if a is not None:
            a = np.asarray(a, dtype=float)
            if np.isfinite(a).any():
                out[k] = np.where(np.isfinite(a), a, np.nan)
    return out


def _finite_snapshots(run, path):
    """Keep the snapshots whose t, x and y are finite; refuse a run that has none."""
    ok = np.isfinite(run.t) & np.isfinite(run.x).all(axis=1) & np.isfinite(run.y).all(axis=1)
    if not ok.any():
        raise ValueError(f"{path}: no snapshot has finite t, x and y (all {run.t.size} are NaN or inf); "
                         "nothing to draw")
    if not ok.all():
        logging.getLogger(__name__).warning("%s: %d of %d snapshots are not finite; drawn without them",
                                            path, int((~ok).sum()), ok.size)
        for k in ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam") + ENERGY_ARRAYS:
            if getattr(run, k, None) is not None:
                setattr(run, k, getattr(run, k)[ok])
    return run


def quicklook(path, out, units="dimensionless"):
    """Draw the quick-look figure of the run file ``path`` into ``out`` (.png or .pdf).

    Parameters
    ----------
    path : run file
    out : output path; the suffix picks the format
    units : ``dimensionless`` (lengths in a, times in t*) or ``physical`` (mm, ms;
        needs a run simulated from a physical ring)

    Returns
    -------
    dict : ``selected_mode``, ``n_star``, ``out``

    Raises
    ------
    ValueError, ringbuckle.io.RunFileError
        One-line messages for bad input (nothing is written).
    """
    import matplotlib.pyplot as plt

    from ..io import atomic_write, check_output
    from .style import STYLE

    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"-o {out}: output must end in .png or .pdf")
    check_output(out, "-o", inputs=(path,))
    fig, info = quicklook_figure(path, units)
    # fontTools logs a warning per subset font about zero font timestamps: noise on stderr
    logging.getLogger("fontTools").setLevel(logging.ERROR)
    # no creation date / software tag, so the same run gives the same bytes
    metadata = {"CreationDate": None} if suffix == ".pdf" else {"Software": None}
    try:
        with plt.rc_context(STYLE), atomic_write(out) as fh:
            fig.savefig(fh, format=suffix[1:], metadata=metadata)
    finally:
        plt.close(fig)
    return {**info, "out": str(out)}


def quicklook_figure(path, units="dimensionless"):
    """The quick-look figure of a run file (see :func:`quicklook`); returns ``(fig, info)``."""
    from ..analysis import measure
    from ..io import load_run
    from ..theory import linear

    if units not in ("dimensionless", "physical"):
        raise ValueError(f"--units must be dimensionless or physical, got {units!r}")
    run = _finite_snapshots(load_run(path), path)
    phys = run.meta.get("physical")
    if units == "physical" and not phys:
        raise ValueError(f"{path}: --units physical, but the run has no physical units "
                         "(simulate with --youngs --density --radius --thickness --section --tension)")
    if units == "physical":
        L, lu, T, tu = 1e3 * phys["radius"], "mm", 1e3 * phys["t_star"], "ms"
    else:
        L, lu, T, tu = 1.0, "a", 1.0, "t$_*$"
    extra = _extra_arrays(run)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import colors as mcolors

    from .style import STYLE, dark_viridis

    t = run.t
    tt = t * T
    N = run.s.size
    P = float(run.params.get("pressure", np.nan))
    n_star = int(linear.most_unstable_mode(P)[0]) if np.isfinite(P) else 0
    t_vis, n_vis = measure.visible_time(t, run.x, run.y) if t.size > 1 else (np.nan, 0)
    n_max = min(N // 4, N_MODES_MAX)
    selected = n_vis if n_vis else measure.lobe_count(run.x[-1], run.y[-1], n_max=n_max)
    spec = measure.mode_spectrum(run.x, run.y) * L                 # (T, N//2 + 1)

    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(7.0, 5.6), constrained_layout=True)
        (ax_a, ax_b), (ax_c, ax_d) = axes
        cmap = dark_viridis()      # no near-white yellow end: the last profile stays readable
        norm = mcolors.Normalize(tt[0], tt[-1] if tt[-1] > tt[0] else tt[0] + 1.0)

        # (a) profiles coloured by time
        idx = np.unique(np.linspace(0, t.size - 1, min(N_PROFILES, t.size)).round().astype(int))
        for k in idx:
            x, y = run.x[k] * L, run.y[k] * L
            ax_a.plot(np.append(x, x[0]), np.append(y, y[0]), color=cmap(norm(tt[k])), lw=0.9)
        ax_a.set_aspect("equal", adjustable="datalim")
        ax_a.set_xlabel(f"x ({lu})")
        ax_a.set_ylabel(f"y ({lu})")
        fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax_a, label=f"t ({tu})", shrink=0.85)
        ax_a.set_title("(a) profiles")

        # (b) mode amplitudes on a log axis, the selected mode highlighted
        _modes_panel(ax_b, tt, spec, selected, n_star, n_max, t_vis * T, tu, lu)

        # (c) length error
        _length_panel(ax_c, tt, measure.length_error(run.x, run.y), tu)

        # (d) energies, if stored; else the visibility measure
        if extra:
            _energy_panel(ax_d, tt, extra)
        else:
            D = np.max(np.abs(measure.radial_deviation(run.x, run.y)), axis=-1) * L
            ax_d.semilogy(tt, np.where(D > 0, D, np.nan), color="k", lw=0.9)
            ax_d.axhline(measure.VISIBLE_THRESHOLD * L, color="0.4", lw=0.6, ls=":",
                         label="visible (2 % of a)")
            ax_d.legend(loc="lower right")
            ax_d.set_ylabel(f"max |d| ({lu})")
            ax_d.set_title("(d) max radial deviation (no energy arrays in the run file)")
        ax_d.set_xlabel(f"t ({tu})")
        ct = run.meta.get("contact_time")
        for ax in (ax_b, ax_c, ax_d):
            if ct is not None:
                ax.axvline(ct * T, color="crimson", lw=0.6, ls="--")
        fig.suptitle(_title(run, phys, units), fontsize=8)
    return fig, {"selected_mode": int(selected), "n_star": n_star}


def _modes_panel(ax_b, tt, spec, selected, n_star, n_max, t_vis, tu, lu):
    """|d_n|(t) of modes 2..n_max in grey, the selected mode and n* highlighted."""
    for n in range(2, n_max + 1):
        if n != selected:
            ax_b.semilogy(tt, np.where(spec[:, n] > 0, spec[:, n], np.nan), color="0.75", lw=0.6)
    ax_b.semilogy(tt, np.where(spec[:, selected] > 0, spec[:, selected], np.nan), color="crimson", lw=1.6,
                  label=f"selected n = {selected}")
    if n_star and n_star != selected and n_star <= n_max:
        ax_b.semilogy(tt, np.where(spec[:, n_star] > 0, spec[:, n_star], np.nan), color="#2c5fa8",
                      lw=1.0, ls="--", label=f"linear n* = {n_star}")
    ax_b.plot([], [], color="0.75", lw=0.6, label=f"n = 2..{n_max}")
    if np.isfinite(t_vis):
        ax_b.axvline(t_vis, color="0.4", lw=0.6, ls=":")
    ax_b.set_xlabel(f"t ({tu})")
    ax_b.set_ylabel(f"$|\\hat d_n|$ ({lu})")
    ax_b.legend(loc="lower right")
    ax_b.set_title(f"(b) Fourier amplitudes of the radial deviation (n* = {n_star})")


def _length_panel(ax_c, tt, err, tu):
    floor = 1e-18         # exact zeros (the constraint can hold to the last bit) drawn at a floor
    ax_c.semilogy(tt, np.maximum(err, floor), color="k", lw=0.9)
    if np.any(err <= 0):
        ax_c.text(0.02, 0.95, f"exact zeros drawn at {floor:g}", transform=ax_c.transAxes, fontsize=7, va="top")
    ax_c.set_xlabel(f"t ({tu})")
    ax_c.set_ylabel(r"$|\ell - 2\pi|/2\pi$")
    ax_c.set_title("(c) length error")


def _energy_panel(ax, tt, extra):
    """E − E(0) on the scale of the kinetic energy (`E = K + B + P A` is conserved up to the
    scheme's error; E itself is dominated by P A, which hides the drift), and K on the same scale."""
    if "energy" in extra and "kinetic" in extra and np.max(extra["kinetic"]) > 0:
        k_max = float(np.max(extra["kinetic"]))
        ax.plot(tt, (extra["energy"] - extra["energy"][0]) / k_max, color="k", lw=1.0, label="(E − E(0)) / max K")
        ax.plot(tt, extra["kinetic"] / k_max, color="0.6", lw=0.8, label="K / max K")
        ax.set_ylabel(f"energy / max K (max K = {k_max:.3g} B/a)")
        ax.set_title("(d) energy drift, relative to the kinetic energy")
    else:
        for k, a in extra.items():
            ax.plot(tt, a - a[0] if k == "energy" else a, lw=1.0, label="E − E(0)" if k == "energy" else k)
        ax.set_ylabel("energy (B/a)")
        ax.set_title("(d) energy")
    ax.legend()


def step_text(run):
    """The step control of a run in words: adaptive (rtol and the step range taken) or fixed dt."""
    p, steps = run.params, run.meta.get("steps") or {}
    if p.get("rtol") is not None:
        text = f"adaptive steps, rtol = {p['rtol']:g}"
        if steps.get("h_min") is not None:
            text += f", h = {steps['h_min']:.2g} … {steps['h_max']:.2g} ({steps.get('accepted', '?')} steps)"
        return text
    return f"fixed steps dt = {p.get('dt')}"


def _title(run, phys, units):
    p = run.params
    m = run.meta
    status = m.get("status", "unknown")
    ct = m.get("contact_time")
    line1 = status if ct is None else ("" if status == RunStatus.CONTACT else f"{status}, ") + f"contact at t = {ct:.4g}"
    if ct is not None and phys:
        line1 += f" ({ct * phys['t_star'] * 1e3:.4g} ms)"
    if m.get("message") and status in (RunStatus.FAILED, RunStatus.INTERRUPTED):
        line1 += f": {m['message']}"
    init = p.get("init", "?")
    seed = f"eps = {p.get('eps')}, seed = {p.get('seed')}" if init == "noise" else \
        f"n = {p.get('mode')}, alpha0 = {p.get('alpha0')}"
    line2 = (f"P = {p.get('pressure', float('nan')):.6g}, N = {p.get('nodes')}, {step_text(run)}, "
             f"t_end = {p.get('t_end', float('nan')):.6g}, init = {init} ({seed}), start = {p.get('start')}")
    lines = [line1, line2]
    if phys:
        i = phys.get("inputs", {})
        load = f"tension = {i['tension']:g} N/m" if "tension" in i else f"q = {i.get('pressure_load', 0):g} Pa"
        lines.append(f"E = {i.get('youngs', 0):g} Pa, rho = {i.get('density', 0):g} kg/m^3, "
                     f"a = {1e3 * phys['radius']:g} mm, h = {1e3 * i.get('thickness', 0):g} mm ({i.get('section')}), "
                     f"{load};  t* = {phys['t_star']:.4g} s")
    return "\n".join(lines)
