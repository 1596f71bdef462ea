"""A run: its start (or resume), the controller and trackers, the result.

:func:`simulate` validates the :class:`~ringbuckle.integrate.params.RunParams`,
builds the initial state (or, in :func:`resume`, the solver's history of an
interrupted run), and hands the loop to the
:class:`~ringbuckle.integrate.controller.Controller` with its stepping (fixed
steps, or error-controlled ones landing on the multiples of ``save_dt``) and its
trackers (:mod:`~ringbuckle.integrate.trackers`: contact watch, snapshots, contact
stop, progress, SIGINT/SIGTERM, checkpoints). The result is a
:class:`~ringbuckle.io.RunResult` with provenance and cost; a run that stops
early (``interrupted``) carries the solver's history in ``state`` so that
:func:`resume` continues it bit for bit.
"""

from __future__ import annotations

import os
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..io import OutputError, RunResult, RunStatus, load_run, output_lock, provenance, stable_hash
from ..model import contact as contact_mod
from ..model import energy as energy_mod
from ..model.initial import equilibrium_force, initial_state
from ..model.physics import DiscreteRing
from ..progress import ProgressBar
from . import schemes
from .checks import check_resources
from .controller import AdaptiveStepping, Controller, FixedStepping
from .params import RunParams
from .trackers import (CheckpointTracker, ContactStop, ContactTracker, ProgressTracker, RecorderTracker,
                       SignalTracker, _Interrupt, _Recorder)

#: seconds before a run shows its progress line (a short run shows none)
PROGRESS_DELAY = 3.0
#: ``--scheme`` name -> stepper class (the registry, :mod:`.schemes`)
SCHEMES = schemes.SCHEMES
__all__ = ["RunParams", "check_resources", "check_writable", "resume", "simulate", "SCHEMES"]


