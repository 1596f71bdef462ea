"""The frames a run records: the one formula of the saved times, shared by the predictions and studies."""

from __future__ import annotations

import numpy as np

__all__ = ["frame_times"]


def frame_times(t_end, dt, save_every) -> np.ndarray:
    """The frame times of a fixed-step run: t = 0, every ``save_every``-th step and the last step.

    What :func:`ringbuckle.integrate.run.simulate` records with ``steps = round(t_end / dt)``
    steps (at least one); a run stopped early (self-contact) holds a prefix of them.
    """
    steps = max(1, int(round(t_end / dt)))
    j = np.arange(0, steps + 1, int(save_every))
    if j[-1] != steps:
        j = np.append(j, steps)
    return j * float(dt)
