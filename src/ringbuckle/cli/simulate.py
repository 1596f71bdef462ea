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


PHYSICAL = ("youngs", "density", "radius", "thickness", "section", "tension", "pressure_load")


def _flag(name):
    return "--" + name.replace("_", "-")


def _run_flags():
    """The run parameters that are flags (every field of RunParams with ``flag=True``)."""
    from ..integrate.params import declarations

    return {name: p for name, p in declarations().items() if p.flag}


def _add_run_flag(p, name, decl):
    """One ``ringbuckle simulate`` flag, from the parameter's declaration."""
    from ..integrate.params import RunParams

    default = getattr(RunParams, name, None)
    shown = not (default is None or default is False or default == () or name == "t_end")  # t_end: needed
    text = decl.help + ("" if not shown else f" (default {default:g})" if isinstance(default, float)
                        else f" (default {default})")
    kw = dict(default=None, help=text)
    if decl.kind == "bool":
        kw.update(action="store_true")
    elif decl.kind == "modes":
        kw.update(type=mode_amplitude, action="append", metavar=decl.metavar)
    elif decl.kind == "choice" and name != "scheme":    # schemes: the registry's names and aliases
        kw.update(choices=decl.choices)
    elif decl.kind in ("number", "integer"):
        kw.update(type=finite_float if decl.kind == "number" else int)
    if decl.metavar and decl.kind != "modes":
        kw["metavar"] = decl.metavar
    p.add_argument(_flag(name), **kw)


def register(sub):
    p = sub.add_parser("simulate", help="run the nonlinear ring solver",
                       description="Run the finite-difference solver of Appendix A and save RUN.npz. "
                                   "Negative values need no '=' (--dt -1e-3 is read as a value).")
    for name, decl in _run_flags().items():
        _add_run_flag(p, name, decl)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", metavar="RUN.npz",
                   help="continue an interrupted run to its t_end, with its own parameters, into the same file "
                        "(only --quiet may be combined with it)")
    p.add_argument("--out", metavar="RUN.npz", help="output file")
    _register_physical(p)
    p.set_defaults(handler=handle)


def _run_flag_names():
    """Flags that make no sense with --resume (the run file holds every parameter, and is the output)."""
    return tuple(_run_flags()) + ("out", "t_end_ms") + PHYSICAL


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
    from ..integrate.params import declarations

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
    init = args.init or "noise"
    decl = declarations()
    wrong = _given(args, [n for n in _run_flags() if decl[n].init not in (None, init)])
    if wrong:
        raise UsageError(f"{', '.join(wrong)} cannot be combined with --init {init} "
                         f"(--eps/--seed/--noise-nodes belong to --init noise, --mode/--alpha0 to --init mode)")
    kw = {name: getattr(args, name) for name in _run_flags() if getattr(args, name) is not None}
    try:
        return api.run_params(t_end_ms=args.t_end_ms, **kw, **phys)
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
    _PARSER = _PARSER or build_parser("simulate")   # built once: the pipeline checks ~100 runs at parse time
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            args = _PARSER.parse_args(list(argv))
    except SystemExit:
        raise UsageError(err.getvalue().strip().splitlines()[-1] if err.getvalue().strip() else "bad arguments") from None
    return params_from_args(args)[0]


def handle(args) -> int:
    import sys

    from ..io import RunFileError
    from ..integrate.checks import check_resources, notes
    from ..integrate.run import resume, simulate

    if args.resume:
        extra = _given(args, _run_flag_names())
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
    for note in notes(params):
        print(f"ringbuckle: note: {note}", file=sys.stderr)
    try:
        check_resources(params)
        result = simulate(params, out=out, progress=not args.quiet,
                          extra_meta={"physical": physical} if physical else None)
    except (RunFileError, ValueError) as exc:   # the output is locked by another writer, ...
        raise UsageError(str(exc)) from None
    return _report(result, out)


def _report(result, out, log=None) -> int:
    """The one-line summary of a run on ``log`` (default stderr); returns the exit status."""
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
    print(line, file=sys.stderr if log is None else log)
    from ..io import RunStatus

    return {RunStatus.COMPLETED: 0, RunStatus.CONTACT: 0, RunStatus.INTERRUPTED: 130, RunStatus.FAILED: 1}[m["status"]]
