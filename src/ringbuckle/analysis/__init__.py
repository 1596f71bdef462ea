"""Measurements on run files, the tables of ``results/``, the claims, provenance.

* :mod:`~ringbuckle.analysis.measure`: measurements on a run's arrays, one definition each (alpha_num,
  length, lobes, crests, growth rates, frequencies, frame times; area and energy: :mod:`ringbuckle.model.energy`);
* :mod:`~ringbuckle.analysis.runs`: run files paired with the plan's specs;
* :mod:`~ringbuckle.analysis.tables`: one builder per ``tabulate_*`` rule;
* :mod:`~ringbuckle.analysis.claims`: every quantitative claim of the paper, measured;
* :mod:`~ringbuckle.analysis.provenance`: ``provenance.json``;
* :mod:`~ringbuckle.analysis.rules`: the entry point of the analysis rules.
"""
