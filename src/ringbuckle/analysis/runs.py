"""Run files as the analysis sees them: a loaded run with its plan id and spec.

:func:`load_runs` pairs the run files of a rule with the plan's specs
(:mod:`ringbuckle.pipeline.plan`), checking that each file is the run it claims
to be; the helpers below are shared by the table builders.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import io
from ..theory import linear, wna


class Run:
    """A loaded run with its plan id and spec."""

    def __init__(self, rid, spec, path):
        self.rid, self.spec, self.path = rid, spec, path
        self.result = io.load_run(path)

    @property
    def status(self):
        return self.result.status

    @property
    def t(self):
        return self.result.t

    def frame(self, t, tol=None):
        """Index of the saved frame nearest to ``t``, or None if ``t`` is past the end."""
        times = self.result.t
        tol = tol if tol is not None else 0.51 * self.spec["dt"] * self.spec["save_every"] + 1e-12
        if t > times[-1] + tol:
            return None
        return int(np.argmin(np.abs(times - t)))

    def base(self):
        """Columns every row about this run carries."""
        r = self.result
        return {"run": self.rid, "status": r.status,
                "contact_time": num(r.meta.get("contact_time")), "t_last": float(r.t[-1])}


def num(x):
    return float("nan") if x is None else float(x)


def load_runs(specs, paths):
    if len(specs) != len(paths):
        raise ValueError(f"{len(specs)} specs but {len(paths)} run files")
    runs = []
    for (rid, spec), path in zip(specs, paths):
        if Path(path).stem != rid:
            raise ValueError(f"run file {path} does not match plan id {rid}")
        runs.append(Run(rid, spec, path))
    return runs


def as_list(x):
    return [x] if isinstance(x, str) else list(x)


def alpha_wna(run, t):
    """Amplitude-equation prediction `eq:ampEq` for a seeded run at times t."""
    s = run.spec
    method = "closed" if linear.sigma2(s["mode"], s["pressure"]) > 0 else "numeric"
    return wna.amplitude(np.asarray(t, float), s["mode"], s["pressure"], s["alpha0"], method=method)


def seeded_cases(config):
    """(n, P, delta_P, role) for every seeded run of the config."""
    out = []
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            out.append((n, round(n * n - 1 + dp, 10)))
        out.append((n, round(case["shape_pressure"], 10)))
    return out


def find_seeded(runs, n, pressure):
    for run in runs:
        if run.spec["mode"] == n and math.isclose(run.spec["pressure"], pressure, rel_tol=1e-9):
            return run
    return None
