# The paper's resolution: `snakemake -j2` rebuilds every figure (figures/) and
# table (results/) of Kodio, Goriely & Vella from this file. Every key is
# described (type, range, default) in workflow/schemas/config.schema.yaml.

root: "."                 # write runs/, results/, figures/, logs/ below the repository itself

solver:                   # options of every `ringbuckle simulate` call
  start: consistent       # project the initial shape onto the discrete constraint (no force spike at t = 0)
  continue_after_contact: false  # stop each run at the first self-contact (the model has no contact force)
  contact_distance: null  # self-contact tolerance; null = the solver's default
  stepping: adaptive      # error-controlled BDF2 (dt = first step), except Fig. 10 and Fig. 11; fixed = the paper's dt everywhere
  dense_output: true      # noise runs with a frame every dt: steps past the frames, frames interpolated (false: fixed steps)
  dense_dt_max: 2.0       # their largest step, in units of dt (the contact's modes are above the error norm's cutoff)
  rtol:                   # tolerances of the adaptive steps, per kind of run
    noise: 1.0e-2         # noise runs: lobe counts, first-visible and contact times to 1 %
    mode: 1.0e-5          # seeded runs: growth rates to 0.03 % (benchmarks/adaptive.py)
  quiet: true             # no progress bar in the logs
  steps_per_job: 40000    # runs packed into jobs of ~40000 fixed N = 256 steps (one process each, 25 jobs); 0 = a job per run

resolution:               # grid and time step of every run unless a section says otherwise
  nodes: 256              # N, as in the caption of Fig. 3
  dt: 1.0e-3              # Delta t, as in the caption of Fig. 3

noise:                    # the noisy initial circle, eq:Init_Conditions
  eps: 5.0e-3             # epsilon, as in the caption of Fig. 3
  scheme: bdf2            # time scheme of the Fig. 3 and 4 runs: bdf2 (the paper's) or rattle (geometric, fixed steps)

zoology:                  # Fig. 3: ring profiles coloured by time, one panel per pressure
  pressures: [8, 16, 32, 64, 128, 256]  # mode 2 up to mode 11; includes the paper's P = 256 panel
  seed: 0                 # noise seed of these runs
  sigma_t_end: 12         # run for 12 linear growth times 1/sigma_max(P), or until the first self-contact if sooner
  snapshots: 200          # frames saved per run
  profiles: 8             # profiles drawn per panel
  to_contact: [128, 256]  # these panels run as the coarsening runs, to the first self-contact (the crests merge, §III.D)

mode_selection:           # Fig. 4: observed lobe number against P
  pressures: [3.5, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 80, 105, 128, 160, 200, 256, 300]  # 3 to 300, every switch of n* from 2 to 12
  seeds: [0, 1, 2]        # three noise realisations per pressure
  sigma_t_end: 12         # same stopping rule as Fig. 3, so seed-0 runs are shared with it
  snapshots: 200          # frames saved per run (enough to find the first visible instant)
  visible_threshold: 0.02 # max radial deviation (2 % of a) at which the instability counts as "first visible"

experiment:               # Fig. 2: the paper's soap-film ring, simulated
  youngs: 42000.0         # E = 42 kPa
  density: 1000.0         # rho of the elastomer (gives t* = 0.31 s as in the paper)
  radius: 0.024           # a = 24 mm
  thickness: 1.0e-3       # h = 1 mm
  section: square         # square cross-section (the paper's circular I = A^2/4pi would give P = 110)
  tension: 0.0265         # gamma = 26.5 mN/m, giving P = 105
  t_end: 0.1              # the paper's last frame, t/t* = 0.1
  seed: 0                 # noise seed
  snapshots: 100          # frames saved
  frames: 6               # frames drawn

