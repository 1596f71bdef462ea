"""The benchmarks' one way to write a table: a ``# `` provenance line, then CSV, atomically."""

from __future__ import annotations

import csv
import os
import platform
import time
from pathlib import Path

from ringbuckle import __version__
from ringbuckle.io import atomic_write, git_commit


def write_table(out, rows, keys, note: str = "") -> Path:
    """Write ``rows`` (dicts) under the header ``keys`` to ``out``; floats with 6 digits.

    The first line names the package version, the commit, the machine, the core count and
    the date, plus ``note`` (what the numbers are).
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out, "w") as fh:
        fh.write(f"# ringbuckle {__version__} {git_commit()} on {platform.processor() or platform.machine()}, "
                 f"{os.cpu_count()} cores, {time.strftime('%Y-%m-%d')}" + (f"; {note}" if note else "") + "\n")
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    print(f"wrote {out}")
    return out
