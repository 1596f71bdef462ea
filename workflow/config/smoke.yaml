# Smoke build for CI: every figure and table of the paper at reduced resolution,
# in a few minutes, written below smoke/ (never into results/ or figures/).
#   snakemake -j2 --configfile workflow/config/smoke.yaml
# Same keys as paper.yaml (a test checks it), so nothing is inherited silently.

root: smoke               # everything goes below smoke/

solver:                   # options of every `ringbuckle simulate` call
  start: consistent       # consistent start, as in the paper build
  continue_after_contact: false  # stop at the first self-contact
  contact_distance: null  # the solver's default tolerance
  stepping: adaptive      # as the paper build: error-controlled BDF2 except Fig. 10 and Fig. 11
  dense_output: true      # as the paper build: noise runs with a frame every dt interpolate their frames
  dense_dt_max: 2.0       # their largest step, in units of dt
  rtol:                   # tolerances of the adaptive steps, per kind of run
    noise: 1.0e-2         # noise runs: lobe counts, first-visible and contact times to 1 %
    mode: 1.0e-5          # seeded runs: growth rates to 0.03 % (benchmarks/adaptive.py)
  quiet: true             # no progress bar in the logs
  steps_per_job: 20000    # runs packed into jobs of ~20000 fixed N = 256 steps (one process each); 0 = a job per run

resolution:               # coarse grid and step
  nodes: 64               # N = 64
  dt: 4.0e-3              # Delta t = 4e-3

noise:                    # eq:Init_Conditions
  eps: 5.0e-3             # as in the paper
  scheme: bdf2            # time scheme of the Fig. 3 and 4 runs: bdf2 (the paper's) or rattle (geometric, fixed steps)

zoology:                  # Fig. 3
  pressures: [8, 32, 128] # three panels (shared with Fig. 10a)
  seed: 0                 # noise seed
  sigma_t_end: 12         # 12 growth times, or first contact
  snapshots: 100          # frames saved per run
  profiles: 6             # profiles drawn per panel
  to_contact: [128]       # this panel runs as a coarsening run, to the first self-contact

mode_selection:           # Fig. 4
  pressures: [4, 8, 32, 128]  # a few pressures, n* = 2, 2, 4, 8
  seeds: [0, 1]           # two seeds
  sigma_t_end: 12         # same rule as Fig. 3, so seed-0 runs are shared
  snapshots: 100          # frames saved per run
  visible_threshold: 0.02 # max radial deviation that counts as visible

experiment:               # Fig. 2
  youngs: 42000.0         # E = 42 kPa
  density: 1000.0         # rho
  radius: 0.024           # a = 24 mm
  thickness: 1.0e-3       # h = 1 mm
  section: square         # square section
  tension: 0.0265         # gamma = 26.5 mN/m
  t_end: 0.1              # t/t* = 0.1
  seed: 0                 # noise seed
  snapshots: 25           # frames saved
  frames: 6               # frames drawn

seeded:                   # Figs 6-9
  alpha0: 0.01            # alpha(0)
  save_every: 5           # save every 5th step
  area_alpha_max: 0.2     # fit range of Fig. 8c
  area_check_nodes: [32]  # coarser grid for the N^-2 check of the area error
  modes:                  # one entry per mode
    - n: 2                # mode 2
      shape_pressure: 3.5 # Fig. 6a
      delta_pressures: [0.25, 0.75]  # Fig. 7a, two curves
      t_end: 6.0          # shorter than the paper build
      shape_times: [0.5, 1.5, 2.5, 3.5]  # Fig. 6a
    - n: 3                # mode 3
      shape_pressure: 8.7 # Fig. 6b, 8, 9
      delta_pressures: [0.5]  # Fig. 7b, one curve
      t_end: 2.5          # up to about the first maximum of alpha
      shape_times: [0.5, 1.0, 1.5, 2.0]  # Fig. 6b
  lambda_mode: 3          # Fig. 9 at P = 8.7
  lambda_times: [0.5, 1.0, 1.5, 2.0]  # Fig. 9

