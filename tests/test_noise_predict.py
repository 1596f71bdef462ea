"""Tests of ringbuckle.analysis.predict: the linear, seed-by-seed prediction of mode selection."""

import numpy as np
import pytest

from ringbuckle import pipeline
from ringbuckle.analysis import measure
from ringbuckle.analysis import predict as npd
from ringbuckle.model.initial import initial_state
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.theory import linear


def sigma2_paper(k, P):
    # eq:Sigma typed from the paper, independent of ringbuckle.theory.linear
    return k**2 * (k**2 - 1.0) / (k**2 + 1.0) * (P - (k**2 - 1.0))


def single_mode(N, n, amp):
    c = np.zeros(N // 2 + 1, dtype=complex)
    c[n] = amp
    return c


def test_initial_modes_are_those_of_the_solver_initial_state():
    # Same positions as initial_state(..., "noise", start="consistent"): the spectrum must agree to
    # rounding (identical arithmetic; 1e-15 absolute on coefficients of size ~1e-3).
    N, P, eps, seed = 128, 32.0, 5e-3, 7
    z = initial_state(DiscreteRing(N, P), "noise", eps=eps, seed=seed, start="consistent")
    c = npd.initial_modes(P, N, eps, seed)
    assert np.abs(c) == pytest.approx(measure.mode_spectrum(z[0], z[1]), abs=1e-15)
    d = measure.radial_deviation(z[0], z[1])
    assert np.fft.irfft(0.5 * N * c, n=N) == pytest.approx(d, abs=1e-15)
    # the consistent start's low-pass: nothing above min(N/4, 32) beyond the projection's O(eps^2)
    assert np.max(np.abs(c[33:])) < 1e-2 * np.max(np.abs(c[2:33]))


def test_determinism():
    a = npd.predicted_distribution(64.0, 128, 5e-3, range(5))
    b = npd.predicted_distribution(64.0, 128, 5e-3, range(5))
    assert np.array_equal(a["n"], b["n"]) and np.array_equal(a["t_visible"], b["t_visible"])
    assert npd.predict(64.0, 128, 5e-3, 3) == (a["n"][3], a["t_visible"][3])


@pytest.mark.parametrize("k,P", [(2, 32.0), (5, 32.0), (6, 32.0), (10, 32.0), (4, 15.0)])
def test_evolve_against_cosh_and_cos(k, P):
    # k = 5, 6 at P = 32 are beyond p_k = 24, 35 on both sides; k = 4 at P = 15 is exactly at
    # p_4 = 15 (sigma = 0: the mode stays put). Rounding-level tolerance (1e-12 relative).
    N, amp, phase = 64, 3e-3, 0.4
    s = 2 * np.pi * np.arange(N) / N
    t = np.linspace(0.0, 0.7, 15)
    s2 = sigma2_paper(k, P)
    if s2 > 0:
        g = np.cosh(np.sqrt(s2) * t)
    elif s2 < 0:
        g = np.cos(np.sqrt(-s2) * t)
    else:
        g = np.ones_like(t)
    expected = amp * g[:, None] * np.cos(k * s[None, :] + phase)
    d = npd.evolve(single_mode(N, k, amp * np.exp(1j * phase)), t, P)
    assert d == pytest.approx(expected, rel=1e-12, abs=1e-12 * amp * np.max(np.abs(g)))


def test_evolve_drops_rigid_modes():
    N = 32
    c = np.zeros(N // 2 + 1, dtype=complex)
    c[0], c[1] = 1e-3, 2e-3j
    assert np.all(npd.evolve(c, [0.0, 0.1], 20.0) == 0.0)


def test_rebuilt_shapes_have_radial_deviation_d(rng):
    # The prediction hands (1+d)(sin s, -cos s) to measure.visible_time; with no mode 0 or 1 in d
    # the centroid is the origin and the mean radius 1, so the measured deviation is d itself
    # (to rounding: 1e-15 on d ~ 1e-2).
    N = 256
    c = (rng.standard_normal(N // 2 + 1) + 1j * rng.standard_normal(N // 2 + 1)) * 1e-3
    d = npd.evolve(c, [0.0, 0.02, 0.05], 105.0)
    x, y = npd.shapes_from_deviation(d)
    assert measure.radial_deviation(x, y) == pytest.approx(d, abs=1e-15)


@pytest.mark.parametrize("n,P", [(2, 8.0), (4, 32.0), (7, 105.0)])
def test_single_mode_gives_n_and_the_arccosh_time(n, P):
    # A pure mode-n shape of amplitude |A| (N divisible by n, real A: a node sits on the crest)
    # has max|d| = |A| cosh(sigma_n t), so t_visible = arccosh(threshold/|A|)/sigma_n.
    # visible_time interpolates linearly between frames: error <= dt^2 max|D''| / (8 D'(t_v)),
    # bounded below with D'' <= sigma^2 * threshold * cosh(sigma dt)/cosh(0) (D convex, increasing).
    N, amp, thr = 256, 4e-3, 0.02
    sig = np.sqrt(sigma2_paper(n, P))
    t_exact = np.arccosh(thr / amp) / sig
    t = np.linspace(0.0, 2 * t_exact, 401)
    dt = t[1] - t[0]
    n_pred, t_pred = npd.predict_from_modes(npd.evolve_coeffs(single_mode(N, n, amp), t, P), t, thr)
    assert n_pred == n
    slope = amp * sig * np.sinh(sig * t_exact)
    bound = dt**2 * sig**2 * thr * np.cosh(sig * dt) / (8 * slope)
    assert abs(t_pred - t_exact) <= bound + 1e-15
    assert bound < 1e-3 * t_exact        # the check is sharp


def test_snapshot_times_match_the_pipeline_spec():
    # The grid must be the one pipeline.noise_spec asks the solver to save: t_end rounded, every
    # save_every-th step of dt, t = 0 and the last step included.
    cfg = {"resolution": {"nodes": 256, "dt": 1e-3}, "noise": {"eps": 5e-3},
           "solver": {"start": "consistent"}}
    for P in (16.0, 105.0, 256.0):
        spec = pipeline.noise_spec(cfg, P, 0, sigma_t_end=12, snapshots=200)
        t = npd.snapshot_times(P)
        steps = round(spec["t_end"] / spec["dt"])
        # the last frame is the last whole step (0.094 for t_end = 0.0943 at P = 256)
        assert t[0] == 0.0 and t[-1] == pytest.approx(steps * spec["dt"], abs=1e-12)
        assert np.allclose(np.diff(t)[:-1], spec["save_every"] * spec["dt"], rtol=1e-12)
        assert t.size == steps // spec["save_every"] + 1 + (steps % spec["save_every"] != 0)


def test_bad_input_is_a_one_line_value_error():
    with pytest.raises(ValueError, match="stable"):
        npd.snapshot_times(2.0)
    with pytest.raises(ValueError, match="nodes"):
        npd.initial_modes(32.0, 4, 5e-3, 0)
    with pytest.raises(ValueError, match="seed"):
        npd.initial_modes(32.0, 64, 5e-3, -1)


@pytest.mark.slow
def test_prediction_agrees_with_short_nonlinear_runs():
    # N = 128, P = 32, the pipeline's frames: measured 6 of 6 seeds (0-5) agree on n and t_visible
    # within 4 %. The linear theory omits the saturation near D = 0.02 = 4 eps and the discrete
    # dispersion, so we claim a majority on n (3 of 4 seeds) and t_visible within 10 %.
    from ringbuckle.integrate.run import RunParams, simulate

    P, N, eps = 32.0, 128, 5e-3
    t = npd.snapshot_times(P)
    every = max(1, round(t[-1] / npd.DT) // npd.SNAPSHOTS)
    agree = 0
    for seed in range(4):
        res = simulate(RunParams(pressure=P, nodes=N, dt=npd.DT, t_end=float(t[-1]), eps=eps,
                                 seed=seed, save_every=every), progress=False)
        t_sim, n_sim = measure.visible_time(res.t, res.x, res.y)
        n_pred, t_pred = npd.predict(P, N, eps, seed)
        agree += n_sim == n_pred
        assert t_pred == pytest.approx(t_sim, rel=0.10)
    assert agree >= 3


@pytest.mark.parametrize("chunk", [1, 7, 1000])
def test_chunked_search_equals_visible_time_on_the_whole_grid(chunk):
    # first_visible stops early; its numbers must be those of measure.visible_time on the full
    # history (exact equality: the same frames enter the same interpolation).
    P, N = 105.0, 128
    t = npd.snapshot_times(P)
    c = np.array([npd.initial_modes(P, N, 5e-3, s) for s in range(4)])
    n, tv = npd.first_visible(c, lambda tt: linear.growth_from_rest(np.arange(c.shape[1]), tt, P), t, chunk=chunk)
    for j in range(4):
        assert (n[j], tv[j]) == npd.predict_from_modes(npd.evolve_coeffs(c[j], t, P), t)


def test_never_visible_gives_nan_and_zero():
    t = np.linspace(0.0, 0.01, 5)
    n, tv = npd.first_visible(single_mode(64, 3, 1e-4)[None, :],
                              lambda tt: linear.growth_from_rest(np.arange(33), tt, 10.0), t)
    assert n[0] == 0 and np.isnan(tv[0])


@pytest.mark.parametrize("P,threshold,frames", [(105.0, 0.02, 155), (12.0, 0.02, 214), (256.0, 0.05, 64),
                                                (32.0, 1e-4, 50), (32.0, 0.02, 72)])
def test_vectorised_search_is_bit_identical_to_the_per_seed_reading(P, threshold, frames):
    # the batched search (bound, windows, two-frame reading) against measure.visible_time on
    # each seed's whole history, exactly: at 1e-4
    # all 40 are visible at t = 0 (the noise itself); with 72 frames of P = 32 about half never are
    # (n = 0, NaN: the visible ones cross at frames 61-97)
    N = 64
    t = npd.snapshot_times(P)[:frames]
    c = np.array([npd.initial_modes(P, N, 5e-3, s) for s in range(40)])
    n, tv = npd.first_visible(c, lambda tt: linear.growth_from_rest(np.arange(c.shape[1]), tt, P), t,
                              threshold=threshold)
    for j in range(40):
        ref = npd.predict_from_modes(npd.evolve_coeffs(c[j], t, P), t, threshold=threshold)
        assert (n[j], tv[j]) == ref or (n[j] == ref[0] == 0 and np.isnan(tv[j]) and np.isnan(ref[1]))
