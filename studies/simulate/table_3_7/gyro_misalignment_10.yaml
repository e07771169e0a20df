# Table 3-7 case: gyro misalignment 10 arcsec (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro misalignment 10 arcsec (constant)"
gyro: {misalignment: 10 arcsec}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, value: 1.0, tolerance: 0.05, source: "expected errors are benign"}
