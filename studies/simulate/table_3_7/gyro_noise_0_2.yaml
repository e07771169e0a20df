# Table 3-7 case: gyro noise 0.2 deg/hr (1 s smoothing), state noise covariance unchanged
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro noise 0.2 deg/hr (1 s smoothing), state noise covariance unchanged"
gyro: {noise: 0.2 deg/hr}
# the report's filter has no residual test; with Q for 0.03 deg/hr the NIS averages 9 and a
# chi-square gate would reject good stars (docs/simulation.md)
filter: {residual_gate: none}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, at_least: 1.4, source: "C9: +50 % for 0.02 -> 0.2 deg/hr"}
    - {path: metrics.steady_state_rss_arcsec, ratio_to: gyro_noise_0_1.yaml, at_least: 1.0, source: "C9: monotonic"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
