# Scenario: the small SYNTHETIC hostile cohort (data/raw/demo-hostile), with one planted problem per
# participant. Run it with
#   snakemake --cores 2 --keep-going --configfile config/scenarios/hostile.yaml
# H05 lacks its triceps MVC: the run is refused before any job, naming H05 and the missing trial. With
# H05's rows removed from (a copy of) the trials sheet the others run: their problems are flagged, the
# cycles the data-quality policy leaves out are counted, and exclusions.csv and the report list H05.
run_cohorts: [demo-hostile]
cohorts:
  demo-hostile:
    description: "SYNTHETIC hostile cohort: a truncated file, a disconnected channel, a clipped MVC, a missing MVC trial"
    synthetic: true
    raw_dir: data/raw/demo-hostile
    participants: data/raw/demo-hostile/participants.csv
    trials: data/raw/demo-hostile/trials.csv
    sampling_rate_hz: 256
    gain: 12
    channel_map:
      biceps: {unit: A, channel: EMG_CH1_24BIT}
      brachioradialis: {unit: A, channel: EMG_CH2_24BIT}
      triceps: {unit: B, channel: EMG_CH1_24BIT}
    motion_channel: {unit: A, channel: Accel_LN_X}
    segmentation: motion
    mvc_method: plateau
    mvc_plateau_s: 1.0
    emg_delay_s: 0.05
