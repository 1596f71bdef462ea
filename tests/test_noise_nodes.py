"""The grid-independent noise (run parameter ``noise_nodes``): the noise of eq:Init_Conditions drawn
on M nodes and carried to the run's N by Fourier resampling."""

import subprocess
import sys

import numpy as np
import pytest

from ringbuckle.analysis import measure, predict
from ringbuckle.integrate.run import RunParams
from ringbuckle.model import initial
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.pipeline.plan import SPEC_KEYS, ensemble_spec, noise_spec, run_id, simulate_argv

EPS = 5e-3


def printed_noise(nodes, eps, seed):
    """eq:Init_Conditions as printed, written out here: one U(-eps, eps) per node, then the circle."""
    s = 2 * np.pi * np.arange(nodes) / nodes
    radius = 1.0 + np.random.default_rng(seed).uniform(-eps, eps, size=nodes)
    return radius * np.sin(s), -radius * np.cos(s)


@pytest.mark.parametrize("nodes", [48, 64, 128, 255, 256, 384, 512, 1000])
@pytest.mark.parametrize("seed", [0, 3])
def test_resampling_keeps_the_low_modes_exactly(nodes, seed):
    # reference: the M = 256 numbers drawn here with numpy directly; per-point Fourier coefficients
    # fft(R)/N of the resampled noise must be those of the drawn noise for |k| < min(N, M)/2 and
    # zero above (and at the Nyquist mode). Rounding: two FFTs of length <= 1000 on values <= eps,
    # each coefficient off by a few log2(N) ulps of eps, far below 1e-15 eps
    M = 256
    drawn = np.random.default_rng(seed).uniform(-EPS, EPS, size=M)
    R = initial.noise_radius(nodes, EPS, seed, noise_nodes=M)
    assert R.shape == (nodes,)
    if nodes == M:                       # nothing to carry: the drawn numbers themselves
        assert np.array_equal(R, drawn)
        return
    got = np.fft.fft(R) / nodes
    ref = np.fft.fft(drawn) / M
    k = np.fft.fftfreq(nodes, d=1.0 / nodes)
    low = np.abs(k) < min(nodes, M) / 2
    kk = k[low].astype(int) % M
    np.testing.assert_allclose(got[low], ref[kk], rtol=0, atol=1e-15 * EPS)
    assert np.abs(got[~low]).max(initial=0.0) <= 1e-15 * EPS
    # the low modes carry almost all of the drawn noise's variance (for N >= M all but the Nyquist mode)
    if nodes >= M:
        assert np.sum(np.abs(got) ** 2) == pytest.approx(np.sum(np.abs(ref) ** 2) - abs(ref[M // 2]) ** 2,
                                                         rel=1e-12)


def test_zero_padding_interpolates_the_drawn_values():
    # independent reference for N = 2M: band-limited interpolation passes through the drawn values
    # at the shared (even) nodes, less the Nyquist mode it drops, c (-1)^i with c = mean(R_i (-1)^i)
    M = 128
    drawn = np.random.default_rng(5).uniform(-EPS, EPS, size=M)
    alt = (-1.0) ** np.arange(M)
    R = initial.noise_radius(2 * M, EPS, 5, noise_nodes=M)
    np.testing.assert_allclose(R[::2], drawn - np.mean(drawn * alt) * alt, rtol=0, atol=1e-15)


@pytest.mark.parametrize("start", ["consistent", "paper"])
@pytest.mark.parametrize("nodes,seed", [(32, 0), (64, 7), (256, 1)])
def test_noise_nodes_none_is_the_printed_noise_bit_for_bit(nodes, seed, start):
    # reference: eq:Init_Conditions written out above, through the same start; None and M = N
    # must both be it exactly (array_equal, not allclose: existing runs must not move)
    ring = DiscreteRing(nodes, 32.0)
    xt, yt = printed_noise(nodes, EPS, seed)
    if start == "consistent":
        x, y, theta, kappa = initial.project_shape(*initial.lowpass_shape(xt, yt))
    else:
        x, y, theta, kappa = xt, yt, ring.s.copy(), np.ones(nodes)
    ref = np.array([x, y, theta, kappa, *initial.rest_force(theta, kappa, 32.0)])
    for M in (None, nodes):
        z = initial.initial_state(ring, "noise", eps=EPS, seed=seed, start=start, noise_nodes=M)
        assert np.array_equal(z, ref)
    # the linear prediction starts from the same state
    c = predict.initial_modes(32.0, nodes, EPS, seed)
    assert np.array_equal(c, predict.initial_modes(32.0, nodes, EPS, seed, noise_nodes=nodes))


def _radius(z):
    return np.hypot(z[0] - z[0].mean(), z[1] - z[1].mean())


@pytest.mark.parametrize("seed", range(4))
def test_consistent_start_is_the_same_function_of_s_on_both_grids(seed):
    M = 256
    s128, s256 = (2 * np.pi * np.arange(n) / n for n in (128, 256))
    # 1. the low-passed target (modes |k| <= min(N/4, 32) = 32 on both grids) is one trigonometric
    #    polynomial sampled on two grids: equal at the shared nodes to rounding (a few ulps of 1)
    a = initial.lowpass_shape(*initial.noise_shape(s128, EPS, seed, noise_nodes=M))
    b = initial.lowpass_shape(*initial.noise_shape(s256, EPS, seed))
    np.testing.assert_allclose(np.array(a), np.array(b)[:, ::2], rtol=0, atol=1e-14)
    # 2. the projection onto the discrete constraints is the only grid-dependent step. Divided by
    #    the circumradius of the regular N-gon of perimeter 2 pi, ds / (2 sin(ds/2)) (the projected
    #    circle), the radii about the centroid agree to 1.1 % of eps (measured, seeds 0-5); the rest
    #    is second order in eps (it halves with eps: the mean radius that the length constraint sets
    #    from the modes 16-32, whose discrete arc length depends on ds). Tolerance 3 % of eps; a
    #    different noise (the N = 128 seed drawn on its own grid) differs by 100-160 % of eps
    z128 = initial.initial_state(DiscreteRing(128, 32.0), "noise", eps=EPS, seed=seed, noise_nodes=M)
    z256 = initial.initial_state(DiscreteRing(256, 32.0), "noise", eps=EPS, seed=seed)
    circ = {n: (np.pi / n) / np.sin(np.pi / n) for n in (128, 256)}
    r128, r256 = _radius(z128) / circ[128], _radius(z256)[::2] / circ[256]
    assert np.abs(r128 - r256).max() < 0.03 * EPS
    own = initial.initial_state(DiscreteRing(128, 32.0), "noise", eps=EPS, seed=seed)
    assert np.abs(_radius(own) / circ[128] - r256).max() > 0.5 * EPS
    # 3. the radial deviation (what the lobe count and the prediction read) to 1 % of its maximum
    #    (measured 0.31 % at N = 128 against 256, 0.08 % at 256 against 512: O(eps ds^2))
    d128 = measure.radial_deviation(z128[0], z128[1])
    d256 = measure.radial_deviation(z256[0], z256[1])[::2]
    assert np.abs(d128 - d256).max() < 0.01 * np.abs(d256).max()
    # and the linear prediction's initial modes k <= 32 are those of the N = 128 run itself
    c = predict.initial_modes(32.0, 128, EPS, seed, noise_nodes=M)
    np.testing.assert_allclose(c, 2 / 128 * np.fft.rfft(d128), rtol=0, atol=1e-15)


# -- parameters, command line, plan -------------------------------------------------------
@pytest.mark.parametrize("value,msg", [(4, "noise_nodes must be an integer >= 8 or None, got 4"),
                                       (128.0, "noise_nodes must be an integer >= 8 or None, got 128.0"),
                                       (True, "noise_nodes must be an integer >= 8 or None, got True")])
def test_run_params_refuse_bad_noise_nodes(value, msg):
    with pytest.raises(ValueError) as exc:
        RunParams(pressure=32.0, nodes=64, t_end=0.01, noise_nodes=value).validate()
    assert str(exc.value) == msg and "\n" not in msg
    with pytest.raises(ValueError, match="noise_nodes belongs to init 'noise'"):
        RunParams(pressure=32.0, nodes=64, t_end=0.01, init="mode", noise_nodes=128).validate()


def test_hashes_change_only_when_the_noise_is_resampled():
    base = RunParams(pressure=32.0, nodes=64, t_end=0.01)
    # the hashes of runs without the option are those from before it existed: the field is not hashed
    assert "noise_nodes" not in base.hash_dict()
    same = RunParams(pressure=32.0, nodes=64, t_end=0.01, noise_nodes=64)
    assert same.result_hash() == base.result_hash()           # M = N is the printed noise
    other = RunParams(pressure=32.0, nodes=64, t_end=0.01, noise_nodes=128)
    assert other.hash_dict()["noise_nodes"] == 128 and other.result_hash() != base.result_hash()
    # the hash is of the integer, as the other int fields (numpy integers hash alike)
    assert RunParams(pressure=32.0, nodes=64, t_end=0.01, noise_nodes=np.int64(128)).result_hash() \
        == other.result_hash()


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "ringbuckle", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args,needle", [
    (["--noise-nodes", "4"], "noise_nodes must be an integer >= 8 or None, got 4"),
    (["--noise-nodes", "abc"], "--noise-nodes: invalid int value: 'abc'"),
    (["--noise-nodes", "1e3"], "--noise-nodes: invalid int value: '1e3'"),
    (["--init", "mode", "--noise-nodes", "128"], "--noise-nodes cannot be combined with --init mode"),
])
def test_cli_refuses_bad_noise_nodes_in_one_line(tmp_path, args, needle):
    p = _cli("simulate", "--pressure", "32", "--nodes", "32", "--t-end", "0.002", "--quiet",
             "--out", str(tmp_path / "r.npz"), *args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], p.stderr
    assert not (tmp_path / "r.npz").exists()


