"""Property-based tests (Hypothesis): every sub-command, API argument and config key under odd input.

The contract of issue 23, asserted for generated input instead of a list of probes:

* bad input -> one line on stderr, exit status 2 (``ValueError`` / ``TypeError`` from the API), no
  traceback, no file left behind, the input file unchanged;
* good input -> a correct answer (a run file that loads and carries a digest; a figure; JSON).

Inputs: numbers as text and as Python objects (NaN, +-inf, huge, tiny, negative, wrong types and
containers), corrupt and foreign run files (bytes flipped, cut, appended; arrays replaced; meta of
any JSON shape), odd paths, odd config values at every key of the smoke config. Runs are tiny
(N = 16, a few steps); ``max_examples`` is modest so the module takes well under a minute when the
machine is quiet. Cases known to break files other helpers own are listed in the report of
session 4 (helper integrity), not fixed here.
"""

from __future__ import annotations

import contextlib
import copy
import io as io_
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import ringbuckle  # noqa: E402
from ringbuckle import io as rio  # noqa: E402
from ringbuckle.cli import main  # noqa: E402
from ringbuckle.integrate.run import RunParams, simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
_SETTINGS = dict(deadline=None, derandomize=True, print_blob=True,
                 suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
FAST = settings(max_examples=20, **_SETTINGS)
FEW = settings(max_examples=8, **_SETTINGS)        # examples that draw a figure or plan a whole config
MANY = settings(max_examples=150, **_SETTINGS)     # the slow (marked) versions
#: the cost cap of a generated run that passes validation: nodes x steps (a 16-node run of 20 steps
#: takes ~10 ms; the cap keeps any one example under about a second)
MAX_WORK = 16 * 400

# -------------------------------------------------------------------------- strategies
NUMBER_TEXT = st.one_of(
    st.sampled_from(["nan", "NaN", "inf", "-inf", "+inf", "1e400", "-1e400", "1e-400", "5e-324", "1e308",
                     "-0", "0", "0.0", "1e-300", "abc", "", " ", "1,5", "0x10", "1_000", "١٢", "True",
                     "None", "[1]", "{}", "3" * 400, "-1", "2.5", "1e20", "9" * 30]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.text(max_size=8),
)

PY_VALUES = st.one_of(
    st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 5e-324, 1e-300, 0, -1, 0.0,
                     10**400, True, False, None, "12", "abc", "", [1.0], (1,), {"a": 1}, {1}, 1j, b"1",
                     np.float32(12), np.int64(3), np.float64("nan"), np.array([1.0, 2.0]), object()]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-10**20, max_value=10**20),
    st.text(max_size=5),
)


def call(argv):
    """``ringbuckle ARGV`` in this process: (exit status, stdout, stderr); never lets an exception out."""
    out, err = io_.StringIO(), io_.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:            # argparse
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:         # a traceback where one line is promised
            raise AssertionError(f"ringbuckle {' '.join(map(str, argv))} raised "
                                 f"{exc.__class__.__name__}: {exc}") from exc
    return code, out.getvalue(), err.getvalue()


def assert_refused(code, err, argv):
    lines = err.strip().splitlines()
    assert code == 2, (argv, code, err)
    assert len(lines) == 1 and "Traceback" not in err, (argv, err)


def snapshot(directory: Path) -> dict:
    """File name -> bytes of every file in ``directory`` (the "nothing left, nothing overwritten" check)."""
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()}


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("prop") / "good.npz"
    simulate(RunParams(pressure=12, nodes=16, dt=0.01, t_end=0.05), out=out, progress=False)
    return out


# -------------------------------------------------------------------------- simulate
SIM_BASE = ["simulate", "--pressure", "5", "--nodes", "16", "--dt", "0.01", "--t-end", "0.03", "--quiet"]
SIM_FLAGS = ["--pressure", "--nodes", "--dt", "--t-end", "--eps", "--seed", "--noise-nodes", "--mode", "--alpha",
             "--save-every", "--save-dt", "--rtol", "--atol", "--dt-max", "--contact-distance",
             "--max-newton-iter", "--checkpoint-seconds", "--ramp-time", "--t-end-ms", "--youngs", "--init",
             "--start", "--scheme", "--section"]


