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
from ringbuckle.analysis import diagnostics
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
    assert diagnostics.area(R * np.sin(s), -R * np.cos(s)) == pytest.approx(runfiles.circle_area(N), rel=1e-13)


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
    # solver.rtol (issue 10) is a solver setting, not a claim tolerance: match whole keys
    assert "claim" not in text and not re.search(r"(?<![a-z])tol:", text) and "tolerances" not in text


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
