"""From a validated pipeline config to the list of runs.

The Snakemake workflow (``Snakefile``, ``workflow/rules/*.smk``) stays thin: it
asks this module which runs a config implies (:func:`plan`) and calls
:func:`ringbuckle.pipeline.execute.simulate` for each.

Runs are identified by their parameters (:func:`run_id`), so that two figures
asking for the same simulation share one file: the P = 8, 32, 128 runs of
Fig. 10 are the Fig. 3 runs, the P = 3.5 seeded run of Fig. 6 is the
ΔP = 0.5 run of Fig. 7, and so on.
"""

from __future__ import annotations

import math

from ..theory import linear, units
from .config import check_finite, check_keys
from .jobs import batches, job_runtime_minutes, run_cost
from .specs import SPEC_KEYS, check_runs, noise_scheme, run_id, simulate_argv, with_scheme

__all__ = ["SPEC_KEYS", "run_id", "simulate_argv", "plan", "check_config", "all_runs", "batches",
           "job_runtime_minutes", "run_cost"]


def _spec(cfg, *, init, pressure, nodes, dt, t_end, save_every, eps=None, seed=None,
          mode=None, alpha0=None, ramp_time=0.0, scheme="bdf2", fixed_dt=False, noise_nodes=None,
          perturb=None):
    """A run specification. With ``solver.stepping: adaptive`` it gets ``rtol =
    solver.rtol[init]`` (error-controlled steps, ``dt`` the first one) unless
    ``fixed_dt`` (the studies of the time step itself: Fig. 10's (N, dt) pairs, the
    time schemes of Fig. 11). A noise run that saves a frame every ``dt`` (the
    coarsening, loading-rate and high-P ensemble runs) takes its steps past the
    frames, which are interpolated (``dense``), under ``solver.dense_output``, its
    steps at most ``solver.dense_dt_max`` times ``dt``; without it, and for the
    seeded runs that save every step (the verification's), fixed steps."""
    spec = {
        "init": init, "pressure": float(pressure), "nodes": int(nodes), "dt": float(dt),
        "t_end": float(t_end), "eps": None, "seed": None, "mode": None, "alpha0": None,
        "save_every": int(max(1, save_every)), "start": cfg["solver"]["start"],
        "ramp_time": float(ramp_time), "scheme": scheme,
    }
    if init == "noise":
        spec.update(eps=float(eps), seed=int(seed))
        # the noise drawn on noise_nodes nodes and resampled to N (initial.noise_radius); only
        # when it differs from N, where it is the noise of eq:Init_Conditions as printed
        if noise_nodes is not None and int(noise_nodes) != int(nodes):
            spec["noise_nodes"] = int(noise_nodes)
    else:
        spec.update(mode=int(mode), alpha0=float(alpha0))
    if perturb:              # explicit seeds [[n, a], ...] on top of the start; only when given
        spec["perturb"] = [[int(n), float(a)] for n, a in perturb]
    # only then: fixed-step specs are unchanged. A run that saves every step would land on every
    # frame: error control only adds cost, unless its frames are interpolated (dense output)
    if adaptive(cfg) and not fixed_dt:
        if spec["save_every"] > 1:
            spec["rtol"] = float(cfg["solver"]["rtol"][init])
        elif init == "noise" and cfg["solver"].get("dense_output", True):
            # the cap: the contact and the crests are made of modes above the error norm's
            # cutoff, which the controller does not see (docs/solver.md, dense output)
            spec.update(rtol=float(cfg["solver"]["rtol"][init]), dense=True,
                        dt_max=float(cfg["solver"].get("dense_dt_max", 2.0)) * float(dt))
    return spec


def adaptive(cfg) -> bool:
    """True if ``solver.stepping`` is ``adaptive`` (error-controlled steps wherever dt is not the study)."""
    return cfg["solver"].get("stepping", "fixed") == "adaptive"


def noise_spec(cfg, pressure, seed, *, sigma_t_end, snapshots, nodes=None, dt=None,
               t_end=None, save_every=None, fixed_dt=False, noise_nodes=None, eps=None):
    """A run from the noisy circle `eq:Init_Conditions`.

    Unless ``t_end`` is given, it runs to ``sigma_t_end / sigma_max(P)`` (a fixed
    number of linear growth times, so every pressure reaches the same stage;
    self-contact usually stops it earlier), saving about ``snapshots`` frames
    (or every ``save_every``-th step if given). ``noise_nodes``: the noise is drawn on
    that many nodes and resampled to ``nodes`` (:func:`ringbuckle.model.initial.noise_radius`).
    """
    nodes = nodes or cfg["resolution"]["nodes"]
    dt = dt or cfg["resolution"]["dt"]
    if t_end is None:
        t_end = linear.growth_time(sigma_t_end, max(linear.sigma_max(pressure), 1e-12))
    steps = max(1, int(round(t_end / dt)))
    return _spec(cfg, init="noise", pressure=pressure, nodes=nodes, dt=dt, t_end=t_end,
                 save_every=steps // snapshots if save_every is None else save_every,
                 eps=cfg["noise"]["eps"] if eps is None else float(eps), seed=seed, fixed_dt=fixed_dt,
                 noise_nodes=noise_nodes)


