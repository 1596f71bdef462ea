r"""Energy of the discrete ring: kinetic, bending, and the potential of the pressure.

Continuous form. Multiplying the momentum equation of `eq:GOE`
(:math:`\ddot{\bm r} = \mathbf F' - P\bm n`-type balance, `eq:elasticaSystemNonDim_END`)
by :math:`\dot{\bm r}` and integrating over the closed, inextensible ring
(the tension :math:`\lambda` does no work since :math:`|\bm r'| = 1`, `eq:a`–`eq:b`)
gives :math:`dE/dt = 0` with

.. math::
    E = \underbrace{\tfrac12\oint|\dot{\bm r}|^2\,ds}_{K}
      + \underbrace{\tfrac12\oint\kappa^2\,ds}_{B}
      + \underbrace{P\,A}_{\text{pressure}},\qquad
    A = \tfrac12\oint (x y' - y x')\,ds .

The pressure term has a plus sign: the follower load :math:`P\bm n` (inward
normal) has power :math:`\oint P\bm n\cdot\dot{\bm r}\,ds = -P\dot A`. With a
time-dependent load :math:`P(t)` (:class:`~ringbuckle.model.loads.RampPressure`)
:math:`P A` is no potential; the balance is :math:`d(K + B)/dt = -P\,dA/dt`, so
the conserved quantity is :math:`K + B + W` with the work potential

.. math:: W(t) = P(0)A(0) + \int_0^t P(t')\,\frac{dA}{dt'}\,dt',

equal to :math:`P A` for a constant load.

Discrete form (nodes :math:`s_i = i\Delta s`, :math:`\Delta s = 2\pi/N`). The box
scheme (:mod:`ringbuckle.model.physics`) writes every equation at the interval
midpoints :math:`s_{i+1/2}` with :math:`f_{i+1/2} = (f_i + f_{i+1})/2`; the
energy is the midpoint quadrature of the same averages,

.. math::
    K_h = \tfrac12\Delta s\sum_i |\bm v_{i+1/2}|^2,\qquad
    B_h = \tfrac12\Delta s\sum_i \kappa_{i+1/2}^2
        = \tfrac12\Delta s\sum_i\Big(\frac{\theta_{i+1}-\theta_i}{\Delta s}\Big)^2,\qquad
    A_h = \tfrac12\sum_i (x_i y_{i+1} - x_{i+1} y_i),

(the second form of :math:`B_h` is `eq:c`). This is the energy the
semi-discrete box scheme conserves: with the trapezoidal rule in time
(:mod:`ringbuckle.integrate.trapezoidal`, mode 2 at P = 0, N = 128,
α₀ = 0.01, Δt = 5e-3) :math:`K_h + B_h` stays constant to 2e-11 over 5 s,
while the nodal quadratures :math:`\tfrac12\Delta s\sum|\bm v_i|^2 +
\tfrac12\Delta s\sum\kappa_i^2` oscillate by 1.9e-6 (0.13 % of the
oscillation energy, an O(Δs²) exchange between the two terms).

* :math:`\bm v_i` is the time scheme's *own* nodal velocity, the one its
  history carries: BDF2's `eq:vxdef`–`eq:vydef`, or the trapezoidal rule's
  :math:`\bm v^{n+1} = \bm v^n + \tfrac{\Delta t}2(\bm a^n + \bm a^{n+1})`,
  not a finite difference of the saved snapshots;
* on the discrete circle :math:`\kappa_{i+1/2} = 1` exactly, so :math:`B_h = \pi`;
* :math:`A_h` is the polygon area (shoelace). On the discrete circle (every chord
  of length :math:`\Delta s`, `eq:a`–`eq:b`) it is the regular N-gon of
  circumradius :math:`R_N = \Delta s/(2\sin(\Delta s/2))`:
  :math:`A_h = \tfrac N2 R_N^2\sin\Delta s` (:func:`regular_polygon_area`);
* :math:`W_h` accumulates :math:`\tfrac12(P^n + P^{n+1})(A_h^{n+1} - A_h^n)`
  step by step (:class:`LoadWork`), exact for a constant load.
"""

from __future__ import annotations

import math

import numpy as np

#: the energy arrays of a run file, in its order (:mod:`ringbuckle.io` imports it: one tuple)
ENERGY_FIELDS = ("kinetic", "bending", "area", "energy")


def _next(f):
    """``f`` shifted by one node, ``f[..., i + 1]`` (periodic): ``np.roll(f, -1, axis=-1)``'s
    values, at a tenth of its cost (every recorded frame calls this five times)."""
    return np.concatenate((f[..., 1:], f[..., :1]), axis=-1)


def midpoint(f):
    """Interval averages (f_i + f_{i+1})/2 of a periodic nodal field, shape (..., N)."""
    f = np.asarray(f, dtype=float)
    return 0.5 * (f + _next(f))


