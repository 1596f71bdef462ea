"""``ringbuckle animate``: a GIF or MP4 of a run file (see :mod:`ringbuckle.animation`)."""

from __future__ import annotations

import sys

from . import UsageError, finite_float


def register(sub):
    from ..plotting.animation import COLORS, UNITS

    p = sub.add_parser("animate", help="animate a run file (GIF or MP4)",
                       description="Draw the saved snapshots of RUN.npz one by one into a GIF (Pillow) "
                                   "or an MP4 (ffmpeg).")
    p.add_argument("run", metavar="RUN.npz", help="run file from ringbuckle simulate")
    p.add_argument("-o", "--out", required=True, metavar="OUT.gif|OUT.mp4", help="output file")
    p.add_argument("--fps", type=finite_float, default=20.0, help="frames per second (default 20)")
    p.add_argument("--color", choices=COLORS, default="time",
                   help="colour by time, curvature kappa or tension lambda (fixed scale over the run)")
    p.add_argument("--units", choices=UNITS, default="dimensionless",
                   help="lengths in a and times in t* (default), or mm and ms (runs with physical units)")
    p.add_argument("--every", type=int, default=1, help="draw every K-th snapshot (default 1); the last is always drawn")
    p.add_argument("--max-frames", type=int, default=1000,
                   help="at most M frames: raise the stride to fit (default 1000)")
    p.add_argument("--dpi", type=int, default=100, help="pixels per inch; frames are 4 x 4 in (default 100)")
    p.add_argument("--skip-static", action="store_true",
                   help="drop the leading frames in which the ring has not moved a pixel (but the last of them)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=handle)


def handle(args) -> int:
    from ..io import RunFileError
    from ..plotting.animation import animate

    try:
        info = animate(args.run, args.out, fps=args.fps, color=args.color, units=args.units,
                       every=args.every, max_frames=args.max_frames, dpi=args.dpi, progress=not args.quiet,
                       skip_static=args.skip_static)
    except (RunFileError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    print(f"ringbuckle animate: {info['frames']} frames (every {info['every']}), "
          f"{info['size'][0]}x{info['size'][1]} px -> {info['out']}", file=sys.stderr)
    return 0