def mode_spec(cfg, pressure, n, alpha0, t_end, save_every, nodes=None, dt=None, scheme="bdf2",
              fixed_dt=False, perturb=None):
    """A run seeded with the weakly nonlinear shape of mode n, `eqn:WNA_IC` (plus the explicit
    modes ``perturb = [(m, a), ...]``, :func:`ringbuckle.model.initial.mode_displacement`)."""
    return _spec(cfg, init="mode", pressure=pressure, nodes=nodes or cfg["resolution"]["nodes"],
                 dt=dt or cfg["resolution"]["dt"], t_end=t_end, save_every=save_every,
                 mode=n, alpha0=alpha0, scheme=scheme, fixed_dt=fixed_dt, perturb=perturb)


def loading_rate_specs(cfg) -> list:
    """The loading-rate study: noise runs under the ramp P(t) = P_f min(t/tau, 1), tau sigma_max(P_f) on a log grid."""
    from ..analysis.loading_rate import run_length, tau_sigma_grid

    lr = cfg["loading_rate"]
    specs = []
    for p in lr["pressures"]:
        for x in tau_sigma_grid(lr):
            tau, t_end, every = run_length(p, x, lr)
            specs += [_spec(cfg, init="noise", pressure=p, nodes=lr["nodes"], dt=lr["dt"], t_end=t_end,
                            save_every=every, eps=cfg["noise"]["eps"], seed=s, ramp_time=tau)
                      for s in lr["seeds"]]
    return specs


def experiment_pressure(cfg) -> dict:
    """P and t* of the paper's physical ring (Fig. 2), from :mod:`ringbuckle.theory.units`."""
    return units.experiment_parameters(cfg["experiment"])


