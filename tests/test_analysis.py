"""Tabulation and claims on synthetic runs whose answer is known."""

import re

import numpy as np
import pandas as pd
import pytest
import yaml
from pathlib import Path

from ringbuckle import io, pipeline
from ringbuckle.analysis import claims, rules, tables
from ringbuckle.analysis import runs as runfiles
from ringbuckle.analysis import measure
from ringbuckle.model import energy
from ringbuckle.theory import wna

ROOT = Path(__file__).resolve().parents[1]
CFG = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())


def wna_run(tmp_path, n=2, P=3.5, alpha0=0.01, t_end=4.0, N=128, status="completed"):
    """A 'perfect numerics' run: the weakly nonlinear shape with alpha(t) of the amplitude equation."""
    spec = pipeline.mode_spec(CFG, P, n, alpha0, t_end, 1, nodes=N, dt=0.01)
    rid = pipeline.run_id(spec)
    s = np.arange(N) * 2 * np.pi / N
    t = np.arange(0, t_end + 1e-9, 0.01)
    a = wna.amplitude(t, n, P, alpha0)
    x, y = wna.shape(s[None, :], a[:, None], n)
    lam = wna.fields(s[None, :], a[:, None], n, P)["lam"]
    z = np.zeros_like(x)
    path = tmp_path / f"{rid}.npz"
    io.RunResult(t=t, s=s, x=x, y=y, theta=z, kappa=z, Fx=z, Fy=z, lam=lam,
                 meta={"status": status, "contact_time": None, "params": {}}).save(path)
    return [rid, spec], str(path)


def test_circle_area_is_the_discrete_circle():
    N = 64
    s = np.arange(N) * 2 * np.pi / N
    R = (2 * np.pi / N) / (2 * np.sin(np.pi / N))  # circumradius of the N-gon of perimeter 2 pi
    assert energy.polygon_area(R * np.sin(s), -R * np.cos(s)) == pytest.approx(energy.regular_polygon_area(N), rel=1e-13)


def test_amplitude_of_a_perfect_run_matches_the_amplitude_equation(tmp_path):
    spec, path = wna_run(tmp_path)
    runs = runfiles.load_runs([spec], [path])
    df = tables.tabulate_amplitude(runs, CFG)["amplitude"]
    assert set(df["status"]) == {"completed"}
    # the mode-n Fourier coefficient of u of the reconstructed shape (eqn:WNA_ShapeX/Y) is alpha
    # exactly (u2 is uniform, v1, v2 do not enter u): agreement to rounding
    rel = (df["alpha_num"] - df["alpha_wna"]).abs() / df["alpha_wna"]
    assert rel.max() < 1e-10


def test_status_is_carried_into_every_row(tmp_path):
    spec, path = wna_run(tmp_path, status="contact")
    runs = runfiles.load_runs([spec], [path])
    for rule in (tables.tabulate_amplitude, tables.tabulate_area, tables.tabulate_length):
        (df,) = rule(runs, CFG).values()
        assert set(df["status"]) == {"contact"}


def test_area_table_follows_the_law_for_the_wna_shape(tmp_path):
    spec, path = wna_run(tmp_path, N=256)
    df = tables.tabulate_area(runfiles.load_runs([spec], [path]), CFG)["area"]
    # the synthetic shape is sampled, not chord-length exact: its circle is the inscribed N-gon,
    # whose area differs from the reference (perimeter-2 pi N-gon) by pi^2/(3 N^2); remove that offset
    offset = np.pi ** 2 / (3 * 256 ** 2)
    early = df[(df["alpha"] < 0.05) & (df["alpha"] > 0.02)]
    rel = (early["dA_over_A_num"] - offset - early["dA_over_A_wna"]).abs() / early["dA_over_A_wna"]
    assert rel.max() < 0.02


def test_peak_count_sees_split_crests():
    s = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    assert claims._n_peaks(np.sin(3 * s)) == 3
    assert claims._n_peaks(np.sin(3 * s) - 0.9 * np.cos(6 * s)) > 3


def test_a_claim_builder_that_raises_fails_the_build(monkeypatch):
    # a claim that cannot be evaluated is a defect to fix, not a claim that does not hold
    def broken(tables, config):
        raise KeyError("missing table")

    monkeypatch.setattr(claims, "CLAIM_BUILDERS", (broken,))
    with pytest.raises(KeyError):
        claims.tabulate_claims({}, CFG)


def test_tables_are_bit_identical_when_rewritten(tmp_path):
    df = pd.DataFrame({"t": np.linspace(0, 1, 7) / 3, "status": "completed"})
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    rules.write_table(df, a)
    rules.write_table(df.copy(), b)
    assert a.read_bytes() == b.read_bytes()


