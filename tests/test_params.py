"""The run parameters declared once (integrate/params.py) and what is derived from it; issue 23 items 3, 9."""

import math
import subprocess
import sys
from dataclasses import fields

import numpy as np
import pytest

import ringbuckle
from ringbuckle.cli import build_parser
from ringbuckle.cli.simulate import params_from_args
from ringbuckle.integrate import checks, schemes
from ringbuckle.integrate.controller import Controller
from ringbuckle.integrate.params import RunParams, declarations
from ringbuckle.integrate.trackers import FinishRun, Tracker
from ringbuckle.io import FIELDS
from ringbuckle.pipeline.specs import SPEC_KEYS, run_params

SMALL = dict(pressure=12.0, nodes=32, dt=0.01, t_end=0.05)


def _cli(*args, tmp_path):
    return subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", *args, "--quiet",
                           "--out", str(tmp_path / "r.npz")], capture_output=True, text=True)


def _one_line_exit_2(p):
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr


# -- one declaration ---------------------------------------------------------------------
def test_every_flagged_parameter_is_a_simulate_flag_with_the_declared_default():
    args = build_parser().parse_args(["simulate", "--pressure", "5", "--t-end", "0.5", "--out", "x.npz"])
    params, _ = params_from_args(args)
    # nothing given but P and t_end: every other parameter is RunParams' own default
    assert params == RunParams(pressure=5.0, t_end=0.5).validate()
    for name, decl in declarations().items():
        assert hasattr(args, name) == decl.flag, name


def test_spec_keys_and_hash_omissions_come_from_the_declaration():
    assert set(SPEC_KEYS) == {"init", "pressure", "nodes", "dt", "t_end", "eps", "seed", "mode", "alpha0",
                              "save_every", "start", "ramp_time", "scheme"}
    # a parameter left at its declared 'omit' value is not in the hash: runs from before it keep theirs
    d = RunParams(pressure=5.0).validate().hash_dict()
    assert not {"save_dt", "rtol", "atol", "dt_max", "dense", "ramp_time", "scheme", "noise_nodes",
                "perturb"} & set(d)
    assert set(d) | {"save_dt", "rtol", "atol", "dt_max", "dense", "ramp_time", "scheme", "noise_nodes",
                     "perturb"} == {f.name for f in fields(RunParams)}


def test_pipeline_params_are_the_command_line_params():
    from ringbuckle.cli.simulate import params_from_argv
    from ringbuckle.pipeline.specs import simulate_argv

    spec = {"init": "mode", "pressure": 8.1, "nodes": 32, "dt": 0.01, "t_end": 1.0, "eps": None, "seed": None,
            "mode": 3, "alpha0": 0.01, "save_every": 5, "start": "consistent", "ramp_time": 0.0,
            "scheme": "nondissipative", "perturb": [[2, 1e-8]]}
    solver = {"contact_distance": 0.02, "continue_after_contact": True}
    direct = run_params(spec, solver)[0]
    assert direct == params_from_argv(simulate_argv(spec, solver) + ["--out", "x.npz"])
    assert direct.result_hash() == params_from_argv(simulate_argv(spec, solver) + ["--out", "x.npz"]).result_hash()


def test_a_switch_of_the_spec_is_a_flag_of_the_command_line():
    """``dense`` (a bool run parameter): in the spec it is ``--dense`` alone, in the run id
    ``_dense``, and the command line reads back the same parameters and hash."""
    from ringbuckle.cli.simulate import params_from_argv
    from ringbuckle.pipeline.specs import run_id, simulate_argv

    spec = {"init": "noise", "pressure": 64.0, "nodes": 64, "dt": 0.001, "t_end": 0.05, "eps": 5e-3, "seed": 1,
            "mode": None, "alpha0": None, "save_every": 1, "start": "consistent", "ramp_time": 0.0,
            "scheme": "bdf2", "rtol": 0.01, "dense": True, "dt_max": 0.002}
    argv = simulate_argv(spec, {})
    assert "--dense" in argv and "True" not in argv
    direct = run_params(spec, {})[0]
    assert direct.dense and direct == params_from_argv(argv + ["--out", "x.npz"])
    assert run_id(spec).endswith("_rtol0.01_dense_dtmax0.002")
    off = dict(spec, dense=False)
    assert "--dense" not in simulate_argv(off, {}) and "dense" not in run_id(off)
    assert run_params(off, {})[0].result_hash() != direct.result_hash()


