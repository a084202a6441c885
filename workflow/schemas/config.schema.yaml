$schema: "https://json-schema.org/draft/2020-12/schema"
description: elbowsim configuration (config/config.yaml); every key is documented in config/README.md
type: object
additionalProperties: false
required: [cohorts, emg, model, criteria, methods]

$defs:
  channel_ref:
    type: object
    additionalProperties: false
    required: [unit, channel]
    properties:
      unit: {type: string, minLength: 1, description: unit label as in the trials sheet (e.g. A)}
      channel: {type: string, minLength: 1, description: channel stem without device prefix and CAL/UNCAL suffix}
  muscle:
    type: object
    additionalProperties: false
    required: [max_isometric_force_N, optimal_fibre_length_m, tendon_slack_length_m, pennation_deg, mt_length_at_0_m]
    properties:
      max_isometric_force_N: {type: number, exclusiveMinimum: 0}
      optimal_fibre_length_m: {type: number, exclusiveMinimum: 0}
      tendon_slack_length_m: {type: number, minimum: 0}
      pennation_deg: {type: number, minimum: 0, exclusiveMaximum: 90}
      mt_length_at_0_m: {type: number, exclusiveMinimum: 0}
      pigeon_coefficients:
        type: array
        items: {type: number}
        minItems: 6
        maxItems: 6
        description: Pigeon 1996 polynomial c0..c5 (mm; theta in degrees)

