"""Run control: parameters, the time loop, snapshots, contact, interruption, resume.

:func:`simulate` owns everything around the stepper (py-pde's ``Controller``
role): validation of parameters, the initial state, saving at the multiples of
``save_dt`` (default ``save_every * dt``), fixed steps or error-controlled ones
(``rtol``, :mod:`ringbuckle.integrate.control`: the steps land on the save
times, and a step longer than ``dt`` that ends in contact is redone with steps
≤ ``dt``, so the contact time is resolved as in the fixed-step run), stopping
at self-contact (:class:`~ringbuckle.model.contact.ContactWatch`), periodic
checkpoints, clean
interruption on SIGINT/SIGTERM, and a :class:`~ringbuckle.io.RunResult` with
provenance and cost. A run that stops early (``interrupted``) carries the
solver's history in ``state`` so that :func:`resume` continues it bit for bit.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..io import OutputError, RunResult, load_run, output_lock, provenance, stable_hash
from ..model import contact as contact_mod
from ..model import energy as energy_mod
from ..model.initial import equilibrium_force, initial_state
from ..model.physics import DiscreteRing
from . import schemes
from .checks import check_resources
from .control import ErrorControl
from .newton import ConvergenceError
from .params import RunParams

#: ``--scheme`` name -> stepper class (the registry, :mod:`.schemes`)
SCHEMES = schemes.SCHEMES
__all__ = ["RunParams", "check_resources", "check_writable", "resume", "simulate", "SCHEMES"]


def check_writable(path) -> None:
    """Raise :class:`~ringbuckle.io.OutputError` unless ``path`` can be (re)written atomically."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(13, f"cannot write {path}: directory {parent} is not writable", str(path))


class _Interrupt:
    """SIGINT/SIGTERM set a flag; the loop stops at the end of the current step."""

    def __init__(self):
        self.signal = None
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:           # not the main thread
                pass
        return self

    def _handler(self, signum, frame):
        self.signal = signal.Signals(signum).name

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)


class _Progress:
    """A progress line on stderr for runs longer than a few seconds."""

    def __init__(self, total, enabled=True, delay=3.0, stream=None):
        self.total, self.enabled, self.delay = total, enabled, delay
        self.stream = sys.stderr if stream is None else stream
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.tty = self.stream.isatty()
        self.shown = False

    def update(self, done, t):
        if not self.enabled:
            return
        now = time.perf_counter() - self.t0
        interval = 0.5 if self.tty else 10.0
        if now < self.delay or now - self.last < interval:
            return
        self.last = now
        frac = done / self.total
        eta = now / frac - now if frac > 0 else float("nan")
        bar = "#" * int(30 * frac)
        msg = f"[{bar:<30}] {100 * frac:5.1f}%  t={t:.4g}  {now:.0f}s elapsed, ~{eta:.0f}s left"
        print(("\r" if self.tty else "") + msg, end="" if self.tty else "\n", file=self.stream, flush=True)
        self.shown = True

    def close(self):
        if self.shown and self.tty:
            print(file=self.stream)


