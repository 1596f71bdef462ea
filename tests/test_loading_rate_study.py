"""The loading-rate sweep's plan, frames, crossover reading and claims."""

import math

import numpy as np
import pandas as pd
import pytest
import yaml

from ringbuckle.analysis import loading_rate as lr
from ringbuckle.analysis import measure
from ringbuckle.analysis.claims import loading_rate as loading_rate_claims
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.theory import linear

CFG = {"tau_sigma_min": 0.01, "tau_sigma_max": 100, "tau_sigma_count": 13, "dt": 1e-3, "margin_sigma": 8,
       "frame_sigma": 0.1, "nodes": 128, "seeds": [0, 1], "pressures": [32, 128]}


def test_grid_is_the_theory_grid():
    from ringbuckle.analysis.ramp import TAU_SIGMA_GRID

    assert np.allclose(lr.tau_sigma_grid(CFG), TAU_SIGMA_GRID, rtol=1e-14)


@pytest.mark.parametrize("P", [32.0, 128.0, 256.0])
def test_run_length_is_tau_plus_the_margin(P):
    sig = linear.sigma_max(P)
    for x in (0.01, 2.15, 100.0):
        tau, t_end, every = lr.run_length(P, x, CFG)
        # 6 significant digits (the run id's precision): relative rounding <= 5e-6
        assert tau * sig == pytest.approx(x, rel=5e-6)
        assert (t_end - tau) * sig == pytest.approx(8.0, rel=5e-6 * (1 + x / 8))
        assert every == max(1, round(0.1 / (sig * 1e-3)))


def test_frame_times_are_the_frames_a_run_records():
    # reference: the simulator's own record (t = 0, every save_every-th step, the last step)
    p = RunParams(pressure=32.0, nodes=16, dt=1e-3, t_end=0.0237, save_every=5, ramp_time=0.01)
    r = simulate(p, progress=False)
    assert r.status == "completed"
    assert np.allclose(measure.frame_times(0.0237, 1e-3, 5), r.t, rtol=0, atol=1e-12)


@pytest.mark.parametrize("medians,first,last", [
    ([4, 4, 3, 5, 4, 3, 2], 2, 5),           # falls, rises above m0 again, falls for good
    ([4, 4, 4, 3, 3], 3, 3),                 # monotone
    ([4, 4, 4, 4], math.nan, math.nan),      # never falls
    ([4, 3, 3, 4], 1, math.nan),             # falls but not for good
])
def test_grid_crossover_definitions(medians, first, last):
    x = 10.0 ** np.arange(len(medians))
    got_first, got_last = lr.grid_crossover(x, medians, "first"), lr.grid_crossover(x, medians, "last")
    assert (math.isnan(got_first) and math.isnan(first)) or got_first == 10.0 ** first
    assert (math.isnan(got_last) and math.isnan(last)) or got_last == 10.0 ** last


def _table(obs, pred, P=32.0):
    """A synthetic loading_rate table: obs[i][s] and pred[i][s] at grid point i, seed s."""
    x = lr.tau_sigma_grid({**CFG, "tau_sigma_count": len(obs)})
    rows = [{"P_f": P, "tau_sigma": x[i], "seed": s, "n_observed": o, "n_predicted": p, "n_star": 4,
             "status": "contact"}
            for i, (os_, ps) in enumerate(zip(obs, pred)) for s, (o, p) in enumerate(zip(os_, ps))]
    return pd.DataFrame(rows)


def test_claims_read_the_table():
    # grid 0.01, 0.1, 1, 10, 100; medians 4 4 5 3 2 (rise at 1, the point nearest 2, then fall)
    obs = [[4, 4, 5], [4, 4, 4], [5, 5, 4], [3, 3, 4], [2, 2, 3]]
    pred = [[4, 4, 4], [4, 4, 3], [5, 5, 5], [4, 3, 3], [2, 3, 2]]
    cfg = {"loading_rate": {**CFG, "tau_sigma_count": 5}}
    rows = {r["claim"]: r for r in loading_rate_claims._claims_loading_rate({"loading_rate": _table(obs, pred)}, cfg)}
    assert len(rows) == 5                                   # sudden, lower, first, last, rise
    sudden = next(r for c, r in rows.items() if "sudden-load mode" in c and "fastest" in c)
    assert sudden["holds"] and "median 4" in sudden["measured"]
    slower = next(r for c, r in rows.items() if "lowers" in c)
    assert slower["holds"] and "lower in 3 of 3 seeds" in slower["measured"]
    first = next(r for c, r in rows.items() if "(first)" in c)
    last = next(r for c, r in rows.items() if "(last)" in c)
    x = lr.tau_sigma_grid(cfg["loading_rate"])
    assert first["measured"] == f"{x[3]:.3g}" and last["measured"] == f"{x[3]:.3g}"
    assert first["holds"] and last["holds"]
    rise = next(r for c, r in rows.items() if "rises" in c)
    assert rise["measured"] == "+1" and rise["holds"]


def test_shipped_configs_have_the_full_sweep():
    paper = yaml.safe_load(open("workflow/config/paper.yaml"))["loading_rate"]
    assert paper["pressures"] == [32, 128, 256] and paper["tau_sigma_count"] >= 12
    assert paper["tau_sigma_min"] == 0.01 and paper["tau_sigma_max"] == 100 and len(paper["seeds"]) >= 8
    smoke = yaml.safe_load(open("workflow/config/smoke.yaml"))["loading_rate"]
    assert len(smoke["pressures"]) == 2 and smoke["tau_sigma_count"] == 4 and len(smoke["seeds"]) == 2
    assert smoke["nodes"] == 64