def _cheap(argv) -> bool:
    """True if ``ringbuckle simulate ARGV`` validates and is tiny enough to run here."""
    from ringbuckle.cli import UsageError
    from ringbuckle.cli.simulate import params_from_argv

    try:
        p = params_from_argv(argv[1:])
    except (UsageError, ValueError, TypeError, SystemExit):
        return True                          # refused: costs nothing
    except Exception:                        # noqa: BLE001 - reported by the property itself
        return True
    steps = p.t_end / min(p.dt, p.save_dt or p.dt)
    return p.nodes * steps <= MAX_WORK and (p.noise_nodes or 0) <= 4096 and p.rtol is None


@FAST
@given(flag=st.sampled_from(SIM_FLAGS), value=NUMBER_TEXT)
def test_simulate_any_value_of_any_flag(tmp_path_factory, flag, value):
    """Refused in one line with exit 2 and no file, or a run file that loads with its digest."""
    d = tmp_path_factory.mktemp("sim")
    out = d / "r.npz"
    argv = SIM_BASE + [flag, value, "--out", out]
    assume(_cheap(argv))
    code, _, err = call(argv)
    if code == 2:
        assert_refused(code, err, argv)
        assert snapshot(d) == {}, (argv, err)
    else:
        assert code in (0, 1), (argv, code, err)         # 1: the run failed, and says so
        run = rio.load_run(out)
        assert rio.DIGEST_KEY in run.meta and run.status in rio.STATUSES
        assert sorted(snapshot(d)) == ["r.npz"]


@FAST
@given(name=st.one_of(st.sampled_from(["", ".", "..", "/", "x/", "no/such/dir/r.npz", "r.npz/", "\0",
                                       "a" * 300 + ".npz", "-r.npz", " ", "r.npz"]),
                      st.text(min_size=1, max_size=12).filter(lambda s: "\0" not in s)))
def test_simulate_odd_output_paths(tmp_path_factory, name):
    d = tmp_path_factory.mktemp("out")
    argv = SIM_BASE + ["--out", str(d / name) if name not in ("", "/") else name]
    code, _, err = call(argv)
    if code == 0:
        assert any(p.is_file() for p in d.rglob("*")), (argv, err)
    else:
        assert_refused(code, err, argv)


# -------------------------------------------------------------------------- the Python API
API_KEYS = ["pressure", "nodes", "dt", "t_end", "init", "eps", "seed", "mode", "alpha0", "save_every", "start",
            "continue_after_contact", "contact_distance", "max_newton_iter", "checkpoint_seconds", "rtol",
            "save_dt", "ramp_time", "scheme", "noise_nodes", "youngs", "t_end_ms", "out", "progress"]


@FAST
@given(key=st.sampled_from(API_KEYS), value=PY_VALUES)
def test_api_simulate_any_value_of_any_argument(tmp_path_factory, key, value):
    """``ringbuckle.simulate``: ``ValueError``/``TypeError`` with one line, or a correct run."""
    from ringbuckle import api

    d = tmp_path_factory.mktemp("api")
    kw = {"pressure": 5.0, "nodes": 16, "dt": 0.01, "t_end": 0.03, key: value}
    if key == "out" and isinstance(value, str) and value:
        kw["out"] = d / value
    try:
        params, _ = api.run_params(**{k: v for k, v in kw.items() if k not in ("out", "progress")})
        cheap = params.nodes * params.t_end / params.dt <= MAX_WORK and params.rtol is None \
            and (params.noise_nodes or 0) <= 4096
    except (ValueError, TypeError):
        cheap = True
    assume(cheap)
    try:
        run = ringbuckle.simulate(**kw)
    except (ValueError, TypeError) as exc:
        assert str(exc) and "\n" not in str(exc), (key, value, str(exc))
        assert snapshot(d) == {}
        return
    assert run.status in ("completed", "contact", "failed")
    assert np.isfinite(run.x).all() or run.status == "failed"


