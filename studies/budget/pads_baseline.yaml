# PADS error budget: NASA/TRW PADS report Tables 3-1 to 3-4 (Section 3.1), on the hardware of
# studies/systems/pads_1977_specification.yaml ($system.SECTION.KEY; --system FILE moves it).
# Direct sigmas where the report gives no derivation (most STA and SEA rows) or where its
# printed value is the specification (NEA 1.2: Sec. 4.1.1 derives 1.24; SEA resolution 0.08:
# 0.3/sqrt(12) = 0.087).  Every GRA row is computed from the hardware figures, so
# `--set update_interval="10 min"` and `--set limit_cycle_rate=...` move it; so is the
# Computation row (what the DPA's arithmetic and Level-1 algorithm add: 0.048 arcsec, total
# 2.27; table_3_1.yaml keeps the report's 0.5 allowance, 2.32).  The SSU A/D leaf, which the
# report's tables do not have, is the registry's ssu_adc_quantization (pads_models.sources):
# its budget formula of the system's tracker.adc_bits and tracker.linear_range.  `reported:`
# holds the printed values, checked against the computed ones (see known_differences).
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
          - id: ssu_electronic_bias
            name: Electronic Bias
            sigma: $system.tracker.electronic_bias    # 0.14
            type: bias
            reported: {sigma: 0.14, var: 0.02}
            note: Sec. 4.1.1 null-shift analysis gives 0.072 arcsec; the budget carries about 2x
          - id: ssu_thermomech
            name: Thermo-mechanical stability
            sigma: $system.tracker.thermomechanical_bias    # 0.46
            type: bias
            reported: {sigma: 0.46, var: 0.21}
      - id: ssu_nea
        name: SSU Noise Equivalent Angle
        sigma: $system.tracker.sensor_noise     # 1.2
        type: random
        reported: {sigma: 1.2, var: 1.44}
        note: specification value; the Sec. 4.1.1 photon-noise chain gives 1.24 (pads_photon_nea.yaml)
      - id: sgu_alignment
        name: SGU Alignment Uncertainty
        children:
          - {id: sgu_runout, name: Runout, sigma: $system.tracker.runout, type: bias, reported: {sigma: 0.5, var: 0.25}}
          - {id: sgu_perpendicularity, name: Perpendicularity, sigma: $system.tracker.perpendicularity, type: bias,
             reported: {sigma: 0.5, var: 0.25}}
      - id: sgu_thermomech
        name: SGU Thermo-mechanical Stability
        children:
          - {id: sgu_stress_relaxation, name: Stress Relaxation, sigma: $system.tracker.stress_relaxation, type: drift,
             reported: {sigma: 0.2, var: 0.04}}
          - {id: sgu_thermal_shifts, name: Thermal Shifts, sigma: $system.tracker.thermal_shifts, type: drift,
             reported: {sigma: 0.2, var: 0.04}}
      - id: inductosyn_mech
        name: Inductosyn (Mechanical)
        children:
          - {id: inductosyn_1x, name: theta (1-speed), sigma: $system.tracker.inductosyn.one_speed, type: periodic,
             reported: {sigma: 0.7, var: 0.49}}
          - {id: inductosyn_256x, name: 256 theta, sigma: $system.tracker.inductosyn.speed_256, type: periodic,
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
          - {id: sea_zero_crossing, name: Zero-crossing offset, sigma: $system.sensor_electronics.zero_crossing, type: bias,
             reported: {sigma: 0.13, var: 0.017}}
          - {id: sea_logic_phase, name: Logic Phase Stability, sigma: $system.sensor_electronics.logic_phase, type: bias,
             reported: {sigma: 0.4, var: 0.16}}
      - id: sea_harmonic_256
        name: Harmonic (256 theta)
        children:
          - {id: sea_excitation_harmonics, name: Excitation Harmonics,
             sigma: $system.sensor_electronics.excitation_harmonics, type: periodic, reported: {sigma: 0.27, var: 0.073}}
      - id: sea_harmonic_512
        name: Second Harmonic (512 theta)
        children:
          - {id: sea_cross_coupling, name: Cross-coupling, sigma: $system.sensor_electronics.cross_coupling, type: periodic,
             reported: {sigma: 0.27, var: 0.073}}
          - {id: sea_gain_unbalance, name: Gain Unbalance, sigma: $system.sensor_electronics.gain_unbalance, type: periodic,
             reported: {sigma: 0.13, var: 0.017},
             note: "gain_imbalance(3.65e-4, 256) gives 0.147 peak, 0.104 rms"}
          - {id: sea_a_phi, name: A-phi Converter, sigma: $system.sensor_electronics.a_phi, type: periodic,
             reported: {sigma: 0.13, var: 0.017},
             note: "phase_error(0.03 deg el, 256) / 3 gives 0.141"}
      - id: sea_resolution
        name: Resolution (0.3 arcsec LSB)
        sigma: $system.sensor_electronics.resolution    # 0.08
        type: random
        reported: {sigma: 0.08, var: 0.006}
        note: the report's value; quantization_uniform(lsb 0.3 arcsec) gives 0.087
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
    sigma: $system.reference_block.stability     # 0.5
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
  total: the printed 2.33 adds the GRA rounded up to 1.25 and the 0.5 Computation allowance; the rows give 2.27 with the derived Computation row and the SSU A/D (2.32 with 0.5 and without the A/D, table_3_1.yaml)
  sea: Table 3-3 has no row for the 12-bit A/D of the SSU error signals (Sec. 2.3.2, 4.2); its 0.127 arcsec (0.439 arcsec LSB / sqrt(12)) takes the SEA from 0.602 (0.363) to 0.616 (0.379)
  gra: Table 3-1 rounds the GRA up to 1.25 (1.56); Table 3-4's own rows give 1.241 (1.54)
  gra_ia_alignment: 10 arcsec x 1.5 deg is 0.262; the report's 0.27 is what 10 arcsec read as 50 urad gives
  computation: the report's 0.5 is an allowance; this row is derived from the DPA's arithmetic and algorithm (table_3_1.yaml keeps the 0.5)

# pads regress: the report's numbers (report-reading.md Sec. 7.2 to 7.5; tolerance half a unit in
# the last digit of the four-decimal vectors of report-reading.md Sec. 7.6)
expectations:
  metrics:
    - {path: sta.sigma_arcsec, value: 1.7295, tolerance: 5.0e-4, source: "Table 3-2 total 1.73"}
    - {path: sea.sigma_arcsec, value: 0.6156, tolerance: 5.0e-4, source: "Table 3-3 total 0.6 (0.6024) with the SSU A/D leaf, 0.127 arcsec, which Table 3-3 has no row for (ssu_adc_quantization, issue 19)"}
    - {path: gra.sigma_arcsec, value: 1.2410, tolerance: 5.0e-4, source: "Table 3-4 total 1.24"}
    - {path: rba.sigma_arcsec, value: 0.5, tolerance: 5.0e-4, source: "Table 3-1"}
    - {path: computation.sigma_arcsec, at_most: 0.5, source: "Sec. 2.3.6: software accuracy better than 0.5 arcsec (Table 3-1's row)"}
    - {path: computation.sigma_arcsec, value: 0.0478, tolerance: 5.0e-4, source: "analyses.computation: 32-bit fixed, rounded (docs/flight_software.md)"}
    - {path: total.sigma_arcsec, at_most: 2.33, source: "Table 3-1 Total RSS, with Computation at its 0.5 allowance"}
    - {path: total.sigma_arcsec, value: 2.2721, tolerance: 5.0e-4, source: "Table 3-1's rows with the modelled Computation row and the SSU A/D leaf (2.2686 without it; table_3_1.yaml: 2.3225 at 0.5, without it)"}
    - {path: total.allocations_rss_arcsec, value: 3.5721, tolerance: 5.0e-4, source: "Table 3-1 prints 3.6"}
    - {path: requirement_arcsec, value: 3.6, tolerance: 1.0e-9, source: "0.001 deg"}
    - {path: gra_bias.sigma_arcsec, value: 0.6, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_random_drift.sigma_arcsec, value: 0.9, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_scale_factor.sigma_arcsec, value: 0.54, tolerance: 5.0e-3, source: "Table 3-4"}
    - {path: gra_ia_alignment.sigma_arcsec, value: 0.2618, tolerance: 5.0e-4, source: "10 arcsec x 1.5 deg (Table 3-4 prints 0.27)"}
    - {path: gra_pulse_weight.sigma_arcsec, value: 0.1, tolerance: 5.0e-3, source: "Table 3-4"}
