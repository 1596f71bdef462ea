r"""Loads on the ring: the pressure as a small object the time scheme calls.

PyElastica's habit (``NoForces.apply_forces(system, time)``): a load is not a
branch inside the residual but an object asked for its value at the time of
the new level; the residual (`eq:elasticaSystemNonDim_END`, the ``P`` terms of
`eq:z`) then uses that value. A load is a callable ``load(t) -> P`` with a
``meta()`` describing it for the run file.

* :class:`ConstantPressure`: the paper's sudden load, P(t) = P for t > 0.
* :class:`RampPressure`: a linear ramp :math:`P(t) = P_f \min(t/\tau, 1)`
  (:math:`\tau = 0` is the sudden load).
"""

from __future__ import annotations

import math


class ConstantPressure:
    """P(t) = P: the sudden load of the paper (`eqn:Pdefn`)."""

    def __init__(self, pressure: float):
        self.pressure = float(pressure)

    def __call__(self, t: float) -> float:
        return self.pressure

    def work_rate_factor(self, t: float) -> float:
        """dP/dt (zero): the load does no work beyond P dA."""
        return 0.0

    def meta(self) -> dict:
        return {"kind": "constant", "pressure": self.pressure}


class RampPressure:
    r"""A pressure ramped linearly to ``p_final`` over ``tau``.

    .. math:: P(t) = P_f \min(t/\tau, 1), \qquad \tau \ge 0,

    with :math:`\tau = 0` the sudden load.
    """

    def __init__(self, p_final: float, tau: float):
        if not (math.isfinite(tau) and tau >= 0):
            raise ValueError(f"ramp time must be finite and >= 0, got {tau!r}")
        self.p_final = float(p_final)
        self.tau = float(tau)

    def __call__(self, t: float) -> float:
        if self.tau == 0.0 or t >= self.tau:
            return self.p_final
        return self.p_final * max(t, 0.0) / self.tau

    def work_rate_factor(self, t: float) -> float:
        """dP/dt."""
        return 0.0 if (self.tau == 0.0 or t >= self.tau) else self.p_final / self.tau

    def meta(self) -> dict:
        return {"kind": "ramp", "pressure": self.p_final, "ramp_time": self.tau}
