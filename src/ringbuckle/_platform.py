"""One floating-point path on every x86-64 CPU: the same run files and tables anywhere.

A rebuild on an AMD EPYC (AVX2, no AVX-512) of tables made on an Intel Xeon
(AVX-512) differed in 14 of 31 files. Every library on the solver's and the
analysis' path picks code by the CPU it finds at run time, and the variants
round differently in the last bit, which the instability then amplifies (and
which flips the accept/reject decisions of the adaptive steps):

============  ==============================================  ================================
library       what it dispatches on the CPU                   pinned to
============  ==============================================  ================================
numpy         float64 ufuncs (sin, cos, exp, log, ...) on     its X86_V2 baseline:
              X86_V3 / X86_V4 / AVX512_* code paths           ``NPY_DISABLE_CPU_FEATURES``
numba         LLVM compiles for the host CPU                  ``NUMBA_CPU_NAME=generic``
OpenBLAS      dot, gemm, LAPACK kernels per core type         ``OPENBLAS_CORETYPE=Nehalem``
              (the consistent start's ``J @ J.T`` solve)      (SSE4.2, which numpy 2.4 needs)
glibc libm    sin, cos, exp, log, atan2, pow, ... have        the SSE2 variants:
              FMA variants chosen on FMA+AVX2 CPUs            ``GLIBC_TUNABLES`` hwcaps -FMA
threads       a BLAS call split over threads                  one thread
============  ==============================================  ================================

Each was measured on this project's machine (an AMD EPYC) by running the same
short noise run with one library switched: numpy's and numba's switches left
the run file unchanged there (AVX2 and generic code agree; the AVX-512 paths
are the ones that differ), the OpenBLAS core type and the glibc variant each
changed it. The cost of the whole pin, side by side, interleaved
(``benchmarks/cpu_pin.py``): none within the noise (pinned/native step time 0.86
and 0.90 at N = 256). OpenBLAS is given an explicit core (Nehalem: the x86-64-v2
level that numpy 2.4's baseline already requires), which ``OPENBLAS_VERBOSE=2``
reports; some older names (Prescott, Core2) fall back to another table.

The variables are read by each library when it loads (glibc's when the process
starts), so :func:`apply` runs when ``ringbuckle`` is imported, before numpy,
and sets them for this process and every child: the Snakefile imports
ringbuckle first, so every job of the pipeline is pinned, and the
``ringbuckle`` command re-executes itself once (:func:`reexec_if_needed`)
so that the glibc choice applies to it too. ``RINGBUCKLE_NATIVE_CPU=1`` turns
all of it off (the fastest paths of this CPU; results then depend on the CPU).

What remains the same everywhere by construction: the code (this checkout),
the pinned library versions of ``environment.txt`` and the C library (glibc
2.36 of Debian 12, as on CI); a different glibc or numpy version, or another
architecture (aarch64), may round differently, and ``ringbuckle compare``
then judges each column with its declared tolerance instead.
"""

from __future__ import annotations

import os
import platform
import sys

#: numpy 2.4's x86 dispatch targets above its X86_V2 baseline (``__cpu_dispatch__``);
#: names a numpy build does not know are ignored by it.
NUMPY_DISABLED = "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"
#: glibc's hwcaps that select the FMA variants of libm (names since glibc 2.33, and the
#: ``*_Usable`` names of 2.26-2.32; unknown names are ignored)
GLIBC_MASK = "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX2_Usable,-FMA_Usable"
#: the variables set (forced: a different value in the environment is replaced)
PIN_ENV = {
    "NPY_DISABLE_CPU_FEATURES": NUMPY_DISABLED,
    "NUMBA_CPU_NAME": "generic",
    "OPENBLAS_CORETYPE": "Nehalem",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
OPT_OUT = "RINGBUCKLE_NATIVE_CPU"
_REEXEC_GUARD = "RINGBUCKLE_REEXECUTED"

#: what this process found when ringbuckle was first imported
_AT_IMPORT = {
    "numpy_loaded": "numpy" in sys.modules,
    "numba_loaded": "numba" in sys.modules,
    "glibc_masked": GLIBC_MASK in os.environ.get("GLIBC_TUNABLES", ""),
    "env": {k: os.environ.get(k) for k in PIN_ENV},
}


def enabled() -> bool:
    """True unless ``RINGBUCKLE_NATIVE_CPU`` asks for this CPU's own paths, or the CPU is not x86-64."""
    return (os.environ.get(OPT_OUT, "") in ("", "0")
            and platform.machine().lower() in ("x86_64", "amd64"))


def _tunables_with_mask(current: str) -> str:
    if GLIBC_MASK in current:
        return current
    return f"{current}:{GLIBC_MASK}" if current else GLIBC_MASK


def apply() -> None:
    """Set the pinning variables for this process (libraries not loaded yet) and its children."""
    if not enabled():
        return
    os.environ.update(PIN_ENV)
    os.environ["GLIBC_TUNABLES"] = _tunables_with_mask(os.environ.get("GLIBC_TUNABLES", ""))


def reexec_if_needed() -> None:
    """Restart this program once with every pinned path in force, if it is not.

    glibc reads its variable only when a process starts, and numpy and OpenBLAS
    theirs when they load, so a process that started without the pin (or loaded
    numpy before ringbuckle) can only get it by starting again. Called by the
    ``ringbuckle`` command before it parses its arguments, and by the test
    suite's conftest; never from a library call (``cli.main(argv)`` in a
    notebook). A second start costs about 20 ms (the interpreter, before any
    heavy import).
    """
    if not enabled() or os.environ.get(_REEXEC_GUARD):
        return
    if _AT_IMPORT["glibc_masked"] and not _AT_IMPORT["numpy_loaded"]:
        return
    apply()
    os.environ[_REEXEC_GUARD] = "1"
    argv = [sys.executable, *getattr(sys, "orig_argv", [sys.executable, *sys.argv])[1:]]
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        os.execv(sys.executable, argv)
    except OSError:      # pragma: no cover - cannot restart: run on, state() says unpinned
        return


def state() -> dict:
    """Which of the pinned paths are in effect in this process (recorded in every output).

    ``pinned`` is True when all are: numpy loaded after the pin with its dispatch
    off, numba on the generic target, OpenBLAS's core type set before it loaded,
    libm's variant set at process start, one thread.
    """
    out = {"enabled": enabled()}
    if not out["enabled"]:
        out["pinned"] = False
        return out
    env_ok = not _AT_IMPORT["numpy_loaded"] or all(
        _AT_IMPORT["env"].get(k) == v for k, v in PIN_ENV.items())
    numpy_ok = None
    if "numpy" in sys.modules:
        try:
            from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
            numpy_ok = not any(__cpu_features__.get(t, False) for t in __cpu_dispatch__)
        except ImportError:  # pragma: no cover - another numpy layout
            numpy_ok = False
    if "numba" in sys.modules:
        from numba.core import config as numba_config
        numba_ok = str(numba_config.CPU_NAME).lower() == "generic"
    else:   # numba reads NUMBA_CPU_NAME when it loads: what it would compile for here
        numba_ok = os.environ.get("NUMBA_CPU_NAME", "").lower() == "generic"
    out.update({
        "numpy_baseline": numpy_ok,
        "numba_generic": numba_ok,
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE") if env_ok else None,
        "libm_sse2": _AT_IMPORT["glibc_masked"],
        "threads": os.environ.get("OPENBLAS_NUM_THREADS"),
    })
    out["pinned"] = bool(env_ok and numpy_ok is not False and numba_ok is not False
                         and out["libm_sse2"] and out["threads"] == "1")
    return out
