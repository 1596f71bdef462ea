"""Animate a run file: the ring's shape frame by frame, as GIF or MP4.

Memory stays flat in the number of frames:

* the run file is opened lazily (:func:`open_run_lazy`): the snapshot arrays
  of an ``.npz`` written by :meth:`ringbuckle.io.RunResult.save` are stored
  uncompressed, so a frame reads only its own row straight out of the zip
  archive (:class:`RowReader`; not a memory map, whose touched pages would
  add up in the resident set over a long run);
* one figure is drawn and its artists are updated in place;
* a GIF is streamed to disk one frame at a time by :class:`StreamingGifWriter`.
  (matplotlib's ``PillowWriter`` keeps every frame as a PIL image until the
  end, and Pillow's ``save_all`` keeps them all too, so neither is flat; each
  frame is still encoded by Pillow.)  MP4 goes through matplotlib's
  ``FFMpegWriter``, which pipes frames to ``ffmpeg``.

Output is written atomically (:func:`ringbuckle.files.atomic_write`, and
:func:`~ringbuckle.files.atomic_path` for ffmpeg, which opens the file itself): to
a temporary file in the same directory, renamed over the target only when the
last frame is written, removed on any error or Ctrl-C. The progress line is
:class:`ringbuckle.progress.ProgressBar`, on a terminal only.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..io import RunStatus, atomic_path, atomic_write, check_output
from ..progress import ProgressBar
from .gifwriter import StreamingGifWriter
from .style import dark_viridis
from .runreader import LazyRun, RowReader, open_run_lazy  # noqa: F401 (the module's API, re-exported)

__all__ = ["open_run_lazy", "LazyRun", "RowReader", "frame_indices", "animate", "StreamingGifWriter",
           "COLORS", "UNITS", "SUFFIXES"]

COLORS = ("time", "curvature", "tension")
UNITS = ("dimensionless", "physical")
SUFFIXES = (".gif", ".mp4")
#: blue (below) - black (the first frame's value) - red (above): a diverging map whose centre,
#: the undeformed ring, stays visible on white (coolwarm's centre is near-white)
FIELD_CMAP = "ringbuckle_diverging"


def frame_indices(n_snapshots, every=1, max_frames=None):
    """Snapshots drawn: ``0, K, 2K, ...`` plus the last one (so the final state is always shown).

    If that makes more than ``max_frames`` frames, ``K`` is raised to the
    smallest stride that fits (the animation still spans the whole run).

    Returns
    -------
    idx : int ndarray
    every : int, the stride used
    """
    every = int(every)
    if every < 1:
        raise ValueError(f"--every must be >= 1, got {every}")
    if max_frames is not None and max_frames < 2:
        raise ValueError(f"--max-frames must be >= 2, got {max_frames}")

    def build(k):
        idx = np.arange(0, n_snapshots, k)
        return idx if idx[-1] == n_snapshots - 1 else np.append(idx, n_snapshots - 1)

    idx = build(every)
    if max_frames is not None and idx.size > max_frames:
        every = max(every, -(-(n_snapshots - 1) // (max_frames - 1)))
        idx = build(every)
        while idx.size > max_frames:
            every += 1
            idx = build(every)
    return idx, every


def scales(run, units):
    """Length and time labels and factors: ``(L, length_label, time_factor_ms or None)``."""
    phys = run.physical
    if units == "physical":
        if not phys:
            raise ValueError(f"{run.path}: --units physical, but the run has no physical units "
                             "(simulate with --youngs --density --radius --thickness --section --tension)")
        return 1e3 * float(phys["radius"]), "mm", 1e3 * float(phys["t_star"])
    return 1.0, "a", None


def time_label(t, t_ms):
    """``t = 1.234`` and, for a physical run, ``t = 1.234 t* (56.7 ms)``."""
    s = f"t = {t:.4g}"
    return s + (f" t* ({t * t_ms:.4g} ms)" if t_ms is not None else "")


def animate(path, out, fps=20.0, color="time", units="dimensionless", every=1, max_frames=1000,
            dpi=100, size=4.0, progress=True, skip_static=False):
    """Animate the run file ``path`` into ``out`` (``.gif`` or ``.mp4``).

    Parameters
    ----------
    path : run file
    out : output path; the suffix picks the format
    fps : frames per second
    color : ``time`` (the line's colour moves along a colour map with t),
        ``curvature`` (kappa) or ``tension`` (lam) on a fixed scale over the whole run
        (:meth:`LazyRun.field_percentiles`; values beyond it saturate)
    units : ``dimensionless`` (lengths in a, times in t*) or ``physical`` (mm, ms)
    every, max_frames : see :func:`frame_indices`
    dpi, size : the frame is ``size * dpi`` pixels square (``size`` in inches)
    skip_static : drop the leading frames in which no node has moved a pixel from its
        place in the first frame but the last of them (:func:`static_frames`), so a run whose
        first part is a still circle does not spend most of the loop on it

    Returns
    -------
    dict : ``frames``, ``every``, ``size`` (px), ``out``

    Raises
    ------
    ValueError, RunFileError
        One-line messages for bad input (nothing is written).
    """
    out = Path(out)
    suffix, px = _check(out, color, units, fps, size, dpi, path)
    field = {"time": None, "curvature": "kappa", "tension": "lam"}[color]
    run = open_run_lazy(path, fields=("x", "y") + ((field,) if field else ()))
    idx, every = frame_indices(run.t.size, every, max_frames)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, draw, moving, pixel = _frame_figure(run, field, units, size, dpi)
    if skip_static:
        idx = idx[static_frames(run, idx, pixel):]
    bar = ProgressBar(idx.size, enabled=progress, terminal_only=True)
    try:
        if suffix == ".gif":
            _write_gif(fig, draw, moving, idx, out, px, fps, bar)
        else:
            _write_mp4(fig, draw, idx, out, fps, dpi, bar)
    finally:
        bar.close()
        plt.close(fig)
    return {"frames": int(idx.size), "every": every, "size": (px, px), "out": str(out)}


def _check(out, color, units, fps, size, dpi, path=None):
    """One-line errors for bad arguments; returns the suffix and the frame size in px."""
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"-o {out}: output must end in .gif or .mp4")
    if color not in COLORS:
        raise ValueError(f"--color must be one of {', '.join(COLORS)}, got {color!r}")
    if units not in UNITS:
        raise ValueError(f"--units must be one of {', '.join(UNITS)}, got {units!r}")
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"--fps must be > 0, got {fps}")
    check_output(out, "-o", inputs=(path,) if path is not None else ())
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("MP4 needs ffmpeg on PATH (not found); write a .gif instead")
    px = int(round(size * dpi))
    if px < 16 or px % 2:
        raise ValueError(f"frame size {px} px must be even and >= 16 (size * dpi)")
    return suffix, px


def _ring_axes(fig, run, L, length_unit, field):
    """Fixed axes over the whole run (so the ring does not jump) with the first frame in grey;
    returns the axes and the half width in display units."""
    (xlo, xhi), (ylo, yhi) = run.field_range("x"), run.field_range("y")
    if not (xlo <= xhi and ylo <= yhi) or not np.isfinite(run.t).all():
        raise ValueError(f"{run.path}: " + ("its times t are not all finite" if xlo <= xhi and ylo <= yhi else
                                        f"no snapshot has a finite x and y (all {run.t.size} are NaN or inf)")
                         + "; nothing to draw")
    half = 0.55 * max(xhi - xlo, yhi - ylo, 1e-12) * L
    cx, cy = 0.5 * (xlo + xhi) * L, 0.5 * (ylo + yhi) * L
    ax = fig.add_axes([0.15, 0.10, 0.62 if field else 0.80, 0.80])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_xlabel(f"x ({length_unit})")
    ax.set_ylabel(f"y ({length_unit})")
    ax.tick_params(labelsize=7)
    ring0 = (np.asarray(run.x[0]) * L, np.asarray(run.y[0]) * L)
    ax.plot(np.append(ring0[0], ring0[0][0]), np.append(ring0[1], ring0[1][0]), color="0.8", lw=0.8, zorder=0)
    return ax, half


def _field_artist(fig, ax, run, field):
    """The ring as a line coloured by ``field`` on a diverging scale, with its colour bar."""
    import matplotlib
    from matplotlib.collections import LineCollection
    from matplotlib.colors import LinearSegmentedColormap

    if FIELD_CMAP not in matplotlib.colormaps:
        matplotlib.colormaps.register(LinearSegmentedColormap.from_list(
            FIELD_CMAP, ["#3b4cc0", "#8fb1fe", "0.1", "#f49a7b", "#b40426"]))
    artist = LineCollection([], cmap=FIELD_CMAP, linewidths=1.6)
    centre = field_norm(run, field)
    artist.set_norm(centre)
    ax.add_collection(artist)
    cb = fig.colorbar(artist, cax=fig.add_axes([0.79, 0.10, 0.03, 0.80]), extend="both")
    name = {"kappa": r"curvature $\kappa$ (1/a)", "lam": r"tension $\lambda$ (B/a$^2$)"}[field]
    cb.set_label(f"{name}; black: {centre.vcenter:.3g}, the first frame's mean", fontsize=7)
    cb.ax.tick_params(labelsize=7)
    return artist


def _frame_figure(run, field, units, size, dpi):
    """The figure of one frame: returns ``(fig, draw(k, last), moving artists, one pixel in a)``."""
    import matplotlib.pyplot as plt

    L, length_unit, t_ms = scales(run, units)
    fig = plt.figure(figsize=(size, size), dpi=dpi)
    ax, half = _ring_axes(fig, run, L, length_unit, field)
    title = ax.set_title("", fontsize=9)
    pressure = run.meta.get("params", {}).get("pressure")
    head = "" if pressure is None else f"P = {float(pressure):.4g},  "
    t_span = float(run.t[-1] - run.t[0]) or 1.0
    cmap = dark_viridis()     # no near-white yellow end: the late frames stay readable on white
    artist = _field_artist(fig, ax, run, field) if field else ax.plot([], [], lw=1.6)[0]
    status_text = ax.text(0.02, 0.02, "", transform=ax.transAxes, fontsize=8, color="crimson")
    (marker,) = ax.plot([], [], "o", ms=6, mfc="none", mec="crimson", mew=1.5)

    def draw(k, last):
        x = np.asarray(run.x[k], dtype=float) * L
        y = np.asarray(run.y[k], dtype=float) * L
        xc, yc = np.append(x, x[0]), np.append(y, y[0])
        if field:
            pts = np.stack([xc, yc], axis=-1)
            artist.set_segments(np.stack([pts[:-1], pts[1:]], axis=1))
            c = np.asarray(run.fields[field][k], dtype=float)
            artist.set_array(0.5 * (c + np.roll(c, -1)))      # value at each segment's midpoint
        else:
            artist.set_data(xc, yc)
            artist.set_color(cmap((run.t[k] - run.t[0]) / t_span))
        title.set_text(head + time_label(float(run.t[k]), t_ms))
        if last:
            status_text.set_text(_status_line(run.meta, t_ms))
            if run.status == RunStatus.CONTACT:          # the last snapshot is the contact instant
                from ..model.contact import DEFAULT_CONTACT_DISTANCE, min_separation

                d = run.meta.get("params", {}).get("contact_distance", DEFAULT_CONTACT_DISTANCE)
                _, i, j = min_separation(x / L, y / L, max(float(d), 1e-3))
                if i >= 0:
                    marker.set_data([x[i], x[j]], [y[i], y[j]])

    # one pixel in units of a: the axes span 2 half (display units) over 0.8 of the frame
    return fig, draw, (artist, title, status_text, marker), 2 * half / L / (0.8 * size * dpi)


def _write_gif(fig, draw, moving, idx, out, px, fps, bar):
    # blitting: axes, ticks and colour bar are drawn once; per frame only the moving
    # artists are redrawn over a copy of that background (ticks cost ~3/4 of a full draw)
    for a in moving:
        a.set_animated(True)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    with atomic_write(out) as fh:
        gif = StreamingGifWriter(fh, (px, px), fps)
        for n, k in enumerate(idx):
            draw(int(k), n == idx.size - 1)
            canvas.restore_region(background)
            for a in moving:
                fig.draw_artist(a)
            gif.add(np.asarray(canvas.buffer_rgba())[..., :3])
            bar.update(n + 1, f"{n + 1}/{idx.size} frames")
        gif.close()


def _write_mp4(fig, draw, idx, out, fps, dpi, bar):
    from matplotlib.animation import FFMpegWriter

    with atomic_path(out) as tmp:
        writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
        with writer.saving(fig, tmp, dpi):
            for n, k in enumerate(idx):
                draw(int(k), n == idx.size - 1)
                writer.grab_frame()
                bar.update(n + 1, f"{n + 1}/{idx.size} frames")


def _status_line(meta, t_ms=None):
    """The run's end in words: ``stopped at self-contact, t = 0.93 (12 ms)``, ``run completed: reached
    t_end = 0.1, no self-contact``, ``run FAILED: ...``."""
    status = meta.get("status", "unknown")
    ct = meta.get("contact_time")
    when = "" if ct is None else f"t = {ct:.4g}" + (f" ({ct * t_ms:.4g} ms)" if t_ms is not None else "")
    if status == RunStatus.CONTACT:
        return f"stopped at self-contact, {when}"
    t_end = meta.get("params", {}).get("t_end")
    if status == RunStatus.COMPLETED:
        return "run completed: reached " + (f"t_end = {t_end:.4g}" if t_end is not None else "its end") + (
            f"; contact at {when}" if when else ", no self-contact")
    message = meta.get("message") or ""
    return {RunStatus.FAILED: "run FAILED", RunStatus.INTERRUPTED: "run interrupted"}.get(status, status) + (
        f": {message}" if message else "") + (f"; contact at {when}" if when else "")


def static_frames(run, idx, pixel):
    """How many leading frames of ``idx`` to drop: those in which no node has moved ``pixel``
    (in units of a) from the first frame, but the last of them (the still circle is shown once)."""
    x0, y0 = np.asarray(run.x[idx[0]], dtype=float), np.asarray(run.y[idx[0]], dtype=float)
    for n, k in enumerate(idx[1:], start=1):
        moved = np.max(np.hypot(np.asarray(run.x[k], dtype=float) - x0, np.asarray(run.y[k], dtype=float) - y0))
        if moved >= pixel:
            return max(0, n - 1)
    return max(0, len(idx) - 2)      # never moved: the first and the last frame


def field_norm(run, field):
    """A diverging colour scale centred on the first frame's mean of the field (κ = 1 for the
    circle: black is the undeformed ring), spanning the 1-99 % percentiles over the run."""
    from matplotlib.colors import TwoSlopeNorm

    lo, hi = run.field_percentiles(field)
    centre = float(np.mean(np.asarray(run.fields[field][0], dtype=float)))
    spread = max(hi - centre, centre - lo, 1e-12)
    return TwoSlopeNorm(vcenter=centre, vmin=min(lo, centre - 1e-3 * spread), vmax=max(hi, centre + 1e-3 * spread))
