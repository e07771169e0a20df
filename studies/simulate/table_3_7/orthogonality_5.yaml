# Table 3-7 case: gimbal orthogonality 5 arcsec
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: gimbal orthogonality 5 arcsec"
tracker: {perpendicularity: 5 arcsec}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, value: 1.0, tolerance: 0.05, source: "C8: no apparent effect up to 5 arcsec"}
