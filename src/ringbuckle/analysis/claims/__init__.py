"""Claims: every quantitative statement of the paper, measured from the tables.

:mod:`.rows` is the row format and its verdicts (:func:`claim_row`, :class:`Verdict`,
:func:`at_most`, :func:`within`, ...: ``holds`` is computed, never passed);
:mod:`.registry` lists the modules of builders, one per topic (:mod:`.solver`,
:mod:`.modes`, :mod:`.weakly_nonlinear`, :mod:`.area`, :mod:`.lam`, :mod:`.merge`,
:mod:`.loading_rate`, :mod:`.long_time`, :mod:`.statistics`), and
builds ``claims.csv`` and ``claims.md`` (:func:`tabulate_claims`). This face only
hands on the names other code uses.
"""

from .rows import (TOL, WELL, WHY, Verdict, _claim, above, all_of, at_least, at_most, below, between,
                   claim_row, measurement, overlaps, within)
from .registry import CLAIM_BUILDERS, claim_builders, claims_markdown, tabulate_claims
from .solver import _claims_growth, _claims_length, _claims_verification
from .modes import (_claim_experiment_mode, _claims_experiment, _claims_mode_ensembles, _claims_modes,
                    _claims_sigma_dim, majority, median_interval)
from .weakly_nonlinear import (_claims_amplitude, _claims_closed_form, _claims_fig5, _claims_shapes,
                               amplitude_metrics)
from .area import _claims_area, area_error_exponent, area_error_fit, area_order_row, wna_area_truncation
from .lam import _claims_lambda, _n_peaks
from .merge import _claims_merge
