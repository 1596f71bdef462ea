"""Checks of a run's parameters beyond each one's own range, warnings, and the memory a run needs.

The per-parameter checks are derived from the declarations of
:mod:`ringbuckle.integrate.params`; here are those between parameters (a mode
the grid cannot carry, ``rtol`` with a scheme that has no error estimate, ...),
the legal but doubtful choices (:func:`warnings`) and the resources
(:func:`check_resources`).
"""

from __future__ import annotations

import math
import os
import resource
from contextlib import suppress
from pathlib import Path

import numpy as np

from ..model.initial import LOWPASS_KMAX
from ..theory import linear

MAX_PERTURB = 0.1            # an explicit seed is a linear one (initial.mode_displacement is first order)
MAX_STEPS = 10**9            # t_end / dt beyond this is a typo, not a run (and overflows near 1e308)
MAX_ALPHA0 = 1.0             # eqn:WNA_IC is an expansion in alpha0; beyond 1 it is no shape of this ring
#: below this, the error estimate (differences of O(1) positions) is round-off: no step can meet it
MIN_RTOL = 1e-12
#: warn when dt * sigma_max exceeds this: BDF2 applied twice (eq:vxdef) grows a mode of rate sigma
#: per step by z = (2 + sqrt(1 + 2h)) / (3 - 2h), h = sigma dt, i.e. at the rate ln(z)/dt, which is
#: 7 % too fast at h = 0.5, 32 % at h = 1, and for h > 3/2 the growing root falls below 1: no growth
#: (each scheme's root: ``growth_root`` on its class)
GROWTH_STEP_WARN = 0.5
#: memory per node and per saved frame (bytes): 7 fields kept as snapshots, a copy when the
#: result is assembled, the tension: 13 doubles (the 2 of the velocity the recorder keeps for
#: the energies are freed before the copy is made: trackers._Recorder); per node for the solver (band LU, Jacobian,
#: history, work arrays): about 500 doubles; per node of the noise draw (noise_nodes): the
#: draw and its complex spectrum, 4 doubles
_BYTES_PER_NODE_FRAME = 13 * 8
_BYTES_PER_NODE = 500 * 8
_BYTES_PER_NOISE_NODE = 4 * 8


def _bad(msg):
    raise ValueError(msg)


def check_run(p) -> None:
    """The checks between parameters of a :class:`~ringbuckle.integrate.params.RunParams`."""
    from .schemes import SCHEMES

    if p.t_end < p.dt:
        _bad(f"t_end ({p.t_end}) must be at least one step dt ({p.dt})")
    if p.rtol is not None and not SCHEMES[p.scheme].error_estimate:
        _bad(f"rtol (error-controlled steps) needs scheme bdf2: scheme {p.scheme!r} has no error estimate")
    if p.save_dt is not None and p.save_every != 1:
        _bad(f"give save_every ({p.save_every}) or save_dt ({p.save_dt}), not both: both set the snapshots")
    if p.rtol is None:
        _check_fixed(p)
    else:
        _check_adaptive(p)
    if p.init == "noise" and p.eps >= 1:
        _bad(f"eps must be < 1 (the radius 1 + U(-eps, eps) must stay positive), got {p.eps}")
    if p.init == "mode":
        _check_mode(p)
    if p.noise_nodes is not None and p.init != "noise":
        _bad(f"noise_nodes belongs to init 'noise' (the noise of eq:Init_Conditions), got init {p.init!r}")
    if p.perturb:
        _check_perturb(p)


def _check_fixed(p):
    for name in ("atol", "dt_max"):
        if getattr(p, name) is not None:
            _bad(f"{name} needs rtol (error-controlled steps)")
    if p.dense:
        _bad("dense (interpolated frames) needs rtol (error-controlled steps): fixed steps land on every frame")
    if p.save_dt is not None:
        k = p.save_dt / p.dt
        if round(k) < 1 or abs(k - round(k)) > 1e-9 * k:
            _bad(f"save_dt ({p.save_dt}) must be a multiple of dt ({p.dt}) with fixed steps")
    if p.t_end / p.dt > MAX_STEPS:
        _bad(f"t_end / dt = {p.t_end / p.dt:.3g} steps is more than {MAX_STEPS:.0e}")


def _check_adaptive(p):
    if p.rtol >= 1:
        _bad(f"rtol must be < 1, got {p.rtol}")
    if p.rtol < MIN_RTOL:
        _bad(f"rtol must be >= {MIN_RTOL:g} (below, the error estimate is round-off), got {p.rtol}")
    if p.dt_max is not None and p.dt_max < p.dt:
        _bad(f"dt_max ({p.dt_max}) must be >= the first step dt ({p.dt})")
    if p.start == "paper":
        # the printed shape violates the discrete constraint: the first step
        # projects it with an impulse ~ 1/dt^2, so the answer depends on the
        # first step by construction and no tolerance can be honoured
        _bad("rtol needs start 'consistent' (the paper start's first-step impulse depends on dt)")


