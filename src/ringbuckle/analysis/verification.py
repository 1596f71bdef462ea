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

The runs (:func:`run_specs`, 29 of them, about 10 s of solver time) are planned by the
pipeline (plan group ``verification``) and simulated by its simulate jobs beside the
others; the rule reads their run files. Each is the run the checks made in memory before
(:class:`~ringbuckle.integrate.params.RunParams` defaults for every parameter not
named), so the table is bit for bit the one computed in memory
(:func:`verification_rows` without ``runs`` still does that).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import __version__
from ..stamp import git_commit
from ..theory import linear
from . import measure


#: the checks' grids and runs (fixed here, not config: the table is the same in every build)
GROWTH = ((3.5, 2, (32, 64, 128, 256)), (8.7, 3, (64, 128, 256)))
FREQUENCY = (0.0, 2.0)
ORDER_DTS = (0.02, 0.01, 0.005, 0.0025)
LENGTH = ((8.0, 1.5), (32.0, 0.6), (128.0, 0.3))
LOBE_SEEDS = range(10)


def _spec(*, pressure, t_end, nodes=256, dt=1e-3, init="noise", mode=None, alpha0=None, eps=None, seed=None,
          save_every=1, start="consistent"):
    """The plan's spec of a run made with these parameters and the
    :class:`~ringbuckle.integrate.params.RunParams` defaults for every other one."""
    noise = init == "noise"
    return {"init": init, "pressure": float(pressure), "nodes": int(nodes), "dt": float(dt),
            "t_end": float(t_end), "eps": float(eps) if noise else None, "seed": int(seed) if noise else None,
            "mode": None if noise else int(mode), "alpha0": None if noise else float(alpha0),
            "save_every": int(save_every), "start": start, "ramp_time": 0.0, "scheme": "bdf2"}


def _growth_spec(P, n, N):
    return _spec(pressure=P, nodes=N, t_end=2.0, init="mode", mode=n, alpha0=1e-4)


def _frequency_spec(P, N=256, n=2, t_end=6.0):
    return _spec(pressure=P, nodes=N, t_end=t_end, init="mode", mode=n, alpha0=1e-3)


def _order_spec(dt):
    return _spec(pressure=8.7, nodes=32, dt=dt, t_end=1.0, init="mode", mode=3, alpha0=1e-2)


def _length_spec(P, t_end):
    return _spec(pressure=P, t_end=t_end, eps=5e-3, seed=0)


def _start_spec(start):
    return _spec(pressure=8.0, t_end=0.005, init="mode", mode=3, alpha0=1e-3, start=start)


def _lobes_spec(seed):
    return _spec(pressure=32.0, t_end=0.6, eps=5e-3, seed=seed, save_every=5)


def _contact_spec():
    return _spec(pressure=128.0, t_end=1.0, eps=5e-3, seed=0, save_every=10)


def run_specs() -> list:
    """Every run of the checks, as plan specs (plan group ``verification``), in the order they are read."""
    return ([_growth_spec(P, n, N) for P, n, Ns in GROWTH for N in Ns]
            + [_frequency_spec(P) for P in FREQUENCY] + [_order_spec(dt) for dt in ORDER_DTS]
            + [_length_spec(P, t) for P, t in LENGTH] + [_start_spec(s) for s in ("consistent", "paper")]
            + [_lobes_spec(s) for s in LOBE_SEEDS] + [_contact_spec()])


def _simulated(spec):
    """The run of ``spec`` computed in memory (RunParams defaults for the rest, as the spec says)."""
    from ..integrate.run import RunParams, simulate  # the solver only where a check runs it

    kw = {k: v for k, v in spec.items() if v is not None and k not in ("ramp_time", "scheme")}
    return simulate(RunParams(**kw), progress=False)


class _Source:
    """The run of a spec: from the pipeline's run files (``runs``) or computed in memory."""

    def __init__(self, runs=None):
        self.runs = None if runs is None else list(runs)

    def __call__(self, spec):
        if self.runs is None:
            return _simulated(spec)
        for run in self.runs:
            if run.spec == spec:
                return run.result
        raise ValueError(f"verify_solver: no run file for the check's run {spec}")


def _growth(run, P, n, N):
    r = run(_growth_spec(P, n, N))
    return measure.growth_rate_fit(r.t, measure.alpha_num(r.x, r.y, r.s, n), window=(0.0, 2.0))


def _frequency(run, P, n=2):
    """Angular frequency of mode n: :func:`~ringbuckle.analysis.measure.frequency` of its sin ns amplitude."""
    r = run(_frequency_spec(P, n=n))
    return measure.frequency(r.t, measure.signed_amplitude(r.x, r.y, r.s, n))


