"""A pressure ramped over tau, wired through run control (RunParams, CLI, plan, meta)."""

import math
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from ringbuckle.analysis import measure
from ringbuckle.integrate import run as run_mod
from ringbuckle.integrate.run import RunParams, resume, simulate
from ringbuckle.io import load_run
from ringbuckle.model.initial import rest_force
from ringbuckle.pipeline.plan import SPEC_KEYS, noise_spec, run_id, simulate_argv
from ringbuckle.theory.ramp import ramp_growth

PY = sys.executable
FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")


def cli(*args):
    return subprocess.run([PY, "-m", "ringbuckle", *args], capture_output=True, text=True)


def test_tiny_ramp_reproduces_the_sudden_load():
    # tau << dt: P(t) = P_f at every time level the stepper evaluates (t = j dt >= dt > tau), so
    # the trajectory must be the sudden-load computation bit for bit; only the reported t = 0
    # force differs (the ring at rest under P(0) = 0 instead of P_f).
    kw = dict(pressure=32.0, nodes=32, dt=1e-3, t_end=0.05, seed=3, save_every=5)
    sudden = simulate(RunParams(**kw), progress=False)
    ramp = simulate(RunParams(**kw, ramp_time=1e-9), progress=False)
    assert sudden.meta["load"] == {"kind": "constant", "pressure": 32.0}
    assert ramp.meta["load"] == {"kind": "ramp", "pressure": 32.0, "ramp_time": 1e-9}
    assert np.array_equal(ramp.t, sudden.t)
    for k in FIELDS:
        assert np.array_equal(getattr(ramp, k)[1:], getattr(sudden, k)[1:]), k
    for k in ("x", "y", "theta", "kappa"):
        assert np.array_equal(getattr(ramp, k)[0], getattr(sudden, k)[0]), k


def test_t0_force_is_the_rest_force_under_P0():
    # independent reference: initial.rest_force of the t = 0 shape with P = 0 (the ramp's P(0));
    # a circle at rest under P = 0 carries F = 0 up to the noise's bending terms (O(eps)), not -P t.
    r = simulate(RunParams(pressure=32.0, nodes=32, t_end=0.002, ramp_time=0.5), progress=False)
    fx, fy = rest_force(r.theta[0], r.kappa[0], 0.0)
    assert np.array_equal(r.Fx[0], fx) and np.array_equal(r.Fy[0], fy)
    fx32, _ = rest_force(r.theta[0], r.kappa[0], 32.0)
    assert np.abs(r.Fx[0]).max() < 0.1 * np.abs(fx32).max()


def _sine_amplitude(r, n):
    """Signed amplitude of sin(ns) in u (eqn:AlphaNum's sine integral; the WNA seed is a sine mode)."""
    u, _ = measure.displacements(r.x, r.y, r.s)
    return (r.s[1] - r.s[0]) * np.sum(u * np.sin(n * r.s), axis=-1) / np.pi


@pytest.mark.slow
def test_seeded_mode_follows_the_linear_ramp_theory():
    # Mode 3 seeded with alpha0 = 1e-5 under P(t) = 20 min(t, 1): it oscillates (P < p_3 = 8 until
    # t = 0.4, G changes sign at t = 0.23), then grows; by t = 1.3 G = -583, alpha ~ 6e-3, so the
    # nonlinear corrections (relative O(alpha^2) ~ 1e-5) are far below the discretisation error.
    # Reference: the exact Airy solution theory.ramp.ramp_growth. Measured error (max over t of
    # |a - a0 G| / max|a0 G|): 0.0144 at N = 64, 0.0033 at N = 128, the same at dt = 5e-4 (the
    # error is spatial: the discrete dispersion relation differs from eq:Sigma by O(ds^2)).
    P, n, tau, a0 = 20.0, 3, 1.0, 1e-5
    err = {}
    for N in (64, 128):
        r = simulate(RunParams(pressure=P, nodes=N, dt=1e-3, t_end=1.3, init="mode", mode=n, alpha0=a0,
                               save_every=10, ramp_time=tau), progress=False)
        a = _sine_amplitude(r, n)
        G = ramp_growth([n], r.t, P, tau)[:, 0]
        assert abs(G[-1]) > 500                      # the test covers real growth, past the sign change
        err[N] = np.abs(a - a[0] * G).max() / np.abs(a[0] * G).max()
    # second order in ds: halving ds divides the error by ~4 (measured 4.4); bracket [3, 6]
    assert 3.0 < err[64] / err[128] < 6.0
    # 1.5 x the measured N = 128 error (rounding of the measure, a shared-machine-independent number)
    assert err[128] < 5e-3


