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

Output is written atomically: to a temporary file in the same directory,
renamed over the target only when the last frame is written, removed on any
error or Ctrl-C.
"""

from __future__ import annotations

import contextlib
import io as _io
import os
import shutil
import struct
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

from ..io import FIELDS, RunFileError, check_output, verify_run

__all__ = ["open_run_lazy", "LazyRun", "RowReader", "frame_indices", "animate", "StreamingGifWriter",
           "COLORS", "UNITS", "SUFFIXES"]

COLORS = ("time", "curvature", "tension")
UNITS = ("dimensionless", "physical")
SUFFIXES = (".gif", ".mp4")
_CHUNK = 512      # rows per block when scanning a whole field (bounded temporary memory)


class LazyRun:
    """A run file's ``t``, ``s``, ``meta`` in memory and its (T, N) fields memory-mapped.

    Attributes
    ----------
    path : Path
    t, s : ndarray
    meta : dict
    fields : dict of (T, N) array-likes (:class:`RowReader` where possible)
    """

    def __init__(self, path, t, s, meta, fields, extra):
        self.path, self.t, self.s, self.meta, self.fields, self.extra = path, t, s, meta, fields, extra

    def __getattr__(self, name):
        try:
            return self.__dict__["fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def status(self):
        return self.meta.get("status", "unknown")

    @property
    def physical(self):
        return self.meta.get("physical")

    def field_range(self, name):
        """``(min, max)`` of the finite values of a field over the whole run, read in blocks of rows.

        ``(inf, -inf)`` if the field has no finite value.
        """
        a = self.fields[name]
        lo, hi = np.inf, -np.inf
        for i in range(0, a.shape[0], _CHUNK):
            block = np.asarray(a[i:i + _CHUNK])
            block = block[np.isfinite(block)]
            if block.size:
                lo, hi = min(lo, float(block.min())), max(hi, float(block.max()))
        return lo, hi

    def field_percentiles(self, name, q=(1.0, 99.0), max_rows=256):
        """Robust colour limits: percentiles ``q`` of a field over up to ``max_rows`` evenly spaced snapshots.

        Min/max would let a start-up transient or the contact spike set the
        scale (lambda jumps by an order of magnitude in the first step from
        rest), leaving the rest of the run in one colour; the sample bounds
        the memory for long runs.
        """
        a = self.fields[name]
        rows = np.unique(np.linspace(0, a.shape[0] - 1, min(max_rows, a.shape[0])).round().astype(int))
        sample = np.stack([np.asarray(a[int(k)]) for k in rows])
        sample = sample[np.isfinite(sample)]
        if not sample.size:
            return 0.0, 1.0
        lo, hi = np.percentile(sample, q)
        return float(lo), float(hi)


class RowReader:
    """Rows of a C-ordered 2-D array stored at ``offset`` in a file, read on demand.

    ``reader[k]`` (one row) and ``reader[i:j]`` (a block) read just those
    bytes with ``os.pread``; nothing stays resident between reads, unlike a
    memory map whose touched pages count towards the resident set.
    """

    def __init__(self, path, offset, shape, dtype):
        self.path, self.offset, self.shape, self.dtype = str(path), int(offset), tuple(shape), np.dtype(dtype)
        self._row = self.shape[1] * self.dtype.itemsize

    def _read(self, i, j):
        with open(self.path, "rb") as fh:
            buf = os.pread(fh.fileno(), (j - i) * self._row, self.offset + i * self._row)
        if len(buf) != (j - i) * self._row:
            raise RunFileError(f"{self.path}: truncated run file")
        return np.frombuffer(buf, dtype=self.dtype).reshape(j - i, self.shape[1])

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):
            k = int(key) + (self.shape[0] if key < 0 else 0)
            if not 0 <= k < self.shape[0]:
                raise IndexError(key)
            return self._read(k, k + 1)[0]
        if isinstance(key, slice) and key.step in (None, 1):
            i, j, _ = key.indices(self.shape[0])
            return self._read(i, max(i, j))
        raise TypeError("RowReader supports an integer or a contiguous slice")

    def __array__(self, dtype=None, copy=None):
        a = self._read(0, self.shape[0])
        return a if dtype is None else a.astype(dtype)


def _member_rows(path, zf, info):
    """A :class:`RowReader` on an uncompressed ``.npy`` member of a zip file; None if it cannot be."""
    if info.compress_type != zipfile.ZIP_STORED:
        return None
    with open(path, "rb") as fh:
        fh.seek(info.header_offset)
        local = fh.read(30)
        if local[:4] != b"PK\x03\x04":
            return None
        name_len, extra_len = struct.unpack("<HH", local[26:30])
        start = info.header_offset + 30 + name_len + extra_len
        fh.seek(start)
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            return None
        data_offset = fh.tell()
    if dtype.hasobject or fortran or len(shape) != 2:
        return None
    if data_offset - start + int(np.prod(shape)) * dtype.itemsize > info.file_size:
        raise RunFileError(f"{path}: truncated run file ({info.filename})")
    return RowReader(path, data_offset, shape, dtype)


def open_run_lazy(path, fields=("x", "y", "kappa", "lam"), extra=()):
    """Open a run file without reading its snapshot arrays into memory.

    Parameters
    ----------
    path : path-like
    fields : names of the (T, N) fields to map (any of :data:`ringbuckle.io.FIELDS`)
    extra : names of optional arrays to read if present (e.g. ``energy``)

    Raises
    ------
    RunFileError
        No such file, not a zip/npz, missing arrays, inconsistent shapes, a
        member that fails its CRC, arrays that fail the digest, bad meta: the
        whole file is checked first by :func:`ringbuckle.io.verify_run`
        (streaming, flat memory), since the rows are read lazily afterwards.
    """
    path = Path(path)
    meta = verify_run(path)
    try:
        with zipfile.ZipFile(path) as zf:
            names = {n[:-4]: zf.getinfo(n) for n in zf.namelist() if n.endswith(".npy")}
            missing = [k for k in ("t", "s", "meta") + FIELDS if k not in names]
            if missing:
                raise RunFileError(f"{path}: not a ringbuckle run (missing {', '.join(missing)})")
            with np.load(path, allow_pickle=False) as data:
                t = np.asarray(data["t"], dtype=float)
                s = np.asarray(data["s"], dtype=float)
                got = {}
                for k in fields:
                    m = _member_rows(path, zf, names[k])
                    got[k] = m if m is not None else data[k]
                ext = {k: data[k] for k in extra if k in names}
    except RunFileError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        raise RunFileError(f"{path}: unreadable or truncated run file ({exc.__class__.__name__}: {exc})") from None
    for k, a in got.items():
        if a.shape != (t.shape[0], s.shape[0]):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {a.shape}")
    if t.size == 0:
        raise RunFileError(f"{path}: run file has no snapshots")
    return LazyRun(path, t, s, meta, got, ext)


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


class StreamingGifWriter:
    """A looping GIF written frame by frame (constant memory), each frame encoded by Pillow.

    Each RGB frame is quantised to its own 256-colour palette (stored as the
    frame's local colour table) and LZW-encoded by Pillow; only the bytes of
    the image block are kept, so nothing accumulates between frames.  The
    fast-octree quantiser takes ~3 ms for a 400 px frame (median cut ~30 ms)
    for a colour error of at most ~14/255 on anti-aliased line art; frames
    with at most 256 colours come out exact.

    Parameters
    ----------
    fh : binary file object
    size : (width, height) in pixels
    fps : float
    """

    def __init__(self, fh, size, fps):
        self.fh, self.size = fh, tuple(int(v) for v in size)
        self.delay = max(1, int(round(100.0 / fps)))      # GIF delays are in 1/100 s
        self.frames = 0
        w, h = self.size
        fh.write(b"GIF89a" + struct.pack("<HHBBB", w, h, 0x70, 0, 0))  # no global colour table
        fh.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")        # loop forever

    def add(self, rgb):
        """Append one frame, an (H, W, 3) uint8 array."""
        from PIL import Image

        if rgb.shape[1::-1] != self.size:
            raise ValueError(f"frame size {rgb.shape[1::-1]} != {self.size}")
        im = Image.fromarray(rgb, "RGB").quantize(256, method=Image.Quantize.FASTOCTREE,
                                                  dither=Image.Dither.NONE)
        buf = _io.BytesIO()
        im.save(buf, format="GIF", optimize=False)
        self.fh.write(b"\x21\xf9\x04\x04" + struct.pack("<H", self.delay) + b"\x00\x00")  # disposal 1
        self.fh.write(_image_block(buf.getvalue()))
        self.frames += 1

    def close(self):
        self.fh.write(b"\x3b")


def _image_block(gif):
    """The image descriptor (with the colour table made local) and LZW data of a one-frame GIF."""
    packed = gif[10]
    pos = 13
    table = b""
    if packed & 0x80:
        bits = packed & 0x07
        table = gif[pos:pos + 3 * 2 ** (bits + 1)]
        pos += len(table)
    while gif[pos] == 0x21:                     # skip extensions (comment, graphic control)
        pos += 2
        while gif[pos]:
            pos += gif[pos] + 1
        pos += 1
    if gif[pos] != 0x2C:
        raise RuntimeError("unexpected GIF layout from Pillow")
    desc = bytearray(gif[pos:pos + 10])
    pos += 10
    if not desc[9] & 0x80:                       # move the global table into the frame
        desc[9] = 0x80 | (desc[9] & 0x40) | bits
    else:
        table = b""
    end = pos + 1                                # LZW minimum code size, then sub-blocks
    while gif[end]:
        end += gif[end] + 1
    return bytes(desc) + table + gif[pos:end + 1]


class _Bar:
    """A progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total, enabled=True):
        self.total = total
        self.on = enabled and sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self.last = -1.0

    def update(self, done):
        if not self.on:
            return
        now = time.perf_counter() - self.t0
        if now - self.last < 0.2 and done < self.total:
            return
        self.last = now
        frac = done / self.total
        print(f"\r[{'#' * int(30 * frac):<30}] {done}/{self.total} frames  {now:.0f}s",
              end="", file=sys.stderr, flush=True)

    def close(self):
        if self.on:
            print(file=sys.stderr)


