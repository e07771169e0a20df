# Table 3-7 case: filter update period 10 min
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: filter update period 10 min"
parameters: {update_interval: 10 min}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, at_least: 1.05, at_most: 1.4, source: "C11: 10 min costs about +25 %, not severe (this model: about +17 %)"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
