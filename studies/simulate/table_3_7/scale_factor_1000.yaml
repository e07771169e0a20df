# Table 3-7 case: gyro scale factor 1000 ppm (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro scale factor 1000 ppm (constant)"
gyro: {scale_factor: 1000 ppm}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.final_bias_error_deg_per_hr, ratio_to: ../geo_baseline.yaml, at_least: 1.5, source: "10x expected: shows in the bias estimate"}
    - {path: metrics.final_bias_error_deg_per_hr, baseline: true, rel_tolerance: 0.01}
