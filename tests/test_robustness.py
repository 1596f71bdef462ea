"""Round two of "nothing lost, nothing silent": an adversarial probe of the command line, the pipeline and signals, as tests.

Malformed invocations (table-driven, in-process through ``ringbuckle.cli.main``
plus a few real processes), a signal during the final save, two writers on one
output, stale temporaries, a full disk, resume preconditions, contact edge
cases, the dt * sigma_max warning, the O(1) mode selection against brute
force, the config cross-key checks, and kill -9 of snakemake followed by the
README's recovery commands.
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from ringbuckle import io as rio
from ringbuckle import pipeline
from ringbuckle.cli import main
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.theory import linear

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "OPENBLAS_NUM_THREADS": "1"}


def run_main(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:            # argparse errors exit from parse_args
        code = exc.code
    return code, capsys.readouterr().err


def assert_one_line_exit_2(code, err):
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err


# ---------------------------------------------------------------- malformed invocations
GENERIC_BAD = ["nan", "inf", "-inf", "abc", ""]
# per flag: the values beyond the generic ones that must be refused (negative, zero, huge, tiny);
# the others (e.g. pressure 0, eps 0, save-every 1e9) are legal runs and not in this table
SIM_BAD = {
    "--pressure": ["-1", "-1e-3", "1e300"],
    "--nodes": ["-1", "0", "7", "1000000000000", "1e3", "1.5"],
    "--dt": ["-1e-3", "0", "1e300", "1e-320", "1e-300"],
    "--t-end": ["-1", "0", "1e300", "1e-320"],
    "--eps": ["-1e-3", "1", "1e300"],
    "--seed": ["-1", "1e300", "0.5"],
    "--save-every": ["-1", "0", "1e3"],
    "--contact-distance": ["-1e-3", "100", "1e300"],
    "--max-newton-iter": ["-1", "0"],
    "--checkpoint-seconds": ["-1", "0"],
}
MODE_BAD = {"--mode": ["-1", "0", "1", "17", "1000000", "2.5"], "--alpha0": ["-0.01", "0", "1e300", "2"]}
BASE = ["simulate", "--pressure", "5", "--t-end", "0.01", "--quiet"]
SIM_CASES = ([(flag, v, []) for flag, vals in SIM_BAD.items() for v in vals + GENERIC_BAD]
             + [(flag, v, ["--init", "mode", "--nodes", "64"]) for flag, vals in MODE_BAD.items()
                for v in vals + GENERIC_BAD])


@pytest.mark.parametrize("flag,value,extra", SIM_CASES, ids=[f"{f}={v}" for f, v, _ in SIM_CASES])
def test_simulate_bad_number_is_one_line_exit_2_and_no_file(tmp_path, monkeypatch, capsys, flag, value, extra):
    monkeypatch.chdir(tmp_path)
    code, err = run_main(BASE + extra + ["--out", "o.npz", flag, value], capsys)
    assert_one_line_exit_2(code, err)
    assert list(tmp_path.iterdir()) == []


CONFLICTS = [
    (["--init", "noise", "--mode", "3"], "--mode"),
    (["--init", "noise", "--alpha0", "0.2"], "--alpha0"),
    (["--init", "mode", "--eps", "0.3", "--seed", "7"], "--eps"),
    (["--out", "{d}/"], "directory"),
    (["--out", "{d}"], "directory"),
    (["--out", "{d}/missing/o.npz"], "does not exist"),
    (["--out", "{d}/afile/o.npz"], "not a directory"),
]


@pytest.mark.parametrize("args,needle", CONFLICTS, ids=[" ".join(a) for a, _ in CONFLICTS])
def test_conflicting_flags_and_bad_paths(tmp_path, capsys, args, needle):
    (tmp_path / "afile").write_text("x")
    argv = BASE + [a.format(d=tmp_path) for a in args]
    if "--out" not in args:
        argv += ["--out", str(tmp_path / "o.npz")]
    code, err = run_main(argv, capsys)
    assert_one_line_exit_2(code, err)
    assert needle in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


@pytest.fixture(scope="module")
def interrupted_run(tmp_path_factory):
    """A small run file with status `interrupted` (a checkpoint), made by stopping the loop early."""
    d = tmp_path_factory.mktemp("interrupted")
    out = d / "r.npz"
    params = RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.2)
    # a resumable file carries the solver history: make one as SIGTERM would, after one step
    import ringbuckle.integrate.run as run_mod

    class Stop(run_mod._Interrupt):
        def __enter__(self):
            super().__enter__()
            self.signal = "SIGTERM"
            return self
    orig = run_mod._Interrupt
    run_mod._Interrupt = Stop
    try:
        r = simulate(params, out=out, progress=False)
    finally:
        run_mod._Interrupt = orig
    assert r.status == "interrupted"
    return out


@pytest.mark.parametrize("args", [["--pressure", "50"], ["--nodes", "128"], ["--t-end", "44"],
                                  ["--out", "other.npz"], ["--init", "mode"], ["--continue-after-contact"]])
def test_resume_refuses_other_flags(tmp_path, monkeypatch, capsys, interrupted_run, args):
    """--resume runs the file's own parameters into the same file: other run flags are refused."""
    r = tmp_path / "r.npz"
    shutil.copy(interrupted_run, r)
    before = r.read_bytes()
    monkeypatch.chdir(tmp_path)
    code, err = run_main(["simulate", "--resume", str(r)] + args, capsys)
    assert_one_line_exit_2(code, err)
    assert "--resume" in err and args[0] in err
    assert r.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["r.npz"]


