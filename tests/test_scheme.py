"""The non-dissipative scheme (integrate.trapezoidal) against BDF2 and classic results."""

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import interrupt_and_resume
from ringbuckle.analysis import measure
from ringbuckle.analysis import long_time as lt
from ringbuckle.theory import linear
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.io import load_run
from ringbuckle.model.energy import circle_energy
from ringbuckle.pipeline.plan import run_id, simulate_argv

PY = sys.executable
FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam", "kinetic", "bending", "area", "energy")


def free(n, scheme, dt, periods, nodes=32, alpha0=0.01, pressure=0.0):
    p = RunParams(pressure=pressure, nodes=nodes, dt=dt, t_end=periods * 2 * math.pi / float(linear.frequency(n, 0.0)),
                  init="mode", mode=n, alpha0=alpha0, scheme=scheme)
    r = simulate(p, progress=False)
    return r, measure.signed_amplitude(r.x, r.y, r.s, n)


# -- bad input ----------------------------------------------------------------------------

def cli(*args):
    return subprocess.run([PY, "-m", "ringbuckle", *args], capture_output=True, text=True)


def test_unknown_scheme_is_one_line_exit_2(tmp_path):
    p = cli("simulate", "--pressure", "1", "--t-end", "0.1", "--scheme", "rk4", "--out", str(tmp_path / "r.npz"))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "scheme" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "r.npz").exists()


def test_scheme_with_resume_is_one_line_exit_2(tmp_path):
    p = cli("simulate", "--resume", str(tmp_path / "r.npz"), "--scheme", "nondissipative")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "cannot be combined with --scheme" in p.stderr


def test_run_id_and_argv_name_the_scheme_only_when_not_bdf2():
    spec = {"init": "mode", "pressure": 3.1, "nodes": 128, "dt": 5e-3, "t_end": 10.0, "eps": None,
            "seed": None, "mode": 2, "alpha0": 0.01, "save_every": 10, "start": "consistent"}
    old = run_id(spec)                                    # a spec from before schemes existed
    assert run_id({**spec, "scheme": "bdf2"}) == old
    assert run_id({**spec, "scheme": "nondissipative"}) == old + "_nondissipative"
    assert "--scheme" not in simulate_argv({**spec, "scheme": "bdf2"}, {})
    argv = simulate_argv({**spec, "scheme": "nondissipative"}, {})
    assert argv[argv.index("--scheme") + 1] == "nondissipative"


def test_long_time_plan_group_runs_each_case_with_each_scheme():
    import importlib
    from pathlib import Path

    import yaml

    from ringbuckle.theory import linear, wna

    plan_mod = importlib.import_module("ringbuckle.pipeline.plan")
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow/config/paper.yaml").read_text())
    items = plan_mod.plan(cfg)["long_time"]
    c = cfg["long_time"]
    assert len(items) == len(c["schemes"]) * (len(c["cases"]) + 1)        # + the N check case
    assert len({rid for rid, _ in items}) == len(items)
    for rid, spec in items:
        n, P = spec["mode"], spec["pressure"]
        T = wna.period_rescaled(wna.mu_tilde(n, P, c["alpha0"])) / math.sqrt(linear.sigma2(n, P))
        assert spec["t_end"] == pytest.approx(c["orbits"] * T)            # orbits x T~/sigma (eq:ampEq)
        assert rid.endswith("_nondissipative") == (spec["scheme"] == "nondissipative")


# -- constraints, order ---------------------------------------------------------------------

def test_length_exact_and_recorded_in_meta():
    # App. A: |l - 2 pi| / 2 pi < 1e-12 at every level (constraints eq:a-eq:c solved at each level)
    p = RunParams(pressure=8.7, nodes=64, dt=5e-3, t_end=2.0, init="mode", mode=3, alpha0=0.01,
                  scheme="nondissipative", save_every=4)
    r = simulate(p, progress=False)
    assert r.status == "completed"
    assert np.max(measure.length_error(r.x, r.y)) < 1e-12
    assert r.meta["scheme"] == "nondissipative" and r.meta["params"]["scheme"] == "nondissipative"


def test_second_order_self_convergence(scheme="nondissipative"):
    # growing mode 2 at P = 3.5 to t = 3 (alpha from 0.01 to ~0.1), N = 64: the error of the final
    # positions against dt = 1/800 must fall by 4 per halving; 3.5 - 4.5 allows for the O(dt^3)
    # terms and the reference's own error (1/64 of the finest)
    def final(dt):
        p = RunParams(pressure=3.5, nodes=64, dt=dt, t_end=3.0, init="mode", mode=2, alpha0=0.01,
                      scheme=scheme)
        r = simulate(p, progress=False)
        assert r.t[-1] == pytest.approx(3.0)
        return np.concatenate([r.x[-1], r.y[-1]])
    ref = final(0.00125)
    e = [np.max(np.abs(final(dt) - ref)) for dt in (0.04, 0.02, 0.01)]
    assert 3.5 < e[0] / e[1] < 4.5 and 3.5 < e[1] / e[2] < 4.5, e


# -- free vibration ------------------------------------------------------------------------

def test_hoppe_frequency():
    # omega_n = n (n^2 - 1) / sqrt(n^2 + 1) (eq:Sigma at P = 0); N = 128: the box scheme's O(ds^2)
    # frequency error is +0.11 % (n = 2) / +0.25 % (n = 3) (benchmarks/long_time.py); 0.4 % bounds both
    # and is 10x below the spacing of neighbouring modes' frequencies
    for n in (2, 3):
        r, a = free(n, "nondissipative", 1e-2, 3, nodes=128)
        assert abs(measure.frequency(r.t, a) / float(linear.frequency(n, 0.0)) - 1) < 4e-3


