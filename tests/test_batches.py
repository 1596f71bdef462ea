"""Runs packed into simulate jobs (pipeline.batches) and one job's runs in turn (pipeline.simulate_batch)."""

import copy
import math
import sys
from pathlib import Path

import pytest
import yaml

from ringbuckle import io, pipeline, stamp
from ringbuckle.pipeline.plan import run_cost

ROOT = Path(__file__).resolve().parents[1]
PAPER = yaml.safe_load((ROOT / "workflow/config/paper.yaml").read_text())
SMOKE = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())


@pytest.mark.parametrize("cfg", [PAPER, SMOKE], ids=["paper", "smoke"])
@pytest.mark.parametrize("steps", [0, 5000, 20000])
def test_every_run_is_in_exactly_one_job(cfg, steps):
    groups = pipeline.plan(cfg)
    jobs = pipeline.batches(groups, steps)
    listed = [rid for rids in jobs.values() for rid in rids]
    assert len(listed) == len(set(listed))                     # no run twice
    assert set(listed) == set(pipeline.all_runs(groups))       # none left out
    assert all(name.isidentifier() for name in jobs)           # they are rule names


def test_one_job_per_run_at_zero():
    groups = pipeline.plan(SMOKE)
    jobs = pipeline.batches(groups, 0)
    assert all(len(rids) == 1 for rids in jobs.values())
    assert len(jobs) == len(pipeline.all_runs(groups))


def test_a_group_is_cut_into_ceil_of_its_cost_over_the_budget():
    """The independent count: a group of total cost C gives ceil(C / budget) jobs (capped by its
    run count), each run in the job of the first group that lists it."""
    groups = pipeline.plan(PAPER)
    budget = 20000
    jobs = pipeline.batches(groups, budget)
    seen = set()
    for group, items in groups.items():
        rids = {rid for rid, _ in items} - seen
        seen |= rids
        if not rids:
            continue
        specs = dict(items)
        total = sum(run_cost(specs[r]) for r in rids)
        mine = {k: v for k, v in jobs.items() if k.rsplit("_", 1)[0] == group}
        assert set().union(*map(set, mine.values())) == rids
        # empty pieces are dropped, so at most (not exactly) ceil(C / budget)
        assert 1 <= len(mine) <= max(1, min(len(rids), math.ceil(total / budget)))
        # balanced: no piece costs more than its share plus its largest run
        biggest = max(run_cost(specs[r]) for r in rids)
        for piece in mine.values():
            assert sum(run_cost(specs[r]) for r in piece) <= total / len(mine) + biggest + 1e-9


def test_a_run_added_to_one_group_leaves_the_other_groups_jobs_alone():
    cfg = copy.deepcopy(PAPER)
    before = pipeline.batches(pipeline.plan(cfg), 20000)
    cfg["loading_rate"]["seeds"] = cfg["loading_rate"]["seeds"] + [8]
    after = pipeline.batches(pipeline.plan(cfg), 20000)
    for name, rids in before.items():
        if not name.startswith("loading_rate_"):
            assert after[name] == rids, name


def test_runtime_limit_covers_ten_ms_per_step():
    specs = [pipeline.noise_spec(PAPER, 32, s, sigma_t_end=12, snapshots=100) for s in range(3)]
    steps = sum(s["t_end"] / s["dt"] for s in specs)            # N = 256: one cost unit per step
    assert pipeline.job_runtime_minutes(specs) >= steps * 0.010 / 60
    with pytest.raises(ValueError, match="steps_per_job"):
        pipeline.batches(pipeline.plan(SMOKE), -1)


# ----------------------------------------------------------------- one job, several runs
@pytest.fixture
def clean_commit(monkeypatch):
    """A clean commit stamp, so that finished runs are kept (a dirty tree keeps none)."""
    _commit(monkeypatch, "0" * 40)
    return "0" * 40


