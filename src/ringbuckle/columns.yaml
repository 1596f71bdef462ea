# Column metadata of every table the pipeline writes (results/*.csv), read by
# `ringbuckle compare` (how each column is judged), by the human-facing tables
# (claims.md, the README's generated tables: how many digits are printed) and by
# tests/test_compare.py (every column of every table is declared here, and nothing else).
# Loader and formatter: ringbuckle/columns.py.
#
# Per column:
#   kind     key | count | category | verdict | float | text
#            key: identifies the row (compare matches rows on it); count: an integer
#            (lobes, crests, steps): exact; category: a label (status, scheme): exact;
#            verdict: a claim's holds (True/False/NA): exact; text: free text, exact.
#   tol      only for floats: how the column responds to the runs' tolerance
#              exact      bit-identical (an input parameter, or arithmetic on exact counts)
#              run        the rtol of the row's run (params.rtol in provenance.json, else the
#                         rtol column of runs.csv), times `factor` (default 1); a fixed-step run
#                         (rtol null) is judged at fixed_step_rtol below. In a table without a
#                         `run` column: the largest rtol of the build's runs.
#              <number>   that relative tolerance
#            plus `atol` (default `atol` below), an absolute floor next to zeros.
#   digits   significant digits the value can be trusted to; the human-facing tables print
#            no more (the CSVs keep full precision). null: an exact input, printed as given.
#   cost     true: a cost of the computation (Newton iterations, steps, wall times) that a
#            different rounding moves without changing the answer; reported, never failing,
#            unless `ringbuckle compare --exact` or --strict-cost.
#   report_only  true: restates judged columns in words (runs.csv's message, a claim's measured
#            text): reported, not failing, except at --exact.
#   chaotic  true: the runs behind it are chaotic by design (the nonlinear coarsening, where a
#            crest track ends at a 10 % prominence crossing, so a last-bit difference can move
#            an event by a frame or add/remove one). Judged at its declared tolerance like any
#            other column, never loosened; compare marks its differences "chaotic by design".
#   why      the reason for tol/digits, where it is not obvious.
# Per table: `opt_in: true` for a table only a named target builds (snakemake geometric):
# a results folder may lack it; where it is present its columns are checked as any other's.
#
# `common` gives the spec of columns that mean the same thing in every table; a table lists
# every one of its columns, with `~` for "as in common" or its own spec.

fixed_step_rtol: 1.0e-6   # rebuilds on another CPU moved fixed-step values by <= 1.3e-7 relative (margin ~8)
atol: 1.0e-12             # round-off next to exact zeros (length_error: 0 vs 1.4e-16)

common:
  run:          {kind: key}
  claim:        {kind: key}
  check:        {kind: key}
  status:       {kind: category}
  scheme:       {kind: category}
  variant:      {kind: key}
  n:            {kind: key}
  P:            {kind: key, digits: ~}
  dP:           {kind: key, digits: ~}
  N:            {kind: key}
  nodes:        {kind: key}
  dt:           {kind: key, digits: ~}
  seed:         {kind: key}
  t:            {kind: key, digits: ~, why: "a saved instant (save interval), keyed to 9 digits"}
  s:            {kind: key, digits: ~, why: "a grid point"}
  eps:          {kind: float, tol: exact, digits: ~, why: "an input"}
  t_end:        {kind: float, tol: exact, digits: ~, why: "an input"}
  n_star:       {kind: count}
  n_c:          {kind: float, tol: 1.0e-9, digits: 4, why: "eq:ModeSelection, a formula of P"}
  sigma_max:    {kind: float, tol: 1.0e-9, digits: 5, why: "eq:Sigma maximised over integer n"}
  sigma_theory: {kind: float, tol: 1.0e-9, digits: 5, why: "eq:Sigma"}
  contact_time: {kind: float, tol: run, digits: 3, why: "detected at the save interval; ~3 digits"}
  t_last:       {kind: float, tol: run, digits: 3, why: "the contact time or t_end"}
  t_visible:    {kind: float, tol: run, factor: 2, digits: 3,
                 why: "moves by a median 0.26 %, max 1.2 %, between fixed and adaptive stepping at rtol 1e-2 (factor 2 covers the max)"}
  n_observed:   {kind: count}
  n_visible:    {kind: count}
  n_final:      {kind: count}
  sigma_t:      {kind: float, tol: exact, digits: 4, why: "sigma_max * t of saved instants"}
  x:            {kind: float, tol: run, digits: 4}
  y:            {kind: float, tol: run, digits: 4}
  alpha_wna:    {kind: float, tol: 1.0e-9, digits: 4, why: "the WNA prediction (eq:ampEq2), no solver"}
  source:       {kind: key}