def test_resume_with_a_ramp_is_bit_identical(tmp_path, monkeypatch):
    kw = dict(pressure=32.0, nodes=32, dt=1e-3, t_end=0.12, seed=1, save_every=7, ramp_time=0.1)
    ref = simulate(RunParams(**kw), progress=False)
    cut_at = 40                                    # mid-ramp: P = 0.4 P_f at the cut
    update = run_mod.ProgressBar.update

    def interrupt(self, done, t):
        if done == cut_at:
            os.kill(os.getpid(), signal.SIGINT)    # the run's own handler: stop after this step
        return update(self, done, t)

    monkeypatch.setattr(run_mod.ProgressBar, "update", interrupt)
    part = tmp_path / "part.npz"
    cut = simulate(RunParams(**kw), out=part, progress=False)
    assert cut.status == "interrupted" and cut.meta["steps_done"] == cut_at
    monkeypatch.setattr(run_mod.ProgressBar, "update", update)
    resumed = resume(part, progress=False)
    assert resumed.status == ref.status == "completed"
    assert resumed.meta["load"] == ref.meta["load"]
    assert np.array_equal(resumed.t, ref.t)
    for k in FIELDS:
        assert np.array_equal(getattr(resumed, k), getattr(ref, k)), k
    assert load_run(part).meta["params"]["ramp_time"] == 0.1


def test_ramp_longer_than_the_run_is_allowed_and_said():
    r = simulate(RunParams(pressure=32.0, nodes=32, t_end=0.01, ramp_time=1.0), progress=False)
    assert r.status == "completed"
    (w,) = r.meta["warnings"]
    assert "ramp_time" in w and "0.32" in w         # P(t_end) = 32 * 0.01 / 1
    assert not simulate(RunParams(pressure=32.0, nodes=32, t_end=0.01, ramp_time=0.005),
                        progress=False).meta["warnings"]


@pytest.mark.parametrize("value", ["-1", "nan", "inf", "-inf"])
def test_bad_ramp_time_is_one_line_exit_2(tmp_path, value):
    p = cli("simulate", "--pressure", "8", "--t-end", "1", f"--ramp-time={value}", "--out", str(tmp_path / "r.npz"))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert "ramp" in lines[0]
    assert not (tmp_path / "r.npz").exists()


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_bad_ramp_time_in_params(value):
    with pytest.raises(ValueError, match="ramp_time"):
        RunParams(pressure=8.0, ramp_time=value).validate()


def test_cli_ramp_time_reaches_the_run(tmp_path):
    out = tmp_path / "r.npz"
    p = cli("simulate", "--pressure", "32", "--nodes", "32", "--t-end", "0.005", "--ramp-time", "0.25",
            "--quiet", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert load_run(out).meta["load"] == {"kind": "ramp", "pressure": 32.0, "ramp_time": 0.25}


def test_run_id_and_argv_carry_the_ramp_only_when_positive():
    cfg = {"solver": {"start": "consistent"}, "resolution": {"nodes": 64, "dt": 1e-3}, "noise": {"eps": 5e-3}}
    sudden = noise_spec(cfg, 32.0, 0, sigma_t_end=None, snapshots=10, t_end=0.5)
    ramp = {**sudden, "ramp_time": 0.25}
    # the sudden-load id is the one every existing run file carries (no ramp part)
    assert run_id(sudden) == "noise_P32_N64_dt0.001_T0.5_eps0.005_seed0_k50_consistent"
    assert run_id(ramp) == run_id(sudden) + "_ramp0.25"
    assert "--ramp-time" not in simulate_argv(sudden, {})
    argv = simulate_argv(ramp, {})
    assert argv[argv.index("--ramp-time") + 1] == "0.25"
    assert set(SPEC_KEYS) == set(sudden)


@pytest.mark.slow
def test_units_prints_the_sudden_load_time():
    # reference: t_load = x_c t* / sigma_max (analysis.ramp.sudden_load_time_seconds) with x_c the
    # crossover of the ramp theory; in seconds, x_c = t_load * (growth rate in 1/s), which must be
    # the dimensionless crossover recomputed here, and the two definitions ordered first <= last.
    import json

    from ringbuckle.analysis.ramp import TAU_SIGMA_GRID, crossover

    args = ["units", "--youngs", "42e3", "--density", "1000", "--radius", "0.024", "--section", "square",
            "--thickness", "1e-3", "--tension", "0.0265"]
    p = cli(*args, "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for w in ("first", "last"):
        x = crossover(d["P"], nodes=128, seeds=range(8), grid=TAU_SIGMA_GRID, which=w)
        assert d[f"sudden_load_time_{w}"] * d["sigma_max_per_s"] == pytest.approx(x, rel=1e-9)
    assert 0 < d["sudden_load_time_first"] <= d["sudden_load_time_last"]
    text = cli(*args).stdout
    assert f"{1e3 * d['sudden_load_time_first']:.3g} ms" in text
