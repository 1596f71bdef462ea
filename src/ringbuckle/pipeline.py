"""From a validated pipeline config to the list of runs, and running one of them.

The Snakemake workflow (``Snakefile``, ``workflow/rules/*.smk``) stays thin: it
asks this module which runs a config implies (:func:`plan`), where files go
(:class:`Layout`), and it calls :func:`simulate` from the ``simulate_ring`` rule.

Runs are identified by their parameters (:func:`run_id`), so that two figures
asking for the same simulation share one file: the P = 8, 32, 128 runs of
Fig. 10 are the Fig. 3 runs, the P = 3.5 seeded run of Fig. 6 is the
ΔP = 0.5 run of Fig. 7, and so on.

The status policy of the pipeline (issue 4, item 3): a run that ends
``completed`` or ``contact`` is a result; a run that ends ``failed`` is a result
too (it is kept, and shown with its status in every table and figure that uses
it); only an ``interrupted`` run, or no file at all, makes the rule fail. An
interrupted run is kept beside the output as a partial file and resumed by the
next invocation, so no computed work is lost.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import socket
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

#: keys of a run specification, in the order used by :func:`run_id`
SPEC_KEYS = ("init", "pressure", "nodes", "dt", "t_end", "eps", "seed", "mode", "alpha0",
             "save_every", "start")


# --------------------------------------------------------------------------- theory
def sigma2(n, pressure):
    r"""Linear growth rate squared, `eq:Sigma`.

    .. math:: \sigma^2 = \frac{n^2(n^2-1)}{n^2+1}\,[P - (n^2-1)]

    A local copy (the reference lives in :mod:`ringbuckle.linear`) so that
    planning a workflow needs nothing but this module.
    """
    return n * n * (n * n - 1) / (n * n + 1) * (pressure - (n * n - 1))


def sigma_max(pressure, n_max=200):
    """Largest growth rate over integer modes n >= 2 (0 if the ring is stable)."""
    best = max(sigma2(n, pressure) for n in range(2, n_max + 1))
    return math.sqrt(best) if best > 0 else 0.0


# --------------------------------------------------------------------------- runs
def _fmt(value):
    """Short, exact-enough text for a number in a run id."""
    if isinstance(value, float):
        text = f"{value:.6g}"
    else:
        text = str(value)
    return text.replace("+", "")


def run_id(spec: dict) -> str:
    """A readable, unique file stem for a run specification.

    Every parameter that changes the trajectory is in the name, so equal specs
    give equal names (and share one file) and different specs never collide.
    """
    parts = [spec["init"], f"P{_fmt(spec['pressure'])}", f"N{spec['nodes']}",
             f"dt{_fmt(spec['dt'])}", f"T{_fmt(spec['t_end'])}"]
    if spec["init"] == "noise":
        parts += [f"eps{_fmt(spec['eps'])}", f"seed{spec['seed']}"]
    else:
        parts += [f"n{spec['mode']}", f"a{_fmt(spec['alpha0'])}"]
    parts += [f"k{spec['save_every']}", spec["start"]]
    return "_".join(parts)


def _round_time(t):
    """Round an end time to 3 significant digits (keeps run ids short)."""
    if t <= 0:
        return t
    digits = 2 - int(math.floor(math.log10(t)))
    return round(t, max(digits, 0))


def _spec(cfg, *, init, pressure, nodes, dt, t_end, save_every, eps=None, seed=None,
          mode=None, alpha0=None):
    spec = {
        "init": init, "pressure": float(pressure), "nodes": int(nodes), "dt": float(dt),
        "t_end": float(t_end), "eps": None, "seed": None, "mode": None, "alpha0": None,
        "save_every": int(max(1, save_every)), "start": cfg["solver"]["start"],
    }
    if init == "noise":
        spec.update(eps=float(eps), seed=int(seed))
    else:
        spec.update(mode=int(mode), alpha0=float(alpha0))
    return spec


def noise_spec(cfg, pressure, seed, *, sigma_t_end, snapshots, nodes=None, dt=None,
               t_end=None):
    """A run from the noisy circle `eq:Init_Conditions`.

    Unless ``t_end`` is given, it runs to ``sigma_t_end / sigma_max(P)`` (a fixed
    number of linear growth times, so every pressure reaches the same stage;
    self-contact usually stops it earlier), saving about ``snapshots`` frames.
    """
    nodes = nodes or cfg["resolution"]["nodes"]
    dt = dt or cfg["resolution"]["dt"]
    if t_end is None:
        t_end = _round_time(sigma_t_end / max(sigma_max(pressure), 1e-12))
    steps = max(1, int(round(t_end / dt)))
    return _spec(cfg, init="noise", pressure=pressure, nodes=nodes, dt=dt, t_end=t_end,
                 save_every=steps // snapshots, eps=cfg["noise"]["eps"], seed=seed)


def mode_spec(cfg, pressure, n, alpha0, t_end, save_every, nodes=None, dt=None):
    """A run seeded with the weakly nonlinear shape of mode n, `eq:WNA_IC`."""
    return _spec(cfg, init="mode", pressure=pressure, nodes=nodes or cfg["resolution"]["nodes"],
                 dt=dt or cfg["resolution"]["dt"], t_end=t_end, save_every=save_every,
                 mode=n, alpha0=alpha0)


def experiment_pressure(cfg) -> dict:
    """P and t* of the paper's physical ring (Fig. 2), from :mod:`ringbuckle.units`."""
    e = cfg["experiment"]
    kwargs = dict(youngs=e["youngs"], density=e["density"], radius=e["radius"],
                  section=e["section"], thickness=e["thickness"])
    try:
        from . import units
    except ImportError:  # theory module not installed yet: same formulas, inline
        return ring_parameters_inline(**kwargs, tension=e["tension"])
    return units.ring_parameters(**kwargs, tension=e["tension"])