def test_cli_runs_with_resampled_noise(tmp_path):
    from ringbuckle.io import load_run

    out = tmp_path / "r.npz"
    p = _cli("simulate", "--pressure", "32", "--nodes", "32", "--t-end", "0.002", "--noise-nodes", "64",
             "--quiet", "--out", str(out))
    assert p.returncode == 0, p.stderr
    r = load_run(out)
    assert r.meta["params"]["noise_nodes"] == 64
    # the t = 0 frame is the resampled noise's consistent start (the reference: initial_state)
    z = initial.initial_state(DiscreteRing(32, 32.0), "noise", eps=EPS, seed=0, noise_nodes=64)
    assert np.array_equal(r.x[0], z[0]) and np.array_equal(r.y[0], z[1])


CFG = {"solver": {"start": "consistent"}, "resolution": {"nodes": 64, "dt": 1e-3}, "noise": {"eps": 5e-3},
       "mode_statistics": {"sigma_t_end": 8, "snapshots": 100, "steps_per_growth_time": 64},
       "mode_selection": {"pressures": [32.0], "seeds": [0, 1], "sigma_t_end": 12, "snapshots": 200},
       "coarsening": {"pressures": [128.0], "seeds": 2, "sigma_t_end": 40, "save_every": 1}}


def test_run_ids_do_not_change_without_noise_nodes():
    spec = noise_spec(CFG, 32.0, 0, sigma_t_end=None, snapshots=10, t_end=0.5)
    # the id every existing run file carries (as in test_ramp_run), and the spec's keys
    assert run_id(spec) == "noise_P32_N64_dt0.001_T0.5_eps0.005_seed0_k50_consistent"
    assert set(spec) == set(SPEC_KEYS)
    assert "--noise-nodes" not in simulate_argv(spec, {})
    # M = N is the printed noise: no key, same id
    assert noise_spec(CFG, 32.0, 0, sigma_t_end=None, snapshots=10, t_end=0.5, noise_nodes=64) == spec
    res = noise_spec(CFG, 32.0, 0, sigma_t_end=None, snapshots=10, t_end=0.5, nodes=32, noise_nodes=64)
    assert run_id(res) == "noise_P32_N32_dt0.001_T0.5_eps0.005_seed0_k50_consistent_noiseN64"
    argv = simulate_argv(res, {})
    assert argv[argv.index("--noise-nodes") + 1] == "64"


@pytest.mark.parametrize("P,seed", [(32.0, 1), (128.0, 0), (64.0, 3)])
def test_ensemble_n_check_runs_carry_the_main_noise(P, seed):
    from ringbuckle.cli.simulate import params_from_argv

    main = ensemble_spec(CFG, P, seed)
    chk = ensemble_spec(CFG, P, seed, nodes=32)
    assert "noise_nodes" not in main                       # the main ensemble is unchanged
    assert chk["noise_nodes"] == main["nodes"] == 64 and chk["nodes"] == 32
    # only N (and the noise's grid) differ
    assert {k: v for k, v in chk.items() if k not in ("nodes", "noise_nodes")} == \
        {k: v for k, v in main.items() if k != "nodes"}
    # the command line the pipeline runs gives RunParams with the same noise
    params = params_from_argv(simulate_argv(chk, {}) + ["--out", "x.npz"])
    assert params.noise_nodes == 64 and params.nodes == 32