@FAST
@given(path=st.one_of(PY_VALUES, st.sampled_from(["", ".", "/", "/nonexistent/r.npz", "\0", "a" * 5000])))
def test_api_load_run_any_argument(path):
    try:
        ringbuckle.load_run(path)
    except (ValueError, TypeError) as exc:
        assert "\n" not in str(exc)
    else:
        raise AssertionError(f"load_run({path!r}) returned a run")


# -------------------------------------------------------------------------- corrupt and foreign files
MUTATION = st.one_of(
    st.tuples(st.just("flip"), st.integers(min_value=0), st.integers(min_value=1, max_value=255)),
    st.tuples(st.just("cut"), st.integers(min_value=0), st.just(0)),
    st.tuples(st.just("append"), st.binary(min_size=1, max_size=64), st.just(0)),
)


def mutate(data: bytes, m) -> bytes:
    kind, a, b = m
    if kind == "flip":
        i = a % len(data)
        return data[:i] + bytes([data[i] ^ b]) + data[i + 1:]
    if kind == "cut":
        return data[:a % len(data)]
    return data + a


def _reader_argv(cmd, path, out_dir):
    return {"plot": ["plot", path, "-o", out_dir / "o.png"],
            "animate": ["animate", path, "-o", out_dir / "o.gif", "--quiet", "--dpi", "20"],
            "resume": ["simulate", "--resume", path, "--quiet"]}[cmd]


def _check_reader(cmd, bad, d, before):
    argv = _reader_argv(cmd, bad, d)
    code, _, err = call(argv)
    after = snapshot(d)
    if code == 2:
        assert_refused(code, err, argv)
        assert after == before, (argv, err)               # nothing written, the input unchanged
    else:
        assert code == 0, (argv, code, err)
        assert after[bad.name] == before[bad.name] or cmd == "resume"
        assert set(after) - set(before) <= {"o.png", "o.gif"}
    return code


@FEW
@given(cmd=st.sampled_from(["plot", "animate", "resume"]), m=MUTATION)
def test_readers_of_damaged_files(tmp_path_factory, run_file, cmd, m):
    """Any flipped byte, cut or tail: refused in one line (CRC, digest, zip structure) or read intact."""
    d = tmp_path_factory.mktemp("bad")
    data = run_file.read_bytes()
    bad = d / "bad.npz"
    bad.write_bytes(mutate(data, m))
    code = _check_reader(cmd, bad, d, snapshot(d))
    if code == 0 and cmd != "resume":
        # read as good: then the arrays are those of the good file (the damage was outside them)
        ref, got = rio.load_run(run_file), rio.load_run(bad)
        np.testing.assert_array_equal(got.x, ref.x)


JSON = st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
                    lambda kids: st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=5), kids, max_size=3),
                    max_leaves=8)
META_KEYS = ["status", "contact_time", "params", "physical", "message", "newton", rio.DIGEST_KEY]
PARAM_KEYS = ["pressure", "nodes", "dt", "t_end", "init", "eps", "seed", "mode", "save_every", "save_dt"]


@FEW
@given(cmd=st.sampled_from(["plot", "animate", "resume", "load_run"]),
       key=st.sampled_from(META_KEYS + [f"params.{k}" for k in PARAM_KEYS] + ["physical.radius", "<root>"]),
       value=JSON)
def test_readers_of_any_meta(tmp_path_factory, run_file, cmd, key, value):
    """Meta of any JSON shape or value at any key the readers use: a one-line refusal or a figure."""
    d = tmp_path_factory.mktemp("meta")
    run = rio.load_run(run_file)
    meta = copy.deepcopy(run.meta)
    if key == "<root>":
        meta = value
    elif key == "physical.radius":
        meta["physical"] = {"radius": value, "t_star": 0.01, "P": 12.0, "inputs": {}}
    elif "." in key:
        meta["params"][key.split(".", 1)[1]] = value
    else:
        meta[key] = value
    with np.load(run_file) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["meta"] = np.array(json.dumps(meta))
    bad = d / "bad.npz"
    np.savez(bad, **arrays)
    if cmd == "load_run":
        try:
            rio.load_run(bad)
        except rio.RunFileError as exc:
            assert "\n" not in str(exc) and "bad.npz" in str(exc)
        return
    _check_reader(cmd, bad, d, snapshot(d))


