"""Measure the solver against its independent references and write results/verification.csv.

The same checks as ``tests/test_solver.py`` (which assert them), measured and
tabulated so that the README's verification table is generated, not typed:
growth rates against `eq:Sigma` and their N^-2 convergence, Hoppe's
frequencies, the time order of BDF2, inextensibility, the consistent start's
force, mode selection from noise at P = 32, and the self-contact time at P = 128.

Usage: ``python benchmarks/verification.py [--out results/verification.csv]`` (about a minute).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from ringbuckle import __version__
from ringbuckle.analysis import diagnostics as dg
from ringbuckle.theory import linear
from ringbuckle.analysis.claims import majority
from ringbuckle.io import atomic_write, git_commit
from ringbuckle.integrate.run import RunParams, simulate


def run(**kw):
    return simulate(RunParams(**kw), progress=False)


def growth(P, n, N):
    r = run(pressure=P, nodes=N, dt=1e-3, t_end=2.0, init="mode", mode=n, alpha0=1e-4)
    return dg.growth_rate_fit(r.t, dg.alpha_num(r.x, r.y, r.s, n), window=(0.0, 2.0))


def frequency(P, N, n=2, t_end=6.0):
    r = run(pressure=P, nodes=N, dt=1e-3, t_end=t_end, init="mode", mode=n, alpha0=1e-3)
    u, _ = dg.displacements(r.x, r.y, r.s)
    c = np.mean(u * np.sin(n * r.s), axis=1)
    c = c - 0.5 * (c.max() + c.min())
    i = np.nonzero(np.sign(c[:-1]) != np.sign(c[1:]))[0]
    tz = r.t[i] - c[i] * (r.t[i + 1] - r.t[i]) / (c[i + 1] - c[i])
    return np.pi / np.mean(np.diff(tz))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/verification.csv")
    args = ap.parse_args()
    rows = []

    def add(check, reference, expected, measured, detail):
        rows.append({"check": check, "reference": reference, "expected": expected,
                     "measured": measured, "detail": detail})
        print(f"{check}: {measured} ({detail})", flush=True)

    for P, n, Ns in ((3.5, 2, (32, 64, 128, 256)), (8.7, 3, (64, 128, 256))):
        th = linear.growth_rate(n, P)
        errs = [abs(growth(P, n, N) / th - 1) for N in Ns]
        ratios = [a / b for a, b in zip(errs[:-1], errs[1:])]
        add(f"growth rate, n = {n}, P = {P:g} (alpha0 = 1e-4, dt = 1e-3)", "eq:Sigma",
            f"sigma = {th:.5g}", f"rel. error {errs[-1]:.2e} at N = {Ns[-1]}",
            "rel. error at N = " + ", ".join(f"{N}: {e:.2e}" for N, e in zip(Ns, errs))
            + "; ratio per doubling " + ", ".join(f"{q:.2f}" for q in ratios) + " (N^-2: 4)")
    w = frequency(0.0, 256)
    th = float(linear.frequency(2, 0.0))
    add("frequency, n = 2, P = 0, N = 256", "Hoppe: n(n^2-1)/sqrt(n^2+1)", f"{th:.5g}", f"{w:.5g}",
        f"rel. error {abs(w / th - 1):.1e}")
    w = frequency(2.0, 256)
    th = float(linear.frequency(2, 2.0))
    add("frequency, n = 2, P = 2, N = 256", "sqrt(-sigma^2), eq:Sigma", f"{th:.5g}", f"{w:.5g}",
        f"rel. error {abs(w / th - 1):.1e}")

    dts = [0.02, 0.01, 0.005, 0.0025]
    a = []
    for dt in dts:
        r = run(pressure=8.7, nodes=32, dt=dt, t_end=1.0, init="mode", mode=3, alpha0=1e-2)
        a.append(dg.alpha_num(r.x[-1], r.y[-1], r.s, 3))
    errs = np.abs(np.array(a[:-1]) - a[-1])
    slope = np.polyfit(np.log(dts[:-1]), np.log(errs), 1)[0]
    add("time order of BDF2 (N = 32, P = 8.7, n = 3)", "self-convergence in dt", "2", f"{slope:.2f}",
        "dt = " + ", ".join(f"{d:g}" for d in dts))

    worst = 0.0
    for P, t_end in ((8.0, 1.5), (32.0, 0.6), (128.0, 0.3)):
        r = run(pressure=P, nodes=256, dt=1e-3, t_end=t_end, eps=5e-3, seed=0)
        worst = max(worst, float(np.max(dg.length_error(r.x, r.y))))
    add("inextensibility, noise at P = 8, 32, 128 (N = 256, dt = 1e-3)", "App. A: < 1e-12",
        "< 1e-12", f"{worst:.2g}", "max over every step of |l - 2pi|/2pi (eq:elltj)")

    kw = dict(pressure=8.0, nodes=256, dt=1e-3, t_end=0.005, init="mode", mode=3, alpha0=1e-3)
    spikes = {}
    for start in ("consistent", "paper"):
        r = run(**kw, start=start)
        F = np.hypot(r.Fx, r.Fy)[1:] / 8.0
        spikes[start] = (F.min(), F.max())
    add("force on the first 5 steps of a near circle (mode 3, alpha0 = 1e-3, P = 8)", "|F| = P",
        "|F|/P = 1", f"{spikes['consistent'][0]:.4f} to {spikes['consistent'][1]:.4f}",
        f"consistent start; the paper's literal start: {spikes['paper'][0]:.2f} to {spikes['paper'][1]:.2f}")

    counts = []
    for seed in range(10):
        r = run(pressure=32.0, nodes=256, dt=1e-3, t_end=0.6, eps=5e-3, seed=seed, save_every=5)
        counts.append(dg.visible_time(r.t, r.x, r.y)[1])
    top, c = majority(counts)
    add("lobes from noise at P = 32 (N = 256, seeds 0-9)", "n* = 4 (eq:Sigma)", "4",
        f"{top} in {c} of 10 seeds" if top is not None else "no majority",
        "lobe counts " + ", ".join(map(str, counts)) + "; sigma(3), sigma(4), sigma(5) = "
        + ", ".join(f"{linear.growth_rate(k, 32.0):.1f}" for k in (3, 4, 5)))

    r = run(pressure=128.0, nodes=256, dt=1e-3, t_end=1.0, eps=5e-3, seed=0, save_every=10)
    add("self-contact at P = 128 (N = 256, seed 0)", "issue 2: near t = 0.2", "t ~ 0.2",
        f"t = {r.meta['contact_time']:.3f}", f"status {r.status}; contact distance 0.01")

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(out, "w") as fh:
        fh.write(f"# ringbuckle {__version__} {git_commit()}: python benchmarks/verification.py\n")
        pd.DataFrame(rows).to_csv(fh, index=False, lineterminator="\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