growth:                   # growth_rates.csv
  alpha0: 1.0e-4          # small seed
  sigma_t_end: 5          # five growth times
  save_every: 2           # save every 2nd step
  cases:                  # (n, P) pairs
    - {n: 2, pressure: 3.5}  # sigma = 1.0954
    - {n: 3, pressure: 8.7}  # sigma = 2.2450
  resolutions:            # two grids, so the claims can estimate the N^-2 error (Richardson)
    - {nodes: 32, dt: 4.0e-3}
    - {nodes: 64, dt: 4.0e-3}

length:                   # Fig. 10
  pressures: [8, 32, 128] # panel (a), the Fig. 3 runs
  resolution_pressure: 128  # panel (b)
  resolutions:            # panel (b)
    - {nodes: 32, dt: 4.0e-3}
    - {nodes: 64, dt: 4.0e-3}

mode_statistics:          #
  pressures: null         # Fig. 4's pressures
  seeds: 4                # seeds 0..3 (0-1 shared with Fig. 4)
  sigma_t_end: 8          # the count is read at first visibility
  snapshots: 100          # frames saved per run
  steps_per_growth_time: 64  # coarser steps at low P
  thresholds: [0.01, 0.02, 0.05]  # sensitivity rows
  prediction_seeds: 200   # seeds of the predicted distribution
  nodes_check:            # N-sensitivity subset
    nodes: 32             # against N = 64
    pressures: [32]       # one pressure
    seeds: 2              # seeds 0..1
  spread_fraction: 0.05   # converged N from sigma_h (theory.discrete.coarsest_nodes)
  converged:              # finer-grid ensembles (same resampled noise), reduced: one pressure at twice N
    - {nodes: 128, pressures: [128], seeds: 2}
  eps_variants:           # other noise amplitudes, reduced
    eps: [2.0e-2]         # beside noise.eps
    pressures: [32]       # one pressure
    seeds: 2              # seeds 0..1
    sigma_t_end: 10       # run length in growth times of the variants

coarsening:               #
  pressures: [128, 256]   # two pressures
  seeds: 2                # seeds 0..1
  sigma_t_end: 40         # to the first self-contact
  save_every: 1           # every step
  prominence: 0.1         # crest prominence, relative to max|d|
  max_jump: 0.5           # largest crest move per frame, in crest spacings
  min_frames: 3           # shortest track kept
  example:                # space-time panel
    pressure: 256         # P = 256
    seed: 0               # seed 0

amplitude_equation:       # Fig. 5
  mu_tilde: [1.0e-3, 1.0e-2, 1.0e-1]  # the paper's values
  points: 200             # samples per curve

loading_rate:             # Fig. 14: ramped pressure
  pressures: [32, 128]    # two final pressures
  tau_sigma_min: 0.01     # fastest ramp
  tau_sigma_max: 100      # slowest ramp
  tau_sigma_count: 4      # 4 values, one per 4/3 decade
  seeds: [0, 1]           # two seeds: 16 runs
  nodes: 64               # coarse grid
  dt: 1.0e-3              # the paper's step
  margin_sigma: 8         # t_end = tau + 8 / sigma_max
  frame_sigma: 0.1        # frame spacing in growth times
  prediction_seeds: 8     # prediction over 8 seeds
  prediction_points: 7    # on 7 values
long_time:                # Fig. 11, long_time.csv, reduced
  alpha0: 0.01            # alpha(0)
  orbits: 2               # two orbit periods only
  nodes: 32               # N = 32
  dt: 1.0e-2              # Delta t = 1e-2
  save_every: 5           # saved frames every 0.05
  schemes: [bdf2, nondissipative, rattle]  # every scheme, as in the paper build
  cases:                  # one n = 2 and the n = 3 case
    - {n: 2, delta_pressure: 0.25}  # P = 3.25, T = 13.4
    - {n: 3, delta_pressure: 0.1}   # P = 8.1, T = 8.7
  check_case: 0           # the n = 2 case again at check_nodes
  check_nodes: 64         # N of the check
  perturb_amplitudes: [1.0e-8, 1.0e-9, 1.0e-10]  # modes m != n unstable at P (eq:Sigma; mode 2 in the n = 3 case) seeded explicitly at these amplitudes, as in the paper build
