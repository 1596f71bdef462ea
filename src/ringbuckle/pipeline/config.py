"""Checks of a pipeline config beyond its JSON schema."""

from __future__ import annotations

import math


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


def _bad(path, msg):
    raise ValueError(f"invalid config: {path}: {msg}")


def check_keys(cfg):
    """Cross-key checks that need no plan; raise ``ValueError`` naming the key.

    * every pressure of a noise run that ends after ``sigma_t_end`` growth
      times (``zoology``, ``mode_selection``, ``length``) is above p_2 = 3:
      below, no mode grows (`eq:Sigma`) and ``t_end = sigma_t_end / sigma_max``
      would be unbounded;
    * every ``growth.cases`` mode is unstable at its pressure (n^2 - 1 < P);
    * ``seeded.lambda_mode`` is one of the ``seeded.modes``;
    * every ``long_time.schemes`` entry is a registered scheme (:mod:`ringbuckle.integrate.schemes`).
    """
    from ..theory import linear

    for group in ("zoology", "mode_selection", "length"):
        pressures = [(f"config['{group}']['pressures'][{i}]", p) for i, p in enumerate(cfg[group]["pressures"])]
        if group == "length":
            pressures.append(("config['length']['resolution_pressure']", cfg["length"]["resolution_pressure"]))
        for path, p in pressures:
            if linear.sigma_max(p) <= 0:
                _bad(path, f"pressure {p} <= p_2 = 3: no mode is unstable (eq:Sigma), so the run's "
                           f"t_end = {group}.sigma_t_end / sigma_max would never come")
    for i, case in enumerate(cfg["growth"]["cases"]):
        n, p = case["n"], case["pressure"]
        if linear.sigma2(n, p) <= 0:
            _bad(f"config['growth']['cases'][{i}]", f"mode n = {n} is not unstable at pressure {p} "
                 f"(p_{n} = n^2 - 1 = {n * n - 1}; eq:Sigma needs pressure > p_n)")
    from ..integrate.schemes import SCHEMES

    for i, name in enumerate(cfg["long_time"]["schemes"]):
        if name not in SCHEMES:             # the registry, not a list in the schema: one line per scheme
            _bad(f"config['long_time']['schemes'][{i}]", f"{name!r} is not a time scheme "
                 f"(ringbuckle.integrate.schemes: {', '.join(SCHEMES)})")
    seeded = [case["n"] for case in cfg["seeded"]["modes"]]
    if cfg["seeded"]["lambda_mode"] not in seeded:
        _bad("config['seeded']['lambda_mode']", f"{cfg['seeded']['lambda_mode']} is not among the "
             f"seeded modes {seeded} (config['seeded']['modes'][*]['n'])")


#: which keys set the runs of each plan group (for the error message of a bad run,
#: :func:`ringbuckle.pipeline.specs.check_runs`)
GROUP_KEYS = {"zoology": "zoology.*, resolution.*", "mode_selection": "mode_selection.*, resolution.*",
              "experiment": "experiment.*, resolution.*", "seeded": "seeded.modes, seeded.alpha0, resolution.*",
              "area_check": "seeded.area_check_nodes, seeded.modes", "growth": "growth.cases, growth.resolutions",
              "length": "length.*, resolution.*", "long_time": "long_time.*",
              "long_time_seed": "long_time.cases, long_time.perturb_amplitudes",
              "verification": "none: fixed in ringbuckle.analysis.verification"}


#: at most this many keys and items in a config (the paper's has about 200): a larger one is refused
MAX_CONFIG_NODES = 100_000


def _has_alias(text: str) -> bool:
    """True if the YAML ``text`` uses an alias (``*name``): checked on the events, before building anything."""
    import yaml

    try:
        return any(isinstance(ev, yaml.AliasEvent) for ev in yaml.parse(text, Loader=yaml.SafeLoader))
    except yaml.YAMLError:
        return False                   # not YAML: stays a string


def parse_config_strings(cfg):
    """Turn YAML text that ``snakemake --config key=...`` passes as strings into data (before validation).

    ``--config 'noise={eps: 0.005}'`` reaches the Snakefile as ``{'eps': '0.005'}``;
    this maps every string leaf that YAML reads as a number, boolean, list or
    mapping to that value, in place (other strings stay strings).

    YAML aliases are refused (``ValueError``, one line): Snakemake reads
    ``--config`` values as YAML, keeping an alias as a second reference to the
    same list or mapping, so nine nested anchors make a tree of ~43 M leaves
    out of a line of text; a walk (this one, then the schema's) over it would
    take minutes. A container met twice is such an alias; a string leaf that
    holds one is refused before it is parsed. At most :data:`MAX_CONFIG_NODES`
    keys and items in all.
    """
    import yaml

    seen, count = set(), [0]

    def refuse(path, why):
        raise ValueError(f"invalid config: {path}: {why}")

    def walk(node, path):
        if id(node) in seen:
            refuse(path, "a YAML alias (*name) of another part of the config; aliases are not "
                         "supported in a config: write the value out")
        seen.add(id(node))
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in list(items):
            count[0] += 1
            if count[0] > MAX_CONFIG_NODES:
                refuse(path, f"more than {MAX_CONFIG_NODES} keys and items; not a ringbuckle config")
            sub = f"{path}[{key!r}]"
            if isinstance(value, str):
                if "*" in value and _has_alias(value):
                    refuse(sub, "a YAML alias (*name); aliases are not supported in a config: "
                                "write the value out")
                try:
                    parsed = yaml.safe_load(value) if value.strip() else value
                except yaml.YAMLError:
                    parsed = value
                if isinstance(parsed, str):        # PyYAML reads 1e-3 (no dot) as text
                    try:
                        parsed = float(parsed)
                    except ValueError:
                        pass
                node[key] = parsed if isinstance(parsed, (int, float, bool, list, dict)) else value
            elif isinstance(value, (dict, list)):
                walk(value, sub)

    if isinstance(cfg, (dict, list)):
        walk(cfg, "config")
    return cfg


def check_root(cfg, cwd=None) -> str:
    """The config's ``root`` if it lies inside the working directory, else ``ValueError`` (one line).

    ``root: /`` or ``root: ../../etc`` would make the build write ``/results``
    or ``../../etc/runs``: a root that resolves (symlinks, ``..``) outside the
    working directory is refused unless the config says
    ``allow_outside_root: true``.
    """
    import os

    root = cfg.get("root", ".")
    if not isinstance(root, str) or not root:
        raise ValueError(f"invalid config: config['root'] is {root!r}; give a directory name such as smoke")
    if cfg.get("allow_outside_root", False) is True:
        return root
    here = os.path.realpath(cwd or os.getcwd())
    where = os.path.realpath(os.path.join(here, root))
    if os.path.commonpath([here, where]) != here:
        raise ValueError(f"invalid config: config['root'] = {root!r} resolves to {where}, outside the "
                         f"working directory {here}; give a directory inside it, or set "
                         "allow_outside_root: true to write there on purpose")
    return root
