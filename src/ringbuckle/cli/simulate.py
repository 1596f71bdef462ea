"""``ringbuckle simulate``: run the nonlinear solver (or resume a run)."""

from __future__ import annotations


import argparse

from . import UsageError, finite_float


def mode_amplitude(text: str) -> tuple:
    """argparse type of ``--perturb N:AMP``: ``(int N, float AMP)``."""
    n, sep, amp = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return int(n), finite_float(amp)
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"expected MODE:AMPLITUDE (e.g. 2:1e-8), got {text!r}") from None


#: the run flags and their defaults (those of RunParams); None in argparse means "not given",
#: so that conflicting flags can be told apart from defaults
DEFAULTS = dict(nodes=256, dt=1e-3, init="noise", eps=5e-3, seed=0, mode=2, alpha0=0.01, save_every=1,
                start="consistent", checkpoint_seconds=60.0)
NOISE_ONLY = ("eps", "seed", "noise_nodes")
MODE_ONLY = ("mode", "alpha0")
#: flags that make no sense with --resume (the run file holds every parameter, and is the output)
RUN_FLAGS = ("pressure", "nodes", "dt", "t_end", "init", "eps", "seed", "mode", "alpha0", "save_every",
             "start", "continue_after_contact", "contact_distance", "max_newton_iter",
             "checkpoint_seconds", "out", "youngs", "density", "radius", "thickness", "section", "tension",
             "pressure_load", "t_end_ms", "save_dt", "rtol", "atol", "dt_max", "ramp_time", "scheme",
             "noise_nodes", "perturb")
#: RunParams fields set by flags of their own, passed only when given (a flag left out keeps
#: the RunParams default, so runs without it keep their parameters and their params hash)
RUN_OPTIONS = ("save_dt", "rtol", "atol", "dt_max", "ramp_time", "scheme", "noise_nodes", "perturb")
PHYSICAL = ("youngs", "density", "radius", "thickness", "section", "tension", "pressure_load")


def _flag(name):
    return "--" + name.replace("_", "-")


def register(sub):
    p = sub.add_parser("simulate", help="run the nonlinear ring solver",
                       description="Run the finite-difference solver of Appendix A and save RUN.npz. "
                                   "Negative values need no '=' (--dt -1e-3 is read as a value).")
    p.add_argument("--pressure", type=finite_float, help="dimensionless pressure P = p a^3 / B")
    p.add_argument("--nodes", type=int, help="number of nodes N (default 256)")
    p.add_argument("--dt", type=finite_float, help="time step (default 1e-3); with --rtol the first step")
    p.add_argument("--t-end", type=finite_float, help="final time")
    p.add_argument("--init", choices=("noise", "mode"),
                   help="noise on the radius (eq:Init_Conditions, default) or the WNA seed (eqn:WNA_IC)")
    p.add_argument("--eps", type=finite_float, help="noise amplitude (default 5e-3; --init noise)")
    p.add_argument("--seed", type=int, help="integer seed of the noise (default 0; --init noise)")
    p.add_argument("--noise-nodes", type=int, default=None, metavar="M",
                   help="draw the noise on M nodes and carry it to --nodes by Fourier resampling, so that "
                        "one seed is one noise on every grid (default: on the run's own nodes; --init noise)")
    p.add_argument("--mode", type=int, help="mode number n of the WNA seed (default 2; --init mode)")
    p.add_argument("--alpha0", type=finite_float, help="WNA seed amplitude (default 0.01; --init mode)")
    p.add_argument("--save-every", type=int, help="save every K-th step (default 1)")
    p.add_argument("--save-dt", type=finite_float, default=None,
                   help="save at the multiples of this time (default save-every x dt)")
    p.add_argument("--rtol", type=finite_float, default=None,
                   help="error-controlled steps with this relative tolerance of the shape (default: fixed steps)")
    p.add_argument("--atol", type=finite_float, default=None,
                   help="absolute position tolerance with --rtol (default 1e-6 x rtol)")
    p.add_argument("--dt-max", type=finite_float, default=None, help="largest step with --rtol")
    p.add_argument("--start", choices=("consistent", "paper"),
                   help="project the initial shape on the discrete constraint (default) or use it as printed")
    p.add_argument("--continue-after-contact", action="store_true", default=None,
                   help="record the first self-contact but run on to t_end")
    p.add_argument("--contact-distance", type=finite_float, default=None,
                   help="contact when non-neighbouring parts come closer than this (default 0.01, at most 0.5)")
    p.add_argument("--max-newton-iter", type=int, default=None, help="Newton iterations per attempt")
    p.add_argument("--checkpoint-seconds", type=finite_float,
                   help="write the run so far every this many seconds (default 60)")
    p.add_argument("--ramp-time", type=finite_float, default=None, metavar="TAU",
                   help="ramp the pressure linearly from 0 to P over TAU (default 0: sudden load)")
    p.add_argument("--scheme", default=None,
                   help="time scheme: bdf2 (the paper's, default; damps oscillations) or nondissipative "
                        "(trapezoidal rule: no numerical damping, integrate/trapezoidal.py)")
    p.add_argument("--perturb", type=mode_amplitude, action="append", default=None, metavar="N:AMP",
                   help="add mode N at amplitude AMP (cos phase, radius AMP cos(N s)) to the initial shape "
                        "explicitly, so that an unstable mode does not grow from round-off; repeatable")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", metavar="RUN.npz",
                   help="continue an interrupted run to its t_end, with its own parameters, into the same file "
                        "(only --quiet may be combined with it)")
    p.add_argument("--out", metavar="RUN.npz", help="output file")
    _register_physical(p)
    p.set_defaults(handler=handle)


