"""The run parameters, each declared once: :class:`RunParams`.

Every field carries its declaration (:class:`Param`: kind, range, help, when it
enters the run id and ``params_hash``) in its ``dataclasses.field`` metadata.
From it are derived: the type and range checks of :meth:`RunParams.validate`,
the keyword checks of :func:`ringbuckle.api.simulate` (:func:`from_keywords`),
the ``ringbuckle simulate`` flags (:mod:`ringbuckle.cli.simulate`), and the
pipeline's run specs, run ids and argv (:mod:`ringbuckle.pipeline.specs`).
Checks between fields (a mode the grid cannot carry, ``rtol`` with a scheme
without an error estimate, ...) are in :mod:`.checks`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from ..model import contact as contact_mod
from ..theory import linear
from .newton import NEWTON_MAXITER

MIN_NODES = 8   # below this the interleaved band has fewer than two blocks per side
MAX_CONTACT_DISTANCE = 0.5   # half the radius: beyond ~pi/2 no segment pair is 2d apart (contact.py)
_ALWAYS = object()           # "never left out of params_hash"


@dataclass(frozen=True)
class Param:
    """The declaration of one run parameter.

    Attributes
    ----------
    kind : str
        ``"number"``, ``"integer"``, ``"choice"``, ``"bool"`` or ``"modes"`` ((n, a) pairs).
    low, high : float
        Bounds; ``open_low`` makes ``low`` exclusive; ``note`` explains the bound.
    optional : bool
        ``None`` means unset.
    init : str
        The ``init`` it belongs to (given with the other one it is refused).
    omit : object
        The value at which it is left out of ``params_hash`` and the run id (so that runs
        from before it existed keep their hashes and ids).
    run_id : str or None
        The run id's text for it (``"P{}"``), or None (not in the id).
    flag : bool
        A ``ringbuckle simulate`` flag; ``metavar`` for its help.
    result : bool
        False for parameters that change when a run is written, not what it computes.
    """

    kind: str
    help: str
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    note: str = ""
    optional: bool = False
    choices: tuple = ()
    init: str | None = None
    omit: object = _ALWAYS
    run_id: str | None = None
    flag: bool = True
    metavar: str | None = None
    result: bool = True


def _p(default, kind, help, **kw):
    meta = {"param": Param(kind, help, **kw)}
    return field(metadata=meta) if default is _ALWAYS else field(default=default, metadata=meta)


@dataclass
class RunParams:
    """Every parameter of a run (stored in ``meta['params']``); see :class:`Param`."""

    pressure: float = _p(_ALWAYS, "number", "dimensionless pressure P = p a^3 / B (eqn:Pdefn)", low=0,
                         high=linear.MAX_PRESSURE, note=" (external pressure)", run_id="P{}")
    nodes: int = _p(256, "integer", "number of nodes N", low=MIN_NODES, run_id="N{}")
    dt: float = _p(1e-3, "number", "time step; with --rtol the first step", low=0, open_low=True,
                   run_id="dt{}")
    t_end: float = _p(1.0, "number", "final time (units of t*)", low=0, open_low=True, run_id="T{}")
    init: str = _p("noise", "choice", "noise on the radius (eq:Init_Conditions) or the WNA seed (eqn:WNA_IC)",
                   choices=("noise", "mode"), run_id="{}")
    eps: float = _p(5e-3, "number", "noise amplitude (--init noise)", low=0, init="noise", run_id="eps{}")
    seed: int = _p(0, "integer", "integer seed of the noise (--init noise)", low=0, init="noise",
                   run_id="seed{}")
    mode: int = _p(2, "integer", "mode number n of the WNA seed (--init mode)", low=2,
                   note=" (n = 0, 1 are rigid motions)", init="mode", run_id="n{}")
    alpha0: float = _p(0.01, "number", "WNA seed amplitude (--init mode)", low=0, open_low=True, init="mode",
                       run_id="a{}")
    save_every: int = _p(1, "integer", "save every K-th step", low=1, run_id="k{}")
    start: str = _p("consistent", "choice", "project the initial shape on the discrete constraint, or use "
                    "it as printed", choices=("consistent", "paper"), run_id="{}")
    continue_after_contact: bool = _p(False, "bool", "record the first self-contact but run on to t_end")
    contact_distance: float = _p(contact_mod.DEFAULT_CONTACT_DISTANCE, "number",
                                 "contact when non-neighbouring parts come closer than this", low=0,
                                 high=MAX_CONTACT_DISTANCE, note=" (the ring has radius 1)")
    max_newton_iter: int = _p(NEWTON_MAXITER, "integer", "Newton iterations per attempt", low=1)
    checkpoint_seconds: float = _p(60.0, "number", "write the run so far every this many seconds", low=0,
                                   open_low=True, result=False)
    # error control (None = off; left out of params_hash when None, so older hashes hold)
    save_dt: float | None = _p(None, "number", "save at the multiples of this time (default save-every x dt)",
                               low=0, open_low=True, optional=True, omit=None)
    rtol: float | None = _p(None, "number", "error-controlled steps with this relative tolerance of the "
                            "shape (dt = the first step)", low=0, open_low=True, optional=True,
                            omit=None, run_id="rtol{}")
    atol: float | None = _p(None, "number", "absolute position tolerance with --rtol (default 1e-6 x rtol)",
                            low=0, open_low=True, optional=True, omit=None)
    dt_max: float | None = _p(None, "number", "largest step with --rtol", low=0, open_low=True,
                              optional=True, omit=None, run_id="dtmax{}")
    dense: bool = _p(False, "bool", "with --rtol: the steps pass the save times and the frames between are "
                     "interpolated (BDF2's quadratic through its last three levels), instead of landing on "
                     "each save time", omit=False, run_id="dense")
    ramp_time: float = _p(0.0, "number", "ramp the pressure linearly from 0 to P over TAU (0: sudden load)",
                          low=0, note=" (0 = sudden load)", omit=0.0, run_id="ramp{}", metavar="TAU")
    scheme: str = _p("bdf2", "choice", "time scheme: bdf2 (the paper's; damps oscillations), "
                     "nondissipative (the trapezoidal rule; unstable on long runs, kept as a negative result) or "
                     "rattle (symplectic RATTLE on the chain of chords: energy without drift; fixed steps)", omit="bdf2",
                     run_id="{}")
    noise_nodes: int | None = _p(None, "integer", "draw the noise on M nodes and carry it to --nodes by "
                                 "Fourier resampling (one seed, one noise on every grid)", low=MIN_NODES,
                                 optional=True, init="noise", omit=None, run_id="noiseN{}", metavar="M")
    perturb: tuple = _p((), "modes", "add mode N at amplitude AMP (cos phase: radius AMP cos(N s)) to the "
                        "initial shape explicitly; repeatable", omit=(), run_id="pert{}x{}", metavar="N:AMP")

    def validate(self) -> "RunParams":
        """Raise ``ValueError`` with a one-line message for the first bad value."""
        from . import checks

        for f in fields(self):
            setattr(self, f.name, check_value(f.name, getattr(self, f.name)))
        checks.check_run(self)
        return self

    def load(self):
        """The pressure load: :class:`ConstantPressure` (``ramp_time = 0``) or :class:`RampPressure`."""
        from ..model.loads import ConstantPressure, RampPressure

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

    @property
    def n_steps(self) -> int:
        return max(1, int(round(self.t_end / self.dt)))

    def meta_dict(self) -> dict:
        """Every parameter as JSON data (``meta['params']``; ``perturb`` as lists, as a run file reads back)."""
        d = asdict(self)
        d["perturb"] = [[int(n), float(a)] for n, a in d["perturb"]]
        return d

    def hash_dict(self) -> dict:
        """The parameters that enter ``params_hash``: each but at its declared ``omit`` value."""
        d = self.meta_dict()
        for f in fields(self):
            omit = f.metadata["param"].omit
            if omit is not _ALWAYS and _same(d[f.name], omit):
                del d[f.name]
        if d.get("noise_nodes") == d["nodes"]:        # the noise as printed: hashes do not change
            del d["noise_nodes"]
        return d

    def result_hash(self) -> str:
        """:func:`~ringbuckle.io.stable_hash` of every parameter that changes the result.

        5 and 5.0 are the same pressure: the values are hashed as their declared kinds.
        """
        from ..io import stable_hash

        decl = declarations()
        cast = {"number": float, "integer": int, "bool": bool, "choice": str, "modes": lambda v: v}
        return stable_hash({k: cast[decl[k].kind](v) for k, v in self.hash_dict().items() if decl[k].result})

    def memory_bytes(self) -> int:
        from .checks import memory_bytes

        return memory_bytes(self)

    def warnings(self) -> list:
        from .checks import warnings

        return warnings(self)


def _same(value, omit) -> bool:
    if isinstance(omit, (tuple, list)):
        return list(value) == list(omit)
    return value is None if omit is None else value == omit


def declarations() -> dict:
    """``name -> Param`` of every run parameter, in the order of :class:`RunParams`."""
    return {f.name: f.metadata["param"] for f in fields(RunParams)}


def required() -> tuple:
    """The parameters without a default (``pressure``)."""
    from dataclasses import MISSING

    return tuple(f.name for f in fields(RunParams) if f.default is MISSING)


def check_value(name: str, value):
    """``value`` of parameter ``name`` checked against its declaration and normalised
    (numpy scalars to Python numbers); ``ValueError`` with a one-line message."""
    p = declarations()[name]
    if value is None and p.optional:
        return None
    if p.kind == "modes":
        from .checks import perturb_pairs

        return perturb_pairs(value)
    if p.kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {value!r}")
        return bool(value)
    if p.kind == "choice":
        return _choice(name, value)
    op = ">" if p.open_low else ">="
    if p.optional:        # one message for the type and the range of an option (unset = None)
        what = f"an integer {op} {p.low:g} or None" if p.kind == "integer" else f"a finite number {op} {p.low:g}"
        try:
            value = _number(name, value, p)
        except ValueError:
            raise ValueError(f"{name} must be {what}, got {value!r}") from None
        if value <= p.low if p.open_low else value < p.low:
            raise ValueError(f"{name} must be {what}, got {value!r}")
        return value
    value = _number(name, value, p)
    if p.low is not None and (value <= p.low if p.open_low else value < p.low):
        raise ValueError(f"{name} must be {op} {p.low:g}{p.note}, got {value}")
    if p.high is not None and value > p.high:
        raise ValueError(f"{name} must be <= {p.high:g}{p.note}, got {value}")
    return value


def _choice(name, value):
    if name == "scheme":
        from .schemes import scheme_name

        if not isinstance(value, str):
            raise ValueError(f"scheme must be a name, got {value!r}")
        return scheme_name(value)
    choices = declarations()[name].choices
    if value not in choices:
        raise ValueError(f"{name} must be {' or '.join(repr(c) for c in choices)}, got {value!r}")
    return value


def _number(name, value, p):
    """An int (kind integer) or a finite number (kind number); bool and str refused.

    Python numbers are kept as given (5 stays 5: ``params_hash`` of older runs holds),
    numpy scalars become Python numbers."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        what = "an integer" if p.kind == "integer" else "a finite number"
        raise ValueError(f"{name} must be {what}, got {value!r}")
    if p.kind == "integer":
        if not isinstance(value, numbers.Integral):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        return int(value) if isinstance(value, np.integer) else value
    if isinstance(value, np.generic):
        value = float(value)
    try:
        finite = math.isfinite(value)
    except OverflowError:                   # pressure=10**400
        raise ValueError(f"{name} must be a finite number, got an integer of {len(str(value))} digits") from None
    if not finite:
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return value


def from_keywords(kw: dict) -> RunParams:
    """:class:`RunParams` of API keywords: unknown names, and parameters of the other ``init``
    given explicitly (``alpha0=`` with noise, ``eps=``/``seed=`` with ``init="mode"``), refused."""
    decl = declarations()
    unknown = sorted(set(kw) - set(decl))
    if unknown:
        raise ValueError(f"unknown option(s): {', '.join(unknown)}")
    init = kw.get("init", "noise")
    if init in ("noise", "mode"):
        wrong = [k for k, v in kw.items() if decl[k].init not in (None, init) and v is not None]
        if wrong:
            raise ValueError(f"{', '.join(wrong)} cannot be combined with init {init!r} (eps/seed/noise_nodes "
                             "belong to init 'noise', mode/alpha0 to init 'mode')")
    missing = [k for k in required() if kw.get(k) is None]
    if missing:
        raise ValueError(f"give {', '.join(missing)}")
    return RunParams(**{k: v for k, v in kw.items() if v is not None or decl[k].optional}).validate()
