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


# ------------------------------------------------- the integrity of every file read (issue 23)
import json  # noqa: E402
import os  # noqa: E402
import shutil  # noqa: E402
from pathlib import Path  # noqa: E402

from ringbuckle import io as rio  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
SMALL = RunParams(pressure=12, nodes=32, dt=0.01, t_end=0.1)


@pytest.fixture
def small_run(tmp_path):
    out = tmp_path / "r.npz"
    simulate(SMALL, out=out, progress=False)
    return out


def _rewrite(src, dst, **changes):
    """Copy a run file with some arrays replaced and its meta untouched (digest included)."""
    with np.load(src) as d:
        arrays = {k: d[k] for k in d.files}
    arrays.update(changes)
    np.savez(dst, **arrays)
    return dst


def test_digest_is_the_sha256_of_the_arrays(small_run):
    """The digest written is hashlib's SHA-256 of name:dtype:shape; + C bytes, in sorted order."""
    import hashlib

    meta = rio.load_run(small_run).meta
    h = hashlib.sha256()
    with np.load(small_run) as d:
        for k in sorted(d.files):
            if k != "meta":
                a = d[k]
                h.update(f"{k}:{a.dtype.str}:{a.shape};".encode() + a.tobytes())
    assert meta[rio.DIGEST_KEY] == h.hexdigest()                # the reference: hashlib on the file
    assert rio.verify_run(small_run)[rio.DIGEST_KEY] == h.hexdigest()


@pytest.mark.parametrize("reader", ["load_run", "verify_run", "plot", "animate", "resume"])
def test_tampered_arrays_with_right_meta_are_refused(tmp_path, small_run, reader):
    """The probe's kept copy: x, y scaled by 1.5, meta unchanged -> refused in one line by every reader."""
    with np.load(small_run) as d:
        x, y = d["x"], d["y"]
    bad = _rewrite(small_run, tmp_path / "bad.npz", x=1.5 * x, y=1.5 * y)
    if reader in ("load_run", "verify_run"):
        with pytest.raises(RunFileError, match="do not match the digest") as exc:
            getattr(rio, reader)(bad)
        assert "\n" not in str(exc.value) and exc.value.path == bad
        return
    argv = {"plot": ["plot", str(bad), "-o", str(tmp_path / "o.png")],
            "animate": ["animate", str(bad), "-o", str(tmp_path / "o.gif"), "--quiet"],
            "resume": ["simulate", "--resume", str(bad)]}[reader]
    p = cli(*argv, env=ENV)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and "do not match the digest" in lines[0], p.stderr
    assert sorted(f.name for f in tmp_path.iterdir()) == ["bad.npz", "r.npz"]     # nothing written


def test_a_file_without_digest_is_read_as_before(tmp_path, small_run):
    """Policy: run files older than the digest load (zip CRC only) with the same arrays."""
    ref = rio.load_run(small_run)
    with np.load(small_run) as d:
        meta = json.loads(str(d["meta"]))
    del meta[rio.DIGEST_KEY]
    old = _rewrite(small_run, tmp_path / "old.npz", meta=np.array(json.dumps(meta)))
    run = rio.load_run(old)
    assert rio.DIGEST_KEY not in run.meta and rio.DIGEST_KEY not in rio.verify_run(old)
    np.testing.assert_array_equal(run.x, ref.x)


def test_animate_refuses_a_block_that_fails_its_crc(tmp_path, small_run):
    """One byte of the x block flipped inside the zip: the CRC check of verify_run catches it."""
    data = bytearray(small_run.read_bytes())
    import zipfile

    with zipfile.ZipFile(small_run) as zf:
        info = zf.getinfo("x.npy")
    at = info.header_offset + 30 + len(info.filename) + len(info.extra) + 200   # inside x's data
    data[at] ^= 0xFF
    bad = tmp_path / "crc.npz"
    bad.write_bytes(bytes(data))
    p = cli("animate", str(bad), "-o", str(tmp_path / "o.gif"), "--quiet", env=ENV)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "crc.npz" in p.stderr
    assert "CRC" in p.stderr or "digest" in p.stderr
    assert not (tmp_path / "o.gif").exists()