def test_resume_of_a_text_file_names_it(tmp_path, capsys):
    txt = tmp_path / "notes.npz"
    txt.write_text("hello\n")
    code, err = run_main(["simulate", "--resume", str(txt)], capsys)
    assert_one_line_exit_2(code, err)
    assert "notes.npz" in err and "pickle" not in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories anyway")
def test_resume_in_read_only_directory_refuses_before_computing(tmp_path, capsys, interrupted_run):
    d = tmp_path / "ro"
    d.mkdir()
    shutil.copy(interrupted_run, d / "r.npz")
    d.chmod(0o555)
    try:
        code, err = run_main(["simulate", "--resume", str(d / "r.npz"), "--quiet"], capsys)
    finally:
        d.chmod(0o755)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "not writable" in err


def test_resume_checks_writable_before_computing(tmp_path, monkeypatch, interrupted_run):
    """As root the directory check cannot be exercised by chmod: check the order by a stub."""
    import ringbuckle.integrate.run as run_mod

    calls = []
    monkeypatch.setattr(run_mod, "check_writable", lambda p: calls.append("check") or (_ for _ in ()).throw(
        rio.OutputError(30, f"cannot write {p}: read-only", str(p))))
    monkeypatch.setattr(run_mod, "_simulate", lambda *a: calls.append("compute"))
    with pytest.raises(rio.OutputError, match="r.npz"):
        run_mod.resume(interrupted_run, progress=False)
    assert calls == ["check"]


THEORY_BAD = GENERIC_BAD + ["1e300", "1e101"]
UNITS_BASE = ["units", "--youngs", "42e3", "--density", "1000", "--radius", "0.024", "--section", "square",
              "--thickness", "1e-3"]
UNITS_FLAGS = ["--youngs", "--density", "--radius", "--thickness", "--tension"]
UNITS_CASES = ([(f, v) for f in UNITS_FLAGS for v in GENERIC_BAD + ["-1", "0"]]
               + [("--thickness", "1e100"), ("--thickness", "1e-100"), ("--radius", "1e120"),
                  ("--tension", "1e200"), ("--youngs", "1e-300")])


@pytest.mark.parametrize("value", THEORY_BAD)
def test_theory_bad_pressure(capsys, value):
    code, err = run_main(["theory", "--pressure", value], capsys)
    assert_one_line_exit_2(code, err)


@pytest.mark.parametrize("flag,value", UNITS_CASES, ids=[f"{f}={v}" for f, v in UNITS_CASES])
def test_units_bad_number(capsys, flag, value):
    code, err = run_main(UNITS_BASE + ["--tension", "0.0265", flag, value], capsys)
    assert_one_line_exit_2(code, err)


def test_units_extreme_but_legal_inputs_answer_at_once(capsys):
    """E = 1e308 Pa makes P ~ 1e-300: stable, and eq:Sigma's n_c -> 1 (n_c^2 = 1 + P/2 + O(P^2))."""
    code, _ = run_main(UNITS_BASE[:2] + ["1e308"] + UNITS_BASE[3:] + ["--tension", "0.0265", "--json"], capsys)
    assert code == 0


