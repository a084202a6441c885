# Scenario: the demo cohort with the inverse-dynamics joint moment (adds I theta'') and the printed
# Cadova eccentric force-velocity branch, to show their effect.
run_cohorts: [demo]
model:
  dynamics: inverse_dynamics
  force_velocity: {c: 4.0, v0_L0_per_s: 10.0, eccentric: cadova_printed}