def plan(cfg) -> dict:
    """Every run a config implies, grouped by the figure/table that uses it.

    Returns a dict ``group -> list of (run_id, spec)``; the same run may appear
    in several groups. Groups: ``zoology`` (Fig. 3), ``mode_selection``
    (Fig. 4), ``experiment`` (Fig. 2), ``seeded`` (Figs 6–9), ``area_check``
    (Fig. 8c's N-dependence), ``growth``
    (growth_rates.csv), ``length`` (Fig. 10), ``mode_statistics`` and ``coarsening``
    (:func:`statistics_groups`), ``loading_rate`` (Fig. 14), ``long_time`` (Fig. 11, both time schemes),
    ``verification`` (verification.csv: fixed runs, the same in every config,
    :func:`ringbuckle.analysis.verification.run_specs`).

    Raises ``ValueError`` naming the config key if the config implies a run
    that never ends or that ``ringbuckle simulate`` would refuse
    (:func:`~ringbuckle.pipeline.config.check_keys`, :func:`~ringbuckle.pipeline.specs.check_runs`).
    """
    check_keys(cfg)
    groups = {}
    z = cfg["zoology"]
    groups["zoology"] = [with_scheme(zoology_spec(cfg, p), noise_scheme(cfg)) for p in z["pressures"]]
    m = cfg["mode_selection"]
    groups["mode_selection"] = [with_scheme(noise_spec(cfg, p, s, sigma_t_end=m["sigma_t_end"],
                                                       snapshots=m["snapshots"]), noise_scheme(cfg))
                                for p in m["pressures"] for s in m["seeds"]]
    e = cfg["experiment"]
    experiment = noise_spec(cfg, experiment_pressure(cfg)["P"], e["seed"], sigma_t_end=None,
                            snapshots=e["snapshots"], t_end=e["t_end"])
    # the run is given to `ringbuckle simulate` as the physical ring (same P by the same
    # formula), so its file carries the units the animation of Fig. 2 is labelled in
    experiment["physical"] = {k: e[k] for k in ("youngs", "density", "radius", "thickness", "section",
                                               "tension")}
    groups["experiment"] = [experiment]
    w = cfg["seeded"]
    seeded = []
    for case in w["modes"]:
        n = case["n"]
        pressures = [n * n - 1 + dp for dp in case["delta_pressures"]] + [case["shape_pressure"]]
        for p in sorted(set(round(p, 10) for p in pressures)):
            seeded.append(mode_spec(cfg, p, n, w["alpha0"], case["t_end"], w["save_every"]))
    groups["seeded"] = seeded
    # the shape-pressure cases again on coarser grids: shows that the alpha^2 part of the
    # area-law error (Fig. 8c) is discretisation error, falling as N^-2
    groups["area_check"] = [mode_spec(cfg, case["shape_pressure"], case["n"], w["alpha0"], case["t_end"],
                                      w["save_every"], nodes=N)
                            for case in w["modes"] for N in w["area_check_nodes"]]
    g = cfg["growth"]
    growth = []
    for case in g["cases"]:
        for res in g["resolutions"]:
            t_end = linear.growth_time(g["sigma_t_end"], math.sqrt(linear.sigma2(case["n"], case["pressure"])))
            growth.append(mode_spec(cfg, case["pressure"], case["n"], g["alpha0"], t_end,
                                    g["save_every"], nodes=res["nodes"], dt=res["dt"]))
    groups["growth"] = growth
    ln = cfg["length"]
    # fixed steps: Fig. 10 is about the (N, dt) of the discretisation (with fixed stepping
    # these are the Fig. 3 runs; with adaptive stepping runs of their own)
    length = [zoology_spec(cfg, p, fixed_dt=True) for p in ln["pressures"]]
    length += [noise_spec(cfg, ln["resolution_pressure"], z["seed"], sigma_t_end=z["sigma_t_end"],
                          snapshots=z["snapshots"], nodes=r["nodes"], dt=r["dt"], fixed_dt=True)
               for r in ln["resolutions"]]
    groups["length"] = length
    groups.update(statistics_groups(cfg))
    groups["loading_rate"] = loading_rate_specs(cfg)
    # the WNA orbit over many periods, both time schemes
    groups["long_time"] = long_time_specs(cfg)
    groups["long_time_seed"] = long_time_seed_specs(cfg)
    groups["verification"] = verification_specs()
    groups = {name: [(run_id(s), s) for s in specs] for name, specs in groups.items()}
    check_runs(groups, cfg["solver"])   # every run valid before any job starts
    return groups


def verification_specs() -> list:
    """The runs of verification.csv's checks (fixed steps and grids: not from the config)."""
    from ..analysis.verification import run_specs

    return run_specs()


def other_unstable_modes(n, pressure) -> list:
    """The modes m != n with sigma_m^2 > 0 at ``pressure`` (`eq:Sigma`): they grow from whatever
    the start holds of them, so a seeded-mode run seeds them explicitly (``long_time.perturb_amplitudes``)."""
    return [m for m in linear.unstable_modes(pressure) if m != n]


def _long_time_case(c, case):
    n = case["n"]
    P = round(n * n - 1 + case["delta_pressure"], 10)
    return n, P, c["orbits"] * _orbit_period(n, P, c["alpha0"])


def _orbit_period(n, P, alpha0):
    from ..analysis.long_time import orbit_theory

    return orbit_theory(n, P, alpha0)[1]


def check_config(cfg):
    """Every check beyond the schema: finite numbers, cross-key checks, every planned run valid."""
    check_finite(cfg)
    try:
        plan(cfg)   # plan runs check_keys first and check_runs last
    except (OverflowError, ZeroDivisionError) as exc:
        # a value that passes the schema but breaks the arithmetic of a run's length or its ring:
        # dt or alpha0 near 0 (5e-324), a physical ring beyond double precision, a pressure with no
        # unstable mode where a growth time is needed
        raise ValueError(f"config: a value is out of the range the run plan can use ({exc}): check the "
                         "steps (dt), the seeds' amplitudes (alpha0), the pressures and the experiment's "
                         "ring (youngs, density, radius, thickness, tension)") from None