def ring_parameters_inline(youngs, density, radius, section, thickness, tension):
    r"""P = γ a³/B and t* = a² (ρA/B)^{1/2} for a ring loaded by a line tension γ.

    Square section of side h: A = h², I = h⁴/12; circular of diameter h:
    A = π h²/4, I = π h⁴/64. (`eqn:Pdefn`; the paper's t_* below it.)
    """
    if section == "square":
        area, inertia = thickness ** 2, thickness ** 4 / 12
    else:
        area, inertia = math.pi * thickness ** 2 / 4, math.pi * thickness ** 4 / 64
    bending = youngs * inertia
    return {"P": tension * radius ** 3 / bending,
            "t_star": radius ** 2 * math.sqrt(density * area / bending),
            "bending_stiffness": bending}


def plan(cfg) -> dict:
    """Every run a config implies, grouped by the figure/table that uses it.

    Returns a dict ``group -> list of (run_id, spec)``; the same run may appear
    in several groups. Groups: ``zoology`` (Fig. 3), ``mode_selection``
    (Fig. 4), ``experiment`` (Fig. 2), ``seeded`` (Figs 6–9), ``area_check``
    (Fig. 8c's N-dependence), ``growth``
    (growth_rates.csv), ``length`` (Fig. 10).
    """
    groups = {}
    z = cfg["zoology"]
    groups["zoology"] = [noise_spec(cfg, p, z["seed"], sigma_t_end=z["sigma_t_end"],
                                    snapshots=z["snapshots"]) for p in z["pressures"]]
    m = cfg["mode_selection"]
    groups["mode_selection"] = [noise_spec(cfg, p, s, sigma_t_end=m["sigma_t_end"],
                                           snapshots=m["snapshots"])
                                for p in m["pressures"] for s in m["seeds"]]
    e = cfg["experiment"]
    groups["experiment"] = [noise_spec(cfg, experiment_pressure(cfg)["P"], e["seed"],
                                       sigma_t_end=None, snapshots=e["snapshots"],
                                       t_end=e["t_end"])]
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
            t_end = _round_time(g["sigma_t_end"] / math.sqrt(sigma2(case["n"], case["pressure"])))
            growth.append(mode_spec(cfg, case["pressure"], case["n"], g["alpha0"], t_end,
                                    g["save_every"], nodes=res["nodes"], dt=res["dt"]))
    groups["growth"] = growth
    ln = cfg["length"]
    length = [noise_spec(cfg, p, z["seed"], sigma_t_end=z["sigma_t_end"], snapshots=z["snapshots"])
              for p in ln["pressures"]]
    length += [noise_spec(cfg, ln["resolution_pressure"], z["seed"], sigma_t_end=z["sigma_t_end"],
                          snapshots=z["snapshots"], nodes=r["nodes"], dt=r["dt"])
               for r in ln["resolutions"]]
    groups["length"] = length
    return {name: [(run_id(s), s) for s in specs] for name, specs in groups.items()}


