# Table 3-7 case: filter update period 2 min
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: filter update period 2 min"
parameters: {update_interval: 2 min}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, at_least: 0.7, at_most: 0.95, source: "C12: 2 min improves by only 10 % (this model: about 17 %)"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