def test_tolerances_are_not_config_keys():
    """Tolerances live in the code with their source, so no config can loosen them."""
    text = (ROOT / "workflow/schemas/config.schema.yaml").read_text()
    # solver.rtol (error control) is a solver setting, not a claim tolerance: match whole keys
    assert "claim" not in text and not re.search(r"(?<![a-z])tol:", text) and "tolerances" not in text
    # ... and no key with 'tol' anywhere in its name outside solver: the text search above missed
    # long_time.peak_tolerance, a claim tolerance that long_time.py read from the config
    schema = yaml.safe_load(text)

    def keys(node, path=()):
        if isinstance(node, dict):
            for k, v in (node.get("properties") or {}).items():
                yield path + (k,)
                yield from keys(v, path + (k,))
            for k in ("items", "additionalProperties"):
                if isinstance(node.get(k), dict):
                    yield from keys(node[k], path)

    named = [".".join(p) for p in keys(schema)]
    assert "long_time.alpha0" in named          # the walk reaches the study sections
    found = [k for k in named if "tol" in k.split(".")[-1].lower() and not k.startswith("solver.")]
    assert not found, found
    for cfg in ("paper.yaml", "smoke.yaml"):
        cfg_text = (ROOT / "workflow/config" / cfg).read_text()
        assert set(re.findall(r"^\s*(\w*tol\w*):", cfg_text, re.M)) <= {"rtol"}, cfg   # solver.rtol only
    # and no claim code subscripts a key named like a tolerance (config["..."]["peak_tolerance"])
    src = ROOT / "src/ringbuckle/analysis"
    for m in [*sorted((src / "claims").glob("*.py")), "long_time.py", "loading_rate.py"]:
        hits = re.findall(r"""\[\s*["'](\w*tol\w*)["']\s*\]""", (src / m).read_text())
        assert not hits, (m, hits)


# ------------------------------------------------------------ claim builders on known answers
def test_majority_needs_more_than_half():
    assert claims.majority([4, 4, 3]) == (4, 2)
    assert claims.majority([3, 4, 5])[0] is None          # a three-way tie is no majority
    assert claims.majority([4, 4, 3, 3])[0] is None       # neither is more than half
    assert claims.majority([])[0] is None


@pytest.mark.parametrize("c2", [0.0, -1e-3, 2e-3])
def test_area_error_fit_recovers_the_quartic_law(c2):
    # synthetic error c2 a^2 + c4 a^4 + c6 a^6 with a sign change inside the window when c2 < 0:
    # the fit must return c2 and a slope of 4 for what is left (the raw slope is biased)
    a = np.linspace(0.02, 0.2, 200)
    law = 1.5 * a**2
    e = c2 * a**2 + 0.8 * a**4 + 3.0 * a**6
    g = pd.DataFrame({"alpha": a, "dA_over_A_num": law + e, "dA_over_A_wna": law})
    c2_fit, slope, raw, m = claims.area_error_fit(g, 0.02, 0.2)
    assert c2_fit == pytest.approx(c2, abs=1e-12)
    # exact fit up to rounding; the alpha^6 term tilts a log-log line over this window by < 0.2
    assert 4.0 <= slope < 4.2
    assert m == 200


# ------------------------------------------------------------ evidence: new claim logic
def test_mean_radius_of_a_perfect_run_shrinks_as_u2_predicts(tmp_path):
    # the wna shape's mean radius change from t = 0 against eq:U2's uniform u2 (theory.printed):
    # a least-squares alpha^2 + alpha^4 fit must return the coefficient to 1e-3 (the fitted alpha^4
    # term absorbs the O(alpha^4) part; the N = 128 sampling is exact for these trig. polynomials)
    spec, path = wna_run(tmp_path, N=128)
    df = tables.tabulate_area(runfiles.load_runs([spec], [path]), CFG)["area"]
    g = df[df["alpha"] <= 0.2]
    a, a0 = g["alpha"].to_numpy(), df["alpha"].iloc[0]
    dr = (g["mean_radius"] - df["mean_radius"].iloc[0]).to_numpy()
    k2 = np.linalg.lstsq(np.column_stack([a**2 - a0**2, a**4 - a0**4]), dr, rcond=None)[0][0]
    from ringbuckle.theory import printed
    assert k2 == pytest.approx(float(printed.mean_radius_change(1.0, 2)), rel=1e-3)


