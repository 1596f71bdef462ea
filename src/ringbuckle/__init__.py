"""ringbuckle: dynamic buckling of an inextensible elastic ring.

A verified replication of Kodio, Goriely & Vella, *Dynamic buckling of an
inextensible elastic ring: Linear and nonlinear analyses*.

Modules
-------
physics      the discrete system of Appendix A (residual and analytic Jacobian)
solver       BDF2 time stepping with Newton on a banded LU (run control)
initial      initial conditions (`eq:Init_Conditions`, `eq:WNA_IC`) and the
             consistent start
contact      self-contact detection
io           the run file (`RUN.npz`): atomic save, load, provenance
linear       linear stability (`eq:Sigma`, `eq:ModeSelection`)
wna          weakly nonlinear theory (`eq:ampEq`, `eq:U1`, `eq:U2`, App. B)
diagnostics  measurements on a run (alpha_num, area, length error, lobes, ...)
units        from a real ring to P and t*
"""

__version__ = "0.1.0"
