"""The numba shim shared by the compiled kernels.

``AVAILABLE`` is False when numba is not importable; ``njit`` then returns the
function unchanged, so every kernel still runs (slowly) as plain Python, and
the callers choose their numpy + LAPACK fallbacks instead. ``uint64`` is numba's
unsigned index type (``int`` without numba).
"""

from __future__ import annotations

try:  # pragma: no cover - exercised by whichever branch is installed
    from numba import njit, uint64

    AVAILABLE = True
except ImportError:  # pragma: no cover
    AVAILABLE = False
    uint64 = int

    def njit(*args, **kwargs):
        def wrap(f):
            return f
        return wrap if not (args and callable(args[0])) else args[0]
