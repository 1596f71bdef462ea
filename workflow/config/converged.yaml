# Study overlay: the mode statistics on converged grids and at other noise amplitudes (issue 24).
#   snakemake -j2 --configfile workflow/config/converged.yaml     # merges into paper.yaml -> studies/converged/
# Outside the default build: its ~100 k extra N = 256-equivalent solver steps (upper bound; the
# runs stop at self-contact) break the paper build's budget (tests/test_pipeline.py: 3.5e5 steps).
# The default build keeps N = 256, where the grid's error on n*-1, n*, n*+1 is 8-19 % of their
# growth-rate spread at P >= 105 (theory.discrete; `ringbuckle theory -P 256 -N 256`).

root: "studies/converged"  # a separate tree: results/ stays the default build's

mode_statistics:          # only these keys change; the rest is paper.yaml's
  converged:              # the P >= 105 ensembles on finer grids, the same noise resampled (noise_nodes)
    - {nodes: 512, pressures: [105, 128, 160, 200, 256, 300], seeds: 16}  # 512: what spread_fraction 0.05 needs at P >= 128 (105: the check)
    - {nodes: 1024, pressures: [256, 300], seeds: 8}  # is 512 converged? (sigma_h error on n*+-1 at 512: 0.05-0.06 %)
  eps_variants:           # what the paper fixes by hand: the noise amplitude of eq:Init_Conditions
    eps: [1.0e-3, 2.0e-2] # beside noise.eps = 5e-3
    pressures: [32, 105, 256]  # n* = 4, 7, 11
    seeds: 16             # the ensemble's seeds, the same uniform numbers scaled
    sigma_t_end: 10       # eps = 1e-3 is visible ~1.6 growth times later than 5e-3
