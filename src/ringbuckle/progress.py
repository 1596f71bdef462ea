"""The one progress bar of the package: a run's steps (``simulate``) and an animation's frames (``animate``).

On a terminal the line is redrawn in place (``\\r``) at most every
:data:`TERMINAL_INTERVAL` seconds; in a log file (the pipeline sends each run's
stderr to its log) it writes **one whole line per update**, at most every
:data:`LOG_INTERVAL` seconds, so a log reads as a list of progress lines. The last
update (``done == total``) is always drawn.

Why not tqdm (measured, docs/changes/session5-measure.md): to a file that is not
a terminal, tqdm writes its redraws as ``\r``-separated updates of one line that
ends only when the bar closes (checked with tqdm 4.70.2 and ``mininterval=10``),
where a pipeline log needs one line per update; it is no dependency of the package
(it is in the environment only for a benchmark's peer, PyElastica); its import
(60-95 ms alone, 6-15 ms after the solver's imports, ``python -X importtime``, load
about 2) would not matter. This module: 0.9 ms to import, 80 lines.
"""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar", "TERMINAL_INTERVAL", "LOG_INTERVAL", "WIDTH"]

#: seconds between two redraws on a terminal
TERMINAL_INTERVAL = 0.5
#: seconds between two lines in a log file
LOG_INTERVAL = 10.0
#: characters of the bar itself
WIDTH = 30


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):     # no isatty, or a closed file
        return False


class ProgressBar:
    """``[#####     ]  50.0%  NOTE  12s elapsed, ~12s left`` on ``stream`` (default stderr).

    Parameters
    ----------
    total : number
        What ``done`` reaches at the end (steps, frames).
    enabled : bool
        False draws nothing (``progress=False``).
    stream : file, optional
    delay : float
        Seconds before the first line (a short run shows none).
    terminal_only : bool
        Draw only if ``stream`` is a terminal (an animation's bar is no log line).
    """

    def __init__(self, total, *, enabled=True, stream=None, delay=0.0, terminal_only=False):
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.tty = _isatty(self.stream)
        self.enabled = bool(enabled) and (self.tty or not terminal_only)
        self.delay = float(delay)
        self.interval = TERMINAL_INTERVAL if self.tty else LOG_INTERVAL
        self.t0 = time.perf_counter()
        self.last = -float("inf")
        self.shown = False

    def update(self, done, note="") -> None:
        """Draw ``done`` of ``total`` with ``note`` (e.g. ``t=0.25``), if it is time to."""
        if not self.enabled:
            return
        now = time.perf_counter() - self.t0
        final = done >= self.total
        if now < self.delay or (now - self.last < self.interval and not final):
            return
        self.last = now
        frac = min(max(done / self.total, 0.0), 1.0) if self.total else 1.0
        eta = now / frac - now if frac > 0 else float("nan")
        msg = (f"[{'#' * int(WIDTH * frac):<{WIDTH}}] {100 * frac:5.1f}%  {note}{'  ' if note else ''}"
               f"{now:.0f}s elapsed, ~{eta:.0f}s left")
        print(("\r" if self.tty else "") + msg, end="" if self.tty else "\n", file=self.stream, flush=True)
        self.shown = True

    def close(self) -> None:
        """End the terminal line (a log's lines are complete already)."""
        if self.shown and self.tty:
            print(file=self.stream)
