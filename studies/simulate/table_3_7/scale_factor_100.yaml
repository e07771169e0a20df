# Table 3-7 case: gyro scale factor 100 ppm (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro scale factor 100 ppm (constant)"
gyro: {scale_factor: 100 ppm}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, value: 1.0, tolerance: 0.05, source: "expected errors are benign"}