seeded:                   # Figs 6-9: runs seeded with the weakly nonlinear shape eqn:WNA_IC
  alpha0: 0.01            # alpha(0), as in the paper
  save_every: 10          # save every 10th step (Delta t_save = 0.01)
  area_alpha_max: 0.2     # Fig. 8c: fit the slope of the area error for alpha <= 0.2
  area_check_nodes: [128] # Fig. 8 runs repeated at N = 128: the alpha^2 part of the area error must fall as N^-2
  modes:                  # one entry per mode
    - n: 2                # mode 2, p_2 = 3
      shape_pressure: 3.5 # Fig. 6a
      delta_pressures: [0.1, 0.25, 0.5, 0.75]  # Fig. 7a: P = 3.1, 3.25, 3.5, 3.75
      t_end: 10.0         # beyond the first maximum of alpha for Delta P = 0.1 (t ~ 8)
      shape_times: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]  # Fig. 6a, delta t = 0.5
    - n: 3                # mode 3, p_3 = 8
      shape_pressure: 8.7 # Fig. 6b, Fig. 8, Fig. 9
      delta_pressures: [0.1, 0.25, 0.5, 0.75]  # Fig. 7b: P = 8.1, 8.25, 8.5, 8.75
      t_end: 6.0          # beyond the first maximum of alpha for Delta P = 0.1 (t ~ 3.5)
      shape_times: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]  # Fig. 6b, delta t = 0.25
  lambda_mode: 3          # Fig. 9 is at P = 8.7, n = 3
  lambda_times: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]  # Fig. 9: 1/2 <= t <= 2 every 1/4

growth:                   # growth_rates.csv: linear growth rate against eq:Sigma
  alpha0: 1.0e-4          # small seed, so the run stays linear
  sigma_t_end: 5          # run for 5 growth times (alpha grows about 74-fold, to ~0.007)
  save_every: 5           # save every 5th step
  cases:                  # (n, P): the paper's mode-2 and mode-3 cases (Figs 6-8)
    - {n: 2, pressure: 3.5}  # sigma = 1.0954
    - {n: 3, pressure: 8.7}  # sigma = 2.2450
  resolutions:            # (N, dt) of the growth runs: the error should fall as N^-2
    - {nodes: 128, dt: 1.0e-3}
    - {nodes: 256, dt: 1.0e-3}

length:                   # Fig. 10: relative length error, eq:elltj
  pressures: [8, 32, 128] # panel (a), at N = 256, dt = 1e-3 (the Fig. 3 runs)
  resolution_pressure: 128  # panel (b)
  resolutions:            # panel (b): (N, dt) as in the paper
    - {nodes: 128, dt: 5.0e-3}
    - {nodes: 128, dt: 1.0e-3}
    - {nodes: 256, dt: 1.0e-3}

mode_statistics:          # mode selection as statistics (fig12, mode_statistics*.csv)
  pressures: null         # null = Fig. 4's mode_selection.pressures
  seeds: 16               # seeds 0..15 per pressure (0-2 are the Fig. 4 runs, shared)
  sigma_t_end: 8          # the count is read at first visibility, sigma_max t ~ 3-7 (linear prediction, 1000 seeds)
  snapshots: 200          # frames saved per run
  steps_per_growth_time: 64  # dt = max(resolution.dt, 1/(64 sigma_max)): coarser steps only for P < 28 (sigma_max < 15.6); null = resolution.dt
  thresholds: [0.01, 0.02, 0.05]  # visibility thresholds of the sensitivity rows (the same runs, reread)
  prediction_seeds: 1000  # seeds of the no-solver predicted distribution P(n | P)
  nodes_check:            # N-sensitivity subset: the same runs with only N changed
    nodes: 128            # against resolution.nodes
    pressures: [12, 32, 105, 256]  # a few pressures across the range
    seeds: 4              # seeds 0..3
  spread_fraction: 0.05   # converged N: sigma_h error on n*-1..n*+1 below 5 % of their rate spread (theory.discrete.coarsest_nodes): 256 at P = 105, 512 at 128-300 (0.2 keeps 256 everywhere)
  converged:              # the P >= 105 ensembles on finer grids, the same noise resampled (noise_nodes), seed by seed against N = 256
    - {nodes: 512, pressures: [105, 128, 160, 200, 256, 300], seeds: 16}  # 512: what spread_fraction 0.05 needs at P >= 128 (105: the check)
    - {nodes: 1024, pressures: [256, 300], seeds: 8}  # is 512 converged? (sigma_h error on n*+-1 at 512: 0.05-0.06 %)
  eps_variants:           # what the paper fixes by hand: the noise amplitude of eq:Init_Conditions
    eps: [1.0e-3, 2.0e-2] # beside noise.eps = 5e-3
    pressures: [32, 105, 256]  # n* = 4, 7, 11
    seeds: 16             # the ensemble's seeds, the same uniform numbers scaled
    sigma_t_end: 10       # run length in growth times of the variants

