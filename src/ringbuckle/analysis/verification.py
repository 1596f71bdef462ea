"""verification.csv: the solver measured against its independent references.

The rule ``verify_solver`` (catalog :data:`ringbuckle.pipeline.layout.TABLE_RULES`)
writes it, so ``--forceall`` refreshes it with every other table: growth rates
against `eq:Sigma` and their N^-2 convergence, Hoppe's frequencies (§III.A),
the time order of BDF2 (App. A), inextensibility (App. A), the consistent
start's force, mode selection from noise at P = 32 and the self-contact time at
P = 128.  The same checks are asserted by ``tests/test_solver.py``.  The
resolutions are fixed here (not config): the table is the same in every build.

The file's first line names the package version and the git commit that made it
(``#`` lines are skipped by ``ringbuckle compare`` and by the claims rule).
About a minute of solver time.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import __version__
from ..stamp import git_commit
from ..theory import linear
from . import measure


def _run(**kw):
    from ..integrate.run import RunParams, simulate  # the solver only where a check runs it

    return simulate(RunParams(**kw), progress=False)


def _growth(P, n, N):
    r = _run(pressure=P, nodes=N, dt=1e-3, t_end=2.0, init="mode", mode=n, alpha0=1e-4)
    return measure.growth_rate_fit(r.t, measure.alpha_num(r.x, r.y, r.s, n), window=(0.0, 2.0))


def _frequency(P, N, n=2, t_end=6.0):
    """Angular frequency of mode n: :func:`~ringbuckle.analysis.measure.frequency` of its sin ns amplitude."""
    r = _run(pressure=P, nodes=N, dt=1e-3, t_end=t_end, init="mode", mode=n, alpha0=1e-3)
    return measure.frequency(r.t, measure.signed_amplitude(r.x, r.y, r.s, n))


def verification_rows(log=None) -> list:
    """Every check as a dict (check, reference, expected, measured, detail)."""
    from .claims import majority

    rows = []

    def add(check, reference, expected, measured, detail):
        rows.append({"check": check, "reference": reference, "expected": expected,
                     "measured": measured, "detail": detail})
        if log is not None:
            print(f"{check}: {measured} ({detail})", file=log, flush=True)

    for P, n, Ns in ((3.5, 2, (32, 64, 128, 256)), (8.7, 3, (64, 128, 256))):
        th = linear.growth_rate(n, P)
        errs = [abs(_growth(P, n, N) / th - 1) for N in Ns]
        ratios = [a / b for a, b in zip(errs[:-1], errs[1:])]
        add(f"growth rate, n = {n}, P = {P:g} (alpha0 = 1e-4, dt = 1e-3)", "eq:Sigma",
            f"sigma = {th:.5g}", f"rel. error {errs[-1]:.2e} at N = {Ns[-1]}",
            "rel. error at N = " + ", ".join(f"{N}: {e:.2e}" for N, e in zip(Ns, errs))
            + "; ratio per doubling " + ", ".join(f"{q:.2f}" for q in ratios) + " (N^-2: 4)")
    for P, ref in ((0.0, "Hoppe (1871), §III.A: n(n^2-1)/sqrt(n^2+1)"), (2.0, "sqrt(-sigma^2), eq:Sigma")):
        w = _frequency(P, 256)
        th = float(linear.frequency(2, P))
        add(f"frequency, n = 2, P = {P:g}, N = 256", ref, f"{th:.5g}", f"{w:.5g}",
            f"rel. error {abs(w / th - 1):.1e}")

    dts = [0.02, 0.01, 0.005, 0.0025]
    a = []
    for dt in dts:
        r = _run(pressure=8.7, nodes=32, dt=dt, t_end=1.0, init="mode", mode=3, alpha0=1e-2)
        a.append(measure.alpha_num(r.x[-1], r.y[-1], r.s, 3))
    errs = np.abs(np.array(a[:-1]) - a[-1])
    slope = np.polyfit(np.log(dts[:-1]), np.log(errs), 1)[0]
    add("time order of BDF2 (N = 32, P = 8.7, n = 3)", "App. A: BDF2, 'accurate at O(dt^2)'; "
        "self-convergence in dt", "2", f"{slope:.2f}", "dt = " + ", ".join(f"{d:g}" for d in dts))

    worst = 0.0
    for P, t_end in ((8.0, 1.5), (32.0, 0.6), (128.0, 0.3)):
        r = _run(pressure=P, nodes=256, dt=1e-3, t_end=t_end, eps=5e-3, seed=0)
        worst = max(worst, float(np.max(measure.length_error(r.x, r.y))))
    add("inextensibility, noise at P = 8, 32, 128 (N = 256, dt = 1e-3)", "App. A: < 1e-12",
        "< 1e-12", f"{worst:.2g}", "max over every step of |l - 2pi|/2pi (eq:elltj)")

    kw = dict(pressure=8.0, nodes=256, dt=1e-3, t_end=0.005, init="mode", mode=3, alpha0=1e-3)
    spikes = {}
    for start in ("consistent", "paper"):
        r = _run(**kw, start=start)
        F = np.hypot(r.Fx, r.Fy)[1:] / 8.0
        spikes[start] = (F.min(), F.max())
    add("force on the first 5 steps of a near circle (mode 3, alpha0 = 1e-3, P = 8)",
        "|F| = P (eq:Kirchhoff-Force on the circle)",
        "|F|/P = 1", f"{spikes['consistent'][0]:.4f} to {spikes['consistent'][1]:.4f}",
        f"consistent start; the paper's literal start: {spikes['paper'][0]:.2f} to {spikes['paper'][1]:.2f}")

    counts = []
    for seed in range(10):
        r = _run(pressure=32.0, nodes=256, dt=1e-3, t_end=0.6, eps=5e-3, seed=seed, save_every=5)
        counts.append(measure.visible_time(r.t, r.x, r.y)[1])
    top, c = majority(counts)
    add("lobes from noise at P = 32 (N = 256, seeds 0-9)", "n* = 4 (eq:Sigma); Fig. 3's P = 32 panel", "4",
        f"{top} in {c} of 10 seeds" if top is not None else "no majority",
        "lobe counts " + ", ".join(map(str, counts)) + "; sigma(3), sigma(4), sigma(5) = "
        + ", ".join(f"{linear.growth_rate(k, 32.0):.1f}" for k in (3, 4, 5)))

    r = _run(pressure=128.0, nodes=256, dt=1e-3, t_end=1.0, eps=5e-3, seed=0, save_every=10)
    add("self-contact at P = 128 (N = 256, seed 0)",
        "Fig. 3 and Fig. 10a: the P = 128 simulation ends near t = 0.2 (read off the figures)", "t ~ 0.2",
        f"t = {r.meta['contact_time']:.3f}", f"status {r.status}; contact distance 0.01")
    return rows


def stamped_csv(df: pd.DataFrame, made_by: str) -> str:
    """CSV text with a first ``#`` line naming the version and commit that made it."""
    return (f"# ringbuckle {__version__} {git_commit()}: {made_by}\n"
            + df.to_csv(index=False, lineterminator="\n"))


def verify_solver(runs, config):
    """Table builder of the ``verify_solver`` rule: ``verification.csv`` (stamped text)."""
    import sys

    df = pd.DataFrame(verification_rows(log=sys.stderr))
    return {"verification": stamped_csv(df, "rule verify_solver")}


TABLE_BUILDERS = {"verify_solver": verify_solver}
