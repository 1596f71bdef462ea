"""Newton's tolerance rule of error-controlled runs (integrate.newton): cost, accuracy, the constraint."""

import numpy as np
import pytest

from ringbuckle.analysis import measure as dg
from ringbuckle.integrate import _kernels, newton
from ringbuckle.integrate.bdf2 import BDF2Stepper
from ringbuckle.integrate.control import ErrorControl
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.model.initial import initial_state
from ringbuckle.model.physics import DiscreteRing

GROWTH = dict(pressure=8.7, nodes=256, init="mode", mode=3, alpha0=1e-4, rtol=1e-5, save_dt=0.01, t_end=2.0)
NOISE = dict(pressure=32.0, nodes=128, seed=1, eps=5e-3, rtol=1e-2, save_dt=0.01, t_end=0.3)


def run(spec, rule=True, compiled=None, monkeypatch=None):
    monkeypatch.setattr(newton, "TOLERANCE_RULE", rule)
    if compiled is not None:
        monkeypatch.setenv("RINGBUCKLE_NO_NUMBA", "0" if compiled else "1")
    return simulate(RunParams(**spec), progress=False)


def test_growth_case_costs_two_iterations_and_keeps_sigma(monkeypatch):
    floor = run(GROWTH, False, monkeypatch=monkeypatch)
    tol = run(GROWTH, True, monkeypatch=monkeypatch)
    nf, nt = floor.meta["newton"], tol.meta["newton"]
    # the target: <= 2 iterations per step in the growth case (one update after the
    # guess); the start-up steps (BDF1, then the first BDF2 step) may take 3: 1 % margin
    assert nt["mean_iterations"] <= 2.0 * 1.01
    assert nt["mean_iterations"] < 0.75 * nf["mean_iterations"]   # the floor rule takes ~3
    assert nt["factorizations"] < nf["factorizations"]            # the LU kept over h changes
    assert nt["tolerance_stops"] > 0 and "tolerance_stops" not in nf
    # the physics at the run's tolerance: sigma (cosh fit of alpha_num, as tabulate_growth)
    # and alpha(t) within rtol of the floor rule's run (same steps: both land on 0.01)
    a_f = dg.alpha_num(floor.x, floor.y, floor.s, 3)
    a_t = dg.alpha_num(tol.x, tol.y, tol.s, 3)
    assert np.array_equal(floor.t, tol.t)
    assert np.max(np.abs(a_t / a_f - 1.0)) <= GROWTH["rtol"]
    s_f, s_t = dg.growth_rate_fit(floor.t, a_f), dg.growth_rate_fit(tol.t, a_t)
    assert abs(s_t / s_f - 1.0) <= GROWTH["rtol"]


def test_noise_run_keeps_the_length_exact(monkeypatch):
    floor = run(NOISE, False, monkeypatch=monkeypatch)
    r = run(NOISE, True, monkeypatch=monkeypatch)
    nw = r.meta["newton"]
    assert nw["tolerance_stops"] > 0.9 * nw["steps"]       # the rule, not the floor, stopped Newton
    # the floor rule takes ~6 iterations per step here, the tolerance rule < 3 (2.4-2.7 over the
    # pipeline's whole noise runs at N = 256, benchmarks/newton.py; this early, noisy phase more)
    assert nw["mean_iterations"] < 0.5 * floor.meta["newton"]["mean_iterations"]
    assert np.max(dg.length_error(floor.x, floor.y)) < 1e-13
    # App. A's bound on the inextensibility, |l - 2 pi| / 2 pi < 1e-12 (eq:elltj); the projection
    # makes it rounding (~1e-15 for 128 segments summed)
    assert np.max(dg.length_error(r.x, r.y)) < 1e-13


def _one_step_state(P=32.0, N=128, steps=30, rtol=1e-2):
    ring = DiscreteRing(N, P)
    st = BDF2Stepper(ring, initial_state(ring, "noise", eps=5e-3, seed=2), 1e-3)
    ctl = ErrorControl(N, P, rtol)
    for k in range(steps):
        st.step_adaptive((k + 1) * 1e-3, ctl)
    return st, ctl


def test_one_step_iteration_error_is_below_kappa_times_the_tolerance(monkeypatch):
    st, ctl = _one_step_state()
    h = 1e-3
    a_coef, hx, hy = st._coefficients(h)
    guess = st._predict(h)
    P = st.ring.pressure
    # the reference: the same step solved to the rounding floor with a fresh factorisation
    ref = newton.BandedNewton(st.ring)
    ok, z_ref, _, _ = ref.solve_step(guess.copy(), a_coef, hx, hy, P)
    assert ok
    nw = newton.BandedNewton(st.ring)
    nw.tolerance = ctl.norm
    bound = nw.position_tolerance(guess)
    ok, z, nit, _ = nw.solve_step(guess.copy(), a_coef, hx, hy, P)
    assert ok and nw.stats.tolerance_stops == 1
    d = z[:2] - z_ref[:2]
    rms = np.sqrt(0.5 * np.mean(d[0] ** 2 + d[1] ** 2))
    # the rule's promise: iteration error (estimated eta |dx|) <= kappa (atol + rtol A); the
    # projection moves the nodes by the length defects, a part of that error: factor 2
    assert rms <= 2.0 * bound
    assert rms > 0.0           # it did stop short of the floor
    seg = np.hypot(np.roll(z[0], -1) - z[0], np.roll(z[1], -1) - z[1])
    assert np.max(np.abs(seg / st.ring.ds - 1.0)) < 1e-13


