"""Claim builders: verdicts computed from measurements, and the rows of issue 22 on known answers."""

import ast
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ringbuckle.analysis import claims, long_time, measure
from ringbuckle.analysis.claims import long_time as long_time_claims
from ringbuckle.theory import linear, wna

ROOT = Path(__file__).resolve().parents[1]
CFG = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())
ANALYSIS = ROOT / "src/ringbuckle/analysis"
#: every module with claim code: the claims package, and the study modules beside it
CLAIM_MODULES = tuple(sorted(str(p.relative_to(ANALYSIS)) for p in (ANALYSIS / "claims").glob("*.py"))) + (
    "long_time.py", "loading_rate.py")


# ------------------------------------------------------------------ a verdict is never a literal
@pytest.mark.parametrize("literal", [True, False, np.True_, 1, "yes", None])
def test_claim_row_refuses_a_verdict_that_was_not_computed(literal):
    with pytest.raises(TypeError, match="Verdict"):
        claims.claim_row("c", "eq:X", "1", "1", 0, literal, "why")


def test_verdicts_refuse_bools_and_direct_construction():
    # a bool is a verdict in disguise: at_least(ok, 1) must not launder one
    for make in (lambda: claims.at_least(True, 1), lambda: claims.within(np.True_, 1, 0.1),
                 lambda: claims.at_most(1.0, False), lambda: claims.all_of(True)):
        with pytest.raises(TypeError):
            make()
    with pytest.raises(TypeError, match="not constructed directly"):
        claims.Verdict("<=", 0.0, 1.0)


def test_verdicts_compute_holds_from_their_numbers():
    assert claims.at_most(1.0, 1.0).holds and not claims.below(1.0, 1.0).holds
    assert claims.within(np.float64(2.4), 2, 0.5).holds and not claims.within(2.6, 2, 0.5).holds
    assert claims.overlaps(9, 11, 10.38, 12.38).holds and not claims.overlaps(8, 10, 10.38, 12.38).holds
    assert claims.all_of(claims.above(1, 0), claims.at_least(np.int64(3), 3)).holds
    assert not claims.all_of(claims.above(1, 0), claims.above(0, 0)).holds
    # a measurement that could not be made (nan) never holds
    assert claims.at_most(np.nan, 1).holds is False and claims.within(1, np.nan, 1).holds is False
    assert pd.isna(claims.measurement().holds)


def test_measurements_are_left_out_of_the_count():
    rows = [claims.claim_row("a", "s", "e", "m", 0, claims.at_most(0, 1), "why"),
            claims.claim_row("b", "s", "e", "m", 0, claims.at_most(2, 1), "why"),
            claims.claim_row("c", "s", "e", "m", "", claims.measurement(), "why")]
    md = claims.claims_markdown(pd.DataFrame(rows))
    assert "1 of 2 claims hold (1 measurements without a verdict not counted)." in md
    assert "n/a (measurement)" in md


def _calls_with_literal_verdict(path):
    """Calls of the row constructors in a module that pass True/False as an argument."""
    names = {"_claim", "claim_row", "_row"}
    bad = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            fn = node.func.id if isinstance(node.func, ast.Name) else getattr(node.func, "attr", "")
            if fn == "Verdict":
                bad.append(f"{path.name}:{node.lineno}: Verdict(...) built directly")
            if fn in names and any(isinstance(a, ast.Constant) and isinstance(a.value, bool)
                                   for a in list(node.args) + [k.value for k in node.keywords]):
                bad.append(f"{path.name}:{node.lineno}: literal verdict")
    return bad


def test_no_claim_builder_passes_a_literal_verdict():
    # claim_row refuses a bool at run time; this also catches a literal in a branch no test reaches.
    # The constructors of claims/rows.py (at_most ... measurement, above def _claim) are the only
    # places a Verdict is built
    src = ANALYSIS
    text = (src / "claims/rows.py").read_text().splitlines()
    last = next(i for i, line in enumerate(text, 1) if line.startswith("def _claim("))
    bad = []
    for m in CLAIM_MODULES:
        for b in _calls_with_literal_verdict(src / m):
            name, line, what = b.split(":", 2)
            if not (m == "claims/rows.py" and "Verdict(...)" in what and int(line) < last):
                bad.append(b)
    assert not bad, bad


