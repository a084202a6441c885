# Scenario: the demo cohort with one model per participant (scaled to each participant's mass and height);
# each participant's EMG is compared with its own model's predictions (the cohort-mean model still gives
# the cohort-level comparison and Fig. 4).
run_cohorts: [demo]
model:
  anthropometrics: {scaling: per_participant}
