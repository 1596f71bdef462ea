"""The workflow: dry runs, the run plan, the simulate status policy, and (slow) the smoke build."""

import copy
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ringbuckle import io, pipeline
from ringbuckle.analysis import rules
from ringbuckle.theory import linear

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
PAPER = yaml.safe_load((ROOT / "workflow/config/paper.yaml").read_text())
SMOKE = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())


def snakemake(*args, timeout=300):
    return subprocess.run([SNAKEMAKE, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def _outputs(dry_run_text):
    return {p.strip() for line in dry_run_text.splitlines() if line.strip().startswith("output:")
            for p in line.split(":", 1)[1].split(",")}


def test_dry_run_full_config():
    """`snakemake -n` of the paper config plans every figure and table, and writes nothing."""
    proc = snakemake("-n", "--forceall")
    assert proc.returncode == 0, proc.stderr[-2000:]
    outs = _outputs(proc.stdout)
    for stem in pipeline.FIGURES:
        for ext in ("pdf", "png"):
            assert f"figures/{stem}.{ext}" in outs
    for name in pipeline.TABLES + ("provenance.json",):
        assert f"results/{name}" in outs
    assert any(o.startswith("runs/simulate_ring/") for o in outs)


def test_dry_run_smoke_stays_below_smoke():
    proc = snakemake("-n", "--forceall", "--configfile", "workflow/config/smoke.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    outs = _outputs(proc.stdout)
    assert outs and all(o.startswith("smoke/") for o in outs), sorted(o for o in outs if not o.startswith("smoke/"))


def test_lint_is_clean():
    proc = snakemake("--lint")
    assert proc.returncode == 0, proc.stdout[-3000:]


def test_rule_names_are_verb_noun_and_every_rule_logs():
    text = "".join(p.read_text() for p in (ROOT / "workflow/rules").glob("*.smk"))
    # `verify` and `geometric` only collect targets (like `all`): no verb_noun name, no log
    named = [r for r in re.findall(r"^rule (\w+):", text, flags=re.M) if r not in ("verify", "geometric")]
    generated = ([r.rule for r in pipeline.TABLE_RULES] + [f.rule for f in pipeline.FIGURE_RULES]
                 + [a.rule for a in pipeline.ANIMATION_RULES]
                 + [f"simulate_ring_{job}" for job in pipeline.batches(pipeline.plan(PAPER), 20000)])
    rules = named + generated
    assert len(rules) >= 20 and len(set(rules)) == len(rules)
    for name in rules:
        assert re.fullmatch(r"(simulate|tabulate|plot|animate|write|verify|benchmark)_[a-z0-9_]+", name), name
    # one log: per named rule and per generated block (simulate, analyse, plot, animate .smk)
    assert text.count("    log:") == len(named) + 4


def test_plan_shares_runs_and_ids_are_unique():
    groups = pipeline.plan(PAPER)
    runs = pipeline.all_runs(groups)
    # with fixed steps the P = 8, 32, 128 runs of Fig. 10a are the Fig. 3 runs (the Fig. 10b
    # resolutions keep 12 growth times, so P = 128 at N = 256 is a run of its own once Fig. 3's
    # runs to contact); with adaptive steps Fig. 10 has fixed-step runs of its own
    zoo = {rid for rid, _ in groups["zoology"]}
    fixed = copy.deepcopy(PAPER)
    fixed["solver"]["stepping"] = "fixed"
    fixed_groups = pipeline.plan(fixed)
    assert ({rid for rid, _ in fixed_groups["length"][:len(PAPER["length"]["pressures"])]}
            <= {rid for rid, _ in fixed_groups["zoology"]})
    # seed-0 mode-selection runs at the Fig. 3 pressures are the Fig. 3 runs, except the panels
    # run to contact, which are coarsening runs
    to_contact = {rid for rid, s in groups["zoology"] if s["pressure"] in PAPER["zoology"]["to_contact"]}
    assert len(to_contact) == len(PAPER["zoology"]["to_contact"])
    assert zoo - to_contact <= {rid for rid, _ in groups["mode_selection"]}
    assert to_contact <= {rid for rid, _ in groups["coarsening"]}
    # the mode-statistics ensemble reuses the Fig. 4 runs (seeds 0-2) and the coarsening runs
    ens = {rid for rid, _ in groups["mode_statistics"]}
    assert {rid for rid, _ in groups["mode_selection"]} <= ens
    assert {rid for rid, s in groups["coarsening"] if s["seed"] < PAPER["mode_statistics"]["seeds"]
            and s["seed"] not in PAPER["mode_selection"]["seeds"]
            and s["pressure"] in PAPER["mode_selection"]["pressures"]} <= ens
    # the P = 3.5 shape run of Fig. 6a is the Delta P = 0.5 run of Fig. 7a
    assert sum(1 for rid in runs if rid.startswith("mode_P3.5_N256_") and "_a0.01_" in rid) == 1
    # ids are injective over specs
    assert len({json.dumps(s, sort_keys=True) for s in runs.values()}) == len(runs)


def test_paper_plan_fits_the_time_budget():
    """Upper bound on solver steps (runs that hit self-contact stop earlier): about 330 k
    steps at N <= 256 (about 290 k run), i.e. about 3 minutes of solver time per core at
    1.2 ms per step (the seed ensembles add ~100 k of it). The coarsening runs have a
    generous t_end and stop at the first self-contact: they are counted at 17 growth times
    (the latest contact of the 70 paper-resolution coarsening runs, P = 64-300, is at 16.4
    growth times, P = 300). The loading_rate and long_time studies are bounded on their own."""
    groups = pipeline.plan(PAPER)
    groups.pop("loading_rate")
    # the checks of verification.csv, run inside verify_solver before they were planned: bounded
    # on their own (their fixed steps, summed by hand from analysis.verification: 28 760)
    verification = groups.pop("verification")
    assert sum(s["t_end"] / s["dt"] * s["nodes"] / 256 for _, s in verification) < 2.9e4
    long_time = {rid for rid, _ in groups.pop("long_time")}
    runs = {k: v for k, v in pipeline.all_runs(groups).items() if k not in long_time}
    cut = PAPER["coarsening"]["sigma_t_end"]

    def steps_of(s):
        t = s["t_end"]
        sig = linear.sigma_max(s["pressure"])
        if s["init"] == "noise" and math.isclose(t * sig, cut, rel_tol=1e-6):
            t = 17 / sig
        return t / s["dt"]

    steps = sum(steps_of(s) * s["nodes"] / 256 for s in runs.values())
    # 3.5e5 for the paper's figures and the N = 256 ensembles, plus 1e5 for the converged
    # ensembles (N = 512, 1024 at P >= 105) and the noise-amplitude variants of the mode
    # statistics (issue 24): the rebuild with them stays within the 5 min budget (measured)
    assert steps < 3.5e5 + 1e5
    lt_runs = pipeline.all_runs({"long_time": [(rid, s) for rid, s in pipeline.plan(PAPER)["long_time"]]})
    # 3.75e4 steps per time scheme of the study (the bound of the two-scheme study, per scheme;
    # RATTLE's substeps cost about BDF2's per unit time at N = 128: docs/changes/session4-geometric.md)
    per_scheme = 3.75e4
    assert sum(s["t_end"] / s["dt"] * s["nodes"] / 256 for s in lt_runs.values()) < (
        per_scheme * len(PAPER["long_time"]["schemes"]))
    frames = sum(steps_of(s) / s["save_every"] for s in runs.values())
    # keeps the run files to a few hundred MB at most; + 2e4 for the converged and noise-amplitude
    # ensembles (issue 24: 160 runs of at most mode_statistics.snapshots = 200 saved frames each,
    # counted here by their steps, an upper bound)
    assert frames < 1.5e5 + 2e4


def test_loading_rate_sweep_fits_its_budget():
    """The loading-rate study's 312 ramped runs: t_end = tau + 8 growth times is an upper bound that self-contact
    cuts (the linear prediction is visible by 0.35 tau on the slowest ramps, docs/studies/theory_predictions.md);
    the bound itself is 1.03e5 N=256-equivalent steps and 6.2e4 frames of N = 128 (measured)."""
    ramp = dict(pipeline.plan(PAPER)["loading_rate"])
    assert len(ramp) == 3 * 13 * 8
    assert sum(s["t_end"] / s["dt"] * s["nodes"] / 256 for s in ramp.values()) < 1.1e5
    assert sum(s["t_end"] / s["dt"] / s["save_every"] for s in ramp.values()) < 7e4


def test_simulate_argv_round_trips_the_spec():
    spec = pipeline.noise_spec(SMOKE, 32.0, 1, sigma_t_end=12, snapshots=100)
    argv = pipeline.simulate_argv(spec, SMOKE["solver"])
    assert argv[:3] == ["simulate", "--pressure", "32.0"]
    assert "--eps" in argv and "--seed" in argv and "--mode" not in argv


# ----------------------------------------------------------------- the status policy
def _fake_run(path, status, t_last=1.0, params=None):
    n = 8
    s = np.arange(n) * 2 * np.pi / n
    t = np.linspace(0, t_last, 3)
    z = np.zeros((3, n))
    io.RunResult(t=t, s=s, x=z + np.sin(s), y=z - np.cos(s), theta=z + s, kappa=z + 1, Fx=z, Fy=z,
                 lam=z - 1, meta={"status": status, "params": params or {}, "message": status}).save(path)


@pytest.fixture
def tiny_spec():
    return pipeline.mode_spec(SMOKE, 3.5, 2, 0.01, 1.0, 1, nodes=16, dt=0.01)


def _patch_cli(monkeypatch, status, code, calls):
    """The solver call of a simulate job replaced by a fake run of ``status`` (exit ``code``)."""
    from ringbuckle.pipeline import execute

    def fake_run(job, partial, resume_it):
        argv = ["simulate", "--resume", str(partial)] if resume_it else job.argv + ["--out", str(partial)]
        calls.append(argv)
        # every parameter, as the real run records them (execute._same_params)
        params = io.load_run(partial).params if resume_it else job.params.meta_dict()
        _fake_run(partial, status, params=params)
        return code, None

    monkeypatch.setattr(execute._Job, "run", fake_run)


@pytest.mark.parametrize("status, code", [("completed", 0), ("contact", 0), ("failed", 1)])
def test_simulate_keeps_completed_contact_and_failed_runs(tmp_path, monkeypatch, tiny_spec, status, code):
    calls = []
    _patch_cli(monkeypatch, status, code, calls)
    out = tmp_path / "run.npz"
    assert pipeline.simulate(tiny_spec, out, {}, log=sys.stderr) == 0
    assert io.load_run(out).status == status
    assert not pipeline.partial_path(out).exists()


def test_interrupted_run_fails_the_rule_and_is_resumed_next_time(tmp_path, monkeypatch, tiny_spec):
    calls = []
    _patch_cli(monkeypatch, "interrupted", 130, calls)
    out = tmp_path / "run.npz"
    assert pipeline.simulate(tiny_spec, out, {}, log=sys.stderr) != 0
    assert not out.exists() and pipeline.partial_path(out).exists()
    _patch_cli(monkeypatch, "completed", 0, calls)
    assert pipeline.simulate(tiny_spec, out, {}, log=sys.stderr) == 0
    assert calls[-1][:2] == ["simulate", "--resume"]
    assert io.load_run(out).status == "completed"


def test_real_tiny_simulation(tmp_path, tiny_spec):
    out = tmp_path / "run.npz"
    assert pipeline.simulate(tiny_spec, out, {"quiet": True}, log=sys.stderr) == 0
    run = io.load_run(out)
    assert run.status == "completed" and run.t[-1] == pytest.approx(1.0)


# ----------------------------------------------------------------- the smoke build (slow)
@pytest.mark.slow
def test_smoke_build_produces_every_figure_and_table(tmp_path):
    root = tmp_path / "smoke"
    # a root in tmp_path is outside the working tree: allowed explicitly
    proc = snakemake("-j2", "--configfile", "workflow/config/smoke.yaml", "--config", f"root={root}",
                     "allow_outside_root=true", timeout=900)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for stem in pipeline.FIGURES:
        for ext in ("pdf", "png"):
            f = root / "figures" / f"{stem}.{ext}"
            assert f.is_file() and f.stat().st_size > 1000, f
    for name in pipeline.TABLES:
        df = rules.read_table(root / "results" / name)  # verification.csv starts with its commit stamp
        assert len(df) > 0, name
    claims = pd.read_csv(root / "results" / "claims.csv")
    assert list(claims.columns) == ["claim", "source", "expected", "measured", "tolerance", "holds",
                                    "why_tolerance", "note"]
    assert len(claims) >= 10
    assert "not evaluated" not in set(claims["measured"])
    prov = json.loads((root / "results" / "provenance.json").read_text())
    assert set(prov["run_statuses"]) <= {"completed", "contact", "failed"}
    assert prov["config_hash"] and prov["git_commit"]
    # the committed results/ and figures/ were not touched (everything went below root)
    assert not any(p.is_file() for p in (root.parent / "results").glob("*"))
    # restyling a figure reruns no simulation
    proc = snakemake("-n", "--configfile", "workflow/config/smoke.yaml", "--config", f"root={root}",
                     "allow_outside_root=true", "-R", "plot_fig03")
    assert "simulate_ring" not in proc.stdout.split("Job stats")[-1]
