"""Nothing lost, nothing silent: interruption, resume, atomic files, bad input."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from ringbuckle.io import RunFileError, load_run
from ringbuckle.integrate.run import RunParams, simulate

PY = sys.executable
FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")


def cli(*args, **kw):
    return subprocess.run([PY, "-m", "ringbuckle", *args], capture_output=True, text=True, **kw)


@pytest.mark.parametrize("args,needle", [
    (["--pressure", "8", "--t-end", "1", "--nodes", "4"], "nodes"),
    (["--pressure", "8", "--t-end", "1", "--dt", "0"], "dt"),
    (["--pressure", "8", "--t-end", "-1"], "t_end"),
    (["--pressure", "-3", "--t-end", "1"], "pressure"),
    (["--pressure", "inf", "--t-end", "1"], "pressure"),
    (["--pressure", "8", "--t-end", "1", "--eps", "-0.1"], "eps"),
    (["--pressure", "8", "--t-end", "1", "--init", "mode", "--mode", "1"], "mode"),
    (["--pressure", "8", "--t-end", "1", "--init", "mode", "--alpha0", "0"], "alpha0"),
    (["--pressure", "8", "--t-end", "1", "--save-every", "0"], "save_every"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, args, needle):
    p = cli("simulate", *args, "--out", str(tmp_path / "r.npz"))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert needle in lines[0]
    assert not (tmp_path / "r.npz").exists()


def test_missing_output_directory_is_one_line_error(tmp_path):
    p = cli("simulate", "--pressure", "8", "--t-end", "1", "--out", str(tmp_path / "no" / "r.npz"))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "does not exist" in p.stderr


def test_sigterm_then_resume_equals_uninterrupted_run(tmp_path):
    args = ["simulate", "--pressure", "20", "--nodes", "64", "--dt", "1e-3", "--t-end", "30",
            "--seed", "2", "--save-every", "7", "--quiet", "--continue-after-contact"]
    part = tmp_path / "part.npz"
    proc = subprocess.Popen([PY, "-m", "ringbuckle", *args, "--checkpoint-seconds", "0.2",
                             "--out", str(part)], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not part.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)                 # the first checkpoint shows the run is under way
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 2.0                   # stops within a second or two
    assert proc.returncode != 0
    cut = load_run(part)
    assert cut.status == "interrupted", err
    assert 0 < cut.meta["t_reached"] < 30.0
    p = cli("simulate", "--resume", str(part), "--quiet")
    assert p.returncode == 0, p.stderr
    resumed = load_run(part)
    assert resumed.status == "completed" and resumed.state == {}
    full = tmp_path / "full.npz"
    assert cli(*args, "--checkpoint-seconds", "0.2", "--out", str(full)).returncode == 0
    ref = load_run(full)
    assert np.array_equal(resumed.t, ref.t)
    for k in FIELDS:
        # the BDF2 history and the Jacobian base point are restored, so the
        # continuation is bit for bit the same computation
        assert np.array_equal(getattr(resumed, k), getattr(ref, k)), k
    assert resumed.meta["newton"]["steps"] == ref.meta["newton"]["steps"]


def test_resume_refuses_a_completed_run(tmp_path):
    out = tmp_path / "r.npz"
    simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.05), out=out, progress=False)
    p = cli("simulate", "--resume", str(out))
    assert p.returncode == 2 and "only interrupted runs" in p.stderr


def test_crash_while_writing_leaves_no_file(tmp_path, monkeypatch):
    r = simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.05), progress=False)
    out = tmp_path / "r.npz"

    def boom(fh, **arrays):
        fh.write(b"PK\x03\x04 half a zip")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(OSError):
        r.save(out)
    assert list(tmp_path.iterdir()) == []               # neither the file nor a temp file


def test_truncated_and_foreign_files_give_clear_errors(tmp_path):
    good = tmp_path / "good.npz"
    simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.05), out=good, progress=False)
    data = good.read_bytes()
    bad = tmp_path / "truncated.npz"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match="truncated.npz"):
        load_run(bad)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, a=np.arange(3))
    with pytest.raises(RunFileError, match="not a ringbuckle run"):
        load_run(foreign)
    p = cli("simulate", "--resume", str(bad))
    assert p.returncode == 2 and "truncated.npz" in p.stderr and "Traceback" not in p.stderr


def test_failed_run_is_saved_with_reason(tmp_path):
    out = tmp_path / "f.npz"
    p = cli("simulate", "--pressure", "8", "--nodes", "32", "--t-end", "0.05", "--max-newton-iter", "1",
            "--out", str(out))
    assert p.returncode == 1
    r = load_run(out)
    assert r.status == "failed" and "failed" in r.meta["message"]
    assert r.t[0] == 0.0


def test_meta_records_provenance(tmp_path):
    out = tmp_path / "r.npz"
    simulate(RunParams(pressure=5, nodes=16, dt=0.01, t_end=0.05), out=out, progress=False)
    m = load_run(out).meta
    for key in ("params", "status", "params_hash", "package_version", "git_commit", "newton", "wall_time"):
        assert key in m
    assert m["params"]["pressure"] == 5
