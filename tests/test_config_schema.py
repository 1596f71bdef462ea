"""The pipeline config: schema checks and config hygiene (STYLE)."""

import copy
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate

from ringbuckle import pipeline

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")
CONFIGS = {name: ROOT / "workflow" / "config" / f"{name}.yaml" for name in ("paper", "smoke")}
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def load(name="paper"):
    return yaml.safe_load(CONFIGS[name].read_text())


def check(cfg):
    """Validate as the Snakefile does: the schema, then the finiteness walk."""
    validate(cfg, schema=SCHEMA)
    pipeline.check_finite(cfg)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_shipped_configs_are_valid(name):
    check(load(name))


def _keys(d, prefix=""):
    out = set()
    if isinstance(d, dict):
        for k, v in d.items():
            out.add(prefix + k)
            out |= _keys(v, prefix + k + ".")
    elif isinstance(d, list):
        for v in d:
            out |= _keys(v, prefix + "[].")
    return out


def test_smoke_has_the_same_keys_as_paper():
    """--configfile merges into paper.yaml: a key missing from smoke would be inherited silently."""
    assert _keys(load("smoke")) == _keys(load("paper"))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_every_yaml_key_has_a_comment(name):
    for i, line in enumerate(CONFIGS[name].read_text().splitlines(), 1):
        if re.match(r"^\s*(- )?[A-Za-z_]+:", line) and "#" not in line:
            # a key of a flow mapping inside a list item is described by its parent's comment
            raise AssertionError(f"{CONFIGS[name].name}:{i}: key without a comment: {line.strip()}")


def _properties(schema, path="config"):
    for key, sub in schema.get("properties", {}).items():
        yield f"{path}.{key}", sub
        yield from _properties(sub, f"{path}.{key}")
        if "items" in sub and isinstance(sub["items"], dict):
            yield from _properties(sub["items"], f"{path}.{key}[]")


def test_every_schema_key_has_a_description_and_a_default():
    schema = yaml.safe_load(Path(SCHEMA).read_text())
    for path, sub in _properties(schema):
        assert "description" in sub or "$ref" in sub, f"{path} has no description"
        if "[]" not in path:  # keys inside list items are required, not defaulted
            assert "default" in sub, f"{path} has no default"


def test_defaults_fill_a_partial_config():
    cfg = {"root": "x"}
    validate(cfg, schema=SCHEMA)
    assert cfg["resolution"] == {"nodes": 256, "dt": 0.001}
    assert cfg["noise"]["eps"] == 0.005
    assert cfg["seeded"]["modes"][1]["shape_pressure"] == 8.7


BAD = [
    # (description, mutation, text the error must contain)
    ("unknown key", lambda c: c["resolution"].update(nodez=256), "nodez"),
    ("unknown top-level key", lambda c: c.update(pressures=[1]), "pressures"),
    ("wrong type", lambda c: c["resolution"].update(nodes="many"), "nodes"),
    ("float string from YAML 1.1", lambda c: c["resolution"].update(dt="1e-3"), "dt"),
    ("N < 8", lambda c: c["resolution"].update(nodes=4), "nodes"),
    ("dt <= 0", lambda c: c["resolution"].update(dt=0.0), "dt"),
    ("negative dt in a list", lambda c: c["length"]["resolutions"][0].update(dt=-1e-3), "dt"),
    ("eps < 0", lambda c: c["noise"].update(eps=-1e-3), "eps"),
    ("NaN in a P list", lambda c: c["mode_selection"]["pressures"].append(math.nan), "pressures"),
    ("inf in a P list", lambda c: c["zoology"]["pressures"].append(math.inf), "pressures"),
    ("negative pressure", lambda c: c["zoology"]["pressures"].append(-1.0), "pressures"),
    ("mode < 2", lambda c: c["seeded"]["modes"][0].update(n=1), "n"),
    ("alpha0 <= 0", lambda c: c["seeded"].update(alpha0=0.0), "alpha0"),
    ("unknown solver start", lambda c: c["solver"].update(start="warm"), "start"),
    ("empty seed list", lambda c: c["mode_selection"].update(seeds=[]), "seeds"),
    ("boolean as a number", lambda c: c["zoology"].update(snapshots=True), "snapshots"),
]


@pytest.mark.parametrize("what, mutate, key", BAD, ids=[b[0] for b in BAD])
def test_bad_config_is_rejected_naming_the_key(what, mutate, key):
    cfg = copy.deepcopy(load("paper"))
    mutate(cfg)
    with pytest.raises(Exception) as info:
        check(cfg)
    assert re.search(rf"\b{re.escape(key)}\b", str(info.value)), str(info.value)


def test_snakemake_rejects_a_bad_config_before_any_job(tmp_path):
    """The real command: a typo'd key fails at parse time, naming it; nothing is written."""
    bad = tmp_path / "bad.yaml"
    cfg = load("smoke")
    cfg["root"] = str(tmp_path / "out")
    cfg["noise"]["epsilon"] = 0.01
    bad.write_text(yaml.safe_dump(cfg))
    proc = subprocess.run([str(SNAKEMAKE), "-n", "--configfile", str(bad)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert "epsilon" in proc.stdout + proc.stderr
    assert not (tmp_path / "out").exists()


def test_snakemake_rejects_nan_naming_the_key(tmp_path):
    bad = tmp_path / "nan.yaml"
    text = CONFIGS["smoke"].read_text().replace("root: smoke ", f"root: {tmp_path / 'out'} ")
    text = text.replace("pressures: [4, 8, 32, 128]", "pressures: [4, .nan, 32]")
    bad.write_text(text)
    proc = subprocess.run([str(SNAKEMAKE), "-n", "--configfile", str(bad)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert "mode_selection" in proc.stdout + proc.stderr and "pressures" in proc.stdout + proc.stderr