# -- issue 23 item 3: the API validates through the declaration -----------------------------
@pytest.mark.parametrize("kw, words", [
    (dict(mode=3), "mode cannot be combined with init 'noise'"),
    (dict(alpha0=0.1), "alpha0 cannot be combined with init 'noise'"),
    (dict(init="mode", eps=1e-3), "eps cannot be combined with init 'mode'"),
    (dict(init="mode", seed=2), "seed cannot be combined with init 'mode'"),
    (dict(continue_after_contact="no"), "continue_after_contact must be True or False"),
    (dict(nodes=32.0), "nodes must be an integer"),
    (dict(pressure="12"), "pressure must be a finite number"),
    (dict(pressure=True), "pressure must be a finite number"),
    (dict(pressure=10**400), "pressure must be a finite number, got an integer of 401 digits"),
    (dict(rtol=1e-300), "rtol must be >= 1e-12"),
    (dict(save_every=2, save_dt=0.02), "not both"),
    (dict(scheme="nondissipative", rtol=1e-3), "needs scheme bdf2"),
])
def test_api_refuses(kw, words):
    with pytest.raises(ValueError, match=words) as exc:
        ringbuckle.simulate(**{**SMALL, **kw})
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("bad", [True, "42e3"])
def test_api_refuses_non_numbers_for_the_physical_ring(bad):
    phys = dict(youngs=bad, density=1000.0, radius=0.024, section="square", thickness=1e-3, tension=0.0025)
    with pytest.raises(ValueError, match="youngs must be a number"):
        ringbuckle.simulate(nodes=32, dt=0.01, t_end=0.02, **phys)


def test_api_takes_numpy_scalars_as_the_numbers_they_are():
    ref = ringbuckle.simulate(**SMALL)
    r = ringbuckle.simulate(pressure=np.float32(12.0), nodes=np.int64(32), dt=np.float64(0.01), t_end=0.05)
    assert r.meta["params_hash"] == ref.meta["params_hash"]
    for k in FIELDS:
        assert np.array_equal(getattr(r, k), getattr(ref, k)), k


# -- issue 23 item 9 --------------------------------------------------------------------------
def test_memory_check_counts_the_frames_of_an_error_controlled_run():
    p = RunParams(pressure=12.0, nodes=32, dt=1e-3, t_end=1.0, rtol=1e-3, save_dt=1e-12).validate()
    with pytest.raises(ValueError) as exc:
        checks.check_resources(p)
    frames = int(1.0 / 1e-12)            # one frame per save time (contact may stop it earlier)
    assert f"{frames + 1} saved frames" in str(exc.value)
    # 13 doubles per node and frame: the estimate is the count times that
    assert checks.memory_bytes(p) == pytest.approx(32 * frames * 13 * 8, rel=1e-6)


def test_memory_check_covers_noise_nodes(tmp_path):
    p = _cli("--pressure", "12", "--nodes", "32", "--dt", "0.01", "--t-end", "0.05", "--noise-nodes",
             "100000000000", tmp_path=tmp_path)
    _one_line_exit_2(p)
    assert "GiB" in p.stderr and "noise drawn on 100000000000 nodes" in p.stderr


def test_rtol_without_save_dt_gets_a_note(tmp_path):
    p = _cli("--pressure", "12", "--nodes", "32", "--dt", "0.01", "--t-end", "0.05", "--rtol", "1e-3",
             tmp_path=tmp_path)
    assert p.returncode == 0 and "note: --rtol without --save-dt" in p.stderr
    q = _cli("--pressure", "12", "--nodes", "32", "--dt", "0.01", "--t-end", "0.05", "--rtol", "1e-3",
             "--save-dt", "0.02", tmp_path=tmp_path)
    assert q.returncode == 0 and "note:" not in q.stderr


@pytest.mark.parametrize("args", [("--save-every", "2", "--save-dt", "0.02"), ("--rtol", "1e-300")])
def test_cli_refuses(args, tmp_path):
    _one_line_exit_2(_cli("--pressure", "12", "--nodes", "32", "--dt", "0.01", "--t-end", "0.05", *args,
                          tmp_path=tmp_path))


