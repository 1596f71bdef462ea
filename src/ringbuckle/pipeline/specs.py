"""A run specification (the plan's dict) and what follows from it: its run id, its
:class:`~ringbuckle.integrate.params.RunParams`, the ``ringbuckle simulate`` line.

All three are derived from the parameters' declarations
(:mod:`ringbuckle.integrate.params`: which enter the id, with which text, and the
value at which one is left out, so that runs from before a parameter existed keep
their ids). The pipeline runs a spec through :func:`run_params` and the solver
directly; :func:`simulate_argv` is the same run as a command line, for the log.
"""

from __future__ import annotations

from ..integrate.params import _ALWAYS, declarations
from .config import GROUP_KEYS

#: the order of a run id's parts (the declarations say which parameters enter it, and how)
ID_ORDER = ("init", "pressure", "nodes", "dt", "t_end", "eps", "seed", "mode", "alpha0", "save_every",
            "start", "rtol", "dense", "dt_max", "ramp_time", "perturb", "scheme", "noise_nodes")
#: the order of the ``ringbuckle simulate`` flags of a spec (after the load)
ARGV_ORDER = ("nodes", "dt", "t_end", "save_every", "start", "init", "eps", "seed", "mode", "alpha0",
              "rtol", "dense", "dt_max", "ramp_time", "scheme", "noise_nodes", "perturb")
#: the keys every spec has (the others, unset by default, only when set): the run id's
#: parameters whose unset value is a value (0.0, "bdf2"), not None, () or a switch's False
SPEC_KEYS = tuple(k for k in ID_ORDER if declarations()[k].omit is _ALWAYS
                  or not (declarations()[k].omit is None or declarations()[k].omit is False
                          or declarations()[k].omit == ()))
#: the solver options of the config (``solver``) that are run parameters
SOLVER_KEYS = ("continue_after_contact", "contact_distance")


def _fmt(value):
    """Short, exact-enough text for a number in a run id."""
    text = f"{value:.6g}" if isinstance(value, float) else str(value)
    return text.replace("+", "")


def _given(spec, name):
    """The spec's value of ``name`` if it enters the id / the command line, else None."""
    p = declarations()[name]
    value = spec.get(name)
    if value is None or (p.init is not None and spec["init"] != p.init):
        return None
    if p.omit is not _ALWAYS and (list(value) == list(p.omit) if isinstance(p.omit, tuple) else value == p.omit):
        return None
    return value


def run_id(spec: dict) -> str:
    """A readable, unique file stem for a run specification.

    Every parameter that changes the trajectory is in the name, so equal specs
    give equal names (and share one file) and different specs never collide.
    """
    decl, parts = declarations(), []
    for name in ID_ORDER:
        value = _given(spec, name)
        if value is None:
            continue
        if decl[name].kind == "modes":
            parts += [decl[name].run_id.format(n, _fmt(float(a))) for n, a in value]
        else:
            parts.append(decl[name].run_id.format(_fmt(value)))
    return "_".join(parts)


def _text(value):
    return repr(float(value)) if isinstance(value, float) else str(value)


def simulate_argv(spec: dict, cfg_solver: dict) -> list:
    """The ``ringbuckle simulate`` arguments for a run specification (no ``--out``)."""
    if spec.get("physical"):
        argv = [a for k, v in spec["physical"].items()
                for a in (f"--{k}", v if isinstance(v, str) else repr(float(v)))]
    else:
        argv = ["--pressure", repr(spec["pressure"])]
    for name in ARGV_ORDER:
        value = _given(spec, name)
        flag = "--" + name.replace("_", "-")
        if value is None:
            continue
        if declarations()[name].kind == "modes":
            argv += [a for n, amp in value for a in (flag, f"{int(n)}:{float(amp)!r}")]
        elif declarations()[name].kind == "bool":     # a switch (given only when set)
            argv.append(flag)
        else:
            argv += [flag, _text(value)]
    if cfg_solver.get("continue_after_contact"):
        argv.append("--continue-after-contact")
    if cfg_solver.get("contact_distance") is not None:
        argv += ["--contact-distance", repr(cfg_solver["contact_distance"])]
    return ["simulate", *argv]


def run_params(spec: dict, cfg_solver: dict | None = None):
    """``(RunParams, physical)`` of a spec and the config's solver options, as
    ``ringbuckle simulate`` with :func:`simulate_argv` would run it (``ValueError`` if refused)."""
    from .. import api

    cfg_solver = cfg_solver or {}
    decl = declarations()
    kw = {k: v for k, v in spec.items() if k in decl and v is not None and (decl[k].init in (None, spec["init"]))}
    if kw.get("perturb") is not None:
        kw["perturb"] = tuple((int(n), float(a)) for n, a in kw["perturb"])
    kw.update({k: cfg_solver[k] for k in SOLVER_KEYS if cfg_solver.get(k) is not None})
    if spec.get("physical"):
        kw.pop("pressure")
        kw.update({k: v if isinstance(v, str) else float(v) for k, v in spec["physical"].items()})
    return api.run_params(**kw)


def with_scheme(spec: dict, scheme: str) -> dict:
    """``spec`` run with the time scheme ``scheme`` (the spec itself, unchanged, if it already has it).

    A scheme without an error estimate (RATTLE, :mod:`ringbuckle.integrate.rattle`) runs at
    fixed steps: the spec's ``rtol`` is dropped and ``dt`` stays, as the macro step (the save
    and contact-check cadence; the inner step is the scheme's own, below its stability limit
    h ω_max < 2, ω_max = 4/Δs² of the zigzag bending mode). Frames and run length are the
    spec's, so the two schemes' runs of one (P, seed) are read at the same instants.
    """
    from ..integrate.schemes import SCHEMES

    if spec.get("scheme", "bdf2") == scheme:
        return spec
    out = dict(spec, scheme=scheme)
    if not SCHEMES[scheme].error_estimate:
        out.pop("rtol", None)
        out.pop("dense", None)
        out.pop("dt_max", None)
    return out


def noise_scheme(cfg) -> str:
    """The time scheme of the noise runs of Figs 3 and 4 (``noise.scheme``; ``bdf2`` if unset)."""
    return cfg.get("noise", {}).get("scheme", "bdf2")


def check_runs(groups, cfg_solver):
    """Validate every run of a plan as ``ringbuckle simulate`` would, before any job starts.

    Catches a step larger than a run (``resolution.dt`` vs a short ``t_end``),
    a mode the grid cannot carry (``seeded.area_check_nodes`` too small for
    ``n``), too many steps, ...; raises ``ValueError`` naming the group's keys.
    """
    for group, items in groups.items():
        for rid, spec in items:
            try:
                run_params(spec, cfg_solver)
            except ValueError as exc:
                raise ValueError(f"invalid config: run {rid} of group '{group}' "
                                 f"(keys {GROUP_KEYS.get(group, group)}): {exc}") from None