properties:
  run_cohorts:
    type: array
    items: {type: string}
    default: []
    description: cohorts the default target builds; empty means every cohort in `cohorts`
  cohorts:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [raw_dir, participants, trials, sampling_rate_hz, channel_map]
      properties:
        description: {type: string, default: ""}
        synthetic: {type: boolean, default: false}
        electrode_sites: {type: string, default: "", description: "electrode placement as reported in the methods (e.g. SENIAM sites, inter-electrode distance)"}
        raw_dir: {type: string, description: folder of the raw exports (read-only)}
        participants: {type: string, description: "participants sheet (CSV: participant, age_years, sex, height_m, mass_kg, dominant_arm)"}
        trials: {type: string, description: "trials sheet (CSV: participant, trial, kind, muscle, unit, file)"}
        sampling_rate_hz: {type: number, exclusiveMinimum: 0, description: expected rate; other rates are refused}
        gain: {type: [number, "null"], enum: [1, 2, 3, 4, 6, 8, 12, null], default: null, description: ExG gain for UNCAL counts}
        channel_map:
          type: object
          minProperties: 1
          additionalProperties: {$ref: "#/$defs/channel_ref"}
        motion_channel:
          oneOf:
            - {type: "null"}
            - {$ref: "#/$defs/channel_ref"}
          default: null
        segmentation: {type: string, enum: [events, motion, envelope], default: envelope}
        events_file: {type: [string, "null"], default: null}
        mvc_method: {type: string, enum: [peak, plateau], default: plateau}
        mvc_plateau_s: {type: number, exclusiveMinimum: 0, default: 1.0}
        emg_delay_s: {type: number, minimum: 0, maximum: 0.3, default: 0.05}
  emg:
    type: object
    additionalProperties: false
    properties:
      remove_dc: {type: boolean, default: true}
      bandpass:
        type: object
        additionalProperties: false
        properties:
          low_hz: {type: number, exclusiveMinimum: 0, default: 20.0}
          high_hz: {type: number, exclusiveMinimum: 0, default: 120.0}
          order_per_pass: {type: integer, minimum: 1, maximum: 10, default: 4}
      notch:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: false}
          mains_hz: {type: number, enum: [50, 60, 50.0, 60.0], default: 50.0}
          quality_factor: {type: number, exclusiveMinimum: 0, default: 30.0}
          harmonics: {type: boolean, default: true}
      rms_window_s: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.1}
      rms_edge: {type: string, enum: [shortened, nan, reflect], default: shortened}
      n_cycles: {type: integer, minimum: 1, default: 10}
      cycle_period_s: {type: number, exclusiveMinimum: 0, default: 2.0}
  model:
    type: object
    additionalProperties: false
    properties:
      n_frames: {type: integer, minimum: 3, default: 201}
      motion:
        type: object
        additionalProperties: false
        properties:
          duration_s: {type: number, exclusiveMinimum: 0, default: 2.0}
          theta_mean_deg: {type: number, default: 65.0}
          theta_amplitude_deg: {type: number, default: -65.0}
          omega_rad_s: {type: number, exclusiveMinimum: 0, default: 3.141592653589793}
      gravity_m_s2: {type: number, exclusiveMinimum: 0, default: 9.81}
      dynamics: {type: string, enum: [quasi_static, inverse_dynamics], default: quasi_static}
      anthropometrics:
        type: object
        additionalProperties: false
        properties:
          source: {type: string, enum: [winter], default: winter}
          scaling: {type: string, enum: [cohort_mean, per_participant], default: cohort_mean, description: "cohort_mean: one model on the cohort's mean mass and height; per_participant: also one model per participant, compared with that participant's EMG"}
          mass_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.2, default: 0.022}
          forearm_length_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.146}
          com_fraction: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.682}
          gyration_fraction: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.827}
          hand_load_kg: {type: number, minimum: 0, default: 0.0}
          hand_load_lever_fraction: {type: number, exclusiveMinimum: 0, maximum: 2, default: 1.0, description: lever of the hand load / forearm length}
      geometry:
        type: object
        additionalProperties: false
        properties:
          source: {type: string, enum: [pigeon, table], default: pigeon}
          table: {type: [string, "null"], default: null}
          table_tolerance_m: {type: number, exclusiveMinimum: 0, default: 0.002, description: allowed mismatch between the table's lengths and the integral of its moment arms}
      force_velocity:
        type: object
        additionalProperties: false
        properties:
          c: {type: number, exclusiveMinimum: 0, default: 4.0}
          v0_L0_per_s: {type: number, exclusiveMinimum: 0, default: 10.0}
          eccentric: {type: string, enum: [continuous, cadova_printed], default: continuous}
          eccentric_max: {type: number, exclusiveMinimum: 1, default: 1.8, description: asymptote of the continuous eccentric branch}
          eccentric_curvature: {type: number, exclusiveMinimum: 0, default: 7.56, description: shape factor of the continuous eccentric branch}
          cadova_a_prime_over_F0: {type: number, default: -0.284, description: printed Cadova 2014 a'/F0}
          cadova_b_prime_m_s: {type: number, exclusiveMinimum: 0, default: 0.01151, description: printed Cadova 2014 b' (m/s)}
      active_muscles:
        type: array
        items: {type: string}
        minItems: 1
        uniqueItems: true
        default: [biceps, brachioradialis, triceps]
      muscles:
        type: object
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/muscle"}
  criteria:
    type: array
    minItems: 1
    items:
      type: object
      required: [name]
      properties:
        name: {type: string, enum: [sum_squared_activation, hill_langmuir, activation_power, min_max_activation]}
        k: {type: number, minimum: 1, description: Hill coefficient of hill_langmuir}
        half_saturation: {type: number, exclusiveMinimum: 0}
        force: {type: string, enum: [total, active]}
        form: {type: string, enum: [corrected, as_printed]}
        p: {type: number, exclusiveMinimum: 1, description: exponent of activation_power}
  methods:
    type: array
    items: {type: string, enum: [global, cvxpy, slsqp]}
    minItems: 1
    uniqueItems: true
    contains: {const: global}
    description: solvers to run; global (certified) is always required
  solvers:
    type: object
    additionalProperties: false
    default: {}
    properties:
      slsqp:
        type: object
        additionalProperties: false
        properties:
          start: {type: number, minimum: 0, maximum: 1, default: 0.1}
          ftol: {type: number, exclusiveMinimum: 0, default: 1.0e-10}
          maxiter: {type: integer, minimum: 1, default: 200}
      cvxpy:
        type: object
        additionalProperties: false
        properties:
          solver: {type: string, enum: [CLARABEL, SCS], default: CLARABEL, description: conic solver for the batched cvxpy problem}
  comparison:
    type: object
    additionalProperties: false
    default: {}
    properties:
      lag_search_s: {type: number, minimum: 0, maximum: 1, default: 0.15}
      onset_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.5}
      repeated_measures: {type: string, enum: [friedman, mixedlm], default: friedman}
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05}
      method: {type: string, enum: [global, cvxpy, slsqp], default: global}
      min_capacity_fraction: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.05, description: "a muscle's predicted activation is undetermined (left out of metrics and claims, shaded in the figures) where its active capacity is below this fraction of F0"}
      claims:
        type: object
        additionalProperties: false
        default: {}
        properties:
          mid_range_s:
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.5, 1.5]
            description: the cycle's mid-range (s) for claims C2 and C4
          little_threshold: {type: number, exclusiveMinimum: 0, default: 0.05, description: "C1: J1 and J2 differ little when the largest activation difference is below this"}
          silent_threshold: {type: number, exclusiveMinimum: 0, default: 0.01, description: "C3: a muscle is silent when its peak activation is below this"}
  figures:
    type: object
    additionalProperties: false
    default: {}
    properties:
      dpi: {type: integer, minimum: 72, maximum: 1200, default: 300}
      formats:
        type: array
        items: {type: string, enum: [png, svg, pdf]}
        default: [png, svg]
  report:
    type: object
    additionalProperties: false
    default: {}
    properties:
      kernel: {type: string, default: elbowsim}
      execution_timeout_s: {type: integer, minimum: 10, default: 600}