def test_nondissipative_warning_names_its_own_scheme():
    w = RunParams(pressure=1000.0, nodes=32, dt=0.002, t_end=0.01, scheme="nondissipative").validate().warnings()
    assert len(w) == 1 and "trapezoidal rule" in w[0] and "BDF2" not in w[0]
    assert "BDF2" in RunParams(pressure=1000.0, nodes=32, dt=0.002, t_end=0.01).validate().warnings()[0]


@pytest.mark.parametrize("h", [0.5, 1.0, 1.5])
def test_trapezoidal_growth_root_by_iterating_the_scheme(h):
    """|z| of the warning: the average-acceleration rule on x'' = sigma^2 x, iterated (independent)."""
    dt, sigma = 0.01, h / 0.01
    x, v = 1.0, sigma
    a = sigma**2 * x
    for _ in range(40):
        # x1 = x + dt v + dt^2/4 (a + a1), v1 = v + dt/2 (a + a1), a1 = sigma^2 x1
        x1 = (x + dt * v + dt**2 / 4 * a) / (1 - dt**2 * sigma**2 / 4)
        a1 = sigma**2 * x1
        v, x, a = v + dt / 2 * (a + a1), x1, a1
    x_next = (x + dt * v + dt**2 / 4 * a) / (1 - dt**2 * sigma**2 / 4)
    # after 40 steps the decaying root (|z| = 1/growth) is gone to 1e-17 relative
    assert x_next / x == pytest.approx(schemes.SCHEMES["nondissipative"].growth_root(h), rel=1e-9)


def test_thick_ring_warns(capsys):
    phys = dict(youngs=42e3, density=1000.0, radius=1e-3, section="square", thickness=1e-2, tension=0.0025)
    r = ringbuckle.simulate(nodes=32, dt=1e-3, t_end=2e-3, **phys)
    assert any("not a thin ring" in w for w in r.meta["warnings"]) and "not a thin ring" in capsys.readouterr().err
    thin = ringbuckle.simulate(nodes=32, dt=1e-3, t_end=2e-3, **{**phys, "thickness": 1e-4})
    assert not any("thin ring" in w for w in thin.meta["warnings"])


# -- schemes and run control ------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(schemes.SCHEMES))
def test_every_scheme_states_its_facts(name):
    cls = schemes.SCHEMES[name]
    assert cls.name == name and cls.start_up and isinstance(cls.error_estimate, bool)
    # the growth root approaches the exact e^h as h -> 0 (both schemes are second order)
    assert abs(math.log(cls.growth_root(1e-2)) / 1e-2 - 1) < 1e-3
    r = ringbuckle.simulate(**SMALL, scheme=name)
    assert r.meta["scheme"] == name and r.meta["start_up"] == cls.start_up


def test_scheme_alias_is_the_same_run():
    a = RunParams(pressure=5.0, scheme="trapezoidal").validate()
    assert a.scheme == "nondissipative"
    assert a.result_hash() == RunParams(pressure=5.0, scheme="nondissipative").validate().result_hash()


def test_a_tracker_ends_the_run_by_raising(monkeypatch):
    """A tracker of one's own, appended to the controller's list, stops the run after 3 steps."""
    class StopAt(Tracker):
        def handle(self, ctl):
            if ctl.j == 3:
                raise FinishRun("interrupted", "three steps")
            return ctl.stepper.t

    run = Controller.run
    monkeypatch.setattr(Controller, "run", lambda self, trackers, *a: run(self, trackers + [StopAt()], *a))
    r = ringbuckle.simulate(**SMALL)
    assert r.status == "interrupted" and r.meta["steps_done"] == 3 and r.meta["message"] == "three steps"


def test_config_schemes_are_checked_against_the_registry():
    import copy
    from pathlib import Path

    import yaml

    from ringbuckle import pipeline

    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow/config/smoke.yaml").read_text())
    bad = copy.deepcopy(cfg)
    bad["long_time"]["schemes"] = ["bdf2", "leapfrog"]
    with pytest.raises(ValueError, match=r"config\['long_time'\]\['schemes'\]\[1\]: 'leapfrog' is not a time scheme"):
        pipeline.plan(bad)