def long_time_specs(cfg) -> list:
    """The ``long_time`` group: each case with each scheme for ``orbits`` periods T = T~/sigma
    of the amplitude equation (`eq:ampEq`), and the ``check_case`` again at ``check_nodes``.

    In a case where modes other than n are unstable (:func:`other_unstable_modes`: the n = 3,
    P = 8.1 orbit, where mode 2 grows), those are seeded explicitly at the first of
    ``perturb_amplitudes``, so that the contact time belongs to the stated initial condition,
    not to the round-off of one CPU."""
    c = cfg["long_time"]
    amp = c.get("perturb_amplitudes") or [None]
    specs = []
    for i, case in enumerate(c["cases"]):
        n, P, t_end = _long_time_case(c, case)
        grids = [c["nodes"]] + ([c["check_nodes"]] if i == c["check_case"] else [])
        seed = [(m, amp[0]) for m in other_unstable_modes(n, P)] if amp[0] is not None else None
        # fixed steps: the study is BDF2's dissipation per step against the trapezoidal rule
        specs += [mode_spec(cfg, P, n, c["alpha0"], t_end, c["save_every"], nodes=N, dt=c["dt"], scheme=sch,
                            fixed_dt=True, perturb=seed)
                  for N in grids for sch in c["schemes"]]
    return specs


def long_time_seed_specs(cfg) -> list:
    """The ``long_time_seed`` group: the seeded cases of :func:`long_time_specs` (N = ``nodes``,
    the first of ``schemes``: the shift is the linear growth's, not the scheme's) at every one of
    ``perturb_amplitudes`` (the first is the long_time run itself), so that a claim can check
    linear theory's t_contact shift of ln(10)/sigma_m per decade of the seed amplitude (`eq:Sigma`)."""
    c = cfg["long_time"]
    specs = []
    for case in c["cases"]:
        n, P, t_end = _long_time_case(c, case)
        others = other_unstable_modes(n, P)
        if not others:
            continue
        specs += [mode_spec(cfg, P, n, c["alpha0"], t_end, c["save_every"], nodes=c["nodes"], dt=c["dt"],
                            scheme=c["schemes"][0], fixed_dt=True, perturb=[(m, a) for m in others])
                  for a in c.get("perturb_amplitudes") or ()]
    return specs


def zoology_spec(cfg, pressure, fixed_dt=False):
    """A Fig. 3 panel's run (shared with Fig. 10a under fixed stepping); the panels of
    ``zoology.to_contact`` are coarsening runs (to the first self-contact, every step saved),
    so that its mergers show."""
    z = cfg["zoology"]
    if pressure in z.get("to_contact", ()):
        return coarsening_spec(cfg, pressure, z["seed"], fixed_dt=fixed_dt)
    return noise_spec(cfg, pressure, z["seed"], sigma_t_end=z["sigma_t_end"], snapshots=z["snapshots"],
                      fixed_dt=fixed_dt)


# ---------------------------------------------------------------- mode statistics, coarsening
def coarsening_spec(cfg, pressure, seed, fixed_dt=False):
    """A coarsening run (``coarsening`` section): noise, to the first self-contact, every step saved."""
    c = cfg["coarsening"]
    return noise_spec(cfg, pressure, seed, sigma_t_end=c["sigma_t_end"], snapshots=1,
                      save_every=c["save_every"], fixed_dt=fixed_dt)


def ensemble_dt(cfg, pressure):
    """Step of an ensemble run: ``resolution.dt``, or coarser at low P.

    ``mode_statistics.steps_per_growth_time`` = m sets dt = max(resolution.dt,
    1/(m sigma_max)): the lobe count needs the growth resolved, and at
    P = 3.5 the paper's 1e-3 spends 900 steps per growth time. Never finer than resolution.dt.
    """
    m = cfg["mode_statistics"].get("steps_per_growth_time")
    dt = cfg["resolution"]["dt"]
    return dt if m is None else max(dt, 1.0 / (m * linear.sigma_max(pressure)))


def ensemble_spec(cfg, pressure, seed, nodes=None):
    """The run of one (P, seed) of the mode-statistics ensemble, shared where the spec is identical.

    A Fig. 4 run (``mode_selection`` pressure and seed) is used as it is; a
    coarsening run (``coarsening`` pressure and seed) likewise (its frames up
    to first visibility are those of a shorter run: every step, same dt);
    otherwise a run of ``mode_statistics.sigma_t_end`` growth times. An
    N-sensitivity run (``nodes`` given) is that run with only N changed: its noise is
    the reference run's, drawn on the reference's nodes with the same seed and resampled
    to ``nodes`` (``noise_nodes``), so that the two runs compare seed by seed.
    """
    m, ms, co = cfg["mode_statistics"], cfg["mode_selection"], cfg["coarsening"]
    if pressure in ms["pressures"] and seed in ms["seeds"]:
        ref = noise_spec(cfg, pressure, seed, sigma_t_end=ms["sigma_t_end"], snapshots=ms["snapshots"])
    elif pressure in co["pressures"] and seed < co["seeds"]:
        ref = coarsening_spec(cfg, pressure, seed)
    else:
        ref = noise_spec(cfg, pressure, seed, sigma_t_end=m["sigma_t_end"], snapshots=m["snapshots"],
                         dt=ensemble_dt(cfg, pressure))
    if nodes is None:
        return ref
    return noise_spec(cfg, pressure, seed, sigma_t_end=None, snapshots=1, nodes=nodes, dt=ref["dt"],
                      t_end=ref["t_end"], save_every=ref["save_every"], noise_nodes=ref["nodes"])


