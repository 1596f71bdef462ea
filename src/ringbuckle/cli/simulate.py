"""``ringbuckle simulate``: run the nonlinear solver (or resume a run)."""

from __future__ import annotations

import os
from pathlib import Path

from . import UsageError, finite_float


def register(sub):
    p = sub.add_parser("simulate", help="run the nonlinear ring solver",
                       description="Run the finite-difference solver of Appendix A and save RUN.npz.")
    p.add_argument("--pressure", type=finite_float, help="dimensionless pressure P = p a^3 / B")
    p.add_argument("--nodes", type=int, default=256, help="number of nodes N (default 256)")
    p.add_argument("--dt", type=finite_float, default=1e-3,
                   help="time step (default 1e-3); with --rtol the first step")
    p.add_argument("--t-end", type=finite_float, help="final time")
    p.add_argument("--init", choices=("noise", "mode"), default="noise",
                   help="noise on the radius (eq:Init_Conditions) or the WNA seed (eqn:WNA_IC)")
    p.add_argument("--eps", type=finite_float, default=5e-3, help="noise amplitude (default 5e-3)")
    p.add_argument("--seed", type=int, default=0, help="integer seed of the noise (default 0)")
    p.add_argument("--mode", type=int, default=2, help="mode number n of the WNA seed (default 2)")
    p.add_argument("--alpha0", type=finite_float, default=0.01, help="WNA seed amplitude (default 0.01)")
    p.add_argument("--save-every", type=int, default=1, help="save every K-th step (default 1)")
    p.add_argument("--save-dt", type=finite_float, default=None,
                   help="save at the multiples of this time (default save-every x dt)")
    p.add_argument("--rtol", type=finite_float, default=None,
                   help="error-controlled steps with this relative tolerance of the shape (default: fixed steps)")
    p.add_argument("--atol", type=finite_float, default=None,
                   help="absolute position tolerance with --rtol (default 1e-6 x rtol)")
    p.add_argument("--dt-max", type=finite_float, default=None, help="largest step with --rtol")
    p.add_argument("--start", choices=("consistent", "paper"), default="consistent",
                   help="project the initial shape on the discrete constraint (default) or use it as printed")
    p.add_argument("--continue-after-contact", action="store_true",
                   help="record the first self-contact but run on to t_end")
    p.add_argument("--contact-distance", type=finite_float, default=None,
                   help="contact when non-neighbouring parts come closer than this (default 0.01)")
    p.add_argument("--max-newton-iter", type=int, default=None, help="Newton iterations per attempt")
    p.add_argument("--checkpoint-seconds", type=finite_float, default=60.0,
                   help="write the run so far every this many seconds (default 60)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", metavar="RUN.npz", help="continue an interrupted run to its t_end")
    p.add_argument("--out", metavar="RUN.npz", help="output file")
    _register_physical(p)
    p.set_defaults(handler=handle)


def _register_physical(p):
    """The physical ring (SI units, as ``ringbuckle units``) instead of ``--pressure``."""
    from ..theory.units import SECTIONS

    g = p.add_argument_group("physical ring (instead of --pressure; converted by ringbuckle.units)")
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
    out = Path(path)
    if out.is_dir():
        raise UsageError(f"--out {path} is a directory")
    if not out.parent.exists():
        raise UsageError(f"--out {path}: directory {out.parent} does not exist")
    if not os.access(out.parent, os.W_OK):
        raise UsageError(f"--out {path}: directory {out.parent} is not writable")
    return out


#: RunParams fields set by flags of their own, passed only when given (a flag left out keeps
#: the RunParams default, so runs without it keep their parameters and their params hash)
RUN_OPTIONS = ("save_dt", "rtol", "atol", "dt_max")


def _run_options(args) -> dict:
    return {name: getattr(args, name) for name in RUN_OPTIONS if getattr(args, name, None) is not None}


def handle(args) -> int:
    from ..integrate.run import resume
    from ..io import RunFileError

    if args.resume:
        try:
            result = resume(args.resume, progress=not args.quiet)
        except (RunFileError, ValueError) as exc:
            raise UsageError(str(exc)) from None
        return _report(result, args.resume)
    from .. import api

    phys = {k: getattr(args, k) for k in api.PHYSICAL_REQUIRED + api.PHYSICAL_LOADS}
    physical = any(v is not None for v in phys.values())
    missing = [flag for flag, v in (("--pressure or the physical ring", True if physical else args.pressure),
                                    ("--t-end" + (" or --t-end-ms" if physical else ""),
                                     args.t_end if args.t_end is not None else args.t_end_ms),
                                    ("--out", args.out)) if v is None]
    if physical and args.pressure is not None:
        raise UsageError("give either --pressure or the physical ring (--youngs --density --radius "
                         "--thickness --section --tension|--pressure-load), not both")
    if missing:
        raise UsageError(f"missing {', '.join(missing)} (or use --resume RUN.npz)")
    out = _check_out(args.out)
    try:
        result = api.simulate(args.pressure, nodes=args.nodes, dt=args.dt, t_end=args.t_end,
                              init=args.init, eps=args.eps, seed=args.seed, mode=args.mode,
                              alpha0=args.alpha0, save_every=args.save_every, start=args.start,
                              continue_after_contact=args.continue_after_contact,
                              contact_distance=args.contact_distance, max_newton_iter=args.max_newton_iter,
                              checkpoint_seconds=args.checkpoint_seconds, t_end_ms=args.t_end_ms,
                              out=out, progress=not args.quiet, **phys, **_run_options(args))
    except ValueError as exc:
        msg = str(exc)
        if msg.startswith("incomplete physical ring"):      # name the flags, not the keywords
            head, _, tail = msg.partition("missing ")
            msg = head + "missing " + ", ".join(
                "--" + w.replace("_", "-") if w in phys else w.replace("pressure_load", "--pressure-load")
                .replace("tension", "--tension") for w in tail.split(", "))
        raise UsageError(msg) from None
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
