"""The pinned floating-point path (ringbuckle._platform): the same run files whatever the CPU offers.

The reference is bit-identity itself: a run made with the CPU's features seen
by every library, and the same run with a reduced set (glibc told that the CPU
lacks AVX, AVX-512, SSE4.1/4.2 as well as FMA/AVX2; numpy's X86_V3 dispatch
disabled from outside) must give the same bytes in every array. If any library
on the path picked code by a CPU feature the pin does not cover, the reduced
run would round differently and the instability would amplify it (the noise
runs double a last-bit difference every ~0.03 time units).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import numpy as np
import pytest

from ringbuckle import _platform

X86 = platform.machine().lower() in ("x86_64", "amd64")

#: a short noise run, a seeded (WNA) run and an error-controlled run: the three paths of the solver
RUNS = {
    "noise": ["--pressure", "32", "--nodes", "64", "--t-end", "0.05", "--seed", "3"],
    "mode": ["--pressure", "8.7", "--nodes", "64", "--t-end", "0.05", "--init", "mode", "--mode", "3"],
    "adaptive": ["--pressure", "20", "--nodes", "64", "--t-end", "0.1", "--rtol", "1e-3", "--save-dt", "0.02",
                 "--seed", "1"],
}
#: what a smaller CPU would look like to glibc and numpy (AVX-512 and everything down to SSE4.1 masked)
REDUCED = {
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512VL,-AVX,-AVX2,-FMA,-SSE4_1,-SSE4_2",
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4",
    "NUMBA_CPU_NAME": "generic",
}


def _run(tmp_path, kind, tag, extra_env):
    env = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", _platform.OPT_OUT,
                                                            "RINGBUCKLE_REEXECUTED")}
    env.update(extra_env)
    out = tmp_path / f"{kind}_{tag}.npz"
    subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", *RUNS[kind], "--quiet", "--out", str(out)],
                   env=env, check=True, capture_output=True, timeout=600)
    with np.load(out) as z:
        arrays = {k: z[k].copy() for k in z.files if k != "meta"}
        meta = json.loads(str(z["meta"]))
    return arrays, meta


@pytest.mark.skipif(not X86, reason="the pin covers x86-64 CPUs")
@pytest.mark.parametrize("kind", sorted(RUNS))
def test_run_files_identical_under_reduced_cpu_features(tmp_path, kind):
    full, meta_full = _run(tmp_path, kind, "full", {})
    reduced, meta_reduced = _run(tmp_path, kind, "reduced", REDUCED)
    assert meta_full["cpu_path"]["pinned"] is True, meta_full["cpu_path"]
    assert meta_reduced["cpu_path"]["pinned"] is True, meta_reduced["cpu_path"]
    assert sorted(full) == sorted(reduced)
    for key in full:  # bit for bit: no tolerance is the point of the test
        assert full[key].tobytes() == reduced[key].tobytes(), f"{kind}: array {key!r} differs"


@pytest.mark.skipif(not X86, reason="the pin covers x86-64 CPUs")
def test_opt_out_is_recorded_as_unpinned(tmp_path):
    _, meta = _run(tmp_path, "noise", "native", {_platform.OPT_OUT: "1"})
    assert meta["cpu_path"] == {"enabled": False, "pinned": False}


def test_apply_sets_every_variable_and_merges_glibc_tunables(monkeypatch):
    if not X86:
        pytest.skip("the pin covers x86-64 CPUs")
    monkeypatch.delenv(_platform.OPT_OUT, raising=False)
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.malloc.check=1")
    monkeypatch.setenv("OPENBLAS_CORETYPE", "SkylakeX")          # a user's value is replaced
    _platform.apply()
    for key, value in _platform.PIN_ENV.items():
        assert os.environ[key] == value
    assert os.environ["GLIBC_TUNABLES"] == f"glibc.malloc.check=1:{_platform.GLIBC_MASK}"
    _platform.apply()                                             # idempotent: the mask is not repeated
    assert os.environ["GLIBC_TUNABLES"].count(_platform.GLIBC_MASK) == 1


def test_opt_out_disables_the_pin(monkeypatch):
    monkeypatch.setenv(_platform.OPT_OUT, "1")
    assert not _platform.enabled()
    assert _platform.state() == {"enabled": False, "pinned": False}


@pytest.mark.skipif(not X86, reason="the pin covers x86-64 CPUs")
def test_the_test_process_itself_is_pinned():
    """conftest restarts pytest once with the pin, so in-process API runs match the command's."""
    if os.environ.get(_platform.OPT_OUT, "") not in ("", "0"):
        pytest.skip("RINGBUCKLE_NATIVE_CPU is set")
    import numba  # noqa: F401  (so its target is part of the state)

    assert _platform.state()["pinned"] is True, _platform.state()


def test_a_process_without_numba_records_the_target_numba_would_compile_for():
    """write_provenance no longer loads numba; its record must still say the pinned target
    (the reference: NUMBA_CPU_NAME, the variable numba reads at import), never an empty value."""
    import subprocess
    import sys

    code = ("import sys, ringbuckle._platform as p; s = p.state(); "
            "print('numba' in sys.modules, s['numba_generic'], s['pinned'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "True", "True"], out
