"""``ringbuckle plot``: the quick-look figure of a run file (see :mod:`ringbuckle.quicklook`)."""

from __future__ import annotations

import sys


def register(sub):
    p = sub.add_parser("plot", help="quick-look figure of a run file (PNG or PDF)",
                       description="Profiles, mode amplitudes, length error and energy of RUN.npz at a glance.")
    p.add_argument("run", metavar="RUN.npz", help="run file from ringbuckle simulate")
    p.add_argument("-o", "--out", required=True, metavar="OUT.png|OUT.pdf", help="output file")
    p.add_argument("--units", choices=("dimensionless", "physical"), default="dimensionless",
                   help="lengths in a and times in t* (default), or mm and ms (runs with physical units)")
    p.set_defaults(handler=handle)


def handle(args) -> int:
    from ..io import RunFileError
    from ..plotting.quicklook import quicklook
    from . import UsageError

    try:
        info = quicklook(args.run, args.out, units=args.units)
    except (RunFileError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    print(f"ringbuckle plot: selected mode n = {info['selected_mode']} (linear n* = {info['n_star']})"
          f" -> {info['out']}", file=sys.stderr)
    return 0
