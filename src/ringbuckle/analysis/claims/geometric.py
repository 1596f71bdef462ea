r"""Claims of the geometric integrator (RATTLE, :mod:`ringbuckle.integrate.rattle`): its WNA orbit against eq:ampEq.

RATTLE runs on a different spatial discretisation from Appendix A's box scheme (a chain of
chords; :mod:`ringbuckle.integrate.rattle`), so at one N its orbit differs from BDF2's by the
two grids' shifts of the threshold :math:`p_n` (at :math:`\Delta P = 0.1` the orbit is very
sensitive to it: :math:`\alpha_{\max}^2 \propto \Delta P` near threshold, `eq:ampEq`). Both
converge as :math:`N^{-2}`; the ``long_time`` check case, run at ``nodes`` and ``check_nodes``
with every scheme, gives each scheme's two-grid (Richardson) limit

.. math:: X_\infty = X_f + \frac{X_f - X_c}{(N_f/N_c)^2 - 1},

and the claim is that RATTLE's limit differs from eq:ampEq's peak :math:`\alpha_{\max}` and
period :math:`T = \tilde T/\sigma` exactly as BDF2's does (what is left is the amplitude
equation's own error, which no time scheme changes). The tolerance is measured: the sum of the
two schemes' Richardson corrections :math:`|X_\infty - X_f|` (relative to the theory), the
size of the :math:`O(N^{-2})` error each extrapolation removes, an upper bound of what it
leaves.
"""

from __future__ import annotations

import numpy as np

from ..long_time import orbit_theory
from .long_time import _main_runs
from .rows import claim_row, within

SCHEME = "rattle"
WHY = ("measured: the sum of the two schemes' Richardson corrections (the O(N^-2) error each two-grid "
       "extrapolation removes, relative to the theory), an upper bound of what the extrapolations leave")
SOURCE = ("eq:ampEq (alpha_max, T = T~/sigma); App. A: 'might be overcome by using a symplectic "
          "integrator' (RATTLE, integrate/rattle.py)")


def richardson(coarse, fine, n_coarse, n_fine):
    """The N -> infinity limit of a quantity with an O(N^-2) error, from two grids, and the correction."""
    corr = (fine - coarse) / ((n_fine / n_coarse) ** 2 - 1.0)
    return fine + corr, corr


def _check_case(tables, c):
    """{scheme: {N: (mean peak, mean period)}} of the check case, and the case (n, dP, P)."""
    case = c["cases"][c["check_case"]]
    df = _main_runs(tables["long_time"], c).dropna(subset=["alpha_peak"])
    df = df[(df["n"] == case["n"]) & np.isclose(df["delta_pressure"], case["delta_pressure"])]
    out = {}
    for (scheme, N), g in df.groupby(["scheme", "nodes"]):
        out.setdefault(scheme, {})[int(N)] = (float(g["alpha_peak"].mean()), float(g["period"].mean()))
    P = float(df["pressure"].iloc[0]) if len(df) else float("nan")
    return out, (int(case["n"]), float(case["delta_pressure"]), P)


def claims_geometric(tables, config):
    """RATTLE's and BDF2's orbits extrapolated to N -> infinity: the same distance from eq:ampEq."""
    c = config["long_time"]
    if SCHEME not in c["schemes"] or "bdf2" not in c["schemes"]:
        return []
    by, (n, dp, P) = _check_case(tables, c)
    grids = (int(c["nodes"]), int(c["check_nodes"]))
    if any(N not in by.get(s, {}) for s in (SCHEME, "bdf2") for N in grids):
        return []
    theory = orbit_theory(n, P, c["alpha0"])
    rows = []
    for k, (what, symbol) in enumerate((("peak", "alpha_max"), ("period", "T"))):
        lim, corr, text = {}, {}, {}
        for s in (SCHEME, "bdf2"):
            xc, xf = by[s][grids[0]][k], by[s][grids[1]][k]
            x, dx = richardson(xc, xf, *grids)
            lim[s], corr[s] = x / theory[k] - 1, abs(dx) / theory[k]
            text[s] = f"{s} {xc:.5g} (N={grids[0]}) -> {xf:.5g} (N={grids[1]}) -> {x:.5g}: {lim[s]:+.4f}"
        tol = corr[SCHEME] + corr["bdf2"]
        rows.append(claim_row(
            f"n={n}, dP={dp:g}: RATTLE's orbit {what}, extrapolated to N -> infinity, is as far from eq:ampEq's "
            f"{symbol} as BDF2's (the amplitude equation's own error; the schemes and grids converge to one orbit)",
            SOURCE, f"{symbol} = {theory[k]:.5g}; RATTLE's relative error = BDF2's within the N-refinement spread",
            f"{text[SCHEME]}; {text['bdf2']}; difference {lim[SCHEME] - lim['bdf2']:+.2e}", f"{tol:.3g}",
            within(lim[SCHEME], lim["bdf2"], tol), WHY,
            f"Richardson in N^-2 from N = {grids[0]}, {grids[1]}, dt = {c['dt']}, means over the run's orbits; at "
            f"N = {grids[0]} alone the two differ by {(by[SCHEME][grids[0]][k] - by['bdf2'][grids[0]][k]) / theory[k]:+.3f} "
            "of the theory (the chain's and the box scheme's threshold shifts have opposite signs)"))
    return rows


CLAIM_BUILDERS = (claims_geometric,)
