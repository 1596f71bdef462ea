"""Claims on the weakly nonlinear analysis: alpha(t) (Fig. 7), the shapes (Fig. 6), the closed form (Fig. 5).

Rows from ``amplitude.csv``, ``shapes_wna.csv`` and ``amplitude_equation.csv``:
the amplitude equation eq:ampEq against the simulation, its printed closed form
eqn:EllipticIntegrals against the real one, and the departure from the linear cosh.
"""

from __future__ import annotations

import numpy as np

from .rows import TOL, _claim, above, all_of, at_least, at_most, within

def amplitude_metrics(g):
    """Three errors of alpha_num against alpha_wna up to the first maximum of alpha_wna.

    Returns a dict: ``max`` (max |Δα| / peak), ``rms`` (rms Δα / peak), ``peak_time``
    (|t_peak,num - t_peak,wna| / t_peak,wna, the numerical peak searched up to 1.5
    t_peak,wna) and ``truncated`` (the run ended at or before the predicted peak).
    """
    g = g.sort_values("t")
    t = g["t"].to_numpy(float)
    an, aw = g["alpha_num"].to_numpy(float), g["alpha_wna"].to_numpy(float)
    k = int(np.argmax(aw))
    peak = aw[k]
    kn = int(np.argmax(an[: np.searchsorted(t, 1.5 * t[k], side="right")]))
    d = an[: k + 1] - aw[: k + 1]
    return {"max": float(np.abs(d).max() / peak), "rms": float(np.sqrt(np.mean(d * d)) / peak),
            "peak_time": float(abs(t[kn] - t[k]) / t[k]), "truncated": k == len(g) - 1}


_METRICS = {"max": "max |alpha_num - alpha_wna| / max alpha_wna",
            "rms": "rms (alpha_num - alpha_wna) / max alpha_wna",
            "peak_time": "|t_peak,num - t_peak,wna| / t_peak,wna"}


def _claims_amplitude(tables, config):
    df = tables["amplitude"]
    errs = {}
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            g = df[(df["n"] == n) & np.isclose(df["dP"], dp)]
            if len(g) == 0:
                continue
            errs.setdefault(n, {})[round(float(dp), 10)] = (amplitude_metrics(g), g["status"].iloc[0])
    out = []
    if 2 in errs:
        per = errs[2]
        worst = max(m["max"] for m, _ in per.values())
        out.append(_claim("the amplitude equation captures alpha(t) of mode 2 quantitatively",
                          "Fig. 7a, §III.C", f"{_METRICS['max']} up to the first peak <= 0.1, every dP",
                          f"{worst:.3f}", TOL["well"], at_most(worst, TOL["well"]), "well",
                          "; ".join(f"dP={dp:g}: {m['max']:.3f}"
                                    f"{' (run ended before the peak)' if m['truncated'] else ''} [{st}]"
                                    for dp, (m, st) in per.items())))
    if 2 in errs and 3 in errs:
        common = sorted(set(errs[2]) & set(errs[3]))
        for key, words in _METRICS.items():
            if not common:
                out.append(_claim(f"the amplitude equation is only qualitative for mode 3: worse than for "
                                  f"mode 2 by {key.replace('_', ' ')} error", "Fig. 7b, §III.C",
                                  f"{words}: n = 3 > n = 2 at every common dP",
                                  "not comparable: no dP run for both modes", 0, at_least(0, 1), "sign"))
                continue
            worse = [errs[3][dp][0][key] > errs[2][dp][0][key] for dp in common]
            e3 = max(errs[3][dp][0][key] for dp in common)
            e2 = max(errs[2][dp][0][key] for dp in common)
            out.append(_claim(f"the amplitude equation is only qualitative for mode 3: worse than for "
                              f"mode 2 by {key.replace('_', ' ')} error",
                              "Fig. 7b, §III.C", f"{words}: n = 3 > n = 2 at every common dP",
                              f"worse at {sum(worse)} of {len(common)} dP (worst {e3:.3f} vs {e2:.3f})", 0,
                              at_least(sum(worse), len(common)), "sign",
                              "per dP (n=3 vs n=2): " + ", ".join(
                                  f"{dp:g}: {errs[3][dp][0][key]:.3f} vs {errs[2][dp][0][key]:.3f}"
                                  for dp in common)))
    return out


def _claims_shapes(tables, config):
    """Fig. 6 "very favourable": max |r_num - r_wna| / max |r_wna - 1| at every plotted instant."""
    df = tables["shapes_wna"]
    out = []
    for (n, P), g in df.groupby(["n", "P"]):
        per = {}
        for t, h in g.groupby("t"):
            a = h[h["source"] == "numerics"].sort_values("s")
            b = h[h["source"] == "wna"].sort_values("s")
            ra = np.hypot(a["x"], a["y"]).to_numpy()
            rb = np.hypot(b["x"], b["y"]).to_numpy()
            per[float(t)] = float(np.max(np.abs(ra - rb)) / np.max(np.abs(rb - 1)))
        worst = max(per, key=per.get)
        out.append(_claim(f"the weakly nonlinear shapes compare 'very favourably' with the simulation "
                          f"(n = {int(n)}, P = {P:g})", "Fig. 6, §III.D ('Shape')",
                          "max_s |r_num - r_wna| / max_s |r_wna - 1| <= 0.1 at every plotted instant",
                          f"{per[worst]:.3f} at t = {worst:g}", TOL["well"], at_most(per[worst], TOL["well"]), "well",
                          f"{g['status'].iloc[0]}; " + ", ".join(f"t={t:g}: {v:.3f}" for t, v in per.items())))
    return out


