# PADS star-tracker gimbal servo: report Section 3.3 (Tables 3-8/3-9, Figures 3-9, 3-11, 3-13)
# and the Section 3.3.3 design synthesis, in the report's ft-lb, ft-lb-s^2 and V (SI at load).
#
# Confidence (docs/report-reading.md Sec. 0.2, 10): [H] forced by the report's numbers or text,
# [M] physically forced but partly guessed, [L] an assumption (a parameter here, with the
# choice of docs/report-reading.md Sec. 10 as default).
schema: pads-servo/1
title: PADS star tracker gimbal servo (Section 3.3)
system: builtin:systems/pads_1977 # the gimbal hardware: $system.gimbal.KEY
description: >
  Friction-reversal transients and limit cycles of the gimbal rate-feedback design, the
  rate-derivation anomalies and bending, and the Section 3.3.3 constraint equations solved
  as a CasADi/IPOPT design problem for the inner and outer gimbals.

parameters:                       # referenced as $name; override with --set name=value
  coulomb_friction: $system.gimbal.coulomb_friction   # Tc, 0.2 ft-lb [H] (Tables 3-8/3-9 notes)
  limit_cycle_rate: $system.gimbal.limit_cycle_rate   # wD, spacecraft limit-cycle rate, 0.04 deg/s [H]
  lead_ratio: 1.5                 # [L] finite lead ratio of (KR s+1)/(KR s/a+1): sets the
                                  # limit-cycle amplitude (28.6 arcsec here, the report's 29;
                                  # 1.47 gives 32.3, 1.8 gives 6.6; the pattern is unchanged)
  objective: dynamic_range        # synthesis objective (dynamic_range, friction_transient,
                                  # phase_margin)

loop:                             # Sec. 3.3.1 loop elements the report's figures held
  sensor_bandwidth: $system.gimbal.sensor_bandwidth   # SSU tracking bandwidth, 25 Hz = 157 rad/s [H]
  sensor_lags: 2                  # [L-M] the 157 rad/s pole plus an equal noise filter
  lead_ratio: $lead_ratio
  rate_filter: 3000 rad/s         # derived-rate series filter, first order [M]
  breakaway_ratio: 1.0            # Ts/Tc [L]: pure Coulomb friction with stick-slip

simulation:
  time_step: 2e-5 s               # converged: the limit cycle moves 0.1 arcsec from 1e-5 s
  sample: 1 ms
  min_duration: 8 s
  window: 3 s                     # limit cycles are judged over the last window of a run
  limit_cycle_threshold: 0.5 arcsec
  divergence: 5000 arcsec         # "unstable": the error passes this

tables:                           # Tables 3-8 and 3-9: with gimbal rate feedback
  inertia: $system.gimbal.inertia # 0.16 ft-lb-s^2 [H]: I = KR KT (10/61, 50/312) and "4(50)/(3000(.16))"
  coulomb_friction: $coulomb_friction
  limit_cycle_rate: $limit_cycle_rate
  damping_ratio: 0.5              # KI = wn, K = wn KT
  natural_frequencies: [1 rad/s, 10 rad/s, 20 rad/s, 40 rad/s, 80 rad/s]
  cases:
    - id: "3-8"
      rate_gain: 10 ft-lb/(rad/s)
      lead_time_constant: 1/61 s
      reported: {transient_arcsec: [1540, 154, 78, 40, 20],
                 limit_cycle: [none, none, none, 29, unstable]}
    - id: "3-9"
      rate_gain: 50 ft-lb/(rad/s)
      lead_time_constant: 1/312 s
      reported: {transient_arcsec: [690, 69, 35, 18, 9],
                 limit_cycle: [none, none, none, none, unstable]}

anomalies:                        # Sec. 3.3.2
  leakage:                        # Figure 3-11; KL/KT = 0.0002 rad/s at KT = 50 [H]
    rate_gain: 50 ft-lb/(rad/s)
    natural_frequency: 20 rad/s
    leakages: [0.01 ft-lb/rad, 0.1 ft-lb/rad, 1 ft-lb/rad]
    duration: 4 s
  ripple:                         # worst case: one quadrant peak to peak at ~20 kHz [M]
    quadrant: 0.35 deg
    frequency: 120000 rad/s
    loop_gain: 50 rad/s           # [L] the "50" of the garbled transfer function
    filter: 3000 rad/s
    filter_order: 3               # [M] a third-order roll-off is needed for -160 dB
    reported: "-160 dB, jitter < 1e-5 arcsec"
  spikes:                         # quadrant-transition spikes [M form, H numbers]
    slew_rate: 1 deg/s
    steady_rate: $limit_cycle_rate
    rate_gain: 50 ft-lb/(rad/s)
    inertia: $system.gimbal.inertia
    net_torque: 0.2 ft-lb         # [L] torque available ("friction and torque saturation")
    filter: 3000 rad/s
    filter_poles: 2               # two 1/3000 s time constants: pulse area 4 rate/wf
    reported: "4.8 arcsec at the slew rate, 1.1 torque-limited, 0.19 at the limit-cycle rate"