def _commit(monkeypatch, sha):
    """The commit the pipeline compares (io.git_commit) and the one a run records (stamp.provenance)."""
    monkeypatch.setattr(io, "git_commit", lambda cwd=None: sha)
    monkeypatch.setattr(stamp, "git_commit", lambda cwd=None: sha)


def _tiny(seed):
    return pipeline.noise_spec(SMOKE, 20.0, seed, sigma_t_end=None, snapshots=1, nodes=16, dt=0.01,
                               t_end=0.05, save_every=1)


def test_a_failing_run_keeps_the_finished_ones_for_the_next_attempt(tmp_path, clean_commit):
    good, bad = _tiny(0), dict(_tiny(1), nodes=3)       # N = 3: `ringbuckle simulate` refuses it
    outs = [tmp_path / "a.npz", tmp_path / "b.npz"]
    assert pipeline.simulate_batch([good, bad], outs, {"quiet": True}, log=sys.stderr) != 0
    assert outs[0].exists() and not outs[1].exists()
    first = outs[0].read_bytes()
    kept = pipeline.kept_path(outs[0])
    assert kept.exists() and kept.stat().st_ino == outs[0].stat().st_ino   # a hard link: no extra disk
    outs[0].unlink()                                    # what Snakemake does to a failed job's outputs
    log = tmp_path / "log"
    with open(log, "w") as fh:
        assert pipeline.simulate_batch([good], outs[:1], {"quiet": True}, log=fh) == 0
    assert "restored" in log.read_text()                # not recomputed
    assert outs[0].read_bytes() == first
    assert not kept.exists()                            # the job succeeded: nothing left behind


def test_a_kept_copy_of_other_parameters_or_commit_is_not_restored(tmp_path, clean_commit, monkeypatch):
    outs = [tmp_path / "a.npz"]
    assert pipeline.simulate_batch([_tiny(0), dict(_tiny(1), nodes=3)], outs + [tmp_path / "b.npz"],
                                   {"quiet": True}, log=sys.stderr) != 0
    outs[0].unlink()
    log = tmp_path / "log"
    with open(log, "w") as fh:                          # seed 2 at the same path: recomputed
        assert pipeline.simulate_batch([_tiny(2)], outs, {"quiet": True}, log=fh) == 0
    assert "restored" not in log.read_text()
    assert io.load_run(outs[0]).params["seed"] == 2
    # made by another commit: recomputed too
    assert pipeline.simulate_batch([_tiny(0), dict(_tiny(1), nodes=3)], outs + [tmp_path / "b.npz"],
                                   {"quiet": True}, log=sys.stderr) != 0
    outs[0].unlink()
    _commit(monkeypatch, "1" * 40)
    with open(log, "w") as fh:
        assert pipeline.simulate_batch([_tiny(0)], outs, {"quiet": True}, log=fh) == 0
    assert "restored" not in log.read_text()


def test_a_dirty_tree_keeps_nothing(tmp_path, monkeypatch):
    _commit(monkeypatch, "0" * 40 + "-dirty")
    out = tmp_path / "a.npz"
    assert pipeline.simulate_batch([_tiny(0), dict(_tiny(1), nodes=3)], [out, tmp_path / "b.npz"],
                                   {"quiet": True}, log=sys.stderr) != 0
    assert out.exists() and not pipeline.kept_path(out).exists()


