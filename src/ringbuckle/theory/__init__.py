"""The paper's analysis as formulas: no solver, no model (the bottom layer).

* :mod:`~ringbuckle.theory.linear`: linear stability (`eq:Sigma`, `eq:ModeSelection`);
* :mod:`~ringbuckle.theory.wna`: the weakly nonlinear analysis (`eq:ampEq`, `eq:U1`, `eq:U2`, App. B);
* :mod:`~ringbuckle.theory.units`: from a real ring to P and t*.
"""
