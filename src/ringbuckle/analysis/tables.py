"""Table builders: run files -> the tidy tables of ``results/``.

One function per ``tabulate_*`` rule of the workflow (same name, registered in
:data:`TABLE_BUILDERS`), each taking the loaded runs of its group
(:class:`~ringbuckle.analysis.runs.Run`) and the validated config and returning
DataFrames (one row per observation).

Every table carries a ``status`` column (``completed``, ``contact``,
``failed``): a run that stopped at self-contact or failed is reported, never
dropped (the pipeline's status policy, :mod:`ringbuckle.pipeline.execute`).
Tables hold no wall times or dates, so the same config gives bit-identical
tables; those go to ``provenance.json``.

Measurements come from :mod:`ringbuckle.analysis.measure` (area: :mod:`ringbuckle.model.energy`), theory from
:mod:`ringbuckle.theory.linear` and :mod:`ringbuckle.theory.wna`.
"""

from __future__ import annotations


import numpy as np
import pandas as pd

from ..model.energy import polygon_area, regular_polygon_area
from ..theory import linear, units, wna
from . import measure
from .runs import alpha_wna, find_seeded, num


def tabulate_runs(runs, config):
    """runs.csv: every run of the plan, its parameters, status and Newton cost."""
    rows = []
    for run in runs:
        meta = run.result.meta
        newton = meta.get("newton") or {}
        row = {"run": run.rid, **{k: v for k, v in run.spec.items() if not isinstance(v, dict)}}
        row.update(status=run.status, message=meta.get("message") or "",
                   contact_time=num(meta.get("contact_time")), t_last=float(run.t[-1]),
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
        tv, nv = measure.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        # growth of the observed mode (cosh fit) up to 1/4 of the visible amplitude, where the
        # mode is still linear (the fit returns eq:Sigma's rate within 1-2 % on the paper's runs)
        growth = (measure.mode_growth_rate(r.t, r.x, r.y, nv, thr / 4) if nv > 0
                  else float("nan"))
        growth_star = measure.fastest_mode_growth(r.t, r.x, r.y, int(n_star), thr / 4)
        rows.append({"P": P, "seed": run.spec["seed"], "n_observed": nv if nv > 0 else np.nan,
                     "n_star": int(n_star), "n_c": float(linear.continuous_mode(P)),
                     "n_asymptotic": float(linear.asymptotic_mode(P)), "sigma_max": float(sig),
                     "sigma_observed_mode": float(linear.growth_rate(nv, P)) if nv > 0 else np.nan,
                     "sigma_measured": growth, "sigma_n_star_measured": growth_star, "t_visible": tv, "n_final": int(measure.lobe_count(r.x[-1], r.y[-1])),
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
        tv, nv = measure.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        times = np.linspace(0.0, r.t[-1], k)
        rows += _shape_rows(run, times, {"P": run.spec["pressure"],
                                         "n_star": int(linear.most_unstable_mode(run.spec["pressure"])[0]),
                                         "n_observed": nv, "t_visible": tv})
    return {"shapes_zoology": pd.DataFrame(rows)}


def tabulate_experiment(runs, config):
    """experiment.csv and shapes_experiment.csv: the P ≈ 105 ring of Fig. 2 in mm and ms."""
    (run,) = runs
    e = config["experiment"]
    phys = units.experiment_parameters(config["experiment"])
    r = run.result
    tv, nv = measure.visible_time(r.t, r.x, r.y, r.s,
                                      threshold=config["mode_selection"]["visible_threshold"])
    summary = {k: v for k, v in phys.items() if np.isscalar(v)}
    summary.update(youngs=e["youngs"], density=e["density"], radius=e["radius"],
                   thickness=e["thickness"], section=e["section"], tension=e["tension"],
                   t_end=e["t_end"], t_visible=tv, n_visible=nv,
                   n_final=int(measure.lobe_count(r.x[-1], r.y[-1])),
                   N=run.spec["nodes"], dt=run.spec["dt"], eps=run.spec["eps"], **run.base())
    times = np.linspace(0.0, e["t_end"], e["frames"])
    shapes = pd.DataFrame(_shape_rows(run, times, {"P": run.spec["pressure"]}))
    a_mm, t_ms = 1e3 * e["radius"], 1e3 * phys["t_star"]
    shapes["t_ms"] = shapes["t"] * t_ms
    shapes["x_mm"] = shapes["x"] * a_mm
    shapes["y_mm"] = shapes["y"] * a_mm
    return {"experiment": pd.DataFrame([summary]), "shapes_experiment": shapes}


def tabulate_growth(runs, config):
    """growth_rates.csv: cosh fit of αnum(t) of small seeded runs vs `eq:Sigma`, and of ΔA/A(0) (Fig. 8b)."""
    rows = []
    for run in runs:
        r = run.result
        n, P = run.spec["mode"], run.spec["pressure"]
        alpha = measure.alpha_num(r.x, r.y, r.s, n)
        theory = float(linear.growth_rate(n, P))
        try:
            measured = measure.growth_rate_fit(r.t, alpha)
        except ValueError:
            measured = float("nan")
        area_rate, area_samples = measure.area_growth_rate(r.t, r.x, r.y, alpha, int(run.spec["nodes"]))
        rows.append({"n": n, "P": P, "sigma_measured": measured, "sigma_theory": theory,
                     "rel_error": abs(measured - theory) / theory, "N": run.spec["nodes"],
                     "dt": run.spec["dt"], "alpha0": run.spec["alpha0"],
                     "alpha_end": float(alpha[-1]), "area_rate_measured": area_rate,
                     "area_alpha_max": measure.AREA_ALPHA_MAX, "area_samples": area_samples, **run.base()})
    return {"growth_rates": pd.DataFrame(rows).sort_values(["n", "P", "N", "dt"], kind="stable")}


def tabulate_amplitude(runs, config):
    """amplitude.csv: α_num (`eqn:AlphaNum`) vs the amplitude equation (`eq:ampEq`), Fig. 7."""
    rows = []
    for run in runs:
        r = run.result
        n, P = run.spec["mode"], run.spec["pressure"]
        alpha = measure.alpha_num(r.x, r.y, r.s, n)
        a_wna = alpha_wna(run, r.t)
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
        alpha = measure.alpha_num(r.x, r.y, r.s, n)
        dA = 1.0 - polygon_area(r.x, r.y) / regular_polygon_area(run.spec["nodes"])
        radius = measure.mean_radius(r.x, r.y)  # u2 uniform: shrinkage ~ alpha^2 (eq:U2)
        law = (n * n - 1) / 2.0 * alpha ** 2
        above = np.nonzero(dA >= 0.01)[0]
        t1 = float(r.t[above[0]]) if above.size else float("nan")
        base = run.base()
        for t, a, d, w, rad in zip(r.t, alpha, dA, law, radius):  # noqa: B007
            rows.append({"n": n, "P": P, "N": int(run.spec["nodes"]), "t": float(t), "alpha": float(a),
                         "dA_over_A_num": float(d), "mean_radius": float(rad),
                         "dA_over_A_wna": float(w), "abs_error": float(abs(d - w)),
                         "t_minus_t1pct": float(t) - t1,
                         "sigma_theory": float(linear.growth_rate(n, P)), **base})
    return {"area": pd.DataFrame(rows)}


def _lambda_run(runs, config):
    n = config["seeded"]["lambda_mode"]
    case = next(c for c in config["seeded"]["modes"] if c["n"] == n)
    return find_seeded(runs, n, round(case["shape_pressure"], 10)), n, case["shape_pressure"]


def tabulate_lambda(runs, config):
    """lambda.csv: λ(s,t) of the P = 8.7, n = 3 run vs the weakly nonlinear λ (Fig. 9)."""
    run, n, P = _lambda_run(runs, config)
    r = run.result
    rows = []
    for t in config["seeded"]["lambda_times"]:
        j = run.frame(t)
        if j is None:
            continue
        aw = float(alpha_wna(run, [r.t[j]])[0])
        lam_w = wna.fields(r.s, aw, n, P)["lam"]
        a_num = float(measure.alpha_num(r.x[j], r.y[j], r.s, n))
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
        run = find_seeded(runs, n, round(P, 10))
        r = run.result
        for t in case["shape_times"]:
            j = run.frame(t)
            if j is None:
                continue
            aw = float(alpha_wna(run, [r.t[j]])[0])
            xw, yw = wna.shape(r.s, aw, n)
            for source, xs, ys in (("numerics", r.x[j], r.y[j]), ("wna", xw, yw)):
                for i, s in enumerate(r.s):
                    rows.append({"n": n, "P": P, "t": float(r.t[j]), "source": source,
                                 "s": float(s), "x": float(xs[i]), "y": float(ys[i]),
                                 "alpha_wna": aw, **run.base()})
    return {"shapes_wna": pd.DataFrame(rows)}


def tabulate_length(runs, config):
    """length_error.csv: |ℓ(t) − 2π|/2π of `eq:elltj` for the runs of Fig. 10.

    ``panel`` says which panel of Fig. 10 draws the run: the group lists the
    ``length.pressures`` runs (panel a) first, then the ``length.resolutions`` runs
    (panel b); a run in both (the same spec twice) is written once with ``panel`` "ab".
    Fig. 10 selects by ``run`` and ``panel``, never by (P, N, dt), which two runs can share.
    """
    n_a = len(config["length"]["pressures"])
    panels = {}
    for i, run in enumerate(runs):
        panels[run.rid] = panels.get(run.rid, "") + ("a" if i < n_a else "b")
    rows = []
    seen = set()
    for run in runs:
        if run.rid in seen:
            continue
        seen.add(run.rid)
        r = run.result
        err = measure.length_error(r.x, r.y)
        base = run.base()
        for t, e in zip(r.t, err):
            rows.append({"P": run.spec["pressure"], "N": run.spec["nodes"], "dt": run.spec["dt"],
                         "panel": "".join(sorted(set(panels[run.rid]))),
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


#: rule name -> builder (the workflow's ``tabulate_*`` rules)
TABLE_BUILDERS = {name: obj for name, obj in list(globals().items())
                  if name.startswith("tabulate_") and callable(obj)}

