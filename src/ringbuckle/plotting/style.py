"""The shared figure style, the small drawing helpers, and the atomic save."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import io  # noqa: E402

COLUMN = 3.4   # inches, one journal column
PAGE = 7.0     # inches, two columns
GOLD, BLUE = "#d9a21b", "#2c5fa8"
STATUS_MARK = {io.RunStatus.COMPLETED: "", io.RunStatus.CONTACT: " (contact)", io.RunStatus.FAILED: " (FAILED)",
               io.RunStatus.INTERRUPTED: " (interrupted)"}

STYLE = {
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 6.5,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.0, "lines.markersize": 3,
    "axes.linewidth": 0.6, "xtick.major.width": 0.6, "ytick.major.width": 0.6,
    "xtick.direction": "in", "ytick.direction": "in", "xtick.top": True, "ytick.right": True,
    "legend.frameon": False, "figure.dpi": 150, "savefig.dpi": 300, "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02, "mathtext.fontset": "cm", "font.family": "serif",
    "pdf.fonttype": 42, "svg.hashsalt": "ringbuckle", "path.simplify": False,
}


def style():
    """Apply the shared style (journal-like, readable at column width)."""
    plt.rcParams.update(STYLE)


def label(ax, letter):
    ax.text(0.02, 0.98, f"({letter})", transform=ax.transAxes, va="top", ha="left", fontsize=8)


def status_note(status, contact_time=None):
    if status == io.RunStatus.CONTACT and contact_time is not None and np.isfinite(contact_time):
        return f"contact at t = {contact_time:.3g}"
    return {io.RunStatus.COMPLETED: "", io.RunStatus.FAILED: "run FAILED",
            io.RunStatus.INTERRUPTED: "interrupted"}.get(status, status)


def ring_axes(ax):
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for sp in ax.spines.values():
        sp.set_visible(False)


def save(fig, path) -> None:
    """Save a figure atomically (:func:`ringbuckle.io.atomic_write`), without dates in the file."""
    path = os.fspath(path)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    ext = os.path.splitext(path)[1].lstrip(".")
    metadata = {"CreationDate": None} if ext == "pdf" else {"Software": None} if ext == "png" else None
    with io.atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=ext, metadata=metadata)


def power_of_ten(values) -> int:
    """The power of ten of the largest |value| (0 for none or all zero): a scale to state in an
    axis label instead of Matplotlib's offset text in the corner."""
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v) & (v > 0)]
    if not v.size:
        return 0
    k = int(np.floor(np.log10(v.max())))
    return 0 if -2 <= k <= 2 else k


def dark_viridis():
    """viridis without its near-white yellow end, so the late curves keep their contrast on white."""
    from matplotlib import colors as mcolors

    return mcolors.LinearSegmentedColormap.from_list("viridis_dark", plt.get_cmap("viridis")(np.linspace(0, 0.78, 256)))


def step_control(df, by="P", name=None) -> str:
    """How the runs of a table were stepped, in words, from their run ids.

    An adaptive run's id ends in ``_rtol<r>`` (:func:`ringbuckle.pipeline.plan.run_id`): it took
    error-controlled steps (the id's ``dt`` the first one); any other run took fixed steps of
    ``dt``. The values of column ``by`` (called ``name`` in the text) are listed where the table
    mixes both.
    """
    import re

    runs = df.drop_duplicates("run")
    ids = runs["run"].astype(str)
    rtol = ids.map(lambda r: (re.search(r"_rtol([0-9.eE+-]+)", r) or [None, None])[1])
    dt = ids.map(lambda r: float(re.search(r"_dt([0-9.eE+-]+?)_", r).group(1)))
    parts = [(f"adaptive steps (error-controlled, rtol = {float(r):g})", runs[rtol == r])
             for r in sorted(set(rtol.dropna()), key=float)]
    parts += [(f"fixed steps Δt = {d:g}", runs[rtol.isna() & (dt == d)]) for d in sorted(set(dt[rtol.isna()]))]
    # a run id names its scheme at its end when it is not BDF2 (pipeline.specs.with_scheme)
    schemes = sorted({m.group(1) for m in ids.map(lambda r: re.search(r"_(rattle|nondissipative)$", r)) if m})
    if schemes:
        parts = [(f"{', '.join(s.upper() if s == 'rattle' else s for s in schemes)}, {p}", r) for p, r in parts]
    if len(parts) == 1 or by not in runs:
        return "; ".join(p for p, _ in parts)
    every = set(runs[by])

    def where(values):
        values, rest = sorted(set(values)), every - set(values)
        if all(v > max(values) for v in rest):
            return f"{name or by} ≤ {max(values):g}"
        if all(v < min(values) for v in rest):
            return f"{name or by} ≥ {min(values):g}"
        return f"{name or by} = {', '.join(f'{x:g}' for x in values)}"
    return "; ".join(f"{p} at {where(g[by])}" for p, g in parts)
