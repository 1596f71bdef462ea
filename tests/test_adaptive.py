"""Error-controlled variable-step BDF2 and the retry after a Newton failure."""

import copy
import math

import numpy as np
import pytest
from conftest import StopAfter

from ringbuckle import pipeline
from ringbuckle.analysis import measure as dg
from ringbuckle.cli import main as cli_main
from ringbuckle.integrate import base, control, run as run_mod
from ringbuckle.integrate.newton import BandedNewton
from ringbuckle.integrate.run import RunParams, resume, simulate
from ringbuckle.io import load_run

FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")
BOUND = 1.0 + math.sqrt(2.0)       # zero-stability bound of variable-step BDF2 (Grigorieff)
NOISE = dict(pressure=32.0, nodes=64, dt=1e-3, t_end=0.15, eps=5e-3, seed=3, save_every=10)


def sim(**kw):
    return simulate(RunParams(**kw), progress=False)


@pytest.fixture
def step_sizes(monkeypatch):
    """Every accepted step size, logged independently of the stepper's own StepLog."""
    from ringbuckle.integrate.bdf2 import BDF2Stepper

    hs = []
    orig = BDF2Stepper._accept

    def accept(self, z, h):
        hs.append(h)
        return orig(self, z, h)

    monkeypatch.setattr(BDF2Stepper, "_accept", accept)
    return hs


def ratios(hs):
    h = np.asarray(hs)
    return h[1:] / h[:-1]


# -- order -----------------------------------------------------------------------------

def test_variable_step_scheme_is_second_order():
    # N = 32 fixes the spatial error; self-convergence against rtol = 1e-10 isolates
    # the time error. Local error control gives h ~ rtol^(1/3) and a global error
    # ~ (number of steps) * rtol ~ rtol^(2/3) ~ h^2: slopes 2/3 in rtol and 2 in the
    # mean step t_end / steps. atol tiny so that rtol alone sets the tolerance.
    def alpha_end(rtol):
        r = sim(pressure=8.7, nodes=32, dt=1e-4, t_end=1.0, init="mode", mode=3, alpha0=1e-2,
                save_dt=1.0, rtol=rtol, atol=1e-16)
        return dg.alpha_num(r.x[-1], r.y[-1], r.s, 3), 1.0 / r.meta["steps"]["accepted"]

    ref, _ = alpha_end(1e-10)
    out = np.array([(rt, *alpha_end(rt)) for rt in (1e-6, 1e-7, 1e-8)])
    err = np.abs(out[:, 1] - ref)
    slope_rtol = np.polyfit(np.log(out[:, 0]), np.log(err), 1)[0]
    slope_h = np.polyfit(np.log(out[:, 2]), np.log(err), 1)[0]
    # margins: the step count is an integer and the first two (uncontrolled) steps and
    # the reference's own error (~rtol_ref^(2/3), 1/20 of the smallest error) bias the fit
    print(f"slopes: {slope_rtol:.3f} in rtol, {slope_h:.3f} in the mean step")
    assert 0.55 < slope_rtol < 0.8, slope_rtol
    assert 1.7 < slope_h < 2.5, slope_h


# -- the step-ratio bound and the meta ---------------------------------------------------

def test_step_ratio_bound_and_counts_over_a_noise_run(step_sizes, monkeypatch):
    rejected = []
    orig = base.TimeStepper._attempt

    def attempt(self, h, control_norm=None, **kw):
        ok, msg, err = orig(self, h, control_norm, **kw)
        if ok and err is not None and err > 1.0:
            rejected.append(h)
        return ok, msg, err

    monkeypatch.setattr(base.TimeStepper, "_attempt", attempt)
    r = sim(**NOISE, rtol=1e-3)
    st = r.meta["steps"]
    w = ratios(step_sizes)
    # the controller's own limit, or a step onto a save time (control: landing), with
    # rounding; inside 1 + sqrt(2)
    assert w.max() <= control.LAND_GROW * (1 + 1e-12) < BOUND
    assert st["accepted"] == len(step_sizes) == r.meta["newton"]["steps"]
    assert st["rejected"] == len(rejected) > 0            # the noise start makes it reject
    assert st["h_min"] == min(step_sizes) and st["h_max"] == max(step_sizes)
    # snapshots at the multiples of save_every * dt, reached by stepping onto them: the
    # very times of the fixed-step run (and its t_end)
    assert np.array_equal(r.t, sim(**NOISE).t)


def test_steps_reach_the_save_interval_instead_of_halving_for_good(step_sizes):
    """A smooth seeded run whose error allows more than the save interval S must settle at one
    step per frame. Reference: S itself. Landing alone (halve a step that would leave a sliver)
    kept it at S/2 for good, since from S/2 the controller's 1.5 reaches only 0.75 S (404 steps
    instead of 206 here before the landing step)."""
    S = 0.01
    r = sim(pressure=8.7, nodes=64, dt=1e-3, t_end=2.0, init="mode", mode=3, alpha0=1e-4, save_dt=S,
            rtol=1e-3)
    h = np.array(step_sizes)
    assert r.status == "completed"
    assert np.allclose(h[-50:], S, rtol=1e-9)               # one step per frame at the end
    assert len(h) < 1.2 * 2.0 / S                           # about t_end / S steps in all
    assert ratios(h).max() <= control.LAND_GROW * (1 + 1e-12) < BOUND


