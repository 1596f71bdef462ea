"""The Python API: ``ringbuckle.simulate(...)`` and ``ringbuckle.load_run(path)``.

:func:`simulate` takes the options of ``ringbuckle simulate`` as keywords
(underscores for dashes) and returns the :class:`~ringbuckle.io.RunResult`
(arrays ``t``, ``s``, ``x``, ``y``, ``theta``, ``kappa``, ``Fx``, ``Fy``,
``lam`` and ``meta``, in the spirit of scipy's ``OdeResult``).  The command
line calls the same function, so the API and the CLI give the same numbers bit
for bit.

A ring can be given either by its dimensionless pressure ``P`` (`eqn:Pdefn`)
or physically (SI units, as ``ringbuckle units``): ``youngs``, ``density``,
``radius``, ``thickness``, ``section`` and one of ``tension`` /
``pressure_load``.  The physical ring is converted with
:func:`ringbuckle.units.ring_parameters`; the inputs and the derived ``P``,
``t_star`` and radius ``a`` are stored in ``meta["physical"]`` so that
``ringbuckle animate`` / ``plot`` can label in ms and mm.

Time stays dimensionless (``t_end`` and ``dt`` in units of ``t_*``): the step
size has to resolve the dimensionless growth time ``1/sigma`` (`eq:Sigma`),
whatever the ring.  ``t_end_ms`` is a convenience for physical rings only: it
is converted once, ``t_end = t_end_ms * 1e-3 / t_*``.
"""

from __future__ import annotations

import math

__all__ = ["simulate", "load_run", "physical_ring", "PHYSICAL_REQUIRED", "PHYSICAL_LOADS"]

#: The physical ring: every one of these, plus exactly one of :data:`PHYSICAL_LOADS`.
PHYSICAL_REQUIRED = ("youngs", "density", "radius", "thickness", "section")
PHYSICAL_LOADS = ("tension", "pressure_load")


def load_run(path):
    """Load a run file (``RUN.npz``); see :func:`ringbuckle.io.load_run`."""
    from .io import load_run as _load

    return _load(path)


def physical_ring(pressure=None, t_end=None, t_end_ms=None, **phys):
    """Resolve ``(pressure, t_end, physical_meta)`` from the dimensionless or the physical inputs.

    Parameters
    ----------
    pressure : float, optional
        Dimensionless pressure ``P``; excludes the physical keywords.
    t_end, t_end_ms : float, optional
        Final time in units of ``t_*``, or (physical rings only) in milliseconds.
    **phys
        ``youngs`` (Pa), ``density`` (kg/m^3), ``radius`` (m), ``thickness``
        (m), ``section`` (``"square"``/``"circle"``), ``tension`` (N/m) or
        ``pressure_load`` (Pa); ``None`` values count as absent.

    Returns
    -------
    pressure : float
    t_end : float or None
    physical : dict or None
        ``{"inputs": {...}, "P", "t_star" (s), "radius" (m), "bending_stiffness",
        "line_load", "n_star", "t_end_ms"}``.

    Raises
    ------
    ValueError
        One line: mixed ``pressure`` and physical inputs, an incomplete set,
        a bad value, ``t_end`` together with ``t_end_ms``.
    """
    from .theory import units

    given = {k: v for k, v in phys.items() if v is not None}
    unknown = sorted(set(given) - set(PHYSICAL_REQUIRED) - set(PHYSICAL_LOADS))
    if unknown:
        raise ValueError(f"unknown physical input(s): {', '.join(unknown)}")
    given = {k: v if k == "section" else _physical_number(k, v) for k, v in given.items()}
    if t_end is not None and t_end_ms is not None:
        raise ValueError("give t_end (dimensionless) or t_end_ms, not both")
    if not given:
        if pressure is None:
            raise ValueError("give pressure (dimensionless P) or the physical ring "
                             "(youngs, density, radius, thickness, section, tension|pressure_load)")
        if t_end_ms is not None:
            raise ValueError("t_end_ms needs the physical ring (t_* is unknown for a dimensionless run)")
        return pressure, t_end, None
    if pressure is not None:
        raise ValueError("give either pressure or the physical ring "
                         f"({', '.join(sorted(given))}), not both")
    missing = [k for k in PHYSICAL_REQUIRED if k not in given]
    loads = [k for k in PHYSICAL_LOADS if k in given]
    if len(loads) > 1:
        raise ValueError("give one of tension and pressure_load, not both")
    if not loads:
        missing.append("tension or pressure_load")
    if missing:
        raise ValueError(f"incomplete physical ring: missing {', '.join(missing)}")
    d = units.ring_parameters(given["youngs"], given["density"], given["radius"], given["section"],
                              given["thickness"], tension=given.get("tension"),
                              pressure_load=given.get("pressure_load"))
    if t_end_ms is not None:
        if not (isinstance(t_end_ms, (int, float)) and math.isfinite(t_end_ms) and t_end_ms > 0):
            raise ValueError(f"t_end_ms must be finite and > 0, got {t_end_ms!r}")
        t_end = float(t_end_ms) * 1e-3 / d["t_star"]
    physical = {"inputs": dict(given), "P": d["P"], "t_star": d["t_star"], "radius": float(given["radius"]),
                "bending_stiffness": d["bending_stiffness"], "line_load": d["line_load"],
                "n_star": d["n_star"], "t_end_ms": None if t_end is None else t_end * d["t_star"] * 1e3}
    if given["thickness"] > given["radius"]:       # recorded only then: other rings' meta is unchanged
        physical["warnings"] = [f"thickness {given['thickness']:g} m > radius {given['radius']:g} m: not a "
                                "thin ring, the rod model (inextensible, unshearable) does not describe it"]
    return d["P"], t_end, physical


