import importlib.util
import os

import pytest

# The tests need the project's environment; without it, say so in one line rather than with
# an import error per test module.
_MISSING = [m for m in ("ringbuckle", "numpy", "scipy", "pandas", "matplotlib", "yaml")
            if importlib.util.find_spec(m) is None]
if _MISSING:
    pytest.exit(f"missing {', '.join(_MISSING)}: install the environment first "
                "(pip install -r environment.txt)", returncode=4)

# the Agg backend for every test that draws (set before matplotlib is first imported)
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np


@pytest.fixture(autouse=True)
def _numpy_errors():
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def near_circle_state(ring, rng, amp=0.05):
    """A perturbed pressurised circle (x, y, theta, kappa, Fx, Fy) for Jacobian/kernel checks."""
    s = ring.s
    P = ring.pressure
    z = np.array([np.sin(s), -np.cos(s), s, np.ones_like(s), -P * np.cos(s), -P * np.sin(s)])
    return z + amp * rng.standard_normal(z.shape)