def test_the_literal_check_sees_a_literal(tmp_path):
    # the AST check above is not vacuous: a builder passing True is found
    p = tmp_path / "m.py"
    p.write_text("def b(t, c):\n    return [_claim('x', 's', 'e', 'm', 0, True, 'well')]\n")
    assert _calls_with_literal_verdict(p) == ["m.py:2: literal verdict"]


def test_a_misspelt_tolerance_reason_is_an_error():
    with pytest.raises(KeyError, match="no tolerance reason 'wel'"):
        claims._claim("c", "eq:X", "1", "1", 0, claims.at_most(0, 1), "wel")
    row = claims._claim("c", "eq:X", "1", "1", 0, claims.at_most(0, 1), "well")
    assert row["why_tolerance"] == claims.WHY["well"]


# ------------------------------------------------------------------ the area law's order (Fig. 8c)
def _area_table(err):
    a = np.linspace(0.02, 0.2, 200)
    law = 1.5 * a**2
    return pd.DataFrame({"alpha": a, "dA_over_A_num": law + err(a), "dA_over_A_wna": law})


_OK_CHECK = [(128, -4e-3, 4.0, 4.0, True)]   # the alpha^2 part falls as N^-2 (not what is tested here)


@pytest.mark.parametrize("power, holds", [(3, False), (4, True), (5, False)])
def test_area_order_row_tells_alpha4_from_alpha3_and_alpha5(power, holds):
    # grid error c2 alpha^2 plus a pure alpha^p error (plus an alpha^(p+2) tail of 15 % at alpha = 0.2)
    g = _area_table(lambda a: -1e-3 * a**2 + 0.8 * a**power + 3.0 * a**(power + 2))
    p, _ = claims.area_error_exponent(g, 0.02, 0.2)
    # the profiled exponent recovers the power to its tail's bias (< 0.3 for a 15 % tail)
    assert abs(p - power) < 0.3
    row = claims.area_order_row(g, 0.02, 0.2, _OK_CHECK, n=2, P=3.5, nodes=256, status="completed")
    assert row["holds"] is holds
    # the former check (slope of |e - c2 a^2| after an a^2, a^4, a^6 fit) passes all three: it could not fail
    slope = claims.area_error_fit(g, 0.02, 0.2)[1]
    assert abs(slope - 4) <= claims.TOL["half_integer"]


def test_area_order_row_needs_the_grid_check():
    g = _area_table(lambda a: 0.8 * a**4)
    assert not claims.area_order_row(g, 0.02, 0.2, [], n=2, P=3.5, nodes=256, status="completed")["holds"]
    bad = [(128, -4e-3, 1.0, 4.0, False)]
    assert not claims.area_order_row(g, 0.02, 0.2, bad, n=2, P=3.5, nodes=256, status="completed")["holds"]


def test_area_growth_rate_is_twice_the_amplitude_rate():
    # the second-order shape eq:yst scaled to the perimeter-2 pi N-gon's circumradius (so alpha = 0 has
    # the reference area circle_area(N) exactly), alpha = alpha0 cosh(sigma t): dA/A = k2 alpha^2 (1 + O(alpha^2)),
    # so the fitted rate is 2 sigma up to O(alpha_max^2) = 2.5e-5 (the fit is otherwise exact)
    N, n, sigma, a0 = 256, 3, 2.245, 1e-4
    s = np.arange(N) * 2 * np.pi / N
    R = (2 * np.pi / N) / (2 * np.sin(np.pi / N))
    t = np.linspace(0, 4.0, 400)
    alpha = a0 * np.cosh(sigma * t)
    x, y = wna.shape(s[None, :], alpha[:, None], n)
    rate, k = measure.area_growth_rate(t, R * x, R * y, alpha, N)
    assert k == int((alpha <= measure.AREA_ALPHA_MAX).sum())
    assert rate == pytest.approx(2 * sigma, rel=1e-4)


