# PADS flight software at Table 5-1's conditions (report Sec. 5.0, Table 5-1; the execution
# levels of Sec. 2.3.6; the processor of Sec. 2.3.5): `pads flight-software --analysis sizing`
# prints the table as printed beside pads' own operation counts, and the load on the report's
# processor (the system's processor section, studies/systems/pads_1977.yaml).  Every value
# below is the library default, written out so the file documents the conditions
# (docs/report-reading.md Sec. 5; docs/flight_software.md).
schema: pads-flight-software/1
title: PADS flight software at Table 5-1's conditions
system: builtin:systems/pads_1977 # the processor: the report's DPA (the system's processor section)

sizing:
  n_gyros: 3                      # the GRA's three gyros (Sec. 2.3.3)
  n_states: 6                     # attitude and gyro bias (Sec. 5.3)
  level1_period: 0.2 s            # Level 1, 5/s: gyro processing, attitude, DCM, STM, tracker control
  level2_period: 1 s              # Level 2, 1/s in Table 5-1: star selection
  level3_period: 30 s             # Level 3, 1/30 s: measurement and filter update
  n_catalog_stars: 50             # star selection "(max)": the whole catalogue, < 50 stars (Sec. 2.3.6.1)
  joseph: false                   # the report's simple covariance update (I - KH)P
  small_angle_series: false       # the closed-form attitude step (1 sin/cos, 2 square roots)

expectations:
  metrics:
    - {path: report_total_adds_per_s, value: 53871, tolerance: 0, source: "Table 5-1 total, as printed"}
    - {path: report_arithmetic_total_adds_per_s, value: 53871, tolerance: 0.5, source: "Table 5-1: the sum of (A + 8M + 16D) x rate over its rows rounds to the printed total"}
    - {path: report_load_fraction, value: 0.539, tolerance: 0.0005, source: "Sec. 5.0: 53,871 adds/s x 10 us short instruction"}
    - {path: rows.0.report.adds_per_s, value: 4115, tolerance: 0, source: "gyro processing, Table 5-1: (535 + 8 x 36) x 5"}
    - {path: rows.6.report.adds_per_s, value: 24390, tolerance: 0, source: "state transition matrix, Table 5-1: (3294 + 8 x 192 + 16 x 3) x 5"}
    - {path: resized_report_total_adds_per_s, value: 53871, tolerance: 0.5, source: "the 1974 coding re-sized to its own conditions is the table"}
    - {path: total_adds_per_s, baseline: true, rel_tolerance: 1.0e-9}
    - {path: load_fraction, baseline: true, rel_tolerance: 1.0e-9}
    - {path: rows.3.adds_per_s, baseline: true, rel_tolerance: 1.0e-9}      # star selection, the largest