@contextlib.contextmanager
def _atomic_path(path):
    """A temporary path beside ``path`` (same suffix, for ffmpeg); renamed over it on success."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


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
            dpi=100, size=4.0, progress=True):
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

    Returns
    -------
    dict : ``frames``, ``every``, ``size`` (px), ``out``

    Raises
    ------
    ValueError, RunFileError
        One-line messages for bad input (nothing is written).
    """
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"-o {out}: output must end in .gif or .mp4")
    if color not in COLORS:
        raise ValueError(f"--color must be one of {', '.join(COLORS)}, got {color!r}")
    if units not in UNITS:
        raise ValueError(f"--units must be one of {', '.join(UNITS)}, got {units!r}")
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"--fps must be > 0, got {fps}")
    check_output(out, "-o", inputs=(path,))
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("MP4 needs ffmpeg on PATH (not found); write a .gif instead")
    px = int(round(size * dpi))
    if px < 16 or px % 2:
        raise ValueError(f"frame size {px} px must be even and >= 16 (size * dpi)")

    field = {"time": None, "curvature": "kappa", "tension": "lam"}[color]
    run = open_run_lazy(path, fields=("x", "y") + ((field,) if field else ()))
    L, length_unit, t_ms = scales(run, units)
    idx, every = frame_indices(run.t.size, every, max_frames)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    # fixed axes over the whole run, so the ring does not jump
    (xlo, xhi), (ylo, yhi) = run.field_range("x"), run.field_range("y")
    if not (xlo <= xhi and ylo <= yhi) or not np.isfinite(run.t).all():
        raise ValueError(f"{path}: " + ("its times t are not all finite" if xlo <= xhi and ylo <= yhi else
                                        f"no snapshot has a finite x and y (all {run.t.size} are NaN or inf)")
                         + "; nothing to draw")
    half = 0.55 * max(xhi - xlo, yhi - ylo, 1e-12) * L
    cx, cy = 0.5 * (xlo + xhi) * L, 0.5 * (ylo + yhi) * L

    fig = plt.figure(figsize=(size, size), dpi=dpi)
    ax = fig.add_axes([0.15, 0.10, 0.62 if field else 0.80, 0.80])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_xlabel(f"x ({length_unit})")
    ax.set_ylabel(f"y ({length_unit})")
    ax.tick_params(labelsize=7)
    title = ax.set_title("", fontsize=9)
    t_span = float(run.t[-1] - run.t[0]) or 1.0
    cmap = plt.get_cmap("viridis")
    if field:
        lo, hi = run.field_percentiles(field)
        if hi <= lo:
            hi = lo + 1e-12
        artist = LineCollection([], cmap="coolwarm", linewidths=1.6)
        artist.set_clim(lo, hi)
        ax.add_collection(artist)
        cax = fig.add_axes([0.79, 0.10, 0.03, 0.80])
        cb = fig.colorbar(artist, cax=cax, extend="both")
        cb.set_label({"kappa": r"curvature $\kappa$ (1/a)", "lam": r"tension $\lambda$ (B/a$^2$)"}[field],
                     fontsize=8)
        cb.ax.tick_params(labelsize=7)
    else:
        (artist,) = ax.plot([], [], lw=1.6)
    ring0 = (np.asarray(run.x[0]) * L, np.asarray(run.y[0]) * L)
    ax.plot(np.append(ring0[0], ring0[0][0]), np.append(ring0[1], ring0[1][0]), color="0.8", lw=0.8, zorder=0)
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
        title.set_text(time_label(float(run.t[k]), t_ms))
        if last:
            status_text.set_text(_status_line(run.meta, t_ms))
            if run.status == "contact":          # the last snapshot is the contact instant
                from ..model.contact import DEFAULT_CONTACT_DISTANCE, min_separation

                d = run.meta.get("params", {}).get("contact_distance", DEFAULT_CONTACT_DISTANCE)
                _, i, j = min_separation(x / L, y / L, max(float(d), 1e-3))
                if i >= 0:
                    marker.set_data([x[i], x[j]], [y[i], y[j]])

    bar = _Bar(idx.size, progress)
    try:
        if suffix == ".gif":
            from ..io import atomic_write

            # blitting: axes, ticks and colour bar are drawn once; per frame only the moving
            # artists are redrawn over a copy of that background (ticks cost ~3/4 of a full draw)
            moving = (artist, title, status_text, marker)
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
                    bar.update(n + 1)
                gif.close()
        else:
            from matplotlib.animation import FFMpegWriter

            with _atomic_path(out) as tmp:
                writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
                with writer.saving(fig, tmp, dpi):
                    for n, k in enumerate(idx):
                        draw(int(k), n == idx.size - 1)
                        writer.grab_frame()
                        bar.update(n + 1)
    finally:
        bar.close()
        plt.close(fig)
    return {"frames": int(idx.size), "every": every, "size": (px, px), "out": str(out)}


def _status_line(meta, t_ms=None):
    """``contact at t = 0.93 (12 ms)``, ``completed``, ``failed: ...``."""
    status = meta.get("status", "unknown")
    ct = meta.get("contact_time")
    when = "" if ct is None else f"t = {ct:.4g}" + (f" ({ct * t_ms:.4g} ms)" if t_ms is not None else "")
    if status == "contact":
        return f"contact at {when}"
    return status + (f"; contact at {when}" if when else "")