@pytest.mark.parametrize("argv", [
    ["simulate", "--dt", "-1e-3", "--pressure", "5", "--t-end", "1", "--out", "o.npz"],
    ["simulate", "--pressure", "-inf", "--t-end", "1", "--out", "o.npz"],
    ["theory", "--pressure", "1e308"],
    ["units"] + UNITS_BASE[1:] + ["--tension", "1e200"],
])
def test_real_process_one_line_exit_2(tmp_path, argv):
    p = subprocess.run([sys.executable, "-m", "ringbuckle"] + argv, cwd=tmp_path, env=ENV,
                       capture_output=True, text=True, timeout=120)
    assert_one_line_exit_2(p.returncode, p.stderr)
    assert "expected one argument" not in p.stderr
    assert list(tmp_path.iterdir()) == []


def test_negative_values_are_read_as_values(capsys, tmp_path):
    """`--dt -1e-3` and `--dt=-1e-3` give the same message: the value is refused, not the syntax."""
    msgs = [run_main(BASE + ["--out", str(tmp_path / "o.npz"), *form], capsys)[1]
            for form in (["--dt", "-1e-3"], ["--dt=-1e-3"])]
    assert msgs[0] == msgs[1] and "dt must be > 0" in msgs[0]


# ---------------------------------------------------------------- theory in O(1)
def _brute_force_most_unstable(P):
    """The definition: argmax of eq:Sigma over every unstable integer n (first maximum)."""
    n = np.arange(2, int(math.isqrt(int(P) + 1)) + 3)
    s2 = n**2 * (n**2 - 1.0) / (n**2 + 1.0) * (P - (n**2 - 1.0))
    if not (s2 > 0).any():
        return 0, 0.0, []
    k = int(np.argmax(s2))
    return int(n[k]), float(np.sqrt(s2[k])), [int(m) for m in n[s2 > 0]]


def test_window_mode_selection_equals_brute_force():
    """Every P on a log grid to 1e4, plus every switch pressure (ties) and p_n (onsets) +- 1 ulp."""
    P = list(np.geomspace(1e-3, 1e4, 3000)) + [3.0, 3.0001, 5.6, 10.5]
    for n in range(2, 100):
        for p in (float(linear.switch_pressure(n)), n * n - 1.0):
            P += [p, np.nextafter(p, 0), np.nextafter(p, np.inf)]
    for p in P:
        n_star, sig = linear.most_unstable_mode(p)
        bn, bs, bmodes = _brute_force_most_unstable(p)
        # the window evaluates the same sigma2 expression, so n* and sigma agree exactly
        assert (n_star, sig) == (bn, bs), p
        assert list(linear.unstable_modes(p)) == bmodes, p


def test_huge_pressure_answers_at_once(capsys):
    """P = 1e20 used to loop over 1e10 modes; now n* sits beside n_c ~ (P/2)^(1/2) (eqn:nDim)."""
    code, _ = run_main(["theory", "--pressure", "1e20", "--json"], capsys)
    assert code == 0
    n_star, sig = linear.most_unstable_mode(1e20)
    # n_c^2 = (P + 3)/2 + O(1/P); the integer maximiser is within one of n_c
    assert abs(n_star - math.sqrt(1e20 / 2)) <= 2
    assert sig == pytest.approx(1e20 / 2, rel=1e-12)   # sigma_max = P/2 - 1/2 + O(1/P)
    assert abs(len(linear.unstable_modes(1e20)) - 1e10) <= 2   # n = 2 .. (P + 1)^(1/2)


# ---------------------------------------------------------------- run control
def test_self_intersecting_start_is_contact_at_t0():
    """eqn:WNA_IC with alpha0 = 0.5, n = 4 crosses itself: contact at t = 0, no step taken."""
    r = simulate(RunParams(pressure=20, nodes=64, init="mode", mode=4, alpha0=0.5, dt=1e-3, t_end=0.01),
                 progress=False)
    assert r.status == "contact" and r.meta["contact_time"] == 0.0 and r.t.tolist() == [0.0]


def test_growth_step_warning_is_recorded(capsys):
    """dt sigma_max = 0.1 * 499 ~ 50 at P = 1000 (eq:Sigma): BDF2 cannot grow the mode; say so."""
    r = simulate(RunParams(pressure=1000, nodes=32, dt=0.1, t_end=0.2), progress=False)
    assert len(r.meta["warnings"]) == 1 and "dt * sigma_max" in r.meta["warnings"][0]
    assert "dt * sigma_max" in capsys.readouterr().err
    assert simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.02), progress=False).meta["warnings"] == []


