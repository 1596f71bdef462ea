"""Tabulation: run files -> the tidy tables of ``results/`` and the table of claims.

One function per ``tabulate_*`` rule of the workflow (same name), each taking the
loaded runs of its group and the validated config and returning DataFrames
(one row per observation). :func:`run_rule` is what the workflow scripts call.

Every table carries a ``status`` column (``completed``, ``contact``,
``failed``): a run that stopped at self-contact or failed is reported, never
dropped (issue 4, item 3). Tables hold no wall times or dates, so the same
config gives bit-identical tables; those go to ``provenance.json``.

Measurements come from :mod:`ringbuckle.diagnostics`, theory from
:mod:`ringbuckle.linear` and :mod:`ringbuckle.wna`.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from . import diagnostics, io, linear, pipeline, wna

FLOAT_FORMAT = "%.10g"


# --------------------------------------------------------------------------- helpers
class Run:
    """A loaded run with its plan id and spec."""

    def __init__(self, rid, spec, path):
        self.rid, self.spec, self.path = rid, spec, path
        self.result = io.load_run(path)

    @property
    def status(self):
        return self.result.status

    @property
    def t(self):
        return self.result.t

    def frame(self, t, tol=None):
        """Index of the saved frame nearest to ``t``, or None if ``t`` is past the end."""
        times = self.result.t
        tol = tol if tol is not None else 0.51 * self.spec["dt"] * self.spec["save_every"] + 1e-12
        if t > times[-1] + tol:
            return None
        return int(np.argmin(np.abs(times - t)))

    def base(self):
        """Columns every row about this run carries."""
        r = self.result
        return {"run": self.rid, "status": r.status,
                "contact_time": _num(r.meta.get("contact_time")), "t_last": float(r.t[-1])}


def _num(x):
    return float("nan") if x is None else float(x)


def _load(specs, paths):
    if len(specs) != len(paths):
        raise ValueError(f"{len(specs)} specs but {len(paths)} run files")
    runs = []
    for (rid, spec), path in zip(specs, paths):
        if Path(path).stem != rid:
            raise ValueError(f"run file {path} does not match plan id {rid}")
        runs.append(Run(rid, spec, path))
    return runs


def _as_list(x):
    return [x] if isinstance(x, str) else list(x)


def circle_area(nodes):
    r"""Area of the regular N-gon of perimeter 2π, the discrete circle.

    .. math:: A_\circ = \frac{\pi^2}{N\tan(\pi/N)} = \pi\,[1 - \pi^2/(3N^2) + \dots]

    The reference area of ΔA/A(0): the paper's A(0) = π is the continuous
    circle (`eqn:DeltaAPredMSA`); using the N-gon removes an O(N⁻²) offset
    (5e-5 at N = 256) that would otherwise dominate the error of Fig. 8c.
    """
    return math.pi ** 2 / (nodes * math.tan(math.pi / nodes))


def _alpha_wna(run, t):
    """Amplitude-equation prediction `eq:ampEq` for a seeded run at times t."""
    s = run.spec
    method = "closed" if linear.sigma2(s["mode"], s["pressure"]) > 0 else "numeric"
    return wna.amplitude(np.asarray(t, float), s["mode"], s["pressure"], s["alpha0"], method=method)


def _seeded_cases(config):
    """(n, P, delta_P, role) for every seeded run of the config."""
    out = []
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            out.append((n, round(n * n - 1 + dp, 10)))
        out.append((n, round(case["shape_pressure"], 10)))
    return out


def _find_seeded(runs, n, pressure):
    for run in runs:
        if run.spec["mode"] == n and math.isclose(run.spec["pressure"], pressure, rel_tol=1e-9):
            return run
    return None


# --------------------------------------------------------------------------- tables
def tabulate_runs(runs, config):
    """runs.csv: every run of the plan, its parameters, status and Newton cost."""
    rows = []
    for run in runs:
        meta = run.result.meta
        newton = meta.get("newton") or {}
        row = {"run": run.rid, **{k: run.spec[k] for k in pipeline.SPEC_KEYS}}
        row.update(status=run.status, message=meta.get("message") or "",
                   contact_time=_num(meta.get("contact_time")), t_last=float(run.t[-1]),
                   snapshots=int(run.t.size), steps=meta.get("steps_done"),
                   newton_iterations=newton.get("iterations"),
                   newton_mean_iterations=newton.get("mean_iterations"),
                   factorizations=newton.get("factorizations"), retries=newton.get("retries"))
        rows.append(row)
    return {"runs": pd.DataFrame(rows)}


def tabulate_modes(runs, config):
    """mode_selection.csv: lobe count at first visibility vs theory, per (P, seed) (Fig. 4)."""
    thr = config["mode_selection"]["visible_threshold"]
    rows = []
    for run in runs:
        r = run.result
        P = run.spec["pressure"]
        n_star, sig = linear.most_unstable_mode(P)
        tv, nv = diagnostics.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        rows.append({"P": P, "seed": run.spec["seed"], "n_observed": nv if nv > 0 else np.nan,
                     "n_star": int(n_star), "n_c": float(linear.continuous_mode(P)),
                     "n_asymptotic": float(linear.asymptotic_mode(P)), "sigma_max": float(sig),
                     "t_visible": tv, "n_final": int(diagnostics.lobe_count(r.x[-1], r.y[-1])),
                     "N": run.spec["nodes"], "dt": run.spec["dt"], "eps": run.spec["eps"],
                     **run.base()})
    df = pd.DataFrame(rows).sort_values(["P", "seed"], kind="stable")
    df["n_observed"] = df["n_observed"].astype("Int64")
    return {"mode_selection": df}


def _shape_rows(run, times, extra):
    rows = []
    r = run.result
    used = set()
    for t in times:
        j = run.frame(t, tol=np.inf)
        if j in used:          # a run stopped early (contact, failure): no repeated frames
            continue
        used.add(j)
        for i, s in enumerate(r.s):
            rows.append({**extra, "t": float(r.t[j]), "s": float(s), "x": float(r.x[j, i]),
                         "y": float(r.y[j, i]), **run.base()})
    return rows


def tabulate_zoology(runs, config):
    """shapes_zoology.csv: profiles of the Fig. 3 runs at equally spaced times up to their end."""
    k = config["zoology"]["profiles"]
    thr = config["mode_selection"]["visible_threshold"]
    rows = []
    for run in runs:
        r = run.result
        tv, nv = diagnostics.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        times = np.linspace(0.0, r.t[-1], k)
        rows += _shape_rows(run, times, {"P": run.spec["pressure"],
                                         "n_star": int(linear.most_unstable_mode(run.spec["pressure"])[0]),
                                         "n_observed": nv, "t_visible": tv})
    return {"shapes_zoology": pd.DataFrame(rows)}


def tabulate_experiment(runs, config):
    """experiment.csv and shapes_experiment.csv: the P ≈ 105 ring of Fig. 2 in mm and ms."""
    (run,) = runs
    e = config["experiment"]
    phys = pipeline.experiment_pressure(config)
    r = run.result
    tv, nv = diagnostics.visible_time(r.t, r.x, r.y, r.s,
                                      threshold=config["mode_selection"]["visible_threshold"])
    summary = {k: v for k, v in phys.items() if np.isscalar(v)}
    summary.update(youngs=e["youngs"], density=e["density"], radius=e["radius"],
                   thickness=e["thickness"], section=e["section"], tension=e["tension"],
                   t_end=e["t_end"], t_visible=tv, n_visible=nv,
                   n_final=int(diagnostics.lobe_count(r.x[-1], r.y[-1])),
                   N=run.spec["nodes"], dt=run.spec["dt"], eps=run.spec["eps"], **run.base())
    times = np.linspace(0.0, e["t_end"], e["frames"])
    shapes = pd.DataFrame(_shape_rows(run, times, {"P": run.spec["pressure"]}))
    a_mm, t_ms = 1e3 * e["radius"], 1e3 * phys["t_star"]
    shapes["t_ms"] = shapes["t"] * t_ms
    shapes["x_mm"] = shapes["x"] * a_mm
    shapes["y_mm"] = shapes["y"] * a_mm
    return {"experiment": pd.DataFrame([summary]), "shapes_experiment": shapes}


def tabulate_growth(runs, config):
    """growth_rates.csv: cosh fit of α_num(t) of small seeded runs vs `eq:Sigma`."""
    rows = []
    for run in runs:
        r = run.result
        n, P = run.spec["mode"], run.spec["pressure"]
        alpha = diagnostics.alpha_num(r.x, r.y, r.s, n)
        theory = float(linear.growth_rate(n, P))
        try:
            measured = diagnostics.growth_rate_fit(r.t, alpha)
        except ValueError:
            measured = float("nan")
        rows.append({"n": n, "P": P, "sigma_measured": measured, "sigma_theory": theory,
                     "rel_error": abs(measured - theory) / theory, "N": run.spec["nodes"],
                     "dt": run.spec["dt"], "alpha0": run.spec["alpha0"],
                     "alpha_end": float(alpha[-1]), **run.base()})
    return {"growth_rates": pd.DataFrame(rows).sort_values(["n", "P", "N", "dt"], kind="stable")}


def tabulate_amplitude(runs, config):
    """amplitude.csv: α_num (`eqn:AlphaNum`) vs the amplitude equation (`eq:ampEq`), Fig. 7."""
    rows = []
    for run in runs:
        r = run.result
        n, P = run.spec["mode"], run.spec["pressure"]
        alpha = diagnostics.alpha_num(r.x, r.y, r.s, n)
        a_wna = _alpha_wna(run, r.t)
        base = run.base()
        for t, a, aw in zip(r.t, alpha, a_wna):
            rows.append({"n": n, "P": P, "dP": round(P - (n * n - 1), 10), "t": float(t),
                         "alpha_num": float(a), "alpha_wna": float(aw), **base})
    return {"amplitude": pd.DataFrame(rows)}


def tabulate_area(runs, config):
    """area.csv: ΔA/A(0) of seeded runs vs (n²−1)α²/2 (`eqn:DeltaAPredMSA`), Fig. 8."""
    rows = []
    for run in runs:
        r = run.result
        n, P = run.spec["mode"], run.spec["pressure"]
        alpha = diagnostics.alpha_num(r.x, r.y, r.s, n)
        dA = 1.0 - diagnostics.area(r.x, r.y) / circle_area(run.spec["nodes"])
        law = (n * n - 1) / 2.0 * alpha ** 2
        above = np.nonzero(dA >= 0.01)[0]
        t1 = float(r.t[above[0]]) if above.size else float("nan")
        base = run.base()
        for t, a, d, w in zip(r.t, alpha, dA, law):  # noqa: B007
            rows.append({"n": n, "P": P, "N": int(run.spec["nodes"]), "t": float(t), "alpha": float(a),
                         "dA_over_A_num": float(d),
                         "dA_over_A_wna": float(w), "abs_error": float(abs(d - w)),
                         "t_minus_t1pct": float(t) - t1,
                         "sigma_theory": float(linear.growth_rate(n, P)), **base})
    return {"area": pd.DataFrame(rows)}


def _lambda_run(runs, config):
    n = config["seeded"]["lambda_mode"]
    case = next(c for c in config["seeded"]["modes"] if c["n"] == n)
    return _find_seeded(runs, n, round(case["shape_pressure"], 10)), n, case["shape_pressure"]


def tabulate_lambda(runs, config):
    """lambda.csv: λ(s,t) of the P = 8.7, n = 3 run vs the weakly nonlinear λ (Fig. 9)."""
    run, n, P = _lambda_run(runs, config)
    r = run.result
    rows = []
    for t in config["seeded"]["lambda_times"]:
        j = run.frame(t)
        if j is None:
            continue
        aw = float(_alpha_wna(run, [r.t[j]])[0])
        lam_w = wna.fields(r.s, aw, n, P)["lam"]
        a_num = float(diagnostics.alpha_num(r.x[j], r.y[j], r.s, n))
        for i, s in enumerate(r.s):
            rows.append({"n": n, "P": P, "t": float(r.t[j]), "s": float(s),
                         "lam_num": float(r.lam[j, i]), "lam_wna": float(lam_w[i]),
                         "alpha_num": a_num, "alpha_wna": aw, **run.base()})
    return {"lam": pd.DataFrame(rows)}


def tabulate_shapes(runs, config):
    """shapes_wna.csv: numerical vs weakly nonlinear shapes (`eq:yst`) of Fig. 6."""
    rows = []
    for case in config["seeded"]["modes"]:
        n, P = case["n"], case["shape_pressure"]
        run = _find_seeded(runs, n, round(P, 10))
        r = run.result
        for t in case["shape_times"]:
            j = run.frame(t)
            if j is None:
                continue
            aw = float(_alpha_wna(run, [r.t[j]])[0])
            xw, yw = wna.shape(r.s, aw, n)
            for source, xs, ys in (("numerics", r.x[j], r.y[j]), ("wna", xw, yw)):
                for i, s in enumerate(r.s):
                    rows.append({"n": n, "P": P, "t": float(r.t[j]), "source": source,
                                 "s": float(s), "x": float(xs[i]), "y": float(ys[i]),
                                 "alpha_wna": aw, **run.base()})
    return {"shapes_wna": pd.DataFrame(rows)}


def tabulate_length(runs, config):
    """length_error.csv: |ℓ(t) − 2π|/2π of `eq:elltj` for the runs of Fig. 10."""
    rows = []
    for run in runs:
        r = run.result
        err = diagnostics.length_error(r.x, r.y)
        base = run.base()
        for t, e in zip(r.t, err):
            rows.append({"P": run.spec["pressure"], "N": run.spec["nodes"], "dt": run.spec["dt"],
                         "t": float(t), "rel_length_error": float(e), **base})
    return {"length_error": pd.DataFrame(rows)}


def tabulate_amplitude_equation(runs, config):
    """amplitude_equation.csv: α/α(0) vs σt from the closed form and numerically (Fig. 5)."""
    c = config["amplitude_equation"]
    span = max(wna.period_rescaled(m) for m in c["mu_tilde"] if np.isfinite(wna.period_rescaled(m)))
    tt = np.linspace(0.0, span, c["points"])
    rows = []
    for m in c["mu_tilde"]:
        closed = wna.amplitude_rescaled(tt, m)
        numeric = wna.amplitude_rescaled_numeric(tt, m)
        for t, a, b in zip(tt, closed, numeric):
            rows.append({"mu_tilde": m, "t_tilde": float(t), "alpha_closed": float(a),
                         "alpha_numeric": float(b), "alpha_linear": float(np.cosh(t)),
                         "period": float(wna.period_rescaled(m)),
                         "alpha_max": float(np.sqrt((1 - m) / m))})
    return {"amplitude_equation": pd.DataFrame(rows)}


# --------------------------------------------------------------------------- claims
#: Tolerances are fixed here, with where they come from, and never tuned to pass.
TOL = {
    "length": 1e-12,          # App. A: "remains less than 1e-12 throughout"
    "growth": {2: 0.005, 3: 0.02},  # issue 2: 0.5 % (n = 2) and 2 % (n = 3) at N = 256
    "mode_error": 1,          # §III.A: "for large n ... an error in n of 1"
    "asymptote": 0.05,        # n_c / (P/2)^(1/2) - 1 at the largest P: "very good account"
    "experiment_P": 0.5,      # Fig. 2 caption: "P ≈ 105" (to the integer)
    "experiment_t_star": 0.005,  # Fig. 2 caption: "t* ≈ 0.31 s" (to 2 decimals)
    "amplitude_n2": 0.10,     # §III.C "captures quantitatively" read as within 10 % of the peak
    "area_law": 0.10,         # Fig. 8a: "good agreement ... for early times" (alpha <= 0.05)
    "area_alpha_early": 0.05,  # what "early" means in the two area claims
    "area_slope": 0.5,        # Fig. 8c: "most likely alpha^4": slope 4 +- 0.5
    "area_growth": 0.05,      # Fig. 8b: growth rate 2 sigma within 5 %
    "lambda": 0.10,           # Fig. 9: "agree well ... particularly at early times"
    "lambda_t_early": 1.0,    # "early": t <= 1, i.e. sigma t <= 2.2 at P = 8.7 (all instants in the note)
    "area_c2_ratio": (0.625, 1.5),  # c2(N_coarse)/c2(N) within these factors of (N/N_coarse)^2 (2.5-6 for 2x)
    "closed_form": 1e-8,      # issue 3: closed form = numerical solution of eq:ampEq2 to 1e-8
}


def _claim(claim, source, expected, measured, tolerance, holds, note=""):
    return {"claim": claim, "source": source, "expected": expected,
            "measured": measured, "tolerance": tolerance, "holds": bool(holds), "note": note}


def _statuses(df):
    counts = df.drop_duplicates("run")["status"].value_counts()
    return ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()))


def _claims_length(tables, config):
    df = tables["length_error"]
    worst = df["rel_length_error"].max()
    bad = df[df["status"] == "failed"]["run"].unique()
    note = f"{df['run'].nunique()} runs ({_statuses(df)}), every saved step"
    if len(bad):
        note += f"; failed runs: {len(bad)}"
    return [_claim("ring length is conserved: |l - 2pi|/2pi < 1e-12 throughout",
                   "App. A, Fig. 10, eq:elltj", "< 1e-12", f"{worst:.3g}", TOL["length"],
                   worst < TOL["length"] and not len(bad), note)]


def _claims_growth(tables, config):
    df = tables["growth_rates"]
    out = []
    for (n, P), g in df.groupby(["n", "P"]):
        best = g.sort_values(["N", "dt"], ascending=[False, True]).iloc[0]
        tol = TOL["growth"].get(int(n), max(TOL["growth"].values()))
        ok = best["status"] != "failed" and best["rel_error"] <= tol
        trend = ", ".join(f"N={int(r.N)}: {r.rel_error:.2e}" for r in g.itertuples())
        out.append(_claim(f"linear growth rate of mode {int(n)} at P = {P:g}",
                          "eq:Sigma", f"sigma = {best['sigma_theory']:.5g}",
                          f"{best['sigma_measured']:.5g} (rel. error {best['rel_error']:.2e})",
                          tol, ok, f"N = {int(best['N'])}, dt = {best['dt']:g}, {best['status']}; "
                          f"rel. error by N: {trend}"))
    return out


def majority(values):
    """(value, count) of a strict majority (more than half) of ``values``, else (None, count)."""
    from collections import Counter

    if not len(values):
        return None, 0
    value, count = Counter(values).most_common(1)[0]
    return (value if 2 * count > len(values) else None), count


def _claims_modes(tables, config):
    df = tables["mode_selection"]
    seen = df.dropna(subset=["n_observed"])
    unseen = len(df) - len(seen)
    err = (seen["n_observed"].astype(float) - seen["n_star"]).abs()
    off = seen[err > TOL["mode_error"]]
    offs = "; ".join(f"P={r.P:g} seed {int(r.seed)}: {int(r.n_observed)} vs {int(r.n_star)}"
                     for r in off.itertuples())
    out = [_claim("the observed mode is the most unstable integer mode n* of eq:Sigma, within 1, "
                  "in every noise run (every P, every seed)",
                  "Fig. 4, §III.A", "|n_obs - n*| <= 1 for every run",
                  f"max |n_obs - n*| = {err.max():.0f}; exact in {int((err == 0).sum())}/{len(seen)}",
                  TOL["mode_error"], len(seen) > 0 and err.max() <= TOL["mode_error"] and unseen == 0,
                  f"{len(df)} runs ({_statuses(df)}); {unseen} never became visible"
                  + (f"; off by more than 1: {offs}" if offs else ""))]
    med = seen.groupby("P").agg(n=("n_observed", "median"), tv=("t_visible", "median"))
    drops = int((np.diff(med["n"].to_numpy(float)) < 0).sum())
    out.append(_claim("the observed mode number increases with P", "Fig. 3 caption (i)",
                      "median n_obs non-decreasing in P", f"{drops} decreases over {len(med)} pressures",
                      0, drops == 0 and len(med) > 1, "median over seeds"))
    rises = int((np.diff(med["tv"].to_numpy(float)) >= 0).sum())
    out.append(_claim("the instability develops faster for larger P", "Fig. 3 caption (ii)",
                      "median t_visible decreasing in P", f"{rises} non-decreases over {len(med)} pressures",
                      0, rises == 0 and len(med) > 1,
                      f"visible = max radial deviation >= {config['mode_selection']['visible_threshold']}"))
    at32 = seen[np.isclose(seen["P"], 32.0)]
    if len(at32):
        vals = [int(v) for v in at32["n_observed"]]
        top, count = majority(vals)
        measured = (f"n = {top} in {count} of {len(vals)} seeds" if top is not None
                    else f"no majority: {'/'.join(str(v) for v in sorted(vals))}")
        out.append(_claim("from noise at P = 32 the ring forms mode 4 (= n*), in a strict majority of seeds",
                          "Fig. 3, Fig. 4; issue 2", "n = 4", measured, 0, top == 4,
                          f"seeds {list(at32['seed'].astype(int))} give {vals}; "
                          + _statuses(df[np.isclose(df['P'], 32.0)])))
    P = float(df["P"].max())
    ratio = float(linear.continuous_mode(P) / linear.asymptotic_mode(P)) - 1.0
    out.append(_claim("for P >> 1, n_c of eq:ModeSelection tends to (P/2)^(1/2)",
                      "eq:ModeSelection, Fig. 4", f"n_c/(P/2)^(1/2) -> 1 (P = {P:g})",
                      f"{ratio:+.4f}", TOL["asymptote"], abs(ratio) <= TOL["asymptote"],
                      f"n_c = {float(linear.continuous_mode(P)):.4f}, (P/2)^(1/2) = {math.sqrt(P / 2):.4f}"))
    return out


def _claims_experiment(tables, config):
    e = tables["experiment"].iloc[0]
    out = [_claim("the experiment of Fig. 2 has P ≈ 105", "Fig. 2 caption, eqn:Pdefn", "105",
                  f"{e['P']:.2f}", TOL["experiment_P"], abs(e["P"] - 105) <= TOL["experiment_P"],
                  "square section, line load gamma; a circular section would give P ≈ 110"),
           _claim("the experiment of Fig. 2 has t* ≈ 0.31 s", "Fig. 2 caption", "0.31 s",
                  f"{e['t_star']:.4f} s", TOL["experiment_t_star"],
                  abs(e["t_star"] - 0.31) <= TOL["experiment_t_star"], "rho = 1000 kg/m^3")]
    n_star = int(e["n_star"])
    n_vis = int(e["n_visible"])
    note = (f"{e['status']}; lobes counted at first visibility t = {e['t_visible']:.3g}"
            if n_vis > 0 else f"{e['status']}; not visible by t/t* = {e['t_end']:g}: lobes at the last frame")
    n_obs = n_vis if n_vis > 0 else int(e["n_final"])
    ms = tables.get("mode_selection")
    if ms is not None and len(ms):
        near = ms[np.isclose(ms["P"], round(float(e["P"])), atol=0.5)]
        if len(near):
            note += (f"; the same noise seed is Fig. 4's P = {near['P'].iloc[0]:g} seed 0; "
                     "Fig. 4's seeds there give " + ", ".join(
                         f"{int(r.seed)}: {int(r.n_observed) if r.n_observed == r.n_observed else '-'}"
                         for r in near.itertuples()))
    out.append(_claim("the simulated P ≈ 105 ring buckles into n*(105) = 7 lobes (±1)",
                      "Fig. 2, Fig. 4", f"n = {n_star}", f"n = {n_obs}", TOL["mode_error"],
                      abs(n_obs - n_star) <= TOL["mode_error"] and e["status"] != "failed", note))
    return out


def _amplitude_error(g):
    """Max |α_num − α_wna| up to the first maximum of α_wna, relative to that maximum."""
    g = g.sort_values("t")
    k = int(np.argmax(g["alpha_wna"].to_numpy()))
    w = g.iloc[: k + 1]
    peak = float(g["alpha_wna"].iloc[k])
    return float((w["alpha_num"] - w["alpha_wna"]).abs().max() / peak), float(g["t"].iloc[k]), \
        k == len(g) - 1


def _claims_amplitude(tables, config):
    df = tables["amplitude"]
    errs = {}
    notes = {}
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            g = df[(df["n"] == n) & np.isclose(df["dP"], dp)]
            if len(g) == 0:
                continue
            e, tpk, truncated = _amplitude_error(g)
            errs.setdefault(n, []).append(e)
            notes.setdefault(n, []).append(f"dP={dp:g}: {e:.3f}{' (run ended before the peak)' if truncated else ''}"
                                           f" [{g['status'].iloc[0]}]")
    out = []
    if 2 in errs:
        worst = max(errs[2])
        out.append(_claim("the amplitude equation captures alpha(t) of mode 2 quantitatively",
                          "Fig. 7a, §III.C", "max |alpha_num - alpha_wna| / max alpha_wna up to the "
                          "first peak <= 0.1", f"{worst:.3f}", TOL["amplitude_n2"],
                          worst <= TOL["amplitude_n2"], "; ".join(notes[2])))
    if 2 in errs and 3 in errs:
        e2, e3 = max(errs[2]), max(errs[3])
        per = ", ".join(f"{a:.3f} vs {b:.3f}" for a, b in zip(errs[3], errs[2]))
        out.append(_claim("the amplitude equation is only qualitative for mode 3 (worse than mode 2)",
                          "Fig. 7b, §III.C", "error(n=3) > error(n=2), worst case over dP",
                          f"{e3:.3f} vs {e2:.3f}", 0, e3 > e2,
                          "; ".join(notes[3]) + f"; per dP (n=3 vs n=2): {per}"))
    return out


def _area_cases(config):
    return [(c["n"], c["shape_pressure"]) for c in config["seeded"]["modes"]]


def area_error_fit(g, lo, hi):
    """Fit the signed area-law error e(alpha) = dA/A_num - (n^2-1) alpha^2 / 2 on lo <= alpha <= hi.

    Returns ``(c2, slope, raw_slope, samples)``: c2 of the least-squares fit
    e = c2 alpha^2 + c4 alpha^4 + c6 alpha^6 (the continuum law is exact at
    O(alpha^2), so c2 is discretisation error), the log-log slope of
    |e - c2 alpha^2|, and the raw log-log slope of |e|.
    """
    f = g[(g["alpha"] >= lo) & (g["alpha"] <= hi)]
    a = f["alpha"].to_numpy(float)
    e = (f["dA_over_A_num"] - f["dA_over_A_wna"]).to_numpy(float)
    if a.size < 4:
        return float("nan"), float("nan"), float("nan"), int(a.size)
    coef = np.linalg.lstsq(np.column_stack([a**2, a**4, a**6]), e, rcond=None)[0]
    r = np.abs(e - coef[0] * a**2)
    keep = r > 0
    slope = float(np.polyfit(np.log(a[keep]), np.log(r[keep]), 1)[0])
    nz = np.abs(e) > 0
    raw = float(np.polyfit(np.log(a[nz]), np.log(np.abs(e[nz])), 1)[0])
    return float(coef[0]), slope, raw, int(a.size)


def _claims_area(tables, config):
    all_n = tables["area"]
    n_main = int(config["resolution"]["nodes"])
    df = all_n[all_n["N"] == n_main] if "N" in all_n else all_n
    out = []
    early = TOL["area_alpha_early"]
    amax = config["seeded"]["area_alpha_max"]
    for n, P in _area_cases(config):
        g = df[(df["n"] == n) & np.isclose(df["P"], P)].sort_values("t")
        if not len(g):
            continue
        status = g["status"].iloc[0]
        # only the growing phase: up to the first maximum of alpha
        g = g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]
        e = g[g["alpha"] <= early]
        rel = float(((e["dA_over_A_num"] - e["dA_over_A_wna"]).abs() / e["dA_over_A_wna"]).max())
        out.append(_claim(f"area change follows (n^2-1) alpha^2 / 2 at early times (n = {n}, P = {P:g})",
                          "eqn:DeltaAPredMSA, Fig. 8a", f"relative deviation <= {TOL['area_law']} for alpha <= {early}",
                          f"{rel:.3g}", TOL["area_law"], rel <= TOL["area_law"],
                          f"{status}; A(0) = area of the regular N-gon"))
        lo = 2 * config["seeded"]["alpha0"]
        c2, slope, raw, m = area_error_fit(g, lo, amax)
        checks = []
        coarse = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P)] if "N" in all_n else all_n.iloc[:0]
        coarse = coarse[coarse["N"] != n_main] if len(coarse) else coarse
        for N in sorted(set(coarse["N"])) if len(coarse) else []:
            h = coarse[coarse["N"] == N].sort_values("t")
            h = h.iloc[: int(np.argmax(h["alpha"].to_numpy())) + 1]
            c2_N = area_error_fit(h, lo, amax)[0]
            expected = (n_main / N) ** 2
            ratio = c2_N / c2 if c2 != 0 else float("inf")
            lo_r, hi_r = TOL["area_c2_ratio"]
            checks.append((N, c2_N, ratio, expected, lo_r * expected <= ratio <= hi_r * expected))
        disc_ok = bool(checks) and all(c[-1] for c in checks)
        ok = abs(slope - 4) <= TOL["area_slope"] and disc_ok
        note = (f"{status}; fit over {lo:g} <= alpha <= {amax:g}, {m} samples; signed error fitted as "
                f"c2 alpha^2 + c4 alpha^4 + c6 alpha^6 with c2 = {c2:.3g} at N = {n_main} "
                f"({c2 / ((n * n - 1) / 2):.2e} of the law's coefficient); slope of |error - c2 alpha^2|; "
                f"raw slope of |error| {raw:.2f} (biased by the sign change of c2 alpha^2 + c4 alpha^4)")
        note += "".join(f"; c2 at N = {N}: {c:.3g}, ratio {r:.2f} (N^-2 predicts {x:.2f}: {'ok' if k else 'NOT'})"
                        for N, c, r, x, k in checks) if checks else "; no coarser run to show c2 -> 0 as N^-2"
        out.append(_claim(f"the error of the area law is O(alpha^4) (n = {n}, P = {P:g})",
                          "Fig. 8c", "slope 4 of the alpha-dependent error; its alpha^2 part falls as N^-2",
                          f"{slope:.2f}", TOL["area_slope"], ok, note))
        sig = float(g["sigma_theory"].iloc[0])
        w = g[(g["alpha"] <= early) & (g["dA_over_A_num"] > 0)]
        try:
            fit = diagnostics.growth_rate_fit(w["t"].to_numpy(), np.sqrt(w["dA_over_A_num"].to_numpy()))
            rel_s = abs(fit - sig) / sig
        except ValueError:
            fit, rel_s = float("nan"), float("nan")
        out.append(_claim(f"area change grows as exp(2 sigma t) at early times (n = {n}, P = {P:g})",
                          "Fig. 8b", f"2 sigma = {2 * sig:.4g}", f"{2 * fit:.4g} (rel. {rel_s:.2e})",
                          TOL["area_growth"], rel_s <= TOL["area_growth"],
                          f"{status}; cosh fit of (dA/A)^(1/2) for alpha <= {early}"))
    return out


def _n_peaks(values):
    """Number of local maxima of a periodic signal with prominence >= 2 % of its range."""
    from scipy.signal import find_peaks
    v = np.asarray(values, float)
    m = len(v)
    tiled = np.concatenate([v, v, v])
    peaks, _ = find_peaks(tiled, prominence=0.02 * np.ptp(v))
    return int(((peaks >= m) & (peaks < 2 * m)).sum())


def _claims_lambda(tables, config):
    df = tables["lam"]
    if not len(df):
        return []
    n = int(df["n"].iloc[0])
    P = float(df["P"].iloc[0])
    status = df["status"].iloc[0]
    lam0 = -P - 1
    every = {float(t): float(np.linalg.norm(g["lam_num"] - g["lam_wna"]) / np.linalg.norm(g["lam_wna"] - lam0))
             for t, g in df.groupby("t")}
    errs = [v for t, v in every.items() if t <= TOL["lambda_t_early"] + 1e-9]
    worst = max(errs) if errs else float("nan")
    out = [_claim(f"lambda(s,t) agrees with the weakly nonlinear prediction at early times (P = {P:g})",
                  "Fig. 9", f"relative L2 error of lambda - lambda_0 <= 0.1 for t <= {TOL['lambda_t_early']:g}",
                  f"{worst:.3f}", TOL["lambda"], worst <= TOL["lambda"],
                  f"{status}; {len(errs)} instants; error at every instant: "
                  + ", ".join(f"t={t:g}: {v:.3f}" for t, v in every.items()))]
    counts = {float(t): _n_peaks(g.sort_values("s")["lam_num"]) for t, g in df.groupby("t")}
    counts_w = {float(t): _n_peaks(g.sort_values("s")["lam_wna"]) for t, g in df.groupby("t")}
    most = max(counts.values())
    out.append(_claim(f"the crests of lambda split at t = O(1) (P = {P:g}, n = {n})", "Fig. 9, §III.D",
                      f"more than n = {n} maxima (up to 2n = {2 * n})", f"{most} maxima",
                      0, most > n,
                      "numerics " + ", ".join(f"t={t:g}: {c}" for t, c in counts.items())
                      + "; WNA " + ", ".join(f"t={t:g}: {c}" for t, c in counts_w.items())))
    return out


def _claims_closed_form(tables, config):
    df = tables["amplitude_equation"]
    rel = float(((df["alpha_closed"] - df["alpha_numeric"]).abs() / df["alpha_numeric"].abs()).max())
    return [_claim("the closed form of the amplitude equation solves eq:ampEq2",
                   "eqn:EllipticIntegrals, Fig. 5", "max relative difference <= 1e-8 over a period",
                   f"{rel:.2e}", TOL["closed_form"], rel <= TOL["closed_form"],
                   "real (Jacobi dn) form of the printed formula, ringbuckle.wna.amplitude_rescaled")]


CLAIM_BUILDERS = (_claims_length, _claims_growth, _claims_modes, _claims_experiment,
                  _claims_amplitude, _claims_area, _claims_lambda, _claims_closed_form)


def tabulate_claims(tables, config):
    """claims.csv: every quantitative claim of the paper, measured, with its tolerance."""
    rows = []
    for build in CLAIM_BUILDERS:
        try:
            rows += build(tables, config)
        except Exception as exc:  # a claim that cannot be evaluated is a claim that does not hold
            rows.append(_claim(build.__name__.replace("_claims_", ""), "-", "-", "not evaluated", "-",
                               False, f"{type(exc).__name__}: {exc}"))
    df = pd.DataFrame(rows)
    return {"claims": df, "claims_md": claims_markdown(df)}


def claims_markdown(df) -> str:
    """The claims table as Markdown, for the README."""
    lines = ["| claim | source | expected | measured | tolerance | holds | note |",
             "|---|---|---|---|---|---|---|"]
    for r in df.itertuples():
        cells = [r.claim, r.source, r.expected, r.measured, r.tolerance,
                 "yes" if r.holds else "**no**", r.note]
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    held = int(df["holds"].sum())
    lines.append("")
    lines.append(f"{held} of {len(df)} claims hold.")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- provenance
def write_provenance(runs, config, tables):
    """provenance.json: config and its hash, code version, per-run status and cost, table hashes."""
    import hashlib

    import scipy
    import snakemake

    prov = {"config_hash": pipeline.config_hash(config), **io.provenance(),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "pandas": pd.__version__, "snakemake": getattr(snakemake, "__version__", "unknown"),
            "platform": platform.platform(), "config": config, "runs": {}, "tables": {}}
    for run in runs:
        m = run.result.meta
        prov["runs"][run.rid] = {
            "status": m.get("status"), "message": m.get("message"), "contact_time": m.get("contact_time"),
            "t_reached": m.get("t_reached"), "wall_time": m.get("wall_time"), "newton": m.get("newton"),
            "package_version": m.get("package_version"), "git_commit": m.get("git_commit"),
            "params": m.get("params")}
    for path in tables:
        prov["tables"][Path(path).name] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    counts = {}
    for r in prov["runs"].values():
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    prov["run_statuses"] = counts
    return json.dumps(prov, indent=1, sort_keys=True, default=str) + "\n"


# --------------------------------------------------------------------------- driver
#: tables written with every digit (claims are measured from them at that precision)
EXACT_TABLES = ("amplitude_equation",)


def write_table(df: pd.DataFrame, path, exact: bool = False) -> None:
    """Write a tidy table atomically (fixed float format, so reruns are bit-identical)."""
    io.write_text_atomic(path, df.to_csv(index=False, float_format="%.17g" if exact else FLOAT_FORMAT,
                                         lineterminator="\n"))
    os.chmod(path, 0o644)  # atomic_write's temporary file is 0600


def run_rule(rule, inputs, outputs, specs, config):
    """Entry point of ``workflow/scripts/tabulate.py``: compute and write a rule's outputs."""
    print(f"analysis: {rule} ({len(specs)} runs)", file=sys.stderr)
    if rule == "tabulate_claims":
        tables = {k: pd.read_csv(v) for k, v in inputs.items()}
        result = tabulate_claims(tables, config)
    elif rule == "write_provenance":
        runs = _load(specs, _as_list(inputs["runs"]))
        io.write_text_atomic(outputs["provenance"],
                             write_provenance(runs, config, _as_list(inputs["tables"])))
        os.chmod(outputs["provenance"], 0o644)
        return
    else:
        runs = _load(specs, _as_list(inputs.get("runs", [])))
        bad = [r.rid for r in runs if r.status == "failed"]
        if bad:
            print(f"analysis: {len(bad)} failed run(s) kept with status 'failed': {bad}", file=sys.stderr)
        result = globals()[rule](runs, config)
    for key, path in outputs.items():
        value = result[key]
        if isinstance(value, str):
            io.write_text_atomic(path, value)
            os.chmod(path, 0o644)
        else:
            write_table(value, path, exact=key in EXACT_TABLES)
        print(f"analysis: wrote {path}", file=sys.stderr)
