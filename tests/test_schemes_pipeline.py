"""noise.scheme: Figs 3 and 4 with RATTLE by one config key; the RATTLE-vs-BDF2 mode table (analysis.mode_schemes)."""

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake.utils import validate

from ringbuckle import io, pipeline
from ringbuckle.analysis import mode_schemes as schemes
from ringbuckle.pipeline.plan import opt_in_groups
from ringbuckle.pipeline.specs import simulate_argv

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "workflow/schemas/config.schema.yaml")
REFERENCE = ROOT / "tests/reference/smoke"


def _config(name, scheme=None):
    cfg = yaml.safe_load((ROOT / "workflow/config" / f"{name}.yaml").read_text())
    if scheme is None:
        cfg["noise"].pop("scheme", None)        # the config as before the key existed
    else:
        cfg["noise"]["scheme"] = scheme
    validate(cfg, schema=SCHEMA)
    return cfg


def _argv(groups, cfg):
    return {rid: simulate_argv(spec, cfg["solver"]) for items in groups.values() for rid, spec in items}


@pytest.mark.parametrize("name", ["smoke", "paper"])
def test_the_default_scheme_changes_no_run_id_spec_or_argv(name):
    without, default = _config(name), _config(name, "bdf2")
    assert without["noise"]["scheme"] == "bdf2"           # the schema's default fills it in
    a, b = pipeline.plan(without), pipeline.plan(default)
    assert a == b and _argv(a, without) == _argv(b, default)
    assert pipeline.batches(a, 20000) == pipeline.batches(b, 20000)


def test_the_smoke_plan_is_the_reference_builds_run_for_run():
    # independent reference: the run ids of the committed smoke build (made before noise.scheme existed)
    ref = pd.read_csv(REFERENCE / "runs.csv")["run"]
    assert set(pipeline.all_runs(pipeline.plan(_config("smoke", "bdf2")))) == set(ref)


@pytest.mark.parametrize("name", ["smoke", "paper"])
def test_rattle_switches_the_fig3_and_fig4_runs_and_nothing_else(name):
    bdf2, rattle = pipeline.plan(_config(name, "bdf2")), pipeline.plan(_config(name, "rattle"))
    cfg = _config(name)
    for group in rattle:
        if group not in ("zoology", "mode_selection"):
            assert rattle[group] == bdf2[group], group
            continue
        assert len(rattle[group]) == len(bdf2[group])
        for (rid, spec), (_, ref) in zip(rattle[group], bdf2[group]):
            assert spec["scheme"] == "rattle" and not {"rtol", "dense", "dt_max"} & set(spec)
            assert rid.endswith("_rattle")
            # fixed macro steps at the BDF2 run's dt (resolution.dt), same frames and length
            assert spec["dt"] == ref["dt"] == cfg["resolution"]["dt"]
            assert {k: v for k, v in spec.items() if k not in ("scheme", "rtol", "dense", "dt_max")} == \
                   {k: v for k, v in ref.items() if k not in ("scheme", "rtol", "dense", "dt_max")}
            assert simulate_argv(spec, cfg["solver"])[-2:] == ["--scheme", "rattle"]


def test_a_scheme_the_noisy_start_breaks_is_refused_naming_the_key():
    cfg = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())
    cfg["noise"]["scheme"] = "nondissipative"   # fails on the rough start (issue 26)
    with pytest.raises(Exception, match="scheme"):
        validate(cfg, schema=SCHEMA)


def test_a_rattle_noise_run_of_the_smoke_plan_runs_through_the_pipeline(tmp_path):
    cfg = _config("smoke", "rattle")
    rid, spec = min(pipeline.plan(cfg)["mode_selection"], key=lambda item: item[1]["t_end"])
    out = tmp_path / f"{rid}.npz"
    assert pipeline.simulate(spec, out, {"quiet": True, **cfg["solver"]}, log=sys.stderr) == 0
    run = io.load_run(out)
    assert run.status in ("completed", "contact") and run.params["scheme"] == "rattle"
    # RATTLE keeps every chord at length ds = 2 pi / N (the scheme's constraint, to its solve's
    # tolerance; 1e-12 relative is 4 orders above the measured 6e-15, far below any O(dt) drift)
    q = np.stack([run.x, run.y], axis=-1)
    chords = np.linalg.norm(np.roll(q, -1, axis=1) - q, axis=-1)
    assert np.max(np.abs(chords / (2 * math.pi / spec["nodes"]) - 1)) < 1e-12
    # the frames are the spec's: every save_every-th macro step of dt from t = 0
    step = spec["dt"] * spec["save_every"]
    np.testing.assert_allclose(run.t[1:-1], step * np.arange(1, run.t.size - 1), rtol=1e-12)


def test_the_geometric_group_shares_bdf2s_runs_and_stays_out_of_all():
    cfg = _config("smoke", "bdf2")
    groups, extra = pipeline.plan(cfg), opt_in_groups(cfg)["geometric"]
    default = pipeline.all_runs(groups)
    ms = cfg["mode_selection"]
    rattle = [rid for rid, s in extra if s["scheme"] == "rattle"]
    assert len(rattle) == len(ms["pressures"]) * len(ms["seeds"]) and not set(rattle) & set(default)
    # every BDF2 run of the group (Fig. 4's and the ensemble's) is a run of the default build
    assert {rid for rid, s in extra if s["scheme"] == "bdf2"} <= set(default)
    assert not set(pipeline.OPT_IN_TABLES) & set(pipeline.TABLES)