def test_bdf2_growth_factor_behind_the_warning_threshold():
    """The threshold's numbers: BDF2-twice on x'' = sigma^2 x (eq:vxdef) grows by
    z = (2 + sqrt(1 + 2h)) / (3 - 2h) per step; check by iterating the scheme itself."""
    for h, excess in ((0.5, 0.07), (1.0, 0.32)):
        dt, sigma = 0.01, h / 0.01
        x = [1.0, np.exp(sigma * dt), np.exp(2 * sigma * dt)]
        v = [sigma * xi for xi in x]
        for _ in range(60):
            # solve (3x - 4x1 + x0)/(2dt) = v,  (3v - 4v1 + v0)/(2dt) = sigma^2 x  for x, v
            a = np.array([[3 / (2 * dt), -1.0], [-sigma**2, 3 / (2 * dt)]])
            b = np.array([(4 * x[-1] - x[-2]) / (2 * dt), (4 * v[-1] - v[-2]) / (2 * dt)])
            xn, vn = np.linalg.solve(a, b)
            x.append(xn)
            v.append(vn)
        rate = np.log(x[-1] / x[-2]) / dt
        assert rate / sigma - 1 == pytest.approx(excess, abs=0.01)  # the numbers in GROWTH_STEP_WARN's comment


def test_two_writers_second_refuses(tmp_path, capsys):
    out = tmp_path / "same.npz"
    with rio.output_lock(out):
        code, err = run_main(BASE + ["--out", str(out)], capsys)
    assert_one_line_exit_2(code, err)
    assert "another process" in err and not out.exists()
    assert run_main(BASE + ["--out", str(out)], capsys)[0] == 0     # released: runs
    assert rio.load_run(out).status == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same.npz"]   # lock file removed


def test_two_writer_processes(tmp_path):
    """A real writer holds the lock for its whole run; a second process refuses with exit 2."""
    out = tmp_path / "same.npz"
    a = subprocess.Popen([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "2", "--nodes", "64",
                          "--t-end", "1000", "--save-every", "1000", "--quiet", "--out", str(out)], env=ENV, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 60
        while not rio.lock_path(out).exists() and time.time() < deadline:
            time.sleep(0.05)
        b = subprocess.run([sys.executable, "-m", "ringbuckle"] + BASE + ["--out", str(out)], env=ENV,
                           capture_output=True, text=True, timeout=120)
        assert_one_line_exit_2(b.returncode, b.stderr)
        assert "another process" in b.stderr
    finally:
        a.send_signal(signal.SIGTERM)
        a.wait(timeout=60)
    assert rio.load_run(out).status == "interrupted"     # A's own checkpoint, not B's


def test_stale_temporaries_of_the_output_are_removed(tmp_path):
    out = tmp_path / "r.npz"
    stale = tmp_path / ".r.npz.ab_cd123.tmp"     # left by a SIGKILL during a checkpoint
    other = tmp_path / ".q.npz.ab_cd123.tmp"     # another output's: not ours to touch
    stale.write_bytes(b"x" * 1000)
    other.write_bytes(b"x")
    simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.02), out=out, progress=False)
    assert not stale.exists() and other.exists() and rio.load_run(out).status == "completed"


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_during_final_save_keeps_the_run(tmp_path, sig):
    """The probe's case: signal when the final save's temporary file appears; the save completes."""
    out = tmp_path / "x.npz"
    p = subprocess.Popen([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "2", "--init", "mode",
                          "--mode", "2", "--alpha0", "0.01", "--nodes", "256", "--t-end", "3", "--quiet",
                          "--checkpoint-seconds", "1e9", "--out", str(out)],
                         env=ENV, stderr=subprocess.PIPE, text=True)
    hit = False
    while p.poll() is None:
        if any(rio._temporaries(out)):
            p.send_signal(sig)
            hit = True
            break
        time.sleep(0.001)
    _, err = p.communicate(timeout=120)
    assert hit, "the final save was not observed"
    assert p.returncode == 0, err
    r = rio.load_run(out)
    assert r.status == "completed" and r.t[-1] == pytest.approx(3.0)
    assert "received after the run ended" in err and "Traceback" not in err
    assert sorted(x.name for x in tmp_path.iterdir()) == ["x.npz"]


def _tmpfs(path, size="1m"):
    path.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                       capture_output=True, text=True)
    return p.returncode == 0, p.stderr.strip()


