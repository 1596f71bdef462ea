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


# -- per-mode growth rates on a grid (model.dispersion) and huge P (issue 23 item 6) --

def test_theory_nodes_lists_grid_rates():
    r = _run("theory", "--pressure", "256", "--nodes", "256", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    from ringbuckle.model import dispersion as discrete

    assert [m["n"] for m in d["modes"]] == list(range(2, 17))
    for m in d["modes"]:
        assert m["sigma"] == pytest.approx(float(linear.growth_rate(m["n"], 256.0)), rel=1e-14)
        assert m["sigma_grid"] == pytest.approx(float(discrete.growth_rate_grid(m["n"], 256.0, 256)), rel=1e-14)
    # issue 24's seeded run: mode 14 grows 2.29 % slower than eq:Sigma at N = 256 (BDF2 at dt = 1e-3
    # adds +0.4 %, which a run shows and sigma_grid, the spatial semi-discretisation, does not: 0.1 %)
    m14 = d["modes"][12]
    assert m14["n"] == 14 and m14["grid_error"] == pytest.approx(-0.0229, abs=1e-3)
    assert d["n_star_grid"] == 11
    text = _run("theory", "--pressure", "256", "--nodes", "128")
    assert text.returncode == 0 and "grid's fastest mode" in text.stdout and "-11.06" in text.stdout
    # without --nodes the rates are listed with sigma_grid null
    d = json.loads(_run("theory", "--pressure", "105", "--json").stdout)
    assert [m["n"] for m in d["modes"]] == list(range(2, 11)) and d["modes"][0]["sigma_grid"] is None


def _exact_n_star(P):
    """Independent of the switch pressures: argmax of eq:Sigma in rational arithmetic near (P/2)^(1/2)."""
    import math
    from fractions import Fraction

    p = Fraction(P)
    nc = math.isqrt(int(p) // 2)

    def s2(n):
        x = Fraction(n * n)
        return x * (x - 1) / (x + 1) * (p - (x - 1))

    window = range(max(2, nc - 3), nc + 4)
    best = max(s2(n) for n in window)
    return min(n for n in window if s2(n) == best)


@pytest.mark.parametrize("P", ["1e13", "1e18", "1e20", "1e30", "1e36", "1e37", "1e38", "1e50", "1e100"])
def test_theory_answers_up_to_1e100(P, capsys):
    # text and JSON both answer (issue 23 item 6: TypeError at 1e37, OverflowError at 1e38);
    # in process (main() is what the subprocess runs; 27 subprocesses cost a minute)
    from ringbuckle.cli import main

    assert main(["theory", "--pressure", P]) == 0
    out, err = capsys.readouterr()
    assert "most unstable mode" in out and "n* =" in out and err == ""
    assert main(["theory", "--pressure", P, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    # n* exact for the float P (the float argmax of eq:Sigma picked 780 for 781 at 1e18)
    assert d["n_star"] == _exact_n_star(float(P))
    assert len(d["modes"]) == 1000 and any(m["n"] == d["n_star"] for m in d["modes"])
    if d["switch_pressures_resolved"]:
        assert d["switch_pressure_below"] <= float(P) < d["switch_pressure_above"]
    assert main(["theory", "--pressure", P, "--nodes", "64"]) == 0
    assert "not on a grid of N = 64" in capsys.readouterr().out


@pytest.mark.parametrize("args", [["--pressure", "1e101"], ["--pressure", "100", "--nodes", "4"],
                                  ["--pressure", "100", "--nodes", "abc"],
                                  ["--pressure", "100", "--nodes", str(1 << 21)]])
def test_theory_refusals_are_one_line(args):
    r = _run("theory", *args)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_switch_pressure_is_exact_at_huge_n():
    # against rational arithmetic of the defining equation sigma^2(n) = sigma^2(n+1) (to 1 ulp)
    from fractions import Fraction

    for n in (2, 7, 1000, 10**8, 10**15, 10**20):
        a = lambda x: Fraction(x * (x - 1), x + 1)          # noqa: E731
        x0, x1 = n * n, (n + 1) ** 2
        exact = (a(x1) * (x1 - 1) - a(x0) * (x0 - 1)) / (a(x1) - a(x0))
        assert float(linear.switch_pressure(n)) == pytest.approx(float(exact), rel=2.3e-16)


def test_theory_starts_without_the_solver_or_matplotlib():
    """``ringbuckle theory`` builds only its own parser (cli.build_parser(only)): no numba, no pyplot.

    The reference is the import system itself (``sys.modules`` of a fresh process); the answer
    printed must be eq:Sigma's n* at P = 8 (mode 2: sigma_2 = 3.70 > sigma_3), so the shortcut
    still runs the command.
    """
    import subprocess
    import sys

    code = ("import sys, contextlib, io; from ringbuckle.cli import main\n"
            "out = io.StringIO()\n"
            "with contextlib.redirect_stdout(out): rc = main(['theory', '--pressure', '8', '--json'])\n"
            "print(rc, 'numba' in sys.modules, 'matplotlib.pyplot' in sys.modules); print(out.getvalue())")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    first, rest = proc.stdout.split("\n", 1)
    assert first == "0 False False", first
    import json
    assert json.loads(rest)["n_star"] == 2