def test_fixed_steps_are_unchanged_by_the_new_options():
    # save_dt = save_every * dt is the same run, bit for bit (and the same steps)
    a = sim(**NOISE)
    b = sim(**{**NOISE, "save_every": 1, "save_dt": 0.01})
    for k in FIELDS:
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert a.meta["params_hash"] != b.meta["params_hash"]
    assert a.meta["steps"]["accepted"] == 150 and a.meta["steps"]["h_max"] == 1e-3


# -- Newton failure and the retry --------------------------------------------------------

def _fail_calls(monkeypatch, calls):
    """Make the Newton solves number ``calls`` (0-based) fail."""
    orig = BandedNewton.solve_step
    count = [0]

    def solve_step(self, z, *a):
        k = count[0]
        count[0] += 1
        if k in calls:
            return False, z, 1, "forced failure"
        return orig(self, z, *a)

    monkeypatch.setattr(BandedNewton, "solve_step", solve_step)


@pytest.mark.parametrize("calls", [{20}, {20, 21, 22}])
def test_forced_newton_failure_retries_and_grows_back_within_bound(monkeypatch, step_sizes, calls):
    ref = sim(**NOISE)
    del step_sizes[:]
    _fail_calls(monkeypatch, calls)
    r = sim(**NOISE)
    assert r.status == "completed"
    assert r.meta["newton"]["retries"] == len(calls) == r.meta["steps"]["newton_failures"]
    dt = NOISE["dt"]
    h = np.array(step_sizes)
    depth = len(calls)
    assert h.min() == dt / 2 ** depth                     # halved once per failure
    w = ratios(h)
    assert w.max() <= control.RETRY_GROW < BOUND          # was 2**depth before the bounded regrowth
    assert h[-1] == dt and np.sum(h < dt) <= 2 * depth + 2   # back to dt within a few steps
    # same snapshot times; a few steps of dt/2 change the run by less than halving
    # every step does (the whole run's time discretisation error, a brute-force bound)
    assert np.array_equal(r.t, ref.t)
    half = sim(**{**NOISE, "dt": dt / 2, "save_every": 2 * NOISE["save_every"]})
    assert np.max(np.abs(r.x - ref.x)) < np.max(np.abs(half.x - ref.x))


def test_forced_newton_failure_under_error_control(monkeypatch, step_sizes):
    _fail_calls(monkeypatch, {30})
    r = sim(**NOISE, rtol=1e-3)
    assert r.status == "completed" and r.meta["steps"]["newton_failures"] == 1
    assert ratios(step_sizes).max() <= control.LAND_GROW * (1 + 1e-12)


# -- determinism and resume --------------------------------------------------------------

def test_adaptive_resume_is_bit_identical(tmp_path, monkeypatch):
    kw = {**NOISE, "rtol": 1e-3}
    ref = sim(**kw)
    again = sim(**kw)
    for k in FIELDS:
        assert np.array_equal(getattr(ref, k), getattr(again, k)), k   # deterministic
    monkeypatch.setattr(run_mod, "_Interrupt", lambda: StopAfter(37))
    out = tmp_path / "cut.npz"
    cut = simulate(RunParams(**kw), out=out, progress=False)
    assert cut.status == "interrupted" and 0 < cut.meta["t_reached"] < kw["t_end"]
    monkeypatch.setattr(run_mod, "_Interrupt", lambda: StopAfter(10 ** 9))
    done = resume(out, progress=False)
    assert done.status == "completed"
    assert np.array_equal(done.t, ref.t)
    for k in FIELDS:
        assert np.array_equal(getattr(done, k), getattr(ref, k)), k
    assert done.meta["steps"] == ref.meta["steps"]
    assert load_run(out).meta["steps"] == ref.meta["steps"]


# -- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("extra,needle", [
    (["--rtol", "0"], "rtol"),
    (["--rtol", "-1e-3"], "rtol"),
    (["--rtol", "nan"], "finite"),
    (["--rtol", "1.5"], "rtol"),
    (["--rtol", "1e-3", "--dt-max", "1e-4"], "dt_max"),
    (["--rtol", "1e-3", "--start", "paper"], "start"),
    (["--atol", "1e-9"], "needs rtol"),
    (["--dt-max", "0.1"], "needs rtol"),
    (["--save-dt", "0.0015"], "multiple of dt"),
    (["--rtol", "1e-3", "--save-dt", "0"], "save_dt"),
])
def test_bad_adaptive_input_is_one_line_exit_2(tmp_path, capsys, extra, needle):
    args = ["simulate", "--pressure", "8", "--t-end", "0.1", "--out", str(tmp_path / "r.npz"), *extra]
    try:
        rc = cli_main(args)
    except SystemExit as exc:            # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert needle in err
    assert not (tmp_path / "r.npz").exists()