def _spec():
    return {"init": "noise", "pressure": 5.0, "nodes": 16, "dt": 0.01, "t_end": 0.05, "eps": 5e-3, "seed": 0,
            "mode": None, "alpha0": None, "save_every": 1, "start": "consistent"}


def test_kept_copy_with_tampered_arrays_is_not_restored(tmp_path, monkeypatch):
    """The probe's item 2: a kept copy with the right meta but x, y * 1.5 is recomputed, not restored."""
    from ringbuckle.pipeline import execute

    monkeypatch.setattr(rio, "git_commit", lambda cwd=None: "a" * 40)        # a clean commit
    out = tmp_path / "run.npz"
    log = tmp_path / "log.txt"
    with open(log, "w") as fh:
        assert execute.simulate_batch([_spec()], [out], {}, log=fh) == 0
    good = rio.load_run(out)
    # a kept copy made by "this commit" (meta rewritten through save, so its digest is right) ...
    good.meta["git_commit"] = "a" * 40
    good.save(execute.kept_path(out))
    out.unlink()
    with open(log, "w") as fh:
        assert execute.simulate_batch([_spec()], [out], {}, log=fh) == 0
    assert "restored" in log.read_text()                                      # ... is restored
    # ... but the same copy with x, y scaled by 1.5 is not: the run is recomputed
    good.save(execute.kept_path(out))
    _rewrite(execute.kept_path(out), tmp_path / "t.npz", x=1.5 * good.x, y=1.5 * good.y)
    os.replace(tmp_path / "t.npz", execute.kept_path(out))
    out.unlink()
    with open(log, "w") as fh:
        assert execute.simulate_batch([_spec()], [out], {}, log=fh) == 0
    assert "restored" not in log.read_text()
    np.testing.assert_array_equal(rio.load_run(out).x, good.x)                # the recomputed run
    assert not execute.kept_path(out).exists()


def test_a_directory_named_like_a_kept_copy_is_harmless(tmp_path):
    from ringbuckle.pipeline import execute

    out = tmp_path / "run.npz"
    execute.kept_path(out).mkdir()
    log = tmp_path / "log.txt"
    with open(log, "w") as fh:
        assert execute.simulate_batch([_spec()], [out], {}, log=fh) == 0
    assert rio.load_run(out).status == "completed"
    assert execute.kept_path(out).is_dir() and "is a directory" in log.read_text()


def test_corrupt_run_in_a_tabulate_rule_is_named_and_moved_aside(tmp_path, small_run):
    """Item 11: the error names the file and what to do; the file is moved aside so a rerun recomputes it."""
    from ringbuckle.analysis.rules import run_rule

    runs = tmp_path / "runs"
    runs.mkdir()
    with np.load(small_run) as d:
        x = d["x"]
    bad = _rewrite(small_run, runs / "r1.npz", x=x + 1e-3)
    spec = {"init": "noise", "pressure": 12.0, "nodes": 32, "dt": 0.01, "t_end": 0.1, "save_every": 1}
    with pytest.raises(RunFileError) as exc:
        run_rule("tabulate_runs", {"runs": [str(bad)]}, {"runs": str(tmp_path / "runs.csv")},
                 [["r1", spec]], {})
    msg = str(exc.value)
    assert "r1.npz" in msg and "run snakemake again" in msg and "\n" not in msg
    assert not bad.exists() and (runs / ".r1.corrupt.npz").exists()
    assert not (tmp_path / "runs.csv").exists()


