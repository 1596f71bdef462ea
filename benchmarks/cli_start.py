"""Start-up time of the ``ringbuckle`` command, per sub-command: the median wall of a few calls.

Usage: ``python benchmarks/cli_start.py [REPEATS]``. Each call is a fresh process (the command
re-executes itself once to pin the floating-point path, ``ringbuckle._platform``), so this is
what a user waits for before the first line of output. ``main`` builds only the parser of the
sub-command asked for, so ``theory`` and ``units`` import neither numba nor matplotlib.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

CALLS = {
    "theory": ["theory", "--pressure", "8"],
    "units": ["units", "--youngs", "42e3", "--density", "1000", "--radius", "0.024",
              "--section", "square", "--thickness", "1e-3", "--tension", "0.0265"],
    "compare --help": ["compare", "--help"],
    "simulate --help": ["simulate", "--help"],
    "--help": ["--help"],
}


#: building the whole parser against the theory sub-command's alone, in fresh processes side by side
PARSERS = {"all sub-commands": "build_parser()", "theory only": "build_parser('theory')"}


def main(repeats: int = 5) -> None:
    print(f"{'parser built':<18} {'median_s':>9} {'min_s':>7}")
    walls = {name: [] for name in PARSERS}
    for _ in range(repeats):                      # interleaved, so load drifts hit both alike
        for name, call in PARSERS.items():
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", f"from ringbuckle.cli import build_parser; {call}"],
                           check=True)
            walls[name].append(time.perf_counter() - t0)
    for name, w in walls.items():
        print(f"{name:<18} {statistics.median(w):9.3f} {min(w):7.3f}")
    print()
    print(f"{'call':<18} {'median_s':>9} {'min_s':>7}")
    for name, args in CALLS.items():
        walls = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "ringbuckle", *args], check=True,
                           stdout=subprocess.DEVNULL)
            walls.append(time.perf_counter() - t0)
        print(f"{name:<18} {statistics.median(walls):9.3f} {min(walls):7.3f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
