# The PADS hardware and vehicle as the report's simulation uses them (Table 3-6, with the
# Sec. 2 and Sec. 4 values where Table 3-6 gives none): every built-in study reads its
# hardware from this file (or from pads_1977_specification.yaml, the budget's Table 3-1
# specifications, based on it).  A system of yours builds on it with
# `base: builtin:systems/pads_1977` and writes only what differs; a study names it with
# `system: FILE` or `pads ... --system FILE` (docs/systems.md).
# The readings the report leaves open ([L], docs/report-reading.md Sec. 0.2) are marked "assumption".
schema: pads-system/1
title: PADS as simulated (Table 3-6)

vehicle:                          # earth-pointing vehicle
  limit_cycle_rate: 0.005 deg/s   # Table 3-4 note (1)
  limit_cycle_amplitude: 0.1 deg  # assumption: dead band of the limit cycle
  initial_attitude_error: [0.057 deg, 0.059 deg, 0.062 deg]   # Table 3-6 (roll, pitch, yaw)

gyro:                             # Gyro Reference Assembly (Sec. 2.3.3)
  axes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # three orthogonal input axes
  pulse_weight: 0.1 arcsec        # Sec. 2.3.3.2
  noise: 0.02 deg/hr              # Table 3-6, white rate noise with 1 s smoothing
  smoothing: 1 s                  # (or arw: ... deg/sqrt(hr) instead of noise and smoothing)
  bias: 0.05 deg/hr               # Table 3-6 initial drift bias uncertainty (filter starts at 0)
  ramp: 0 deg/hr^2
  rate_random_walk: 0 deg/hr/sqrt(hr)   # bias instability, not in Table 3-6
  scale_factor: 0 ppm             # Table 3-6
  misalignment: 0 arcsec          # Table 3-6 (input-axis alignment)
  random_drift: 0.003 deg/hr      # Table 3-4 random drift (the budget's; the simulation's is noise)

tracker:                          # Star Tracker Assembly (Sec. 2.3.1): gimbals, SSU, SGU, Inductosyn
  outer_limit: 45 deg             # Sec. 2.2 / 3.2: +/-45 deg about the orthogonal axis
  inner_limit: 15 deg             # +/-15 deg in the local horizontal plane
  boresight: [0, -1, 0]           # PADS axes: north in GEO (x east, y south, z nadir), Sec. 3.2
  outer_axis: [1, 0, 0]           # PADS axes: x along the velocity (east in GEO)
  slew_rate: 4 deg/s              # Sec. 2.2: > 4 deg/s
  search:                         # SSU search mode (Sec. 2.3.1): acquisition = raster + settle
    field_half_width: 0.25 deg    # Sec. 2.3.1: 0.5 x 0.5 deg optical field
    raster_steps: 32              # Sec. 2.3.1: 32 x 32 step raster, terminated on the brightest star
    dwell: 1/1200 s               # assumption: one Sec. 4.1.1 sample per step (raster 0.853 s)
    settle: 0.5 s                 # assumption: tracking-loop pull-in after the raster
    threshold_magnitude: 4.5      # assumption: detection threshold, 1 mag below the +3.5 catalogue
    retries: 1                    # assumption: rasters again after a miss, if time allows
    gimbal_search: auto           # assumption: gimbal search pattern when 3 sigma > half-field (Sec. 2.1)
    pattern_overlap: 0.1          # assumption: overlap of the pattern's fields
    pattern_sigmas: 3             # assumption: the pattern covers 3 sigma of the filter's pointing
  sensor_bias: 1.4 arcsec         # Table 3-6, each axis
  sensor_noise: 1.3 arcsec        # Table 3-6, each axis
  electronic_bias: 0.14 arcsec    # Table 3-2, SSU bias stability (the budget's)
  thermomechanical_bias: 0.46 arcsec   # Table 3-2, SSU bias stability (the budget's)
  perpendicularity: 0.5 arcsec    # Table 3-6 (SGU)
  runout: 0.35 arcsec             # Table 3-6, each axis (SGU)
  stress_relaxation: 0.2 arcsec   # Table 3-2, SGU thermo-mechanical stability (the budget's)
  thermal_shifts: 0.2 arcsec      # Table 3-2, SGU thermo-mechanical stability (the budget's)
  inductosyn: {one_speed: 0.7 arcsec, speed_256: 0.64 arcsec, speed_512: 0.48 arcsec,  # Table 3-6
               harmonics_are: amplitude,    # assumption [L]: or sigma (amplitude sqrt(2) x)
               noise: 0.15 arcsec, encoder_bits: 22}
  track_error: 2 arcsec           # assumption: servo tracking error seen by the SSU, 1 sigma
  linear_range: 0.25 deg          # Sec. 2.3.1.2: SSU linear region (an offset beyond: no measurement)
  adc_bits: 12                    # Sec. 2.3.2/4.2: the SSU error signals' A/D (1 LSB = 0.44 arcsec; 0: none)
  misalignment: [0 arcsec, 0 arcsec, 0 arcsec]

