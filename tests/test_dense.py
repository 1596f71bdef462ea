"""Dense output of the error-controlled BDF2 (``--dense``): frames interpolated inside the steps."""

import numpy as np
import pytest
from conftest import StopAfter

from ringbuckle.cli import main as cli_main
from ringbuckle.integrate import run as run_mod
from ringbuckle.integrate.bdf2 import BDF2Stepper
from ringbuckle.integrate.control import ErrorNorm
from ringbuckle.integrate.run import RunParams, resume, simulate
from ringbuckle.model.energy import LoadWork
from ringbuckle.model.loads import RampPressure
from ringbuckle.model.physics import DiscreteRing

FIELDS = ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam", "kinetic", "bending", "area", "energy")
BASE = dict(pressure=32.0, nodes=64, dt=1e-3, t_end=0.3, eps=5e-3, seed=3, save_every=1)


def sim(**kw):
    return simulate(RunParams(**{**BASE, **kw}), progress=False)


def test_the_interpolant_reproduces_a_quadratic_and_ends_on_bdf2s_velocity():
    """Reference: any quadratic in time is reproduced exactly by the quadratic through three of its
    values, with its derivative; at the newest level that derivative is the variable-step BDF2
    velocity of the module docstring of ``bdf2`` (eq:vxdef with omega = h / h1)."""
    ring = DiscreteRing(16, 5.0)
    rng = np.random.default_rng(0)
    c0, c1, c2 = rng.normal(size=(3, 6, 16))
    q = lambda t: c0 + c1 * t + c2 * t * t                        # noqa: E731
    dq = lambda t: c1 + 2.0 * c2 * t                              # noqa: E731
    st = BDF2Stepper(ring, q(0.0), 1e-3)
    t2, h1, h = 0.3, 0.07, 0.11                                   # unequal steps
    st._zh = [q(t2 + h1 + h), q(t2 + h1), q(t2)]
    st._h_prev, st._h_prev2, st.t = h, h1, t2 + h1 + h
    for t in (st.t - h, st.t - 0.3 * h, st.t):
        z, v = st.dense(t)
        # rounding of O(1) values times weights of O(1): 1e-12 is 1e4 ulps
        assert np.allclose(z, q(t), rtol=0, atol=1e-12)
        assert np.allclose(v, dq(t)[:2], rtol=0, atol=1e-10)     # weights ~1/h: 1e-10
    w = h / h1
    bdf = ((1 + 2 * w) / (1 + w) * st._zh[0] - (1 + w) * st._zh[1] + w * w / (1 + w) * st._zh[2]) / h
    assert np.allclose(st.dense(st.t)[1], bdf[:2], rtol=0, atol=1e-10)


def test_the_work_at_an_interpolated_frame_is_the_trapezoid_of_the_next_level():
    """Reference: ``LoadWork.advance`` (the trapezoid rule of the step); ``deferred_at`` gives its
    value at any (t, x, y) without moving, for a ramp, and P(t) alone for a constant load."""
    ring = DiscreteRing(32, 8.0)
    x, y = np.cos(ring.s), np.sin(ring.s)
    w = LoadWork(RampPressure(8.0, 0.5), 0.1, np.pi)
    before = w.work
    got, pressure = w.deferred_at(0.2, 1.1 * x, 1.1 * y)
    assert pressure is None and w.work == before
    w.advance(0.2, 1.1 * x, 1.1 * y)
    assert got == w.work


def test_dense_frames_are_at_the_fixed_runs_times_and_as_accurate_as_landed_ones():
    """Reference: a fixed-step run at dt/4 on the same frames. The low-pass shape error of the
    interpolated frames (the controller's norm, relative to the shape) is within 2x that of the
    run that lands on every 10th frame at the same rtol (the interpolant's own error is of the
    order of one local error, held to the tolerance: measured 1.00-1.23x), it falls with rtol,
    and the length is exact (App. A: < 1e-12; the projection gives rounding, measured 9e-16)."""
    ref = sim(dt=2.5e-4, save_every=4)
    norm = ErrorNorm(BASE["nodes"], BASE["pressure"], 1.0, 0.0)
    shape = np.array([np.sqrt(0.5 * norm._ms(np.array([x, y]), norm._w_shape)) for x, y in zip(ref.x, ref.y)])

    def err(r, every=1):
        e = [norm.rms(np.array([r.x[k] - ref.x[every * k], r.y[k] - ref.y[every * k]])) for k in range(r.t.size)]
        return np.max(np.array(e) / shape[::every])

    out = {}
    for rtol in (1e-2, 1e-4):
        d = sim(rtol=rtol, dense=True)
        land = sim(rtol=rtol, save_every=10)
        assert np.array_equal(d.t, ref.t)
        if rtol == 1e-2:        # steps past several frames (at 1e-4 the steps are shorter than a frame)
            assert d.meta["steps"]["accepted"] < (d.t.size - 1) / 3
        assert err(d) <= 2.0 * err(land, 10)
        ell = np.hypot(np.diff(d.x, append=d.x[:, :1]), np.diff(d.y, append=d.y[:, :1])).sum(axis=1)
        assert np.max(np.abs(ell / (2 * np.pi) - 1)) < 1e-13
        out[rtol] = err(d)
    assert out[1e-4] < 0.5 * out[1e-2]


