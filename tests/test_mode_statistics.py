"""Tests of ringbuckle.analysis.mode_statistics and its claims."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.stats import binomtest

from ringbuckle.analysis import mode_statistics as ms, predict
from ringbuckle.analysis.claims import statistics as claims_statistics
from ringbuckle.analysis.runs import Run
from ringbuckle.theory import linear


@pytest.mark.parametrize("k,n", [(0, 10), (3, 10), (10, 10), (7, 16), (143, 160), (1, 1)])
def test_wilson_against_scipy(k, n):
    # scipy's binomtest(...).proportion_ci(method="wilson") is an independent implementation of
    # the same score interval (no continuity correction): equal to rounding
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert ms.wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


def test_z95_is_scipys_normal_quantile():
    # the literal stands for scipy.stats.norm.ppf(0.975) (not imported by the module, for speed):
    # equal to the last bit, so the intervals of the tables do not move
    from scipy.stats import norm

    assert ms.Z95 == float(norm.ppf(0.975))


def test_wilson_by_hand():
    # k = 0: the interval is [0, z^2/(n + z^2)]; z = 1.959964, n = 10 -> 3.841459/13.841459
    assert ms.wilson(0, 10) == pytest.approx((0.0, 3.841459 / 13.841459), abs=1e-6)
    assert all(math.isnan(v) for v in ms.wilson(0, 0))
    with pytest.raises(ValueError):
        ms.wilson(5, 4)


def test_t_interval_coverage():
    # 2000 synthetic samples of 20 draws of N(0.3, 1): the 95 % interval must cover 0.3 in
    # 95 % of them, within 3 binomial standard deviations (3 sqrt(0.95 0.05 / 2000) = 0.015)
    rng = np.random.default_rng(1)
    cover = 0
    for _ in range(2000):
        _, lo, hi = ms.t_interval(rng.normal(0.3, 1.0, 20))
        cover += lo <= 0.3 <= hi
    assert abs(cover / 2000 - 0.95) <= 0.015


def test_bias_interval_on_synthetic_counts():
    # integer errors n_obs - n* with a known mean +0.25 (P(+1) = 0.35, P(-1) = 0.10): the interval
    # must contain 0.25 and exclude 0 (400 draws: half-width ~ 1.96 * 0.6 / 20 = 0.06)
    rng = np.random.default_rng(2)
    err = rng.choice([-1, 0, 1], size=400, p=[0.10, 0.55, 0.35])
    m, lo, hi = ms.t_interval(err)
    assert lo <= 0.25 <= hi and lo > 0
    # the bootstrap interval agrees with the t interval to 0.02 (both ~0.06 wide at n = 400)
    _, blo, bhi = ms.bootstrap_interval(err)
    assert blo == pytest.approx(lo, abs=0.02) and bhi == pytest.approx(hi, abs=0.02)
    # unbiased synthetic errors: the interval contains 0
    err0 = rng.choice([-1, 0, 1], size=400, p=[0.25, 0.5, 0.25])
    _, lo0, hi0 = ms.t_interval(err0)
    assert lo0 <= 0 <= hi0 or abs(err0.mean()) < 0.1


def _linear_run(P, N, eps, seed, spec, tmp_path, grid=False):
    """A synthetic run file whose frames ARE the linear evolution of the seed's initial state.

    ``grid``: evolved at the box scheme's rates sigma_h(n, P; N) (model.dispersion), as a run on
    N nodes grows in its linear phase (tests/test_discrete.py), instead of eq:Sigma's.
    """
    t = ms.spec_frames(spec)
    c = predict.initial_modes(P, N, eps, seed, spec.get("noise_nodes"))
    if grid:
        from ringbuckle.model import dispersion as discrete

        ct = c[None, :] * discrete.growth_from_rest_grid(np.arange(c.size), t, P, N)
        ct[:, :2] = 0.0
        x, y = predict.shapes_from_deviation(predict._synthesis(ct, N))
    else:
        x, y = predict.shapes_from_deviation(predict.evolve(c, t, P))
    z = np.zeros_like(x)
    res = SimpleNamespace(t=t, s=2 * np.pi * np.arange(N) / N, x=x, y=y, theta=z, kappa=z, Fx=z, Fy=z, lam=z,
                          meta={"status": "completed", "contact_time": None}, status="completed")
    run = Run.__new__(Run)
    run.rid, run.spec, run.path, run.result = f"syn_P{P:g}_s{seed}_N{N}", spec, None, res
    return run


def _config(seeds, thresholds=(0.01, 0.02, 0.05), nodes=64):
    return {"mode_statistics": {"pressures": None, "seeds": seeds, "thresholds": list(thresholds),
                                "prediction_seeds": 40},
            "mode_selection": {"visible_threshold": 0.02}, "resolution": {"nodes": nodes},
            "noise": {"eps": 5e-3}}


def test_table_builder_on_linear_runs(tmp_path):
    # runs whose frames are the linear evolution: observed = predicted for every seed, threshold
    # and N (the two paths share no code beyond visible_time), so agreement must be exactly 1
    N, eps = 64, 5e-3
    runs = []
    for P in (12.0, 64.0):
        sig = linear.sigma_max(P)
        for seed in range(4):
            for nodes in (N, 32):
                if nodes == 32 and seed > 1:
                    continue
                spec = {"pressure": P, "seed": seed, "nodes": nodes, "eps": eps, "dt": 1e-3,
                        "t_end": 8 / sig, "save_every": 2}
                runs.append(_linear_run(P, nodes, eps, seed, spec, tmp_path))
    out = ms.tabulate_mode_statistics(runs, _config(4))
    df = out["mode_statistics"]
    assert set(df["variant"]) == {"main", "threshold=0.01", "threshold=0.05", "N=32"}
    assert len(df[df["variant"] == "main"]) == 8 and len(df[df["variant"] == "N=32"]) == 4
    seen = df[df["n_observed"] > 0]
    assert len(seen) == len(df)
    assert (seen["n_observed"] == seen["n_predicted"]).all()
    # the interpolated time is on the same frames: equal to rounding
    assert np.allclose(seen["t_visible"], seen["t_predicted"], rtol=1e-9)
    # a higher threshold is reached later
    main = df[df["variant"] == "main"].set_index(["P", "seed"])["t_visible"]
    late = df[df["variant"] == "threshold=0.05"].set_index(["P", "seed"])["t_visible"]
    assert (late > main).all()
    summ = out["mode_statistics_summary"]
    assert (summ["agreement"] == 1.0).all()
    row = summ[(summ["variant"] == "main") & (summ["P"] == 64.0)].iloc[0]
    k = int(round(row["frac_n_star"] * row["visible"]))
    assert (row["frac_n_star_lo"], row["frac_n_star_hi"]) == pytest.approx(ms.wilson(k, int(row["visible"])))
    dist = out["mode_statistics_distribution"]
    for P, g in dist.groupby("P"):
        assert g["predicted_fraction"].sum() == pytest.approx(1.0)      # 40 seeds, all visible by 8 growth times
        assert g["observed_count"].sum() == 4
    # claims on these tables: agreement row holds (all agree), rows are well formed
    rows = claims_statistics.claims_mode_statistics({"mode_statistics": df}, {})
    assert len(rows) == 6                  # fractions (2), agreement, mean error, its bias, the grid share
    agree = next(r for r in rows if "linear evolution" in r["claim"])
    # 8 of 8 agree: compatible with >= 0.75, but the Wilson lower end for 8/8 is 0.676 < 0.75,
    # so not established with 8 runs
    assert agree["measured"].startswith("8/8") and agree["holds"]
    assert "compatible" in agree["note"] and "not established" in agree["note"]


def test_spec_frames_match_the_solver_convention():
    # simulate() records t = 0, every save_every-th step and the last step (predict.snapshot_times
    # states the same convention for the pipeline's runs)
    spec = {"t_end": 0.0105, "dt": 1e-3, "save_every": 3}
    assert ms.spec_frames(spec) == pytest.approx([0, 0.003, 0.006, 0.009, 0.010])
    sig = linear.sigma_max(32.0)
    steps = round(12 / sig / 1e-3)
    spec = {"t_end": 12 / sig, "dt": 1e-3, "save_every": steps // 200}
    assert ms.spec_frames(spec) == pytest.approx(predict.snapshot_times(32.0))


def test_n_rows_compare_seed_by_seed_with_the_main_rows(tmp_path):
    # the N = 32 runs carry the N = 64 noise (noise_nodes = 64, as plan.ensemble_spec makes them);
    # their frames are the linear evolution of that initial state. Two checks, each against a
    # reference computed here: (1) the table's prediction for an N row starts from the same
    # resampled noise, so observed = predicted with the visible time equal to rounding (a prediction
    # from the N = 32 grid's own noise would give other times); (2) the summary's same_as_main is
    # the fraction of seeds whose N = 32 count equals the main count, with its Wilson interval
    N, eps, P = 64, 5e-3, 64.0
    sig = linear.sigma_max(P)
    runs = []
    for seed in range(6):
        for nodes in (N, 32):
            spec = {"pressure": P, "seed": seed, "nodes": nodes, "eps": eps, "dt": 1e-3, "t_end": 8 / sig,
                    "save_every": 2, **({"noise_nodes": N} if nodes != N else {})}
            runs.append(_linear_run(P, nodes, eps, seed, spec, tmp_path))
    out = ms.tabulate_mode_statistics(runs, _config(6, thresholds=(0.02,)))
    df = out["mode_statistics"]
    rows = df[df["variant"] == "N=32"].set_index("seed")
    assert (rows["noise_nodes"] == N).all() and (df[df["variant"] == "main"]["noise_nodes"] == N).all()
    assert (rows["n_observed"] == rows["n_predicted"]).all()
    assert np.allclose(rows["t_visible"], rows["t_predicted"], rtol=1e-9)
    main = df[df["variant"] == "main"].set_index("seed")["n_observed"]
    assert (rows["n_observed_main"] == main).all()
    k = int((rows["n_observed"] == main).sum())
    summ = out["mode_statistics_summary"].set_index("variant").loc["N=32"]
    assert (summ["same"], summ["compared_main"]) == (k, 6)
    assert summ["same_as_main"] == pytest.approx(k / 6)
    assert (summ["same_as_main_lo"], summ["same_as_main_hi"]) == pytest.approx(ms.wilson(k, 6))
    # the claim row counts the same pairs; it holds only for N rows that carry the main noise
    (row,) = claims_statistics.claims_nodes_check({"mode_statistics": df}, {})
    assert row["measured"].startswith(f"{k}/6") and row["tolerance"] == claims_statistics.TOL["nodes_check"]
    assert row["holds"] == (ms.wilson(k, 6)[1] >= claims_statistics.TOL["nodes_check"])
    assert row["why_tolerance"] == claims_statistics.WHY_NODES
    # N = 32 keeps modes <= 8 at the consistent start, N = 64 modes <= 16 (min(N/4, 32)): said in the note
    assert "modes 9-16" in row["note"]
    old = df.assign(noise_nodes=np.where(df["variant"] == "N=32", 32, N))    # own-grid noise
    (row_old,) = claims_statistics.claims_nodes_check({"mode_statistics": old}, {})
    assert not row_old["holds"] and "not a discretisation check" in row_old["note"]


def test_grid_prediction_explains_runs_that_grow_at_the_grid_rates(tmp_path):
    # runs evolved at sigma_h on N = 64 (where mode 14 is stable and 11-13 are 1-11 % slow at
    # P = 256): the sigma_h prediction reproduces every count (the same frames and definitions),
    # so every mismatch of the continuum prediction is the grid's and none is broken by it
    N, eps = 64, 5e-3
    runs = []
    for P in (105.0, 256.0):
        sig = linear.sigma_max(P)
        for seed in range(6):
            spec = {"pressure": P, "seed": seed, "nodes": N, "eps": eps, "dt": 1e-3,
                    "t_end": 8 / sig, "save_every": 2}
            runs.append(_linear_run(P, N, eps, seed, spec, tmp_path, grid=True))
    out = ms.tabulate_mode_statistics(runs, _config(6, thresholds=(0.02,)))
    df = out["mode_statistics"]
    seen = df[df["n_observed"] > 0]
    assert len(seen) == len(df) and (seen["n_observed"] == seen["n_predicted_grid"]).all()
    assert np.allclose(seen["t_visible"], seen["t_predicted_grid"], rtol=1e-9)
    summ = out["mode_statistics_summary"]
    assert (summ["agreement_grid"] == 1.0).all()
    assert (summ["mismatches_fixed_by_grid"] == summ["mismatches"]).all()
    assert (summ["matches_broken_by_grid"] == 0).all()
    # the 40-seed grid prediction is a distribution too
    dist = out["mode_statistics_distribution"]
    for _, g in dist.groupby("P"):
        assert g["predicted_grid_fraction"].sum() == pytest.approx(1.0)


def test_sensitivity_table_and_figure_on_linear_runs(tmp_path):
    # eps, N and threshold variants of linear runs: the table's numbers are recomputed here from
    # the rows (Wilson, t interval), 'depends' is the set of verdicts that differ from the main
    # runs of the same seeds, and fig15 draws from the table
    import matplotlib

    matplotlib.use("Agg")
    from ringbuckle.plotting import sensitivity

    N, eps = 64, 5e-3
    runs = []
    for P in (64.0, 128.0):
        sig = linear.sigma_max(P)
        for seed in range(5):
            for nodes, e in ((N, eps), (128, eps), (N, 2e-2)):
                spec = {"pressure": P, "seed": seed, "nodes": nodes, "eps": e, "dt": 1e-3,
                        "t_end": 10 / sig, "save_every": 2, **({"noise_nodes": N} if nodes != N else {})}
                runs.append(_linear_run(P, nodes, e, seed, spec, tmp_path))
    out = ms.tabulate_mode_statistics(runs, _config(5))
    df, sens = out["mode_statistics"], out["mode_statistics_sensitivity"]
    assert set(sens["variant"]) == {"N=128", "eps=0.02", "threshold=0.01", "threshold=0.05"}
    row = sens[(sens["variant"] == "eps=0.02") & (sens["P"] == "pooled")].iloc[0]
    v = df[(df["variant"] == "eps=0.02") & (df["n_observed"] > 0)]
    err = (v["n_observed"] - v["n_star"]).to_numpy(int)
    k = int((np.abs(err) <= 1).sum())
    assert row["runs"] == len(v) and row["frac_within_1"] == pytest.approx(k / len(v))
    assert (row["frac_within_1_lo"], row["frac_within_1_hi"]) == pytest.approx(ms.wilson(k, len(v)))
    assert (row["mean_n_minus_n_star"], row["mean_lo"], row["mean_hi"]) == pytest.approx(ms.t_interval(err))
    m = df[(df["variant"] == "main") & (df["n_observed"] > 0)]
    em = (m["n_observed"] - m["n_star"]).to_numpy(int)
    assert row["main_mean_n_minus_n_star"] == pytest.approx(em.mean())
    flips = [c for c, mine, ref in (("fewer_lobes", ms.t_interval(err)[2] < 0, ms.t_interval(em)[2] < 0),
                                    ("within_1", ms.wilson(k, len(v))[1] >= 0.95,
                                     ms.wilson(int((np.abs(em) <= 1).sum()), len(em))[1] >= 0.95),
                                    ("majority_n_star", ms.wilson(int((err == 0).sum()), len(v))[1] > 0.5,
                                     ms.wilson(int((em == 0).sum()), len(em))[1] > 0.5)) if mine != ref]
    assert set(row["depends"].split(";")) - {"none"} == set(flips)
    # linear runs: the prediction of each variant is its observation
    assert row["predicted_mean_n_minus_n_star"] == pytest.approx(row["mean_n_minus_n_star"])
    fig = sensitivity.fig15({"sensitivity": sens}, {})
    assert len(fig.axes) == 6


def test_converged_study_runs_the_nodes_sigma_h_justifies():
    # the N of the converged blocks (in paper.yaml's default build): for every pressure the
    # coarsest N whose sigma_h error on n*-1..n*+1 is below spread_fraction of their rate spread
    # (model.dispersion.coarsest_nodes) is run, and the merged config is valid and plans those runs
    import yaml

    from ringbuckle.model import dispersion as discrete

    cfg = yaml.safe_load(open("workflow/config/paper.yaml"))
    m = cfg["mode_statistics"]
    frac = m["spread_fraction"]
    run_at = {}
    for blk in m["converged"]:
        for P in blk["pressures"]:
            run_at.setdefault(float(P), set()).add(blk["nodes"])
    main_nodes = cfg["resolution"]["nodes"]
    for P in [p for p in m.get("pressures") or cfg["mode_selection"]["pressures"] if p >= 105]:
        n = linear.most_unstable_mode(P)[0]
        N, err, spread = discrete.coarsest_nodes(P, [n - 1, n, n + 1], spread_fraction=frac,
                                                 candidates=(128, 256, 512, 1024, 2048))
        assert N == main_nodes or N in run_at.get(float(P), set()), (P, N)
    from ringbuckle import pipeline
    from snakemake.utils import validate

    validate(cfg, schema="workflow/schemas/config.schema.yaml")
    ens = [s for _, s in pipeline.plan(cfg)["mode_statistics"]]
    assert sum(s["nodes"] == 512 for s in ens) == 6 * 16 and sum(s["nodes"] == 1024 for s in ens) == 16
    assert {s["eps"] for s in ens} == {5e-3, 1e-3, 2e-2}
    # the loading-rate sweep: sigma_h(n*) of every P_f within 0.5 % of eq:Sigma (issue 24 item 2)
    lr = cfg["loading_rate"]
    for P in lr["pressures"]:
        n = linear.most_unstable_mode(P)[0]
        assert abs(float(discrete.relative_error(n, P, lr["nodes"]))) < 5e-3


def _claims_table(errors_by_p, pred_shift=0):
    """A main-variant table with the given n - n* per run at each P (and a prediction shifted by pred_shift)."""
    rows = []
    for P, errs in errors_by_p.items():
        n_star = int(linear.most_unstable_mode(P)[0])
        for seed, e in enumerate(errs):
            n = n_star + int(e)
            rows.append({"variant": "main", "P": P, "seed": seed, "n_observed": n, "n_predicted": n + pred_shift,
                         "n_predicted_grid": n, "n_star": n_star, "N": 256, "n_observed_main": n})
    import pandas as pd

    return pd.DataFrame(rows)


def test_bias_rows_are_judged_on_their_intervals():
    # issue 22: 'below one lobe on average' must fail when the interval reaches -0.5 even though the
    # point estimate (-0.37) is inside; 'biased towards fewer lobes' holds when the interval is below 0
    errs = np.repeat([-2, -1, 0, 1], [4, 20, 32, 4])          # mean -0.4, t interval [-0.58, -0.22]
    df = _claims_table({128.0: errs[::2], 256.0: errs[1::2]})
    m, lo, hi = ms.t_interval(errs)
    assert -0.5 < m < 0 and lo < -0.5 < hi < 0          # the case of the issue
    rows = {r["claim"][:40]: r for r in claims_statistics.claims_mode_statistics({"mode_statistics": df}, {})}
    below = next(r for k, r in rows.items() if "below one lobe" in r["claim"])
    fewer = next(r for k, r in rows.items() if "fewer lobes" in r["claim"])
    assert below["holds"] is False or below["holds"] == False       # noqa: E712  (a bool or numpy bool)
    assert bool(fewer["holds"]) is True
    # a bias whose interval contains 0 is not established
    df0 = _claims_table({128.0: [-1, 0, 1, 0, 1, -1, 0, 0], 256.0: [0, 1, -1, 0, 0, 1, -1, 0]})
    fewer0 = next(r for r in claims_statistics.claims_mode_statistics({"mode_statistics": df0}, {})
                  if "fewer lobes" in r["claim"])
    assert not bool(fewer0["holds"])
    # the grid-share row is a measurement: no verdict, left out of "N of M hold"
    share = next(r for r in claims_statistics.claims_mode_statistics({"mode_statistics": df}, {})
                 if "grid's share" in r["claim"])
    assert share["holds"] is pd_na()


def pd_na():
    import pandas as pd

    return pd.NA


def test_large_p_rows_read_the_finest_grid_per_seed():
    # converged_rows: an N=512 row replaces the main row of its (P, seed); an N=128 row never does
    import pandas as pd

    main = _claims_table({256.0: [-1, 0, -2]})
    fine = main.iloc[:2].assign(variant="N=512", N=512, n_observed=main["n_star"].iloc[0])
    coarse = main.iloc[2:].assign(variant="N=128", N=128, n_observed=main["n_star"].iloc[0] + 3)
    conv = claims_statistics.converged_rows(pd.concat([main, fine, coarse]))
    got = dict(zip(conv["seed"], zip(conv["N"], conv["n_observed"] - conv["n_star"])))
    assert got == {0: (512, 0), 1: (512, 0), 2: (256, -2)}
