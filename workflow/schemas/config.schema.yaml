$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the ringbuckle pipeline (workflow/config/paper.yaml is the
  paper's resolution; workflow/config/smoke.yaml the reduced one for CI).
  Every key has a type, a range, a default and a description; unknown keys are
  rejected. Non-finite numbers (.nan, .inf) are rejected by the Snakefile right
  after this schema (JSON Schema cannot express "finite").
type: object
additionalProperties: false

$defs:
  pressure:
    type: number
    minimum: 0
    maximum: 10000
    description: dimensionless pressure P = p a^3 / B (eqn:Pdefn)
  pressures:
    type: array
    items: {$ref: "#/$defs/pressure"}
    minItems: 1
    uniqueItems: true
  nodes:
    type: integer
    minimum: 8
    maximum: 65536
    description: number of grid nodes N around the ring (Appendix A)
  dt:
    type: number
    exclusiveMinimum: 0
    maximum: 1
    description: time step of BDF2 (Appendix A)
  resolution:
    type: object
    additionalProperties: false
    required: [nodes, dt]
    properties:
      nodes: {$ref: "#/$defs/nodes"}
      dt: {$ref: "#/$defs/dt"}
  mode:
    type: integer
    minimum: 2
    maximum: 64
    description: mode number n (number of lobes)
  times:
    type: array
    items: {type: number, minimum: 0}
    minItems: 1

properties:
  root:
    type: string
    minLength: 1
    default: "."
    description: >
      directory below which runs/, results/, figures/ and logs/ are written
      ("." for the paper build; the smoke build uses "smoke" and never touches
      the committed results/ and figures/)

  allow_outside_root:
    type: boolean
    default: false
    description: >
      allow a root that resolves outside the working directory (an absolute
      path such as /scratch/me/build, or ../other); refused by default, so a
      typo such as root=/ cannot make the build write /results

  solver:
    type: object
    additionalProperties: false
    default: {}
    description: options passed to every `ringbuckle simulate`
    properties:
      start:
        type: string
        enum: [consistent, paper]
        default: consistent
        description: >
          consistent = project the initial shape onto the discrete constraint
          (no force spike); paper = the paper's literal start (eq:Init_Conditions)
      continue_after_contact:
        type: boolean
        default: false
        description: run on through self-contact instead of stopping there
      contact_distance:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: self-contact tolerance (null = the solver's default)
      stepping:
        type: string
        enum: [fixed, adaptive]
        default: fixed
        description: >
          fixed = every run takes steps of its dt; adaptive = error-controlled
          BDF2 (`ringbuckle simulate --rtol`, dt = the first step) for every run
          except those whose study is the time step (Fig. 10's (N, dt) pairs and
          the time schemes of Fig. 11), with the tolerance rtol[init]
      dense_output:
        type: boolean
        default: true
        description: >
          with stepping adaptive: the noise runs that save a frame every dt (the
          coarsening, loading-rate and high-P ensemble runs) take error-controlled
          steps past their frames, which are interpolated (`ringbuckle simulate
          --dense`: BDF2's quadratic through its last three levels, the positions
          put on the length constraint); false = those runs take fixed steps of dt
      dense_dt_max:
        type: number
        minimum: 1
        default: 2.0
        description: >
          the largest step of those runs, in units of their dt. The error norm sees the
          modes up to its cutoff; the contact and the crests are made of higher ones:
          uncapped (rtol 1e-2) the contact came 0.8-4.7 % early at P = 64-256, at 2 dt
          within 0.05-0.4 % of the converged time, in half the steps of dt
      rtol:
        type: object
        additionalProperties: false
        default: {noise: 1.0e-2, mode: 1.0e-5}
        description: relative tolerance of the shape per kind of run (with stepping adaptive)
        properties:
          noise:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 1.0e-2
            description: >
              noise runs: their answers are lobe counts and times (first
              visibility, contact) to 1 %
          mode:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 1.0e-5
            description: >
              seeded runs: growth rates, alpha(t) and lambda(s, t) against the
              theory to better than the N = 256 spatial error (0.5 %)
      quiet:
        type: boolean
        default: true
        description: suppress the solver's progress bar in the logs
      steps_per_job:
        type: integer
        minimum: 0
        maximum: 100000000
        default: 20000
        description: >
          pack the runs into simulate jobs of about this many fixed time steps
          (N = 256-equivalent, t_end / dt x N / 256; ringbuckle.pipeline.batches),
          each job one process; 0 = one job per run. Does not change any result

  resolution:
    $ref: "#/$defs/resolution"
    default: {nodes: 256, dt: 0.001}
    description: default grid and time step of every run (paper - N = 256, dt = 1e-3)

  noise:
    type: object
    additionalProperties: false
    default: {}
    description: the noisy initial circle of the noise runs (eq:Init_Conditions)
    properties:
      eps:
        type: number
        minimum: 0
        maximum: 0.5
        default: 0.005
        description: amplitude of the uniform noise on the radius (eq:Init_Conditions)
      scheme:
        type: string
        enum: [bdf2, rattle]
        default: bdf2
        description: >
          time scheme of the noise runs of Figs 3 and 4 (zoology, mode_selection):
          bdf2 (the paper's, error-controlled with solver.stepping adaptive) or rattle
          (the geometric integrator, ringbuckle.integrate.rattle; fixed steps at
          resolution.dt, its inner step below its stability limit Delta s^2 / 2)

  zoology:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 3 - noise runs for several pressures up to first self-contact
    properties:
      pressures:
        $ref: "#/$defs/pressures"
        default: [8, 16, 32, 64, 128, 256]
        description: pressures of the panels of Fig. 3
      seed: {type: integer, minimum: 0, default: 0, description: noise seed}
      sigma_t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 12
        description: run to t_end = sigma_t_end / sigma_max(P) unless self-contact stops it first
      snapshots:
        type: integer
        minimum: 2
        maximum: 100000
        default: 200
        description: about this many saved frames per run
      profiles:
        type: integer
        minimum: 2
        maximum: 50
        default: 8
        description: profiles drawn per panel of Fig. 3
      to_contact:
        type: array
        items: {$ref: "#/$defs/pressure"}
        uniqueItems: true
        default: []
        description: >
          panels (of pressures) run as the coarsening runs instead (to the first
          self-contact, coarsening.sigma_t_end, every coarsening.save_every-th step)

  mode_selection:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 4 - observed mode number of noise runs vs P
    properties:
      pressures:
        $ref: "#/$defs/pressures"
        default: [3.5, 5, 8, 12, 16, 24, 32, 48, 64, 90, 128, 180, 256, 300]
        description: pressures (the paper's range is 3 to about 300)
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2]
        description: noise seeds per pressure (their spread is shown)
      sigma_t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 12
        description: run to t_end = sigma_t_end / sigma_max(P) unless self-contact stops it first
      snapshots:
        type: integer
        minimum: 2
        maximum: 100000
        default: 200
        description: about this many saved frames per run
      visible_threshold:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.02
        description: >
          the instability is "first visible" when the largest radial deviation
          from the mean radius (in units of a) reaches this; the lobes are
          counted at that instant (ringbuckle.analysis.measure.visible_time)

  experiment:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 2 - the paper's physical ring, simulated from noise
    properties:
      youngs: {type: number, exclusiveMinimum: 0, default: 42000.0, description: "Young's modulus E (Pa)"}
      density: {type: number, exclusiveMinimum: 0, default: 1000.0, description: "density rho (kg/m^3)"}
      radius: {type: number, exclusiveMinimum: 0, default: 0.024, description: "ring radius a (m)"}
      thickness: {type: number, exclusiveMinimum: 0, default: 0.001, description: "cross-section side h (m)"}
      section: {type: string, enum: [square, circle], default: square, description: cross-section shape}
      tension: {type: number, exclusiveMinimum: 0, default: 0.0265, description: "soap-film tension gamma (N/m), the line load"}
      t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.1
        description: end time in units of t* (the paper's last frame is t/t* = 0.1)
      seed: {type: integer, minimum: 0, default: 0, description: noise seed}
      snapshots: {type: integer, minimum: 2, maximum: 100000, default: 100, description: about this many saved frames}
      frames:
        type: integer
        minimum: 2
        maximum: 20
        default: 6
        description: frames of the time series drawn in Fig. 2

  seeded:
    type: object
    additionalProperties: false
    default: {}
    description: Figs 6-9 - runs seeded with the weakly nonlinear shape (eqn:WNA_IC)
    properties:
      alpha0:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.01
        description: initial amplitude alpha(0) (the paper uses 0.01)
      save_every:
        type: integer
        minimum: 1
        default: 10
        description: save every k-th step
      area_alpha_max:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.2
        description: fit the area error slope (Fig. 8c) for alpha up to this value
      area_check_nodes:
        type: array
        items:
          type: integer
          minimum: 8
        minItems: 1
        default: [128]
        description: coarser grids on which the Fig. 8 runs are repeated, to show that the alpha^2 part of the area error falls as N^-2
      modes:
        type: array
        minItems: 1
        description: one entry per mode number
        default:
          - {n: 2, shape_pressure: 3.5, delta_pressures: [0.1, 0.25, 0.5, 0.75], t_end: 10.0,
             shape_times: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]}
          - {n: 3, shape_pressure: 8.7, delta_pressures: [0.1, 0.25, 0.5, 0.75], t_end: 6.0,
             shape_times: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]}
        items:
          type: object
          additionalProperties: false
          required: [n, shape_pressure, delta_pressures, t_end, shape_times]
          properties:
            n: {$ref: "#/$defs/mode"}
            shape_pressure:
              $ref: "#/$defs/pressure"
              description: pressure of the shape comparison, Fig. 6 (3.5 for n = 2, 8.7 for n = 3)
            delta_pressures:
              type: array
              items: {type: number, exclusiveMinimum: 0, maximum: 100}
              minItems: 1
              description: Delta P = P - p_n of the amplitude comparison, Fig. 7
            t_end: {type: number, exclusiveMinimum: 0, maximum: 1000, description: end time of these runs}
            shape_times:
              $ref: "#/$defs/times"
              description: instants of the shapes of Fig. 6
      lambda_mode:
        $ref: "#/$defs/mode"
        default: 3
        description: mode of Fig. 9 (its shape_pressure is used, 8.7)
      lambda_times:
        $ref: "#/$defs/times"
        default: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
        description: instants of lambda(s, t) in Fig. 9

  growth:
    type: object
    additionalProperties: false
    default: {}
    description: growth_rates.csv - small-amplitude seeded runs against eq:Sigma
    properties:
      alpha0: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.0001, description: "initial amplitude alpha(0)"}
      sigma_t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 50
        default: 5
        description: run to t_end = sigma_t_end / sigma (alpha grows by about cosh(5) = 74)
      save_every: {type: integer, minimum: 1, default: 5, description: save every k-th step}
      cases:
        type: array
        minItems: 1
        default: [{n: 2, pressure: 3.5}, {n: 3, pressure: 8.7}]
        description: (mode, pressure) pairs; the pressure must exceed p_n = n^2 - 1
        items:
          type: object
          additionalProperties: false
          required: [n, pressure]
          properties:
            n: {$ref: "#/$defs/mode"}
            pressure: {$ref: "#/$defs/pressure"}
      resolutions:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/resolution"}
        default: [{nodes: 256, dt: 0.001}]
        description: (N, dt) of the growth runs

  length:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 10 - length error |l - 2 pi| / 2 pi (eq:elltj); shares the Fig. 3 runs
    properties:
      pressures:
        $ref: "#/$defs/pressures"
        default: [8, 32, 128]
        description: pressures of panel (a), at the default resolution
      resolution_pressure:
        $ref: "#/$defs/pressure"
        default: 128
        description: pressure of panel (b)
      resolutions:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/resolution"}
        default: [{nodes: 128, dt: 0.005}, {nodes: 128, dt: 0.001}, {nodes: 256, dt: 0.001}]
        description: (N, dt) of panel (b)

  loading_rate:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Fig. 14 - the mode selected under a ramp P(t) = P_f min(t/tau, 1)
      (ringbuckle simulate --ramp-time), against tau sigma_max(P_f)
    properties:
      pressures:
        $ref: "#/$defs/pressures"
        default: [32, 128, 256]
        description: final pressures P_f (each > 3, so that the ring buckles)
      tau_sigma_min: {type: number, exclusiveMinimum: 0, default: 0.01, description: smallest tau sigma_max(P_f)}
      tau_sigma_max: {type: number, exclusiveMinimum: 0, default: 100, description: largest tau sigma_max(P_f)}
      tau_sigma_count:
        type: integer
        minimum: 2
        maximum: 200
        default: 13
        description: values of tau sigma_max, log-spaced from tau_sigma_min to tau_sigma_max
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2, 3, 4, 5, 6, 7]
        description: noise seeds per (P_f, tau)
      nodes: {type: integer, minimum: 8, maximum: 4096, default: 128, description: N of the sweep's runs}
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 1.0e-3, description: time step of the sweep's runs}
      margin_sigma:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 8
        description: run to t_end = tau + margin_sigma / sigma_max(P_f) unless self-contact stops it first
      frame_sigma:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.1
        description: frame spacing in growth times 1/sigma_max(P_f) (at least one step)
      prediction_seeds:
        type: integer
        minimum: 1
        maximum: 10000
        default: 64
        description: seeds of the linear prediction's median and quartiles (loading_rate_prediction.csv)
      prediction_points:
        type: integer
        minimum: 2
        maximum: 1000
        default: 25
        description: values of tau sigma_max of the prediction, log-spaced over the sweep's range

  mode_statistics:
    type: object
    additionalProperties: false
    default: {}
    description: seed ensembles of noise runs, the lobe count against n* and the linear prediction
    properties:
      pressures:
        oneOf: [{type: "null"}, {$ref: "#/$defs/pressures"}]
        default: null
        description: pressures of the ensemble; null = mode_selection.pressures
      seeds: {type: integer, minimum: 1, maximum: 10000, default: 16, description: "seeds 0..seeds-1 per pressure"}
      sigma_t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 8
        description: run to sigma_t_end / sigma_max(P) (or the first self-contact); the count is read at first visibility
      snapshots: {type: integer, minimum: 2, maximum: 100000, default: 200, description: about this many saved frames per run}
      steps_per_growth_time:
        oneOf: [{type: "null"}, {type: integer, minimum: 4, maximum: 100000}]
        default: 64
        description: dt = max(resolution.dt, 1/(m sigma_max(P))) (coarser steps at low P only); null = resolution.dt
      thresholds:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 1
        uniqueItems: true
        default: [0.01, 0.02, 0.05]
        description: visibility thresholds of the sensitivity rows (the runs reread)
      prediction_seeds: {type: integer, minimum: 1, maximum: 1000000, default: 1000, description: seeds of the no-solver predicted distribution}
      nodes_check:
        type: object
        additionalProperties: false
        default: {}
        description: N-sensitivity subset (the ensemble's runs with only N changed)
        properties:
          nodes: {type: integer, minimum: 8, maximum: 65536, default: 128, description: N of the subset}
          pressures:
            type: array
            items: {$ref: "#/$defs/pressure"}
            uniqueItems: true
            default: []
            description: pressures of the subset
          seeds: {type: integer, minimum: 0, maximum: 10000, default: 4, description: "seeds 0..seeds-1"}
      spread_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.05
        description: >-
          the converged N of a pressure is the coarsest whose sigma_h error (theory.discrete) on n*-1, n*, n*+1
          stays below this fraction of their growth-rate spread (the N of the converged blocks are checked against it)
      converged:
        type: array
        default: []
        description: converged ensembles, the ensemble's runs with only N changed (the same resampled noise)
        items:
          type: object
          additionalProperties: false
          required: [nodes, pressures, seeds]
          properties:
            nodes: {type: integer, minimum: 8, maximum: 65536, description: N of the block}
            pressures:
              type: array
              items: {$ref: "#/$defs/pressure"}
              uniqueItems: true
              description: pressures of the block
            seeds: {type: integer, minimum: 0, maximum: 10000, description: "seeds 0..seeds-1"}
      eps_variants:
        type: object
        additionalProperties: false
        default: {}
        description: "the ensemble's seeds at other noise amplitudes eps (eq:Init_Conditions), the linear prediction beside each"
        properties:
          eps:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 0.1}
            uniqueItems: true
            default: []
            description: noise amplitudes beside noise.eps
          pressures:
            type: array
            items: {$ref: "#/$defs/pressure"}
            uniqueItems: true
            default: []
            description: pressures of the variants
          seeds: {type: integer, minimum: 0, maximum: 10000, default: 0, description: "seeds 0..seeds-1"}
          sigma_t_end:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 10
            description: "run length in growth times (longer than the ensemble's: a smaller eps is visible later)"

  coarsening:
    type: object
    additionalProperties: false
    default: {}
    description: noise runs to the first self-contact, crests counted and tracked, mergers
    properties:
      pressures:
        $ref: "#/$defs/pressures"
        default: [64, 105, 128, 160, 200, 256, 300]
        description: pressures of the coarsening runs
      seeds: {type: integer, minimum: 1, maximum: 10000, default: 10, description: "seeds 0..seeds-1 per pressure"}
      sigma_t_end:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 40
        description: t_end = sigma_t_end / sigma_max(P); the first self-contact stops the run earlier
      save_every: {type: integer, minimum: 1, maximum: 1000, default: 1, description: save every k-th step}
      prominence:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.1
        description: a crest is a maximum of the inward displacement -d with prominence >= this x max|d|
      max_jump:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
        description: largest move of a crest between frames, in units of the mean crest spacing 2 pi / n
      min_frames: {type: integer, minimum: 1, maximum: 1000, default: 3, description: tracks shorter than this are dropped}
      example:
        type: object
        additionalProperties: false
        default: {}
        description: the run drawn in the space-time panel of fig13
        properties:
          pressure: {type: number, minimum: 0, maximum: 10000, default: 256, description: its pressure P}
          seed: {type: integer, minimum: 0, default: 0, description: noise seed}

  amplitude_equation:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 5 - the rescaled amplitude equation eq:ampEq2
    properties:
      mu_tilde:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        minItems: 1
        default: [0.001, 0.01, 0.1]
        description: values of mu~ (eqn:tmuDefn)
      points: {type: integer, minimum: 10, maximum: 100000, default: 400, description: samples per curve}

  long_time:
    type: object
    additionalProperties: false
    default: {}
    description: Fig. 11, long_time.csv - the weakly nonlinear orbit (eq:ampEq) over many periods with both time schemes
    properties:
      alpha0:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.01
        description: initial amplitude alpha(0) of the eqn:WNA_IC seed (Figs 6-9 use 0.01)
      orbits:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 5
        description: run for this many periods T = T~/sigma of the amplitude equation
      nodes: {$ref: "#/$defs/nodes", default: 128}
      dt: {$ref: "#/$defs/dt", default: 0.005}
      save_every: {type: integer, minimum: 1, default: 10, description: save every k-th step}
      schemes:
        type: array
        items: {type: string}
        minItems: 1
        uniqueItems: true
        default: [bdf2, nondissipative]
        description: time schemes to compare (ringbuckle simulate --scheme); each must be registered in ringbuckle.integrate.schemes (checked on load)
      cases:
        type: array
        minItems: 1
        default: [{n: 2, delta_pressure: 0.1}, {n: 2, delta_pressure: 0.25}, {n: 3, delta_pressure: 0.1}]
        description: (mode, P - p_n) pairs; P - p_n must be > 0 (a periodic orbit of eq:ampEq)
        items:
          type: object
          additionalProperties: false
          required: [n, delta_pressure]
          properties:
            n: {type: integer, minimum: 2, maximum: 64, description: mode number}
            delta_pressure: {type: number, exclusiveMinimum: 0, maximum: 10, description: "P - p_n, p_n = n^2 - 1"}
      check_case:
        type: integer
        minimum: 0
        default: 1
        description: index into cases of the case repeated at check_nodes (N-independence)
      check_nodes: {$ref: "#/$defs/nodes", default: 256}
      perturb_amplitudes:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3}
        minItems: 1
        uniqueItems: true
        default: [1.0e-8, 1.0e-9, 1.0e-10]
        description: "amplitudes at which every mode m != n unstable at a case's P (eq:Sigma) is seeded explicitly (ringbuckle simulate --perturb m:a); the first is the long_time run's, all form the long_time_seed group"
