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

# The tests run on the pinned floating-point path, as the command and the pipeline do (so an
# in-process API run and a `ringbuckle simulate` subprocess agree bit for bit): if this process
# started without it, start it again once with it (ringbuckle._platform; RINGBUCKLE_NATIVE_CPU=1
# turns the pin off).
from ringbuckle import _platform  # noqa: E402


def pytest_configure(config):
    capture = config.pluginmanager.getplugin("capturemanager")
    if capture is not None:          # give the terminal back before the restart
        capture.suspend_global_capture(in_=True)
    _platform.reexec_if_needed()
    if capture is not None:
        capture.resume_global_capture()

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


def interrupt_and_resume(params, at_step, out, monkeypatch):
    """``(ref, cut, done)``: the run of ``params`` uninterrupted, the same run stopped by a SIGINT
    to ourselves after step ``at_step`` (the loop stops after that step) and saved to ``out``, and
    that file resumed. For the resume tests of every scheme."""
    import signal

    from ringbuckle.integrate import run as run_mod
    from ringbuckle.integrate.run import resume, simulate

    ref = simulate(params, progress=False)
    update = run_mod.ProgressBar.update

    def kill_at(self, done, t):
        if done == at_step:
            os.kill(os.getpid(), signal.SIGINT)
        return update(self, done, t)
    monkeypatch.setattr(run_mod.ProgressBar, "update", kill_at)
    cut = simulate(params, out=out, progress=False)
    monkeypatch.setattr(run_mod.ProgressBar, "update", update)
    return ref, cut, resume(out, progress=False)


class StopAfter:
    """Stands in for ``run._Interrupt``: 'receives SIGTERM' after k checks of the flag (the resume
    tests of error-controlled runs, whose progress counts time, not steps)."""

    def __init__(self, k):
        self.k = k

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @property
    def signal(self):
        self.k -= 1
        return "SIGTERM" if self.k < 0 else None
