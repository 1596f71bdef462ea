"""What the pinned floating-point path costs (ringbuckle._platform), side by side.

Runs the same solver runs with the pin (the default) and with this CPU's own
paths (``RINGBUCKLE_NATIVE_CPU=1``), interleaved, each in a fresh process, and
prints the solver's CPU time per step of each (from the run file's meta) and
their ratio. The numba caches of both targets are warmed first.

    python benchmarks/cpu_pin.py [--reps 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

CASES = {
    "noise P=32 N=256 fixed dt=1e-3": ["--pressure", "32", "--nodes", "256", "--t-end", "0.6", "--dt", "1e-3",
                                       "--save-every", "50", "--seed", "1"],
    "mode-3 P=8.7 N=256 rtol=1e-5": ["--pressure", "8.7", "--nodes", "256", "--t-end", "2", "--init", "mode",
                                     "--mode", "3", "--alpha0", "1e-4", "--rtol", "1e-5", "--save-dt", "0.05"],
}


def _one(args, native, out):
    env = dict(os.environ)
    env.pop("RINGBUCKLE_REEXECUTED", None)
    if native:
        env["RINGBUCKLE_NATIVE_CPU"] = "1"
    else:
        env.pop("RINGBUCKLE_NATIVE_CPU", None)
    subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", *args, "--quiet", "--out", str(out)],
                   env=env, check=True, capture_output=True)
    import numpy as np
    with np.load(out) as z:
        meta = json.loads(str(z["meta"]))
    return meta["wall_time"] / max(meta["newton"]["steps"], 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    reps = ap.parse_args().reps
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.npz"
        for args in CASES.values():          # warm both numba caches
            _one(args, True, out), _one(args, False, out)
        print(f"load average at start: {os.getloadavg()[0]:.2f}")
        print(f"{'case':36s} {'pinned ms/step':>15s} {'native ms/step':>15s} {'ratio':>7s}")
        for name, args in CASES.items():
            pinned, native = [], []
            for _ in range(reps):            # interleaved: drift of the machine hits both alike
                pinned.append(_one(args, False, out))
                native.append(_one(args, True, out))
            p, n = statistics.median(pinned) * 1e3, statistics.median(native) * 1e3
            print(f"{name:36s} {p:15.3f} {n:15.3f} {p / n:7.3f}")


if __name__ == "__main__":
    main()
