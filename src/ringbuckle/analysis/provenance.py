"""Provenance of a build: config and its hash, code version, per-run status and cost.

Everything in ``provenance.json`` is a function of the config and the code, so
two rebuilds from the same commit write the same file. Timings are not: the
wall time of each run stays in its run file (``meta['wall_time']``) and the
per-job times in ``logs/benchmarks/`` (``python -m ringbuckle.pipeline timing``).
"""

from __future__ import annotations

import hashlib
import json
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from .. import io

def write_provenance(runs, config, tables):
    """provenance.json: config and its hash, code version, per-run status and cost, table hashes.

    The cost is the deterministic one (Newton statistics); wall times are left
    out so that identical rebuilds give identical files.
    """
    import scipy
    import snakemake

    prov = {"config_hash": io.stable_hash(config), **io.provenance(),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "pandas": pd.__version__, "snakemake": getattr(snakemake, "__version__", "unknown"),
            "platform": platform.platform(), "config": config, "runs": {}, "tables": {}}
    for run in runs:
        m = run.result.meta
        prov["runs"][run.rid] = {
            "status": m.get("status"), "message": m.get("message"), "contact_time": m.get("contact_time"),
            "t_reached": m.get("t_reached"), "newton": m.get("newton"), "warnings": m.get("warnings", []),
            "package_version": m.get("package_version"), "git_commit": m.get("git_commit"),
            "params": m.get("params")}
    for path in tables:
        prov["tables"][Path(path).name] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    counts = {}
    for r in prov["runs"].values():
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    prov["run_statuses"] = counts
    return json.dumps(prov, indent=1, sort_keys=True, default=str) + "\n"