def test_full_disk_gives_one_line_naming_the_file(tmp_path):
    disk = tmp_path / "disk"
    ok, why = _tmpfs(disk)
    if not ok:
        pytest.skip(f"cannot mount a 1 MiB tmpfs here: {why}")
    try:
        out = disk / "big.npz"           # 101 frames x 9 arrays x 256 nodes x 8 B = 1.9 MB > 1 MiB
        p = subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "5", "--nodes", "256",
                            "--dt", "0.01", "--t-end", "1", "--quiet", "--out", str(out)],
                           env=ENV, capture_output=True, text=True, timeout=120)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 1 and len(lines) == 1, p.stderr
        assert "big.npz" in lines[0] and "No space left on device" in lines[0]
        assert list(disk.iterdir()) == []        # neither a truncated file nor a temporary
    finally:
        subprocess.run(["umount", str(disk)])


def test_checkpoint_on_a_full_disk_warns_and_runs_on(tmp_path, monkeypatch, capsys):
    """A failed checkpoint is one warning line naming the file; the run goes on (and is returned)."""
    def full(self, path):
        raise rio.OutputError(28, f"cannot write {path}: No space left on device", str(path))
    monkeypatch.setattr(rio.RunResult, "save", full)
    out = tmp_path / "c.npz"
    params = RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.05, checkpoint_seconds=1e-9)
    with pytest.raises(rio.OutputError, match="c.npz"):
        simulate(params, out=out, progress=False)
    err = capsys.readouterr().err
    assert err.count("checkpoint not written") == 5 and "c.npz" in err


# ---------------------------------------------------------------- pipeline
@pytest.fixture
def smoke_cfg():
    return yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())


@pytest.mark.parametrize("edit,key", [
    (lambda c: c["zoology"].update(pressures=[2]), "config['zoology']['pressures'][0]"),
    (lambda c: c["mode_selection"].update(pressures=[3]), "config['mode_selection']['pressures'][0]"),
    (lambda c: c["length"].update(resolution_pressure=1.5), "config['length']['resolution_pressure']"),
    (lambda c: c["resolution"].update(dt=1.0), "resolution"),
    (lambda c: c["seeded"].update(lambda_mode=4), "config['seeded']['lambda_mode']"),
    (lambda c: c["growth"].update(cases=[{"n": 3, "pressure": 5}]), "config['growth']['cases'][0]"),
    (lambda c: c["growth"].update(cases=[{"n": 3, "pressure": 8}]), "config['growth']['cases'][0]"),
    (lambda c: c["seeded"].update(area_check_nodes=[8]), "seeded.area_check_nodes"),
])
def test_config_cross_key_checks_name_the_key(smoke_cfg, edit, key):
    pipeline.check_config(smoke_cfg)        # the smoke config itself passes
    edit(smoke_cfg)
    with pytest.raises(ValueError) as exc:
        pipeline.check_config(smoke_cfg)
    assert key in str(exc.value) and "\n" not in str(exc.value)


def test_config_strings_from_the_command_line_are_parsed():
    """What `--config 'noise={eps: 0.005}'` hands over, made data again before validation."""
    cfg = {"noise": {"eps": "0.005"}, "root": "smoke", "resolution": {"dt": "1e-3", "nodes": "64"}}
    assert pipeline.parse_config_strings(cfg) == {"noise": {"eps": 0.005}, "root": "smoke",
                                                  "resolution": {"dt": 1e-3, "nodes": 64}}


def test_partial_with_other_solver_options_is_not_resumed(tmp_path, interrupted_run):
    """_same_params compares the result hash: continue_after_contact or contact_distance differ -> rerun."""
    from ringbuckle.pipeline.execute import _same_params
    from ringbuckle.pipeline.specs import run_params

    params = rio.load_run(interrupted_run).params
    spec = {"init": "noise", "pressure": 5.0, "nodes": 16, "dt": 0.01, "t_end": 0.2, "eps": 5e-3, "seed": 0,
            "mode": None, "alpha0": None, "save_every": 1, "start": "consistent"}
    assert _same_params(params, run_params(spec, {})[0])
    assert not _same_params(params, run_params(spec, {"continue_after_contact": True})[0])
    assert not _same_params(params, run_params(spec, {"contact_distance": 0.02})[0])
    assert not _same_params(params, run_params({**spec, "seed": 1}, {})[0])