def kinetic(vx, vy):
    r""":math:`K_h = \tfrac12\Delta s\sum_i |\bm v_{i+1/2}|^2` from nodal ``vx``, ``vy`` (..., N)."""
    vx, vy = midpoint(vx), midpoint(vy)
    return 0.5 * (2.0 * np.pi / vx.shape[-1]) * np.sum(vx * vx + vy * vy, axis=-1)


def bending(kappa):
    r""":math:`B_h = \tfrac12\Delta s\sum_i\kappa_{i+1/2}^2` from the nodal curvature (..., N)."""
    k = midpoint(kappa)
    return 0.5 * (2.0 * np.pi / k.shape[-1]) * np.sum(k * k, axis=-1)


def polygon_area(x, y):
    r"""Shoelace area :math:`A_h = \tfrac12\sum_i(x_iy_{i+1}-x_{i+1}y_i)`, > 0 counter-clockwise."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    return 0.5 * np.sum(x * _next(y) - _next(x) * y, axis=-1)


def regular_polygon_area(nodes: int) -> float:
    r"""Area of the discrete circle: the regular N-gon with sides :math:`\Delta s = 2\pi/N`.

    .. math:: A_\circ = \tfrac N2 R_N^2\sin\Delta s = \frac{\pi^2}{N\tan(\pi/N)}
              = \pi\,[1 - \pi^2/(3N^2) + \dots],

    evaluated in the second form. The reference area of ΔA/A(0) in the tables: the
    paper's A(0) = π is the continuous circle (`eqn:DeltaAPredMSA`); the N-gon
    removes an O(N⁻²) offset (5e-5 at N = 256) that would dominate the error of Fig. 8c.
    """
    return math.pi ** 2 / (nodes * math.tan(math.pi / nodes))


def circle_energy(nodes: int, pressure: float) -> float:
    r"""E of the discrete circle at rest: :math:`\pi + P A_h` (the reference of the oscillation energy)."""
    return np.pi + float(pressure) * regular_polygon_area(nodes)


class LoadWork:
    r"""The work potential :math:`W_h` of a (possibly time-dependent) load.

    :math:`W_h^0 = P(0)A_h^0`, then :math:`W_h^{n+1} = W_h^n + \tfrac12(P^n+P^{n+1})
    (A_h^{n+1}-A_h^n)` every step (trapezoid in time, second order like the
    schemes). For a constant load :math:`W_h = P A_h` to rounding, so the
    step-by-step sum is skipped (:meth:`advance` does nothing) and
    :math:`P A_h` is evaluated only at the saved levels (:meth:`value`).
    """

    def __init__(self, load, t0: float, area0: float):
        self.load = load
        self.constant = getattr(load, "meta", dict)().get("kind") == "constant"
        self.t = float(t0)
        self.area = float(area0)
        self.work = float(load(t0)) * self.area

    def advance(self, t: float, x, y) -> None:
        """Move to time ``t`` with the new positions (every accepted step; free for a constant load)."""
        if self.constant:
            return
        a_new = float(polygon_area(x, y))
        self.work += 0.5 * (float(self.load(self.t)) + float(self.load(t))) * (a_new - self.area)
        self.t, self.area = float(t), a_new

    def value(self, t: float, x, y) -> float:
        """:math:`W_h` at the level just reached (time ``t``, positions x, y)."""
        if self.constant:
            return float(self.load(t)) * float(polygon_area(x, y))
        return self.work

    def deferred(self, t: float):
        """``(W_h, None)`` at the level just reached, or ``(None, P(t))`` for a constant load:
        :math:`W_h = P A_h`, left for the caller to multiply by the level's area when it has it
        (the run's recorder, which computes the areas of all its levels at once)."""
        if self.constant:
            return None, float(self.load(t))
        return self.work, None

    def deferred_at(self, t: float, x, y):
        """:meth:`deferred` at a time ``t`` between the level reached and the next one (positions
        x, y there: a frame interpolated inside a step), without moving to it: the trapezoid
        from the level reached, as :meth:`advance` would give."""
        if self.constant:
            return None, float(self.load(t))
        a = float(polygon_area(x, y))
        return self.work + 0.5 * (float(self.load(self.t)) + float(self.load(t))) * (a - self.area), None

    def get_state(self) -> dict:
        return {"work_t": np.array(self.t), "work_area": np.array(self.area), "work": np.array(self.work)}

    def set_state(self, state: dict) -> None:
        if "work" in state:
            self.t = float(state["work_t"])
            self.area = float(state["work_area"])
            self.work = float(state["work"])


def energies(z, v, work: float) -> dict:
    """The four recorded values of one level: kinetic, bending, area and E = K + B + W."""
    k = float(kinetic(v[0], v[1]))
    b = float(bending(z[3]))
    a = float(polygon_area(z[0], z[1]))
    return {"kinetic": k, "bending": b, "area": a, "energy": k + b + float(work)}
