"""Rebuild tables from a finished build's run files, without the pipeline: a bit-identity harness.

    python benchmarks/rebuild_tables.py --build /work/main --out /tmp/tables [RULE ...]
    ringbuckle compare --exact /tmp/tables /work/main/results

Reads the config the build used (``results/provenance.json``), plans its runs
(:func:`ringbuckle.pipeline.plan`) and calls :func:`ringbuckle.analysis.rules.run_rule`
for each analysis rule of :data:`ringbuckle.pipeline.TABLE_RULES`, as
``workflow/rules/analyse.smk`` does, with the build's run files and tables as inputs.
Without RULE arguments every rule that reads only run files or the config; ``verify_solver``
(its own solver runs, about a minute) and ``tabulate_claims`` (reads the tables) only when named.
Used to show that a refactoring of the analysis changes no table (docs/changes/session5-measure.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from ringbuckle import _platform

_platform.reexec_if_needed()      # glibc's libm variant is chosen at process start: the pipeline's path

from ringbuckle import pipeline  # noqa: E402
from ringbuckle.analysis import rules  # noqa: E402

ON_REQUEST = ("verify_solver", "tabulate_claims")


def rule_io(spec, groups, runs, build: Path, out: Path):
    """(inputs, outputs, specs) of one rule, as workflow/rules/common.smk builds them."""
    layout = pipeline.Layout(str(build))
    outputs = {key: str(out / name) for key, name in spec.outputs}
    if spec.reads_tables:
        own = {name for _, name in spec.outputs}
        inputs = {pipeline.table_key(n): layout.result(n) for n in pipeline.TABLES if n not in own}
        return inputs, outputs, []
    if spec.groups == ("*",):
        specs = [[rid, s] for rid, s in runs.items()]
    else:
        specs = [item for group in spec.groups for item in ([rid, s] for rid, s in groups[group])]
    inputs = {"runs": [layout.run(rid) for rid, _ in specs]} if spec.groups else {}
    return inputs, outputs, specs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, default=Path("/work/main"), help="root of a finished build")
    ap.add_argument("--out", type=Path, required=True, help="folder for the rebuilt tables")
    ap.add_argument("rules", nargs="*", help="rules to run (default: all but %s)" % ", ".join(ON_REQUEST))
    args = ap.parse_args(argv)
    config = json.loads((args.build / "results" / "provenance.json").read_text())["config"]
    groups = pipeline.plan(config)
    runs = pipeline.all_runs(groups)
    args.out.mkdir(parents=True, exist_ok=True)
    wanted = set(args.rules) or {r.rule for r in pipeline.TABLE_RULES if r.rule not in ON_REQUEST}
    unknown = wanted - {r.rule for r in pipeline.TABLE_RULES}
    if unknown:
        print(f"rebuild_tables: unknown rule(s) {sorted(unknown)}", file=sys.stderr)
        return 2
    for spec in pipeline.TABLE_RULES:
        if spec.rule not in wanted:
            continue
        inputs, outputs, specs = rule_io(spec, groups, runs, args.build, args.out)
        t0 = time.perf_counter()
        rules.run_rule(spec.rule, inputs=inputs, outputs=outputs, specs=specs,
                       config=pipeline.config_sections(config, spec.config))
        print(f"rebuild_tables: {spec.rule} {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