def test_pipeline_waits_for_an_orphan_and_keeps_its_result(tmp_path):
    """After kill -9 of snakemake, its job runs on; the rerun's job waits for it and keeps the file."""
    spec = {"init": "noise", "pressure": 5.0, "nodes": 16, "dt": 0.01, "t_end": 0.05, "eps": 5e-3, "seed": 0,
            "mode": None, "alpha0": None, "save_every": 1, "start": "consistent"}
    out = tmp_path / "run.npz"
    import threading

    log = tmp_path / "log.txt"
    results = []
    with open(log, "w") as fh:
        with rio.output_lock(out):           # the orphan holds the lock ...
            t = threading.Thread(target=lambda: results.append(pipeline.simulate(spec, out, {}, log=fh)))
            t.start()
            time.sleep(0.5)
            assert t.is_alive()              # ... and the rerun's job waits for it
            simulate(RunParams(pressure=5.0, nodes=16, dt=0.01, t_end=0.05), progress=False).save(out)
        t.join(timeout=60)                   # the orphan released the lock with its file in place
    assert results == [0]
    assert "completed by another process" in log.read_text()


@pytest.mark.slow
def test_kill_9_of_snakemake_then_the_readme_commands_finish(tmp_path):
    """README: after kill -9 of snakemake, `snakemake --unlock` then the same command finishes."""
    repo = tmp_path / "repo"
    shutil.copytree(ROOT, repo, ignore=shutil.ignore_patterns(".git", ".snakemake", "runs", "logs", "smoke",
                                                                "__pycache__", "*.npz", "results", "figures"))
    cfg = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())
    cfg["root"] = "smoke"
    cfg["resolution"] = {"nodes": 256, "dt": 1e-3}  # a run long enough to be killed in the middle
    (repo / "cfg.yaml").write_text(yaml.safe_dump(cfg))
    rid = pipeline.plan(cfg)["zoology"][2][0]        # P = 128, the longest run
    target = pipeline.Layout("smoke").run(rid)
    # the target first: --configfile takes every following word
    snake = [str(Path(sys.executable).with_name("snakemake")), target, "-j1", "--configfile", "cfg.yaml"]
    env = {**ENV, "PYTHONPATH": str(repo / "src")}
    first = subprocess.Popen(snake, cwd=repo, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lock = repo / rio.lock_path(target)
    deadline = time.time() + 120
    while not lock.exists() and time.time() < deadline and first.poll() is None:
        time.sleep(0.05)
    assert lock.exists(), "the simulate_ring job did not start"
    first.send_signal(signal.SIGKILL)                # the job runs on as an orphan
    first.wait()
    unlock = subprocess.run(snake + ["--unlock"], cwd=repo, env=env, capture_output=True, text=True)
    assert unlock.returncode == 0, unlock.stderr
    again = subprocess.run(snake, cwd=repo, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    run = rio.load_run(repo / target)
    assert run.status in ("completed", "contact") and run.params["nodes"] == 256
    done = subprocess.run(snake + ["-n"], cwd=repo, env=env, capture_output=True, text=True)
    assert "Nothing to be done" in done.stdout + done.stderr


def test_resume_on_a_read_only_filesystem_refuses_before_computing(tmp_path, interrupted_run):
    """The probe's EROFS case, on a real read-only mount: one line naming the file, nothing computed."""
    disk = tmp_path / "ro"
    ok, why = _tmpfs(disk, size="4m")
    if not ok:
        pytest.skip(f"cannot mount a tmpfs here: {why}")
    try:
        shutil.copy(interrupted_run, disk / "r.npz")
        before = (disk / "r.npz").read_bytes()
        subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True)
        p = subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--resume", str(disk / "r.npz"),
                            "--quiet"], env=ENV, capture_output=True, text=True, timeout=120)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 1 and len(lines) == 1 and "r.npz" in lines[0] and "not writable" in lines[0]
        assert (disk / "r.npz").read_bytes() == before
    finally:
        subprocess.run(["umount", str(disk)])


# ---------------------------------------------------------------- issue 23: files read, outputs, config
@pytest.fixture(scope="module")
def small_run_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("small") / "r.npz"
    simulate(RunParams(pressure=12, nodes=32, dt=0.01, t_end=0.1), out=out, progress=False)
    return out


def _edited(src, dst, edit_meta=None, **arrays):
    """A copy of a run file written through RunResult.save (so its digest is right) with changes."""
    run = rio.load_run(src)
    for k, v in arrays.items():
        setattr(run, k, v)
    if edit_meta:
        edit_meta(run.meta)
    run.save(dst)
    return dst


