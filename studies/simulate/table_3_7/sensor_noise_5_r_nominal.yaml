# Table 3-7 case: star sensor noise 5 arcsec, measurement covariance kept at 1 arcsec
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: star sensor noise 5 arcsec, measurement covariance kept at 1 arcsec"
tracker: {sensor_noise: 5 arcsec}
# the report's filter has no residual test; with R 5 times optimistic the NIS averages 24 and
# a chi-square gate would reject a third of the good stars (docs/simulation.md)
filter: {residual_gate: none}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.nees_mean, ratio_to: ../geo_baseline.yaml, at_least: 2.0, source: "C6: heavier star weighting, overconfidence"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
