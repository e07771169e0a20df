# Table 3-1 as the report adds it: the baseline budget with the report's printed rows where
# pads_baseline.yaml derives them from the hardware (the Star Tracker's, the Sensor
# Electronics' and the Reference Block's, docs/budget.md) and the Computation row at the
# report's 0.5 arcsec (Sec. 2.3.6: "software accuracy better than 0.5 arcsec"), an allowance
# rather than an analysis (pads_baseline.yaml: 0.048 arcsec from the DPA's arithmetic).  This
# study keeps the report's arithmetic of Table 3-1 checked: its total 2.3225 (printed 2.33,
# from GRA rounded to 1.25).  The report's
# Table 3-3 has no row for the SSU A/D (the baseline's sea_ssu_adc leaf, 0.127 arcsec): as
# printed, the leaf carries nothing here.
schema: pads-budget/1
base: pads_baseline.yaml
title: PADS error summary, Table 3-1 (Computation at the report's 0.5 arcsec)

replace:
  - id: computation
    name: Computation
    source: Table 3-1; Sec. 2.3.6 software accuracy better than 0.5 arcsec
    allocation: 1.0
    sigma: 0.5
    type: random
    reported: {sigma: 0.5, var: 0.25}
  - id: sea_ssu_adc
    name: SSU A/D Quantization
    sigma: 0
    type: random
    source: Sec. 2.3.2, 4.2
    note: not in the report's Table 3-3; the baseline's 0.127 arcsec (pads_baseline.yaml)
  # the printed rows (Tables 3-1 to 3-3) of the leaves the baseline derives from the hardware
  - {id: ssu_electronic_bias, name: Electronic Bias, sigma: 0.14, type: bias, reported: {sigma: 0.14, var: 0.02}}
  - {id: ssu_thermomech, name: Thermo-mechanical stability, sigma: 0.46, type: bias, reported: {sigma: 0.46, var: 0.21}}
  - {id: ssu_nea, name: SSU Noise Equivalent Angle, sigma: 1.2, type: random, reported: {sigma: 1.2, var: 1.44}}
  - {id: sgu_runout, name: Runout, sigma: 0.5, type: bias, reported: {sigma: 0.5, var: 0.25}}
  - {id: sgu_perpendicularity, name: Perpendicularity, sigma: 0.5, type: bias, reported: {sigma: 0.5, var: 0.25}}
  - {id: sgu_stress_relaxation, name: Stress Relaxation, sigma: 0.2, type: drift, reported: {sigma: 0.2, var: 0.04}}
  - {id: sgu_thermal_shifts, name: Thermal Shifts, sigma: 0.2, type: drift, reported: {sigma: 0.2, var: 0.04}}
  - {id: inductosyn_1x, name: theta (1-speed), sigma: 0.7, type: periodic, reported: {sigma: 0.7, var: 0.49}}
  - {id: inductosyn_256x, name: 256 theta, sigma: 0.5, type: periodic, reported: {sigma: 0.5, var: 0.25}}
  - {id: sea_zero_crossing, name: Zero-crossing offset, sigma: 0.13, type: bias, reported: {sigma: 0.13, var: 0.017}}
  - {id: sea_logic_phase, name: Logic Phase Stability, sigma: 0.4, type: bias, reported: {sigma: 0.4, var: 0.16}}
  - {id: sea_excitation_harmonics, name: Excitation Harmonics, sigma: 0.27, type: periodic, reported: {sigma: 0.27, var: 0.073}}
  - {id: sea_cross_coupling, name: Cross-coupling, sigma: 0.27, type: periodic, reported: {sigma: 0.27, var: 0.073}}
  - {id: sea_gain_unbalance, name: Gain Unbalance, sigma: 0.13, type: periodic, reported: {sigma: 0.13, var: 0.017}}
  - {id: sea_a_phi, name: A-phi Converter, sigma: 0.13, type: periodic, reported: {sigma: 0.13, var: 0.017}}
  - {id: sea_resolution, name: Resolution (0.3 arcsec LSB), sigma: 0.08, type: random, reported: {sigma: 0.08, var: 0.006}}
  - {id: rba, name: Reference Block, sigma: 0.5, type: bias, allocation: 1.0,
     source: "Table 3-1; Sec. 2.3.4 stability 0.5 arcsec after warm-up", reported: {sigma: 0.5, var: 0.25}}

known_differences:             # the baseline's, but the Computation row agrees at 0.5, the SEA without the A/D
  computation: null
  sea: null
  sta: null
  total: the printed 2.33 adds the GRA rounded up to 1.25; Table 3-4's own rows give 1.241 and the total 2.3225
  ssu_electronic_bias: null
  ssu_thermomech: null
  ssu_nea: null
  sgu_runout: null
  sgu_perpendicularity: null
  sgu_stress_relaxation: null
  sgu_thermal_shifts: null
  inductosyn_1x: null
  inductosyn_256x: null
  sea_zero_crossing: null
  sea_logic_phase: null
  sea_excitation_harmonics: null
  sea_cross_coupling: null
  sea_gain_unbalance: null
  sea_a_phi: null
  sea_resolution: null
  rba: null

# pads regress: the report's numbers (report-reading.md Sec. 7.2 to 7.5; tolerance half a unit in
# the last digit of the four-decimal vectors of report-reading.md Sec. 7.6)
expectations:
  metrics:
    - {path: sta.sigma_arcsec, value: 1.7295, tolerance: 5.0e-4, source: "Table 3-2 total 1.73"}
    - {path: sea.sigma_arcsec, value: 0.6024, tolerance: 5.0e-4, source: "Table 3-3 total 0.6"}
    - {path: gra.sigma_arcsec, value: 1.2410, tolerance: 5.0e-4, source: "Table 3-4 total 1.24"}
    - {path: rba.sigma_arcsec, value: 0.5, tolerance: 5.0e-4, source: "Table 3-1"}
    - {path: computation.sigma_arcsec, value: 0.5, tolerance: 5.0e-4, source: "Table 3-1"}
    - {path: total.sigma_arcsec, value: 2.3225, tolerance: 5.0e-4, source: "Table 3-1 (prints 2.33 from GRA 1.25)"}
    - {path: total.allocations_rss_arcsec, value: 3.5721, tolerance: 5.0e-4, source: "Table 3-1 prints 3.6"}
    - {path: requirement_arcsec, value: 3.6, tolerance: 1.0e-9, source: "0.001 deg"}