@pytest.mark.parametrize("cmd", ["plot", "animate"])
@pytest.mark.parametrize("case", ["same", "symlink", "npz_symlink"])
def test_output_never_overwrites_the_input_run(tmp_path, capsys, small_run_file, cmd, case):
    """`animate run.gif -o run.gif`, `plot run.png -o run.png`, -o a symlink to the run: refused, run intact."""
    suffix = ".png" if cmd == "plot" else ".gif"
    run = tmp_path / (f"run{suffix}" if case == "same" else "r.npz")
    shutil.copy(small_run_file, run)
    out = run
    if case != "same":
        out = tmp_path / f"link{suffix}"
        out.symlink_to(run if case == "symlink" else tmp_path / "elsewhere.npz")   # -o resolves to a .npz
    before = run.read_bytes()
    code, err = run_main([cmd, str(run), "-o", str(out)] + (["--quiet"] if cmd == "animate" else []), capsys)
    assert_one_line_exit_2(code, err)
    assert "never overwritten" in err
    assert run.read_bytes() == before and not (tmp_path / "elsewhere.npz").exists()


def test_output_onto_another_run_file_is_refused(tmp_path, capsys, small_run_file):
    other = tmp_path / "other.png"
    shutil.copy(small_run_file, other)               # a run file under a figure's name
    before = other.read_bytes()
    code, err = run_main(["plot", str(small_run_file), "-o", str(other)], capsys)
    assert_one_line_exit_2(code, err)
    assert other.read_bytes() == before


@pytest.mark.parametrize("cmd", ["plot", "animate", "resume", "load_run"])
@pytest.mark.parametrize("case,needle", [
    ("all_nan", "nothing to draw"),
    ("zero_snapshots", "no snapshots"),
    ("meta_list", "meta is a JSON list"),
    ("contact_time_str", "contact_time"),
    ("radius_str", "physical.radius"),
    ("pressure_str", "params.pressure"),
    ("youngs_str", "physical.inputs.youngs"),
    ("contact_time_nan", "contact_time"),
])
def test_bad_run_files_are_one_line_errors(tmp_path, capsys, small_run_file, cmd, case, needle):
    """Item 8 and 12: each a one-line error naming what is wrong with the file (no raw library message)."""
    bad = tmp_path / "bad.npz"
    run = rio.load_run(small_run_file)
    phys = {"radius": 0.01, "t_star": 0.02, "P": 12.0, "inputs": {"youngs": 1e6, "section": "square"}}
    if case == "all_nan":
        _edited(small_run_file, bad, x=np.full_like(run.x, np.nan), y=np.full_like(run.y, np.nan))
        if cmd in ("resume", "load_run"):
            needle = "status is 'completed'" if cmd == "resume" else None
    elif case == "zero_snapshots":
        arrays = {k: getattr(run, k)[:0] for k in ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam")
                  + rio.ENERGY_FIELDS if getattr(run, k) is not None}
        _edited(small_run_file, bad, **arrays)
    elif case == "meta_list":
        with np.load(small_run_file) as d:
            arrays = {k: d[k] for k in d.files}
        arrays["meta"] = np.array(json.dumps([1, 2]))
        np.savez(bad, **arrays)
    else:
        edit = {"contact_time_str": lambda m: m.update(contact_time="abc"),
                "contact_time_nan": lambda m: m.update(contact_time=float("nan")),
                "radius_str": lambda m: m.update(physical={**phys, "radius": "abc"}),
                "youngs_str": lambda m: m.update(physical={**phys, "inputs": {"youngs": "42e3"}}),
                "pressure_str": lambda m: m["params"].update(pressure="abc")}[case]
        _edited(small_run_file, bad, edit_meta=edit)
    if cmd == "load_run":
        if needle is None:
            assert np.isnan(rio.load_run(bad).x).all()
            return
        with pytest.raises(rio.RunFileError, match=needle.replace(".", r"\.")) as exc:
            rio.load_run(bad)
        assert "\n" not in str(exc.value)
        return
    argv = {"plot": ["plot", str(bad), "-o", str(tmp_path / "o.png")],
            "animate": ["animate", str(bad), "-o", str(tmp_path / "o.gif"), "--quiet"],
            "resume": ["simulate", "--resume", str(bad)]}[cmd]
    code, err = run_main(argv, capsys)
    assert_one_line_exit_2(code, err)
    assert needle in err
    for raw in ("Axis limits", "could not convert", "Unknown format code", "object has no attribute"):
        assert raw not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npz"]


def test_resume_of_an_interrupted_file_without_solver_history(tmp_path, capsys, small_run_file):
    bad = _edited(small_run_file, tmp_path / "i.npz", edit_meta=lambda m: m.update(status="interrupted"))
    code, err = run_main(["simulate", "--resume", str(bad)], capsys)
    assert_one_line_exit_2(code, err)
    assert "without the solver history" in err and "only interrupted runs" not in err


