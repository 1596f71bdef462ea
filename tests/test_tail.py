"""The build's short tail (issue 25 item 4, issue 20 item 3): the prediction apart from the
tabulation, the verification runs planned, the meta-only reader of tabulate_runs, the jobs'
priorities and the light import of the pipeline package."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from ringbuckle import api, io, pipeline
from ringbuckle.analysis import mode_statistics as ms, verification
from ringbuckle.analysis.runs import Run
from ringbuckle.integrate.params import RunParams
from ringbuckle.pipeline import jobs, specs as specs_mod, tabulate

ROOT = Path(__file__).resolve().parents[1]
SMOKE = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("runs") / "r.npz"
    api.simulate(8.0, 32, 1e-3, 0.01, out=str(path), init="noise", eps=5e-3, seed=1, save_every=2)
    return path


# -------------------------------------------------------------- tabulate_runs' reader
def test_checked_meta_reads_what_load_run_reads(run_file):
    # the reference: io.load_run, which reads and checks every array
    meta, t = tabulate.checked_meta(run_file)
    ref = io.load_run(run_file)
    assert meta == ref.meta and np.array_equal(t, ref.t) and t.dtype == ref.t.dtype


def _flip(src, dst, offset):
    data = bytearray(Path(src).read_bytes())
    data[offset] ^= 0x01
    Path(dst).write_bytes(bytes(data))


def test_checked_meta_refuses_a_changed_array_byte(run_file, tmp_path):
    # one bit of x's data flipped: the zip CRC is not checked again for arrays, the SHA-256 digest
    # (the stronger check of the same bytes) must refuse it as load_run does
    with io.zipfile.ZipFile(run_file) as zf:
        info = zf.getinfo("x.npy")
    offset = info.header_offset + 30 + len(info.filename) + len(info.extra) + 200
    bad = tmp_path / "bad.npz"
    _flip(run_file, bad, offset)
    with pytest.raises(io.RunFileError, match="CRC"):
        io.verify_run(bad)                     # the reference reader refuses it (by the CRC)
    for reader in (io.load_run, tabulate.checked_meta):   # the readers in place (ringbuckle.npz)
        with pytest.raises(io.RunFileError, match="do not match the digest"):
            reader(bad)
    # the same change written as a valid zip (CRCs recomputed, the meta's digest kept): both refuse it
    ref = io.load_run(run_file)
    x = ref.x.copy()
    x[3, 5] = np.nextafter(x[3, 5], 2.0)
    arrays = {k: getattr(ref, k) for k in ("t", "s") + io.FIELDS + io.ENERGY_FIELDS if getattr(ref, k) is not None}
    forged = tmp_path / "forged.npz"
    np.savez(forged, **{**arrays, "x": x}, meta=np.array(json.dumps(ref.meta)))
    for reader in (io.load_run, tabulate.checked_meta):
        with pytest.raises(io.RunFileError, match="do not match the digest"):
            reader(forged)


def test_checked_meta_refuses_a_changed_meta_byte(run_file, tmp_path):
    # the meta is outside the digest: its zip CRC is checked
    with io.zipfile.ZipFile(run_file) as zf:
        info = zf.getinfo("meta.npy")
    offset = info.header_offset + 30 + len(info.filename) + len(info.extra) + info.file_size - 20
    bad = tmp_path / "badmeta.npz"
    _flip(run_file, bad, offset)
    with pytest.raises(io.RunFileError, match="CRC"):
        tabulate.checked_meta(bad)


def test_checked_meta_without_digest_goes_the_slow_way(run_file, tmp_path):
    # a file older than the digest: every CRC checked by io.verify_run, as before
    ref = io.load_run(run_file)
    ref.meta.pop(io.DIGEST_KEY)
    old = tmp_path / "old.npz"
    arrays = {k: getattr(ref, k) for k in ("t", "s") + io.FIELDS}
    np.savez(old, **arrays, meta=np.array(json.dumps(ref.meta)))
    meta, t = tabulate.checked_meta(old)
    assert io.DIGEST_KEY not in meta and np.array_equal(t, ref.t)


def test_write_provenance_reads_the_metas_tabulate_runs_checked(run_file, tmp_path):
    rid = "r"
    out = {"runs": str(tmp_path / "runs.csv"), "metas": str(tmp_path / "metas.json")}
    tabulate.run_rule("tabulate_runs", {"runs": [str(run_file)]}, out, [[rid, {"pressure": 8.0}]], {})
    assert json.loads(Path(out["metas"]).read_text()) == {rid: io.load_run(run_file).meta}
    with pytest.raises(ValueError, match="does not list the runs"):
        tabulate.run_rule("write_provenance", {"metas": out["metas"], "tables": []},
                          {"provenance": str(tmp_path / "p.json")}, [["other", {}]], {})


# -------------------------------------------------------------- the prediction apart
def test_mode_prediction_from_specs_gives_the_tables_of_the_unsplit_rule(tmp_path):
    cfg = {"mode_statistics": {"thresholds": [0.02, 0.03], "prediction_seeds": 20},
           "mode_selection": {"visible_threshold": 0.02}, "resolution": {"nodes": 32}, "noise": {"eps": 5e-3}}
    runs = []
    for seed in range(3):
        spec = {"init": "noise", "pressure": 20.0, "nodes": 32, "dt": 1e-3, "t_end": 0.5, "eps": 5e-3,
                "seed": seed, "save_every": 25}
        path = tmp_path / f"s{seed}.npz"
        api.simulate(20.0, 32, 1e-3, 0.5, out=str(path), init="noise", eps=5e-3, seed=seed, save_every=25)
        runs.append(Run(f"s{seed}", spec, path))
    whole = ms.tabulate_mode_statistics(runs, cfg)
    text = ms.prediction_json([(r.rid, r.spec) for r in runs], cfg)
    split = ms.tabulate_mode_statistics(runs, cfg, ms.read_prediction(text))
    for key, df in whole.items():      # bit for bit: the JSON keeps every float's shortest repr
        assert df.equals(split[key]), key


# -------------------------------------------------------------- the verification runs planned
def test_verification_runs_are_planned_with_the_solver_defaults():
    groups = pipeline.plan(SMOKE)
    planned = [spec for _, spec in groups["verification"]]
    assert planned == verification.run_specs() and len(planned) == 29
    for spec in planned:
        # the run the check used to make in memory: RunParams with its defaults for the rest
        kw = {k: v for k, v in spec.items() if v is not None and k not in ("ramp_time", "scheme")}
        params, _ = specs_mod.run_params(spec, {k: v for k, v in SMOKE["solver"].items()})
        assert params.result_hash() == RunParams(**kw).validate().result_hash(), spec


# -------------------------------------------------------------- priorities
def test_priorities_put_the_longest_chain_first():
    from ringbuckle.pipeline.layout import FigureRule, TableRule

    tables = (TableRule("t_long", (("a", "a.csv"),), groups=("g1",)),
              TableRule("t_short", (("b", "b.csv"),), groups=("g2",)))
    figures = (FigureRule("f_a", "fa", (("a", "a.csv"),)),)
    groups = {"g1": [("r1", {"t_end": 1.0, "dt": 1e-3, "nodes": 256})],
              "g2": [("r2", {"t_end": 1.0, "dt": 1e-3, "nodes": 256})]}
    p = jobs.priorities(groups, {"g1_0": ["r1"], "g2_0": ["r2"]}, tables, figures)
    # levels by hand (estimates of jobs.py): provenance 1.5, claims 3.0, t_short 1.5 + 0.01 + 3.0,
    # t_long 1.5 + 0.01 + max(3.0, plot 2.5); a simulate job 1.5 + 1000 steps x 1 ms + its table's
    assert p["write_provenance"] == 15 and p["tabulate_claims"] == 30
    assert p["t_long"] == p["t_short"] == round(10 * (1.51 + 3.0))
    assert p["simulate_ring_g1_0"] == round(10 * (1.5 + 1.0 + 4.51))
    assert p["f_a"] < p["t_long"] < p["simulate_ring_g1_0"]


# -------------------------------------------------------------- a plot job's imports
def test_a_workflow_script_imports_no_solver_module():
    code = ("import sys; from ringbuckle import pipeline; pipeline.logged; pipeline.Layout; "
            "print(sorted(m for m in sys.modules if m.startswith(('numba', 'scipy', 'ringbuckle.integrate'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out
    assert callable(pipeline.plan)      # the function, not the submodule of the same name


def test_read_runs_moves_a_corrupt_file_aside_as_the_other_rules_do(run_file, tmp_path):
    bad = tmp_path / "r.npz"
    with io.zipfile.ZipFile(run_file) as zf:
        info = zf.getinfo("y.npy")
    _flip(run_file, bad, info.header_offset + 30 + len(info.filename) + len(info.extra) + 300)
    with pytest.raises(io.RunFileError, match="moved it aside"):
        tabulate.read_runs([["r", {}]], [str(bad)])
    assert not bad.exists() and (tmp_path / ".r.corrupt.npz").is_file()
    with pytest.raises(ValueError, match="does not match plan id"):
        tabulate.read_runs([["q", {}]], [str(run_file)])


# -------------------------------------------------------------- session 6: the reader in place
def test_load_run_reads_every_array_as_np_load_does(run_file):
    # the reference: numpy's own reader of the archive (every member's CRC checked by zipfile)
    run = io.load_run(run_file)
    with np.load(run_file, allow_pickle=False) as data:
        ref = {k: data[k] for k in data.files if k != "meta"}
    got = {k: getattr(run, k) for k in ("t", "s") + io.FIELDS + io.ENERGY_FIELDS}
    got.update({"state_" + k: v for k, v in run.state.items()})
    assert sorted(got) == sorted(ref)
    for k, a in got.items():
        assert a.dtype == ref[k].dtype and a.shape == ref[k].shape and np.array_equal(a, ref[k]), k
        # owned, writable, aligned memory, as np.load gives (an aligned array keeps numpy's loops)
        assert a.flags.writeable and a.flags.aligned and a.flags.c_contiguous, k


def test_load_run_keeps_only_the_fields_asked_and_checks_the_others(run_file, tmp_path):
    full = io.load_run(run_file)
    part = io.load_run(run_file, fields=("x", "y"))
    assert np.array_equal(part.x, full.x) and np.array_equal(part.y, full.y) and part.meta == full.meta
    assert np.array_equal(part.t, full.t) and np.array_equal(part.energy, full.energy)
    assert all(getattr(part, k) is None for k in io.FIELDS if k not in ("x", "y"))
    # a byte of an array not kept (theta) flipped: still refused, by the digest
    with io.zipfile.ZipFile(run_file) as zf:
        info = zf.getinfo("theta.npy")
    bad = tmp_path / "bad.npz"
    _flip(run_file, bad, info.header_offset + 30 + len(info.filename) + len(info.extra) + 300)
    with pytest.raises(io.RunFileError, match="do not match the digest"):
        io.load_run(bad, fields=("x", "y"))
    with pytest.raises(ValueError, match="fields must be among"):
        io.load_run(run_file, fields=("x", "meta"))


def test_load_run_without_digest_reads_through_np_load(run_file, tmp_path):
    # a file older than the digest: read the slow way, and a flipped array byte refused by the CRC
    ref = io.load_run(run_file)
    ref.meta.pop(io.DIGEST_KEY)
    old = tmp_path / "old.npz"
    np.savez(old, **{k: getattr(ref, k) for k in ("t", "s") + io.FIELDS}, meta=np.array(json.dumps(ref.meta)))
    run = io.load_run(old)
    assert io.DIGEST_KEY not in run.meta and np.array_equal(run.lam, ref.lam)
    with io.zipfile.ZipFile(old) as zf:
        info = zf.getinfo("x.npy")
    bad = tmp_path / "oldbad.npz"
    _flip(old, bad, info.header_offset + 30 + len(info.filename) + len(info.extra) + 200)
    with pytest.raises(io.RunFileError, match="CRC"):
        io.load_run(bad)


# -------------------------------------------------------------- session 6: the tables' shortcuts
def test_observe_equals_visible_time_on_the_whole_run(tmp_path):
    # the reference: measure.visible_time on every frame of the run, one call per threshold;
    # 0.5 is never reached (nan, 0), 1e-4 at t = 0 (the noise itself), the others in between
    from ringbuckle.analysis import measure

    path = tmp_path / "r.npz"
    api.simulate(40.0, 64, 1e-3, 0.8, out=str(path), init="noise", eps=5e-3, seed=3, save_every=10)
    run = Run("r", {}, path)
    thresholds = (1e-4, 0.01, 0.02, 0.05, 0.5)
    got = ms.observe(run, thresholds)
    r = run.result
    for thr in thresholds:
        ref = measure.visible_time(r.t, r.x, r.y, threshold=thr)
        assert got[thr] == ref or (np.isnan(got[thr][0]) and np.isnan(ref[0]) and got[thr][1] == ref[1] == 0)
    assert np.isnan(got[0.5][0]) and got[1e-4][0] == r.t[0] and r.t[0] < got[0.02][0] < r.t[-1]


def test_t_interval_quantile_is_scipy_stats_bit_for_bit():
    # the reference: scipy.stats.t.ppf, which the interval used before (stdtrit underneath)
    from scipy import stats

    for n in (2, 3, 5, 17, 48, 200, 1000):
        x = np.linspace(-1.0, 2.0, n) ** 2
        m, lo, hi = ms.t_interval(x)
        half = float(stats.t.ppf(0.975, n - 1) * x.std(ddof=1) / np.sqrt(n))
        assert (m, lo, hi) == (float(x.mean()), m - half, m + half), n


def test_shared_initial_modes_are_those_of_each_seed():
    # the reference: predict.initial_modes of each run itself (its own P and noise_nodes)
    from ringbuckle.analysis import mode_prediction as mp, predict

    cfg = {"mode_statistics": {"thresholds": [0.02], "prediction_seeds": 6},
           "mode_selection": {"visible_threshold": 0.02}, "resolution": {"nodes": 32}, "noise": {"eps": 5e-3}}
    base = {"init": "noise", "nodes": 32, "dt": 1e-3, "t_end": 0.5, "eps": 5e-3, "save_every": 25}
    specs = [(f"r{P}_{s}", {**base, "pressure": P, "seed": s}) for P in (20.0, 40.0) for s in range(3)]
    specs.append(("fine", {**base, "pressure": 20.0, "seed": 1, "nodes": 64, "noise_nodes": 32}))
    cache = {}
    dist = mp.predict_distribution(specs, cfg, cache)
    assert mp.predict_runs(specs, cfg, cache) == mp.predict_runs(specs, cfg)
    assert all(np.array_equal(a, b) for P in dist for a, b in zip(dist[P], mp.predict_distribution(specs, cfg)[P]))
    for (N, eps, seed, nn), c in cache.items():
        assert np.array_equal(c, predict.initial_modes(40.0, N, eps, seed, nn))
    assert len(cache) == 6 + 1       # the distribution's six seeds (the runs' three among them) + the N = 64 run


def test_loading_rate_batches_predict_what_each_run_predicts():
    # the reference: analysis.ramp.predict_ramp of each run alone, as the table called it before
    from types import SimpleNamespace

    from ringbuckle.analysis import loading_rate, ramp

    runs = []
    for P, tau_sigma in ((64.0, 0.1), (64.0, 3.0), (128.0, 1.0)):
        tau, t_end, every = loading_rate.run_length(P, tau_sigma, {"dt": 1e-3, "margin_sigma": 8, "frame_sigma": 0.05})
        runs += [SimpleNamespace(spec={"pressure": P, "ramp_time": tau, "nodes": 64, "eps": 5e-3, "seed": s,
                                       "t_end": t_end, "dt": 1e-3, "save_every": every}) for s in range(3)]
    got = loading_rate._predictions(runs[::-1], 0.02)[::-1]        # batches out of order
    for run, (n, t) in zip(runs, got):
        sp = run.spec
        ref = ramp.predict_ramp(sp["pressure"], sp["ramp_time"], 64, 5e-3, sp["seed"], threshold=0.02,
                                times=measure_frames(sp))
        assert (n, t) == ref or (n == ref[0] == 0 and np.isnan(t) and np.isnan(ref[1]))


def measure_frames(sp):
    from ringbuckle.analysis import measure

    return measure.frame_times(sp["t_end"], sp["dt"], sp["save_every"])


def test_rules_that_read_no_run_file_start_before_every_simulate_job():
    # the paper config: the prediction (specs only) and the config-only tables rank above every job,
    # the others keep their HLFET order (a table after its simulations, a figure after its tables)
    config = yaml.safe_load((ROOT / "workflow/config/paper.yaml").read_text())
    groups = pipeline.plan(config)
    jobs_ = pipeline.batches(groups, config["solver"]["steps_per_job"])
    p = pipeline.priorities(groups, jobs_, pipeline.TABLE_RULES, pipeline.FIGURE_RULES, pipeline.ANIMATION_RULES)
    free = {"tabulate_mode_prediction", "tabulate_amplitude_equation", "tabulate_loading_prediction"}
    assert free <= {r.rule for r in pipeline.TABLE_RULES}
    simulate = max(v for k, v in p.items() if k.startswith("simulate_ring_"))
    assert min(p[r] for r in free) > simulate
    assert all(v < simulate for k, v in p.items() if k not in free and not k.startswith("simulate_ring_"))
    first = min(k for k in p if k.startswith("simulate_ring_mode_statistics_"))   # its name's width follows the job count
    assert p[first] > p["tabulate_mode_statistics"] > p["tabulate_claims"]


def test_keep_freed_memory_saves_the_page_faults_of_each_new_temporary():
    # the reference: the kernel's count of minor page faults (getrusage) while three 8 MB arrays
    # are made, filled and freed 20 times: with glibc's default the freed top of the heap (24 MB,
    # above its trim threshold of twice the largest block freed) goes back to the system each time
    # and comes back as fresh pages (2048 faults of 4 KiB an 8 MB block), after keep_freed_memory
    # it stays
    code = """if True:
        import resource, numpy as np
        from ringbuckle.pipeline import tabulate
        def faults():
            f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            for _ in range(20):
                a, b, c = np.ones(1 << 20), np.ones(1 << 20), np.ones(1 << 20)
                del a, b, c
            return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
        before = faults()
        ok = tabulate.keep_freed_memory()
        faults()                           # the first block after the change: faulted in once
        print(before, ok, faults())"""
    before, ok, after = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                       check=True).stdout.split()
    if ok != "True":
        pytest.skip("not glibc: mallopt unavailable")
    # by default at least one of the blocks comes back fresh each round (2048 pages; measured here
    # 39989 faults in 20 rounds, fewer if the kernel maps large pages); after: a few stragglers
    assert int(before) > 20 * 1024 and int(after) < int(before) / 10, (before, after)
