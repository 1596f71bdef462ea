"""Peak memory of ``ringbuckle animate`` on a long run: does it stay flat in the number of frames?

Writes a synthetic run file of ``--frames`` snapshots of an N-node ring (a
growing mode-3 shape; the fields are only for drawing, not a solution), then
animates it in a child process for several frame counts and reports the
child's peak resident memory (``VmHWM`` of ``/proc/self/status``; the child's
``ru_maxrss`` is useless here: Linux carries it over ``exec`` from the forked
copy of this parent, which holds the synthetic arrays),
next to the size of the arrays and the cost of ``io.load_run``.

Usage::

    PYTHONPATH=src python benchmarks/animate_memory.py --frames 10000 --nodes 256 --dpi 40
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def synthetic_run(path, n_t, n):
    from ringbuckle.io import RunResult

    t = np.linspace(0.0, 2.0, n_t)
    s = 2 * np.pi * np.arange(n) / n
    amp = 0.3 * (np.cosh(2.0 * t) - 1) / (np.cosh(4.0) - 1)
    r = 1.0 + amp[:, None] * np.cos(3 * s)[None, :]
    x, y = r * np.sin(s), -r * np.cos(s)
    kappa = 1.0 + 8 * amp[:, None] * np.cos(3 * s)[None, :]
    z = np.zeros_like(x)
    meta = {"params": {"pressure": 12.0, "nodes": n, "dt": float(t[1] - t[0]), "t_end": 2.0},
            "status": "completed", "contact_time": None}
    RunResult(t=t, s=s, x=x, y=y, theta=z, kappa=kappa, Fx=z, Fy=z, lam=kappa - 1, meta=meta).save(path)


CHILD = """
import sys, time
from ringbuckle import cli
t0 = time.perf_counter()
rc = cli.main(sys.argv[1:])
hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1]
print(rc, time.perf_counter() - t0, hwm, flush=True)
"""


def child(argv):
    r = subprocess.run([sys.executable, "-c", CHILD, *argv], capture_output=True, text=True,
                       env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
    if r.returncode != 0:
        raise SystemExit(r.stderr)
    rc, wall, rss = r.stdout.split()
    return int(rc), float(wall), int(rss) / 1024.0      # VmHWM is in kB


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10_000)
    ap.add_argument("--nodes", type=int, default=256)
    ap.add_argument("--dpi", type=int, default=40)
    ap.add_argument("--counts", default="100,1000,10000", help="frame counts to animate")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        run = Path(d) / "big.npz"
        synthetic_run(run, args.frames, args.nodes)
        print(f"run file: {args.frames} snapshots x N = {args.nodes}: {run.stat().st_size / 2**20:.1f} MiB "
              f"(one (T, N) field: {args.frames * args.nodes * 8 / 2**20:.1f} MiB)")
        code = ("from ringbuckle.io import load_run; load_run(%r); "
                "print(0, 0, [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1])"
                % str(run))
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        print(f"io.load_run alone (all arrays in memory): peak RSS {int(r.stdout.split()[2]) / 1024:.0f} MiB")
        small = Path(d) / "small.npz"
        synthetic_run(small, 10, args.nodes)
        _, wall, rss = child(["animate", str(small), "-o", str(Path(d) / "small.gif"), "--dpi", str(args.dpi),
                              "--quiet"])
        print(f"baseline (10-snapshot run, 10 frames; imports + figure): peak RSS {rss:.0f} MiB, {wall:.1f} s")
        for n in (int(c) for c in args.counts.split(",")):
            out = Path(d) / f"a{n}.gif"
            every = max(1, args.frames // n)
            _, wall, rss = child(["animate", str(run), "-o", str(out), "--every", str(every),
                                  "--max-frames", str(args.frames), "--dpi", str(args.dpi), "--quiet"])
            from PIL import Image

            with Image.open(out) as im:
                frames = im.n_frames
            print(f"{frames:6d} frames (every {every}): peak RSS {rss:6.0f} MiB, {wall:6.1f} s, "
                  f"GIF {out.stat().st_size / 2**20:.2f} MiB")


if __name__ == "__main__":
    main()
