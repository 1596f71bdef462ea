"""The run parameter ``perturb``: explicit mode seeds on top of the start (issue 21 item 2)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import ringbuckle
from ringbuckle.integrate.run import RunParams
from ringbuckle.io import stable_hash
from ringbuckle.pipeline.plan import run_id, simulate_argv
from ringbuckle.theory import linear


def _radius_mode(x, y, n):
    """Complex Fourier coefficient of the radius about the centroid: a cos(ns) gives a (real)."""
    r = np.hypot(x - x.mean(), y - y.mean())
    return 2.0 * np.fft.rfft(r)[n] / r.size


@pytest.mark.parametrize("nodes", [64, 128])
def test_fourier_amplitude_on_the_circle(nodes):
    pert = ((2, 1e-6), (5, 3e-7))
    run = ringbuckle.simulate(5.0, nodes, 1e-3, 1e-3, eps=0.0, perturb=pert)
    ds = 2 * math.pi / nodes
    for n, a in pert:
        c = _radius_mode(run.x[0], run.y[0], n)
        # the projected polygon has chords ds, not 2 sin(ds/2): an O(ds^2) relative change
        # (measured ds^2/24, from the polygon's circumradius); the remainder is O(a) = 1e-6
        assert abs(c.real / a - 1) < ds**2 / 12
        assert abs(c.imag) < 1e-6 * a      # cos phase: no sine part
    others = [k for k in range(2, nodes // 4) if k not in (2, 5)]
    assert max(abs(_radius_mode(run.x[0], run.y[0], k)) for k in others) < 1e-3 * 3e-7


def test_fourier_amplitude_on_the_mode_seed():
    """Mode 2 at 1e-8 on the n = 3 seed: the difference of the two starts holds mode 2 at 1e-8."""
    kw = dict(init="mode", mode=3, alpha0=0.01)
    r0 = ringbuckle.simulate(8.1, 64, 1e-3, 1e-3, **kw)
    r1 = ringbuckle.simulate(8.1, 64, 1e-3, 1e-3, perturb=((2, 1e-8),), **kw)
    c = (_radius_mode(r1.x[0], r1.y[0], 2) - _radius_mode(r0.x[0], r0.y[0], 2)) / 1e-8
    # coupling with the alpha0 = 0.01 shape: O(alpha0) at most (measured 1e-3); round-off 1e-16/1e-8
    assert abs(c - 1) < 0.01


def test_contact_shift_per_decade():
    """t_contact shifts by ln(10)/sigma_2 per decade of the mode-2 seed (linear growth, eq:Sigma)."""
    tc = [ringbuckle.simulate(8.1, 32, 1e-2, 17.34, init="mode", mode=3, save_every=10,
                              perturb=((2, a),)).meta["contact_time"] for a in (1e-8, 1e-9, 1e-10)]
    expected = math.log(10) / math.sqrt(linear.sigma2(2, 8.1))      # 0.658
    # contact times are multiples of dt = 0.01, so a shift is known to 2 dt; measured 0.660
    for a, b in zip(tc, tc[1:]):
        assert abs((b - a) - expected) < 0.02 + 0.01 * expected


def test_hash_and_id_only_when_given():
    base = RunParams(8.1, init="mode", mode=3).validate()
    # hashes from the code before perturb existed (commit 70770c6)
    assert stable_hash(RunParams(5.0, t_end=1.0).validate().hash_dict()) == "cf9b96a0da8889be"
    assert RunParams(5.0, t_end=1.0).validate().result_hash() == "45da3cb46072a51d"
    seeded = RunParams(8.1, init="mode", mode=3, perturb=((2, 1e-8),)).validate()
    assert "perturb" not in base.hash_dict() and seeded.hash_dict()["perturb"] == [[2, 1e-8]]
    assert stable_hash(base.hash_dict()) != stable_hash(seeded.hash_dict())
    # the JSON of a run file (lists) gives back the same parameters: resume keeps the hash
    back = RunParams(**json.loads(json.dumps(seeded.__dict__))).validate()
    assert back.perturb == ((2, 1e-8),) and back.result_hash() == seeded.result_hash()
    spec = {"init": "mode", "pressure": 8.1, "nodes": 128, "dt": 5e-3, "t_end": 1.0, "mode": 3,
            "alpha0": 0.01, "save_every": 10, "start": "consistent"}
    assert run_id(spec) == "mode_P8.1_N128_dt0.005_T1_n3_a0.01_k10_consistent"
    assert run_id({**spec, "perturb": [[2, 1e-8]]}).endswith("_consistent_pert2x1e-08")
    assert simulate_argv({**spec, "perturb": [[2, 1e-8]]}, {})[-2:] == ["--perturb", "2:1e-08"]


@pytest.mark.parametrize("perturb, words", [
    (((1, 1e-8),), "perturb mode 1"), (((2, 0.0),), "amplitude"), (((2, 0.5),), "amplitude"),
    (((2, 1e-8), (2, 1e-9)), "twice"), (((2.5, 1e-8),), "integer"), (((2, "1e-8"),), "finite number"),
    ((2, 1e-8), "pairs"), (((40, 1e-8),), "perturb mode 40")])
def test_bad_perturb(perturb, words):
    with pytest.raises(ValueError, match=words):
        RunParams(8.1, init="mode", mode=3, perturb=perturb).validate()


def test_paper_start_refuses_perturb():
    with pytest.raises(ValueError, match="start 'consistent'"):
        RunParams(8.1, start="paper", perturb=((2, 1e-8),)).validate()


@pytest.mark.parametrize("flag", ["2", "2:x", "a:1e-8", "2:inf"])
def test_cli_bad_perturb_flag(tmp_path, flag):
    p = subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "5", "--t-end", "0.01",
                        "--perturb", flag, "--out", str(tmp_path / "r.npz")], capture_output=True, text=True)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "MODE:AMPLITUDE" in p.stderr


def test_cli_perturb_is_the_api(tmp_path):
    out = tmp_path / "r.npz"
    subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "8.1", "--t-end", "0.01",
                    "--init", "mode", "--mode", "3", "--nodes", "32", "--perturb", "2:1e-8", "--perturb",
                    "4:1e-9", "--quiet", "--out", str(out)], check=True)
    run = ringbuckle.load_run(out)
    api = ringbuckle.simulate(8.1, 32, t_end=0.01, init="mode", mode=3, perturb=((2, 1e-8), (4, 1e-9)))
    assert run.meta["params_hash"] == api.meta["params_hash"]
    np.testing.assert_array_equal(run.x, api.x)
