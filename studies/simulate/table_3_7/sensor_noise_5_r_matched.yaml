# Table 3-7 case: star sensor noise 5 arcsec, measurement covariance 5 arcsec
schema: pads-simulation/1
base: ../geo_baseline.yaml
title: "Table 3-7: star sensor noise 5 arcsec, measurement covariance 5 arcsec"
tracker: {sensor_noise: 5 arcsec}
filter: {r: 5 arcsec}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: sensor_noise_5_r_nominal.yaml, at_most: 0.95, source: "C5/C6: R matched (+25 %) beats R optimistic (+62 %)"}
    - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml, at_least: 1.0, source: "C5: 5 arcsec noise costs"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
