"""ringbuckle: dynamic buckling of an inextensible elastic ring.

A verified replication of Kodio, Goriely & Vella, *Dynamic buckling of an
inextensible elastic ring: Linear and nonlinear analyses*.

Modules
-------
physics      the discrete system of Appendix A (residual and analytic Jacobian)
solver       BDF2 time stepping with Newton on a banded LU (run control)
initial      initial conditions (`eq:Init_Conditions`, `eq:WNA_IC`) and the
             consistent start
contact      self-contact detection
io           the run file (`RUN.npz`): atomic save, load, provenance
linear       linear stability (`eq:Sigma`, `eq:ModeSelection`)
wna          weakly nonlinear theory (`eq:ampEq`, `eq:U1`, `eq:U2`, App. B)
diagnostics  measurements on a run (alpha_num, area, length error, lobes, ...)
units        from a real ring to P and t*
"""

__version__ = "0.1.0"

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