def _claims_closed_form(tables, config):
    """The PRINTED eqn:EllipticIntegrals (complex, as printed) against the real dn form."""
    from ...theory import printed
    df = tables["amplitude_equation"]
    out = []
    worst_t, worst_im, worst_T = 0.0, 0.0, 0.0
    notes = []
    for mu, g in df.groupby("mu_tilde"):
        if not 0 < mu < 0.5:
            continue
        T = float(g["period"].iloc[0])
        h = g[(g["t_tilde"] > 0) & (g["t_tilde"] < 0.45 * T)]  # growing branch, clear of the turning point
        tp = printed.printed_time(h["alpha_closed"].to_numpy(float), mu)
        err = float(np.max(np.abs(tp.real - h["t_tilde"].to_numpy(float))))
        im = float(np.max(np.abs(tp.imag)))
        Tp = complex(printed.printed_period(mu))
        eT = abs(Tp.real - T) / T
        worst_t, worst_im, worst_T = max(worst_t, err), max(worst_im, im), max(worst_T, eT, abs(Tp.imag) / T)
        notes.append(f"mu={mu:g}: |dt| {err:.1e}, |Im| {im:.1e}, period {Tp.real:.6g} vs {T:.6g}")
    worst = max(worst_t, worst_im, worst_T)
    out.append(_claim("the printed closed form eqn:EllipticIntegrals, evaluated as printed (complex "
                      "arcsin, complex (mu-1)^(-1/2), F at complex amplitude), is the real solution of "
                      "eq:ampEq2, and so is the printed period", "eqn:EllipticIntegrals, Fig. 5",
                      "printed t(alpha) = t of the real dn form; printed period = 2K(m)/(1-mu)^(1/2)",
                      f"max |t_printed - t| {worst_t:.1e}, max |Im t_printed| {worst_im:.1e}, "
                      f"period rel. {worst_T:.1e}", TOL["closed_form"], at_most(worst, TOL["closed_form"]),
                      "closed_form", "; ".join(notes) + "; F by our Carlson R_F on the cut's inner side "
                      "(ringbuckle.theory.printed); alpha from ringbuckle.theory.wna.amplitude_rescaled"))
    rel = float(((df["alpha_closed"] - df["alpha_numeric"]).abs() / df["alpha_numeric"].abs()).max())
    out.append(_claim("the real (dn) closed form solves eq:ampEq2", "eq:ampEq2, Fig. 5",
                      "max relative difference from a DOP853 solve (rtol 1e-12) over a period",
                      f"{rel:.2e}", TOL["closed_form"], at_most(rel, TOL["closed_form"]), "closed_form",
                      "an independent integration of eq:ampEq2"))
    return out


def _departure_times(df, level):
    """Per mu_tilde, the first t_tilde with |alpha/cosh - 1| >= level (nan if never)."""
    out = {}
    for mu, g in df.groupby("mu_tilde"):
        g = g.sort_values("t_tilde")
        r = np.abs(g["alpha_closed"] / g["alpha_linear"] - 1).to_numpy()
        k = np.nonzero(r >= level)[0]
        out[float(mu)] = float(g["t_tilde"].iloc[k[0]]) if k.size else float("nan")
    return out


def _claims_fig5(tables, config):
    df = tables["amplitude_equation"]
    dep = _departure_times(df, TOL["departure"])
    mus = sorted(dep)
    times = [dep[m] for m in mus]
    rises = sum(int(b >= a) for a, b in zip(times, times[1:]))
    listing = ", ".join(f"mu={m:g}: t={dep[m]:.3f} (-1/2 log mu = {-0.5 * np.log(m):.3f})" for m in mus)
    out = [_claim("larger mu_tilde departs from the linear cosh earlier", "Fig. 5 caption",
                  "the time of a 1 % departure from cosh decreases with mu_tilde",
                  " > ".join(f"{t:.3f}" for t in times), 0, all_of(at_most(rises, 0), above(len(mus), 1)),
                  "sign", listing)]
    x = -0.5 * np.log(np.array(mus))
    slope = float(np.polyfit(x, times, 1)[0]) if len(mus) > 1 else float("nan")
    n_below = sum(int(dep[m] < np.arccosh(m ** -0.5)) for m in mus)
    before = n_below == len(mus)
    out.append(_claim("the nonlinearity is negligible while t_tilde << -1/2 log mu_tilde", "§III.C (after "
                      "eqn:EllipticIntegrals)", "1 % departure before t = cosh^-1(mu^-1/2) and shifting "
                      "as -1/2 log mu (slope 1)", f"slope {slope:.3f}; before the bound: {'yes' if before else 'no'}",
                      TOL["slope_scaling"], all_of(at_least(n_below, len(mus)), within(slope, 1, TOL["slope_scaling"])),
                      "slope_scaling",
                      listing))
    return out


CLAIM_BUILDERS = (_claims_closed_form, _claims_fig5, _claims_shapes, _claims_amplitude)