def test_amplitude_metrics_on_a_known_shift():
    # alpha_num = alpha_wna shifted later by 0.1 in t: the peak-time error is 0.1 / t_peak
    t = np.linspace(0, 10, 1001)
    aw = np.sin(np.pi * t / 10) + 0.01
    an = np.sin(np.pi * (t - 0.1) / 10) + 0.01
    m = claims.amplitude_metrics(pd.DataFrame({"t": t, "alpha_num": an, "alpha_wna": aw}))
    assert m["peak_time"] == pytest.approx(0.1 / 5.0, abs=1e-9)
    # max |sin(x) - sin(x - d)| <= d * max|cos| = pi/100 before the peak, relative to 1.01
    assert m["max"] == pytest.approx(np.pi * 0.01 / 1.01, rel=1e-3)
    assert 0 < m["rms"] < m["max"]


def test_crest_merger_row_says_not_reached_when_the_lobes_never_fall():
    s = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    rows = []
    for t, n in ((0.0, 20), (0.1, 6), (0.2, 6)):    # t = 0 is before visibility: its 20 wiggles are noise
        r = 1 + 0.05 * np.cos(n * s)
        rows += [{"P": 256.0, "t": t, "s": si, "x": ri * np.sin(si), "y": -ri * np.cos(si),
                  "status": "contact", "t_last": 0.2, "contact_time": 0.2, "t_visible": 0.05}
                 for si, ri in zip(s, r)]
    (row,) = claims._claims_merge({"shapes_zoology": pd.DataFrame(rows)}, CFG)
    assert not row["holds"] and row["measured"].startswith("not reached")
    # and a run whose lobes go 6 -> 4 holds
    rows = [r_ for r_ in rows if r_["t"] < 0.2]
    r = 1 + 0.05 * np.cos(4 * s)
    rows += [{"P": 256.0, "t": 0.2, "s": si, "x": ri * np.sin(si), "y": -ri * np.cos(si),
              "status": "contact", "t_last": 0.2, "contact_time": 0.2, "t_visible": 0.05}
             for si, ri in zip(s, r)]
    (row,) = claims._claims_merge({"shapes_zoology": pd.DataFrame(rows)}, CFG)
    assert row["holds"] and row["measured"] == "lobes 6 -> 4"


def test_every_claim_row_says_why_its_tolerance(tmp_path):
    # the why_tolerance column is never empty and never cites an issue number
    df = pd.DataFrame([claims._claim("c", "eq:X", "1", "1", 0, claims.at_most(0, 1), key) for key in claims.WHY])
    assert (df["why_tolerance"].str.len() > 10).all()
    assert not df["why_tolerance"].str.contains("issue", case=False).any()
    text = Path(claims.__file__).read_text()
    assert "issue " not in text.lower().replace("issue_", "")
    # a misspelt key is an error, not its own spelling passed through as the reason
    with pytest.raises(KeyError):
        claims._claim("c", "eq:X", "1", "1", 0, claims.at_most(0, 1), "wel")


def test_growth_rate_fit_raises_when_least_squares_fails(monkeypatch):
    # least_squares stopped by a one-evaluation budget reports success = False: that is no measurement
    import scipy.optimize
    from scipy.optimize import least_squares as real

    # measure.growth imports it on first use, from scipy.optimize: patch it there
    monkeypatch.setattr(scipy.optimize, "least_squares", lambda *a, **k: real(*a, **{**k, "max_nfev": 1}))
    t = np.linspace(0, 2, 50)
    with pytest.raises(measure.FitError, match="did not converge"):
        measure.growth_rate_fit(t, 1e-3 * np.cosh(2.0 * t))
    # a FitError is a ValueError, so the tables turn it into nan like every other bad fit
    assert issubclass(measure.FitError, ValueError)


def _git(repo, *args):
    import subprocess
    return subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, text=True).stdout


def test_dirty_flag_looks_at_sources_only(tmp_path):
    repo = tmp_path / "repo"
    for d in ("src", "results", "figures"):
        (repo / d).mkdir(parents=True)
        (repo / d / "a.txt").write_text("0\n")
    _git(repo, "init", "-q")
    _git(repo, "-c", "user.email=a@b", "-c", "user.name=a", "add", ".")
    _git(repo, "-c", "user.email=a@b", "-c", "user.name=a", "commit", "-qm", "x")
    assert not io.git_commit(repo).endswith("-dirty")
    # a build rewrites results/ and figures/: still clean
    (repo / "results" / "a.txt").write_text("1\n")
    (repo / "figures" / "new.png").write_text("png\n")
    assert not io.git_commit(repo).endswith("-dirty")
    # a changed or a new source file is dirty
    (repo / "src" / "b.py").write_text("x = 1\n")
    assert io.git_commit(repo).endswith("-dirty")
    (repo / "src" / "b.py").unlink()
    (repo / "src" / "a.txt").write_text("2\n")
    assert io.git_commit(repo).endswith("-dirty")


