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
    p.add_argument("--dt", type=finite_float, default=1e-3, help="time step (default 1e-3)")
    p.add_argument("--t-end", type=finite_float, help="final time")
    p.add_argument("--init", choices=("noise", "mode"), default="noise",
                   help="noise on the radius (eq:Init_Conditions) or the WNA seed (eqn:WNA_IC)")
    p.add_argument("--eps", type=finite_float, default=5e-3, help="noise amplitude (default 5e-3)")
    p.add_argument("--seed", type=int, default=0, help="integer seed of the noise (default 0)")
    p.add_argument("--mode", type=int, default=2, help="mode number n of the WNA seed (default 2)")
    p.add_argument("--alpha0", type=finite_float, default=0.01, help="WNA seed amplitude (default 0.01)")
    p.add_argument("--save-every", type=int, default=1, help="save every K-th step (default 1)")
    p.add_argument("--start", choices=("consistent", "paper"), default="consistent",
                   help="project the initial shape on the discrete constraint (default) or use it as printed")
    p.add_argument("--continue-after-contact", action="store_true",
                   help="record the first self-contact but run on to t_end")
    p.add_argument("--contact-distance", type=finite_float, default=None,
                   help="contact when non-neighbouring parts come closer than this (default 0.01)")
    p.add_argument("--max-newton-iter", type=int, default=None, help="Newton iterations per attempt")
    p.add_argument("--checkpoint-seconds", type=finite_float, default=60.0,
                   help="write the run so far every this many seconds (default 60)")
    p.add_argument("--scheme", default=None,
                   help="time scheme: bdf2 (the paper's, default; damps oscillations) or nondissipative "
                        "(trapezoidal rule: no numerical damping, integrate/trapezoidal.py)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--resume", metavar="RUN.npz", help="continue an interrupted run to its t_end")
    p.add_argument("--out", metavar="RUN.npz", help="output file")
    p.set_defaults(handler=handle)


def _check_out(path):
    out = Path(path)
    if out.is_dir():
        raise UsageError(f"--out {path} is a directory")
    if not out.parent.exists():
        raise UsageError(f"--out {path}: directory {out.parent} does not exist")
    if not os.access(out.parent, os.W_OK):
        raise UsageError(f"--out {path}: directory {out.parent} is not writable")
    return out


def handle(args) -> int:
    from ..io import RunFileError
    from ..integrate.run import RunParams, resume, simulate

    if args.resume:
        if args.scheme is not None:
            raise UsageError("--scheme does not apply to --resume (the run file records its scheme)")
        try:
            result = resume(args.resume, progress=not args.quiet)
        except (RunFileError, ValueError) as exc:
            raise UsageError(str(exc)) from None
        return _report(result, args.resume)
    missing = [flag for flag, v in (("--pressure", args.pressure), ("--t-end", args.t_end),
                                    ("--out", args.out)) if v is None]
    if missing:
        raise UsageError(f"missing {', '.join(missing)} (or use --resume RUN.npz)")
    out = _check_out(args.out)
    kw = dict(pressure=args.pressure, nodes=args.nodes, dt=args.dt, t_end=args.t_end, init=args.init,
              eps=args.eps, seed=args.seed, mode=args.mode, alpha0=args.alpha0,
              save_every=args.save_every, start=args.start,
              continue_after_contact=args.continue_after_contact,
              checkpoint_seconds=args.checkpoint_seconds)
    if args.contact_distance is not None:
        kw["contact_distance"] = args.contact_distance
    if args.max_newton_iter is not None:
        kw["max_newton_iter"] = args.max_newton_iter
    if args.scheme is not None:
        kw["scheme"] = args.scheme
    params = RunParams(**kw)
    try:
        params.validate()
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    result = simulate(params, out=out, progress=not args.quiet)
    return _report(result, out)


def _report(result, out) -> int:
    import sys

    m = result.meta
    nw = m["newton"]
    line = (f"ringbuckle simulate: {m['status']} at t={m['t_reached']:.6g} "
            f"({nw['steps']} steps, {nw['mean_iterations']:.2f} Newton it/step, "
            f"{nw['factorizations']} LU, {m['wall_time']:.2f} s) -> {out}")
    if m.get("message"):
        line += f"\n  {m['message']}"
    print(line, file=sys.stderr)
    return {"completed": 0, "contact": 0, "interrupted": 130, "failed": 1}[m["status"]]
