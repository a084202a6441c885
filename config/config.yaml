# elbowsim configuration. Every key is documented in config/README.md; the schema in
# workflow/schemas/config.schema.yaml gives types, ranges and defaults.

# Cohorts the default target builds (empty: all). Scenarios in config/scenarios/ add cohorts or change values.
run_cohorts: [demo]

# Cohorts: one entry per cohort. Adding a cohort = a folder in data/raw/, its two sheets, one block here.
cohorts:
  demo:
    description: "SYNTHETIC demo cohort (15 simulated participants; see data/raw/demo/README.md)"
    synthetic: true
    electrode_sites: "simulated; a real study would give SENIAM sites and the inter-electrode distance here"
    raw_dir: data/raw/demo
    participants: data/raw/demo/participants.csv
    trials: data/raw/demo/trials.csv
    sampling_rate_hz: 256          # expected rate; files at another rate are refused
    gain: 12                       # ExG gain of the units; used only for UNCAL exports (the demo's are CAL)
    channel_map:                   # muscle -> unit and channel stem (device prefix is matched away)
      biceps: {unit: A, channel: EMG_CH1_24BIT}
      brachioradialis: {unit: A, channel: EMG_CH2_24BIT}
      triceps: {unit: B, channel: EMG_CH1_24BIT}
    motion_channel: {unit: A, channel: Accel_LN_X}
    segmentation: motion           # events | motion | envelope
    events_file: null              # per-cohort events CSV for segmentation: events
    mvc_method: plateau            # peak | plateau
    mvc_plateau_s: 1.0
    emg_delay_s: 0.05              # electromechanical delay shift used in the comparison

emg:
  remove_dc: true
  bandpass: {low_hz: 20.0, high_hz: 120.0, order_per_pass: 4}
  notch: {enabled: false, mains_hz: 50.0, quality_factor: 30.0, harmonics: true}
  rms_window_s: 0.1
  rms_edge: shortened              # shortened | nan | reflect
  n_cycles: 10
  cycle_period_s: 2.0

model:
  n_frames: 201
  motion: {duration_s: 2.0, theta_mean_deg: 65.0, theta_amplitude_deg: -65.0, omega_rad_s: 3.141592653589793}
  gravity_m_s2: 9.81
  dynamics: quasi_static           # quasi_static | inverse_dynamics
  anthropometrics:
    source: winter
    scaling: cohort_mean           # cohort_mean | per_participant
    mass_fraction: 0.022           # forearm+hand mass / body mass (Winter table 4.1)
    forearm_length_fraction: 0.146 # forearm length / height
    com_fraction: 0.682            # centre of mass from elbow / forearm length
    gyration_fraction: 0.827       # radius of gyration about the elbow / forearm length
    hand_load_kg: 0.0
  geometry: {source: pigeon, table: null}   # pigeon | table (CSV: angle_deg, muscle, moment_arm_m, mt_length_m)
  force_velocity: {c: 4.0, v0_L0_per_s: 10.0, eccentric: continuous}   # continuous | cadova_printed
  active_muscles: [biceps, brachioradialis, triceps]
  muscles:
    biceps:
      max_isometric_force_N: 1059.9
      optimal_fibre_length_m: 0.1157
      tendon_slack_length_m: 0.2723
      pennation_deg: 0.0
      mt_length_at_0_m: 0.421
      pigeon_coefficients: [14.660, 4.5322, 1.8047, -2.9883, 0.0, 0.0]
    brachioradialis:
      max_isometric_force_N: 261.33
      optimal_fibre_length_m: 0.1726
      tendon_slack_length_m: 0.1330
      pennation_deg: 0.0
      mt_length_at_0_m: 0.331
      pigeon_coefficients: [19.490, 1.6681, 10.084, -6.5171, 0.0, 0.0]
    triceps:
      max_isometric_force_N: 2047.1
      optimal_fibre_length_m: 0.1138
      tendon_slack_length_m: 0.098
      pennation_deg: 9.0
      mt_length_at_0_m: 0.167
      pigeon_coefficients: [-23.287, -3.0284, 12.886, -19.092, 13.277, -3.5171]
    brachialis:
      max_isometric_force_N: 987.26
      optimal_fibre_length_m: 0.0858
      tendon_slack_length_m: 0.0535
      pennation_deg: 0.0
      mt_length_at_0_m: 0.146
      pigeon_coefficients: [5.5492, 2.3080, 2.3425, -2.0530, 0.0, 0.0]

criteria:
  - {name: sum_squared_activation}
  - {name: hill_langmuir, k: 1, half_saturation: 0.5, force: total, form: corrected}
  - {name: hill_langmuir, k: 2, half_saturation: 0.5, force: total, form: corrected}
  - {name: hill_langmuir, k: 3, half_saturation: 0.5, force: total, form: corrected}
  - {name: hill_langmuir, k: 4, half_saturation: 0.5, force: total, form: corrected}

methods: [global, slsqp]
solvers:
  slsqp: {start: 0.1, ftol: 1.0e-10, maxiter: 200}
  cvxpy: {solver: CLARABEL}

comparison:
  lag_search_s: 0.15
  onset_threshold: 0.5             # fraction of each curve's range for onset/offset
  repeated_measures: friedman      # friedman | mixedlm
  alpha: 0.05

figures:
  dpi: 300
  formats: [png, svg]
