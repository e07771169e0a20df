# Table 3-7 case: gyro misalignment 100 arcsec (constant)
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gyro misalignment 100 arcsec (constant)"
gyro: {misalignment: 100 arcsec}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, value: 1.0, tolerance: 0.05, source: "10x expected: no claim; report-reading.md Sec. 6.6: an effect <= 5 %"}
    - {path: metrics.final_bias_error_deg_per_hr, ratio_to: ../geo_baseline.yaml, at_most: 1.3, source: "a constant rate error at the orbit rate: absorbed by the bias estimate"}
    - {path: metrics.final_bias_error_deg_per_hr, baseline: true, rel_tolerance: 0.01}
