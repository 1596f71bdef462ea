"""The model: the discrete ring of Appendix A and what acts on it.

* :mod:`~ringbuckle.model.physics`: residual and analytic banded Jacobian of `eq:a`–`eq:z`;
* :mod:`~ringbuckle.model._kernels`: their compiled (numba) versions, and the contact sweep's;
* :mod:`~ringbuckle.model.loads`: the pressure as an object (constant, ramp);
* :mod:`~ringbuckle.model.initial`: `eq:Init_Conditions`, `eqn:WNA_IC` and the consistent start;
* :mod:`~ringbuckle.model.contact`: self-contact geometry;
* :mod:`~ringbuckle.model.energy`: kinetic, bending and pressure energy, the work of a load.

The model imports only :mod:`ringbuckle.theory` (for the weakly nonlinear seed
shape) and never the time schemes above it.
"""
