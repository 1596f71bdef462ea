"""Newton's cost before and after a change of the solver, side by side: two code trees, interleaved.

Runs three groups of the pipeline's kinds of run in fresh processes, alternately with the code
of a base commit (checked out into a temporary git worktree) and with this checkout:

* ``noise_fixed``: noise runs saving every step (the ensembles of mode_statistics*.csv, the
  coarsening and loading-rate runs): fixed Δt = 1e-3, N = 256, P = 8, 32, 128, 256, two seeds;
* ``noise_adaptive``: noise runs at the pipeline's ``rtol = 1e-2``, P = 8, 32, 128;
* ``growth``: the seeded growth case of issue 25 (n = 3, P = 8.7, α0 = 1e-4, ``rtol = 1e-4``).

Per group and tree: Newton iterations and factorisations per step, the seconds spent in
``BandedNewton.solve_step`` and the process CPU seconds of the runs (the best of
``--repeat`` rounds; numba's kernels are loaded by two tiny runs first and not counted). The
CPU column also holds the session's other savings per step (the recorder's energies, BDF2's
coefficients once per attempt); the Newton column is Newton alone.

Written for the session-6 change of the refresh test (the position updates' contraction
instead of the residual's, :mod:`ringbuckle.integrate.stopping`) and of the fixed-step rule
(:class:`ringbuckle.integrate.control.StepError`): ``--base`` is the commit before them.

Writes ``results/benchmarks/newton_refresh.csv``. Usage:
``python benchmarks/newton_refresh.py --base d7d744d [--repeat 3] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)

ROOT = Path(__file__).resolve().parent.parent

GROUPS = {
    "noise_fixed": [dict(pressure=P, nodes=256, dt=1e-3, t_end=T, save_every=1, init="noise", eps=0.005, seed=s)
                    for P, T in [(32, 0.34), (128, 0.126), (256, 0.0786), (8, 1.0)] for s in range(2)],
    "noise_adaptive": [dict(pressure=P, nodes=256, dt=1e-3, t_end=T, save_every=17, init="noise", eps=0.005,
                            seed=s, rtol=1e-2) for P, T in [(128, 0.6), (32, 1.2), (8, 3.46)] for s in range(2)],
    "growth": [dict(pressure=8.7, nodes=256, dt=1e-3, t_end=2.0, save_every=10, init="mode", mode=3,
                    alpha0=1e-4, rtol=1e-4)],
}

# the child: runs one group with whatever ringbuckle its PYTHONPATH gives, prints one JSON line
CHILD = r"""
import json, sys, time
from ringbuckle.integrate import newton, run as run_mod
from ringbuckle.integrate.params import from_keywords
specs = json.loads(sys.argv[1])
spent = [0.0]
orig = newton.BandedNewton.solve_step
def timed(self, *a):
    t = time.perf_counter(); out = orig(self, *a); spent[0] += time.perf_counter() - t; return out
newton.BandedNewton.solve_step = timed
# every kernel loaded before the clock starts (numba's disk cache costs ~20 ms a kernel in a fresh
# process): a fixed-step noise run and an error-controlled one, which stops Newton by tolerance
run_mod.simulate(from_keywords(dict(pressure=8.0, nodes=64, t_end=0.01)), progress=False)
run_mod.simulate(from_keywords(dict(pressure=8.0, nodes=64, t_end=0.05, rtol=1e-2, save_dt=0.01)), progress=False)
spent[0] = 0.0
c0 = time.process_time(); steps = it = lu = 0
for kw in specs:
    nw = run_mod.simulate(from_keywords(kw), progress=False).meta["newton"]
    steps += nw["steps"]; it += nw["iterations"]; lu += nw["factorizations"]
print(json.dumps(dict(steps=steps, iterations=it, factorizations=lu, newton_s=spent[0],
                      cpu_s=time.process_time() - c0)))
"""


def run_group(src: Path, specs) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(specs)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="the commit to compare against (e.g. the one before a change)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks" / "newton_refresh.csv"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(wt), args.base],
                       check=True, capture_output=True)
        try:
            trees = {"base": wt / "src", "this": ROOT / "src"}
            best = {}
            for _ in range(args.repeat):
                for group, specs in GROUPS.items():
                    for name, src in trees.items():          # interleaved: base, this, base, this, ...
                        r = run_group(src, specs)
                        key = (group, name)
                        if key not in best or r["cpu_s"] < best[key]["cpu_s"]:
                            best[key] = r
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(wt)], capture_output=True)
    rows = []
    for (group, name), r in best.items():
        rows.append({"group": group, "code": args.base if name == "base" else "this checkout",
                     "steps": r["steps"], "iterations_per_step": r["iterations"] / r["steps"],
                     "factorizations_per_step": r["factorizations"] / r["steps"],
                     "newton_s": r["newton_s"], "cpu_s": r["cpu_s"]})
    for g in GROUPS:
        b, t = best[(g, "base")], best[(g, "this")]
        print(f"{g:15s} it/step {b['iterations'] / b['steps']:.2f} -> {t['iterations'] / t['steps']:.2f}, "
              f"LU/step {b['factorizations'] / b['steps']:.2f} -> {t['factorizations'] / t['steps']:.2f}, "
              f"Newton {b['newton_s']:.3f} -> {t['newton_s']:.3f} s, CPU {b['cpu_s']:.3f} -> {t['cpu_s']:.3f} s")
    write_table(args.out, rows, list(rows[0]),
                note=f"Newton's cost, base {args.base} against this checkout, best of {args.repeat} interleaved rounds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
