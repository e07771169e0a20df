# Word length and round-off of the Level-1 attitude algorithm (report Sec. 5.1, Figure 5-4):
# `pads flight-software --analysis roundoff STUDY` runs the gyro reference algorithm on the
# same 0.1-arcsec gyro pulses in each arithmetic below against float64, for two hours of
# the earth-pointing limit-cycle motion, and prints the attitude error each adds.  The
# report's DPA computes the attitude in double precision on 16-bit words: 32-bit fixed
# point (Sec. 2.3.5, 5.0).  Every value is the library default, written out
# (docs/flight_software.md, "Word length and round-off").
schema: pads-flight-software/1
base: pads_table_5_1.yaml         # the Level-1 period, 0.2 s (sizing.level1_period)
title: Round-off of the Level-1 attitude algorithm, 16/24/32-bit fixed point and float32

roundoff:
  duration: 2 h
  update_interval: 5 min          # the simulation's update interval (Sec. 3.2)
  history_interval: 10 s          # spacing of the stored error history
  arithmetic: [fixed, float32]    # each against float64 on the same pulses
  word_bits: [16, 24, 32]         # single precision, 1.5 words, the report's double precision
  rounding: [round, truncate]
  renormalize_every: [1, 100, 0]  # every cycle, every 20 s, never
  motion:                         # earth-pointing in GEO with Table 3-4's limit cycle
    orbit_rate: 7.2921159e-5 rad/s  # Earth's sidereal rate (15.04 deg/hr), about pitch
    limit_cycle_rate: $system.vehicle.limit_cycle_rate         # 0.005 deg/s
    limit_cycle_amplitude: $system.vehicle.limit_cycle_amplitude   # 0.1 deg

expectations:
  options: {analysis: roundoff}
  metrics:
    # cases: 16-bit (0-5), 24-bit (6-11), 32-bit (12-17), float32 (18-20); within each word
    # length round then truncate, each renormalised every cycle, every 100, never
    - {path: cases.12.error_per_update_arcsec, at_most: 0.5, source: "32-bit fixed point, rounded, adds less than Table 3-1's Computation row (0.5 arcsec) per update"}
    - {path: cases.12.error_max_arcsec, at_most: 1.0, source: "32-bit rounded: under 1 arcsec over 2 h (docs/flight_software.md)"}
    - {path: cases.15.error_per_update_arcsec, at_least: 0.5, source: "32-bit truncated exceeds the Computation row"}
    - {path: cases.0.error_max_arcsec, at_least: 36000, source: "16-bit words lose the attitude increments (the report's reason for double precision)"}
    - {path: cases.12.error_max_arcsec, baseline: true, rel_tolerance: 1.0e-6}
    - {path: cases.15.error_max_arcsec, baseline: true, rel_tolerance: 1.0e-6}
    - {path: cases.6.error_max_arcsec, baseline: true, rel_tolerance: 1.0e-6}
    - {path: cases.18.error_max_arcsec, baseline: true, rel_tolerance: 1.0e-6}
