"""Peer benchmark: ringbuckle vs PyElastica on the growth of a seeded mode-3 ring.

The case: mode-3 seed ``alpha0 = 1e-4`` (`eqn:WNA_IC`) at ``P = 8.7``, released from rest and run
to ``T = 2``.  Both codes get the same initial node positions (ringbuckle's seeded shape) and
the same diagnostics, computed here with ringbuckle's functions on the sampled node positions
(one sample every 0.01 time units on both sides):

* ``sigma``: :func:`ringbuckle.analysis.measure.growth_rate_fit` of ``alpha_num(x, y, s, 3)``
  (`eqn:AlphaNum`) over the whole run, exactly as ``analysis.tabulate_growth`` does, against
  `eq:Sigma` (``sigma = 2.24499``);
* the wall seconds of the stepping loop per unit simulated time (each run alone, the fastest
  of ``--repeat`` interleaved rounds; start-up, imports and numba compilation excluded, reported
  separately as ``setup_wall_s``); ringbuckle at fixed steps and error-controlled
  (``--rtol 1e-4``, ``1e-5``, saving on the multiples of 0.01 like the pipeline's seeded runs);
  ``pyelastica_over_this`` is PyElastica N = 128 (its stability limit Δt = 5e-5, σ within 0.5 %
  of `eq:Sigma`) over the row's wall per unit time: the speed ratio at equal σ accuracy for the
  rows whose σ is as close. ringbuckle's ``wall_per_t`` (its own loop timer in a fresh
  ``ringbuckle simulate`` process) includes the first call of each compiled kernel, which
  loads it from numba's disk cache, while PyElastica's worker steps a throwaway circle first;
  so each ringbuckle run is also timed again in this process with warm kernels
  (``warm_wall_per_t``, ``cpu_per_t``: wall and CPU seconds of the loop; PyElastica's are
  its worker's loop wall and CPU), the fastest of the rounds each. The CPU ratio is the one a
  shared machine's load disturbs least;
* the max relative length error ``|l - 2 pi| / 2 pi`` over the samples;
* ``fit_rms_rel``: the rms relative residual of the cosh fit (how far alpha(t) is from a cosh).

PyElastica is never a dependency of ringbuckle: it lives in its own virtual environment
(``benchmarks/.venv-pyelastica``, git-ignored, created on first use with ``python -m venv`` and
``pip install pyelastica==1.0.0``) and runs ``benchmarks/_pyelastica_worker.py`` as a
subprocess.  ringbuckle runs as ``ringbuckle simulate`` with ``PYTHONPATH`` set to this
checkout's ``src``.

Writes ``results/benchmarks/peer.csv`` (a ``# `` provenance line, then the table) and prints it.

Usage: ``python benchmarks/peer_pyelastica.py [--quick] [--out results/benchmarks/peer.csv]``
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
sys.path.insert(0, str(SRC))  # this checkout's ringbuckle, not an installed one

from ringbuckle import __version__  # noqa: E402
from ringbuckle.analysis import measure  # noqa: E402
from ringbuckle.theory import linear  # noqa: E402
from ringbuckle.model.initial import initial_state  # noqa: E402
from ringbuckle.io import atomic_write, git_commit, load_run  # noqa: E402
from ringbuckle.model.physics import DiscreteRing  # noqa: E402

MODE, ALPHA0, PRESSURE, T_END = 3, 1e-4, 8.7, 2.0
SAMPLE_DT = 0.01
PYELASTICA_VERSION = "1.0.0"
VENV = ROOT / "benchmarks" / ".venv-pyelastica"
WORKER = ROOT / "benchmarks" / "_pyelastica_worker.py"
# stable step of the r = 0.01 a rod at N = 128-256 (measured: dt = 1e-4 blows up at N = 128;
# dt = 2.5e-5 gives the same sigma as 5e-5 to 6 digits, 2.25501: converged in dt)
PE_DT = 5e-5
KEYS = ["code", "version", "N", "dt", "rtol", "steps", "newton_it_per_step", "sigma_measured", "sigma_theory",
        "rel_error", "fit_rms_rel", "max_length_error", "wall_per_t", "wall_ms_per_step", "setup_wall_s",
        "wall_ratio", "pyelastica_over_this", "cpu_per_t", "pyelastica_over_this_cpu",
        "warm_wall_per_t", "pyelastica_over_this_warm"]
#: the error-controlled ringbuckle runs (N, rtol); first step 1e-3
RB_RTOL_CASES = [(256, 1e-4), (256, 1e-5)]
#: the PyElastica run the ratio is taken against: N = 128 at its stability limit (its sigma is
#: within 0.5 % of eq:Sigma, as ringbuckle's N = 256 runs at rtol 1e-4 and 1e-5)
PE_REF = (128, PE_DT)


def _env():
    env = dict(os.environ, PYTHONPATH=str(SRC))
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env[var] = "1"  # one thread on both sides: a like-for-like serial comparison
    return env


def ensure_venv(venv=VENV, want=PYELASTICA_VERSION):
    """The venv's python, creating the venv and installing pyelastica==want if needed."""
    py = venv / "bin" / "python"
    if not py.exists():
        print(f"creating {venv} (python -m venv; pip install pyelastica=={want})", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", f"pyelastica=={want}"], check=True)
    got = subprocess.run([str(py), "-c", "import importlib.metadata as m; print(m.version('pyelastica'))"],
                         capture_output=True, text=True, check=True).stdout.strip()
    if got != want:
        print(f"warning: the venv has pyelastica {got}, not {want}", file=sys.stderr)
    return py, got


def _measure(t, x, y):
    s = 2.0 * np.pi * np.arange(x.shape[1]) / x.shape[1]
    alpha = measure.alpha_num(x, y, s, MODE)
    fit = measure.growth_rate_fit(t, alpha, full=True)  # whole run, as analysis.tabulate_growth
    sigma = fit["sigma"]
    theory = float(linear.growth_rate(MODE, PRESSURE))
    return dict(sigma_measured=sigma, sigma_theory=theory, rel_error=abs(sigma - theory) / theory,
                fit_rms_rel=fit["rms_rel"],
                max_length_error=float(np.max(measure.length_error(x, y))))


def run_ringbuckle(N, dt, tmp, rtol=None):
    """``dt`` is the step, or with ``rtol`` the first step of the error-controlled run (which
    saves by stepping onto the multiples of SAMPLE_DT, as the pipeline's seeded runs)."""
    out = Path(tmp) / f"rb_N{N}_dt{dt:g}_rtol{rtol}.npz"
    every = max(1, int(round(SAMPLE_DT / dt)))
    save = ["--rtol", repr(rtol), "--save-dt", repr(SAMPLE_DT)] if rtol else ["--save-every", str(every)]
    cmd = [sys.executable, "-m", "ringbuckle", "simulate", "--init", "mode", "--mode", str(MODE),
           "--alpha0", repr(ALPHA0), "--pressure", repr(PRESSURE), "--nodes", str(N), "--dt", repr(dt),
           "--t-end", repr(T_END), *save, "--quiet", "--out", str(out)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=_env(), capture_output=True, text=True)
    total = time.perf_counter() - t0
    r = load_run(out)
    loop = float(r.meta["wall_time"])  # the stepping loop (run.simulate's own timer)
    cpu, warm = _loop_cpu(N, dt, rtol)
    return dict(code="ringbuckle", version=__version__, N=N, dt=dt, rtol=rtol or "", steps=int(r.meta["steps_done"]),
                cpu_per_t=cpu / T_END, warm_wall_per_t=warm / T_END,
                newton_it_per_step=r.meta["newton"]["mean_iterations"],
                wall_per_t=loop / T_END, setup_wall_s=total - loop, **_measure(r.t, r.x, r.y))


def _loop_cpu(N, dt, rtol):
    """CPU seconds of the same ringbuckle run's stepping loop, in this process (warm kernels).

    On a machine shared with other jobs the wall time of a loop includes the time it waited
    for a core; its CPU time does not (PyElastica's worker reports both the same way)."""
    from ringbuckle.integrate.run import RunParams, simulate

    every = max(1, int(round(SAMPLE_DT / dt)))
    kw = dict(rtol=rtol, save_dt=SAMPLE_DT) if rtol else dict(save_every=every)
    p = RunParams(pressure=PRESSURE, nodes=N, dt=dt, t_end=T_END, init="mode", mode=MODE, alpha0=ALPHA0, **kw)
    c0, w0 = time.process_time(), time.perf_counter()
    simulate(p, progress=False)
    return time.process_time() - c0, time.perf_counter() - w0


def run_pyelastica(py, version, N, dt, tmp):
    ring = DiscreteRing(N, PRESSURE)
    z = initial_state(ring, "mode", mode=MODE, alpha0=ALPHA0)  # the same seeded shape as ringbuckle's
    inp, out = Path(tmp) / f"pe_in_{N}.npz", Path(tmp) / f"pe_out_{N}.npz"
    np.savez(inp, x0=z[0], y0=z[1], P=PRESSURE, dt=dt, t_end=T_END, sample_dt=SAMPLE_DT)
    t0 = time.perf_counter()
    subprocess.run([str(py), str(WORKER), str(inp), str(out)], check=True, env=_env())
    total = time.perf_counter() - t0
    d = np.load(out)
    if not bool(d["finite"]):
        raise RuntimeError(f"PyElastica blew up at N={N}, dt={dt}")
    loop = float(d["loop_wall"])
    return dict(code="pyelastica", version=version, N=N, dt=dt, rtol="", steps=int(d["steps"]),
                cpu_per_t=float(d["loop_cpu"]) / T_END, warm_wall_per_t=loop / T_END,
                wall_per_t=loop / T_END, setup_wall_s=total - loop, **_measure(d["t"], d["x"], d["y"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="ringbuckle N=256 at dt=1e-2 and 1e-3, PyElastica N=128 only (~1 min)")
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks" / "peer.csv"))
    ap.add_argument("--repeat", type=int, default=None,
                    help="rounds of timed runs, the fastest of each case kept (default 3, 1 with --quick)")
    ap.add_argument("--venv", default=str(VENV), help=f"PyElastica's virtual environment (default {VENV})")
    args = ap.parse_args()
    py, pe_version = ensure_venv(Path(args.venv))
    rb_cases = [(256, 1e-3), (256, 1e-2)] + ([] if args.quick else [(512, 5e-3)])
    pe_cases = [(128, PE_DT)] + ([] if args.quick else [(256, PE_DT)])
    repeat = max(1, args.repeat or (1 if args.quick else 3))
    cases = ([(run_ringbuckle, (N, dt)) for N, dt in rb_cases]
             + [(run_ringbuckle, (N, 1e-3, None, rtol)) for N, rtol in RB_RTOL_CASES]
             + [(run_pyelastica, (py, pe_version, N, dt)) for N, dt in pe_cases])
    best = [None] * len(cases)
    with tempfile.TemporaryDirectory() as tmp:
        # warm numba's on-disk cache of ringbuckle's kernels so no compilation lands in a timed loop
        subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--init", "mode", "--nodes", "16",
                        "--pressure", "8.7", "--t-end", "0.01", "--quiet", "--out", str(Path(tmp) / "w.npz")],
                       check=True, env=_env(), capture_output=True)
        _loop_cpu(16, 1e-3, None)           # and this process's, for the CPU-time runs
        _loop_cpu(16, 1e-3, 1e-4)
        # rounds over all cases, the fastest of each kept: a load burst from other users of the
        # machine then spoils one round of every code rather than all runs of one code.  One run at
        # a time: never both codes concurrently.  Same inputs -> same numbers in every round.
        for k in range(repeat):
            for i, (run, a) in enumerate(cases):
                a = list(a)
                if run is run_ringbuckle and len(a) > 2:
                    r = run(a[0], a[1], tmp, a[3])
                else:
                    r = run(*a, tmp)
                print(f"round {k + 1}/{repeat}: {r['code']} N={r['N']} dt={r['dt']:g}: "
                      f"{r['wall_per_t']:.3g} s per unit time", flush=True)
                if best[i] is None or r["wall_per_t"] < best[i]["wall_per_t"]:
                    prev, best[i] = best[i], r
                else:
                    prev = r
                if prev is not None and prev is not best[i]:     # the fastest of the rounds, each
                    for key in ("cpu_per_t", "warm_wall_per_t"):
                        best[i][key] = min(best[i][key], prev[key])
    rows = best
    ref = next(r for r in rows if r["code"] == "ringbuckle" and r["N"] == 256 and r["dt"] == 1e-3
               and not r["rtol"])
    pe = next(r for r in rows if r["code"] == "pyelastica" and (r["N"], r["dt"]) == PE_REF)
    for r in rows:
        # PyElastica's N = 128 wall per unit time over this run's: the speed ratio at equal
        # sigma accuracy for the runs whose sigma is as close to eq:Sigma (rel_error column)
        r["pyelastica_over_this"] = pe["wall_per_t"] / r["wall_per_t"]
        r["pyelastica_over_this_cpu"] = pe["cpu_per_t"] / r["cpu_per_t"]
        r["pyelastica_over_this_warm"] = pe["warm_wall_per_t"] / r["warm_wall_per_t"]
        r["wall_ratio"] = r["wall_per_t"] / ref["wall_per_t"]  # relative to ringbuckle N=256, dt=1e-3
        r["wall_ms_per_step"] = 1e3 * r["wall_per_t"] * T_END / r["steps"]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out, "w") as fh:
        fh.write(f"# ringbuckle {__version__} {git_commit(ROOT)} vs pyelastica {pe_version}; "
                 f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                 f"{time.strftime('%Y-%m-%d')}; mode {MODE}, alpha0 {ALPHA0:g}, P {PRESSURE}, T {T_END:g}; "
                 f"wall_ratio relative to ringbuckle N=256 dt=1e-3; pyelastica_over_this: PyElastica N={PE_REF[0]} "
                 f"dt={PE_REF[1]:g} over this row; load average {os.getloadavg()[0]:.2f}\n")
        w = csv.DictWriter(fh, fieldnames=KEYS, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    print(f"\n{'code':<11}{'N':>5}{'dt':>8}{'rtol':>7}{'sigma':>10}{'rel.err':>10}{'len.err':>10}"
          f"{'fit rms':>9}{'wall/t [s]':>12}{'ms/step':>9}{'ratio':>8}{'PE/this':>9}{'cpu/t [s]':>11}{'PE/this cpu':>12}"
          f"{'warm/t [s]':>11}{'PE/this warm':>13}")
    for r in rows:
        rt = f"{r['rtol']:.0e}" if r["rtol"] else "-"
        print(f"{r['code']:<11}{r['N']:>5}{r['dt']:>8.0e}{rt:>7}{r['sigma_measured']:>10.5f}{r['rel_error']:>10.2e}"
              f"{r['max_length_error']:>10.1e}{r['fit_rms_rel']:>9.1e}{r['wall_per_t']:>12.3g}"
              f"{r['wall_ms_per_step']:>9.3g}{r['wall_ratio']:>8.1f}{r['pyelastica_over_this']:>9.1f}"
              f"{r['cpu_per_t']:>11.3g}{r['pyelastica_over_this_cpu']:>12.1f}"
              f"{r['warm_wall_per_t']:>11.3g}{r['pyelastica_over_this_warm']:>13.1f}")
    print(f"sigma (eq:Sigma) = {ref['sigma_theory']:.6g}; wrote {out}")


if __name__ == "__main__":
    main()