bending:                          # Figure 3-12 two-inertia model, Figure 3-13
  housing_inertia: $system.gimbal.housing_inertia       # 0.065 ft-lb-s^2
  telescope_inertia: $system.gimbal.telescope_inertia   # 0.1 ft-lb-s^2
  stiffness: $system.gimbal.stiffness                   # 45000 ft-lb/rad
  damping_ratio: $system.gimbal.damping_ratio           # 0.003
  marginal_db: 3                  # "marginal": the closest gain margin within 3 dB of neutral
  reported: "poles 835 and 1500 rad/s, zero 410 rad/s"
  cases:                          # [L] filter sets: the 5-pole set of report-reading.md Sec. 10.8 reproduces both claims
    - {id: unfiltered, bandwidth: 314 rad/s, note: "no filters: phase-stabilised"}
    - id: filters_3000
      bandwidth: 314 rad/s
      note: "filters at 3000 rad/s: only marginally stable"
      filters: [{kind: butterworth, frequency: 3000 rad/s, order: 3},
                {kind: second_order, frequency: 3000 rad/s, damping: 0.5}]
    - id: filters_6000
      bandwidth: 314 rad/s
      note: "filters an octave higher: about 6 dB and 40 deg"
      filters: [{kind: butterworth, frequency: 6000 rad/s, order: 3},
                {kind: second_order, frequency: 6000 rad/s, damping: 0.5}]
    - id: bw120_cutoff_400
      bandwidth: 120 rad/s
      note: "BW 120 rad/s with the 36 dB/octave 400 rad/s cut-off"
      filters: [{kind: second_order, frequency: 400 rad/s, damping: 0.5, count: 3},
                {kind: second_order, frequency: 8000 rad/s, damping: 0.5}]
    - id: bw60_cutoff_400
      bandwidth: 60 rad/s
      note: "the final design: BW 60 rad/s, gain-stabilised"
      filters: [{kind: second_order, frequency: 400 rad/s, damping: 0.5, count: 3},
                {kind: second_order, frequency: 8000 rad/s, damping: 0.5}]
    - id: outer_bw60_cutoff_400
      gimbal: outer
      bandwidth: 60 rad/s
      note: "outer gimbal (pole 1500 rad/s), final design"
      filters: [{kind: second_order, frequency: 400 rad/s, damping: 0.5, count: 3},
                {kind: second_order, frequency: 8000 rad/s, damping: 0.5}]

requirements:                     # checked on each synthesised gimbal (--strict exits 1) [L]
  phase_margin_min: 40 deg        # the margin the synthesis is held to (report-reading.md Sec. 10.10)
  transient_max: 160 arcsec       # friction-reversal peak, simulated (report-reading.md Sec. 10.10)
  no_limit_cycle: true            # Sec. 3.3.1: the rate-feedback design settles without one

synthesis:                        # Sec. 3.3.3: the eight constraint equations as an NLP
  objective: $objective
  lead_ratio: ideal               # [M] the check of report-reading.md Sec. 10.10 (PM 43.7 deg at wn = 20)
  rate_limit_reading: proportional_path   # [L-M] equation (4): L2 limits the proportional
                                  # path (KpA1 L2/KT = RL1); pi_output: L2 limits the PI sum,
                                  # (L2 KpA1 - RL1 KT) KpA2 KA Km = Tc
  amplifier_gain: $system.gimbal.amplifier_gain   # KA, 4 V/V
  motor_constant: $system.gimbal.motor_constant   # Km, 0.0312 ft-lb/V
  rate_loop_bandwidth: 60 rad/s   # BWT
  track_rate_limit: 1 deg/s       # RL1 (at maximum friction)
  slew_rate_limit: 4 deg/s        # RL2
  sensor_scale: $system.gimbal.sensor_scale       # Ks, 1375 V/rad
  natural_frequency: 20 rad/s     # wn
  coulomb_friction: $coulomb_friction
  limit_cycle_rate: $limit_cycle_rate
  rate_filters:                   # wD, wC, wT at 400 rad/s (zeta 0.5), differentiator >= 8000
    - {kind: second_order, frequency: 400 rad/s, damping: 0.5, count: 3}
    - {kind: second_order, frequency: 8000 rad/s, damping: 0.5}
  gimbals:
    inner: {inertia: $system.gimbal.inner_inertia}   # 0.039 ft-lb-s^2
    outer: {inertia: $system.gimbal.outer_inertia}   # 0.098 ft-lb-s^2
  limits:                         # [L] assumed op-amp practice, not report data
    limiter_min: 1 V
    limiter_max: 10 V
    tach_max: 10 V                # KT RL2
    tach_min: 10 mV               # KT wD
    amplifier_input_max: 10 V     # power-amplifier input (also its torque saturation)
    gain_min: 0.01
    gain_max: 1000
    bandwidth_max: 60 rad/s       # BWT: bending gain-stabilisation
    natural_frequency_min: 1 rad/s
    natural_frequency_max: 80 rad/s
    phase_margin_min: 40 deg      # objective friction_transient
    transient_max: 160 arcsec     # objective phase_margin
  verification:
    slew_angle: 5 deg             # Inductosyn-mode slew (terminal rate RL2)
    track_step: 0.5 deg           # star-error step (track-mode rate limit)

