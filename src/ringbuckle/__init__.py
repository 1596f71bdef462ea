"""ringbuckle: dynamic buckling of an inextensible elastic ring.

A verified replication of Kodio, Goriely & Vella, *Dynamic buckling of an
inextensible elastic ring: Linear and nonlinear analyses*.

Subpackages, bottom layer first (each imports only the layers before it):

theory      the paper's analysis as formulas: linear stability, weakly nonlinear theory, units
model       the discrete ring of Appendix A: physics, compiled kernels, loads, initial states, contact
integrate   time schemes (BDF2), Newton on the banded LU, run control (snapshots, resume)
analysis    measurements on run files, table builders, claims, provenance
plotting    the figures
cli         the ``ringbuckle`` command, one module per sub-command
pipeline    config -> runs, file layout, running a job of the Snakemake workflow

``io`` (the run file; it re-exports ``files``: atomic writes, locks, and
``stamp``: the commit and the project's one hash), ``progress`` (the one progress
bar) and ``_numba`` (the numba shim) are utilities every layer may use; ``api`` is the Python API
(:func:`simulate`, :func:`load_run`), the command's options as keywords.
"""

__version__ = "0.1.0"

# Before numpy, numba or OpenBLAS load: one floating-point path on every x86-64 CPU
# (same run files and tables on any machine; see ringbuckle._platform).
from . import _platform

_platform.apply()

# The Python API, exported lazily (PEP 562) so that ``import ringbuckle`` stays
# cheap (no numpy, scipy or numba until a function is used).
_LAZY = {"simulate": "api", "load_run": "api", "RunResult": "io", "RunFileError": "io"}
__all__ = ["RunFileError", "RunResult", "__version__", "load_run", "simulate"]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
