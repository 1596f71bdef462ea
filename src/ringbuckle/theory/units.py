"""From a real ring to the dimensionless problem (section II.A, `eqn:Pdefn`).

SI units in, SI out.  Lengths are scaled by the radius ``a``, time by
``t_* = a**2 sqrt(rho A / B)`` and the load by ``B / a**3``, so that

.. math:: P = \\frac{p\\,a^3}{B},

where ``p`` is the load **per unit length of the centreline** (N/m): the
``p n`` of `eq:Kirchhoff-Force`, "integrated over the ring thickness".  A soap
film of tension ``gamma`` pulling on the inner edge gives ``p = gamma``; the
paper's "pressure" ``gamma/h ~ 26.5 Pa`` times the thickness ``h`` is the same
line load.  See ``docs/paper_formulas.md`` for the square/circle second
moment (``P ~ 105`` vs ``~110`` for the experiment of Fig. ``fig:ExptTimeSeries``).
"""

from __future__ import annotations

import math

from . import linear

__all__ = ["ring_parameters", "experiment_parameters", "section_properties", "SECTIONS"]

SECTIONS = ("square", "circle")


def _positive(name, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return v


def section_properties(section, thickness):
    r"""Cross-sectional area and second moment of area.

    * ``"square"`` of side ``h``: :math:`A = h^2`, :math:`I = h^4/12`;
    * ``"circle"`` of diameter ``h``: :math:`A = \pi h^2/4`,
      :math:`I = \pi h^4/64 = A^2/(4\pi)` (the paper's formula, section II.A).

    Returns
    -------
    area_cross, second_moment : float (m^2, m^4)
    """
    h = _positive("thickness", thickness)
    if section == "square":
        return h**2, h**4 / 12.0
    if section == "circle":
        return math.pi * h**2 / 4.0, math.pi * h**4 / 64.0
    raise ValueError(f"section must be one of {SECTIONS}, got {section!r}")


def ring_parameters(youngs, density, radius, section, thickness, tension=None, pressure_load=None):
    r"""Dimensionless pressure, time scale and predicted instability of a real ring.

    Parameters
    ----------
    youngs : float
        Young's modulus ``E`` (Pa).
    density : float
        Density ``rho`` (kg/m^3).
    radius : float
        Ring radius ``a`` (m).
    section : {"square", "circle"}
        Cross-section shape; ``thickness`` is its side or diameter ``h`` (m).
    thickness : float
        ``h`` (m).
    tension : float, optional
        Unbalanced surface tension ``gamma`` (N/m) on the inner edge: line
        load ``p = gamma``.
    pressure_load : float, optional
        A pressure difference ``q`` (Pa) acting across the ring's thickness
        ``h``: line load ``p = q h`` (the paper's ``p = gamma/h``).  Give
        exactly one of ``tension`` and ``pressure_load``.

    Returns
    -------
    dict
        ``P`` (`eqn:Pdefn`), ``t_star`` (s), ``bending_stiffness`` ``B = E I``
        (N m^2), ``second_moment`` (m^4), ``area_cross`` (m^2), ``line_load``
        ``p`` (N/m), ``pressure_scale`` ``B/a^3`` (N/m), ``n_star`` and
        ``sigma_max`` (dimensionless, :func:`ringbuckle.theory.linear.most_unstable_mode`),
        ``sigma_max_per_s`` (1/s), ``growth_time`` ``t_*/sigma_max`` (s; ``inf``
        if stable), ``n_c`` (`eq:ModeSelection`), ``n_asymptotic``
        (`eqn:nDim`), ``sigma_asymptotic_per_s`` (`eqn:sigmaDim`), ``eta``
        ``h^2/(12 L^2)`` (extensibility, section II.A).
    """
    E = _positive("youngs", youngs)
    rho = _positive("density", density)
    a = _positive("radius", radius)
    h = _positive("thickness", thickness)
    if (tension is None) == (pressure_load is None):
        raise ValueError("give exactly one of tension and pressure_load")
    line_load = _positive("tension", tension) if tension is not None else _positive("pressure_load", pressure_load) * h
    inputs = f"E={E:g} Pa, rho={rho:g} kg/m^3, a={a:g} m, h={h:g} m, p={line_load:g} N/m"
    try:
        A, I = section_properties(section, h)
        B = E * I
        t_star = a**2 * math.sqrt(rho * A / B)
        P = line_load * a**3 / B
    except (OverflowError, ZeroDivisionError):
        raise ValueError(f"{inputs}: out of the range of double precision (a quantity overflows or "
                         "underflows); use SI units of a physical ring") from None
    for name, value in (("cross-section area A", A), ("second moment I", I), ("bending stiffness B", B),
                        ("time scale t*", t_star), ("dimensionless pressure P", P)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{inputs}: {name} = {value:g} is out of the range of double precision; "
                             "use SI units of a physical ring")
    if P > linear.MAX_PRESSURE:
        raise ValueError(f"{inputs}: P = p a^3 / B = {P:g} is beyond {linear.MAX_PRESSURE:g}, "
                         "where eq:Sigma overflows")
    n_star, sigma_max = linear.most_unstable_mode(P)
    return {
        "P": P,
        "t_star": t_star,
        "bending_stiffness": B,
        "second_moment": I,
        "area_cross": A,
        "line_load": line_load,
        "pressure_scale": B / a**3,
        "n_star": int(n_star),
        "sigma_max": float(sigma_max),
        "sigma_max_per_s": float(sigma_max) / t_star,
        "growth_time": t_star / sigma_max if sigma_max > 0 else math.inf,
        "n_c": float(linear.continuous_mode(P)),
        "n_asymptotic": float(linear.asymptotic_mode(P)),
        "sigma_asymptotic_per_s": 0.5 * line_load * a / math.sqrt(rho * A * B),
        "eta": h**2 / (12.0 * (2.0 * math.pi * a) ** 2),
    }


def experiment_parameters(experiment: dict) -> dict:
    """:func:`ring_parameters` of the paper's physical ring (Fig. ``fig:ExptTimeSeries``), from the
    ``experiment`` section of a pipeline config (``youngs``, ``density``, ``radius``, ``section``,
    ``thickness``, ``tension``): the one source of its P and t* for the plan and the tables."""
    e = experiment
    return ring_parameters(youngs=e["youngs"], density=e["density"], radius=e["radius"],
                           section=e["section"], thickness=e["thickness"], tension=e["tension"])
