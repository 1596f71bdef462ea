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
import resource
import signal
import sys
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from ..io import OutputError, RunResult, load_run, output_lock, provenance, stable_hash
from ..model import contact as contact_mod
from ..model import energy as energy_mod
from ..model.initial import LOWPASS_KMAX, equilibrium_force, initial_state
from ..model.loads import ConstantPressure, RampPressure
from ..theory import linear
from ..model.physics import DiscreteRing
from .bdf2 import BDF2Stepper
from .control import ErrorControl
from .newton import NEWTON_MAXITER, ConvergenceError
from .trapezoidal import TrapezoidalStepper

#: ``--scheme`` name -> stepper class; the default is the paper's BDF2
SCHEMES = {"bdf2": BDF2Stepper, "nondissipative": TrapezoidalStepper}
START_UP = {"bdf2": "first step backward Euler from rest, BDF2 after",
            "nondissipative": "first step Taylor (x1 = x0 + dt^2/2 a1) from rest, trapezoidal after"}

MIN_NODES = 8   # below this the interleaved band has fewer than two blocks per side
MAX_STEPS = 10**9            # t_end / dt beyond this is a typo, not a run (and overflows near 1e308)
MAX_CONTACT_DISTANCE = 0.5   # half the radius: beyond ~pi/2 no segment pair is 2d apart (contact.py)
MAX_ALPHA0 = 1.0             # eqn:WNA_IC is an expansion in alpha0; beyond 1 it is no shape of this ring
#: warn when dt * sigma_max exceeds this: BDF2 applied twice (eq:vxdef) grows a mode of rate sigma
#: per step by z = (2 + sqrt(1 + 2h)) / (3 - 2h), h = sigma dt, i.e. at the rate ln(z)/dt, which is
#: 7 % too fast at h = 0.5, 32 % at h = 1, and for h > 3/2 the growing root falls below 1: no growth
GROWTH_STEP_WARN = 0.5
#: memory per node and per saved frame (bytes): 7 fields kept as snapshots, a copy when the
#: result is assembled, the tension: 13 doubles; per node for the solver (band LU, Jacobian,
#: history, work arrays): about 500 doubles
_BYTES_PER_NODE_FRAME = 13 * 8
_BYTES_PER_NODE = 500 * 8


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
    # error control (None = off; left out of params_hash when None, so older hashes hold)
    save_dt: float | None = None     # snapshot interval (default save_every * dt)
    rtol: float | None = None        # error-controlled steps (dt = the first step)
    atol: float | None = None        # absolute position tolerance (default control.ATOL_PER_RTOL * rtol)
    dt_max: float | None = None      # largest step under error control
    ramp_time: float = 0.0           # tau of the ramp P(t) = P min(t/tau, 1); 0 = the sudden load
    scheme: str = "bdf2"             # time scheme: "bdf2" (the paper's) or "nondissipative"
    noise_nodes: int | None = None   # draw the noise on this many nodes, resample to N; None = N

    def validate(self) -> "RunParams":
        """Raise ``ValueError`` with a one-line message for the first bad value."""
        def bad(msg):
            raise ValueError(msg)
        for name in ("pressure", "dt", "t_end", "eps", "alpha0", "contact_distance", "checkpoint_seconds",
                     "ramp_time"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                bad(f"{name} must be a finite number, got {v!r}")
        for name in ("nodes", "seed", "mode", "save_every", "max_newton_iter"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                bad(f"{name} must be an integer, got {v!r}")
        if self.checkpoint_seconds <= 0:
            bad(f"checkpoint_seconds must be > 0, got {self.checkpoint_seconds}")
        if self.pressure < 0:
            bad(f"pressure must be >= 0 (external pressure), got {self.pressure}")
        if self.pressure > linear.MAX_PRESSURE:
            bad(f"pressure must be <= {linear.MAX_PRESSURE:g}, got {self.pressure}")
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
        if self.scheme != "bdf2" and self.rtol is not None:
            bad(f"rtol (error-controlled steps) needs scheme bdf2: scheme {self.scheme!r} has no error "
                "estimate")
        if self.max_newton_iter < 1:
            bad(f"max_newton_iter must be >= 1, got {self.max_newton_iter}")
        for name in ("save_dt", "rtol", "atol", "dt_max"):
            v = getattr(self, name)
            if v is None:
                continue
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v <= 0:
                bad(f"{name} must be a finite number > 0, got {v!r}")
        if self.rtol is None:
            for name in ("atol", "dt_max"):
                if getattr(self, name) is not None:
                    bad(f"{name} needs rtol (error-controlled steps)")
            if self.save_dt is not None:
                k = self.save_dt / self.dt
                if round(k) < 1 or abs(k - round(k)) > 1e-9 * k:
                    bad(f"save_dt ({self.save_dt}) must be a multiple of dt ({self.dt}) with fixed steps")
        else:
            if self.rtol >= 1:
                bad(f"rtol must be < 1, got {self.rtol}")
            if self.dt_max is not None and self.dt_max < self.dt:
                bad(f"dt_max ({self.dt_max}) must be >= the first step dt ({self.dt})")
            if self.start == "paper":
                # the printed shape violates the discrete constraint: the first step
                # projects it with an impulse ~ 1/dt^2, so the answer depends on the
                # first step by construction and no tolerance can be honoured
                bad("rtol needs start 'consistent' (the paper start's first-step impulse depends on dt)")
        if self.rtol is None and self.t_end / self.dt > MAX_STEPS:
            bad(f"t_end / dt = {self.t_end / self.dt:.3g} steps is more than {MAX_STEPS:.0e}")
        if self.contact_distance > MAX_CONTACT_DISTANCE:
            bad(f"contact_distance must be <= {MAX_CONTACT_DISTANCE} (the ring has radius 1), "
                f"got {self.contact_distance}")
        if self.init == "noise" and self.eps >= 1:
            bad(f"eps must be < 1 (the radius 1 + U(-eps, eps) must stay positive), got {self.eps}")
        if self.init == "mode":
            if self.alpha0 > MAX_ALPHA0:
                bad(f"alpha0 must be <= {MAX_ALPHA0} (eqn:WNA_IC is an expansion in alpha0), got {self.alpha0}")
            # the consistent start keeps |k| <= min(N/4, 32) (initial.LOWPASS_KMAX): a higher
            # seed would be filtered away and the run would start from a circle
            kmax = min(self.nodes // 4, LOWPASS_KMAX) if self.start == "consistent" else self.nodes // 2 - 1
            if self.mode > kmax:
                why = ("the consistent start keeps modes |k| <= min(N/4, 32)" if self.start == "consistent"
                       else "N nodes resolve modes below N/2")
                bad(f"mode {self.mode} is not resolved with nodes={self.nodes} ({why}: at most {kmax}); "
                    "use more nodes")
        if self.ramp_time < 0:
            bad(f"ramp_time must be >= 0 (0 = sudden load), got {self.ramp_time}")
        if self.noise_nodes is not None:
            v = self.noise_nodes
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < MIN_NODES:
                bad(f"noise_nodes must be an integer >= {MIN_NODES} or None, got {v!r}")
            if self.init != "noise":
                bad(f"noise_nodes belongs to init 'noise' (the noise of eq:Init_Conditions), got init {self.init!r}")
        return self

    def load(self):
        """The pressure load: :class:`ConstantPressure` (``ramp_time = 0``) or :class:`RampPressure`."""
        if self.ramp_time > 0:
            return RampPressure(self.pressure, self.ramp_time)
        return ConstantPressure(self.pressure)

    @property
    def adaptive(self) -> bool:
        return self.rtol is not None

    @property
    def save_interval(self) -> float:
        return self.save_dt if self.save_dt is not None else self.save_every * self.dt

    @property
    def fixed_save_every(self) -> int:
        """Steps between snapshots of a fixed-step run."""
        return self.save_every if self.save_dt is None else int(round(self.save_dt / self.dt))

    def hash_dict(self) -> dict:
        """The parameters that enter ``params_hash``: the error-control ones only when set."""
        d = asdict(self)
        for name in ("save_dt", "rtol", "atol", "dt_max"):
            if d[name] is None:
                del d[name]
        if d["ramp_time"] == 0.0:        # the sudden load: hashes of runs without a ramp do not change
            del d["ramp_time"]
        if d["scheme"] == "bdf2":         # BDF2 runs keep the hash they had before schemes existed
            del d["scheme"]
        if d["noise_nodes"] in (None, d["nodes"]):   # the noise as printed: hashes do not change
            del d["noise_nodes"]
        return d

    @property
    def n_steps(self) -> int:
        return max(1, int(round(self.t_end / self.dt)))

    def memory_bytes(self) -> int:
        """Estimated peak memory of the run (snapshots and solver), in bytes."""
        frames = (int(self.t_end / self.save_interval) if self.adaptive else self.n_steps // self.save_every) + 2
        return self.nodes * (frames * _BYTES_PER_NODE_FRAME + _BYTES_PER_NODE)

    def result_hash(self) -> str:
        """:func:`~ringbuckle.io.stable_hash` of every parameter that changes the result.

        ``checkpoint_seconds`` only decides when the run is written, not what it computes.
        """
        cast = {"float": float, "int": int, "bool": bool, "str": str, "int | None": int}
        # 5 and 5.0 are the same pressure: hash the values as their declared types (options
        # that are unset are left out, as in params_hash)
        types = {f.name: f.type for f in fields(self)}
        d = {k: (cast[types[k]](v) if types[k] in cast else float(v))
             for k, v in self.hash_dict().items() if k != "checkpoint_seconds"}
        return stable_hash(d)

    def warnings(self) -> list:
        """Legal but doubtful choices, recorded in ``meta['warnings']`` and printed on stderr."""
        out = []
        h = self.dt * linear.sigma_max(self.pressure)
        if h > GROWTH_STEP_WARN and not self.adaptive:   # error control chooses its own steps
            out.append(f"dt * sigma_max = {h:.3g} > {GROWTH_STEP_WARN}: the step does not resolve the "
                       f"fastest growth (eq:Sigma, sigma_max = {h / self.dt:.4g}); "
                       + ("BDF2 suppresses it entirely above 1.5" if h > 1.5 else
                          "BDF2 overestimates it by 7 % or more") + "; use a smaller dt")
        return out


def available_memory() -> int:
    """Bytes this process may use: the least of physical memory, RLIMIT_AS and the cgroup limit."""
    limits = []
    with _suppress():
        limits.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    if soft != resource.RLIM_INFINITY:
        limits.append(soft)
    for f in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        with _suppress():
            text = Path(f).read_text().strip()
            if text.isdigit():
                limits.append(int(text))
    return min(limits) if limits else 2**62


class _suppress:
    def __enter__(self):
        return self

    def __exit__(self, typ, exc, tb):
        return typ is not None and issubclass(typ, (OSError, ValueError))


def check_resources(params: RunParams) -> None:
    """Raise ``ValueError`` if the run cannot fit in memory (refuse before computing)."""
    need, have = params.memory_bytes(), available_memory()
    if need > 0.8 * have:
        raise ValueError(f"the run needs about {need / 2**30:.3g} GiB of memory ({params.nodes} nodes, "
                         f"{params.n_steps // params.save_every + 1} saved frames), more than the "
                         f"{have / 2**30:.3g} GiB available; use fewer --nodes or a larger --save-every")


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


def simulate(params: RunParams, out=None, progress=True, _resume=None, extra_meta=None) -> RunResult:
    """Run the solver; save to ``out`` (atomically, also at checkpoints) if given.

    Returns the :class:`RunResult`; its ``meta['status']`` is ``completed``,
    ``contact``, ``failed`` or ``interrupted``.  ``extra_meta`` (a JSON-able
    dict, e.g. ``{"physical": ...}`` from :mod:`ringbuckle.api`) is merged
    into ``meta`` and kept by :func:`resume`. With ``out``, the run holds
    :func:`~ringbuckle.io.output_lock` on it from start to final save (a
    second writer raises :class:`~ringbuckle.io.OutputLockedError`), and
    SIGINT/SIGTERM during the final save only let the save finish.
    """
    params.validate()
    if out is None:
        return _simulate(params, None, progress, _resume, extra_meta)
    with output_lock(out):
        return _simulate(params, out, progress, _resume, extra_meta)


def _simulate(params, out, progress, _resume, extra_meta=None):
    ring = DiscreteRing(params.nodes, params.pressure)
    load = params.load()
    Stepper = SCHEMES[params.scheme]
    rec = _Recorder()
    wall_before = 0.0
    contact_time = None
    warnings = params.warnings()
    for w in warnings:
        print(f"ringbuckle: warning: {w}", file=sys.stderr)
    if _resume is None:
        kw = dict(eps=params.eps, seed=params.seed, mode=params.mode, alpha0=params.alpha0,
                  start=params.start, noise_nodes=params.noise_nodes)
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

    base_meta = {"params": asdict(params), "params_hash": stable_hash(params.hash_dict()),
                 "scheme": params.scheme, **provenance(), "ds": ring.ds, "warnings": warnings,
                 "t0_forces": "ring at rest: tension from eq:GOE-Polar-End with zero velocity (initial.rest_force); the first Newton guess is the pressurised circle's force",
                 "start_up": START_UP[params.scheme],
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
        bar = _Progress(t_final, enabled=progress)
    else:
        save_every = params.fixed_save_every
        bar = _Progress(n_steps - j0, enabled=progress)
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
        pre = (stepper._snapshot(), stepper.h_next, k_save)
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
                            saved, h_next, k_save = pre
                            stepper._restore(saved)
                            stepper.h_next, stepper.h_onto = min(h_next, params.dt), False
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
                        print(f"ringbuckle: warning: checkpoint not written: {exc}", file=sys.stderr)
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
                  file=sys.stderr)
    return result


def resume(path, progress=True) -> RunResult:
    """Continue an interrupted run file to its ``t_end``; rewrite it as one run from t = 0.

    Checks that ``path`` can be rewritten before computing, and holds its lock
    from loading to the final save.
    """
    check_writable(path)
    with output_lock(path):
        prev = load_run(path)
        if prev.status != "interrupted":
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
        return _simulate(params, path, progress, prev, extra)