class _Recorder:
    def __init__(self):
        self.t, self.z = [], []
        self.e = {k: [] for k in energy_mod.ENERGY_FIELDS}

    def add(self, t, z, v, work):
        """A saved level: its state, and its energy from the scheme's own velocity ``v``."""
        self.add_saved(t, z, energy_mod.energies(z, v, work))

    def add_saved(self, t, z, energies):
        self.t.append(float(t))
        self.z.append(np.array(z))
        for k in self.e:
            self.e[k].append(float(energies[k]))

    def result(self, ring, meta, state=None):
        Z = np.array(self.z)                  # (T, 6, N)
        lam = DiscreteRing.tension(np.moveaxis(Z, 1, 0))
        return RunResult(t=np.array(self.t), s=ring.s.copy(), x=Z[:, 0], y=Z[:, 1], theta=Z[:, 2],
                         kappa=Z[:, 3], Fx=Z[:, 4], Fy=Z[:, 5], lam=lam, meta=meta, state=state or {},
                         **{k: np.array(v) for k, v in self.e.items()})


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
    log = sys.stderr if log is None else log
    ring = DiscreteRing(params.nodes, params.pressure)
    load = params.load()
    Stepper = SCHEMES[params.scheme]
    rec = _Recorder()
    wall_before = 0.0
    contact_time = None
    # the physical ring's own doubts (api.physical_ring: thickness > radius, ...) join the run's
    warnings = params.warnings() + list(((extra_meta or {}).get("physical") or {}).get("warnings", ()))
    for w in warnings:
        print(f"ringbuckle: warning: {w}", file=log)
    if _resume is None:
        kw = dict(eps=params.eps, seed=params.seed, mode=params.mode, alpha0=params.alpha0,
                  start=params.start, noise_nodes=params.noise_nodes, perturb=params.perturb)
        # the t = 0 state is at rest under P(0) (0 on a ramp); the first Newton guess is the
        # circle's -P R t at the first step's pressure P(dt), where the stepper evaluates the load
        z0 = initial_state(ring, params.init, pressure=load(0.0), **kw)   # reported at t = 0
        guess = z0.copy()
        guess[4:] = equilibrium_force(z0[2], load(params.dt), ring.nodes)
        stepper = Stepper(ring, guess, params.dt, max_iter=params.max_newton_iter, load=load)
        work = energy_mod.LoadWork(stepper.load, 0.0, energy_mod.polygon_area(z0[0], z0[1]))
        rec.add(0.0, z0, np.zeros((2, ring.nodes)), work.work)          # at rest
        j0 = 0
        if contact_mod.in_contact(z0[0], z0[1], params.contact_distance):
            contact_time = 0.0           # a self-intersecting (or too close) initial shape
    else:
        prev = _resume
        stepper = Stepper(ring, np.zeros((6, params.nodes)), params.dt, max_iter=params.max_newton_iter,
                              load=load)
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
        j0 = int(prev.state["step"])
        wall_before = float(prev.meta.get("wall_time", 0.0))
        contact_time = prev.meta.get("contact_time")

    base_meta = {"params": params.meta_dict(), "params_hash": stable_hash(params.hash_dict()),
                 "scheme": params.scheme, **provenance(), "ds": ring.ds, "warnings": warnings,
                 "t0_forces": "ring at rest: tension from eq:GOE-Polar-End with zero velocity (initial.rest_force); the first Newton guess is the pressurised circle's force",
                 "start_up": Stepper.start_up,
                 "load": load.meta(),
                 "energy": "model.energy: K = ds/2 sum |v_i+1/2|^2 (midpoint averages of the scheme's nodal velocity), "
                           "B = ds/2 sum kappa_i+1/2^2, area = shoelace, energy = K + B + W, "
                           "W = P A (constant load) or P(0)A(0) + sum (P^n+P^n+1)/2 dA (load work)",
                 **(extra_meta or {})}
    if params.ramp_time > params.t_end:
        base_meta["warnings"] = base_meta["warnings"] + [
            f"ramp_time {params.ramp_time:.6g} > t_end {params.t_end:.6g}: the run ends "
            f"during the ramp, at P = {load(params.t_end):.6g} of {params.pressure:.6g}"]
    n_steps = params.n_steps
    status, message = "completed", ""
    if contact_time == 0.0 and j0 == 0 and not params.continue_after_contact:
        status, message = "contact", "self-contact at t=0 (the initial shape)"
    t_start = time.perf_counter()
    last_ckpt = t_start
    adaptive = params.adaptive
    refining = None              # while a contact step is redone: the dt_max to go back to
    pre = None                   # the stepper before the last adaptive step
    if adaptive:
        ctl = ErrorControl(params.nodes, params.pressure, params.rtol, params.atol, params.dt_max)
        save_dt = params.save_interval
        # the end time of the fixed-step run, n_steps * dt (the same number), so that
        # fixed and adaptive runs of one spec have the same snapshot times
        t_final = n_steps * params.dt
        n_saves = max(1, math.ceil(t_final / save_dt * (1.0 - 1e-12)))
        k_save = int(_resume.state["save_index"]) if _resume is not None else 1
        # contact inside a step longer than dt: that step is redone with steps <= dt, so
        # the contact time is resolved as finely as in the fixed-step run
        if _resume is not None and "refine_dt_max" in _resume.state:
            refining = float(_resume.state["refine_dt_max"])
            ctl.dt_max = min(ctl.dt_max, params.dt)
        bar = _Progress(t_final, enabled=progress, stream=log)
    else:
        save_every = params.fixed_save_every
        bar = _Progress(n_steps - j0, enabled=progress, stream=log)
    base_meta["stepping"] = (f"error-controlled BDF2, rtol={params.rtol}, snapshots by stepping onto "
                             f"the multiples of save_dt={params.save_interval:g}" if adaptive else
                             f"fixed steps dt={params.dt:g}")

    def meta_now(status, message, j):
        return {**base_meta, "status": status, "message": message, "contact_time": contact_time,
                "steps_done": j, "t_reached": stepper.t if adaptive else j * params.dt,
                "newton": stepper.stats.as_dict(), "steps": stepper.log.as_dict(),
                "wall_time": wall_before + time.perf_counter() - t_start}

    def partial(j, status, message):
        state = {k: v for k, v in stepper.get_state().items()}
        state.update(work.get_state())
        state["step"] = np.array(j)
        if adaptive:
            state["save_index"] = np.array(k_save)
            if refining is not None:
                state["refine_dt_max"] = np.array(refining)
        return rec.result(ring, meta_now(status, message, j), state)

    def advance():
        """One (fixed or accepted adaptive) step; True if its state is a snapshot."""
        nonlocal k_save, pre
        if not adaptive:
            stepper.step(t_target=(j + 1) * params.dt)
            return (j + 1) % save_every == 0 or j + 1 == n_steps
        if k_save >= n_saves:
            target = t_final
        elif params.save_dt is None:     # the very numbers j * dt of the fixed-step run
            target = (k_save * params.save_every) * params.dt
        else:
            target = k_save * save_dt
        pre = (stepper.snapshot(), k_save)
        stepper.step_adaptive(target, ctl)
        if stepper.t == target:
            k_save += 1
            return True
        return False

    def running():
        return stepper.t < t_final if adaptive else j < n_steps

    watch = contact_mod.ContactWatch(params.contact_distance)
    j = j0
    # the handlers stay installed through the final save: a signal there only sets the flag
    with _Interrupt() as intr:
        try:
            while running() and status == "completed":
                snap = advance()
                j += 1
                hit = False
                if contact_time is None:
                    x, y = stepper.z[0], stepper.z[1]
                    if watch(x, y):
                        if adaptive and refining is None and stepper.log.h_last > params.dt * (1 + 1e-9):
                            saved, k_save = pre
                            stepper.restore(saved, h_max=params.dt)
                            refining, ctl.dt_max = ctl.dt_max, min(ctl.dt_max, params.dt)
                            stepper.log.contact_redone += 1
                            j -= 1
                            continue
                        contact_time = stepper.t
                        hit = True
                        if refining is not None:
                            ctl.dt_max, refining = refining, None
                # after the contact check: a redone contact step must not count its load work twice
                work.advance(stepper.t, stepper.z[0], stepper.z[1])
                if snap or hit:
                    rec.add(stepper.t, stepper.z, stepper.v, work.value(stepper.t, stepper.z[0], stepper.z[1]))
                if hit and not params.continue_after_contact:
                    status, message = "contact", f"self-contact at t={contact_time:.6g}"
                    break
                bar.update(stepper.t if adaptive else j - j0, stepper.t)
                if intr.signal is not None:
                    status, message = "interrupted", f"stopped by {intr.signal} at t={stepper.t:.6g}"
                    break
                if out is not None and time.perf_counter() - last_ckpt > params.checkpoint_seconds:
                    try:
                        partial(j, "interrupted", f"checkpoint at t={stepper.t:.6g} (run in progress)").save(out)
                    except OutputError as exc:   # a checkpoint is insurance: warn, go on
                        print(f"ringbuckle: warning: checkpoint not written: {exc}", file=log)
                    last_ckpt = time.perf_counter()
        except ConvergenceError as exc:
            status, message = "failed", str(exc)
        finally:
            bar.close()
        if status == "interrupted":
            extra = rec.t[-1] != stepper.t       # show the last state; dropped again on resume
            if extra:
                rec.add(stepper.t, stepper.z, stepper.v, work.value(stepper.t, stepper.z[0], stepper.z[1]))
            result = partial(j, status, message)
            result.state["extra_snapshot"] = np.array(extra)
        else:
            result = rec.result(ring, meta_now(status, message, j))
            if status == "completed" and contact_time is not None:
                result.meta["message"] = f"ran on after self-contact at t={contact_time:.6g}"
        if out is not None:
            result.save(out)
        if intr.signal is not None and status != "interrupted":
            print(f"ringbuckle: {intr.signal} received after the run ended; it was saved first",
                  file=log)
    return result


def resume(path, progress=True, log=None) -> RunResult:
    """Continue an interrupted run file to its ``t_end``; rewrite it as one run from t = 0.

    Checks that ``path`` can be rewritten before computing, and holds its lock
    from loading to the final save.
    """
    check_writable(path)
    with output_lock(path):
        prev = load_run(path)
        if prev.status != "interrupted" or "step" not in prev.state:
            raise ValueError(f"{path}: status is {prev.status!r}; only interrupted runs can be resumed")
        names = {f.name for f in fields(RunParams)}
        params = RunParams(**{k: v for k, v in prev.params.items() if k in names}).validate()
        if bool(prev.state.get("extra_snapshot", False)):
            keep = slice(0, prev.t.size - 1)
            for k in ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam") + energy_mod.ENERGY_FIELDS:
                if getattr(prev, k) is not None:
                    setattr(prev, k, getattr(prev, k)[keep])
        extra = {k: prev.meta[k] for k in ("physical",) if k in prev.meta}
        return _simulate(params, path, progress, prev, extra, log)
