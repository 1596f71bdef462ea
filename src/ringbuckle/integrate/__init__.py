"""Time integration of the discrete ring, and run control.

* :mod:`~ringbuckle.integrate.newton`: Newton on the banded Jacobian (shared by every scheme);
* :mod:`~ringbuckle.integrate._kernels`: compiled band LU, solve and residual norm;
* :mod:`~ringbuckle.integrate.base`: what every scheme shares (state, retry on failure);
* :mod:`~ringbuckle.integrate.bdf2`: the paper's BDF2 (`eq:vxdef`, `eq:vydef`);
* :mod:`~ringbuckle.integrate.trapezoidal`: the nondissipative trapezoidal rule (``--scheme nondissipative``);
* :mod:`~ringbuckle.integrate.run`: run control (parameters, snapshots, contact,
  checkpoints, interruption, resume) and the :class:`~ringbuckle.io.RunResult`.
"""
