# Commutation error of the Level-1 attitude algorithm (report Sec. 5.1, Figure 5-5):
# `pads flight-software --analysis commutation STUDY` runs the closed-form update with the
# rate held constant over each Level-1 interval (the rotation by the interval's integrated
# rate, what the gyro pulses measure) against the true attitude, under the earth-pointing
# limit cycle and under classical coning, for each Level-1 period.  Every value is the
# library default, written out (docs/flight_software.md, "Commutation").
schema: pads-flight-software/1
base: pads_table_5_1.yaml
title: Commutation error of the Level-1 attitude algorithm, limit cycle and coning

commutation:
  duration: 10 min
  level1_periods: [0.05 s, 0.1 s, 0.2 s, 0.5 s, 1 s, 2 s]     # the report's is 0.2 s
  substeps: 64                    # of the true attitude per interval (its error 1/4096 of the algorithm's)
  motions: [limit_cycle, coning]
  limit_cycle:                    # as the round-off analysis: GEO earth-pointing, Table 3-4's limit cycle
    orbit_rate: 7.2921159e-5 rad/s
    limit_cycle_rate: $system.vehicle.limit_cycle_rate         # 0.005 deg/s
    limit_cycle_amplitude: $system.vehicle.limit_cycle_amplitude   # 0.1 deg
  coning:                         # an assumed vibration [L]: rate a w (cos wt, sin wt, 0)
    amplitude: 10 arcsec
    frequency: 1 Hz

expectations:
  options: {analysis: commutation}
  metrics:
    # cases: limit cycle at the six periods (0-5), then coning (6-11)
    - {path: cases.2.drift_arcsec_per_hr, at_most: 0.01, source: "the limit cycle's commutation error at 0.2 s is negligible against Table 3-1's 0.5 arcsec"}
    - {path: cases.8.drift_arcsec_per_hr, value: 1.333, rel_tolerance: 0.01, source: "classical coning drift (a^2 w/2)(1 - sin wT/wT), 10 arcsec at 1 Hz, T = 0.2 s"}
    - {path: cases.8.drift_arcsec_per_hr, baseline: true, rel_tolerance: 1.0e-6}
    - {path: cases.2.drift_arcsec_per_hr, baseline: true, rel_tolerance: 1.0e-6}