def all_runs(groups: dict) -> dict:
    """``run_id -> spec`` over every group (shared runs appear once)."""
    out = {}
    for items in groups.values():
        for rid, spec in items:
            if rid in out and out[rid] != spec:  # pragma: no cover - run_id is injective
                raise ValueError(f"run id collision: {rid}")
            out[rid] = spec
    return out


def simulate_argv(spec: dict, cfg_solver: dict) -> list:
    """The ``ringbuckle simulate`` arguments for a run specification (no ``--out``)."""
    argv = ["simulate", "--pressure", repr(spec["pressure"]), "--nodes", str(spec["nodes"]),
            "--dt", repr(spec["dt"]), "--t-end", repr(spec["t_end"]),
            "--save-every", str(spec["save_every"]), "--start", spec["start"]]
    if spec["init"] == "noise":
        argv += ["--init", "noise", "--eps", repr(spec["eps"]), "--seed", str(spec["seed"])]
    else:
        argv += ["--init", "mode", "--mode", str(spec["mode"]), "--alpha0", repr(spec["alpha0"])]
    if cfg_solver.get("continue_after_contact"):
        argv.append("--continue-after-contact")
    if cfg_solver.get("contact_distance") is not None:
        argv += ["--contact-distance", repr(cfg_solver["contact_distance"])]
    return argv


# --------------------------------------------------------------------------- layout
@dataclass(frozen=True)
class Layout:
    """Where the pipeline writes, below one root (``.`` for paper, ``smoke`` for CI)."""

    root: str = "."

    def _p(self, *parts) -> str:
        return os.path.normpath(os.path.join(self.root, *parts))

    def run(self, rid: str) -> str:
        return self._p("runs", "simulate_ring", f"{rid}.npz")

    def result(self, name: str) -> str:
        return self._p("results", name)

    def figure(self, stem: str, ext: str) -> str:
        return self._p("figures", f"{stem}.{ext}")

    def log(self, rule: str, name: str | None = None) -> str:
        return self._p("logs", rule, f"{name}.log") if name else self._p("logs", f"{rule}.log")

    def benchmark(self, rule: str, name: str | None = None) -> str:
        """Snakemake's per-job timing (wall time, memory), summarised per rule in the README."""
        return (self._p("logs", "benchmarks", rule, f"{name}.tsv") if name
                else self._p("logs", "benchmarks", f"{rule}.tsv"))


FIGURES = ("fig01_schematic", "fig02_experiment", "fig03_zoology", "fig04_mode_selection",
           "fig05_amplitude_equation", "fig06_wna_shapes", "fig07_amplitude", "fig08_area",
           "fig09_lambda", "fig10_length_constraint")

TABLES = ("mode_selection.csv", "growth_rates.csv", "amplitude.csv", "area.csv", "lambda.csv",
          "length_error.csv", "claims.csv", "runs.csv", "amplitude_equation.csv",
          "shapes_experiment.csv", "shapes_zoology.csv", "shapes_wna.csv", "experiment.csv")


def table_key(name: str) -> str:
    """Python-safe key of a table file name (``lambda.csv`` -> ``lam``)."""
    stem = name.rsplit(".", 1)[0]
    return "lam" if stem == "lambda" else stem


def check_finite(cfg, path="config"):
    """Raise ``ValueError`` naming the key of the first NaN or infinite number in ``cfg``.

    JSON Schema bounds compare false against NaN, so a ``.nan`` in a pressure
    list would pass the schema; this walk closes that gap.
    """
    if isinstance(cfg, dict):
        for key, value in cfg.items():
            check_finite(value, f"{path}[{key!r}]")
    elif isinstance(cfg, (list, tuple)):
        for i, value in enumerate(cfg):
            check_finite(value, f"{path}[{i}]")
    elif isinstance(cfg, float) and not math.isfinite(cfg):
        raise ValueError(f"invalid config: {path} is {cfg!r}; every number must be finite")


# --------------------------------------------------------------------------- simulate
def partial_path(out) -> Path:
    """Where an interrupted run waits to be resumed (beside the output, hidden)."""
    out = Path(out)
    return out.with_name(f".{out.stem}.partial.npz")


def _same_params(meta_params: dict, spec: dict) -> bool:
    keys = {"pressure": "pressure", "nodes": "nodes", "dt": "dt", "t_end": "t_end"}
    try:
        return all(math.isclose(float(meta_params[k]), float(spec[v]), rel_tol=1e-12)
                   for k, v in keys.items())
    except (KeyError, TypeError, ValueError):
        return False


