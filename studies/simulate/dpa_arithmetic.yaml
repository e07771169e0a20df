# The PADS baseline with the flight algorithms in the DPA's arithmetic: 16-bit words in double
# precision, i.e. 32-bit fixed point, rounded (Sec. 2.3.5, 5.0; "the computational error in
# PADS is consistent with 32-bit computer accuracy", Sec. 3.1).  The gyro reference runs in
# those words (renormalised every cycle) and every stored quantity of the Kalman filter is
# rounded into them (docs/simulation.md, "The flight computer's arithmetic").
schema: pads-simulation/1
base: geo_baseline.yaml
title: PADS baseline in the DPA's 32-bit fixed-point arithmetic

flight:
  gyro_reference: {arithmetic: fixed, word_bits: 32, rounding: round, renormalize_every: 1}
  filter: {arithmetic: fixed, word_bits: 32, rounding: round}

expectations:
  set: [run.runs=20]
  metrics:
    - {path: metrics.steady_state_rss_arcsec, ratio_to: geo_baseline.yaml, value: 1.0, tolerance: 0.02, source: "Sec. 3.1: consistent with 32-bit computer accuracy (the arithmetic costs under 2 %)"}
    - {path: metrics.steady_state_rss_arcsec, at_most: 6.24, source: "Sec. 2.2: 0.001 deg per axis"}
    - {path: failed, at_most: 0, source: "no run loses its covariance in 32-bit words (24 bits do: docs/simulation.md)"}
    - {path: metrics.final_bias_error_deg_per_hr, ratio_to: geo_baseline.yaml, value: 1.0, tolerance: 0.02, source: "the bias estimate is unchanged by the arithmetic"}
    - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.01}