# pads regress: Tables 3-8/3-9 (the formula within 5 % of the printed transients, the
# limit-cycle pattern), the Sec. 3.3.2 figures, the bending margins, and the synthesis
expectations:
  metrics:
    - {path: friction_tables.3-8.rows.0.transient_formula_arcsec, value: 1540, rel_tolerance: 0.05, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.1.transient_formula_arcsec, value: 154, rel_tolerance: 0.05, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.2.transient_formula_arcsec, value: 78, rel_tolerance: 0.05, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.3.transient_formula_arcsec, value: 40, rel_tolerance: 0.05, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.4.transient_formula_arcsec, value: 20, rel_tolerance: 0.05, source: "Table 3-8"}
    - {path: friction_tables.3-9.rows.0.transient_formula_arcsec, value: 690, rel_tolerance: 0.05, source: "Table 3-9"}
    - {path: friction_tables.3-9.rows.1.transient_formula_arcsec, value: 69, rel_tolerance: 0.05, source: "Table 3-9"}
    - {path: friction_tables.3-9.rows.2.transient_formula_arcsec, value: 35, rel_tolerance: 0.05, source: "Table 3-9"}
    - {path: friction_tables.3-9.rows.3.transient_formula_arcsec, value: 18, rel_tolerance: 0.05, source: "Table 3-9"}
    - {path: friction_tables.3-9.rows.4.transient_formula_arcsec, value: 9, rel_tolerance: 0.05, source: "Table 3-9"}
    - {path: friction_tables.3-8.rows.0.transient_sim_arcsec, baseline: true, rel_tolerance: 0.02}
    - {path: friction_tables.3-9.rows.2.transient_sim_arcsec, baseline: true, rel_tolerance: 0.02}
    - {path: friction_tables.3-8.rows.0.limit_cycle, value: none, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.2.limit_cycle, value: none, source: "Table 3-8"}
    - {path: friction_tables.3-8.rows.3.limit_cycle_arcsec, at_least: 10, at_most: 60, source: "Table 3-8: 29 arcsec (the amplitude depends on lead_ratio)"}
    - {path: friction_tables.3-8.rows.4.limit_cycle, value: unstable, source: "Table 3-8"}
    - {path: friction_tables.3-9.rows.3.limit_cycle, value: none, source: "Table 3-9"}
    - {path: friction_tables.3-9.rows.4.limit_cycle, value: unstable, source: "Table 3-9"}
    - {path: anomalies.ripple.attenuation_db, at_most: -160, source: "Sec. 3.3.2: about -160 dB"}
    - {path: anomalies.ripple.jitter_arcsec, at_most: 1.0e-5, source: "Sec. 3.3.2"}
    - {path: anomalies.spikes.displacement_arcsec, value: 4.8, tolerance: 0.05, source: "Sec. 3.3.2"}
    - {path: anomalies.spikes.max_displacement_arcsec, value: 1.1, tolerance: 0.05, source: "Sec. 3.3.2"}
    - {path: anomalies.spikes.steady_displacement_arcsec, value: 0.19, tolerance: 0.005, source: "Sec. 3.3.2"}
    - {path: bending.inner_pole_rad_per_s, value: 835, rel_tolerance: 0.02, source: "Sec. 3.3.2"}
    - {path: bending.outer_pole_rad_per_s, value: 1500, rel_tolerance: 0.02, source: "Sec. 3.3.2"}
    - {path: filters_6000.gain_margin_db, value: 6, tolerance: 1, source: "Sec. 3.3.2: about 6 dB"}
    - {path: filters_6000.phase_margin_deg, value: 40, tolerance: 5, source: "Sec. 3.3.2: 40 deg"}
    - {path: bw60_cutoff_400.gain_at_pole_db, at_most: 0, source: "Sec. 3.3.2: gain-stabilised"}
    - {path: gimbals.inner.residuals_max, at_least: -1.0e-8, at_most: 1.0e-8, source: "equations (1)-(8)"}
    - {path: gimbals.outer.residuals_max, at_least: -1.0e-8, at_most: 1.0e-8, source: "equations (1)-(8)"}
    - {path: gimbals.inner.transient_error_arcsec, baseline: true, rel_tolerance: 0.01}
    - {path: gimbals.outer.transient_error_arcsec, baseline: true, rel_tolerance: 0.01}