def test_yaml_alias_bomb_in_config_is_refused_at_once():
    """Item 7: nine nested anchors (9^9 ~ 3.9e8 leaves if expanded), as Snakemake hands them over."""
    from snakemake.cli import parse_config

    text = "{l0: &a0 [x,x,x,x,x,x,x,x,x]" + "".join(
        f", l{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)) + "}"
    cfg = parse_config([f"bomb={text}"])
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="alias") as exc:
        pipeline.parse_config_strings(cfg)
    assert time.perf_counter() - t0 < 1.0            # the probe: > 60 s before the fix
    assert "\n" not in str(exc.value)
    with pytest.raises(ValueError, match="alias"):   # the same bomb inside a quoted string leaf
        pipeline.parse_config_strings({"noise": text})
    # an ordinary asterisk is just text
    assert pipeline.parse_config_strings({"note": "a * b"}) == {"note": "a * b"}


@pytest.mark.parametrize("root,ok", [("/", False), ("../../etc", False), ("a/../../x", False),
                                     ("smoke", True), (".", True), ("a/../b", True)])
def test_root_outside_the_working_tree_is_refused(tmp_path, root, ok):
    from ringbuckle.pipeline.config import check_root

    if ok:
        assert check_root({"root": root}, cwd=tmp_path) == root
    else:
        with pytest.raises(ValueError, match="allow_outside_root") as exc:
            check_root({"root": root}, cwd=tmp_path)
        assert "\n" not in str(exc.value)
        assert check_root({"root": root, "allow_outside_root": True}, cwd=tmp_path) == root


def test_root_through_a_symlink_out_of_the_tree_is_refused(tmp_path):
    from ringbuckle.pipeline.config import check_root

    (tmp_path / "work").mkdir()
    (tmp_path / "work" / "out").symlink_to(tmp_path)
    with pytest.raises(ValueError, match="outside the working directory"):
        check_root({"root": "out"}, cwd=tmp_path / "work")


def test_snakemake_refuses_root_slash_before_any_job(tmp_path):
    p = subprocess.run([str(Path(sys.executable).with_name("snakemake")), "-n", "--configfile",
                        "workflow/config/smoke.yaml", "--config", "root=/"], cwd=ROOT, env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode != 0 and "allow_outside_root" in p.stdout + p.stderr


def test_a_directory_at_the_partial_files_name_fails_the_run_in_one_line(tmp_path):
    """Issue 23 (probe of session 4): a directory where the partial run file goes is named, not deleted."""
    import io as _io

    from ringbuckle.pipeline.execute import partial_path

    spec = {"init": "noise", "pressure": 5.0, "nodes": 16, "dt": 0.01, "t_end": 0.05, "eps": 5e-3, "seed": 0,
            "mode": None, "alpha0": None, "save_every": 1, "start": "consistent"}
    out = tmp_path / "run.npz"
    blocker = partial_path(out)
    blocker.mkdir()
    (blocker / "keep.txt").write_text("mine")
    log = _io.StringIO()
    assert pipeline.simulate(spec, out, {}, log=log) == 1
    assert "is a directory" in log.getvalue() and "Traceback" not in log.getvalue()
    assert (blocker / "keep.txt").read_text() == "mine" and not out.exists()


def test_sigterm_while_the_run_is_set_up_leaves_a_resumable_file(tmp_path, monkeypatch):
    """A SIGTERM between taking the output's lock and the first step (the ring, the consistent
    start) used to kill the process with no file (test_two_writer_processes saw it once under
    load); the handlers now come first, so the run stops at its first step, interrupted, and
    resuming it gives the run an uninterrupted process gives (same frames to the last bit:
    the resume path is the one every checkpoint takes)."""
    from ringbuckle.integrate import run as run_mod

    real_start = run_mod._start

    def start_then_signal(*args):
        out = real_start(*args)
        os.kill(os.getpid(), signal.SIGTERM)     # delivered now, inside the handlers' scope
        return out

    params = RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.1)
    out = tmp_path / "r.npz"
    monkeypatch.setattr(run_mod, "_start", start_then_signal)
    res = simulate(params, out=out, progress=False)
    assert res.status == "interrupted" and rio.load_run(out).status == "interrupted"
    monkeypatch.setattr(run_mod, "_start", real_start)
    resumed = run_mod.resume(out, progress=False)
    whole = simulate(params, progress=False)
    assert resumed.status == whole.status == "completed"
    np.testing.assert_array_equal(resumed.x, whole.x)