tables:
  runs.csv:
    columns:
      perturb: {kind: category, why: "the explicit mode seeds of the run (n:a), as given"}
      run: ~
      init: {kind: category}
      pressure: {kind: float, tol: exact, digits: ~}
      nodes: ~
      dt: {kind: float, tol: exact, digits: ~}
      t_end: ~
      eps: ~
      seed: {kind: count}
      mode: {kind: count}
      alpha0: {kind: float, tol: exact, digits: ~}
      save_every: {kind: count}
      start: {kind: category}
      ramp_time: {kind: float, tol: exact, digits: ~}
      scheme: ~
      rtol: {kind: float, tol: exact, digits: ~}
      dense: {kind: category}
      dt_max: {kind: float, tol: exact, digits: ~}
      status: ~
      message: {kind: text, report_only: true, why: "restates contact_time (judged) in words, to 4 digits"}
      contact_time: ~
      t_last: ~
      snapshots: {kind: count, cost: true, why: "adaptive runs: saved frames follow the accepted steps"}
      steps: {kind: count, cost: true, why: "adaptive step counts move with the accept/reject decisions"}
      newton_iterations: {kind: count, cost: true}
      newton_mean_iterations: {kind: float, tol: run, cost: true, digits: 3}
      factorizations: {kind: count, cost: true}
      retries: {kind: count, cost: true}
      noise_nodes: {kind: count}

  mode_selection.csv:
    columns:
      sigma_n_star_measured: {kind: float, tol: run, digits: 3, why: "the fitted growth rate of the fastest mode n* in a noise run"}
      P: ~
      seed: ~
      n_observed: ~
      n_star: ~
      n_c: ~
      n_asymptotic: {kind: float, tol: 1.0e-9, digits: 4, why: "(P/2)^(1/2)"}
      sigma_max: ~
      sigma_observed_mode: {kind: float, tol: 1.0e-9, digits: 5, why: "eq:Sigma at the observed n"}
      sigma_measured: {kind: float, tol: run, digits: 3, why: "cosh fit of a noise run at rtol 1e-2"}
      t_visible: ~
      n_final: ~
      N: ~
      dt: ~
      eps: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  shapes_zoology.csv:
    columns:
      P: ~
      n_star: ~
      n_observed: ~
      t_visible: ~
      t: ~
      s: ~
      x: {kind: float, tol: run, digits: 3, why: "a noise run at rtol 1e-2, near contact"}
      y: {kind: float, tol: run, digits: 3, why: "a noise run at rtol 1e-2, near contact"}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  experiment.csv:
    columns:
      P: {kind: float, tol: 1.0e-9, digits: 4, why: "eqn:Pdefn from the physical inputs"}
      t_star: {kind: float, tol: 1.0e-9, digits: 4}
      bending_stiffness: {kind: float, tol: 1.0e-9, digits: 4}
      second_moment: {kind: float, tol: 1.0e-9, digits: 4}
      area_cross: {kind: float, tol: 1.0e-9, digits: 4}
      line_load: {kind: float, tol: exact, digits: ~}
      pressure_scale: {kind: float, tol: 1.0e-9, digits: 4}
      n_star: ~
      sigma_max: ~
      sigma_max_per_s: {kind: float, tol: 1.0e-9, digits: 4}
      growth_time: {kind: float, tol: 1.0e-9, digits: 4}
      n_c: ~
      n_asymptotic: {kind: float, tol: 1.0e-9, digits: 4}
      sigma_asymptotic_per_s: {kind: float, tol: 1.0e-9, digits: 4}
      eta: {kind: float, tol: 1.0e-9, digits: 4}
      youngs: {kind: float, tol: exact, digits: ~}
      density: {kind: float, tol: exact, digits: ~}
      radius: {kind: float, tol: exact, digits: ~}
      thickness: {kind: float, tol: exact, digits: ~}
      section: {kind: category}
      tension: {kind: float, tol: exact, digits: ~}
      t_end: ~
      t_visible: ~
      n_visible: ~
      n_final: ~
      N: ~
      dt: ~
      eps: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  shapes_experiment.csv:
    columns:
      P: ~
      t: ~
      s: ~
      x: ~
      y: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~
      t_ms: {kind: float, tol: 1.0e-9, digits: 3, why: "t * t_star"}
      x_mm: {kind: float, tol: run, digits: 3}
      y_mm: {kind: float, tol: run, digits: 3}

  growth_rates.csv:
    columns:
      area_rate_measured: {kind: float, tol: run, digits: 3, why: "the fitted rate of the area change (2 sigma at early times)"}
      area_alpha_max: {kind: float, tol: run, digits: 3}
      area_samples: {kind: count}
      n: ~
      P: ~
      sigma_measured: {kind: float, tol: run, digits: 4,
                       why: "cosh fit; the grid error (1e-3 relative at N = 256) leaves 3-4 digits"}
      sigma_theory: ~
      rel_error: {kind: float, tol: run, digits: 2}
      N: ~
      dt: ~
      alpha0: {kind: float, tol: exact, digits: ~}
      alpha_end: {kind: float, tol: run, digits: 4}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  amplitude.csv:
    columns:
      n: ~
      P: ~
      dP: ~
      t: ~
      alpha_num: {kind: float, tol: run, digits: 4}
      alpha_wna: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  area.csv:
    columns:
      n: ~
      P: ~
      N: ~
      t: ~
      alpha: {kind: float, tol: run, digits: 4}
      dA_over_A_num: {kind: float, tol: run, digits: 4}
      mean_radius: {kind: float, tol: run, digits: 6}
      dA_over_A_wna: {kind: float, tol: run, digits: 4}
      abs_error: {kind: float, tol: run, factor: 10, atol: 1.0e-15, digits: 2,
                  why: "a difference of two close quantities (1e-8 of 1e-4): rtol of the run on each, amplified ~10"}
      t_minus_t1pct: {kind: float, tol: run, atol: 1.0e-9, digits: 3}
      sigma_theory: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  lambda.csv:
    columns:
      n: ~
      P: ~
      t: ~
      s: ~
      lam_num: {kind: float, tol: run, digits: 4}
      lam_wna: {kind: float, tol: run, digits: 4, why: "WNA at the measured amplitude"}
      alpha_num: {kind: float, tol: run, digits: 4}
      alpha_wna: ~
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  shapes_wna.csv:
    columns:
      n: ~
      P: ~
      t: ~
      source: ~
      s: ~
      x: ~
      y: ~
      alpha_wna: {kind: float, tol: run, digits: 4, why: "fitted to the numerical amplitude"}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  length_error.csv:
    columns:
      panel: {kind: category, why: "which panel of Fig. 10 draws the run"}
      P: ~
      N: ~
      dt: ~
      t: ~
      rel_length_error: {kind: float, tol: run, atol: 1.0e-13, digits: 2,
                         why: "round-off of the length itself (~1e-16); only its order matters"}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  amplitude_equation.csv:
    columns:
      mu_tilde: {kind: key, digits: ~}
      t_tilde: {kind: key, digits: ~}
      alpha_closed: {kind: float, tol: 1.0e-9, digits: 6, why: "closed form (eq:ampEq2), double precision"}
      alpha_numeric: {kind: float, tol: 1.0e-9, digits: 6, why: "DOP853 at rtol 1e-12"}
      alpha_linear: {kind: float, tol: 1.0e-9, digits: 6}
      period: {kind: float, tol: 1.0e-9, digits: 6}
      alpha_max: {kind: float, tol: 1.0e-9, digits: 6}

  verification.csv:
    columns:
      check: ~
      reference: {kind: text}
      expected: {kind: text}
      measured: {kind: text, report_only: true,
                 why: "numbers printed by the builder to their digits: restates its runs (judged in their tables)"}
      detail: {kind: text, report_only: true, why: "as measured"}

  loading_rate.csv:
    columns:
      P_f: {kind: key, digits: ~}
      tau: {kind: key, digits: ~}
      tau_sigma: {kind: float, tol: exact, digits: 3}
      seed: ~
      n_observed: ~
      t_visible: ~
      n_predicted: {kind: count}
      t_predicted: {kind: float, tol: 1.0e-9, digits: 3, why: "linear prediction, no solver"}
      status: ~
      n_star: ~
      sigma_max: ~
      N: ~
      dt: ~
      t_end: ~
      contact_time: ~
      t_last: ~
      run: ~

  loading_rate_prediction.csv:
    columns:
      P_f: {kind: key, digits: ~}
      tau_sigma: {kind: key, digits: 3}
      tau: {kind: float, tol: exact, digits: 3}
      seeds: {kind: count}
      visible: {kind: count}
      median: {kind: float, tol: exact, digits: ~, why: "median of lobe counts"}
      q1: {kind: float, tol: exact, digits: ~}
      q3: {kind: float, tol: exact, digits: ~}
      n_star: ~
      n_quasi_static: {kind: count}
      N: ~

  long_time.csv:
    columns:
      perturb_mode: {kind: count}
      perturb_amplitude: {kind: float, tol: exact, digits: ~, why: "an input"}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~
      scheme: ~
      n: {kind: count}
      delta_pressure: {kind: float, tol: exact, digits: ~}
      pressure: {kind: float, tol: exact, digits: ~}
      nodes: {kind: count}
      dt: {kind: float, tol: exact, digits: ~}
      alpha_max_theory: {kind: float, tol: 1.0e-9, digits: 4}
      period_theory: {kind: float, tol: 1.0e-9, digits: 4}
      orbits_theory: {kind: float, tol: 1.0e-9, digits: 3}
      energy0: {kind: float, tol: run, digits: 6}
      orbit: {kind: key}
      t_peak: {kind: float, tol: run, digits: 4}
      alpha_peak: {kind: float, tol: run, digits: 4}
      period: {kind: float, tol: run, digits: 4}
      energy_change: {kind: float, tol: run, atol: 1.0e-12, digits: 2}
      peak_rel_err: {kind: float, tol: run, digits: 2}
      period_rel_err: {kind: float, tol: run, digits: 2}

  long_time_series.csv:
    columns:
      perturb_amplitude: {kind: float, tol: exact, digits: ~, why: "an input"}
      mode2_amplitude: {kind: float, tol: run, digits: 3, why: "|d_2| of the radial deviation: grows from its seed at sigma_2"}
      run: ~
      status: ~
      scheme: ~
      n: {kind: count}
      delta_pressure: {kind: float, tol: exact, digits: ~}
      nodes: {kind: count}
      t: ~
      alpha: {kind: float, tol: run, digits: 4}
      alpha_theory: {kind: float, tol: 1.0e-9, digits: 4}
      energy_change: {kind: float, tol: run, atol: 1.0e-12, digits: 2}

  mode_statistics.csv:
    columns:
      n_predicted_grid: {kind: count}
      t_predicted_grid: {kind: float, tol: 1.0e-9, digits: 3, why: "linear prediction on the grid's rates sigma_h, no solver"}
      eps: ~
      variant: ~
      P: ~
      seed: ~
      n_observed: ~
      t_visible: ~
      n_predicted: {kind: count}
      t_predicted: {kind: float, tol: 1.0e-9, digits: 3, why: "linear prediction, no solver"}
      n_star: ~
      threshold: {kind: float, tol: exact, digits: ~}
      N: ~
      noise_nodes: {kind: count}
      dt: ~
      t_end: ~
      save_every: {kind: count}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~
      n_observed_main: {kind: count}

  mode_schemes.csv:
    opt_in: true            # snakemake geometric only: a folder may lack it
    columns:
      P: ~
      seed: ~
      n_star: ~
      n_bdf2: {kind: count, why: "lobe count at first visibility, BDF2 (Fig. 4's)"}
      n_rattle: {kind: count, why: "lobe count at first visibility, RATTLE, same noise seed"}
      agreement: {kind: category, why: "equal / different"}
      t_visible_bdf2: {kind: float, tol: run, factor: 2, digits: 3, why: "as t_visible; the BDF2 run's rtol"}
      t_visible_rattle: {kind: float, tol: 1.0e-6, digits: 3, why: "a fixed-step run (fixed_step_rtol)"}
      p_ensemble_bdf2: {kind: float, tol: exact, digits: 2, why: "a ratio of counts"}
      p_ensemble_rattle: {kind: float, tol: exact, digits: 2, why: "a ratio of counts"}
      p_ensemble_n_star: {kind: float, tol: exact, digits: 2, why: "a ratio of counts"}
      ensemble_runs: {kind: count}
      rattle_count_in_ensemble: {kind: verdict}
      run_bdf2: {kind: key}
      status_bdf2: {kind: category}
      run_rattle: {kind: key}
      status_rattle: {kind: category}

  mode_schemes_summary.csv:
    opt_in: true            # snakemake geometric only
    columns:
      scope: {kind: key, why: "P=<value>, or all"}
      P: {kind: float, tol: exact, digits: ~, why: "an input (empty on the all row)"}
      equal: {kind: count}
      compared: {kind: count}
      rattle_n_star: {kind: count}
      rattle_frac_n_star: {kind: float, tol: exact, digits: 2, why: "a ratio of counts"}
      rattle_frac_lo: {kind: float, tol: 1.0e-9, digits: 2, why: "Wilson interval of counts"}
      rattle_frac_hi: {kind: float, tol: 1.0e-9, digits: 2, why: "Wilson interval of counts"}
      ensemble_frac_n_star: {kind: float, tol: exact, digits: 2, why: "a ratio of counts"}
      ensemble_runs: {kind: count}
      expected_n_star: {kind: float, tol: 1.0e-9, digits: 3, why: "sums of counts times ratios"}
      within_binomial: {kind: verdict}

  mode_statistics_summary.csv:
    columns:
      agreement_grid: {kind: float, tol: exact, digits: 2}
      agreement_grid_lo: {kind: float, tol: 1.0e-9, digits: 2}
      agreement_grid_hi: {kind: float, tol: 1.0e-9, digits: 2}
      agree_grid: {kind: count}
      compared_grid: {kind: count}
      mismatches: {kind: count}
      mismatches_fixed_by_grid: {kind: count}
      matches_broken_by_grid: {kind: count}
      mean_predicted_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      mean_predicted_grid_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_grid_frac_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_grid_frac_within_1: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_grid_mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      variant: ~
      P: ~
      n_star: ~
      n_c: ~
      runs: {kind: count}
      visible: {kind: count}
      frac_n_star: {kind: float, tol: exact, digits: 2, why: "a fraction of lobe counts (exact)"}
      frac_n_star_lo: {kind: float, tol: 1.0e-9, digits: 2, why: "Wilson interval of exact counts"}
      frac_n_star_hi: {kind: float, tol: 1.0e-9, digits: 2}
      frac_within_1: {kind: float, tol: exact, digits: 2}
      frac_within_1_lo: {kind: float, tol: 1.0e-9, digits: 2}
      frac_within_1_hi: {kind: float, tol: 1.0e-9, digits: 2}
      agreement: {kind: float, tol: exact, digits: 2}
      agreement_lo: {kind: float, tol: 1.0e-9, digits: 2}
      agreement_hi: {kind: float, tol: 1.0e-9, digits: 2}
      agree: {kind: count}
      compared: {kind: count}
      mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      same_as_main: {kind: float, tol: exact, digits: 2}
      same_as_main_lo: {kind: float, tol: 1.0e-9, digits: 2}
      same_as_main_hi: {kind: float, tol: 1.0e-9, digits: 2}
      same: {kind: count}
      compared_main: {kind: count}
      observed: {kind: category, why: "the lobe-count distribution, n:count;..."}
      median_t_visible: {kind: float, tol: run, factor: 2, digits: 3, why: "as t_visible"}
      statuses: {kind: category}
      predicted_frac_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_frac_within_1: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_never_visible: {kind: float, tol: 1.0e-9, digits: 2}
      prediction_seeds: {kind: count}

  mode_statistics_sensitivity.csv:
    columns:
      parameter: {kind: key, why: "what is varied: N, eps or the visibility threshold"}
      value: {kind: key}
      variant: ~
      P: ~
      pressures: {kind: category, why: "the pressures the row pools"}
      runs: {kind: count}
      frac_within_1: {kind: float, tol: exact, digits: 2}
      frac_within_1_lo: {kind: float, tol: 1.0e-9, digits: 2}
      frac_within_1_hi: {kind: float, tol: 1.0e-9, digits: 2}
      frac_n_star: {kind: float, tol: exact, digits: 2}
      frac_n_star_lo: {kind: float, tol: 1.0e-9, digits: 2}
      frac_n_star_hi: {kind: float, tol: 1.0e-9, digits: 2}
      mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      mean_lo: {kind: float, tol: 1.0e-9, digits: 2}
      mean_hi: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_grid_mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      main_frac_within_1: {kind: float, tol: exact, digits: 2}
      main_frac_within_1_lo: {kind: float, tol: 1.0e-9, digits: 2}
      main_frac_within_1_hi: {kind: float, tol: 1.0e-9, digits: 2}
      main_frac_n_star: {kind: float, tol: exact, digits: 2}
      main_frac_n_star_lo: {kind: float, tol: 1.0e-9, digits: 2}
      main_frac_n_star_hi: {kind: float, tol: 1.0e-9, digits: 2}
      main_mean_n_minus_n_star: {kind: float, tol: 1.0e-9, digits: 2}
      main_mean_lo: {kind: float, tol: 1.0e-9, digits: 2}
      main_mean_hi: {kind: float, tol: 1.0e-9, digits: 2}
      holds_within_1: {kind: verdict}
      holds_majority_n_star: {kind: verdict}
      holds_fewer_lobes: {kind: verdict}
      depends: {kind: category, why: "which of the three verdicts differ from the main runs'"}

  mode_statistics_distribution.csv:
    columns:
      predicted_grid_count: {kind: count}
      predicted_grid_fraction: {kind: float, tol: 1.0e-9, digits: 2}
      P: ~
      n: ~
      n_star: ~
      observed_count: {kind: count}
      observed_fraction: {kind: float, tol: exact, digits: 2}
      observed_lo: {kind: float, tol: 1.0e-9, digits: 2}
      observed_hi: {kind: float, tol: 1.0e-9, digits: 2}
      predicted_count: {kind: count}
      predicted_fraction: {kind: float, tol: exact, digits: 3}
      prediction_seeds: {kind: count}

  coarsening.csv:
    columns:
      P: ~
      sigma_max: ~
      n_star: ~
      t_visible: ~
      n_visible: ~
      crests_visible: {kind: count}
      crests_end: {kind: count, chaotic: true}
      n_fourier_end: {kind: count, chaotic: true}
      mergers: {kind: count, chaotic: true}
      splits: {kind: count, chaotic: true}
      t_first_merger: {kind: float, tol: run, digits: 2, chaotic: true, why: "a frame of the save interval"}
      t_end: {kind: float, tol: run, digits: 3}
      sigma_dt_first_merger: {kind: float, tol: run, digits: 2, chaotic: true}
      sigma_dt_end: {kind: float, tol: run, digits: 3}
      seed: ~
      N: ~
      dt: ~
      sigma_dt_contact: {kind: float, tol: run, digits: 3}
      run: ~
      status: ~
      contact_time: ~
      t_last: ~

  coarsening_events.csv:
    chaotic: true
    columns:
      P: ~
      seed: ~
      kind: {kind: category}
      frame: {kind: count}
      t: ~
      sigma_t: ~
      s: {kind: float, tol: run, digits: 3}
      partner_s: {kind: float, tol: run, digits: 3}
      separation: {kind: float, tol: run, digits: 3}
      n_before: {kind: count}
      n_after: {kind: count}
      run: ~

  coarsening_counts.csv:
    chaotic: true
    columns:
      P: ~
      seed: ~
      t: ~
      sigma_t: ~
      crests: {kind: count}
      run: ~
      status: ~

  coarsening_crests.csv:
    chaotic: true
    columns:
      P: ~
      seed: ~
      track: {kind: key}
      t: ~
      sigma_t: ~
      s: {kind: float, tol: run, digits: 3}
      run: ~

  coarsening_shapes.csv:
    chaotic: true
    columns:
      P: ~
      seed: ~
      role: {kind: category}
      t: ~
      sigma_t: ~
      s: ~
      d: {kind: float, tol: run, digits: 3}
      x: ~
      y: ~
      event_s: {kind: float, tol: run, digits: 3}
      run: ~

  claims.csv:
    columns:
      claim: ~
      source: {kind: text}
      expected: {kind: text}
      measured: {kind: text, report_only: true,
                 why: "numbers printed by each claim builder; they restate tables judged with their own tolerances, the verdict (holds) is judged exactly"}
      tolerance: {kind: text, digits: 3, why: "a number or a rule; a number is printed to 3 digits"}
      holds: {kind: verdict}
      why_tolerance: {kind: text}
      note: {kind: text, report_only: true, why: "as measured"}
