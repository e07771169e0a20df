# PADS error budget: NASA/TRW PADS report Tables 3-1 to 3-4 (Section 3.1), on the hardware of
# studies/systems/pads_1977_specification.yaml ($system.SECTION.KEY; --system FILE moves it).
# Every leaf of the Star Tracker, the Sensor Electronics and the Reference Block is derived by a
# hardware model (`model: hardware`, pads_models.hardware.leaves) from the system's physical
# inputs: its temperatures, dimensions, materials, gains, frequencies and bits (docs/budget.md
# gives each derivation), so `--set system.thermal.steady_band="10 K"` or
# `--set system.tracker.inductosyn.encoder_bits=20` moves its rows.  Every GRA row is computed
# from the gyro's figures (`--set update_interval="10 min"` moves them); so is the Computation
# row (what the DPA's arithmetic and Level-1 algorithm add: 0.048 arcsec).  The SSU A/D leaf,
# which the report's tables do not have, is the registry's ssu_adc_quantization.  `reported:`
# holds the printed values, checked against the derived ones (see known_differences);
# table_3_1.yaml keeps the printed rows, so Table 3-1's own arithmetic stays checked.
schema: pads-budget/1
title: PADS error summary (inertial attitude determination)
system: builtin:systems/pads_1977_specification   # the hardware values: $system.SECTION.KEY
description: >
  Error budget of the Precision Attitude Determination System at geosynchronous altitude,
  1 sigma per axis, five-minute update, 0.005 deg/s limit cycle (Tables 3-1 to 3-4).
output_unit: arcsec          # bare numbers below and every printed number are in arcsec
sigma_level: 1               # inputs and outputs are 1 sigma, per axis
combine: rss                 # the report RSSes every level
requirement: 0.001 deg       # Table 3-1 note: 3.6 arcsec = 0.001 degree (1 sigma, per axis)

parameters:                  # referenced as $name; override with --set name=value
  update_interval: 5 min          # Table 3-4 note (1): five-minute update
  limit_cycle_rate: $system.vehicle.limit_cycle_rate   # Table 3-4 note (1): 0.005 deg/s

