"""The SLURM profile (workflow/profiles/slurm) parses, covers every rule, and dry-runs.

Fast: nothing is submitted, no SLURM needed. The real run on a one-node SLURM
cluster is `.ci/slurm`, called from `.ci/run`.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "workflow" / "profiles" / "slurm"
SMOKE = ROOT / "workflow" / "config" / "smoke.yaml"
SNAKEFILE = ROOT / "Snakefile"
RESOURCES = {"runtime", "mem_mb", "cpus_per_task"}


def _profile():
    return yaml.safe_load((PROFILE / "config.yaml").read_text())


def _snakemake(*args, timeout=120):
    """Run this interpreter's snakemake from the repository root."""
    env = dict(os.environ)
    env.pop("SNAKEMAKE_PROFILE", None)  # only the profile under test
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout,
    )


def _need_workflow():
    pytest.importorskip("snakemake")
    pytest.importorskip("snakemake_executor_plugin_slurm",
                        reason="snakemake-executor-plugin-slurm is not installed")


@pytest.fixture(scope="module")
def rules():
    _need_workflow()
    res = _snakemake("--list-rules", "--configfile", str(SMOKE), "--workflow-profile", "none")
    assert res.returncode == 0, res.stderr[-3000:]
    names = {line.strip() for line in res.stdout.splitlines()
             if re.fullmatch(r"\s*[A-Za-z_][A-Za-z0-9_]*\s*", line)}
    names.discard("all")
    assert names, res.stdout
    return names


def test_profile_parses():
    prof = _profile()
    assert prof["executor"] == "slurm"
    assert int(prof["jobs"]) >= 1
    defaults = prof["default-resources"]
    assert RESOURCES <= set(defaults), defaults
    for rule, res in prof.get("set-resources", {}).items():
        assert RESOURCES <= set(res), f"{rule}: {res}"
        assert int(res["runtime"]) > 0 and int(res["mem_mb"]) > 0 and int(res["cpus_per_task"]) >= 1
    # the test cluster's settings stay on .ci/slurm's command line, not in the profile
    for key in prof:
        assert not key.startswith("slurm-status-command"), key


def test_profile_keys_are_snakemake_options():
    """Every top-level key of the profile is a long option of this snakemake."""
    pytest.importorskip("snakemake_executor_plugin_slurm",
                        reason="snakemake-executor-plugin-slurm is not installed")
    res = _snakemake("--help")
    assert res.returncode == 0, res.stderr[-2000:]
    options = set(re.findall(r"--([a-z][a-z0-9-]*)", res.stdout))
    unknown = [key for key in _profile() if key not in options]
    assert not unknown, f"not snakemake options: {unknown}"


def test_profile_names_only_rules_that_exist(rules):
    # every other rule gets default-resources; a misspelt rule name would be silently ignored
    prof = _profile()
    set_res = set(prof.get("set-resources", {}))
    assert not set_res - rules, f"set-resources for rules that do not exist: {sorted(set_res - rules)}"
    groups = prof.get("groups", {})
    assert not set(groups) - rules, f"groups for rules that do not exist: {sorted(set(groups) - rules)}"


def test_every_post_processing_rule_is_in_the_post_group():
    # the group directive lives in the generated rules: one SLURM job runs all tables and figures
    from ringbuckle import pipeline

    text = (ROOT / "workflow" / "rules" / "analyse.smk").read_text() + (ROOT / "workflow" / "rules" / "plot.smk").read_text()
    assert text.count('group:\n            "post"') == 2      # the two generated rule blocks
    assert 'group:\n        "post"' in text                   # write_provenance
    assert pipeline.TABLE_RULES and pipeline.FIGURE_RULES


def test_dry_run_smoke_with_slurm_profile(rules):
    res = _snakemake("-n", "--profile", str(PROFILE), "--workflow-profile", "none",
                     "--configfile", str(SMOKE))
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-4000:]
    assert "This was a dry-run" in out or "Nothing to be done" in out, out[-4000:]
    assert "simulate_ring" in out or "Nothing to be done" in out


def test_ci_script_is_executable_bash():
    script = ROOT / ".ci" / "slurm"
    assert script.exists()
    assert os.access(script, os.X_OK), ".ci/slurm must be executable"
    bash = shutil.which("bash")
    if bash is None:
        pytest.skip("no bash")
    res = subprocess.run([bash, "-n", str(script)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
