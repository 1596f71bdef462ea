"""The ``theory`` and ``units`` sub-commands, run as a user would (subprocess)."""

import json
import subprocess
import sys

import pytest

from ringbuckle.theory import linear
from ringbuckle.theory import units

PY = sys.executable  # /work/venv/bin/python under the project's pytest


def _run(*args):
    return subprocess.run([PY, "-m", "ringbuckle", *args], capture_output=True, text=True, timeout=60)


def test_theory_json_keys_and_values():
    r = _run("theory", "--pressure", "105", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("n_star", "sigma_max", "n_c", "n_asymptotic", "unstable_modes", "growth_time"):
        assert key in d
    # values from the library (independently tested in test_linear)
    assert d["n_star"] == 7
    assert d["sigma_max"] == pytest.approx(linear.most_unstable_mode(105)[1], rel=1e-12)
    assert d["n_c"] == pytest.approx(linear.continuous_mode(105), rel=1e-12)
    assert d["unstable_modes"] == list(range(2, 11))  # 10^2 - 1 = 99 < 105 < 120
    assert d["switch_pressure_below"] < 105 < d["switch_pressure_above"]


def test_theory_human_readable_and_stable():
    # P = 8.7 is the paper's "mode 3" WNA case (0.7 above p_3 = 8), yet the fastest
    # mode there is n = 2 (sigma 3.70 vs 2.24): mode 3 is selected only by seeding it.
    r = _run("theory", "--pressure", "8.7")
    assert r.returncode == 0 and "n* = 2" in r.stdout and "[2, 3]" in r.stdout
    r = _run("theory", "-P", "2", "--json")
    d = json.loads(r.stdout)
    assert d["n_star"] == 0 and d["unstable_modes"] == [] and d["growth_time"] is None


def test_units_json_paper_experiment():
    r = _run("units", "--youngs", "42e3", "--density", "1000", "--radius", "0.024",
             "--section", "square", "--thickness", "1e-3", "--tension", "0.0265", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("P", "t_star", "bending_stiffness", "n_star", "growth_time"):
        assert key in d
    ref = units.ring_parameters(42e3, 1000, 0.024, "square", 1e-3, tension=0.0265)
    assert d["P"] == pytest.approx(ref["P"], rel=1e-12)
    assert d["n_star"] == 7


@pytest.mark.parametrize("args", [
    ["theory", "--pressure", "nan"],
    ["theory", "--pressure", "abc"],
    ["theory"],
    ["units", "--youngs", "-1", "--density", "1000", "--radius", "0.024",
     "--section", "square", "--thickness", "1e-3", "--tension", "0.0265"],
    ["units", "--youngs", "1e3", "--density", "1000", "--radius", "0.024",
     "--section", "square", "--thickness", "0", "--pressure-load", "3"],
    ["units", "--youngs", "1e3", "--density", "1000", "--radius", "0.024",
     "--section", "square", "--thickness", "1e-3"],
    ["units", "--youngs", "1e3", "--density", "1000", "--radius", "0.024",
     "--section", "hexagon", "--thickness", "1e-3", "--tension", "1"],
])
def test_bad_input_exits_2_with_one_line(args):
    r = _run(*args)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert r.stdout == ""
