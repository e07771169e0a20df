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
  perpendicularity: 0.5 arcsec    # Table 3-6 (SGU)
  runout: 0.35 arcsec             # Table 3-6, each axis (SGU)
  inductosyn: {one_speed: 0.7 arcsec, speed_256: 0.64 arcsec, speed_512: 0.48 arcsec,  # Table 3-6
               harmonics_are: amplitude,    # assumption [L]: or sigma (amplitude sqrt(2) x)
               noise: 0.15 arcsec, encoder_bits: 22}
  track_error: 2 arcsec           # assumption: servo tracking error seen by the SSU, 1 sigma
  linear_range: 0.25 deg          # Sec. 2.3.1.2: SSU linear region (an offset beyond: no measurement)
  adc_bits: 12                    # Sec. 2.3.2/4.2: the SSU error signals' A/D (1 LSB = 0.44 arcsec; 0: none)
  misalignment: [0 arcsec, 0 arcsec, 0 arcsec]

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

# The physical inputs of the hardware models that derive the error budget's leaves (Tables 3-1
# to 3-3; docs/budget.md): the report's figures, or "assumption:" where it leaves one open.
# A budget leaf moves with them (`pads budget --set system.thermal.steady_band="10 K"`).
thermal:                          # The thermal environment of the equipment (Sec. 2.4)
  operating_low: 10 degC          # Sec. 2.4: +10 to +40 degC range
  operating_high: 40 degC         # Sec. 2.4: +10 to +40 degC range
  steady_band: 5 K                # Sec. 2.4: steady state maintained within 5 degC

star_sensor:
  photometry:                     # Sensor constants of Section 4.1.1 (SI inside; names carry the unit)
    ifov: 88.6 arcsec             # Sec. 4.1.1: the image dissector's IFOV theta in the NEA
    ref_magnitude: 3.5            # Sec. 4.1.1: the reference A0 star, +3.5 Mv
    ref_irradiance: 6e-14 W/cm^2  # Sec. 4.1.1: S-20-weighted irradiance of the reference star
    aperture: 54 cm^2             # Sec. 4.1.1: effective collecting aperture
    responsivity: 0.072 A/W       # Sec. 4.1.1: S-20 photocathode peak response
    transmission: 0.7             # Sec. 4.1.1: optical efficiency, 70 %
    sample_time: 1/1200 s # Sec. 4.1.1: one axis sample (four arms per 300 Hz scan)
    scan_frequency: 300 Hz        # Sec. 4.1.1: the tracking scan's sweep frequency f_s
    bandwidth: 25 Hz              # Sec. 4.1.1: tracking bandwidth B
    background_e_per_s: 0.0       # assumption: background photoelectrons per second, none (the report's)
    excess_noise_factor: 1.0      # assumption: dynode excess-noise factor, 1 (shot noise only, the report's)
  sensitivity:                    # The faintest star the SSU tracks (Sec. 2.3.1.2): the budget's NEA is its star's
    limit_magnitude: 3.5          # Sec. 2.3.1.2: sensitivity +3.5 Mv A0 stars (and brighter)
  null_shift:                     # The tracking loop's null-shift electronics of one axis (Sec. 4.1.1, Figure 4-6)
    offset_voltage_drift: 15 uV/K  # Sec. 4.1.1: LM101A input offset voltage drift, 15 uV/degC
    offset_current_drift: 0.2 nA/K  # Sec. 4.1.1: LM101A input offset current drift, 0.2 nA/degC
    amplifier_source: 90 kohm     # Sec. 4.1.1: R = 90 kohm at the output error amplifier's input
    integrator_source: 10 kohm    # assumption: the track integrator's input resistor, a typical 10 kohm (the report's 0.076 mV implies about 12 kohm)
    driver_source: 10 kohm        # assumption: the coil driver's input resistor, a typical 10 kohm
    error_detector: 0.3 mV        # Sec. 4.1.1: error-detector summing point and video waveshape variations, 0.3 mV; a given level, not scaled with the temperature band
    integrator_gain: 50000.0      # Sec. 4.1.1: K_I, integrator dc gain
    deflection_ifov_per_A: 1320.0  # Sec. 4.1.1: K_D = 1.32 IFOV/mA, deflection sensitivity (IFOV per A)
    error_amplifier_gain: 3.7     # Sec. 4.1.1: K_EA
    detector_V_per_ifov: 0.84     # Sec. 4.1.1: K_ED = 0.84 V/IFOV, the error detector's gain
    sense_resistor: 200 ohm       # Sec. 4.1.1: R_C = 0.2 V/mA, the current-sampling resistor
    ifov: 84 arcsec               # Sec. 2.3.1.2: the 84 arcsec IFOV, which the 6.67 mV/arcsec scale factor implies
    sigma_divisor: 1.0            # Sec. 4.1.1 reading: the offset after a band-wide excursion taken as 1 sigma (sqrt(3) would read the band as the half-span of a uniform temperature)
  structure:                      # The SSU's optics and the structure that holds them (Sec. 4.1.1, Sec. 2.3.1.2)
    focal_length: 32.63 in        # Sec. 4.1.1: effective focal length (83 cm in Sec. 2.3.1.2)
    primary_diameter: 4 in        # Sec. 4.1.1: primary diameter
    obscuration_diameter: 2 in    # Sec. 4.1.1: central obscuration, taken as the secondary's on-axis beam footprint
    secondary_spacing: 5.5 in     # assumption: primary to secondary, the optics barrel that is the inner 5.5 in of the 11 in sun shade (Sec. 4.1.1), with the secondary at its front
    structure_width: 4 in         # assumption: the width across which the difference acts, the 4 in primary's barrel
    expansion: 21.4 ppm/K         # assumption: cast 356-T6 aluminium (datasheet, 20-100 degC), the aluminium optics of Sec. 4.1.1 and the 356 castings of Sec. 2.3
    lateral_fraction: 0.02        # assumption: the side-to-side difference across the structure, 2 % of the steady-state band (0.1 K of 5 K): the thermally symmetric design of Sec. 4.1.1
    sigma_divisor: 1.7320508075688772  # assumption: the difference uniform within +- its peak, 1 sigma = peak / sqrt(3)

