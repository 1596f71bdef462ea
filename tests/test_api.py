"""The Python API (``ringbuckle.simulate``, ``ringbuckle.load_run``) against the command line.

The reference for the API is the CLI run as a separate code path (argument
parsing, file writing, loading): both must give the same arrays bit for bit
(same inputs and seed -> same numbers).  Physical units are checked against
the formulas of section II.A (`eqn:Pdefn`) written out here.
"""

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ringbuckle
from ringbuckle import cli
from ringbuckle.io import FIELDS, load_run

API_PAGE = Path(__file__).resolve().parents[1] / "docs" / "user" / "api.md"  # the user guide's example
PHYS = dict(youngs=42e3, density=1000.0, radius=0.024, section="square", thickness=1e-3, tension=0.0025)


def _cli(argv, capsys):
    try:
        rc = cli.main(argv)
    except SystemExit as exc:
        rc = exc.code
    return rc, [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]


def _same(a, b):
    for k in ("t", "s") + FIELDS:
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert a.meta["params"] == b.meta["params"]
    assert a.meta.get("physical") == b.meta.get("physical")


def test_api_equals_cli_bit_for_bit(tmp_path, capsys):
    out = tmp_path / "cli.npz"
    rc, err = _cli(["simulate", "--pressure", "12", "--nodes", "32", "--dt", "0.01", "--t-end", "0.1",
                    "--seed", "3", "--eps", "0.01", "--save-every", "2", "--out", str(out), "--quiet"], capsys)
    assert rc == 0, err
    api = ringbuckle.simulate(pressure=12.0, nodes=32, dt=0.01, t_end=0.1, seed=3, eps=0.01, save_every=2)
    _same(api, load_run(out))
    assert api.t.size == 6                 # steps 0, 2, ..., 10


def test_api_physical_equals_cli(tmp_path, capsys):
    out = tmp_path / "cli.npz"
    argv = ["simulate", "--nodes", "32", "--dt", "0.01", "--t-end-ms", "15", "--out", str(out), "--quiet"]
    for k, v in PHYS.items():
        argv += ["--" + k, str(v)]
    rc, err = _cli(argv, capsys)
    assert rc == 0, err
    api = ringbuckle.simulate(nodes=32, dt=0.01, t_end_ms=15, **PHYS)
    _same(api, load_run(out))
    h, a = PHYS["thickness"], PHYS["radius"]
    B = PHYS["youngs"] * h**4 / 12                       # square section, I = h^4 / 12
    t_star = a**2 * math.sqrt(PHYS["density"] * h**2 / B)
    assert api.params["pressure"] == pytest.approx(PHYS["tension"] * a**3 / B, rel=1e-13)
    # t_end converted once from ms: 15 ms / t*
    assert api.params["t_end"] == pytest.approx(15e-3 / t_star, rel=1e-13)


@pytest.mark.parametrize("kw, words", [
    (dict(pressure=8.0, nodes=4, t_end=0.1), "nodes"),
    (dict(pressure=8.0, dt=-1.0, t_end=0.1), "dt"),
    (dict(pressure=8.0, t_end=0.1, init="wave"), "init"),
    (dict(pressure="8", t_end=0.1), "pressure"),
    (dict(pressure=8.0), "t_end"),
    (dict(t_end=0.1), "pressure"),
    (dict(pressure=8.0, t_end=0.1, youngs=1e5), "not both"),
    (dict(t_end=0.1, youngs=1e5, density=1e3), "incomplete physical ring"),
    (dict(t_end=0.1, **{**PHYS, "pressure_load": 3.0}), "not both"),
    (dict(t_end=0.1, **{**PHYS, "tension": -1.0}), "tension"),
    (dict(pressure=8.0, t_end_ms=3.0), "physical"),
    (dict(t_end=0.1, t_end_ms=3.0, **PHYS), "not both"),
    (dict(pressure=8.0, t_end=0.1, out="/nonexistent-dir/x.npz"), "does not exist"),
])
def test_bad_keywords_raise_one_line_value_error(kw, words):
    with pytest.raises(ValueError) as exc:
        ringbuckle.simulate(**kw)
    msg = str(exc.value)
    assert words in msg and "\n" not in msg


@pytest.mark.parametrize("extra, words", [
    (["--pressure", "8", "--youngs", "1e5", "--t-end", "0.1"], "not both"),
    (["--youngs", "1e5", "--density", "1e3", "--t-end", "0.1"], "--radius"),
    (["--pressure", "8", "--t-end-ms", "3"], "physical"),
])
def test_cli_physical_errors(tmp_path, capsys, extra, words):
    out = tmp_path / "x.npz"
    rc, err = _cli(["simulate", "--out", str(out), *extra], capsys)
    assert rc == 2 and len(err) == 1 and words in err[0], err
    assert not out.exists()


def test_import_is_cheap_and_lazy():
    code = ("import sys, ringbuckle; heavy = [m for m in ('numpy', 'scipy', 'matplotlib', 'numba') "
            "if m in sys.modules]; print(heavy); f = ringbuckle.simulate; "
            "print(f.__module__, ringbuckle.load_run.__module__, ringbuckle.RunResult.__module__)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[:2] == ["[]", "ringbuckle.api ringbuckle.api ringbuckle.io"]
    with pytest.raises(AttributeError):
        _ = ringbuckle.no_such_name


def _readme_example():
    blocks = re.findall(r"```python\n(.*?)```", API_PAGE.read_text(), flags=re.S)
    assert blocks, "no python block in docs/user/api.md"
    return blocks[0]


def test_readme_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(_readme_example(), "docs/user/api.md", "exec"), {})
    out = capsys.readouterr().out
    assert (tmp_path / "mode3.npz").is_file()
    assert "completed 11 snapshots" in out          # what the example's comment promises


def test_resume_keeps_physical_units(tmp_path, monkeypatch):
    from ringbuckle.integrate import run as run_mod

    ref = ringbuckle.simulate(nodes=32, dt=0.01, t_end=0.05, **PHYS)
    enter = run_mod._Interrupt.__enter__

    def stop_at_once(self):            # as if SIGTERM arrived during the first step
        out = enter(self)
        self.signal = "SIGTERM"
        return out

    monkeypatch.setattr(run_mod._Interrupt, "__enter__", stop_at_once)
    path = tmp_path / "cut.npz"
    cut = ringbuckle.simulate(nodes=32, dt=0.01, t_end=0.05, out=path, **PHYS)
    assert cut.status == "interrupted" and cut.meta["physical"] == ref.meta["physical"]
    monkeypatch.setattr(run_mod._Interrupt, "__enter__", enter)
    resumed = run_mod.resume(path, progress=False)
    assert resumed.status == "completed"
    _same(resumed, ref)                # bit for bit, physical meta included
