"""Run control: parameters, the time loop, snapshots, contact, interruption, resume.

:func:`simulate` owns everything around the stepper (py-pde's ``Controller``
role): validation of parameters, the initial state, saving every
``save_every``-th step, stopping at self-contact, periodic checkpoints, clean
interruption on SIGINT/SIGTERM, and a :class:`~ringbuckle.io.RunResult` with
provenance and cost. A run that stops early (``interrupted``) carries the
solver's history in ``state`` so that :func:`resume` continues it bit for bit.
"""

from __future__ import annotations

import math
import signal
import sys
import time
from dataclasses import asdict, dataclass, fields

import numpy as np

from ..io import RunResult, load_run, provenance, stable_hash
from ..model import contact as contact_mod
from ..model import energy as energy_mod
from ..model.initial import equilibrium_force, initial_state
from ..model.physics import DiscreteRing
from .bdf2 import BDF2Stepper
from .newton import NEWTON_MAXITER, ConvergenceError
from .trapezoidal import TrapezoidalStepper

#: ``--scheme`` name -> stepper class; the default is the paper's BDF2
SCHEMES = {"bdf2": BDF2Stepper, "nondissipative": TrapezoidalStepper}
START_UP = {"bdf2": "first step backward Euler from rest, BDF2 after",
            "nondissipative": "first step Taylor (x1 = x0 + dt^2/2 a1) from rest, trapezoidal after"}

MIN_NODES = 8   # below this the interleaved band has fewer than two blocks per side