def _rows(P, n_star, pairs, ensemble):
    """Seed rows as :func:`schemes._seed_rows` makes them, from (n_bdf2, n_rattle) pairs."""
    counts = np.array(ensemble)
    return pd.DataFrame([{"P": P, "seed": i, "n_star": n_star, "n_bdf2": b, "n_rattle": r,
                          "agreement": "equal" if b == r else "different",
                          "p_ensemble_n_star": float(np.mean(counts == n_star)), "ensemble_runs": counts.size}
                         for i, (b, r) in enumerate(pairs)])


def test_summary_counts_agreement_and_tests_rattle_against_the_ensemble():
    # P = 8: RATTLE 3 of 3 at n* = 2, ensemble p = 1/2: Wilson(3, 3) = [3/(3 + z^2), 1] = [0.4385, 1]
    # contains 1/2. P = 32: RATTLE 0 of 3 at n* = 4, ensemble p = 15/16: Wilson(0, 3) = [0, z^2/(3 + z^2)]
    # = [0, 0.5615] excludes it.
    df = pd.concat([_rows(8.0, 2, [(2, 2), (3, 2), (2, 2)], [2] * 8 + [3] * 8),
                    _rows(32.0, 4, [(3, 3), (5, 5), (3, 5)], [4] * 15 + [5])], ignore_index=True)
    s = schemes._summary(df).set_index("scope")
    z2 = schemes.Z95 ** 2
    assert s.loc["P=8", "rattle_frac_lo"] == pytest.approx(3 / (3 + z2), rel=1e-12)
    assert s.loc["P=32", "rattle_frac_hi"] == pytest.approx(z2 / (3 + z2), rel=1e-12)
    assert bool(s.loc["P=8", "within_binomial"]) and not bool(s.loc["P=32", "within_binomial"])
    assert (s.loc["P=8", "equal"], s.loc["P=32", "equal"], s.loc["all", "equal"]) == (2, 2, 4)
    # over all: k = 3 at n*, expected 3 (1/2) + 3 (15/16) = 4.3125, sd sqrt(3/4 + 45/256) = 0.962:
    # |3 - 4.3125| = 1.31 < 1.96 sd = 1.89, within
    assert s.loc["all", "expected_n_star"] == pytest.approx(4.3125, rel=1e-12)
    assert bool(s.loc["all", "within_binomial"]) and s.loc["all", "compared"] == 6


# ----------------------------------------------------------------- the orbit claim of RATTLE
def _long_time(limits, const=(40.0, -60.0), grids=(128, 256)):
    """long_time rows of the check case with X_N = X_inf (1 + c / N^2) exactly (peak, period) per scheme."""
    from ringbuckle.analysis.long_time import orbit_theory

    a, T = orbit_theory(2, 3.25, 0.01)
    rows = []
    for scheme, (ea, eT), c in zip(("bdf2", "rattle"), limits, const):
        for N in grids:
            for orbit in (1, 2):
                rows.append({"run": f"{scheme}{N}", "scheme": scheme, "n": 2, "delta_pressure": 0.25, "pressure": 3.25,
                             "nodes": N, "perturb_amplitude": 0.0, "orbit": orbit, "status": "completed",
                             "alpha_peak": a * (1 + ea) * (1 + c / N**2), "period": T * (1 + eT) * (1 - c / N**2)})
    return pd.DataFrame(rows)


def test_rattle_orbit_claim_holds_on_one_limit_and_fails_on_two():
    from ringbuckle.analysis.claims import geometric

    cfg = {"long_time": {"cases": [{"n": 2, "delta_pressure": 0.25}], "check_case": 0, "nodes": 128,
                         "check_nodes": 256, "alpha0": 0.01, "dt": 0.005, "schemes": ["bdf2", "rattle"],
                         "perturb_amplitudes": None}}
    # exact N^-2 laws with one limit: Richardson recovers it to round-off, both rows hold
    same = geometric.claims_geometric({"long_time": _long_time([(-0.066, 0.011)] * 2)}, cfg)
    assert [r["holds"] for r in same] == [True, True]
    # the tolerance is the corrections' sum, |X_256 - X_inf| / theory = (1 + e) |c| / 256^2 per scheme
    corr = sum(abs(c) / 256**2 * (1 + e) for c, e in ((40.0, -0.066), (-60.0, -0.066)))
    # printed to 3 significant digits: half a unit of the last, 0.5/142 = 3.5e-3 relative
    assert float(same[0]["tolerance"]) == pytest.approx(corr, rel=3.6e-3)
    # RATTLE's limit 1 % further from the theory than BDF2's: beyond the 0.15 % spread, both fail
    apart = geometric.claims_geometric({"long_time": _long_time([(-0.066, 0.011), (-0.076, 0.021)])}, cfg)
    assert [r["holds"] for r in apart] == [False, False]
    assert geometric.richardson(1.0 + 1 / 128**2, 1.0 + 1 / 256**2, 128, 256)[0] == pytest.approx(1.0, abs=1e-15)


def test_an_opt_in_table_may_be_absent_but_is_checked_where_present(tmp_path):
    from ringbuckle import columns

    meta = columns.default()
    assert set(pipeline.OPT_IN_TABLES) == meta.opt_in_tables
    absent = columns.check_folder(tmp_path, meta)
    assert not [p for p in absent if p.startswith("mode_schemes")]          # absent: no problem
    assert "runs.csv: declared, not in" in " ".join(absent)                  # a default table: one
    header = list(meta.columns("mode_schemes.csv")) + ["extra"]
    (tmp_path / "mode_schemes.csv").write_text(",".join(header) + "\n")
    assert "mode_schemes.csv: column(s) not declared in columns.yaml: extra" in columns.check_folder(tmp_path, meta)