def statistics_pressures(cfg):
    """The ensemble's pressures: ``mode_statistics.pressures``, or Fig. 4's if null."""
    p = cfg["mode_statistics"].get("pressures")
    return list(cfg["mode_selection"]["pressures"] if p is None else p)


def statistics_groups(cfg) -> dict:
    """Plan groups ``mode_statistics`` (the ensemble + its N check) and ``coarsening``."""
    m, co = cfg["mode_statistics"], cfg["coarsening"]
    ens = [ensemble_spec(cfg, p, s) for p in statistics_pressures(cfg) for s in range(m["seeds"])]
    chk = m["nodes_check"]
    ens += [ensemble_spec(cfg, p, s, nodes=chk["nodes"]) for p in chk["pressures"] for s in range(chk["seeds"])]
    # converged ensembles: the same runs on finer grids, from the same resampled noise
    for blk in m.get("converged") or ():
        ens += [ensemble_spec(cfg, p, s, nodes=blk["nodes"]) for p in blk["pressures"] for s in range(blk["seeds"])]
    # the noise amplitude: the same seeds (the same uniform numbers, scaled) at other eps
    ev = m.get("eps_variants") or {}
    ens += [noise_spec(cfg, p, s, sigma_t_end=ev.get("sigma_t_end", m["sigma_t_end"]), snapshots=m["snapshots"],
                       dt=ensemble_dt(cfg, p), eps=e)
            for e in ev.get("eps", ()) for p in ev.get("pressures", ()) for s in range(ev.get("seeds", 0))]
    coarse = [coarsening_spec(cfg, p, s) for p in co["pressures"] for s in range(co["seeds"])]
    z = cfg["zoology"]
    coarse += [coarsening_spec(cfg, p, z["seed"]) for p in z.get("to_contact", ())
               if not (p in co["pressures"] and z["seed"] < co["seeds"])]
    return {"mode_statistics": ens, "coarsening": coarse}


def all_runs(groups: dict) -> dict:
    """``run_id -> spec`` over every group (shared runs appear once)."""
    out = {}
    for items in groups.values():
        for rid, spec in items:
            if rid in out and out[rid] != spec:  # pragma: no cover - run_id is injective
                raise ValueError(f"run id collision: {rid}")
            out[rid] = spec
    return out


def geometric_specs(cfg) -> list:
    """The ``geometric`` group's specs: Fig. 4's BDF2 runs, the same with RATTLE, BDF2's ensemble.

    The BDF2 runs are those of ``mode_selection`` with the default ``noise.scheme`` (shared
    with Fig. 4 then, and with the ensemble); the ensemble's are those of
    :func:`~ringbuckle.pipeline.plan.ensemble_spec` (``mode_statistics.seeds`` per pressure).
    """
    from ..analysis.mode_schemes import SCHEME   # the scheme its table sets beside BDF2

    ms = cfg["mode_selection"]
    bdf2 = [noise_spec(cfg, p, s, sigma_t_end=ms["sigma_t_end"], snapshots=ms["snapshots"])
            for p in ms["pressures"] for s in ms["seeds"]]
    ensemble = [ensemble_spec(cfg, p, s) for p in ms["pressures"]
                for s in range(cfg["mode_statistics"]["seeds"])]
    return bdf2 + [with_scheme(sp, SCHEME) for sp in bdf2] + [sp for sp in ensemble if sp not in bdf2]


def opt_in_groups(cfg) -> dict:
    """Plan groups outside ``all``, built by a named target only (``group -> [(run_id, spec)]``).

    ``geometric`` (``snakemake geometric``): Fig. 4's noise runs with RATTLE beside BDF2's,
    and BDF2's ensemble of the same pressures (:func:`geometric_specs`).
    Kept out of :func:`~ringbuckle.pipeline.plan.plan` so that the default build, its
    ``runs.csv`` and provenance stay as they are.
    """
    groups = {"geometric": [(run_id(s), s) for s in geometric_specs(cfg)]}
    check_runs(groups, cfg["solver"])
    return groups
