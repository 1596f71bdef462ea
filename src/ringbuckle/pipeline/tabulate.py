"""The analysis rules as the workflow runs them (``workflow/scripts/tabulate.py``).

Most rules go to :func:`ringbuckle.analysis.rules.run_rule` (run files -> tables). The
rules here are the ones that make the build's serial tail short:

* ``tabulate_mode_prediction`` reads no run file: the linear prediction of every
  seed of the mode-statistics ensemble is a function of the run specs
  (:func:`ringbuckle.analysis.mode_statistics.prediction_json`), so it runs beside the
  simulations and ``tabulate_mode_statistics`` only reads it;
* ``tabulate_runs`` and ``write_provenance`` need each run's meta and times, not its
  frames: :func:`read_runs` checks every file as :func:`ringbuckle.io.load_run` does
  (zip CRC of every member, the SHA-256 digest of the arrays, the meta, the shapes,
  through :func:`ringbuckle.io.verify_run`, streaming in 1 MiB blocks) and keeps only the
  meta and ``t``: memory flat instead of every run's frames at once.
"""

from __future__ import annotations

import sys
from pathlib import Path


def _write(outputs, result):
    from .. import io
    from ..analysis import rules

    for key, path in outputs.items():
        value = result[key]
        if isinstance(value, str):
            io.write_text_atomic(path, value)
        else:
            rules.write_table(value, path, exact=key in rules.EXACT_TABLES)
        print(f"analysis: wrote {path}", file=sys.stderr)


def _mode_prediction(inputs, outputs, specs, config):
    from ..analysis import mode_statistics

    _write(outputs, {"prediction": mode_statistics.prediction_json(specs, config)})


def _mode_statistics(inputs, outputs, specs, config):
    from ..analysis import mode_statistics, rules
    from ..analysis.runs import as_list

    runs = rules._load_runs(specs, as_list(inputs["runs"]))
    prediction = mode_statistics.read_prediction(Path(inputs["prediction"]).read_text())
    _write(outputs, mode_statistics.tabulate_mode_statistics(runs, config, prediction))


#: rule -> how the workflow runs it, where not :func:`ringbuckle.analysis.rules.run_rule`
RULES = {"tabulate_mode_prediction": _mode_prediction, "tabulate_mode_statistics": _mode_statistics}


def run_rule(rule, inputs, outputs, specs, config):
    """Entry point of ``workflow/scripts/tabulate.py``: compute and write a rule's outputs."""
    if rule not in RULES:
        from ..analysis import rules

        return rules.run_rule(rule, inputs=inputs, outputs=outputs, specs=specs, config=config)
    print(f"analysis: {rule} ({len(specs)} runs)", file=sys.stderr)
    return RULES[rule](inputs, outputs, specs, config)