def simulate(spec: dict, out, cfg_solver: dict | None = None, log=sys.stderr) -> int:
    """Run ``ringbuckle simulate`` for ``spec`` into ``out``; return an exit status.

    Writes into :func:`partial_path` first and renames it to ``out`` once the
    run has a final status (``completed``, ``contact`` or ``failed``). A partial
    file left by an interrupted earlier attempt with the same parameters is
    resumed (``ringbuckle simulate --resume``) instead of starting again.
    """
    from . import cli, io

    cfg_solver = cfg_solver or {}
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(out)
    argv = simulate_argv(spec, cfg_solver)
    if partial.exists():
        try:
            old = io.load_run(partial)
            resumable = old.status == "interrupted" and _same_params(old.params, spec)
        except io.RunFileError as exc:
            print(f"pipeline: ignoring unusable partial file: {exc}", file=log)
            resumable = False
        if resumable:
            print(f"pipeline: resuming {partial} from t = {old.t[-1]:.6g}", file=log)
            argv = ["simulate", "--resume", str(partial)]
        else:
            partial.unlink()
    if argv[1] != "--resume":
        argv += ["--out", str(partial)]
    if cfg_solver.get("quiet", False):
        argv.append("--quiet")
    print("pipeline: ringbuckle " + " ".join(argv), file=log, flush=True)
    old_stderr = sys.stderr
    sys.stderr = log
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code if isinstance(exc.code, int) else 2
    finally:
        sys.stderr = old_stderr
    if not partial.exists():
        print(f"pipeline: ringbuckle simulate exited with status {code} and wrote no run",
              file=log)
        return code or 1
    run = io.load_run(partial)
    print(f"pipeline: exit status {code}, run status {run.status!r}: {run.meta.get('message', '')}",
          file=log)
    if run.status == "interrupted":
        print(f"pipeline: interrupted; kept {partial} to resume next time", file=log)
        return code or 1
    if code == 2:
        return 2
    os.replace(partial, out)
    if run.status == "failed":
        print("pipeline: WARNING: run failed; kept, and reported with status 'failed'", file=log)
    return 0


@contextlib.contextmanager
def logged(path):
    """Send stderr (warnings, progress, tracebacks) of a workflow script to its log.

    A failing script leaves its traceback in the log and exits non-zero.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", buffering=1) as log:
        # where the job ran (a SLURM job records its id; .ci/slurm checks it)
        print(f"host={socket.gethostname()} SLURM_JOB_ID={os.environ.get('SLURM_JOB_ID', '-')}", file=log)
        old = sys.stderr
        sys.stderr = log
        logging.basicConfig(stream=log, level=logging.WARNING, force=True,
                            format="%(asctime)s %(name)s: %(message)s")
        logging.captureWarnings(True)
        try:
            yield log
        except BaseException:
            traceback.print_exc(file=log)
            raise
        finally:
            logging.captureWarnings(False)
            sys.stderr = old


def timing(root=".") -> "pandas.DataFrame":
    """Per-rule job count and wall time from the benchmark files of a build.

    ``python -m ringbuckle.pipeline timing [ROOT]`` prints it (the README's table).
    """
    import pandas as pd

    rows = []
    for path in sorted(Path(root, "logs", "benchmarks").rglob("*.tsv")):
        rel = path.relative_to(Path(root, "logs", "benchmarks"))
        rule = rel.parts[0] if len(rel.parts) > 1 else rel.stem
        bench = pd.read_csv(path, sep="\t")
        rows.append({"rule": rule, "s": float(bench["s"].iloc[0])})
    df = pd.DataFrame(rows, columns=["rule", "s"])
    return (df.groupby("rule")["s"].agg(jobs="count", total_s="sum", max_s="max")
            .sort_values("total_s", ascending=False).reset_index())


# --------------------------------------------------------------------------- provenance
def config_hash(cfg: dict) -> str:
    """SHA-256 (first 16 hex digits) of the validated config, key order independent."""
    blob = json.dumps(cfg, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


if __name__ == "__main__":  # pragma: no cover
    if len(sys.argv) >= 2 and sys.argv[1] == "timing":
        table = timing(sys.argv[2] if len(sys.argv) > 2 else ".")
        print(table.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
        print(f"total job time {table['total_s'].sum():.1f} s")
    else:
        print("usage: python -m ringbuckle.pipeline timing [ROOT]", file=sys.stderr)
        sys.exit(2)
