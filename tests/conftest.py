import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest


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