def verification_rows(log=None, runs=None) -> list:
    """Every check as a dict (check, reference, expected, measured, detail).

    ``runs``: the loaded runs of :func:`run_specs` (:class:`~ringbuckle.analysis.runs.Run`,
    matched by spec); computed in memory if None.
    """
    from .claims import majority

    run, rows = _Source(runs), []

    def add(check, reference, expected, measured, detail):
        rows.append({"check": check, "reference": reference, "expected": expected,
                     "measured": measured, "detail": detail})
        if log is not None:
            print(f"{check}: {measured} ({detail})", file=log, flush=True)

    for P, n, Ns in GROWTH:
        th = linear.growth_rate(n, P)
        errs = [abs(_growth(run, P, n, N) / th - 1) for N in Ns]
        ratios = [a / b for a, b in zip(errs[:-1], errs[1:])]
        add(f"growth rate, n = {n}, P = {P:g} (alpha0 = 1e-4, dt = 1e-3)", "eq:Sigma",
            f"sigma = {th:.5g}", f"rel. error {errs[-1]:.2e} at N = {Ns[-1]}",
            "rel. error at N = " + ", ".join(f"{N}: {e:.2e}" for N, e in zip(Ns, errs))
            + "; ratio per doubling " + ", ".join(f"{q:.2f}" for q in ratios) + " (N^-2: 4)")
    for P, ref in ((0.0, "Hoppe (1871), §III.A: n(n^2-1)/sqrt(n^2+1)"), (2.0, "sqrt(-sigma^2), eq:Sigma")):
        w = _frequency(run, P)
        th = float(linear.frequency(2, P))
        add(f"frequency, n = 2, P = {P:g}, N = 256", ref, f"{th:.5g}", f"{w:.5g}",
            f"rel. error {abs(w / th - 1):.1e}")

    dts = list(ORDER_DTS)
    a = []
    for dt in dts:
        r = run(_order_spec(dt))
        a.append(measure.alpha_num(r.x[-1], r.y[-1], r.s, 3))
    errs = np.abs(np.array(a[:-1]) - a[-1])
    slope = np.polyfit(np.log(dts[:-1]), np.log(errs), 1)[0]
    add("time order of BDF2 (N = 32, P = 8.7, n = 3)", "App. A: BDF2, 'accurate at O(dt^2)'; "
        "self-convergence in dt", "2", f"{slope:.2f}", "dt = " + ", ".join(f"{d:g}" for d in dts))

    worst = 0.0
    for P, t_end in LENGTH:
        r = run(_length_spec(P, t_end))
        worst = max(worst, float(np.max(measure.length_error(r.x, r.y))))
    add("inextensibility, noise at P = 8, 32, 128 (N = 256, dt = 1e-3)", "App. A: < 1e-12",
        "< 1e-12", f"{worst:.2g}", "max over every step of |l - 2pi|/2pi (eq:elltj)")

    spikes = {}
    for start in ("consistent", "paper"):
        r = run(_start_spec(start))
        F = np.hypot(r.Fx, r.Fy)[1:] / 8.0
        spikes[start] = (F.min(), F.max())
    add("force on the first 5 steps of a near circle (mode 3, alpha0 = 1e-3, P = 8)",
        "|F| = P (eq:Kirchhoff-Force on the circle)",
        "|F|/P = 1", f"{spikes['consistent'][0]:.4f} to {spikes['consistent'][1]:.4f}",
        f"consistent start; the paper's literal start: {spikes['paper'][0]:.2f} to {spikes['paper'][1]:.2f}")

    counts = []
    for seed in LOBE_SEEDS:
        r = run(_lobes_spec(seed))
        counts.append(measure.visible_time(r.t, r.x, r.y)[1])
    top, c = majority(counts)
    add("lobes from noise at P = 32 (N = 256, seeds 0-9)", "n* = 4 (eq:Sigma); Fig. 3's P = 32 panel", "4",
        f"{top} in {c} of 10 seeds" if top is not None else "no majority",
        "lobe counts " + ", ".join(map(str, counts)) + "; sigma(3), sigma(4), sigma(5) = "
        + ", ".join(f"{linear.growth_rate(k, 32.0):.1f}" for k in (3, 4, 5)))

    r = run(_contact_spec())
    add("self-contact at P = 128 (N = 256, seed 0)",
        "Fig. 3 and Fig. 10a: the P = 128 simulation ends near t = 0.2 (read off the figures)", "t ~ 0.2",
        f"t = {r.meta['contact_time']:.3f}", f"status {r.status}; contact distance 0.01")
    return rows


def stamped_csv(df: pd.DataFrame, made_by: str) -> str:
    """CSV text with a first ``#`` line naming the version and commit that made it."""
    return (f"# ringbuckle {__version__} {git_commit()}: {made_by}\n"
            + df.to_csv(index=False, lineterminator="\n"))


def verify_solver(runs, config):
    """Table builder of the ``verify_solver`` rule: ``verification.csv`` (stamped text) from the
    run files of plan group ``verification``."""
    import sys

    df = pd.DataFrame(verification_rows(log=sys.stderr, runs=runs))
    return {"verification": stamped_csv(df, "rule verify_solver")}


TABLE_BUILDERS = {"verify_solver": verify_solver}
