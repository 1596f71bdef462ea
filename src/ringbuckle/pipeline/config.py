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