# -- the pipeline key --------------------------------------------------------------------

def test_pipeline_stepping_key_changes_ids_only_when_adaptive():
    import yaml
    from pathlib import Path

    smoke = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow/config/smoke.yaml").read_text())
    smoke["solver"]["stepping"] = "fixed"
    spec = pipeline.noise_spec(smoke, 32.0, 1, sigma_t_end=12, snapshots=10)
    assert "rtol" not in spec and "rtol" not in pipeline.run_id(spec)
    assert "--rtol" not in pipeline.simulate_argv(spec, smoke["solver"])
    cfg = copy.deepcopy(smoke)
    cfg["solver"]["stepping"] = "adaptive"
    cfg["solver"]["rtol"] = {"noise": 1e-3, "mode": 1e-6}
    spec2 = pipeline.noise_spec(cfg, 32.0, 1, sigma_t_end=12, snapshots=10)
    assert pipeline.run_id(spec2) == pipeline.run_id(spec) + "_rtol0.001"
    argv = pipeline.simulate_argv(spec2, cfg["solver"])
    assert argv[argv.index("--rtol") + 1] == "0.001"
    # the seeded runs take their own tolerance
    mode = pipeline.mode_spec(cfg, 8.7, 3, 0.01, 1.0, 10)
    assert mode["rtol"] == 1e-6


@pytest.mark.parametrize("dense_output", [True, False])
def test_adaptive_stepping_spares_the_studies_of_the_time_step(dense_output):
    """Fig. 10 (length error at given (N, dt)) and Fig. 11 (BDF2 against the trapezoidal rule at
    one dt) keep fixed steps; the noise runs saving every step (coarsening, loading rate, the
    high-P ensembles) interpolate their frames (``dense``) under ``solver.dense_output``, and
    keep fixed steps without it; the rest is error-controlled, landing on its frames."""
    import yaml
    from pathlib import Path

    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow/config/paper.yaml").read_text())
    cfg["solver"]["stepping"] = "adaptive"
    cfg["solver"]["dense_output"] = dense_output
    groups = pipeline.plan(cfg)
    seen = set()
    for name, items in groups.items():
        for rid, spec in items:
            every = spec["save_every"] == 1
            # verification: the checks of verification.csv, fixed steps by design (analysis.verification)
            fixed = (name in ("length", "long_time", "long_time_seed", "verification")
                     or (every and not (dense_output and spec["init"] == "noise")))
            assert (spec.get("rtol") is None) == fixed, rid
            assert bool(spec.get("dense")) == (not fixed and every), rid
            # the dense runs' steps are capped at solver.dense_dt_max (2) times their dt
            assert spec.get("dt_max") == (2.0 * spec["dt"] if spec.get("dense") else None), rid
            seen.add(bool(spec.get("dense")))
    assert seen == ({False, True} if dense_output else {False})


# -- the contact watch -------------------------------------------------------------------

def test_contact_watch_answers_as_a_sweep_every_step():
    # brute-force reference: in_contact on every state of a run that reaches contact
    from ringbuckle.integrate.bdf2 import BDF2Stepper
    from ringbuckle.model import contact
    from ringbuckle.model.initial import equilibrium_force, initial_state
    from ringbuckle.model.physics import DiscreteRing

    ring = DiscreteRing(64, 128.0)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=0)
    z0[4:] = equilibrium_force(z0[2], ring.pressure, ring.nodes)
    st = BDF2Stepper(ring, z0, 2e-3)
    watch = contact.ContactWatch()
    ref, got = [], []
    for _ in range(400):
        st.step()
        ref.append(contact.in_contact(st.z[0], st.z[1]))
        got.append(watch(st.z[0], st.z[1]))
        if ref[-1]:
            break
    assert ref[-1] and got == ref
    assert watch.sweeps < len(ref)                      # it did skip some sweeps


def test_adaptive_contact_time_is_resolved_to_dt():
    # a contact inside a long step is timed again with steps <= dt: both runs then
    # resolve the contact to one step dt, so they agree within two steps
    kw = dict(pressure=128.0, nodes=64, dt=1e-3, t_end=1.0, eps=5e-3, seed=0, save_every=10)
    fixed = sim(**kw)
    adaptive = sim(**kw, rtol=1e-2)
    assert fixed.status == adaptive.status == "contact"
    assert adaptive.meta["steps"]["contact_redone"] == 1
    assert adaptive.meta["steps"]["h_max"] > 2 * kw["dt"]       # the steps were long
    assert abs(adaptive.meta["contact_time"] - fixed.meta["contact_time"]) <= 2 * kw["dt"]
    assert adaptive.t[-1] == adaptive.meta["contact_time"]