def test_frequency_error_falls_as_dt_squared_and_matches_the_trapezoidal_phase_lag():
    # theory: the trapezoidal rule has |zeta| = 1 and arg zeta = 2 arctan(omega dt / 2), a relative
    # frequency error -(omega dt)^2/12; slope 2 +- 0.15, and within 10 % of the theory at the largest dt
    dts = (0.08, 0.04, 0.02)
    w = []
    for dt in dts + (0.005,):
        r, a = free(2, "nondissipative", dt, 4)
        w.append(measure.frequency(r.t, a))
    ref = w[-1]
    err = np.abs(np.array(w[:-1]) - ref)
    slope = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert abs(slope - 2) < 0.15, slope
    theory = 1 - lt.trapezoidal_frequency_ratio(ref, dts[0])
    assert (ref - w[0]) / ref == pytest.approx(theory, rel=0.10)


def test_bdf2_damps_as_its_characteristic_roots_say_and_the_new_scheme_does_not():
    # BDF2 applied twice to x'' = -w^2 x: |zeta|^(steps per period) - 1 (bdf2_damping). At dt = 0.02,
    # mode 2, 10 periods, the measured loss must be within 10 % of it (the peak fit is ~1e-7 accurate,
    # the loss ~ 2.4e-4 per period); the trapezoidal rule's must be below 1 % of BDF2's
    dt = 0.02
    r, a = free(2, "bdf2", dt, 10)
    om = measure.frequency(r.t, a)
    loss = measure.amplitude_change(r.t, a, om)
    assert loss == pytest.approx(lt.bdf2_damping(om, dt), rel=0.10)
    r2, a2 = free(2, "nondissipative", dt, 10)
    assert abs(measure.amplitude_change(r2.t, a2, measure.frequency(r2.t, a2))) < 1e-2 * abs(loss)


def test_energy_conservation_bound_vs_bdf2():
    # E - E_circle: BDF2 loses 2 x its amplitude loss per period; the trapezoidal rule conserves the
    # box scheme's energy (model.energy) up to O((omega dt)^2 alpha^2) nonlinear terms: over 10
    # periods at dt = 0.02 it must stay within 1e-4 of E_osc(0) (BDF2 loses ~5e-3 of it)
    dt = 0.02
    out = {}
    for scheme in ("bdf2", "nondissipative"):
        r, _ = free(2, scheme, dt, 10)
        e = r.energy - circle_energy(32, 0.0)
        out[scheme] = (np.max(np.abs(e - e[0])) / e[0], (e[-1] - e[0]) / e[0])
    assert out["nondissipative"][0] < 1e-4, out
    assert out["bdf2"][1] < -2e-3, out


@pytest.mark.slow
def test_100_periods_energy_within_1e4():
    # free vibration of mode 2, N = 128, alpha0 = 0.01, dt = 5e-3, 100 periods: E - E_circle
    # within +-1e-4 of its initial value (it is 1.4e-3; measured deviation ~1e-10)
    r, a = free(2, "nondissipative", 5e-3, 100, nodes=128)
    e = r.energy - circle_energy(128, 0.0)
    assert np.max(np.abs(e - e[0])) < 1e-4
    assert abs(measure.amplitude_change(r.t, a, measure.frequency(r.t, a))) < 1e-7   # BDF2: -3.8e-6


# -- resume, contact -----------------------------------------------------------------------

def test_resume_is_bit_identical(tmp_path, monkeypatch):
    p = RunParams(pressure=8.7, nodes=32, dt=2e-3, t_end=1.0, init="mode", mode=3, alpha0=0.01,
                  save_every=7, scheme="nondissipative", checkpoint_seconds=1e9)
    part = tmp_path / "part.npz"
    ref, cut, done = interrupt_and_resume(p, 201, part, monkeypatch)
    assert ref.status == "completed"
    assert cut.status == "interrupted" and cut.meta["steps_done"] == 201
    assert done.status == "completed"
    assert np.array_equal(done.t, ref.t)
    for k in FIELDS:
        # the trapezoidal history (x, v, a), the predictor states and the Jacobian base point are
        # restored: the continuation is the same computation, bit for bit
        assert np.array_equal(getattr(done, k), getattr(ref, k)), k
    assert done.meta["newton"]["steps"] == ref.meta["newton"]["steps"]
    assert load_run(part).meta["scheme"] == "nondissipative"


def test_self_contact_detected_with_the_new_scheme():
    # P = 128 from a noisy circle: contact near t = 0.2-0.3 (Fig. 10a); with the small noise eps = 1e-4
    # (the undamped scheme fails on the rough eps = 5e-3 start, see the module docstring) the new
    # scheme must stop at contact within 2 % of BDF2's time (both second order at dt = 1e-3)
    times = {}
    for scheme in ("bdf2", "nondissipative"):
        r = simulate(RunParams(pressure=128.0, nodes=128, dt=1e-3, t_end=1.0, eps=1e-4, seed=0,
                               save_every=10, scheme=scheme), progress=False)
        assert r.status == "contact", (scheme, r.meta["message"])
        assert r.t[-1] == pytest.approx(r.meta["contact_time"])
        times[scheme] = r.meta["contact_time"]
    assert 0.1 < times["nondissipative"] < 0.4
    assert times["nondissipative"] == pytest.approx(times["bdf2"], rel=0.02)