@pytest.mark.parametrize("amp", [1e-4, 1e-8])
def test_projection_restores_the_length_and_moves_nodes_by_the_defect(amp, rng):
    ring = DiscreteRing(128, 8.0)
    z = initial_state(ring, "noise", eps=5e-3, seed=0)
    zz = z.copy()
    zz[:2] += amp * rng.standard_normal((2, ring.nodes))
    zp = newton.project_length(zz, ring.ds)
    seg = np.hypot(np.roll(zp[0], -1) - zp[0], np.roll(zp[1], -1) - zp[1])
    # every segment of length ds (rounding of a hypot: a few ulp) and the ring closed
    assert np.max(np.abs(seg / ring.ds - 1.0)) < 1e-13
    assert abs(dg.length_error(zp[0][None], zp[1][None])[0]) < 1e-14
    # the nodes move by the length defects: the same order as the perturbation (random
    # defects summed along the ring: sqrt(N) ~ 11 times one, measured 2.4x the amplitude)
    assert np.max(np.abs(zp[:2] - zz[:2])) < 20 * amp
    assert np.array_equal(zp[2:], zz[2:])                                    # theta, kappa, F kept
    assert np.allclose(zp[:2].mean(axis=1), zz[:2].mean(axis=1), rtol=0, atol=1e-15)
    if _kernels.AVAILABLE:
        out = np.empty_like(zz)
        _kernels.project_length(zz, ring.ds, newton.PROJECT_MAXITER, newton.PROJECT_CLOSURE, out)
        assert np.max(np.abs(out - zp)) < 1e-14                     # same algorithm, other sum order


def test_fixed_steps_stop_at_a_fraction_of_their_own_local_error(monkeypatch):
    # fixed steps: Newton stops at STEP_KAPPA (1 %) of the last step's local error (control.StepError).
    # Reference: the run's own time-discretisation error, the floor-rule run at dt against dt/2
    # (about 3/4 of the dt run's error, BDF2 being second order)
    spec = dict(pressure=32.0, nodes=64, dt=1e-3, t_end=0.3, seed=1, save_every=10)
    rule = run(spec, True, monkeypatch=monkeypatch)
    floor = run(spec, False, monkeypatch=monkeypatch)
    half = run({**spec, "dt": 5e-4, "save_every": 20}, False, monkeypatch=monkeypatch)
    nr, nf = rule.meta["newton"], floor.meta["newton"]
    assert "tolerance_stops" not in nf                       # the floor rule: as before
    assert nr["tolerance_stops"] >= nr["steps"] - 3          # all but the start-up steps
    # the cost: fewer iterations (measured 4.1 against 5.2) and a factorisation only when the
    # positions contract slowly (48 against 301 for 300 steps)
    assert nr["iterations"] < 0.85 * nf["iterations"]
    assert nr["factorizations"] < 0.3 * nf["factorizations"]
    assert np.array_equal(rule.t, floor.t) and np.array_equal(floor.t, half.t)
    d_rule = np.max(np.abs(rule.x - floor.x), axis=1)[2:]
    d_dt = np.max(np.abs(floor.x - half.x), axis=1)[2:]
    # per frame the rule moves the positions by at most 5 % of what halving dt does (measured
    # 0.1-2.3 %, growing with the unstable modes the iteration error seeds: margin 2)
    assert np.all(d_rule <= 0.05 * d_dt)
    # App. A's bound on the inextensibility (eq:elltj), kept by the projection after each stop
    assert np.max(dg.length_error(rule.x, rule.y)) < 1e-13


@pytest.mark.parametrize("spec", [
    # the trapezoidal rule (nondissipative) has no error estimate
    dict(pressure=32.0, nodes=64, dt=1e-3, t_end=0.05, seed=1, scheme="nondissipative"),
    # a seeded orbit: BDF2's amplitude loss per step is O(h^4), below its local error (run._stepper)
    dict(pressure=3.25, nodes=64, dt=1e-2, t_end=0.5, init="mode", mode=2, alpha0=0.01),
])
def test_other_fixed_step_runs_keep_the_floor_rule(spec, monkeypatch):
    a = run(spec, True, monkeypatch=monkeypatch)
    b = run(spec, False, monkeypatch=monkeypatch)
    assert "tolerance_stops" not in a.meta["newton"]
    assert a.meta["newton"] == b.meta["newton"]
    for f in ("x", "y", "theta", "kappa", "Fx", "Fy"):
        assert np.array_equal(getattr(a, f), getattr(b, f))


@pytest.mark.skipif(not _kernels.AVAILABLE, reason="needs numba")
def test_compiled_and_python_paths_agree_under_the_tolerance_rule(monkeypatch):
    spec = {**GROWTH, "nodes": 64, "t_end": 0.5}
    a = run(spec, True, compiled=True, monkeypatch=monkeypatch)
    b = run(spec, True, compiled=False, monkeypatch=monkeypatch)
    assert a.meta["newton"]["steps"] == b.meta["newton"]["steps"]
    # the RMS of an update is summed in another order, so a stop can come one update apart;
    # each path is within the Newton tolerance kappa (atol + rtol A) of the exact step
    # (measured 4.6e-13 against a bound of 2 x 2.2e-12 at the last frame)
    norm = ErrorControl(spec["nodes"], spec["pressure"], spec["rtol"]).norm
    tol = newton.newton_kappa(spec["rtol"]) * np.array([norm.scale(np.array([x, y])) for x, y in zip(a.x, a.y)])
    assert np.all(np.max(np.abs(a.x - b.x), axis=1) <= 2 * tol)
