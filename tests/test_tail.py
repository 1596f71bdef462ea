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