elements:
  - id: sta
    name: Star Tracker
    source: Table 3-1, Table 3-2
    allocation: 2.4
    reported: {sigma: 1.73, var: 2.99}
    children:
      - id: ssu_bias
        name: SSU Bias Stability
        children:
          - {id: ssu_electronic_bias, name: Electronic Bias, model: hardware, leaf: ssu_electronic_bias,
             type: bias, reported: {sigma: 0.14, var: 0.02}}
          - {id: ssu_thermomech, name: Thermo-mechanical stability, model: hardware, leaf: ssu_thermomech,
             type: bias, reported: {sigma: 0.46, var: 0.21}}
      - {id: ssu_nea, name: SSU Noise Equivalent Angle, model: hardware, leaf: ssu_nea, type: random,
         reported: {sigma: 1.2, var: 1.44}}
      - id: sgu_alignment
        name: SGU Alignment Uncertainty
        children:
          - {id: sgu_runout, name: Runout, model: hardware, leaf: sgu_runout, type: bias,
             reported: {sigma: 0.5, var: 0.25}}
          - {id: sgu_perpendicularity, name: Perpendicularity, model: hardware, leaf: sgu_perpendicularity,
             type: bias, reported: {sigma: 0.5, var: 0.25}}
      - id: sgu_thermomech
        name: SGU Thermo-mechanical Stability
        children:
          - {id: sgu_stress_relaxation, name: Stress Relaxation, model: hardware, leaf: sgu_stress_relaxation,
             type: drift, reported: {sigma: 0.2, var: 0.04}}
          - {id: sgu_thermal_shifts, name: Thermal Shifts, model: hardware, leaf: sgu_thermal_shifts,
             type: drift, reported: {sigma: 0.2, var: 0.04}}
      - id: inductosyn_mech
        name: Inductosyn (Mechanical)
        children:
          - {id: inductosyn_1x, name: theta (1-speed), model: hardware, leaf: inductosyn_1x, type: periodic,
             reported: {sigma: 0.7, var: 0.49}}
          - {id: inductosyn_256x, name: 256 theta, model: hardware, leaf: inductosyn_256x, type: periodic,
             reported: {sigma: 0.5, var: 0.25}}

  - id: sea
    name: Sensor Electronics
    source: Table 3-1, Table 3-3
    allocation: 1.0
    reported: {sigma: 0.6, var: 0.36}
    children:
      - id: sea_bias_drift
        name: Bias Drift
        children:
          - {id: sea_zero_crossing, name: Zero-crossing offset, model: hardware, leaf: sea_zero_crossing,
             type: bias, reported: {sigma: 0.13, var: 0.017}}
          - {id: sea_logic_phase, name: Logic Phase Stability, model: hardware, leaf: sea_logic_phase,
             type: bias, reported: {sigma: 0.4, var: 0.16}}
      - id: sea_harmonic_256
        name: Harmonic (256 theta)
        children:
          - {id: sea_excitation_harmonics, name: Excitation Harmonics, model: hardware,
             leaf: sea_excitation_harmonics, type: periodic, reported: {sigma: 0.27, var: 0.073}}
      - id: sea_harmonic_512
        name: Second Harmonic (512 theta)
        children:
          - {id: sea_cross_coupling, name: Cross-coupling, model: hardware, leaf: sea_cross_coupling,
             type: periodic, reported: {sigma: 0.27, var: 0.073}}
          - {id: sea_gain_unbalance, name: Gain Unbalance, model: hardware, leaf: sea_gain_unbalance,
             type: periodic, reported: {sigma: 0.13, var: 0.017}}
          - {id: sea_a_phi, name: A-phi Converter, model: hardware, leaf: sea_a_phi, type: periodic,
             reported: {sigma: 0.13, var: 0.017}}
      - {id: sea_resolution, name: Resolution (0.3 arcsec LSB), model: hardware, leaf: sea_resolution,
         type: random, reported: {sigma: 0.08, var: 0.006}}
      - id: sea_ssu_adc
        name: SSU A/D Quantization
        model: error_source                 # the registry's source and its budget formula,
        error_source: ssu_adc_quantization  # of the system's tracker.adc_bits and .linear_range
        type: random
        source: Sec. 2.3.2, 4.2 (12-bit A/D of the SSU error signals; not a row of Table 3-3)
        note: 2 x 0.25 deg / 4096 = 0.439 arcsec LSB, / sqrt(12) = 0.127; adc_bits 0 removes it

  - id: gra
    name: Gyro Reference
    source: Table 3-1, Table 3-4
    allocation: 2.0
    reported: {sigma: 1.25, var: 1.56}      # Table 3-1; Table 3-4's own total is 1.24
    children:
      - id: gra_bias
        name: Drift Bias Compensation
        model: bias_over_interval
        rate: 0.002 deg/hr                  # footnote (2): error in the Kalman filter estimate
        interval: $update_interval
        type: drift
        reported: {sigma: 0.6, var: 0.36}
      - id: gra_random_drift
        name: Random Drift
        model: bias_over_interval           # the report integrates it linearly (0.003 x 300 s)
        rate: $system.gyro.random_drift     # 0.003 deg/hr
        interval: $update_interval
        type: random
        reported: {sigma: 0.9, var: 0.81}
        note: random_walk_over_interval is the sqrt(T) alternative (same 0.9 at 5 min)
      - id: gra_scale_factor
        name: Scale Factor Stability
        model: scale_factor
        ratio: $system.gyro.scale_factor    # 100 ppm
        rate: $limit_cycle_rate             # swept angle = rate x interval = 1.5 deg
        interval: $update_interval
        type: bias
        reported: {sigma: 0.54, var: 0.29}
      - id: gra_ia_alignment
        name: IA Alignment Stability
        model: misalignment
        angle: $system.gyro.misalignment    # 10 arcsec
        rate: $limit_cycle_rate
        interval: $update_interval
        type: bias
        reported: {sigma: 0.27, var: 0.07}
        note: 10 arcsec x 1.5 deg = 0.262; the report's 0.27 is as if 10 arcsec = 50 urad
      - id: gra_pulse_weight
        name: Gyro Pulse Weight
        model: quantization_lsb             # the report takes one whole pulse, not lsb/sqrt(12)
        lsb: $system.gyro.pulse_weight      # 0.1 arcsec
        type: random
        reported: {sigma: 0.1, var: 0.01}

  - id: rba
    name: Reference Block
    source: Table 3-1; Sec. 2.3.4 stability 0.5 arcsec after warm-up
    allocation: 1.0
    model: hardware
    leaf: rba
    type: bias
    reported: {sigma: 0.5, var: 0.25}

  - id: computation
    name: Computation
    source: Table 3-1; Sec. 2.3.6 software accuracy better than 0.5 arcsec; Sec. 5.1, Figures 5-4, 5-5
    note: the report's 0.5 is an allowance; this is what the DPA's arithmetic and algorithm add
    allocation: 1.0
    model: computation                # round-off (+) commutation per update (analyses.computation)
    interval: $update_interval
    arithmetic: fixed                 # the DPA: 16-bit words in double precision (Sec. 2.3.5, 5.0)
    word_bits: $system.processor.arithmetic_bits   # 32
    rounding: round                   # assumption: the report does not say round or truncate
    renormalize_every: 1              # assumption: Euler parameters renormalised every cycle
    level1_period: 0.2 s              # Sec. 2.3.6
    duration: 2 hr                    # RMS over 24 updates
    limit_cycle_rate: $system.vehicle.limit_cycle_rate   # 0.005 deg/s (not $limit_cycle_rate: one run's round-off is not smooth in it)
    limit_cycle_amplitude: $system.vehicle.limit_cycle_amplitude   # assumption: the dead band, 0.1 deg
    coning_amplitude: 0 arcsec        # assumption: no coning (the vehicle's motion is the limit cycle)
    type: random
    reported: {sigma: 0.5, var: 0.25}