@FAST
@given(arrays=st.dictionaries(st.sampled_from(["t", "s", "x", "y", "theta", "kappa", "Fx", "Fy", "lam", "meta",
                                               "energy", "state_t", "other"]),
                              st.one_of(st.integers(0, 4).map(lambda n: np.zeros(n)),
                                        st.integers(0, 3).map(lambda n: np.ones((n, 16))),
                                        st.just(np.array("{}")), st.just(np.array("[]")),
                                        st.just(np.array(json.dumps({"status": "completed"}))),
                                        st.just(np.array([1 + 2j])), st.just(np.array(["a", "b"]))),
                              max_size=10),
       cmd=st.sampled_from(["plot", "animate", "resume"]))
def test_readers_of_foreign_npz(tmp_path_factory, arrays, cmd):
    d = tmp_path_factory.mktemp("foreign")
    bad = d / "bad.npz"
    np.savez(bad, **arrays)
    _check_reader(cmd, bad, d, snapshot(d))


@FEW
@given(name=st.sampled_from(["r.png", "r.gif", "r.npz", "link.png", "link.gif", "sub/", "o.pdf", "o.mp4",
                             "o.txt", "", "."]),
       cmd=st.sampled_from(["plot", "animate"]))
def test_outputs_never_replace_a_run(tmp_path_factory, run_file, name, cmd):
    """-o onto the input, a symlink to it, a directory, a wrong suffix: refused, the run unchanged."""
    d = tmp_path_factory.mktemp("o")
    src = d / ("r.png" if cmd == "plot" else "r.gif")
    src.write_bytes(run_file.read_bytes())
    (d / "sub").mkdir()
    if name.startswith("link"):
        (d / name).symlink_to(src)
    before = src.read_bytes()
    argv = [cmd, src, "-o", d / name if name else ""] + (["--quiet", "--dpi", "20"] if cmd == "animate" else [])
    code, _, err = call(argv)
    assert src.read_bytes() == before
    if name in ("o.pdf", "o.gif") and code == 0:
        assert (d / name).read_bytes()[:4] in (b"%PDF", b"GIF8")
    else:
        assert_refused(code, err, argv)


@FAST
@given(flag=st.sampled_from(["--fps", "--every", "--max-frames", "--dpi", "--color", "--units"]), value=NUMBER_TEXT)
def test_animate_any_option_value(tmp_path_factory, run_file, flag, value):
    d = tmp_path_factory.mktemp("anim")
    if flag == "--dpi":
        with contextlib.suppress(ValueError, OverflowError):
            assume(float(value) <= 100)               # a 4 in frame at 1e6 dpi is a legal, huge image
    argv = ["animate", run_file, "-o", d / "o.gif", "--quiet", "--dpi", "20", flag, value]
    code, _, err = call(argv)
    if code == 0:
        assert (d / "o.gif").read_bytes()[:4] == b"GIF8"
    else:
        assert_refused(code, err, argv)
        assert snapshot(d) == {}


# -------------------------------------------------------------------------- theory, compare
@FAST
@given(value=NUMBER_TEXT, as_json=st.booleans())
def test_theory_any_pressure(value, as_json):
    argv = ["theory", "--pressure", value] + (["--json"] if as_json else [])
    code, out, err = call(argv)
    if code == 0:
        if as_json:
            json.loads(out)
        assert out.strip()
    else:
        assert_refused(code, err, argv)


@FAST
@given(a=st.sampled_from(["empty", "missing", "file", "csv", "bad_csv"]),
       b=st.sampled_from(["empty", "missing", "file", "csv", "bad_csv"]))
def test_compare_odd_folders(tmp_path_factory, a, b):
    d = tmp_path_factory.mktemp("cmp")

    def folder(kind, name):
        p = d / name
        if kind == "missing":
            return p
        if kind == "file":
            p.write_text("x")
            return p
        p.mkdir()
        if kind == "csv":
            (p / "t.csv").write_text("run,x\nr1,1.0\n")
        if kind == "bad_csv":
            (p / "t.csv").write_bytes(b"\xff\xfe,\x00\n\"unterminated\n")
        return p

    argv = ["compare", folder(a, "A"), folder(b, "B")]
    code, _, err = call(argv)
    assert code in (0, 1, 2), (argv, code)
    if code == 2:
        assert_refused(code, err, argv)
    if code == 0:                     # "agree" needs something to agree on
        assert a == b == "csv", (argv, err)