def test_fastest_mode_growth_measures_n_star_when_another_mode_wins():
    # radius 1 + sum_k a_k cosh(sigma_k t) cos(k s): mode 5 starts 10x larger and is the one seen, mode 6
    # (n*) grows faster; the fit of mode 6 up to the end of the linear regime returns its rate
    N = 256
    s = np.arange(N) * 2 * np.pi / N
    t = np.linspace(0, 0.5, 200)
    amps = {5: (1e-4, 30.0), 6: (1e-5, 39.0)}
    r = 1 + sum(a * np.cosh(sig * t)[:, None] * np.cos(k * s)[None, :] for k, (a, sig) in amps.items())
    x, y = r * np.sin(s), -r * np.cos(s)
    got = measure.fastest_mode_growth(t, x, y, 6, 0.005)
    # the radial deviation about the centroid of r(s) is r - mean(r) to O(a^2) = 1e-6 relative
    assert got == pytest.approx(39.0, rel=1e-3)
    assert math.isnan(measure.fastest_mode_growth(t, x, y, 0, 0.005))


# ------------------------------------------------------------------ mode selection on ensembles
def test_median_interval_is_the_order_statistic_interval():
    from math import comb
    x = np.arange(1, 17)                      # 16 seeds: [x_(4), x_(13)], coverage 1 - 2 P(B <= 3)
    med, lo, hi, cov = claims.median_interval(x)
    assert (med, lo, hi) == (8.5, 4, 13)
    assert cov == pytest.approx(1 - 2 * sum(comb(16, j) for j in range(4)) / 2**16, abs=1e-12)
    # 4 seeds cannot give 95 %: [min, max] and its coverage 1 - 2/16
    assert claims.median_interval([3, 1, 2, 4])[1:] == (1.0, 4.0, pytest.approx(0.875))


def _ensemble(counts_by_P):
    rows = [{"variant": "main", "P": P, "seed": i, "n_observed": n, "n_star": int(linear.most_unstable_mode(P)[0]),
             "N": 256} for P, counts in counts_by_P.items() for i, n in enumerate(counts)]
    return pd.DataFrame(rows)


def test_mode_rows_judge_the_typical_outcome_not_a_few_seeds():
    # P = 256: n_c = 11.38; sixteen seeds around 11 hold, sixteen around 9 do not
    ok = {256.0: [10, 10, 11, 11, 11, 11, 11, 11, 12, 12, 11, 11, 10, 12, 11, 11]}
    low = {256.0: [8, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 10, 9, 9, 8, 9]}
    for counts, holds in ((ok, True), (low, False)):
        rows = claims._claims_mode_ensembles({"mode_statistics": _ensemble(counts)}, CFG)
        assert [r["holds"] for r in rows] == [holds, holds], rows


def test_p105_row_reads_the_distribution_and_says_how_typical_the_shown_seed_is():
    ms = _ensemble({105.0: [5, 5, 6, 6, 6, 6, 6, 7, 7, 7, 7, 7, 8, 8, 8, 8]})
    dist = pd.DataFrame({"P": 105.0, "n": [5, 6, 7, 8, 9], "predicted_fraction": [0.056, 0.201, 0.365, 0.321, 0.057],
                         "prediction_seeds": 1000})
    e = pd.Series({"P": 104.67, "n_star": 7, "n_visible": 5, "n_final": 5, "t_visible": 0.072, "status": "completed",
                   "t_end": 0.1})
    row = claims._claim_experiment_mode({"mode_statistics": ms, "mode_statistics_distribution": dist}, e, 0)
    assert row["holds"] and row["measured"].startswith("median 7 [6, 8]")
    assert "P(n = 5) = 0.056" in row["note"] and "n <= 5: 2/16" in row["note"]
    # an ensemble centred two lobes low fails, whatever seed 0 shows
    ms2 = _ensemble({105.0: [4, 4, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 6, 6, 5]})
    e2 = e.copy()
    e2["n_visible"] = 7
    assert not claims._claim_experiment_mode({"mode_statistics": ms2}, e2, 0)["holds"]


def test_sigma_dim_row_measures_the_fastest_mode():
    P = np.array([64.0, 128.0, 256.0])
    sig = np.array([linear.sigma_max(p) for p in P])
    base = pd.DataFrame({"P": P, "sigma_max": sig, "n_star": [int(linear.most_unstable_mode(p)[0]) for p in P]})
    # the fastest mode's rate is eq:Sigma's sigma_max: within 10 % of P/2 at these P (-1.8 %, -0.8 %, -0.5 %)
    (row,) = claims._claims_sigma_dim({"mode_selection": base.assign(sigma_n_star_measured=sig)}, CFG)
    assert row["holds"]
    # a rate 12 % low (the growth of a lower, observed mode) fails
    (row,) = claims._claims_sigma_dim({"mode_selection": base.assign(sigma_n_star_measured=0.88 * sig)}, CFG)
    assert not row["holds"]
    with pytest.raises(KeyError, match="sigma_n_star_measured"):
        claims._claims_sigma_dim({"mode_selection": base}, CFG)