def test_the_job_index_is_written_last_and_only_when_every_run_has_a_result(tmp_path, clean_commit):
    """The analysis rules' input (Layout.job_index): absent after a failed job (so Snakemake reruns
    it), present and newer than every run after a good one, listing the runs in order."""
    import json
    import os

    good, bad = _tiny(0), dict(_tiny(1), nodes=3)
    outs, index = [tmp_path / "a.npz", tmp_path / "b.npz"], tmp_path / "jobs" / "j.json"
    assert pipeline.simulate_batch([good, bad], outs, {"quiet": True}, log=sys.stderr, index=index) != 0
    assert not index.exists()
    outs[0].unlink()
    assert pipeline.simulate_batch([good, _tiny(2)], outs, {"quiet": True}, log=sys.stderr, index=index) == 0
    assert [name for name, _ in json.loads(index.read_text())["runs"]] == ["a.npz", "b.npz"]
    assert all(os.stat(index).st_mtime_ns >= os.stat(o).st_mtime_ns for o in outs)
    # the content follows the runs' content (Snakemake 9 compares a small input's checksum, so an
    # index of names alone never made a table rerun after its job did): the same runs give the
    # same bytes, another run (seed 3 in place of seed 2) other bytes
    first = index.read_bytes()
    pipeline.write_job_index(index, outs)
    assert index.read_bytes() == first
    assert pipeline.simulate_batch([good, _tiny(3)], outs, {"quiet": True}, log=sys.stderr, index=index) == 0
    assert index.read_bytes() != first
    # the same spec recomputed (its file deleted, as Snakemake does before rerunning a job): the
    # run's meta has a new wall time, so the index changes and the tables that read it rerun
    second = index.read_bytes()
    outs[1].unlink()
    assert pipeline.simulate_batch([good, _tiny(3)], outs, {"quiet": True}, log=sys.stderr, index=index) == 0
    assert index.read_bytes() != second


def test_a_table_rule_told_of_a_missing_run_removes_the_index_that_lists_it(tmp_path):
    """tabulate.rule_inputs: the run files replace the indexes; a run deleted behind Snakemake's back
    is named in one line, and only the index listing it goes (its job reruns next time)."""
    import json

    from ringbuckle.pipeline import tabulate

    runs = [tmp_path / n for n in ("a.npz", "b.npz", "c.npz")]
    for r in runs:
        r.write_bytes(b"x")
    i1, i2 = tmp_path / "j1.json", tmp_path / "j2.json"
    i1.write_text(json.dumps({"runs": [["a.npz", "0"], ["b.npz", "1"]]}))
    i2.write_text(json.dumps({"runs": [["c.npz", "2"]]}))
    got = tabulate.rule_inputs({"jobs": [str(i1), str(i2)], "prediction": "p.json"}, [str(r) for r in runs])
    assert got == {"prediction": "p.json", "runs": [str(r) for r in runs]}
    runs[1].unlink()
    with pytest.raises(FileNotFoundError, match=r"1 run file\(s\) missing, e.g. .*b\.npz"):
        tabulate.rule_inputs({"jobs": [str(i1), str(i2)]}, [str(r) for r in runs])
    assert not i1.exists() and i2.exists()
    assert tabulate.rule_inputs({"tables": ["t.csv"]}, None) == {"tables": ["t.csv"]}


def test_a_jobs_own_timing_counts_its_cpu_and_its_childrens(tmp_path):
    """pipeline.logged(..., timing=): the row pipeline.timing reads (column s) and the CPU seconds,
    against a busy loop of known CPU in a child process (getrusage's children, as Snakemake's
    benchmark counted the job's process tree) and the wall clock measured around it here."""
    import subprocess
    import time

    import pandas as pd

    timing = tmp_path / "bench" / "job.tsv"
    t0 = time.perf_counter()
    with pipeline.logged(tmp_path / "job.log", timing=timing):
        subprocess.run([sys.executable, "-c", "import time\nt=time.process_time()\nwhile time.process_time()-t<0.5: pass"],
                       check=True)
    wall_here = time.perf_counter() - t0
    row = pd.read_csv(timing, sep="\t").iloc[0]
    assert list(row.index) == ["s", "h:m:s", "max_rss", "cpu_time"]
    # the child's 0.5 s of CPU is in (its start-up adds a little: < 0.5 s more, and this
    # process's own CPU since it started, pytest's imports, is counted too)
    assert row["cpu_time"] >= 0.5
    # wall since this process started: at least the block's wall
    assert row["s"] >= wall_here - 1e-3
    assert row["max_rss"] > 1.0                          # MB: any Python process holds more