def _check_mode(p):
    if p.alpha0 > MAX_ALPHA0:
        _bad(f"alpha0 must be <= {MAX_ALPHA0} (eqn:WNA_IC is an expansion in alpha0), got {p.alpha0}")
    # the consistent start keeps |k| <= min(N/4, 32) (initial.LOWPASS_KMAX): a higher
    # seed would be filtered away and the run would start from a circle
    kmax = min(p.nodes // 4, LOWPASS_KMAX) if p.start == "consistent" else p.nodes // 2 - 1
    if p.mode > kmax:
        why = ("the consistent start keeps modes |k| <= min(N/4, 32)" if p.start == "consistent"
               else "N nodes resolve modes below N/2")
        _bad(f"mode {p.mode} is not resolved with nodes={p.nodes} ({why}: at most {kmax}); use more nodes")


def _check_perturb(p):
    if p.start != "consistent":
        _bad("perturb needs start 'consistent' (the paper start is the shape as printed)")
    kmax = min(p.nodes // 4, LOWPASS_KMAX)
    for n, a in p.perturb:
        if not 2 <= n <= kmax:
            _bad(f"perturb mode {n} must be in 2..{kmax} (n = 0, 1 are rigid motions; the consistent "
                 f"start keeps modes |k| <= min(N/4, 32) at nodes={p.nodes})")
        if not 0 < a <= MAX_PERTURB:
            _bad(f"perturb amplitude of mode {n} must be in (0, {MAX_PERTURB}] (a linear seed), got {a!r}")


def perturb_pairs(value) -> tuple:
    """``perturb`` as a tuple of ``(int n, float a)`` (from a tuple, or the lists of a run file's JSON)."""
    msg = f"perturb must be a sequence of (mode, amplitude) pairs, got {value!r}"
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        _bad(msg)
    out = []
    for pair in value:
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            _bad(msg)
        n, a = pair
        if not isinstance(n, (int, np.integer)) or isinstance(n, (bool, np.bool_)):
            _bad(f"perturb mode must be an integer, got {n!r}")
        if not isinstance(a, (int, float, np.integer, np.floating)) or isinstance(a, (bool, np.bool_)) \
                or not math.isfinite(a):
            _bad(f"perturb amplitude must be a finite number, got {a!r}")
        out.append((int(n), float(a)))
    if len({n for n, _ in out}) != len(out):
        _bad(f"perturb names a mode twice: {value!r}")
    return tuple(out)


def warnings(p) -> list:
    """Legal but doubtful choices, recorded in ``meta['warnings']`` and printed on stderr."""
    from .schemes import SCHEMES

    out = []
    h = p.dt * linear.sigma_max(p.pressure)
    if h > GROWTH_STEP_WARN and not p.adaptive:   # error control chooses its own steps
        scheme = SCHEMES[p.scheme]
        z = scheme.growth_root(h)
        what = (f"{scheme.label} suppresses it entirely (growth root {z:.3g} <= 1)" if not z > 1 else
                f"{scheme.label} overestimates it by {100 * (math.log(z) / h - 1):.3g} %")
        out.append(f"dt * sigma_max = {h:.3g} > {GROWTH_STEP_WARN}: the step does not resolve the "
                   f"fastest growth (eq:Sigma, sigma_max = {h / p.dt:.4g}); {what}; use a smaller dt")
    return out


def notes(p) -> list:
    """Things worth saying about a legal choice (printed by ``ringbuckle simulate``, not recorded)."""
    out = []
    if p.rtol is not None and p.save_dt is None and p.save_every == 1 and not p.dense:
        out.append(f"--rtol without --save-dt (or --save-every > 1): the steps land on every save time, "
                   f"every dt = {p.dt:g}, so the error control changes nothing; give --save-dt, or --dense "
                   f"to interpolate the frames")
    return out


def frames(p) -> int:
    """Saved frames of a run (an upper bound: contact stops it earlier)."""
    return (int(p.t_end / p.save_interval) if p.adaptive else p.n_steps // p.fixed_save_every) + 2


def memory_bytes(p) -> int:
    """Estimated peak memory of the run (snapshots, solver, noise draw), in bytes."""
    noise = _BYTES_PER_NOISE_NODE * (p.noise_nodes or 0)
    return p.nodes * (frames(p) * _BYTES_PER_NODE_FRAME + _BYTES_PER_NODE) + noise


def available_memory() -> int:
    """Bytes this process may use: the least of physical memory, RLIMIT_AS and the cgroup limit."""
    limits = []
    with suppress(OSError, ValueError):
        limits.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    if soft != resource.RLIM_INFINITY:
        limits.append(soft)
    for f in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        with suppress(OSError, ValueError):
            text = Path(f).read_text().strip()
            if text.isdigit():
                limits.append(int(text))
    return min(limits) if limits else 2**62


def check_resources(params) -> None:
    """Raise ``ValueError`` if the run cannot fit in memory (refuse before computing)."""
    need, have = memory_bytes(params), available_memory()
    if need > 0.8 * have:
        noise = f", noise drawn on {params.noise_nodes} nodes" if params.noise_nodes else ""
        raise ValueError(f"the run needs about {need / 2**30:.3g} GiB of memory ({params.nodes} nodes, "
                         f"{frames(params) - 1} saved frames{noise}), more than the {have / 2**30:.3g} GiB "
                         "available; use fewer --nodes, a larger --save-every (or --save-dt), fewer --noise-nodes")
