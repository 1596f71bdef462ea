"""Figures: tables -> .pdf and .png, one draw function per figure.

* :mod:`~ringbuckle.plotting.style`: the journal style, shared helpers, the atomic save;
* :mod:`~ringbuckle.plotting.paper`: Figs 1, 5, 6, 7, 9 (the schematic and the seeded modes);
* :mod:`~ringbuckle.plotting.modes`: Figs 2, 3, 4 (noise runs: the soap-film ring, zoology, mode number);
* :mod:`~ringbuckle.plotting.area`: Fig. 8 (area change); :mod:`~ringbuckle.plotting.length`: Fig. 10;
* :mod:`~ringbuckle.plotting.long_time`: Fig. 11, the WNA orbit with both time schemes.
* :mod:`~ringbuckle.plotting.statistics`: fig12 (mode statistics), fig13 (coarsening).
* :mod:`~ringbuckle.plotting.sensitivity`: fig15 (the statistics' conclusions against N, eps, threshold).

:func:`run_rule` is what ``workflow/scripts/plot_figure.py`` calls.
"""

from __future__ import annotations


def figure_builders() -> dict:
    """rule name -> draw function, over every figure module."""
    from . import area, length, loading_rate, long_time, modes, paper, sensitivity, statistics

    return {**paper.FIGURES, **modes.FIGURES, **area.FIGURES, **length.FIGURES,
            **statistics.FIGURES,
            **sensitivity.FIGURES,
            **loading_rate.FIGURES,
            **long_time.FIGURES}


def run_rule(rule, inputs, outputs, config):
    """Draw the figure of a ``plot_*`` rule and save it as .pdf and .png."""
    import matplotlib.pyplot as plt
    import pandas as pd

    from .style import save, style

    builders = figure_builders()
    if rule not in builders:
        raise ValueError(f"no figure for rule {rule!r}")
    style()
    tables = {k: pd.read_csv(v) for k, v in inputs.items()}
    fig = builders[rule](tables, config)
    for key in ("pdf", "png"):
        save(fig, outputs[key])
    plt.close(fig)