coarsening:               # crest mergers up to the first self-contact (fig13, coarsening*.csv)
  pressures: [64, 105, 128, 160, 200, 256, 300]  # the high-mode end of Fig. 4
  seeds: 10               # seeds 0..9 per pressure
  sigma_t_end: 40         # t_end = 40 / sigma_max: generous, the first self-contact stops every run (sigma_max t ~ 10-16)
  save_every: 1           # every step saved, to see each merger
  prominence: 0.1         # a crest is a maximum of -d with prominence >= 0.1 max|d|
  max_jump: 0.5           # a crest moves at most half the mean crest spacing between two frames
  min_frames: 3           # shorter tracks are prominence flicker, dropped
  example:                # the run of the space-time panel and the merger shapes
    pressure: 256         # the paper's P = 256 panel
    seed: 0               # = Fig. 3's seed

amplitude_equation:       # Fig. 5: the rescaled amplitude equation eq:ampEq2 (theory only)
  mu_tilde: [1.0e-3, 1.0e-2, 1.0e-1]  # the paper's three values
  points: 400             # samples per curve

loading_rate:             # Fig. 14: mode selected under a ramp P(t) = P_f min(t/tau, 1)
  pressures: [32, 128, 256]  # final pressures P_f: n* = 4, 8, 11
  tau_sigma_min: 0.01     # fastest ramp, tau sigma_max = 1e-2 (the sudden limit)
  tau_sigma_max: 100      # slowest ramp, tau sigma_max = 1e2 (towards the quasi-static limit n = 2)
  tau_sigma_count: 13     # 13 log-spaced values, the grid of analysis.ramp.TAU_SIGMA_GRID
  seeds: [0, 1, 2, 3, 4, 5, 6, 7]  # 8 noise seeds per (P_f, tau): 312 runs
  nodes: 128              # N = 128: ~0.7 ms/step, the 312 runs cost ~1-2 min of solver time (N = 256 would double it)
  dt: 1.0e-3              # the paper's time step
  margin_sigma: 8         # t_end = tau + 8 / sigma_max (visible by tau + 4.6 / sigma_max in the prediction)
  frame_sigma: 0.1        # a frame every 0.1 growth times (at least every step): visibility interpolated, lobes read on the next frame
  prediction_seeds: 64    # the prediction's median and quartiles over 64 seeds
  prediction_points: 25   # on 25 values of tau sigma_max
long_time:                # Fig. 11, long_time.csv: the WNA orbit over many periods, BDF2 vs the nondissipative scheme
  alpha0: 0.01            # alpha(0), the Figs 6-9 seed (eqn:WNA_IC)
  orbits: 5               # run for 5 periods T = T~/sigma of the amplitude equation (eq:ampEq)
  nodes: 128              # N = 128 (the check case is repeated at check_nodes)
  dt: 5.0e-3              # Delta t; the orbit is slow (sigma < 1), BDF2's loss per step ~ (omega dt)^4 / 4
  save_every: 10          # saved frames every 0.05
  schemes: [bdf2, nondissipative, rattle]  # the paper's BDF2, the trapezoidal rule (a negative result: unstable on long runs) and RATTLE (integrate/rattle.py: symplectic)
  cases:                  # (n, P - p_n), seeded as Figs 6-9
    - {n: 2, delta_pressure: 0.1}   # P = 3.1, alpha_max = 0.28, T = 19.3
    - {n: 2, delta_pressure: 0.25}  # P = 3.25, alpha_max = 0.44, T = 13.4
    - {n: 3, delta_pressure: 0.1}   # P = 8.1, alpha_max = 0.096, T = 8.7 (mode 2 is unstable too at this P)
  check_case: 1           # n = 2, Delta P = 0.25 repeated at check_nodes: the conclusions do not depend on N
  check_nodes: 256        # N of the check
  perturb_amplitudes: [1.0e-8, 1.0e-9, 1.0e-10]  # modes m != n unstable at P (eq:Sigma: mode 2 at P = 8.1; none at 3.1, 3.25) seeded explicitly (--perturb m:a), the first in long_time, all in long_time_seed