def test_live_build_is_told_from_an_orphan(tmp_path):
    """Item 5: a run lock held by a process under a snakemake is a live build; without one, an orphan."""
    from ringbuckle.pipeline import execute

    runs = tmp_path / "runs"
    runs.mkdir()
    holder = ("import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT); "
              "fcntl.flock(fd, fcntl.LOCK_EX); print('locked', flush=True); time.sleep(60)")
    lock = runs / ".a.npz.lock"
    # an orphan-like writer: no snakemake among its ancestors
    p = subprocess.Popen([PY, "-c", holder, str(lock)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "locked"
        assert execute.live_writers(runs) == []
        execute.refuse_live_writers(runs)                     # no error
    finally:
        p.kill()
        p.wait()
    # the same writer started by a process whose command line says snakemake (a live build)
    fake = tmp_path / "snakemake"
    fake.write_text(f"#!{PY}\nimport subprocess, sys\nsubprocess.run([sys.executable, '-c', {holder!r}, sys.argv[1]])\n")
    fake.chmod(0o755)
    p = subprocess.Popen([str(fake), str(lock)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "locked"
        found = execute.live_writers(runs)
        assert len(found) == 1 and found[0][0] == str(runs / "a.npz") and found[0][2] == p.pid
        with pytest.raises(RuntimeError, match="another snakemake build") as exc:
            execute.refuse_live_writers(runs)
        assert "\n" not in str(exc.value)
    finally:
        p.kill()
        p.wait()


@pytest.mark.slow
def test_kill_9_of_a_simulate_job_then_a_plain_rerun_brings_its_runs_back(tmp_path):
    """Item 1: --forcerun a job of 16 runs, kill -9 its process after some runs, then plain `snakemake`.

    Snakemake deletes the failed job's outputs; the run files are targets of `all`, so the plain
    rerun runs the job again, which restores the finished runs from their kept copies (a clean git
    commit of the copy) and recomputes the rest. Reference: the run files of the first build.
    """
    repo = tmp_path / "repo"
    shutil.copytree(ROOT, repo, ignore=shutil.ignore_patterns(".git", ".snakemake", "runs", "logs", "smoke",
                                                                "__pycache__", "*.npz", "results", "figures"))
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(repo)]
    subprocess.run(git[:5] + ["init", "-q", str(repo)], check=True)
    subprocess.run(git + ["add", "-A"], check=True)
    subprocess.run(git + ["commit", "-qm", "copy"], check=True)       # clean: kept copies are made
    env = {**ENV, "PYTHONPATH": str(repo / "src")}
    snake = [str(Path(PY).with_name("snakemake")), "-j2", "--configfile", "workflow/config/smoke.yaml"]
    first = subprocess.run(snake, cwd=repo, env=env, capture_output=True, text=True, timeout=1800)
    assert first.returncode == 0, first.stderr[-3000:]
    import yaml

    from ringbuckle import pipeline

    cfg = yaml.safe_load((repo / "workflow/config/smoke.yaml").read_text())
    job, rids = next((j, r) for j, r in pipeline.batches(pipeline.plan(cfg), cfg["solver"]["steps_per_job"]).items()
                     if j.startswith("loading_rate"))
    outs = [repo / pipeline.Layout("smoke").run(rid) for rid in rids]
    reference = {o.name: rio.load_run(o).x for o in outs}
    log = repo / pipeline.Layout("smoke").log("simulate_ring", job)
    log.unlink()                                            # count only the forced job's finished runs
    forced = subprocess.Popen(snake + ["--forcerun", f"simulate_ring_{job}"], cwd=repo, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 600
    from ringbuckle.pipeline import execute

    killed = False
    while time.time() < deadline and forced.poll() is None and not killed:
        text = log.read_text() if log.exists() else ""
        if text.count("status 0 after") >= len(outs) // 3:
            for lock in outs[0].parent.glob(".*.lock"):       # the job's process holds its run's lock
                pid = execute._flock_holders().get(lock.stat().st_ino) if lock.exists() else None
                if pid:
                    os.kill(pid, signal.SIGKILL)
                    killed = True
                    break
        time.sleep(0.05)
    assert killed, "the job ended before it could be killed"
    forced.wait(timeout=300)
    assert forced.returncode != 0
    assert not all(o.exists() for o in outs)               # Snakemake deleted the failed job's outputs
    again = subprocess.run(snake, cwd=repo, env=env, capture_output=True, text=True, timeout=1800)
    assert again.returncode == 0, again.stderr[-3000:]
    for o in outs:
        np.testing.assert_array_equal(rio.load_run(o).x, reference[o.name])   # bit for bit
    assert "restored" in log.read_text()                    # the finished runs came from kept copies
    assert not list(outs[0].parent.glob(".*.kept.npz"))
    done = subprocess.run(snake + ["-n"], cwd=repo, env=env, capture_output=True, text=True)
    assert "Nothing to be done" in done.stdout + done.stderr