@pytest.mark.parametrize("n", [2, 5, 11])
def test_crest_count_counts_the_bumps_of_a_folded_shape(n):
    # n crests: a cosine, sharply peaked crests with wide flat troughs, and a cosine with a ripple
    # of 4 % of the range (below the 10 % prominence, as node-scale wiggles are)
    s = np.linspace(0, 2 * np.pi, 1024, endpoint=False)
    for r in (1 + 0.05 * np.cos(n * s), 1 + 0.02 * np.exp(3 * np.cos(n * s)),
              1 + 0.05 * np.cos(n * s) + 0.002 * np.cos(37 * s)):
        assert measure.crest_count(r * np.sin(s), -r * np.cos(s)) == n


def test_crest_sign_is_explicit():
    # sharp outward bumps, wide flat troughs: 5 outward crests; the inward crests of the same shape
    # are the 5 trough centres, where -d peaks (d the radial deviation), half a spacing away
    n = 5
    s = np.linspace(0, 2 * np.pi, 1024, endpoint=False)
    r = 1 + 0.02 * np.exp(3 * np.cos(n * s))
    x, y = r * np.sin(s), -r * np.cos(s)
    assert measure.crest_count(x, y, sign=measure.OUTWARD) == measure.crest_count(x, y, sign=measure.INWARD) == n
    inward = measure.crest_positions(measure.radial_deviation(x, y), 0.1, measure.INWARD)
    outward = measure.crest_positions(measure.radial_deviation(x, y), 0.1, measure.OUTWARD)
    # cos(n s) peaks at s = 2 pi k / n, its troughs at (2k + 1) pi / n: exact to the parabola's error
    assert np.max(np.abs(outward - 2 * np.pi * np.arange(n) / n)) < 1e-3
    assert np.max(np.abs(inward - (2 * np.arange(n) + 1) * np.pi / n)) < 1e-3
    with pytest.raises(ValueError):
        measure.crest_nodes(r, 0.5, 0.1)


def test_length_table_holds_a_shared_run_once(tmp_path):
    # the plan lists the P = 128, N = 256 run in both panels of Fig. 10: its samples appear once
    spec, path = wna_run(tmp_path, N=64)
    runs = runfiles.load_runs([spec, spec], [path, path])
    df = tables.tabulate_length(runs, CFG)["length_error"]
    assert len(df) == len(io.load_run(path).t)
    assert not df.duplicated(["run", "t"]).any()


def test_known_commit_stamps_without_git(tmp_path):
    # pipeline.simulate_batch reads the commit once per job (stamp.known_commit): inside the block
    # provenance() records that commit, outside it git is asked again (an explicit cwd always is)
    from ringbuckle import stamp
    outside = stamp.git_commit()
    with stamp.known_commit("abc123"):
        assert stamp.provenance()["git_commit"] == "abc123"
        assert stamp.git_commit(tmp_path) == "unknown"        # not a repository: git asked
    assert stamp.git_commit() == outside


def test_the_lazy_builder_map_is_every_modules_builders():
    """rules.BUILDER_OF (which module a tabulate job imports) against the modules' own TABLE_BUILDERS:
    a builder added to a module and not to the map (or moved) fails here, not in a build."""
    import importlib

    found = {}
    for name in rules.BUILDER_MODULES:
        for rule in importlib.import_module(f"ringbuckle.analysis.{name}").TABLE_BUILDERS:
            assert rule not in found, f"{rule} built by two modules"
            found[rule] = name
    assert found == rules.BUILDER_OF
    catalog = {r.rule for r in pipeline.TABLE_RULES + pipeline.OPT_IN_TABLE_RULES}
    # every catalog rule is built here, by pipeline.tabulate's own rules, or is the claims
    from ringbuckle.pipeline import tabulate
    assert catalog <= set(rules.BUILDER_OF) | set(tabulate.RULES) | {"tabulate_claims"}
    with pytest.raises(ValueError, match="no table builder"):
        rules.builder("tabulate_nothing")


def test_a_tabulate_job_imports_only_its_own_builder_module():
    """The point of the lazy map: the growth table's job does not import the loading-rate study,
    the claims or numba (a fresh interpreter, so the test sees imports, not this process's)."""
    import subprocess
    import sys

    code = ("import sys; from ringbuckle.analysis import rules; rules.builder('tabulate_growth'); "
            "print(' '.join(m for m in ('ringbuckle.analysis.loading_rate', 'ringbuckle.analysis.claims', "
            "'ringbuckle.analysis.coarsening') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
