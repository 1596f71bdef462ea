"""The former name of :mod:`ringbuckle.analysis.measure`, for the callers not yet moved to it.

Every name is :mod:`~ringbuckle.analysis.measure`'s own object (``area`` is
:func:`ringbuckle.model.energy.polygon_area`); nothing is defined here. New code
imports :mod:`ringbuckle.analysis.measure`.
"""

from .measure import *  # noqa: F401,F403
from .measure import __all__ as _MEASURE
from .measure import polygon_area as area  # noqa: F401

__all__ = [*_MEASURE, "area"]