@dataclass
class RunParams:
    """Every parameter of a run (stored in ``meta['params']``)."""

    pressure: float
    nodes: int = 256
    dt: float = 1e-3
    t_end: float = 1.0
    init: str = "noise"
    eps: float = 5e-3
    seed: int = 0
    mode: int = 2
    alpha0: float = 0.01
    save_every: int = 1
    start: str = "consistent"
    continue_after_contact: bool = False
    contact_distance: float = contact_mod.DEFAULT_CONTACT_DISTANCE
    max_newton_iter: int = NEWTON_MAXITER
    checkpoint_seconds: float = 60.0
    scheme: str = "bdf2"

    def validate(self) -> "RunParams":
        """Raise ``ValueError`` with a one-line message for the first bad value."""
        def bad(msg):
            raise ValueError(msg)
        for name in ("pressure", "dt", "t_end", "eps", "alpha0", "contact_distance", "checkpoint_seconds"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                bad(f"{name} must be a finite number, got {v!r}")
        for name in ("nodes", "seed", "mode", "save_every", "max_newton_iter"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                bad(f"{name} must be an integer, got {v!r}")
        if self.pressure < 0:
            bad(f"pressure must be >= 0 (external pressure), got {self.pressure}")
        if self.nodes < MIN_NODES:
            bad(f"nodes must be >= {MIN_NODES}, got {self.nodes}")
        if self.dt <= 0:
            bad(f"dt must be > 0, got {self.dt}")
        if self.t_end <= 0:
            bad(f"t_end must be > 0, got {self.t_end}")
        if self.t_end < self.dt:
            bad(f"t_end ({self.t_end}) must be at least one step dt ({self.dt})")
        if self.init not in ("noise", "mode"):
            bad(f"init must be 'noise' or 'mode', got {self.init!r}")
        if self.eps < 0:
            bad(f"eps must be >= 0, got {self.eps}")
        if self.seed < 0:
            bad(f"seed must be >= 0, got {self.seed}")
        if self.mode < 2:
            bad(f"mode must be >= 2 (n = 0, 1 are rigid motions), got {self.mode}")
        if self.alpha0 <= 0:
            bad(f"alpha0 must be > 0, got {self.alpha0}")
        if self.save_every < 1:
            bad(f"save_every must be >= 1, got {self.save_every}")
        if self.start not in ("consistent", "paper"):
            bad(f"start must be 'consistent' or 'paper', got {self.start!r}")
        if self.contact_distance < 0:
            bad(f"contact_distance must be >= 0, got {self.contact_distance}")
        if self.scheme not in SCHEMES:
            bad(f"scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        if self.max_newton_iter < 1:
            bad(f"max_newton_iter must be >= 1, got {self.max_newton_iter}")
        return self

    @property
    def n_steps(self) -> int:
        return max(1, int(round(self.t_end / self.dt)))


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

    def __init__(self, total, enabled=True, delay=3.0):
        self.total, self.enabled, self.delay = total, enabled, delay
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.tty = sys.stderr.isatty()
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
        print(("\r" if self.tty else "") + msg, end="" if self.tty else "\n", file=sys.stderr, flush=True)
        self.shown = True

    def close(self):
        if self.shown and self.tty:
            print(file=sys.stderr)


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


def simulate(params: RunParams, out=None, progress=True, _resume=None) -> RunResult:
    """Run the solver; save to ``out`` (atomically, also at checkpoints) if given.

    Returns the :class:`RunResult`; its ``meta['status']`` is ``completed``,
    ``contact``, ``failed`` or ``interrupted``.
    """
    params.validate()
    ring = DiscreteRing(params.nodes, params.pressure)
    Stepper = SCHEMES[params.scheme]
    rec = _Recorder()
    wall_before = 0.0
    contact_time = None
    if _resume is None:
        kw = dict(eps=params.eps, seed=params.seed, mode=params.mode, alpha0=params.alpha0,
                  start=params.start)
        z0 = initial_state(ring, params.init, **kw)                    # reported at t = 0
        guess = z0.copy()                                               # first Newton guess:
        guess[4:] = equilibrium_force(z0[2], ring.pressure, ring.nodes)    # the circle's -P R t
        stepper = Stepper(ring, guess, params.dt, max_iter=params.max_newton_iter)
        work = energy_mod.LoadWork(stepper.load, 0.0, energy_mod.polygon_area(z0[0], z0[1]))
        rec.add(0.0, z0, np.zeros((2, ring.nodes)), work.work)          # at rest
        j0 = 0
    else:
        prev = _resume
        stepper = Stepper(ring, np.zeros((6, params.nodes)), params.dt, max_iter=params.max_newton_iter)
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

    hashed = asdict(params)
    if params.scheme == "bdf2":
        del hashed["scheme"]          # BDF2 runs keep the hash they had before schemes existed
    base_meta = {"params": asdict(params), "params_hash": stable_hash(hashed), "scheme": params.scheme,
                 **provenance(), "ds": ring.ds,
                 "t0_forces": "ring at rest: tension from eq:GOE-Polar-End with zero velocity (initial.rest_force); the first Newton guess is the pressurised circle's force",
                 "start_up": START_UP[params.scheme],
                 "energy": "model.energy: K = ds/2 sum |v_i+1/2|^2 (midpoint averages of the scheme's nodal velocity), "
                           "B = ds/2 sum kappa_i+1/2^2, area = shoelace, energy = K + B + W, "
                           "W = P A (constant load) or P(0)A(0) + sum (P^n+P^n+1)/2 dA (load work)"}
    n_steps = params.n_steps
    status, message = "completed", ""
    t_start = time.perf_counter()
    last_ckpt = t_start
    bar = _Progress(n_steps - j0, enabled=progress)

    def meta_now(status, message, j):
        return {**base_meta, "status": status, "message": message, "contact_time": contact_time,
                "steps_done": j, "t_reached": j * params.dt, "newton": stepper.stats.as_dict(),
                "wall_time": wall_before + time.perf_counter() - t_start}

    def partial(j, status, message):
        state = {k: v for k, v in stepper.get_state().items()}
        state.update(work.get_state())
        state["step"] = np.array(j)
        return rec.result(ring, meta_now(status, message, j), state)

    j = j0
    with _Interrupt() as intr:
        try:
            while j < n_steps:
                stepper.step(t_target=(j + 1) * params.dt)
                j += 1
                w_now = work.advance(stepper.t, stepper.z[0], stepper.z[1])
                hit = False
                if contact_time is None:
                    x, y = stepper.z[0], stepper.z[1]
                    if contact_mod.in_contact(x, y, params.contact_distance):
                        contact_time = stepper.t
                        hit = True
                if j % params.save_every == 0 or j == n_steps or hit:
                    rec.add(stepper.t, stepper.z, stepper.v, w_now)
                if hit and not params.continue_after_contact:
                    status, message = "contact", f"self-contact at t={contact_time:.6g}"
                    break
                bar.update(j - j0, stepper.t)
                if intr.signal is not None:
                    status, message = "interrupted", f"stopped by {intr.signal} at t={stepper.t:.6g}"
                    break
                if out is not None and time.perf_counter() - last_ckpt > params.checkpoint_seconds:
                    partial(j, "interrupted", f"checkpoint at t={stepper.t:.6g} (run in progress)").save(out)
                    last_ckpt = time.perf_counter()
        except ConvergenceError as exc:
            status, message = "failed", str(exc)
        finally:
            bar.close()
    if status == "interrupted":
        extra = rec.t[-1] != stepper.t       # show the last state; dropped again on resume
        if extra:
            rec.add(stepper.t, stepper.z, stepper.v, work.work)
        result = partial(j, status, message)
        result.state["extra_snapshot"] = np.array(extra)
    else:
        result = rec.result(ring, meta_now(status, message, j))
        if status == "completed" and contact_time is not None:
            result.meta["message"] = f"ran on after self-contact at t={contact_time:.6g}"
    if out is not None:
        result.save(out)
    return result


def resume(path, progress=True) -> RunResult:
    """Continue an interrupted run file to its ``t_end``; rewrite it as one run from t = 0."""
    prev = load_run(path)
    if prev.status != "interrupted" or "step" not in prev.state:
        raise ValueError(f"{path}: status is {prev.status!r}; only interrupted runs can be resumed")
    names = {f.name for f in fields(RunParams)}
    params = RunParams(**{k: v for k, v in prev.params.items() if k in names})
    if bool(prev.state.get("extra_snapshot", False)):
        keep = slice(0, prev.t.size - 1)
        for k in ("t", "x", "y", "theta", "kappa", "Fx", "Fy", "lam") + energy_mod.ENERGY_FIELDS:
            if getattr(prev, k) is not None:
                setattr(prev, k, getattr(prev, k)[keep])
    return simulate(params, out=path, progress=progress, _resume=prev)
