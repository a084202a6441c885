# Scenario: the paper's elbow model instead of the default (docs/model.md): Pigeon et al. (1996) moment-arm
# polynomials, each muscle one lumped head (Holzbaur et al. 2005 parameters as in OpenSim's arm26 model,
# multi-head F0 summed), the Martin & Schovanec active curve and Vilimek's passive curve. Run it with
#   snakemake --cores 2 --configfile config/scenarios/paper-model.yaml
# Its predictions against OpenSim are in docs/model.md: antagonist triceps 0.136 at full extension and
# biceps 0.376 at 130 deg, against about 0.04 and 0.17 on the MoBL-ARMS model.
run_cohorts: [demo]
model:
  geometry: {source: pigeon}
  active_curve: martin_schovanec
  passive_curve: vilimek
  muscles:
    biceps:
      heads: null
      max_isometric_force_N: 1059.9
      optimal_fibre_length_m: 0.1157
      tendon_slack_length_m: 0.2723
      pennation_deg: 0.0
      mt_length_at_0_m: 0.421
      pigeon_coefficients: [14.660, 4.5322, 1.8047, -2.9883, 0.0, 0.0]
    brachioradialis:
      heads: null
      max_isometric_force_N: 261.33
      optimal_fibre_length_m: 0.1726
      tendon_slack_length_m: 0.1330
      pennation_deg: 0.0
      mt_length_at_0_m: 0.331
      pigeon_coefficients: [19.490, 1.6681, 10.084, -6.5171, 0.0, 0.0]
    triceps:
      heads: null
      max_isometric_force_N: 2047.1
      optimal_fibre_length_m: 0.1138
      tendon_slack_length_m: 0.098
      pennation_deg: 9.0
      mt_length_at_0_m: 0.167
      pigeon_coefficients: [-23.287, -3.0284, 12.886, -19.092, 13.277, -3.5171]
    brachialis:
      heads: null
      max_isometric_force_N: 987.26
      optimal_fibre_length_m: 0.0858
      tendon_slack_length_m: 0.0535
      pennation_deg: 0.0
      mt_length_at_0_m: 0.146
      pigeon_coefficients: [5.5492, 2.3080, 2.3425, -2.0530, 0.0, 0.0]