gimbal_unit:
  bearing:                        # The single-ball suspension of a gimbal axis (Sec. 4.1.2): tungsten-carbide balls in
    ball_diameter: 0.5 in         # assumption: 0.5 in, a ball carrying the 40 lb to 200 lb loads of Sec. 4.1.2
    sphericity: 2 ppm             # Sec. 4.1.2: ball sphericity two parts in a million (of its diameter)
    cup_roundness: 5e-06 in       # assumption: 5 uin out-of-round (peak to valley) of a lapped conical contact circle
    centering_residual: 1e-05 in  # assumption: 10 uin eccentricity left by the eccentric adjustment, the finest graduation of an electronic indicator
    retainer_inclination: 40 arcmin  # Sec. 4.1.2: stationary cup inclined 40 minutes of arc
    retainer_setting: 1 arcmin    # assumption: 1 arcmin, the step a stationary retainer is turned in by hand before it is clamped
    setting_divisor: 3.4641016151377544  # assumption: the retainer stops anywhere within one step: uniform, sigma = step/sqrt(12)
    autocollimator_sigma: 0.2 arcsec  # assumption: 0.2 arcsec 1 sigma per reading, a photoelectric autocollimator
    alignment_readings: 2         # assumption: the non-orthogonality read as the difference of two readings, one of each axis against a common reference
  structure:                      # The aged 356 aluminium housings and gimbal ring (Sec. 2.3.1, 4.1.2): identical drive
    inner_bearing_span: 8 in      # assumption: 8 in between the inner balls, the SSU's 4 in primary in a 5 in barrel (Sec. 4.1.1) plus a drive housing on each side
    outer_bearing_span: 12 in     # assumption: 12 in between the outer balls, the I-beam ring around the inner gimbal
    support_height: 3 in          # assumption: 3 in from a housing's mounting face to its ball centre, about the radius of a housing carrying a 5 in Inductosyn disc (Sec. 4.1.2)
    expansion: 21.4 ppm/K         # assumption: 21.4 ppm/K, the handbook expansion of 356 aluminium (Sec. 2.3.1 names the alloy)
    gradient_fraction: 0.1        # assumption: the two housings of an axis differ by a tenth of the band the unit moves in (identical dissipation on both ends, Sec. 4.1.2)
    band_divisor: 3.4641016151377544  # assumption: the residual difference uniform over its span: sigma = span/sqrt(12)
    instability: 2 ppm            # assumption: 2 ppm 1 sigma dimensional change of an aged (stabilised) aluminium casting over the mission, about 1 ppm a year for two years
  inductosyn:                     # The Inductosyn's discs and their mounting (Sec. 4.1.2)
    diameter: 5 in                # Sec. 4.1.2: discs 5 in in diameter
    speed: 256                    # Sec. 4.1.2: the multispeed (vernier) section's speed
    eccentricity: 0.0005 in       # assumption: rotor-to-stator centring left after the stator's adjustment (Sec. 4.1.2), a typical 0.0005 in precision-mounting tolerance
    gap_variation: 0.0005 in      # assumption: peak non-parallel gap variation around the disc after the adjustment (Sec. 4.1.2), a typical 0.0005 in flatness/parallelism tolerance
    pattern_accuracy: 1 arcsec    # assumption: a manufacturer's typical cyclic accuracy (+/- peak) of a 5 in, 256-speed rotary Inductosyn pattern
    sinusoid_divisor: 1.4142135623730951  # assumption: a periodic error's amplitude over a uniformly distributed gimbal angle is sqrt(2) sigma