# ------------------------------------------------------------------ long-time rows
def _growth_rates(n, P, N, shift):
    c = n * n * (n * n - 1.0) / (n * n + 1.0)
    return pd.DataFrame({"n": [n], "P": [P], "N": [N], "dt": [1e-3], "sigma_theory": [math.sqrt(c * (P - n * n + 1))],
                         "sigma_measured": [math.sqrt(c * (P - n * n + 1 - shift))]})


def test_grid_shift_recovers_the_threshold_shift():
    gr = _growth_rates(3, 8.7, 128, 0.0275)
    assert long_time_claims.grid_shift(gr, 3, 128) == pytest.approx(0.0275, rel=1e-12)
    assert math.isnan(long_time_claims.grid_shift(gr, 3, 256))
    # no shift, no grid share; a shift lowers the orbit's peak (eq:ampEq: alpha_max falls with dP)
    assert long_time_claims.grid_orbit_error(_growth_rates(3, 8.7, 128, 0.0), 3, 8.1, 0.01, 128)[:2] == (0.0, 0.0)
    e_peak, e_period, _ = long_time_claims.grid_orbit_error(gr, 3, 8.1, 0.01, 128)
    a, T = long_time.orbit_theory(3, 8.1 - 0.0275, 0.01)
    a_ref, T_ref = long_time.orbit_theory(3, 8.1, 0.01)
    assert e_peak == pytest.approx(a / a_ref - 1, rel=1e-12) and e_peak < 0
    assert e_period == pytest.approx(T / T_ref - 1, rel=1e-12) and e_period > 0   # slower nearer threshold


def _seed_table(shift_per_decade, dt=0.005, t0=5.475):
    amps = [1e-8, 1e-9, 1e-10]
    rows = [{"run": f"r{i}", "status": "contact", "contact_time": round((t0 + shift_per_decade * i) / dt) * dt,
             "t_last": t0 + shift_per_decade * i, "scheme": "bdf2", "n": 3, "delta_pressure": 0.1, "pressure": 8.1,
             "nodes": 128, "perturb_mode": 2, "perturb_amplitude": a, "orbit": 1}
            for i, a in enumerate(amps)]
    return pd.DataFrame(rows)


def test_contact_shift_row_against_ln10_over_sigma2():
    c = {"nodes": 128, "dt": 0.005, "schemes": ["bdf2", "nondissipative"], "alpha0": 0.01}
    expected = math.log(10) / float(linear.growth_rate(2, 8.1))
    gr = _growth_rates(2, 3.5, 128, 0.0)
    (row,) = long_time_claims._claims_seed_shift(_seed_table(expected), c, gr)
    assert row["holds"], row
    # 5 % off (0.033 per decade, above the tolerance dt/2 + alpha_max^2 ln10/sigma_2 ~ 0.009) fails
    (row,) = long_time_claims._claims_seed_shift(_seed_table(1.05 * expected), c, gr)
    assert not row["holds"], row
    assert long_time_claims.contact_shift([1e-8, 1e-9, 1e-10], [1.0, 1.5, 2.0]) == pytest.approx(0.5, rel=1e-12)


def _bdf2_table(deficits):
    rows = []
    for k, d in enumerate(deficits, 1):
        for scheme, a in (("nondissipative", 0.3), ("bdf2", 0.3 * (1 - d))):
            rows.append({"run": scheme, "status": "completed", "scheme": scheme, "n": 2, "delta_pressure": 0.1,
                         "pressure": 3.1, "nodes": 128, "orbit": k, "alpha_peak": a, "energy_change": np.nan,
                         "peak_rel_err": np.nan, "period_rel_err": np.nan, "perturb_amplitude": 0.0, "perturb_mode": 0,
                         "alpha_max_theory": 0.28, "period_theory": 19.3, "period": np.nan})
    return pd.DataFrame(rows)