# -------------------------------------------------------------------------- config keys
def _leaves(cfg, path=()):
    if isinstance(cfg, dict):
        for k, v in cfg.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(cfg, list):
        for i, v in enumerate(cfg):
            yield from _leaves(v, path + (i,))
        yield path                    # the list itself
    else:
        yield path


SMOKE = yaml.safe_load((ROOT / "workflow/config/smoke.yaml").read_text())
LEAVES = sorted(set(_leaves(SMOKE)), key=str)
CONFIG_VALUES = st.one_of(PY_VALUES.filter(lambda v: isinstance(v, (int, float, str, bool, list, dict))
                                           or v is None), JSON, NUMBER_TEXT)


#: config defects this property found in session 4 (tracebacks from pipeline/plan.py and
#: theory/units.py), now one-line errors: kept as reproducers, and no longer skipped by the property
FORMER_CONFIG_DEFECTS = [
    # (path, value, exception it raised): the reproducer, as the Snakefile's checks meet it
    (("experiment", "youngs"), 10**400, OverflowError),                 # units.py: float(int) overflows
    (("resolution", "dt"), 5e-324, OverflowError),                     # plan.py: round(t_end / dt) = inf
    (("loading_rate", "dt"), 5e-324, OverflowError),                   # plan.py via loading_rate.py
    (("long_time", "alpha0"), 5e-324, ZeroDivisionError),              # plan.py via long_time.py
    (("mode_statistics", "nodes_check", "pressures"), [1.0], ZeroDivisionError),   # plan.py: P <= 3
]


def _smoke_with(path, value):
    """The smoke config with ``value`` at ``path``."""
    cfg = copy.deepcopy(SMOKE)
    node = cfg
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return cfg


def _run_config_checks(cfg):
    import jsonschema

    from ringbuckle import pipeline
    from ringbuckle.pipeline.config import check_root

    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    pipeline.parse_config_strings(cfg)
    jsonschema.validate(cfg, schema)
    pipeline.check_finite(cfg)
    check_root(cfg, cwd=ROOT)
    pipeline.check_config(cfg)


def _config_property(path, value):
    """The Snakefile's checks in order: strings parsed, schema, finite, root, the plan; each one line."""
    import jsonschema

    from ringbuckle import pipeline

    cfg = _smoke_with(path, value)
    try:
        _run_config_checks(cfg)
    except jsonschema.ValidationError:
        return                        # Snakemake prints the schema's message naming the key
    except ValueError as exc:
        # one line (some messages of the plan do not name the key: reported in session 4)
        assert str(exc) and "\n" not in str(exc), (path, value, str(exc))
        return
    # accepted: the plan is a list of valid runs (check_config ran every one through the simulate checks)
    assert pipeline.all_runs(pipeline.plan(cfg))


@FEW
@given(path=st.sampled_from(LEAVES), value=CONFIG_VALUES)
def test_any_config_key_any_value(path, value):
    _config_property(path, value)


@pytest.mark.slow
@MANY
@given(path=st.sampled_from(LEAVES), value=CONFIG_VALUES)
def test_any_config_key_any_value_many(path, value):
    _config_property(path, value)


def test_config_key_strategy_covers_every_key():
    """Every key of the smoke config is among the generated paths (so none is left untested)."""
    tops = {p[0] for p in LEAVES}
    assert tops == set(SMOKE)
    assert len(LEAVES) > 50


@pytest.mark.parametrize("path,value,exc", FORMER_CONFIG_DEFECTS, ids=lambda x: str(x)[:30])
def test_former_config_defects_are_one_line_errors(path, value, exc):
    try:
        _run_config_checks(_smoke_with(path, value))
    except ValueError as err:
        assert "\n" not in str(err)          # the contract: this is what passes
        return
    except exc:
        raise AssertionError(f"config {path} = {value!r}: {exc.__name__} instead of a one-line ValueError")
    raise AssertionError("accepted")
