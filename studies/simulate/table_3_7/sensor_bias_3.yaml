# Table 3-7 case: star sensor bias 3 arcsec (about twice nominal)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: star sensor bias 3 arcsec (about twice nominal)"
tracker: {sensor_bias: 3 arcsec}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, at_least: 1.3, source: "C7: the bias propagates through directly"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
