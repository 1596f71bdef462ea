"""Measurements on run files, the tables of ``results/``, the claims, provenance.

* :mod:`~ringbuckle.analysis.diagnostics`: measurements on a run (alpha_num, area, length, lobes, …);
* :mod:`~ringbuckle.analysis.runs`: run files paired with the plan's specs;
* :mod:`~ringbuckle.analysis.tables`: one builder per ``tabulate_*`` rule;
* :mod:`~ringbuckle.analysis.claims`: every quantitative claim of the paper, measured;
* :mod:`~ringbuckle.analysis.provenance`: ``provenance.json``;
* :mod:`~ringbuckle.analysis.rules`: the entry point of the analysis rules.
"""