def _register_physical(p):
    """The physical ring (SI units, as ``ringbuckle units``) instead of ``--pressure``."""
    from ..theory.units import SECTIONS

    g = p.add_argument_group("physical ring (instead of --pressure; converted by ringbuckle.theory.units)")
    g.add_argument("--youngs", type=finite_float, help="Young's modulus E (Pa)")
    g.add_argument("--density", type=finite_float, help="density rho (kg/m^3)")
    g.add_argument("--radius", type=finite_float, help="ring radius a (m)")
    g.add_argument("--thickness", type=finite_float, help="side (square) or diameter (circle) h (m)")
    g.add_argument("--section", choices=SECTIONS, help="cross-section shape")
    g.add_argument("--tension", type=finite_float, help="soap-film tension gamma (N/m): line load p = gamma")
    g.add_argument("--pressure-load", type=finite_float, help="pressure q (Pa) across the thickness: p = q h")
    g.add_argument("--t-end-ms", type=finite_float,
                   help="final time in ms instead of --t-end (dt and --t-end stay in units of t*)")


def _check_out(path):
    from ..io import check_output

    try:
        return check_output(path, "--out")
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _given(args, names):
    return [_flag(n) for n in names if getattr(args, n) is not None]


def params_from_args(args):
    """The :class:`RunParams` and physical ring of parsed ``simulate`` flags (``UsageError`` if refused)."""
    from .. import api

    phys = {k: getattr(args, k) for k in PHYSICAL if getattr(args, k) is not None}
    if phys and args.pressure is not None:
        raise UsageError("give either --pressure or the physical ring (--youngs --density --radius "
                         "--thickness --section --tension|--pressure-load), not both")
    missing = [flag for flag, v in (("--pressure or the physical ring", phys or args.pressure),
                                    ("--t-end" + (" or --t-end-ms" if phys else ""),
                                     args.t_end if args.t_end is not None else args.t_end_ms),
                                    ("--out", args.out)) if v is None or v == {}]
    if missing:
        raise UsageError(f"missing {', '.join(missing)} (or use --resume RUN.npz)")
    init = args.init or DEFAULTS["init"]
    wrong = _given(args, MODE_ONLY if init == "noise" else NOISE_ONLY)
    if wrong:
        raise UsageError(f"{', '.join(wrong)} cannot be combined with --init {init} "
                         f"(--eps/--seed/--noise-nodes belong to --init noise, --mode/--alpha0 to --init mode)")
    kw = {k: (getattr(args, k) if getattr(args, k) is not None else d) for k, d in DEFAULTS.items()}
    kw.update(t_end=args.t_end, t_end_ms=args.t_end_ms, continue_after_contact=bool(args.continue_after_contact),
              contact_distance=args.contact_distance, max_newton_iter=args.max_newton_iter, **phys)
    kw.update({name: getattr(args, name) for name in RUN_OPTIONS if getattr(args, name) is not None})
    try:
        return api.run_params(args.pressure, **kw)
    except ValueError as exc:
        msg = str(exc)
        if msg.startswith("incomplete physical ring"):      # name the flags, not the keywords
            head, _, tail = msg.partition("missing ")
            msg = head + "missing " + ", ".join(
                w if w.startswith("--") else "--" + w.replace("_", "-").replace(" or ", " or --")
                for w in tail.split(", "))
        raise UsageError(msg) from None


_PARSER = None


def params_from_argv(argv):
    """The :class:`RunParams` that ``ringbuckle simulate ARGV`` would run (``UsageError`` if it would refuse).

    The pipeline uses it to validate every planned run up front and to compare a partial
    run's parameters with those a spec implies.
    """
    import contextlib
    import io

    from . import build_parser

    global _PARSER
    _PARSER = _PARSER or build_parser()     # built once: the pipeline checks ~100 runs at parse time
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            args = _PARSER.parse_args(list(argv))
    except SystemExit:
        raise UsageError(err.getvalue().strip().splitlines()[-1] if err.getvalue().strip() else "bad arguments") from None
    return params_from_args(args)[0]


def handle(args) -> int:
    from ..io import RunFileError
    from ..integrate.run import check_resources, resume, simulate

    if args.resume:
        extra = _given(args, RUN_FLAGS)
        if extra:
            raise UsageError(f"--resume continues the run with its own parameters into the same file; "
                             f"it cannot be combined with {', '.join(extra)}")
        try:
            result = resume(args.resume, progress=not args.quiet)
        except (RunFileError, ValueError) as exc:
            raise UsageError(str(exc)) from None
        return _report(result, args.resume)
    params, physical = params_from_args(args)
    out = _check_out(args.out)
    try:
        check_resources(params)
        result = simulate(params, out=out, progress=not args.quiet,
                          extra_meta={"physical": physical} if physical else None)
    except (RunFileError, ValueError) as exc:   # the output is locked by another writer, ...
        raise UsageError(str(exc)) from None
    return _report(result, out)


def _report(result, out) -> int:
    import sys

    m = result.meta
    nw = m["newton"]
    line = (f"ringbuckle simulate: {m['status']} at t={m['t_reached']:.6g} "
            f"({nw['steps']} steps, {nw['mean_iterations']:.2f} Newton it/step, "
            f"{nw['factorizations']} LU, {m['wall_time']:.2f} s) -> {out}")
    st = m.get("steps") or {}
    if m["params"].get("rtol") is not None and st:
        line += (f"\n  {st['accepted']} accepted, {st['rejected']} rejected steps, "
                 f"dt in [{st['h_min']:.3g}, {st['h_max']:.3g}]")
    if m.get("message"):
        line += f"\n  {m['message']}"
    print(line, file=sys.stderr)
    return {"completed": 0, "contact": 0, "interrupted": 130, "failed": 1}[m["status"]]
