"""Time integration of the discrete ring, and run control.

* :mod:`~ringbuckle.integrate.newton`: Newton on the banded Jacobian (shared by every scheme);
* :mod:`~ringbuckle.integrate._kernels`: compiled band LU, solve and residual norm;
* :mod:`~ringbuckle.integrate.base`: what every scheme shares (state, retry on failure, snapshot/restore);
* :mod:`~ringbuckle.integrate.bdf2`: the paper's BDF2 (`eq:vxdef`, `eq:vydef`);
* :mod:`~ringbuckle.integrate.trapezoidal`: the nondissipative trapezoidal rule (``--scheme nondissipative``);
* :mod:`~ringbuckle.integrate.schemes`: the registry of schemes (one line per scheme);
* :mod:`~ringbuckle.integrate.params`: the run parameters, each declared once (:class:`RunParams`);
* :mod:`~ringbuckle.integrate.checks`: checks between parameters, warnings, memory;
* :mod:`~ringbuckle.integrate.controller`, :mod:`~ringbuckle.integrate.trackers`: the time loop
  and what watches it (snapshots, contact, progress, signals, checkpoints);
* :mod:`~ringbuckle.integrate.run`: a run from start (or resume) to :class:`~ringbuckle.io.RunResult`.
"""