@pytest.mark.parametrize("kw, at", [
    (dict(rtol=1e-2, dense=True), 17),
    # a ramped run to contact cut at its 30th step: before the error norm's last scale was kept
    # in the run's state, the resumed step computed Newton's tolerance from the predictor and
    # the run left the uninterrupted one from t = 0.08 on (found by review)
    (dict(pressure=128.0, t_end=0.4, seed=0, rtol=1e-2, dense=True, ramp_time=0.05), 30),
    (dict(rtol=1e-3, save_every=10), 30),
])
def test_a_dense_run_resumes_bit_for_bit(tmp_path, monkeypatch, kw, at):
    """Reference: the same run uninterrupted (and a second one: deterministic)."""
    ref, again = sim(**kw), sim(**kw)
    for k in FIELDS:
        assert np.array_equal(getattr(ref, k), getattr(again, k)), k
    monkeypatch.setattr(run_mod, "_Interrupt", lambda: StopAfter(at))
    out = tmp_path / "cut.npz"
    cut = simulate(RunParams(**{**BASE, **kw}), out=out, progress=False)
    assert cut.status == "interrupted" and 0 < cut.meta["t_reached"] < kw.get("t_end", BASE["t_end"])
    monkeypatch.setattr(run_mod, "_Interrupt", lambda: StopAfter(10 ** 9))
    done = resume(out, progress=False)
    assert done.status == ref.status
    for k in FIELDS:
        assert np.array_equal(getattr(done, k), getattr(ref, k)), k


def test_a_dense_run_to_contact_times_it_as_the_fixed_run():
    """Reference: the fixed-step run. A long step that ends in contact is redone with steps <= dt
    (run control), so the contact is timed within one dt of it and its frame is the last one;
    every frame before it is interpolated at the fixed run's times."""
    kw = dict(pressure=128.0, t_end=0.4, seed=0)
    fixed = sim(**kw)
    d = sim(**kw, rtol=1e-2, dense=True)
    assert fixed.status == d.status == "contact"
    assert abs(d.meta["contact_time"] - fixed.meta["contact_time"]) <= BASE["dt"] * (1 + 1e-9)
    assert d.t[-1] == d.meta["contact_time"]
    n = min(d.t.size, fixed.t.size) - 1
    assert np.array_equal(d.t[:n], fixed.t[:n])


@pytest.mark.parametrize("argv, words", [
    (["--dense"], "dense (interpolated frames) needs rtol"),
])
def test_dense_without_error_control_is_refused_in_one_line(argv, words, capsys, tmp_path):
    code = cli_main(["simulate", "--pressure", "8", "--t-end", "0.01", "--quiet", *argv,
                     "--out", str(tmp_path / "x.npz")])
    err = capsys.readouterr().err
    assert code != 0 and words in err and "Traceback" not in err


def test_the_compiled_error_norm_is_numpys_rfft_norm():
    """Reference: the rfft form of ``ErrorNorm`` (Parseval over the modes k <= k_c). The direct
    DFT sums the same terms in another order: 1e-13 relative is ~500 ulps of sums of 256 terms."""
    rng = np.random.default_rng(1)
    err, xy = 1e-4 * rng.normal(size=(2, 256)), rng.normal(size=(2, 256))
    slow, fast = ErrorNorm(256, 64.0, 1e-2, 1e-8), ErrorNorm(256, 64.0, 1e-2, 1e-8, compiled=True)
    assert fast.rms(err) == pytest.approx(slow.rms(err), rel=1e-13)
    assert fast(err, xy) == pytest.approx(slow(err, xy), rel=1e-13)
    assert fast.last_scale == pytest.approx(slow.last_scale, rel=1e-13)
    assert fast.scale(xy) == pytest.approx(slow.scale(xy), rel=1e-13)