def _physical_number(name, value):
    """A physical input as a float: numpy scalars taken, bool and str refused (``youngs=True`` is not 1 Pa)."""
    import numbers

    import numpy as np

    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number (SI units), got {value!r}")
    return float(value) if isinstance(value, np.generic) else value


def _check_out(path):
    from .io import check_output

    return check_output(path, "out")


def run_params(pressure=None, nodes=None, dt=None, t_end=None, *, t_end_ms=None, **keywords):
    """The validated :class:`~ringbuckle.integrate.params.RunParams` of the keywords, and the physical ring.

    One place turns the options of ``ringbuckle simulate`` (or of :func:`simulate`)
    into the run's parameters, so the command line, the API and the pipeline
    agree. Keywords are checked against the parameters' declarations
    (:func:`ringbuckle.integrate.params.from_keywords`): unknown names, a bool or
    a string where a number is wanted, parameters of the other ``init`` given
    explicitly (``mode=`` without ``init="mode"``: refused, not inferred) are a
    ``ValueError``; numpy scalars are taken as numbers. ``None`` means "the
    default". Returns ``(params, physical)``; ``physical`` is None for a
    dimensionless run. Raises ``ValueError`` with a one-line message.
    """
    from .integrate.params import from_keywords

    phys = {k: keywords.pop(k) for k in PHYSICAL_REQUIRED + PHYSICAL_LOADS if k in keywords}
    pressure, t_end, physical = physical_ring(pressure, t_end, t_end_ms, **phys)
    if t_end is None:
        raise ValueError("give t_end (dimensionless)" + (" or t_end_ms" if physical else ""))
    kw = dict(pressure=pressure, nodes=nodes, dt=dt, t_end=t_end, **keywords)
    return from_keywords({k: v for k, v in kw.items() if v is not None or k in keywords}), physical


def simulate(pressure=None, nodes=None, dt=None, t_end=None, *, out=None, progress=False, **keywords):
    """Run the nonlinear solver of Appendix A and return the run.

    The keywords are the options of ``ringbuckle simulate`` (the fields of
    :class:`ringbuckle.integrate.params.RunParams`, underscores for dashes),
    plus the physical ring (see :func:`physical_ring`).

    Parameters
    ----------
    pressure : float, optional
        Dimensionless pressure ``P = p a^3 / B`` (`eqn:Pdefn`).
    nodes, dt, t_end : optional
        N (default 256), the step (default 1e-3) and the final time, in units of ``t_*``.
    out : path, optional
        Also save the run there (atomically, with checkpoints).
    progress : bool
        Progress line on stderr (default off in the API).
    **keywords
        ``init`` ("noise" or "mode"), ``eps``, ``seed``, ``noise_nodes`` (noise only),
        ``mode``, ``alpha0`` (mode only), ``save_every``, ``start``, ``continue_after_contact``,
        ``contact_distance``, ``max_newton_iter``, ``checkpoint_seconds``, ``save_dt``,
        ``rtol``, ``atol``, ``dt_max``, ``ramp_time``, ``scheme``, ``perturb=((2, 1e-8),)``
        (mode 2 added to the start's radius at 1e-8, cos phase); the physical ring
        ``youngs, density, radius, thickness, section, tension | pressure_load`` in SI
        units instead of ``pressure``, and ``t_end_ms`` (physical rings only) instead of
        ``t_end``. An unknown keyword is a ``ValueError``.

    Returns
    -------
    ringbuckle.io.RunResult

    Raises
    ------
    ValueError
        A one-line message for the first bad keyword value (see :func:`run_params`).
    """
    from .integrate.checks import check_resources
    from .integrate.run import simulate as _simulate

    params, physical = run_params(pressure, nodes, dt, t_end, **keywords)
    if out is not None:
        out = _check_out(out)
    check_resources(params)
    return _simulate(params, out=out, progress=progress,
                     extra_meta={"physical": physical} if physical else None)