def check_writable(path) -> None:
    """Raise :class:`~ringbuckle.io.OutputError` unless ``path`` can be (re)written atomically."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(13, f"cannot write {path}: directory {parent} is not writable", str(path))


def simulate(params: RunParams, out=None, progress=True, _resume=None, extra_meta=None, log=None) -> RunResult:
    """Run the solver; save to ``out`` (atomically, also at checkpoints) if given.

    Returns the :class:`RunResult`; its ``meta['status']`` is ``completed``,
    ``contact``, ``failed`` or ``interrupted``.  ``extra_meta`` (a JSON-able
    dict, e.g. ``{"physical": ...}`` from :mod:`ringbuckle.api`) is merged
    into ``meta`` and kept by :func:`resume`. With ``out``, the run holds
    :func:`~ringbuckle.io.output_lock` on it from start to final save (a
    second writer raises :class:`~ringbuckle.io.OutputLockedError`), and
    SIGINT/SIGTERM during the final save only let the save finish. Warnings and
    the progress line go to ``log`` (default ``sys.stderr``).
    """
    params.validate()
    if out is None:
        return _simulate(params, None, progress, _resume, extra_meta, log)
    with output_lock(out):
        return _simulate(params, out, progress, _resume, extra_meta, log)


def _simulate(params, out, progress, _resume, extra_meta=None, log=None):
    # the handlers are installed before anything else (the output's lock is already held): a
    # SIGTERM while the ring and its first steps are set up only sets the flag, and the run stops
    # at its first step as an interrupted, resumable file instead of dying with no file at all;
    # they stay installed through the final save, where a signal only sets the flag too
    with _Interrupt() as intr:
        return _simulate_handled(params, out, progress, _resume, extra_meta, log, intr)


def _simulate_handled(params, out, progress, _resume, extra_meta, log, intr):
    log = sys.stderr if log is None else log
    ring = DiscreteRing(params.nodes, params.pressure)
    load = params.load()
    Stepper = SCHEMES[params.scheme]
    rec = _Recorder()
    # the physical ring's own doubts (api.physical_ring: thickness > radius, ...) join the run's
    warnings = params.warnings() + list(((extra_meta or {}).get("physical") or {}).get("warnings", ()))
    for w in warnings:
        print(f"ringbuckle: warning: {w}", file=log)
    if _resume is None:
        stepper, work, j0, wall_before, contact_time = _start(params, ring, load, Stepper, rec)
    else:
        stepper, work, j0, wall_before, contact_time = _continue(params, ring, load, Stepper, rec, _resume)
    if params.adaptive:
        stepping = AdaptiveStepping(stepper, params, None if _resume is None else _resume.state)
    else:
        stepping = FixedStepping(stepper, params, j0)
    base_meta = _base_meta(params, ring, load, Stepper, warnings, extra_meta)
    base_meta["stepping"] = stepping.describe
    ctl = Controller(stepper, stepping, work, rec, ring, j0=j0, contact_time=contact_time, base_meta=base_meta,
                     wall_before=wall_before)
    status, message = RunStatus.COMPLETED, ""
    if contact_time == 0.0 and j0 == 0 and not params.continue_after_contact:
        status, message = RunStatus.CONTACT, "self-contact at t=0 (the initial shape)"
    bar = ProgressBar(stepping.total, enabled=progress, stream=log, delay=PROGRESS_DELAY)
    trackers = [ContactTracker(params.contact_distance), RecorderTracker(),
                ContactStop(params.continue_after_contact), ProgressTracker(bar), SignalTracker(intr)]
    if out is not None:
        trackers.append(CheckpointTracker(out, params.checkpoint_seconds, log))
    try:
        status, message = ctl.run(trackers, status, message)
    finally:
        bar.close()
    result = ctl.result(status, message)
    if out is not None:
        result.save(out)
    if intr.signal is not None and status != RunStatus.INTERRUPTED:
        print(f"ringbuckle: {intr.signal} received after the run ended; it was saved first", file=log)
    return result


def _stepper(Stepper, ring, z, params, load):
    """The scheme's stepper; a noise run's fixed steps stop Newton at a fraction of their own local
    error (:class:`~ringbuckle.integrate.control.StepError`), every other fixed-step run at the floor.

    Why noise runs only: what they measure is growth (lobe counts, first-visible and contact
    times), whose error per step is of the order of the local error, so an iteration error
    of 1 % of it is 1 % of the error already made. An oscillation loses amplitude under BDF2
    by O(h^4) per step, an order below its local error: there the same iteration error is not
    small (it made the damping of ``tests/test_scheme.py`` 40 % larger), so the seeded and
    verification runs, which study the orbits and the scheme, keep the floor.
    """
    stepper = Stepper(ring, z, params.dt, max_iter=params.max_newton_iter, load=load)
    if params.init == "noise" and not params.adaptive:
        stepper.use_step_error()
    return stepper


def _start(params, ring, load, Stepper, rec):
    """The stepper at the t = 0 state, recorded; ``(stepper, work, j0, wall_before, contact_time)``."""
    kw = dict(eps=params.eps, seed=params.seed, mode=params.mode, alpha0=params.alpha0,
              start=params.start, noise_nodes=params.noise_nodes, perturb=params.perturb)
    # the t = 0 state is at rest under P(0) (0 on a ramp); the first Newton guess is the
    # circle's -P R t at the first step's pressure P(dt), where the stepper evaluates the load
    z0 = initial_state(ring, params.init, pressure=load(0.0), **kw)   # reported at t = 0
    guess = z0.copy()
    guess[4:] = equilibrium_force(z0[2], load(params.dt), ring.nodes)
    stepper = _stepper(Stepper, ring, guess, params, load)
    work = energy_mod.LoadWork(stepper.load, 0.0, energy_mod.polygon_area(z0[0], z0[1]))
    rec.add(0.0, z0, np.zeros((2, ring.nodes)), work.work, stepper)          # at rest
    contact_time = None
    if contact_mod.in_contact(z0[0], z0[1], params.contact_distance):
        contact_time = 0.0           # a self-intersecting (or too close) initial shape
    return stepper, work, 0, 0.0, contact_time


def _continue(params, ring, load, Stepper, rec, prev):
    """The stepper of an interrupted run ``prev``, its frames recorded; as :func:`_start`."""
    stepper = _stepper(Stepper, ring, np.zeros((6, params.nodes)), params, load)
    for k in range(prev.t.size):
        rec.add_saved(prev.t[k], np.array([prev.x[k], prev.y[k], prev.theta[k], prev.kappa[k],
                                           prev.Fx[k], prev.Fy[k]]),
                      {e: np.nan if getattr(prev, e) is None else getattr(prev, e)[k]
                       for e in energy_mod.ENERGY_FIELDS})
    stepper.set_state(prev.state)
    work = energy_mod.LoadWork(stepper.load, 0.0, 0.0)
    work.set_state(prev.state)
    for key, val in prev.meta["newton"].items():
        if hasattr(stepper.stats, key):
            setattr(stepper.stats, key, val)
    return (stepper, work, int(prev.state["step"]), float(prev.meta.get("wall_time", 0.0)),
            prev.meta.get("contact_time"))


def _base_meta(params, ring, load, Stepper, warnings, extra_meta):
    meta = {"params": params.meta_dict(), "params_hash": stable_hash(params.hash_dict()),
            "scheme": params.scheme, **provenance(), "ds": ring.ds, "warnings": warnings,
            "t0_forces": "ring at rest: tension from eq:GOE-Polar-End with zero velocity (initial.rest_force); "
                         "the first Newton guess is the pressurised circle's force",
            "start_up": Stepper.start_up,
            "load": load.meta(),
            "energy": "model.energy: K = ds/2 sum |v_i+1/2|^2 (midpoint averages of the scheme's nodal velocity), "
                      "B = ds/2 sum kappa_i+1/2^2, area = shoelace, energy = K + B + W, "
                      "W = P A (constant load) or P(0)A(0) + sum (P^n+P^n+1)/2 dA (load work)",
            **(extra_meta or {})}
    if params.ramp_time > params.t_end:
        meta["warnings"] = meta["warnings"] + [
            f"ramp_time {params.ramp_time:.6g} > t_end {params.t_end:.6g}: the run ends "
            f"during the ramp, at P = {load(params.t_end):.6g} of {params.pressure:.6g}"]
    return meta


def resume(path, progress=True, log=None) -> RunResult:
    """Continue an interrupted run file to its ``t_end``; rewrite it as one run from t = 0.

    Checks that ``path`` can be rewritten before computing, and holds its lock
    from loading to the final save.
    """
    check_writable(path)
    with output_lock(path):
        prev = load_run(path)
        if prev.status != RunStatus.INTERRUPTED:
            raise ValueError(f"{path}: status is {prev.status!r}; only interrupted runs can be resumed")
        if "step" not in prev.state:
            raise ValueError(f"{path}: an interrupted run without the solver history (state_* arrays) "
                             "needed to continue it; simulate it again from t = 0 without --resume")
        names = {f.name for f in fields(RunParams)}
        params = RunParams(**{k: v for k, v in prev.params.items() if k in names}).validate()
        if bool(prev.state.get("extra_snapshot", False)):
            keep = slice(0, prev.t.size - 1)
            for k in ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam") + energy_mod.ENERGY_FIELDS:
                if getattr(prev, k) is not None:
                    setattr(prev, k, getattr(prev, k)[keep])
        extra = {k: prev.meta[k] for k in ("physical",) if k in prev.meta}
        return _simulate(params, path, progress, prev, extra, log)