reported_total: {sigma: 2.33, allocation: 3.6}   # Table 3-1 "Total RSS" row

# Where the computed values are known to disagree with the printed ones (README "Where the
# report disagrees with itself"): the report check shows them as known, and `pads budget
# --check` fails only on a difference not listed here.  A study based on this one inherits
# the list, adds to it, or unmarks a node with `NODE_ID: null`.
known_differences:
  total: the rows as the hardware models derive them give 2.21; the printed 2.33 adds the printed rows, the GRA rounded up to 1.25 and the 0.5 Computation allowance (table_3_1.yaml, 2.32)
  sta: the STA's rows as the hardware models derive them (docs/budget.md) give 1.77 against Table 3-2's 1.73; each row's reason is its own
  sea: the SEA's rows as derived give 0.30 (with the 0.127 SSU A/D Table 3-3 has no row for) against 0.6; the bias-drift and excitation rows derive 30 to 100 times below their printed values, which read as allocations (0.13 arcsec is 5 ns of A-B delay, 0.4 arcsec 15 ns)
  gra: Table 3-1 rounds the GRA up to 1.25 (1.56); Table 3-4's own rows give 1.241 (1.54)
  gra_ia_alignment: 10 arcsec x 1.5 deg is 0.262; the report's 0.27 is what 10 arcsec read as 50 urad gives
  computation: the report's 0.5 is an allowance; this row is derived from the DPA's arithmetic and algorithm (table_3_1.yaml keeps the 0.5)
  ssu_electronic_bias: Sec. 4.1.1's null-shift analysis gives 0.072 (this row); the table carries about twice it, which the drifts over the whole 10 K of +-5 degC (0.134) or a margin of 2 would explain
  ssu_thermomech: the report derives none; the row is proportional to the assumed side-to-side difference across the SSU's aluminium optics (2 % of the 5 K band), 0.52
  ssu_nea: Sec. 4.1.1's photon chain gives 1.24 (this row); the table carries the 1.2 specification (with Sec. 2's 84 arcsec IFOV it would be 1.18)
  sgu_runout: the 10 uin centring left by the adjustment dominates (the 2 ppm balls add 0.25 uin), 0.23; the printed 0.5 needs 29 uin at each ball, or is Table 3-6's 0.35 per gimbal times sqrt 2
  sgu_perpendicularity: the alignment's measurement (two 0.2 arcsec autocollimator readings) dominates, 0.35; the printed 0.5 needs a 2 arcmin setting step of the 40 arcmin inclined retainer
  sgu_stress_relaxation: linear in the assumed 2 ppm instability of the aged 356 aluminium over the mission, 0.186 (printed 0.2)
  inductosyn_1x: the disc's 0.0005 in eccentricity seen through its 0.0005 in non-parallel gap (the windings average e/R itself away), 0.75
  inductosyn_256x: the pattern's assumed +-1 arcsec cyclic accuracy / sqrt 2, 0.71; +-0.7 arcsec would give the printed 0.5
  sea_zero_crossing: full-wave counting cancels the detectors' offsets, leaving the spread of their delay drift over the 5 K band, 0.0035; the printed 0.13 is 5 ns of A-B delay
  sea_logic_phase: typical gate-delay drift over the 5 K band (0.57 ns), 0.0043; the printed 0.4 is 15 ns of A-B delay
  sea_excitation_harmonics: the 30-step excitation after a two-section, Q 7 tone filter, 0.008 (0.003 to 3 with the filter); its terms fall at 30 and 32 n theta, not 256 theta
  sea_cross_coupling: an assumed 70 dB in-phase isolation between the sine and cosine channels, 0.18; the printed 0.27 is 66.5 dB
  sea_gain_unbalance: Sec. 4.2.1.2's 3.65e-4 gain match gives 0.104 rms over the angle and 0.147 peak; the table's 0.13 lies between
  sea_a_phi: Sec. 4.2.1's 0.03 deg electrical worst case / 256, read as 3 sigma, is 0.141
  sea_resolution: the 22-bit word's 0.309 arcsec LSB / sqrt 12 is 0.089
  rba: a face-to-back difference of 1 % of the 5 K band bending the 1.75 in block over the 10 in between the STA's and GRA's pads, 0.36; 0.5 needs 0.020 K (1 sigma)

