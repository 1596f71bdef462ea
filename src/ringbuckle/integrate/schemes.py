"""The registry of time schemes: ``--scheme`` name -> stepper class.

A scheme is one module with a :class:`~ringbuckle.integrate.base.TimeStepper`
subclass that states its own facts (``name``, ``start_up``, ``error_estimate``),
plus one line here. The default is the paper's BDF2.
"""

from __future__ import annotations

from .bdf2 import BDF2Stepper
from .rattle import RattleStepper
from .trapezoidal import NondissipativeStepper

SCHEMES = {cls.name: cls for cls in (
    BDF2Stepper,
    NondissipativeStepper,
    RattleStepper,
)}
#: other spellings accepted on input, and the scheme they mean
ALIASES = {"trapezoidal": "nondissipative"}
DEFAULT = "bdf2"


def scheme_name(name: str) -> str:
    """The registered name of ``name`` (an alias resolved); ``ValueError`` if unknown."""
    name = ALIASES.get(name, name)
    if name not in SCHEMES:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, got {name!r}")
    return name