def test_bdf2_secular_row_can_fail():
    c = {"nodes": 128, "dt": 0.005, "alpha0": 0.01, "cases": [{"n": 2, "delta_pressure": 0.1}], "check_case": 0,
         "check_nodes": 256, "schemes": ["bdf2", "nondissipative"]}
    grows = long_time_claims.claims_long_time({"long_time": _bdf2_table([1.0e-6, 1.1e-6, 1.2e-6, 1.3e-6, 1.4e-6])},
                                              {"long_time": c})
    (row,) = [r for r in grows if "falls behind" in r["claim"]]
    assert row["holds"]
    # a deficit that does not grow (start-up only, with scatter) is no secular dissipation
    flat = long_time_claims.claims_long_time({"long_time": _bdf2_table([1.0e-6, 1.1e-6, 0.9e-6, 1.05e-6, 0.95e-6])},
                                             {"long_time": c})
    (row,) = [r for r in flat if "falls behind" in r["claim"]]
    assert not row["holds"]


def test_long_time_tables_carry_the_seed_and_mode_2(tmp_path):
    # a perfect-numerics n = 3 orbit (the WNA shape, alpha(t) of eq:ampEq) with a radial mode 2 of known
    # amplitude a2(t) added: the series' mode2_amplitude is |d_2| of the radial deviation, a2 to O(alpha^2)
    from ringbuckle import io, pipeline
    from ringbuckle.analysis import runs as runfiles

    n, P, N, a0 = 3, 8.1, 128, 0.01
    spec = pipeline.mode_spec(CFG, P, n, a0, 2.0, 1, nodes=N, dt=0.01, fixed_dt=True, perturb=[(2, 1e-6)])
    rid = pipeline.run_id(spec)
    s = np.arange(N) * 2 * np.pi / N
    t = np.arange(0, 2.0 + 1e-9, 0.01)
    a = wna.amplitude(t, n, P, a0)
    a2 = 1e-6 * np.cosh(float(linear.growth_rate(2, P)) * t)
    x, y = wna.shape(s[None, :], a[:, None], n)
    x = x + (a2[:, None] * np.cos(2 * s)[None, :]) * np.sin(s)[None, :]
    y = y - (a2[:, None] * np.cos(2 * s)[None, :]) * np.cos(s)[None, :]
    z = np.zeros_like(x)
    path = tmp_path / f"{rid}.npz"
    io.RunResult(t=t, s=s, x=x, y=y, theta=z, kappa=z, Fx=z, Fy=z, lam=z,
                 meta={"status": "completed", "contact_time": None, "params": {}}).save(path)
    runs = runfiles.load_runs([[rid, spec], [rid, spec]], [str(path), str(path)])   # shared by two groups
    out = long_time.tabulate_long_time(runs, {"long_time": {"alpha0": a0}})
    lt, ser = out["long_time"], out["long_time_series"]
    assert lt["run"].nunique() == 1 and ser["t"].is_monotonic_increasing        # the shared run once
    assert set(lt["perturb_amplitude"]) == {1e-6} and set(lt["perturb_mode"]) == {2}
    assert set(ser["perturb_amplitude"]) == {1e-6}
    # alpha <= 0.03 here: the O(alpha^2) coupling into mode 2 is below 1e-3 of it
    np.testing.assert_allclose(ser["mode2_amplitude"], np.interp(ser["t"], t, a2), rtol=1e-3)


def test_symplectic_drift_row_can_fail():
    """RATTLE's drift row: holds for a drift at round-off level, fails for one at 1 % of BDF2's loss.

    Reference: the row's own rule (0.1 % of BDF2's secular drift, claims/long_time.TOL); a symplectic
    scheme's drift is ~1e-9 of BDF2's, the trapezoidal row's 1 % bound would be 10x looser.
    """
    import pandas as pd

    from ringbuckle.analysis.claims import long_time as lt

    per = pd.DataFrame({"scheme": ["bdf2", "rattle"], "n": [2, 2], "delta_pressure": [0.1, 0.1],
                        "drift": [-1e-4, 1e-12], "peaks": [5, 5], "first": [1e-3, 1e-3]})
    assert lt._rows_symplectic(per, ["n", "delta_pressure"])[0]["holds"] is True
    per.loc[1, "drift"] = 1e-6                          # 1 % of BDF2's: a drift, not a bounded error
    assert lt._rows_symplectic(per, ["n", "delta_pressure"])[0]["holds"] is False
    assert lt._rows_symplectic(per[per["scheme"] == "bdf2"], ["n", "delta_pressure"]) == []