sensor_electronics:               # Sensor Electronics Assembly (Sec. 2.3.2, Table 3-3), 1 sigma
  zero_crossing: 0.13 arcsec      # bias drift
  logic_phase: 0.4 arcsec         # bias drift
  excitation_harmonics: 0.27 arcsec   # harmonic (256 theta)
  cross_coupling: 0.27 arcsec     # second harmonic (512 theta)
  gain_unbalance: 0.13 arcsec     # second harmonic (512 theta)
  a_phi: 0.13 arcsec              # second harmonic (512 theta), A-phi converter
  lsb: 0.3 arcsec                 # resolution
  resolution: 0.08 arcsec         # Table 3-3's sigma of the 0.3 arcsec LSB (0.3/sqrt(12) = 0.087)

reference_block:                  # Sec. 2.3.4
  stability: 0.5 arcsec           # after warm-up, 1 sigma per axis (Table 3-1)

flight:                           # the flight algorithms' arithmetic as the simulation runs them
  gyro_reference: {arithmetic: float64, renormalize_every: 1}   # or fixed (word_bits 8-64, rounding) / float32
  filter: {arithmetic: float64}   # or fixed (word_bits 8-53, rounding round|truncate) / float32;
                                  # the DPA's double precision on 16-bit words is fixed, 32 bits

processor:                        # the flight computer, the report's DPA (Sec. 2.3.5, 5.0)
  name: PADS DPA (Sec. 2.3.5, 5.0)
  instruction_time: 10 us         # "average short instruction" (Sec. 5.0)
  word_bits: 16
  arithmetic_bits: 32             # double precision where needed
  float_unit: false
  multiply_adds: 8                # Table 5-1 footnote: M = 8A
  divide_adds: 16                 # D = 16A
  memory_words: 8192              # 8K words

gimbal:                           # the star tracker's gimbal servo (Sec. 3.3), in the report's units
  inertia: 0.16 ft-lb-s^2         # Tables 3-8/3-9 [H]: I = KR KT (10/61, 50/312) and "4(50)/(3000(.16))"
  inner_inertia: 0.039 ft-lb-s^2  # Sec. 3.3.3 inner gimbal
  outer_inertia: 0.098 ft-lb-s^2  # Sec. 3.3.3 outer gimbal
  amplifier_gain: 4 V/V           # KA (Sec. 3.3.3)
  motor_constant: 0.0312 ft-lb/V  # Km (Sec. 3.3.3)
  sensor_scale: 1375 V/rad        # Ks, SSU scale (Sec. 3.3.3)
  coulomb_friction: 0.2 ft-lb     # Tc, maximum Coulomb friction [H] (Tables 3-8/3-9 notes)
  limit_cycle_rate: 0.04 deg/s    # wD, the spacecraft limit-cycle rate the servo reverses at [H]
  sensor_bandwidth: 25 Hz         # SSU tracking bandwidth, 157 rad/s [H]
  housing_inertia: 0.065 ft-lb-s^2   # Figure 3-12 two-inertia model
  telescope_inertia: 0.1 ft-lb-s^2
  stiffness: 45000 ft-lb/rad
  damping_ratio: 0.003            # structural damping