# pads regress: the report's numbers (report-reading.md Sec. 7.2 to 7.5; tolerance half a unit in
# the last digit of the four-decimal vectors of report-reading.md Sec. 7.6)
expectations:
  metrics:
    - {path: sta.sigma_arcsec, value: 1.7669, tolerance: 5.0e-4, source: "Table 3-2's rows as the hardware models derive them (Table 3-2 prints 1.73)"}
    - {path: sea.sigma_arcsec, value: 0.2953, tolerance: 5.0e-4, source: "Table 3-3's rows as derived, with the SSU A/D leaf (Table 3-3 prints 0.6)"}
    - {path: gra.sigma_arcsec, value: 1.2410, tolerance: 5.0e-4, source: "Table 3-4 total 1.24"}
    - {path: rba.sigma_arcsec, value: 0.3641, tolerance: 5.0e-4, source: "the reference block's thermal bending (Table 3-1 prints 0.5)"}
    - {path: computation.sigma_arcsec, at_most: 0.5, source: "Sec. 2.3.6: software accuracy better than 0.5 arcsec (Table 3-1's row)"}
    - {path: computation.sigma_arcsec, value: 0.0478, tolerance: 5.0e-4, source: "analyses.computation: 32-bit fixed, rounded (docs/flight_software.md)"}
    - {path: total.sigma_arcsec, at_most: 2.33, source: "Table 3-1 Total RSS"}
    - {path: total.sigma_arcsec, value: 2.2100, tolerance: 5.0e-4, source: "every leaf derived from the hardware (docs/budget.md; table_3_1.yaml: 2.3225 with the printed rows)"}
    - {path: total.allocations_rss_arcsec, value: 3.5721, tolerance: 5.0e-4, source: "Table 3-1 prints 3.6"}
    - {path: requirement_arcsec, value: 3.6, tolerance: 1.0e-9, source: "0.001 deg"}
    - {path: ssu_electronic_bias.sigma_arcsec, value: 0.072, tolerance: 5.0e-4, source: "Sec. 4.1.1 null shift: 0.072 arcsec"}
    - {path: ssu_nea.sigma_arcsec, value: 1.24, tolerance: 5.0e-3, source: "Sec. 4.1.1 NEA = 1.24"}
    - {path: sea_gain_unbalance.sigma_arcsec, value: 0.104, tolerance: 5.0e-4, source: "Sec. 4.2.1.2 gain match 3.65e-4: 0.147 peak, 0.104 rms"}
    - {path: sea_a_phi.sigma_arcsec, value: 0.141, tolerance: 5.0e-4, source: "Sec. 4.2.1: 0.03 deg electrical / 256 / 3"}
    - {path: sea_resolution.sigma_arcsec, value: 0.0892, tolerance: 5.0e-4, source: "22-bit word: 0.309 arcsec LSB / sqrt(12)"}
    - {path: gra_bias.sigma_arcsec, value: 0.6, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_random_drift.sigma_arcsec, value: 0.9, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_scale_factor.sigma_arcsec, value: 0.54, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_ia_alignment.sigma_arcsec, value: 0.2618, tolerance: 5.0e-4, source: "10 arcsec x 1.5 deg (Table 3-4 prints 0.27)"}
    - {path: gra_pulse_weight.sigma_arcsec, value: 0.1, tolerance: 5.0e-3, source: "Table 3-4"}
