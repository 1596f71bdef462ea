"""``ringbuckle theory`` and ``ringbuckle units``: the analysis of section III on the command line."""

from __future__ import annotations

import json
import math

import numpy as np

from ..theory import linear, units
from . import UsageError, finite_float


def _finite_or_none(x):
    return x if (isinstance(x, (int, float)) and math.isfinite(x)) else None


#: ``theory --json`` lists the unstable modes one by one up to this many (and gives the range always)
MAX_LISTED_MODES = 1000
#: largest ``--nodes`` accepted (the discrete dispersion relation builds the ring's layout, O(N))
MAX_NODES = 1 << 20


def _mode_window(modes, n_star):
    """The unstable modes listed per mode: all of them, or MAX_LISTED_MODES around n*."""
    count = modes.stop - modes.start          # len(range) overflows a C ssize_t beyond ~1e38
    if count <= MAX_LISTED_MODES:
        return modes.start, modes.stop - 1
    lo = max(modes.start, n_star - MAX_LISTED_MODES // 2)
    return lo, lo + MAX_LISTED_MODES - 1


def _mode_rows(P, lo, hi, nodes):
    """``modes`` entries: n, sigma (eq:Sigma) and sigma_grid (the box scheme on N nodes, or None)."""
    n = np.arange(lo, hi + 1)
    sig = linear.growth_rate(n.astype(float), P)
    grid = np.full(n.size, np.nan)
    if nodes is not None:
        from ..model import dispersion as discrete

        on = n <= (nodes - 1) // 2              # n < N/2, without 2 n overflowing int64 near P ~ 1e38
        if on.any():
            grid[on] = discrete.growth_rate_grid(n[on].astype(int), P, nodes)
    rows = []
    for k, s, g in zip(n.tolist(), sig.tolist(), grid.tolist()):
        ok = math.isfinite(g)
        rows.append({"n": k, "sigma": s, "sigma_grid": g if ok else None,
                     "grid_error": (g / s - 1.0) if ok and s > 0 else None})
    return rows


def theory_summary(pressure, nodes=None):
    """Linear-theory predictions at dimensionless pressure ``P`` as a JSON-able dict.

    O(1) in ``P`` (``linear.unstable_modes`` is a range, the switch pressures
    next to ``P`` are those around ``n*``, the per-mode list is capped at
    ``MAX_LISTED_MODES`` around n*); raises ``ValueError`` for ``P`` beyond
    ``linear.MAX_PRESSURE``. With ``nodes`` = N each listed mode carries
    ``sigma_grid``, the growth rate of the box scheme on N nodes
    (:mod:`ringbuckle.model.dispersion`; None for n >= N/2, which the grid cannot carry),
    and ``n_star_grid`` is the grid's own fastest mode among them.
    """
    P = float(pressure)
    if nodes is not None:
        if isinstance(nodes, bool) or not isinstance(nodes, int) or not 8 <= nodes <= MAX_NODES:
            raise ValueError(f"nodes must be an integer in [8, {MAX_NODES}], got {nodes!r}")
    n_star, sigma_max = linear.most_unstable_mode(P)
    modes = linear.unstable_modes(P)
    count = modes.stop - modes.start
    # the switch pressures next to P are those of the transitions around n* (or 2 -> 3 below 10.5)
    n_lo = max(int(n_star), 2)
    sw = linear.switch_pressure(np.arange(max(n_lo - 2, 2), n_lo + 2, dtype=float))
    below = [float(p) for p in sw if p <= P]
    above = [float(p) for p in sw if p > P]
    # the bracket is meaningful while the switch pressures (spacing ~ 4 n*) are resolved in the
    # floats around P (spacing ulp(P)): up to P ~ 1e32; beyond, both ends are None
    resolved = bool(above) and (bool(below) or n_lo == 2) and float(np.spacing(P)) < 4.0 * n_lo
    if not resolved:
        below, above = [], []
    top_stable = int(math.floor(math.sqrt(max(P, 0.0) + 1.0))) + 1
    rows, window = [], None
    if count:
        window = list(_mode_window(modes, int(n_star)))
        rows = _mode_rows(P, window[0], window[1], nodes)
    grid_rows = [r for r in rows if r["sigma_grid"] is not None]
    n_star_grid = max(grid_rows, key=lambda r: r["sigma_grid"])["n"] if grid_rows else None
    return {
        "P": P,
        "n_star": int(n_star),
        "sigma_max": float(sigma_max),
        "growth_time": _finite_or_none(1.0 / sigma_max if sigma_max > 0 else math.inf),
        "n_c": float(linear.continuous_mode(P)) if P > 0 else None,
        "n_asymptotic": float(linear.asymptotic_mode(P)) if P > 0 else None,
        "sigma_asymptotic": float(linear.asymptotic_sigma_max(P)),
        "unstable_modes": list(modes) if count <= MAX_LISTED_MODES else None,
        "unstable_mode_range": [modes.start, modes.stop - 1] if count else None,
        "critical_pressure_next": float(linear.critical_pressure(top_stable)),
        "switch_pressure_below": below[-1] if below else None,
        "switch_pressure_above": above[0] if above else None,
        "switch_pressures_resolved": resolved if n_star else None,
        "nodes": nodes,
        "n_star_grid": n_star_grid,
        "listed_modes": window,
        "modes": rows,
    }


def _print_json(d):
    print(json.dumps(d, indent=2, allow_nan=False))


def _theory(args):
    try:
        d = theory_summary(args.pressure, nodes=args.nodes)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.json:
        _print_json(d)
        return 0
    P = d["P"]
    print(f"P = {P:g}  (dimensionless pressure p a^3 / B)")
    if d["n_star"] == 0:
        print("stable: no mode n >= 2 grows (P <= p_2 = 3)")
    else:
        print(f"most unstable mode  n* = {d['n_star']}   sigma_max = {d['sigma_max']:.6g}"
              f"   growth time 1/sigma = {d['growth_time']:.6g} t*")
        lo, hi = d["unstable_mode_range"]
        print(f"unstable modes      {d['unstable_modes'] if d['unstable_modes'] else f'{lo} .. {hi}'}")
        if d["switch_pressures_resolved"]:
            lo = d["switch_pressure_below"] if d["switch_pressure_below"] is not None else 3.0
            hi = d["switch_pressure_above"]
            # enough digits to tell the bracket from P (P = 1e20: the bracket is 1e20 -+ 3e10)
            digits = min(17, max(6, 3 + math.ceil(math.log10(hi / (hi - lo)))))
            print(f"n* = {d['n_star']} for {lo:.{digits}g} {'<=' if lo == P else '<'} P < {hi:.{digits}g}")
        else:
            # beyond P ~ 1e32 the switch pressures (spacing ~ 4 n*) are closer than the float spacing of P
            print(f"n* = {d['n_star']} for P as given (exact arithmetic); no bracket: the switch pressures,"
                  f" {4 * d['n_star']:.3g} apart, are finer than the float spacing of P ({np.spacing(P):.3g})")
    if d["n_c"] is not None:
        print(f"continuous mode     n_c = {d['n_c']:.6g}  (eq:ModeSelection);"
              f"  (P/2)^(1/2) = {d['n_asymptotic']:.6g};  P/2 = {d['sigma_asymptotic']:.6g}")
    if d["nodes"] is not None and d["modes"]:
        N = d["nodes"]
        print(f"growth rates on N = {N} nodes (box scheme of Appendix A, model.dispersion); grid's fastest mode:"
              f" {d['n_star_grid'] if d['n_star_grid'] is not None else 'none below N/2'}")
        if any(r["sigma_grid"] is not None for r in d["modes"] if abs(r["n"] - d["n_star"]) <= 3):
            print("      n        sigma   sigma_grid   grid error")
        near = [r for r in d["modes"] if abs(r["n"] - d["n_star"]) <= 3]
        if all(r["sigma_grid"] is None for r in near):
            print(f"  n* = {d['n_star']} is not on a grid of N = {N} nodes (modes n < N/2 only)")
            near = []
        for r in near:
            g = f"{r['sigma_grid']:12.6g} {100 * r['grid_error']:+11.3f} %" if r["sigma_grid"] is not None \
                else "    (n >= N/2: not on the grid)"
            print(f"  {r['n']:5d} {r['sigma']:12.6g} {g}")
    return 0


def _units(args):
    try:
        d = units.ring_parameters(args.youngs, args.density, args.radius, args.section, args.thickness,
                                  tension=args.tension, pressure_load=args.pressure_load)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    d = {k: _finite_or_none(v) if isinstance(v, float) else v for k, v in d.items()}
    d["section"] = args.section
    d.update(_loading_times(d))
    if args.json:
        _print_json(d)
        return 0
    print(f"B = E I = {d['bending_stiffness']:.6g} N m^2   (A = {d['area_cross']:.6g} m^2, I = {d['second_moment']:.6g} m^4)")
    print(f"line load p = {d['line_load']:.6g} N/m   ->   P = p a^3 / B = {d['P']:.6g}")
    print(f"t* = a^2 sqrt(rho A / B) = {d['t_star']:.6g} s")
    if d["n_star"]:
        print(f"most unstable mode n* = {d['n_star']}, growth rate {d['sigma_max_per_s']:.6g} 1/s,"
              f" growth time {d['growth_time']:.6g} s;  n_c = {d['n_c']:.6g}")
    else:
        print("stable: P <= 3, no mode grows")
    if d.get("sudden_load_time_first") is not None:
        print(f"sudden-load mode expected for a loading (ramp) time below {1e3 * d['sudden_load_time_first']:.3g} ms"
              f" (median mode first down by one; stays down beyond {1e3 * d['sudden_load_time_last']:.3g} ms)")
        print(f"  linear theory under P(t) = P min(t/tau, 1), {LOADING_SEEDS} noise seeds, N = {LOADING_NODES}"
              " (ringbuckle.analysis.ramp.sudden_load_time_seconds)")
    return 0


# -- the loading time below which the sudden-load mode is expected --
LOADING_NODES = 128      # the loading-rate sweep's N (workflow/config/paper.yaml: loading_rate.nodes)
LOADING_SEEDS = 8        # and its seeds; ~5 s for both definitions


def _loading_times(d) -> dict:
    """Loading times (s), both crossover definitions of analysis.ramp.crossover (None if stable)."""
    if not d.get("n_star") or d.get("P") is None or d["P"] <= 3:
        return {"sudden_load_time_first": None, "sudden_load_time_last": None}
    from ..analysis.ramp import TAU_SIGMA_GRID, sudden_load_time_seconds

    kw = dict(nodes=LOADING_NODES, seeds=range(LOADING_SEEDS), grid=TAU_SIGMA_GRID)
    return {f"sudden_load_time_{w}": _finite_or_none(sudden_load_time_seconds(d["P"], d["t_star"], which=w, **kw))
            for w in ("first", "last")}


def register(subparsers):
    """Add the ``theory`` and ``units`` sub-commands."""
    p = subparsers.add_parser("theory", help="linear-theory predictions at a dimensionless pressure P",
                              description="Fastest mode n*, growth rate, n_c (eq:ModeSelection) at pressure P.")
    p.add_argument("--pressure", "-P", type=finite_float, required=True, help="dimensionless pressure P = p a^3/B")
    p.add_argument("--nodes", "-N", type=int, default=None,
                   help="also give each mode's growth rate on N nodes (the box scheme's sigma_grid)")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(handler=_theory)

    q = subparsers.add_parser("units", help="P, t* and the predicted mode of a real ring (SI units)",
                              description="Convert a physical ring (SI units) to P and t* (eqn:Pdefn).")
    q.add_argument("--youngs", type=finite_float, required=True, help="Young's modulus E (Pa)")
    q.add_argument("--density", type=finite_float, required=True, help="density rho (kg/m^3)")
    q.add_argument("--radius", type=finite_float, required=True, help="ring radius a (m)")
    q.add_argument("--section", choices=units.SECTIONS, required=True, help="cross-section shape")
    q.add_argument("--thickness", type=finite_float, required=True, help="side (square) or diameter (circle) h (m)")
    load = q.add_mutually_exclusive_group(required=True)
    load.add_argument("--tension", type=finite_float, help="soap-film tension gamma (N/m): line load p = gamma")
    load.add_argument("--pressure-load", type=finite_float,
                      help="pressure difference q (Pa) across the thickness: line load p = q h")
    q.add_argument("--json", action="store_true", help="print a JSON object")
    q.set_defaults(handler=_units)