sensor_electronics:
  encoder:                        # The phase encoder of Sec. 4.2.1: clock, multiple-cycle counting, output word
    clock: 2.82 MHz               # Sec. 4.2.1.1: clock f_c = 2.82 MHz
    quantization: 4096            # Sec. 4.2.1.1: quantization number N = 4096
    cycles: 15                    # Sec. 4.2.1.1: n = 15 excitation cycles per encoding
    channel_cycles: 16            # Sec. 4.2.1.4: carrier cycles per channel (15 counting + 1 housekeeping)
    channels: 4                   # Sec. 4.2.1.4: 2 axes x coarse and fine, one encoder
    quantization_divisor: 3.4641016151377544  # assumption: a rounding error uniform over one LSB, sigma = LSB/sqrt12
  preamp:                         # The on-gimbal sine/cosine preamplifier pair of Sec. 4.2.1.2, G = A K / (A + K)
    open_loop_gain: 30000.0       # Sec. 4.2.1.2: A = 3 x 10^4
    feedback_gain: 100.0          # Sec. 4.2.1.2: K = 100
    open_loop_match: 5 %          # Sec. 4.2.1.2: the pair's open-loop gains within 5 % of one another
    resistor_tolerance: 0.01 %    # Sec. 4.2.1.2: feedback resistors within 0.01 % (2e-4 between a pair)
  converter:                      # The amplitude-to-phase converter of Sec. 4.2.1.3 (active Kronacher style)
    phase_error: 0.03 deg         # Sec. 4.2.1: worst case +/-0.03 deg electrical (Sec. 4.2.1.3 prints +/-0.025 deg)
    worst_case_divisor: 3.0       # assumption: a computed worst case read as 3 sigma
  zero_crossing:                  # The A and B zero-crossing detectors (comparators) after the converters (Sec. 4.2.1)
    delay_tempco: 0.2 ns/K        # assumption: an IC comparator of ~200 ns delay changing ~0.1 %/K (datasheet order)
    tempco_spread: 0.2            # assumption: two comparators of one type differ by 20 % in delay tempco
    offset_drift: 10 uV/K         # assumption: typical input offset drift of an IC comparator
    signal_amplitude: 0.3 V       # Sec. 4.2.1: 'a few millivolts' (3 mV, assumption) times the preamplifiers' gain of 100
    offset_rejection: 0.1         # assumption: full-wave counting cancels an offset's edge shifts to 10 % (rising and falling slopes matched to 10 %)
    span_divisor: 3.4641016151377544  # assumption: temperature uniform over the band, span / sqrt 12
  logic:                          # The logic between the zero-crossing detectors and the phase counter: channel select,
    gate_delay_tempco: 0.2 ns/K   # assumption: a low-power CMOS gate of ~60 ns delay changing ~0.3 %/K (datasheet order)
    gates_a: 4                    # assumption: channel select AND-OR, synchronizer, sense gate on A
    gates_b: 4                    # assumption: the same stages on B
    tempco_spread: 0.2            # assumption: gates of one type differ by 20 % in delay tempco
    span_divisor: 3.4641016151377544  # assumption: temperature uniform over the band, span / sqrt 12
  excitation:                     # The synthesized excitation (Sec. 4.2.1.1): 15 steps per half cycle (the 15 x 15 loop
    steps: 30                     # Sec. 4.2.1.1: 309.81 kHz / 10.327 kHz steps per cycle
    filter_center: 10.5 kHz       # Sec. 4.2.1.1: the standard telemetry tone filter's centre
    filter_q: 7.0                 # assumption: a band of +/-7.5 % (IRIG channel 13 at 10.5 kHz), Q = 1/0.15
    filter_sections: 2            # assumption: two tuned sections (a 4-pole band-pass, usual for such filters)
    step_tolerance: 0.1 %         # assumption: step levels set by 0.1 % resistors (1 sigma)
    highest_harmonic: 601         # assumption: harmonics above this left out (they change sigma < 0.1 %)
  cross_coupling:                 # In-phase coupling between the sine and cosine channels (preamplifiers, gimbal cable,
    isolation_db: 70.0            # assumption: 70 dB channel-to-channel isolation at 10 kHz (60 to 80 dB typical of a shared harness and board), all of it in phase (the worst case)

reference_block:                  # The reference block of Sec. 2.3.4 and Figure 2-3
  thickness: 1.75 in              # Sec. 2.3.4: a thickness of 1.75 inch (the block's depth)
  wall_thickness: 0.07 in         # Sec. 2.3.4: walls and gussets nominally 0.07 inch
  mounting_surface: 0.1 in        # Sec. 2.3.4: the mounting surface 0.1 inch thick
  envelope: 20 in                 # Sec. 2.3.4, Figure 2-3: a 20 in envelope
  pad_span: 10 in                 # assumption: 10 in between the STA and the GRA mounting pads, half the envelope
  expansion: 21.4 ppm/K           # assumption: 21.4 ppm/K, the handbook expansion of 356 aluminium (Sec. 2.3.4 names the alloy)
  gradient_fraction: 0.01         # assumption: after warm-up the passive, shielded block's face-to-back difference is a hundredth of the band its surroundings move in
  band_divisor: 3.4641016151377544  # assumption: the residual difference uniform over its span: sigma = span/sqrt(12)

